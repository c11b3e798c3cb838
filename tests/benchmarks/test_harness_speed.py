"""Harness speed targets of ``quality.md``, each printed as a ratio (``extra_info``):

- training overhead: a cell's env-steps/s in :func:`snn_bench.harness.training.train`
  (chunked ``learn``, checkpoints included, learning-curve evaluations excluded) >= 0.9 x the
  same SB3 model's plain ``learn()``;
- scaling: 4 equal cells with 2 workers <= 0.6 x the wall time of 1 worker;
- resume: a cell killed right after a checkpoint and resumed <= 1.05 x an uninterrupted one;
- the default run (``python -m snn_bench.run``, the quick suite at its default budget)
  <= 10 minutes. Measured: 7.10 minutes on the Intel Xeon with AMX (2026-12-15); 16.4 minutes
  (982 s) on the AMD EPYC with AVX2 only (no AVX512-BF16, no AMX) before the quick suite's
  navigation agents replayed batches of 64, 7.3 minutes (437 s) after (2026-12-20, other
  processes paused); 4.5 minutes (271 s) on an AMD EPYC of family 26 model 2 (Zen 5: AVX-512
  and AVX512-BF16, no AMX; 2026-12-25, nothing else running), 5.0 minutes in the benchmark
  run of the next session with the float32 products on oneDNN (``snn_bench.agents.cpu_gemm``);
  from the command line, minutes apart: 362 s with ``SNN_BENCH_GEMM=mkl``, 297 s with oneDNN.

With ``--benchmark-disable`` (CI) each runs once at a small size as a smoke test and the
targets are not asserted (times that short say nothing); the default-run benchmark then runs
nothing (the end-to-end test runs the default suite at the smoke budget).
"""

from __future__ import annotations

import subprocess
import sys
import time

import pytest
import torch
from snn_bench.agents import make_model

from snn_bench.harness import backends, checkpoints
from snn_bench.harness import training as train

# The benchmarks' cell (``make_cell``, tests/conftest.py) beside its steps, checkpoint
# interval and seed: a DDPG on the first navigation stage, learning-curve evaluations off.
BENCH = {
    "suite": "bench",
    "agent": "ddpg-nav",
    "env_id": "SnnBench/MaplessNav-Stage1-v0",
    "agent_overrides": {"learning_starts": 100},
    "seed": 0,
    "budget": "bench",
    "eval_episodes": 1,
    "eval_interval": 10**9,
    "eval_curve_episodes": 1,
}


def _size(benchmark, full: int, smoke: int) -> int:
    return smoke if benchmark.disabled else full


def test_training_overhead(benchmark, tmp_path, one_thread, make_cell):
    steps = _size(benchmark, 1500, 300)
    cell = make_cell(**BENCH, steps=steps, checkpoint_every=steps // 4)

    def harness() -> float:
        folder = tmp_path / f"h{time.perf_counter_ns()}"
        _, state = train.train(cell, folder)
        return state["train_wall_s"] + state["checkpoint_wall_s"]

    def plain() -> float:
        torch.manual_seed(cell.seed)
        model = make_model(cell.agent, cell.env_id, seed=cell.seed, **cell.agent_overrides)
        start = time.perf_counter()
        model.learn(steps)
        return time.perf_counter() - start

    times = {"harness": [], "plain": []}

    def both():
        times["plain"].append(plain())
        times["harness"].append(harness())

    benchmark.pedantic(both, rounds=1 if benchmark.disabled else 2, iterations=1)
    ratio = min(times["plain"]) / min(times["harness"])
    benchmark.extra_info["speed_ratio_harness_over_plain"] = ratio
    print(f"harness training speed / plain learn(): {ratio:.3f} (target >= 0.9)")
    if not benchmark.disabled:
        assert ratio >= 0.9


def test_two_workers_scale(benchmark, tmp_path, make_cell):
    steps = _size(benchmark, 1500, 150)
    walls = {}

    def run(workers: int) -> None:
        jobs = [
            (
                make_cell(**{**BENCH, "seed": i}, steps=steps, checkpoint_every=steps).to_dict(),
                str(tmp_path / f"w{workers}-{i}"),
            )
            for i in range(4)
        ]
        start = time.perf_counter()
        outcomes = backends.run_jobs(jobs, "local", workers)
        walls[workers] = time.perf_counter() - start
        assert all(o.ok for o in outcomes), [o.error for o in outcomes]

    def both():
        run(1)
        run(2)

    benchmark.pedantic(both, rounds=1, iterations=1)
    ratio = walls[2] / walls[1]
    benchmark.extra_info["wall_ratio_2_over_1_workers"] = ratio
    print(f"4 cells, 2 workers / 1 worker wall time: {ratio:.3f} (target <= 0.6)")
    if not benchmark.disabled:
        assert ratio <= 0.6


class _Killed(Exception):
    pass


def test_resume_costs_little(benchmark, tmp_path, monkeypatch, one_thread, make_cell):
    steps = _size(benchmark, 1500, 300)
    cell = make_cell(**BENCH, steps=steps, checkpoint_every=steps // 4)
    save = checkpoints.save
    walls = {"whole": [], "resumed": []}

    def save_then_die(model, folder, state):
        save(model, folder, state)
        if state["steps"] >= steps // 2:
            raise _Killed

    def once():
        start = time.perf_counter()
        train.train(cell, tmp_path / f"whole{time.perf_counter_ns()}")
        walls["whole"].append(time.perf_counter() - start)
        folder = tmp_path / f"cut{time.perf_counter_ns()}"
        start = time.perf_counter()
        monkeypatch.setattr(checkpoints, "save", save_then_die)
        with pytest.raises(_Killed):
            train.train(cell, folder)
        monkeypatch.setattr(checkpoints, "save", save)
        train.train(cell, folder)
        walls["resumed"].append(time.perf_counter() - start)

    benchmark.pedantic(once, rounds=1 if benchmark.disabled else 2, iterations=1)
    ratio = min(walls["resumed"]) / min(walls["whole"])
    benchmark.extra_info["wall_ratio_resumed_over_whole"] = ratio
    print(f"killed + resumed / uninterrupted wall time: {ratio:.3f} (target <= 1.05)")
    if not benchmark.disabled:
        assert ratio <= 1.05


@pytest.mark.timeout(1300)
def test_default_run_within_ten_minutes(benchmark, tmp_path):
    if benchmark.disabled:
        pytest.skip("the default run takes minutes: run with --benchmark-only")
    walls = []

    def run():
        start = time.perf_counter()
        result = subprocess.run(
            [sys.executable, "-m", "snn_bench.run", "--out", str(tmp_path)],
            capture_output=True,
            text=True,
            timeout=1200,
        )
        walls.append(time.perf_counter() - start)
        assert result.returncode == 0, result.stderr[-2000:]

    benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info["default_run_minutes"] = walls[0] / 60
    print(f"default run: {walls[0] / 60:.1f} min (target <= 10)")
    assert walls[0] <= 600
