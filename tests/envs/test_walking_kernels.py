"""The compiled per-step reads (``snn_bench.envs._walking_kernels``) compute what their
docstrings' NumPy expressions compute, on random inputs, including the edge cases the step
relies on (NaN actions write nothing, a blow-up clears the warnings and skips the scalars)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium import spaces
from snn_bench.envs import _walking_kernels as kernels
from snn_bench.envs._common import validate_action
from snn_bench.envs.walking import forward_progress

RNG = np.random.default_rng(0)


def _hand_progress(x0, y0, hx0, hy0, x1, y1, hx1, hy1) -> float:
    dx, dy = x1 - x0, y1 - y0

    def along(hx, hy):
        norm = math.hypot(hx, hy)
        return (dx * hx + dy * hy) / norm if norm > 1e-6 else 0.0

    return 0.5 * (along(hx0, hy0) + along(hx1, hy1))


def test_progress_is_the_mean_displacement_along_both_headings():
    for _ in range(50):
        pose = tuple(RNG.normal(size=8))
        assert kernels.progress(*pose) == pytest.approx(_hand_progress(*pose), rel=1e-12)
    assert forward_progress((0.0, 0.0, 1.0, 0.0), (2.0, 5.0, 0.0, 1.0)) == pytest.approx(3.5)
    assert forward_progress((0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)) == 0.0


def _ctrl_inputs(action):
    space = spaces.Box(-1.0, 1.0, (action.size,), np.float32)
    mid, half = RNG.normal(size=action.size), RNG.uniform(0.1, 1.0, action.size)
    xpos, xmat = RNG.normal(size=3), RNG.normal(size=9)
    return space, mid, half, xpos, xmat


def test_set_ctrl_clips_counts_and_rescales_as_validate_action_and_numpy():
    action = RNG.uniform(-2.0, 2.0, 18).astype(np.float32)
    space, mid, half, xpos, xmat = _ctrl_inputs(action)
    ctrl, start = np.zeros(18), np.zeros(4)
    n = kernels.set_ctrl(action, space.low, space.high, mid, half, ctrl, xpos, xmat, start)
    clipped, expected_n = validate_action("test", action, space)
    assert n == expected_n > 0
    np.testing.assert_array_equal(ctrl, mid + half * clipped.astype(np.float64))
    np.testing.assert_array_equal(start, [xpos[0], xpos[1], xmat[0], xmat[3]])


def test_set_ctrl_refuses_a_non_finite_action_and_writes_nothing():
    for bad in (np.nan, np.inf, -np.inf):
        action = np.zeros(18, dtype=np.float32)
        action[5] = bad
        space, mid, half, xpos, xmat = _ctrl_inputs(action)
        ctrl, start = np.full(18, 7.0), np.full(4, 7.0)
        n = kernels.set_ctrl(action, space.low, space.high, mid, half, ctrl, xpos, xmat, start)
        assert n == -1 and np.all(ctrl == 7.0) and np.all(start == 7.0)


def _sources():
    return [RNG.normal(scale=50.0, size=size) for size in (31, 30, 18, 105, 9)]


PLAN = np.array(
    [
        (kernels.QPOS, 7, 24, 0),
        (kernels.QVEL, 6, 24, 0),
        (kernels.ACT, 0, 18, 0),
        (kernels.SENSORDATA, 0, 3, 0),
        (kernels.XMAT, 8, 1, 0),
        (kernels.SENSORDATA, 3, 6, 0),
        (kernels.SENSORDATA, 40, 36, 1),
    ],
    dtype=np.int64,
)


def _numpy_observation(sources) -> np.ndarray:
    parts = []
    for source, start, length, asinh in PLAN:
        values = sources[source][start : start + length]
        parts.append(np.arcsinh(values) if asinh else values)
    return np.concatenate(parts).astype(np.float32)


def test_fill_observation_equals_the_numpy_gather_bit_for_bit():
    sources = _sources()
    obs = np.empty(112, dtype=np.float32)
    assert kernels.fill_observation(PLAN, *sources, obs)
    np.testing.assert_array_equal(obs, _numpy_observation(sources))
    sources[1][10] = 1e300  # finite in float64, infinite as float32
    assert not kernels.fill_observation(PLAN, *sources, obs)
    sources[1][10] = np.nan
    assert not kernels.fill_observation(PLAN, *sources, obs)


def _step_inputs():
    qpos, qvel, act, sensordata, xmat = _sources()
    xpos = RNG.normal(size=3)
    force, velocity, ctrl = (RNG.normal(size=18) for _ in range(3))
    torques = RNG.choice(105, 24, replace=False).astype(np.int64)
    dofs = RNG.choice(30, 24, replace=False).astype(np.int64)
    start = RNG.normal(size=4)
    return [qpos, qvel, act, sensordata, xpos, xmat, force, velocity, ctrl, torques, dofs, start]


def _read(inputs, warnings):
    qpos, qvel, act, sensordata, xpos, xmat, force, velocity, ctrl, torques, dofs, start = inputs
    obs, out = np.empty(112, dtype=np.float32), np.full(kernels.N_OUT, -99.0)
    unstable = kernels.read_step(
        PLAN, qpos, qvel, act, sensordata, xpos, xmat, force, velocity, ctrl, warnings,
        torques, dofs, start, obs, out,
    )  # fmt: skip
    return unstable, obs, out


def test_read_step_scalars_equal_their_numpy_expressions():
    inputs = _step_inputs()
    qpos, qvel, act, sensordata, xpos, xmat, force, velocity, ctrl, torques, dofs, start = inputs
    unstable, obs, out = _read(inputs, np.zeros(3, dtype=np.int32))
    assert not unstable
    np.testing.assert_array_equal(obs, _numpy_observation([qpos, qvel, act, sensordata, xmat]))
    end = (xpos[0], xpos[1], xmat[0], xmat[3])
    assert out[kernels.DISTANCE] == pytest.approx(_hand_progress(*start, *end), rel=1e-12)
    assert out[kernels.UPRIGHT] == xmat[8]
    expected_power = np.sum(np.abs(force) * np.abs(velocity))
    assert out[kernels.POWER] == pytest.approx(expected_power, rel=1e-12)
    expected_energy = np.sum(np.abs(sensordata[torques]) * np.abs(qvel[dofs]))
    assert out[kernels.PAPER_ENERGY] == pytest.approx(expected_energy, rel=1e-12)
    assert out[kernels.CTRL_SQUARED] == pytest.approx(float(ctrl @ ctrl), rel=1e-12)
    assert kernels.squared_sum(ctrl) == out[kernels.CTRL_SQUARED]


def test_read_step_reports_a_blow_up_clears_the_warnings_and_skips_the_scalars():
    inputs = _step_inputs()
    warnings = np.array([0, 2, 0], dtype=np.int32)
    unstable, _, out = _read(inputs, warnings)
    assert unstable and np.all(warnings == 0) and np.all(out == -99.0)
    inputs[3][41] = np.inf  # a toe sensor, read through arcsinh
    unstable, obs, out = _read(inputs, warnings)
    assert unstable and not np.all(np.isfinite(obs)) and np.all(out == -99.0)
