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

``test_arm_reach_user_path_speed`` times the env as a user runs it: ``gym.make``, then
``env.step(env.action_space.sample())`` with ``env.reset()`` whenever an episode ends (after 8
reaches unless one succeeds), beside the bare loop of the same actions. It holds the same
targets: the spec's 5,000 reaches/s is of the reach as a user gets it, and the action draw and
the goal draw at each reset are part of that (the bare loop has neither). As
``shared/spec/quality.md`` decides, where only the absolute figure fails because the bare loop
itself runs below its reference 12,000 reaches/s on the CPU at hand, the ratio decides.
Measured on an AMD EPYC (Zen 3, AVX2 only), other processes paused, 2026-12-20: user path
7.8k reaches/s, 0.55 x the bare loop's 14.1k (4.9-5.2k, 0.34-0.35 x before the action space
sampled directly, the goal draw skipped draws by closed-form kinematics and the reset stopped
re-reading the start pose).
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
import pybullet as p
from snn_bench.envs.arm_reach import ARM_URDF, BASE_POSITION, TABLE_URDF

REACHES = 2000
SMOKE_REACHES = 40
BARE_REFERENCE_REACHES_PER_S = 12000
REPEATS = 5
SUBSTEPS = 8
TARGET_REACHES_PER_S = 5000
TARGET_RATIO = TARGET_REACHES_PER_S / BARE_REFERENCE_REACHES_PER_S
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


def _best_rates(n: int, side: tuple, targets: list, repeats: int) -> tuple[float, float]:
    """Reaches/s of ``side`` (a function and its arguments, ``n`` reaches) and of a fresh
    :class:`BareReachLoop` over ``targets``, each the best of ``repeats`` interleaved rounds."""
    loop = BareReachLoop()
    side_times, bare_times = [], []
    for _ in range(repeats):
        side_times.append(_seconds(*side))
        bare_times.append(_seconds(loop.run, targets))
    loop.close()
    return n / min(side_times), n / min(bare_times)


def _record(benchmark, n: int, side: str, side_rate: float, bare_rate: float) -> float:
    """Record both rates, their ratio and the targets in ``extra_info``; return the ratio."""
    ratio = side_rate / bare_rate
    benchmark.extra_info.update(
        {
            "reaches_per_round": n,
            f"{side}_reaches_per_s": round(side_rate),
            "bare_reaches_per_s": round(bare_rate),
            f"ratio_{side}_to_bare": round(ratio, 3),
            "target_ratio": round(TARGET_RATIO, 3),
            "target_reaches_per_s": TARGET_REACHES_PER_S,
        }
    )
    return ratio


def test_arm_reach_speed(benchmark):
    """Targets: env reaches/s >= 5,000, and >= 0.42 x the bare loop's (5,000 vs about 12,000
    reaches/s)."""
    n = SMOKE_REACHES if benchmark.disabled else REACHES
    env = gym.make("SnnBench/ArmReachDense-v0")
    actions = _actions(n)
    benchmark.group = "arm-reach"
    benchmark.pedantic(_env_loop, args=(env, actions), rounds=REPEATS, warmup_rounds=1)

    repeats = 1 if benchmark.disabled else REPEATS
    env_rate, bare_rate = _best_rates(n, (_env_loop, env, actions), _targets(actions), repeats)
    env.close()
    ratio = _record(benchmark, n, "env", env_rate, bare_rate)
    if not benchmark.disabled:
        assert env_rate >= TARGET_REACHES_PER_S, benchmark.extra_info
        assert ratio >= TARGET_RATIO, benchmark.extra_info


def _user_loop(env: gym.Env, n: int) -> int:
    """``n`` reaches as a user makes them: sampled actions, a reset at every episode's end;
    returns the number of resets."""
    env.reset(seed=0)
    env.action_space.seed(0)
    resets = 0
    for _ in range(n):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
            resets += 1
    return resets


def test_arm_reach_user_path_speed(benchmark):
    """Targets, as ``test_arm_reach_speed``'s, for ``gym.make`` + ``action_space.sample()`` +
    a reset at each episode's end: >= 5,000 reaches/s (unless the bare loop itself runs below
    its 12,000 reference here) and >= 0.42 x the bare loop of the same actions."""
    n = SMOKE_REACHES if benchmark.disabled else REACHES
    env = gym.make("SnnBench/ArmReachDense-v0")
    benchmark.group = "arm-reach"
    resets = benchmark.pedantic(_user_loop, args=(env, n), rounds=REPEATS, warmup_rounds=1)

    drawn = gym.make("SnnBench/ArmReachDense-v0").action_space
    drawn.seed(0)
    targets = _targets(np.array([drawn.sample() for _ in range(n)]))  # the user's actions
    repeats = 1 if benchmark.disabled else REPEATS
    user_rate, bare_rate = _best_rates(n, (_user_loop, env, n), targets, repeats)
    env.close()
    ratio = _record(benchmark, n, "user", user_rate, bare_rate)
    bare_slow = bare_rate < BARE_REFERENCE_REACHES_PER_S
    benchmark.extra_info.update(
        resets_per_round=resets,
        absolute_target_waived_bare_loop_slower=bare_slow and user_rate < TARGET_REACHES_PER_S,
    )
    assert 0 < resets < n
    if not benchmark.disabled:
        assert ratio >= TARGET_RATIO, benchmark.extra_info
        assert bare_slow or user_rate >= TARGET_REACHES_PER_S, benchmark.extra_info
