"""The run table's DNN/SNN energy ratio pairs each spiking entry with its own DNN twin."""

from __future__ import annotations

import pytest

from snn_bench.boards.twins import energy_ratio


def _entry(algorithm, spiking, dense_macs, timesteps, joules, env_kwargs=None, budget="short"):
    return {
        "env_id": "SnnBench/ArmReachDense-v0",
        "env_kwargs": env_kwargs or {"proximity": 0.2},
        "budget": budget,
        "algorithm": algorithm,
        "spiking": spiking,
        "ops": {"dense_macs": dense_macs, "timesteps": timesteps},
        "energy": {"loihi": joules} if spiking else {"cpu": joules},
    }


# The arm-reach paper's two sizes: one hidden layer of 128 (1,920 MACs) and 128-128 (18,304).
MLP_SMALL = _entry("TD3", False, 1920, 1, 16e-6)
MLP_LARGE = _entry("TD3", False, 18304, 1, 160e-6)
A2C_LARGE = _entry("A2C", False, 18304, 1, 999e-6)


@pytest.mark.parametrize("order", [1, -1])
def test_each_spiking_size_pairs_with_the_dnn_of_its_size_whatever_the_row_order(order):
    large_t8 = _entry("TD3", True, 18304 * 8, 8, 1e-6)
    small_t16 = _entry("TD3", True, 1920 * 16, 16, 1e-7)
    rows = [A2C_LARGE, MLP_SMALL, MLP_LARGE, large_t8, small_t16][::order]
    assert energy_ratio(large_t8, rows) == pytest.approx(160.0)
    assert energy_ratio(small_t16, rows) == pytest.approx(160.0)


def test_same_algorithm_first_then_any_dnn_on_the_env_else_none():
    spiking = _entry("TD3", True, 18304 * 5, 5, 1e-6)
    assert energy_ratio(spiking, [A2C_LARGE, MLP_SMALL]) == pytest.approx(16.0)
    no_td3 = [A2C_LARGE, _entry("SAC", False, 1920, 1, 16e-6)]
    assert energy_ratio(spiking, no_td3) == pytest.approx(999.0)
    elsewhere = _entry("TD3", False, 18304, 1, 160e-6, env_kwargs={"proximity": 0.05})
    assert energy_ratio(spiking, [elsewhere]) is None
    assert energy_ratio(MLP_LARGE, [MLP_LARGE]) is None


def test_the_twin_is_trained_for_the_same_budget():
    short = _entry("TD3", True, 18304 * 5, 5, 1e-6)
    longer = _entry("TD3", True, 18304 * 5, 5, 2e-6, budget="paper-200k")
    dnn_long = _entry("TD3", False, 18304, 1, 320e-6, budget="paper-200k")
    rows = [MLP_LARGE, dnn_long, short, longer]
    assert energy_ratio(short, rows) == pytest.approx(160.0)
    assert energy_ratio(longer, rows) == pytest.approx(160.0)
    assert energy_ratio(short, [dnn_long]) is None
