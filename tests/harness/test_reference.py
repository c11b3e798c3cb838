"""The authors' released networks scored through the harness (``snn_bench.harness.released``),
on the real files of the team's reference folder, and the skip when the files are missing."""

from __future__ import annotations

import pytest

from snn_bench.harness import cell_runner, suites
from snn_bench.harness import released as reference
from snn_bench.harness.cell_folder import CellFolder
from snn_bench.storage import read_json

# The fields, beside agent and env, of a scored cell (``make_cell``, tests/conftest.py).
SCORED = {
    "seed": 0,
    "budget": "short",
    "steps": 50_000,
    "eval_episodes": 1,
    "eval_interval": 5000,
    "checkpoint_every": 5000,
}


def _need(agent: str) -> None:
    files = [reference.reference_dir() / f for f in reference.RELEASED_AGENTS[agent].files]
    if not all(f.is_file() for f in files):
        pytest.skip(f"the authors' files are not here: {files}")


@pytest.mark.slow
def test_published_popsan_scores_over_9000_on_halfcheetah_over_3_seeds(
    tmp_path, one_thread, make_cell
):
    """Tang et al. (CoRL 2020) report about 10,000 for TD3-PopSAN on HalfCheetah-v3; their
    released actor, scored by the harness (deterministic, 1 episode per seed, 3 seeds), makes
    more than 9,000 in every seed, untrained here (0 steps), with energy per inference."""
    _need("published-popsan-td3")
    for seed in range(3):
        folder = tmp_path / f"s{seed}"
        metrics = cell_runner.run_cell(
            make_cell(
                "published-popsan-td3", "SnnBench/HalfCheetah-v0", **{**SCORED, "seed": seed}
            ).to_dict(),
            str(folder),
        )
        assert metrics["steps"] == 0
        assert metrics["scores"]["reward"]["mean"] >= 9000, seed
        assert metrics["scores"]["energy"]["loihi"] > 0
        assert metrics["spiking"] and (folder / "actor.nir").exists()
        assert read_json(folder / "trace.json")["pca"]["encoded"]["components"]


@pytest.mark.slow
def test_published_sddpg_reaches_more_goals_than_their_ddpg(tmp_path, one_thread, make_cell):
    """Both released navigation actors on all 200 fixed pairs of the test world, the authors'
    own evaluation world (in order, the ``eval_pairs`` rule). Tang et al. (IROS 2020) recorded
    SDDPG 198 and DDPG 184 in Gazebo; their world ranks them the same way here, so this checks
    SDDPG >= 190 and strictly more than DDPG."""
    rates = {}
    for agent in ("published-sddpg", "published-ddpg-nav"):
        _need(agent)
        fields = {**SCORED, "eval_episodes": 200, "eval_pairs": True}
        cell = make_cell(agent, "SnnBench/MaplessNav-Test-v0", **fields)
        metrics = cell_runner.run_cell(cell.to_dict(), str(tmp_path / agent))
        rates[agent] = metrics["scores"]["success_rate"]
        assert metrics["scores"]["energy"]
    assert rates["published-sddpg"] * 200 >= 190
    assert rates["published-sddpg"] > rates["published-ddpg-nav"]


def test_missing_weights_skip_the_cell_and_name_the_paths(tmp_path, monkeypatch, make_cell):
    monkeypatch.setenv(reference.REFERENCE_ENV, str(tmp_path / "nowhere"))
    cell = make_cell("published-ddpg-nav", "SnnBench/MaplessNav-Test-v0", **SCORED)
    assert cell_runner.run_cell(cell.to_dict(), str(tmp_path / "cell")) is None
    reason = read_json(tmp_path / "cell" / CellFolder.SKIPPED)["reason"]
    assert str(tmp_path / "nowhere" / "sddpg-navigation" / "ddpg.pt") in reason
    assert reference.REFERENCE_ENV in reason


def test_published_agents_take_no_overrides(make_cell):
    fields = {**SCORED, "agent_overrides": {"gamma": 0.9}}
    cell = make_cell("published-sddpg", "SnnBench/MaplessNav-Test-v0", **fields)
    with pytest.raises(suites.ConfigError, match="takes no overrides"):
        suites.check_cells([cell])
