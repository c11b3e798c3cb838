"""Speed of the mapless-navigation simulator, next to Gymnasium ``HalfCheetah-v5`` in the same run.

Targets (``shared/spec/quality.md``), both on Stage 4 (the authors' combined training room, the
stage with the most walls: 40 segments) with random actions, episode resets (the grid sampling
of starts and goals) included:

- one env, made with ``gym.make`` as users get it: at least 1 x HalfCheetah-v5's steps/s;
- the 256-robot vector env (``vector_entry_point``): at least 20 x HalfCheetah-v5's steps/s,
  counted in robot-steps/s.

Each test measures HalfCheetah and the navigation env alternately (best of three rounds each)
and records both rates and their ratio in ``benchmark.extra_info``; the target is asserted
only when benchmarking is on (``--benchmark-disable`` runs everything once, briefly).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import snn_bench  # noqa: F401  (registers the ids)

NAV_ID = "SnnBench/MaplessNav-Stage4-v0"
ROBOTS = 256


def _single_env_runner(env_id: str, steps: int) -> Callable[[], int]:
    """A closure stepping ``env_id`` with random actions (resetting when done); returns steps."""
    env = gym.make(env_id)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, *env.action_space.shape)).astype(np.float32)

    def run() -> int:
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return steps

    run()  # warm-up: JIT-cache load, first-step checks
    return run


def _vector_env_runner(steps: int) -> Callable[[], int]:
    envs = gym.make_vec(NAV_ID, num_envs=ROBOTS, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, ROBOTS, 2)).astype(np.float32)

    def run() -> int:
        for action in actions:
            envs.step(action)
        return steps * ROBOTS

    run()
    return run


def _side_by_side(
    reference: Callable[[], int], candidate: Callable[[], int]
) -> tuple[float, float]:
    """Best-of-three steps/s of each, measured alternately."""
    best = [0.0, 0.0]
    for _ in range(3):
        for k, run in enumerate((reference, candidate)):
            start = time.perf_counter()
            count = run()
            best[k] = max(best[k], count / (time.perf_counter() - start))
    return best[0], best[1]


def _record(benchmark, cheetah: float, nav: float, target: float, unit: str) -> None:
    ratio = nav / cheetah
    benchmark.extra_info.update(
        {
            "half_cheetah_steps_per_s": round(cheetah),
            f"navigation_{unit}_per_s": round(nav),
            "ratio_vs_half_cheetah": round(ratio, 2),
            "target_ratio": target,
        }
    )
    print(f"\nHalfCheetah-v5 {cheetah:,.0f} steps/s; navigation {nav:,.0f} {unit}/s: {ratio:.2f} x")
    if not benchmark.disabled:
        assert ratio >= target, f"navigation is {ratio:.2f} x HalfCheetah-v5, target {target} x"


def test_single_env_steps_per_second(benchmark):
    """One ``gym.make``'d Stage-4 env: target >= 1.0 x HalfCheetah-v5's steps/s."""
    steps = 200 if benchmark.disabled else 5000
    cheetah = _single_env_runner("HalfCheetah-v5", steps)
    nav = _single_env_runner(NAV_ID, steps)
    cheetah_rate, nav_rate = _side_by_side(cheetah, nav)
    benchmark(nav)
    _record(benchmark, cheetah_rate, nav_rate, 1.0, "steps")


def test_vector_env_robot_steps_per_second(benchmark):
    """256 robots in the vector env: target >= 20 x HalfCheetah-v5's steps/s (robot-steps/s)."""
    cheetah = _single_env_runner("HalfCheetah-v5", 200 if benchmark.disabled else 5000)
    nav = _vector_env_runner(5 if benchmark.disabled else 100)
    cheetah_rate, nav_rate = _side_by_side(cheetah, nav)
    benchmark(nav)
    _record(benchmark, cheetah_rate, nav_rate, 20.0, "robot_steps")
