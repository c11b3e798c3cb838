"""The authors' released networks scored through the harness (``snn_bench.harness.released``),
on the real files of the team's reference folder, and the skip when the files are missing."""

from __future__ import annotations

import pytest

from snn_bench.harness import cell_runner, suites
from snn_bench.harness import released as reference
from snn_bench.harness.cell_folder import CellFolder
from snn_bench.storage import read_json


def _cell(agent: str, env_id: str, seed: int = 0, **changes) -> suites.Cell:
    data = {
        "suite": "test",
        "env_id": env_id,
        "env_kwargs": {},
        "agent": agent,
        "label": agent,
        "agent_overrides": {},
        "seed": seed,
        "budget": "short",
        "steps": 50_000,
        "eval_episodes": 1,
        "eval_interval": 5000,
        "eval_curve_episodes": 1,
        "checkpoint_every": 5000,
        **changes,
    }
    return suites.Cell.from_dict(data)


def _need(agent: str) -> None:
    files = [reference.reference_dir() / f for f in reference.RELEASED_AGENTS[agent].files]
    if not all(f.is_file() for f in files):
        pytest.skip(f"the authors' files are not here: {files}")


@pytest.mark.slow
def test_published_popsan_scores_over_9000_on_halfcheetah_over_3_seeds(tmp_path, one_thread):
    """Tang et al. (CoRL 2020) report about 10,000 for TD3-PopSAN on HalfCheetah-v3; their
    released actor, scored by the harness (deterministic, 1 episode per seed, 3 seeds), makes
    more than 9,000 in every seed, untrained here (0 steps), with energy per inference."""
    _need("published-popsan-td3")
    for seed in range(3):
        folder = tmp_path / f"s{seed}"
        metrics = cell_runner.run_cell(
            _cell("published-popsan-td3", "SnnBench/HalfCheetah-v0", seed).to_dict(), str(folder)
        )
        assert metrics["steps"] == 0
        assert metrics["scores"]["reward"]["mean"] >= 9000, seed
        assert metrics["scores"]["energy"]["loihi"] > 0
        assert metrics["spiking"] and (folder / "actor.nir").exists()
        assert read_json(folder / "trace.json")["pca"]["encoded"]["components"]


@pytest.mark.slow
def test_published_sddpg_reaches_more_goals_than_their_ddpg(tmp_path, one_thread):
    """Both released navigation actors on all 200 fixed pairs of the test world, the authors'
    own evaluation world (in order, the ``eval_pairs`` rule). Tang et al. (IROS 2020) recorded
    SDDPG 198 and DDPG 184 in Gazebo; their world ranks them the same way here, so this checks
    SDDPG >= 190 and strictly more than DDPG."""
    rates = {}
    for agent in ("published-sddpg", "published-ddpg-nav"):
        _need(agent)
        cell = _cell(agent, "SnnBench/MaplessNav-Test-v0", eval_episodes=200, eval_pairs=True)
        metrics = cell_runner.run_cell(cell.to_dict(), str(tmp_path / agent))
        rates[agent] = metrics["scores"]["success_rate"]
        assert metrics["scores"]["energy"]
    assert rates["published-sddpg"] * 200 >= 190
    assert rates["published-sddpg"] > rates["published-ddpg-nav"]


def test_missing_weights_skip_the_cell_and_name_the_paths(tmp_path, monkeypatch):
    monkeypatch.setenv(reference.REFERENCE_ENV, str(tmp_path / "nowhere"))
    cell = _cell("published-ddpg-nav", "SnnBench/MaplessNav-Test-v0")
    assert cell_runner.run_cell(cell.to_dict(), str(tmp_path / "cell")) is None
    reason = read_json(tmp_path / "cell" / CellFolder.SKIPPED)["reason"]
    assert str(tmp_path / "nowhere" / "sddpg-navigation" / "ddpg.pt") in reason
    assert reference.REFERENCE_ENV in reason


def test_published_agents_take_no_overrides():
    cell = _cell("published-sddpg", "SnnBench/MaplessNav-Test-v0", agent_overrides={"gamma": 0.9})
    with pytest.raises(suites.ConfigError, match="takes no overrides"):
        suites.check_cells([cell])
