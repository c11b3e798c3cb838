"""Task metrics from hand-made episodes, and aggregation across seeds."""

from __future__ import annotations

import numpy as np
import pytest
from snn_bench.envs.cot import cost_of_transport

from snn_bench.scoring.metrics import (
    METRIC_NAMES,
    Episode,
    EpisodeRecorder,
    aggregate_seeds,
    cot_summary,
    episode_metrics,
    interquartile_mean,
    mean_final_distance,
    reward_stats,
    success_rate,
)


def episode(ret=0.0, success=None, distance=None, cot=None, power=False) -> Episode:
    return Episode(ret, 10, success, distance, cot, power)


def test_reward_stats():
    stats = reward_stats([1.0, 3.0])
    assert stats == {"mean": 2.0, "std": 1.0, "returns": [1.0, 3.0]}
    with pytest.raises(ValueError, match="at least one"):
        reward_stats([])


def test_success_and_distance_only_where_reported():
    episodes = [episode(success=True, distance=0.1), episode(success=False, distance=0.3)]
    assert success_rate(episodes) == 0.5
    assert mean_final_distance(episodes) == pytest.approx(0.2)
    assert success_rate([episode()]) is None and mean_final_distance([episode()]) is None


def test_recorder_uses_the_last_step_and_cost_of_transport():
    recorder = EpisodeRecorder(dt_s=0.1)
    for step in range(10):
        info = {"power_w": 2.0, "distance_m": 0.05, "total_mass_kg": 4.0}
        if step == 9:
            info.update(is_success=True, distance_to_goal=0.01)
        recorder.record(-1.0, info)
    done = recorder.finish()
    assert (done.episode_return, done.length, done.success) == (-10.0, 10, True)
    assert done.final_distance == 0.01 and done.reports_power
    # 10 steps x 2 W x 0.1 s = 2 J over 0.5 m at 4 kg
    assert done.cot == pytest.approx(2.0 / (4.0 * 9.81 * 0.5))
    assert done.cot == cost_of_transport([2.0] * 10, [0.05] * 10, 4.0, 0.1)


def test_recorder_without_power_or_walking():
    recorder = EpisodeRecorder(dt_s=0.1)
    recorder.record(1.0, {"power_w": 1.0, "distance_m": -0.2, "total_mass_kg": 1.0})
    backwards = recorder.finish()
    assert backwards.reports_power and backwards.cot is None
    recorder = EpisodeRecorder(dt_s=0.1)
    recorder.record(1.0, {})
    assert not recorder.finish().reports_power


def test_cot_summary_over_episodes_that_walked():
    summary = cot_summary([1.0, None, 3.0])
    assert summary == {
        "mean": 2.0,
        "std": 1.0,
        "walked": 2,
        "not_walked": 1,
        "per_episode": [1.0, None, 3.0],
    }
    assert cot_summary([None])["mean"] is None


def test_episode_metrics_keys_are_fixed():
    metrics = episode_metrics([episode(1.0, cot=0.5, power=True), episode(2.0, power=True)])
    assert tuple(metrics) == METRIC_NAMES
    assert metrics["cot"]["walked"] == 1 and metrics["success_rate"] is None
    assert episode_metrics([episode()])["cot"] is None
    with pytest.raises(ValueError, match="at least one episode"):
        episode_metrics([])


def test_interquartile_mean_drops_the_outer_quarters():
    assert interquartile_mean([1.0, 2.0, 3.0, 4.0]) == 2.5
    assert interquartile_mean([0.0, 10.0, 1.0, 2.0, 3.0]) == 2.0
    assert interquartile_mean(np.arange(8.0)) == pytest.approx(3.5)


def test_aggregate_seeds_with_bootstrap_interval():
    values = [10.0, 12.0, 11.0, 30.0, 9.0]
    result = aggregate_seeds(values, n_resamples=2000)
    assert result["n"] == 5 and result["mean"] == pytest.approx(14.4)
    assert result["std"] == pytest.approx(np.std(values, ddof=1))
    assert result["iqm"] == pytest.approx(11.0)
    low, high = result["iqm_ci"]
    assert min(values) <= low <= result["iqm"] <= high <= max(values) and low < high
    assert aggregate_seeds(values, n_resamples=2000) == result  # seeded resampling
    single = aggregate_seeds([3.0])
    assert single["std"] is None and single["iqm_ci"] is None and single["iqm"] == 3.0
    with pytest.raises(ValueError, match="finite"):
        aggregate_seeds([1.0, float("nan")])
