"""Reaches per second of ``SnnBench/ArmReachDense-v0`` (default kinematic motion) next to a bare
PyBullet loop of the same motion, in the same run.

Targets (``shared/spec/quality.md``): at least 5,000 reaches/s on one core (asserted as such),
and, since absolute speed drifts on shared machines, the same target as a ratio: a bare
PyBullet loop of the motion ran about 12,000 reaches/s, so env / bare >= 0.42, measured side by
side.
Both loops take the same seeded random actions. The bare loop is the PyBullet work one reach
cannot do without: 8 substeps along the straight joint-space line, each placing joints 1-3
(``resetJointStatesMultiDof``) and asking for the arm-table closest points, stopping at the
first crossing and putting the arm back, then reading the effector. The env does that plus
action validation, rewards, observation, info, ``gym.make``'s wrappers and a goal draw at every
reset. ``pytest tests/benchmarks --benchmark-only`` shows both, in the group ``arm-reach``, per
round of the same number of reaches; ``test_arm_reach_speed`` records the ratio in
``extra_info``.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
import pybullet as p
from snn_bench.envs.arm_reach import ARM_URDF, BASE_POSITION, TABLE_URDF

REACHES = 2000
SMOKE_REACHES = 40
REPEATS = 5
SUBSTEPS = 8
TARGET_REACHES_PER_S = 5000
TARGET_RATIO = TARGET_REACHES_PER_S / 12000
LOW = np.array([-np.pi / 2, -np.pi / 2, 0.0])
HIGH = np.array([np.pi / 2, 0.0, np.pi])


def _actions(n: int) -> np.ndarray:
    return np.random.default_rng(0).uniform(-1.0, 1.0, size=(n, 3)).astype(np.float32)


class BareReachLoop:
    """The arm and table in a PyBullet client of their own, moved with bare API calls."""

    def __init__(self):
        self.client = p.connect(p.DIRECT)
        self.arm = p.loadURDF(
            str(ARM_URDF), BASE_POSITION, useFixedBase=True, physicsClientId=self.client
        )
        self.table = p.loadURDF(str(TABLE_URDF), useFixedBase=True, physicsClientId=self.client)

    def run(self, targets: list[list[float]]) -> int:
        """Reach every target in turn; returns how many reaches crossed the table."""
        arm, table, client = self.arm, self.table, self.client
        joints = (0, 1, 2)
        q = [0.0, 0.0, 0.0]
        crossed = 0
        for target in targets:
            clear = True
            for k in range(1, SUBSTEPS + 1):
                f = k / SUBSTEPS
                pose = [[a + f * (b - a)] for a, b in zip(q, target, strict=True)]
                p.resetJointStatesMultiDof(arm, joints, pose, physicsClientId=client)
                if p.getClosestPoints(arm, table, 0.0, physicsClientId=client):
                    clear = False
                    break
            if clear:
                q = target
            else:
                crossed += 1
                p.resetJointStatesMultiDof(arm, joints, [[a] for a in q], physicsClientId=client)
            p.getLinkState(arm, 6, physicsClientId=client)
        return crossed

    def close(self) -> None:
        p.disconnect(physicsClientId=self.client)


def _targets(actions: np.ndarray) -> list[list[float]]:
    return (LOW + (actions.astype(np.float64) + 1.0) * 0.5 * (HIGH - LOW)).tolist()


def _env_loop(env: gym.Env, actions: np.ndarray) -> int:
    """Step through ``actions``, resetting when an episode ends; returns the crossings."""
    env.reset(seed=0)
    crossed = 0
    for action in actions:
        _, _, terminated, truncated, info = env.step(action)
        crossed += info["table_violation"]
        if terminated or truncated:
            env.reset()
    return crossed


def _seconds(fn, *args) -> float:
    start = time.perf_counter()
    fn(*args)
    return time.perf_counter() - start


def test_bare_pybullet_reach_speed(benchmark):
    """The bare loop alone (reference for ``test_arm_reach_speed``)."""
    n = SMOKE_REACHES if benchmark.disabled else REACHES
    loop = BareReachLoop()
    benchmark.group = "arm-reach"
    targets = _targets(_actions(n))
    crossed = benchmark.pedantic(loop.run, args=(targets,), rounds=REPEATS, warmup_rounds=1)
    loop.close()
    benchmark.extra_info["reaches_per_round"] = n
    assert 0 < crossed < n


def test_arm_reach_speed(benchmark):
    """Targets: env reaches/s >= 5,000, and >= 0.42 x the bare loop's (5,000 vs about 12,000
    reaches/s)."""
    n = SMOKE_REACHES if benchmark.disabled else REACHES
    env = gym.make("SnnBench/ArmReachDense-v0")
    actions = _actions(n)
    benchmark.group = "arm-reach"
    benchmark.pedantic(_env_loop, args=(env, actions), rounds=REPEATS, warmup_rounds=1)

    loop = BareReachLoop()
    targets = _targets(actions)
    env_times, bare_times = [], []
    for _ in range(1 if benchmark.disabled else REPEATS):
        env_times.append(_seconds(_env_loop, env, actions))
        bare_times.append(_seconds(loop.run, targets))
    loop.close()
    env.close()
    env_rate, bare_rate = n / min(env_times), n / min(bare_times)
    ratio = env_rate / bare_rate
    benchmark.extra_info.update(
        reaches_per_round=n,
        env_reaches_per_s=round(env_rate),
        bare_reaches_per_s=round(bare_rate),
        ratio_env_to_bare=round(ratio, 3),
        target_ratio=round(TARGET_RATIO, 3),
        target_reaches_per_s=TARGET_REACHES_PER_S,
    )
    if not benchmark.disabled:
        assert env_rate >= TARGET_REACHES_PER_S, benchmark.extra_info
        assert ratio >= TARGET_RATIO, benchmark.extra_info
