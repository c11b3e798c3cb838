"""Speed of ``SnnBench/Hexapod-v0``'s ``env.step`` against the raw physics it runs.

Target: ``env.step`` of the env as ``gym.make`` returns it takes at most 1.25 x the time of its
4 raw ``mujoco.mj_step`` calls on the same model (the hexapod issue's target for the authors'
robot; the quality table's is 1.3 x; Gymnasium's Ant-v5 about 1.3-1.6 x).

Both sides run the same trajectory: 100 steps of the same seeded random actions from the env's
reset state; the raw side writes each action, already rescaled to the actuators' ``ctrlrange``
as the env does (the rescale is the env's cost), into ``data.ctrl`` and calls
``mujoco.mj_step(model, data, 4)`` on a private ``MjData`` of the env's model. The ratio is
the best of many interleaved blocks of each, so that noise from other processes on a shared
machine cancels; it is recorded in ``extra_info`` (with Ant-v5's ratio, measured the same way,
for reference) and asserted when benchmarks run (``pytest tests/benchmarks --benchmark-only``).
The two benchmarks of group ``hexapod-step`` show the two sides in pytest-benchmark's table.

A twin doing only the unavoidable work, dm_control's ``legacy_step`` (``mj_step2``, 3
``mj_step``, ``mj_step1``, so that the sensors are current, as the authors' observation needs)
and building the observation, is recorded beside it (``twin_ratio``). Measured (AMD EPYC, AVX2
only, no AMX or AVX512-BF16, 2026-12-20, other work paused): ``env.step`` 1.17 x (121.6 vs
103.7 us, three runs alike; 1.04 x in one ``--benchmark-only`` run), the twin 1.07 x, Ant-v5
1.60 x. Before the step's reads after the physics were compiled into one kernel
(``snn_bench.envs._walking_kernels``) it was 1.48 x (158 vs 107 us).
"""

from __future__ import annotations

import time

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import snn_bench  # noqa: F401  (registers the ids)

TARGET_RATIO = 1.25
STEPS = 100
BLOCKS = 30


class _SideBySide:
    """A ``gym.make``'d MuJoCo env and a private ``MjData`` of its model, fed the same actions."""

    def __init__(self, env_id: str):
        self.env = gym.make(env_id)
        self.env.reset(seed=0)
        unwrapped = self.env.unwrapped
        physics = getattr(unwrapped, "physics", None)
        if physics is not None:  # the hexapod: dm_control physics, 4 physics steps per action
            self.model, env_data = physics.model.ptr, physics.data.ptr
            self.substeps = 4
        else:  # a Gymnasium MujocoEnv
            self.model, env_data = unwrapped.model, unwrapped.data
            self.substeps = unwrapped.frame_skip
        self.start = (env_data.qpos.copy(), env_data.qvel.copy())
        self.data = mujoco.MjData(self.model)
        shape = (STEPS, *self.env.action_space.shape)
        self.actions = list(np.random.default_rng(0).uniform(-1.0, 1.0, shape).astype(np.float32))
        to_ctrl = getattr(unwrapped, "to_ctrl", None)  # the hexapod's servo-range rescale
        self.ctrls = [to_ctrl(a) for a in self.actions] if to_ctrl else self.actions

    def reset_env(self) -> None:
        self.env.reset(seed=0)

    def env_steps(self) -> None:
        step = self.env.step
        for action in self.actions:
            step(action)

    def reset_raw(self) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:], self.data.qvel[:] = self.start
        mujoco.mj_forward(self.model, self.data)

    def raw_steps(self) -> None:
        model, data, ctrl, substeps = self.model, self.data, self.data.ctrl, self.substeps
        for action in self.ctrls:
            ctrl[:] = action
            mujoco.mj_step(model, data, substeps)

    def twin_steps(self) -> None:
        """The unavoidable work of a step: dm_control's legacy step and the observation."""
        readout = self.env.unwrapped._readout
        model, data, ctrl = self.model, self.env.unwrapped._data, self.env.unwrapped._data.ctrl
        for action in self.ctrls:
            ctrl[:] = action
            mujoco.mj_step2(model, data)
            mujoco.mj_step(model, data, self.substeps - 1)
            mujoco.mj_step1(model, data)
            readout.observation()

    def twin_ratio(self, blocks: int) -> float:
        """Best-of-``blocks`` :meth:`twin_steps` over best-of-``blocks`` raw steps."""
        best_twin, best_raw = self._interleaved(self.twin_steps, blocks)
        return best_twin / best_raw

    def ratio(self, blocks: int) -> tuple[float, float, float]:
        """``(env_us, raw_us, env / raw)`` per step, best of ``blocks`` interleaved blocks."""
        best_env, best_raw = self._interleaved(self.env_steps, blocks)
        return best_env / STEPS * 1e6, best_raw / STEPS * 1e6, best_env / best_raw

    def _interleaved(self, steps, blocks: int) -> tuple[float, float]:
        """The best seconds of ``steps`` (from the env's reset) and of the raw steps, over
        ``blocks`` interleaved blocks of each."""
        best_side = best_raw = float("inf")
        for _ in range(blocks):
            self.reset_env()
            start = time.perf_counter()
            steps()
            best_side = min(best_side, time.perf_counter() - start)
            self.reset_raw()
            start = time.perf_counter()
            self.raw_steps()
            best_raw = min(best_raw, time.perf_counter() - start)
        return best_side, best_raw


@pytest.fixture(scope="module")
def hexapod() -> _SideBySide:
    return _SideBySide("SnnBench/Hexapod-v0")


@pytest.mark.benchmark(group="hexapod-step")
def test_raw_four_mj_steps(benchmark, hexapod):
    """100 x (write ctrl, ``mj_step(model, data, 4)``): the baseline of the ratio."""
    benchmark.pedantic(hexapod.raw_steps, setup=hexapod.reset_raw, rounds=BLOCKS)


@pytest.mark.benchmark(group="hexapod-step")
def test_hexapod_env_step(benchmark, hexapod):
    """100 x ``env.step`` of ``gym.make("SnnBench/Hexapod-v0")``; target <= 1.25 x the raw."""
    benchmark.pedantic(hexapod.env_steps, setup=hexapod.reset_env, rounds=BLOCKS)
    env_us, raw_us, ratio = hexapod.ratio(2 if benchmark.disabled else BLOCKS)
    benchmark.extra_info.update(
        env_step_us=env_us, raw_4_mj_step_us=raw_us, ratio=ratio, target_ratio=TARGET_RATIO
    )
    if benchmark.disabled:
        return
    benchmark.extra_info["ant_v5_ratio"] = _SideBySide("Ant-v5").ratio(BLOCKS)[2]
    benchmark.extra_info["twin_ratio"] = hexapod.twin_ratio(BLOCKS)
    assert ratio <= TARGET_RATIO, (
        f"Hexapod env.step {env_us:.1f} us is {ratio:.2f} x its 4 raw mj_step ({raw_us:.1f} us)"
    )
