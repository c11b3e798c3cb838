"""``cost_of_transport`` against hand-computed values, and its input validation.

The CoT of real trajectories, computed independently from MuJoCo's data, is tested with each
env (tests/envs/test_hexapod.py, tests/envs/test_locomotion.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from snn_bench.envs.cot import cost_of_transport


def test_hand_computed_value():
    # 3 steps of 0.5 s at 10, 20, 30 W: 30 J; 4 kg; 0.25 + 0.5 + 0.75 = 1.5 m forward.
    cot = cost_of_transport([10.0, 20.0, 30.0], [0.25, 0.5, 0.75], 4.0, 0.5)
    assert cot == pytest.approx(30.0 / (4.0 * 9.81 * 1.5), rel=1e-15)


def test_backward_steps_count_against_the_distance_and_g_is_a_parameter():
    cot = cost_of_transport(np.array([1.0, 1.0]), np.array([0.3, -0.1]), 2.0, 0.1, g=1.62)
    assert cot == pytest.approx(0.2 / (2.0 * 1.62 * 0.2), rel=1e-12)


@pytest.mark.parametrize("distance", [[0.0, 0.0], [0.1, -0.1], [-0.2, 0.05], []])
def test_no_forward_motion_is_none_not_infinity(distance):
    power = [5.0] * len(distance)
    assert cost_of_transport(power, distance, 3.9, 0.02) is None


def test_min_distance_m_is_the_threshold_of_an_undefined_cot():
    power, distance = [2.0, 2.0], [0.3, 0.2]
    assert cost_of_transport(power, distance, 1.0, 0.5, min_distance_m=0.5) is None
    cot = cost_of_transport(power, distance, 1.0, 0.5, min_distance_m=0.49)
    assert cot == pytest.approx(2.0 / (9.81 * 0.5), rel=1e-12)


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "1", True])
def test_bad_min_distance_m_raises(bad):
    with pytest.raises(ValueError, match="min_distance_m"):
        cost_of_transport([1.0], [1.0], 1.0, 0.02, min_distance_m=bad)


@pytest.mark.parametrize(
    ("power", "distance", "mass", "dt", "g", "message"),
    [
        ([1.0, 2.0], [0.1], 1.0, 0.02, 9.81, "one value per step"),
        ([1.0, math.nan], [0.1, 0.1], 1.0, 0.02, 9.81, "power_w holds non-finite"),
        ([1.0, 1.0], [0.1, math.inf], 1.0, 0.02, 9.81, "distance_m holds non-finite"),
        ([1.0, -1.0], [0.1, 0.1], 1.0, 0.02, 9.81, "power_w must be >= 0"),
        ([[1.0]], [[0.1]], 1.0, 0.02, 9.81, "1-D"),
        (["a"], [0.1], 1.0, 0.02, 9.81, "sequence of numbers"),
        ([1.0], [0.1], 0.0, 0.02, 9.81, "total_mass_kg"),
        ([1.0], [0.1], math.nan, 0.02, 9.81, "total_mass_kg"),
        ([1.0], [0.1], 1.0, -0.02, 9.81, "dt_s"),
        ([1.0], [0.1], 1.0, math.inf, 9.81, "dt_s"),
        ([1.0], [0.1], 1.0, "0.02", 9.81, "dt_s"),
        ([1.0], [0.1], 1.0, 0.02, 0.0, "g must"),
    ],
)
def test_bad_input_raises_a_clear_value_error(power, distance, mass, dt, g, message):
    with pytest.raises(ValueError, match=message):
        cost_of_transport(power, distance, mass, dt, g=g)
