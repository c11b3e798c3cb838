"""One cell: chunked training with checkpoints, exact resume, scoring and the cell's files."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from snn_bench.harness import cell_runner, checkpoints
from snn_bench.harness import training as train
from snn_bench.harness.cell_folder import CellFolder
from snn_bench.storage import read_json


class _Killed(Exception):
    """Stands in for a kill right after a checkpoint was written."""


def _weights(model) -> dict[str, np.ndarray]:
    return {k: v.detach().numpy().copy() for k, v in model.policy.state_dict().items()}


def _monitor_rows(folder) -> list[list[str]]:
    rows = []
    for path in sorted(folder.glob("train_*.monitor.csv")):
        lines = path.read_text().splitlines()[2:]
        rows += [line.split(",")[:2] for line in lines]  # reward, length (not the wall time)
    return rows


# The fields of each case's cell (``make_cell``'s, tests/conftest.py).
CASES = {
    "sddpg (off-policy, spiking, stochastic input)": {
        "agent": "sddpg",
        "agent_overrides": {"learning_starts": 50},
    },
    "popsan-td3 (VecNormalize, policy delay)": {
        "agent": "popsan-td3",
        "env_id": "SnnBench/Hopper-v0",
        "agent_overrides": {"learning_starts": 50, "batch_size": 32},
    },
    "ppo (on-policy rollouts, 2 envs)": {
        "agent": "ppo",
        "agent_overrides": {"n_envs": 2, "n_steps": 50, "batch_size": 50, "n_epochs": 2},
    },
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_resumed_cell_equals_an_uninterrupted_one(
    name, tmp_path, monkeypatch, one_thread, make_cell
):
    """Weights, learning curve, monitor rows and step count after a kill at the second
    checkpoint and a resume equal those of an uninterrupted run of the same cell."""
    cell = make_cell(**CASES[name])
    whole, whole_state = train.train(cell, tmp_path / "whole")
    save = checkpoints.save
    calls = []

    def save_then_die(model, folder, state):
        save(model, folder, state)
        calls.append(state["steps"])
        if len(calls) == 2:
            raise _Killed

    monkeypatch.setattr(checkpoints, "save", save_then_die)
    with pytest.raises(_Killed):
        train.train(cell, tmp_path / "cut")
    monkeypatch.setattr(checkpoints, "save", save)
    assert read_json(tmp_path / "cut" / "checkpoint" / "state.json")["steps"] == calls[1]
    resumed, state = train.train(cell, tmp_path / "cut")
    assert state["steps"] == whole_state["steps"] == resumed.num_timesteps
    assert state["curve"] == whole_state["curve"]
    assert _monitor_rows(tmp_path / "cut") == _monitor_rows(tmp_path / "whole")
    a, b = _weights(whole), _weights(resumed)
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_on_policy_steps_round_up_to_whole_rollouts(tmp_path, one_thread, make_cell):
    cell = make_cell(
        "ppo",
        steps=130,
        checkpoint_every=60,
        eval_interval=1000,
        agent_overrides={"n_envs": 2, "n_steps": 25, "batch_size": 50, "n_epochs": 1},
    )
    model, state = train.train(cell, tmp_path)
    assert state["steps"] == model.num_timesteps == 150  # 3 rollouts of 2 x 25
    assert len(state["curve"]["steps"]) == 1  # the final evaluation only


def test_max_episodes_stops_training(tmp_path, one_thread, make_cell):
    cell = make_cell(
        "ddpg-nav", steps=5000, max_episodes=2, eval_interval=5000, checkpoint_every=5000
    )
    model, state = train.train(cell, tmp_path)
    assert state["episodes"] == 2
    assert model.num_timesteps < 5000
    assert state["curve"]["steps"] == [state["steps"]]


def test_run_cell_writes_every_file_and_scores_the_hexapod(tmp_path, one_thread, make_cell):
    cell = make_cell(
        "popsan-ppo",
        env_id="SnnBench/Hexapod-v0",
        env_kwargs={"alpha": 0.8},
        steps=100,
        agent_overrides={"n_envs": 1, "n_steps": 100, "batch_size": 50, "n_epochs": 1},
    )
    metrics = cell_runner.run_cell(cell.to_dict(), str(tmp_path))
    names = {p.name for p in tmp_path.iterdir()}
    expected = {"cell.json", "config.json", "metrics.json", "learning_curve.json", "model.zip"}
    expected |= {"model.zip.vecnormalize.pkl", "train_0.monitor.csv", "trace.json", "actor.nir"}
    assert expected <= names
    assert json.loads((tmp_path / "metrics.json").read_text()) == metrics
    scores = metrics["scores"]
    returns = scores["reward"]["returns"]
    rws = scores["reward_without_survival"]["per_episode"]
    lengths = scores["episode_length"]["lengths"]
    # survival is 1 per step standing: the return minus it is the rest of the reward
    assert rws == pytest.approx([r - n for r, n in zip(returns, lengths, strict=True)], abs=1e-6)
    assert scores["walked"]["per_episode"] == [
        d >= scores["walked"]["min_distance_m"] for d in scores["walked"]["distance_m"]
    ]
    walked = scores["walked"]["per_episode"]
    assert scores["cot"]["walked"] == sum(walked)  # CoT only over episodes that walked
    assert scores["cot"]["per_episode"] == [
        c if w else None for c, w in zip(scores["cot"]["per_episode"], walked, strict=True)
    ]
    assert scores["paper_cot"]["walked"] == sum(walked)  # the paper's formula, same episodes
    assert len(scores["paper_cot"]["per_episode"]) == len(walked)
    assert scores["energy"]["loihi"] > 0 and scores["ops"]["synops"] > 0
    assert "reward_change" in scores["quantized_8bit"]
    config = read_json(tmp_path / "config.json")
    assert config["versions"]["torch"] == torch.__version__
    assert config["hyperparameters"]["n_steps"] == 100
    trace = read_json(tmp_path / "trace.json")
    assert len(trace["com"]["height_m"]) == trace["steps"] > 0
    for part in ("raw", "untrained", "encoded"):
        assert len(trace["pca"][part]["components"]) == trace["steps"]
    assert (tmp_path / "trace.json").stat().st_size < 1_000_000
    assert metrics["peak_rss_mb"] > 0 and metrics["train_steps_per_s"] > 0


def test_pair_worlds_play_their_pairs_in_order(make_cell):
    from snn_bench.harness.evaluation_env import eval_env

    env = eval_env(make_cell("ddpg-nav", env_id="SnnBench/MaplessNav-Test-v0", eval_pairs=True))
    pairs = []
    for seed in range(3):
        _, info = env.reset(seed=seed)
        pairs.append(info["pair"])
    assert pairs == [0, 1, 2]


def test_progress_rate_follows_the_current_phase(tmp_path, monkeypatch, make_cell):
    """``progress.json``'s steps/s is the rate over the last ``RATE_WINDOW_S`` seconds: after a
    fast phase (1,000 steps/s for 60 s) and a slow one (10 steps/s for 60 s) it reads 10, not
    the cell's average (505), so the ETA shown follows the learning phase."""
    clock = {"now": 0.0}
    monkeypatch.setattr(train.time, "perf_counter", lambda: clock["now"])
    cell = make_cell("ddpg-nav")
    callback = train._Progress(CellFolder(tmp_path), {"episodes": 0, "curve": {"mean": []}}, cell)
    callback.locals = {}
    steps = 0
    for rate in (1000, 10):
        for _ in range(int(60 / train.PROGRESS_EVERY_S)):
            clock["now"] += train.PROGRESS_EVERY_S
            steps += int(rate * train.PROGRESS_EVERY_S)
            callback.num_timesteps = steps
            callback._on_step()
    progress = read_json(tmp_path / "progress.json")
    assert progress["steps"] == steps == 60600
    assert progress["steps_per_s"] == pytest.approx(10, rel=0.05)
