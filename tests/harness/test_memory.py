"""A paper-budget hexapod cell stays under 3 GiB of memory (``issue``: the harness)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

LIMIT_MB = 3 * 1024

SCRIPT = """
import json, resource, sys
import torch
torch.set_num_threads(1)
from pathlib import Path
from snn_bench.harness import checkpoints, suites
from snn_bench.harness import training as train
from snn_bench.harness.cell_folder import CellFolder

folder = CellFolder(sys.argv[1])
cell = suites.expand(suites.load_suite("hexapod-alpha"), suites.get_budget("paper"))[0]
assert cell.agent == "popsan-sac" and cell.steps == 500_000
model = train.build_model(cell, folder)
buffer = model.replay_buffer
assert buffer.buffer_size == 1_000_000
for name in checkpoints._BUFFER_ARRAYS:            # a full 1M-transition buffer, every page touched
    array = getattr(buffer, name, None)
    if array is not None:
        array[:] = 1
buffer.full = True
state = {"steps": 500_000, "episodes": 0, "train_wall_s": 0.0, "eval_wall_s": 0.0,
         "checkpoint_wall_s": 0.0, "curve": {"steps": [], "mean": []}}
model.num_timesteps = 500_000                # past learning_starts: real SAC updates
model.learn(4, reset_num_timesteps=False)
checkpoints.save(model, folder, state)
print(json.dumps({"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

RESUME = """
import json, resource, sys
import torch
torch.set_num_threads(1)
from pathlib import Path
from snn_bench.harness import checkpoints, suites
from snn_bench.harness import training as train
from snn_bench.harness.cell_folder import CellFolder

folder = CellFolder(sys.argv[1])
cell = suites.expand(suites.load_suite("hexapod-alpha"), suites.get_budget("paper"))[0]
model, _ = train.resume(cell, folder, folder.latest_checkpoint())
assert model.replay_buffer.full and float(model.replay_buffer.observations[-1, 0, 0]) == 1.0
model.learn(4, reset_num_timesteps=False)
print(json.dumps({"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def _peak_mb(script: str, folder) -> float:
    out = subprocess.run(
        [sys.executable, "-c", script, str(folder)], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])["peak_mb"]


@pytest.mark.slow
def test_paper_budget_hexapod_cell_with_a_full_replay_buffer_stays_under_3_gib(tmp_path):
    """A cell's two kinds of sitting, each in a fresh process as the harness runs them: (1)
    the model, a full 1M-step replay buffer, SAC updates and a checkpoint; (2) a resume from
    that checkpoint and more updates. Each one's peak resident memory is below 3 GiB."""
    first = _peak_mb(SCRIPT, tmp_path)
    second = _peak_mb(RESUME, tmp_path)
    print(f"peak resident memory: {first:.0f} MB training, {second:.0f} MB resumed")
    assert first < LIMIT_MB and second < LIMIT_MB
