"""PopSAN learns the suite's own locomotion envs at small scale, next to its DNN baseline.

One short, seeded training run per (env, agent), each on one CPU thread; the trained policy
(deterministic, through the model's frozen ``VecNormalize`` statistics) and a uniformly random
policy are scored on the same seeded episodes of a fresh env:

* ``SnnBench/Hopper-v0`` (MuJoCo; Gymnasium's Hopper-v5 reward: healthy bonus + forward
  velocity - control cost; a random policy falls within about 20 steps, return about 20):
  ``popsan-td3`` and its DNN baseline ``td3``, ``HOPPER_STEPS`` env steps each. Margin: a
  return of at least 3 x the random policy's and 60 more, on at least one of ``HOPPER_SEEDS``
  (tried in order; the test stops at the first seed that passes).
* ``SnnBench/Hexapod-v0`` (the authors' robot, alpha 0; zero and uniform random actions both
  stand, about 1 reward per step, and move a few cm): the harness's ``walked`` rule (summed
  ``info["distance_m"]`` >= 1 m). ``sac`` with its shipped hyperparameters (``sac.yaml`` and
  its hexapod overrides, 256-256, the paper's learning rate) for the ``short`` budget of the
  hexapod-alpha suite (``HEXAPOD_SAC_STEPS`` = 20k steps, 10k of them random warm-up) must walk
  in at least ``HEXAPOD_WALKED`` of ``HEXAPOD_EVAL`` deterministic 1000-step episodes, on the
  first of ``HEXAPOD_SAC_SEEDS`` that gets there. ``popsan-ppo`` and ``ppo``, ``HEXAPOD_STEPS``
  env steps each in 200-step episodes, must go at least ``HEXAPOD_MARGIN_M`` further per
  episode than the random policy.

Budgets replace the papers' (10^6 steps): small networks (64-64), larger learning rates, a
short random warm-up, shorter episodes for the hexapod. Measured (seed 0, deterministic on one
machine, an Intel Xeon, 2026-12-15, the hopper runs then with one learning rate for actor and
critic, ``actor_lr_scale`` 1.0; the shared 2-core machine, loaded by other jobs: 3.7 minutes of
CPU, 8.6 minutes wall for the four runs):

=================  ==========  ==============================  ==============================
env                agent       trained                         random
=================  ==========  ==============================  ==============================
Hopper-v0          popsan-td3  return 165.4                    return 21.8
Hopper-v0          td3         return 177.6                    return 21.8
=================  ==========  ==============================  ==============================

On the authors' hexapod (AMD EPYC, AVX2 only, 2026-12-20, seed 0): ``sac`` after 20k steps
walked in 10 of 10 evaluation episodes, 4.7-6.4 m each (its evaluations at 10k and 15k steps:
0.0 m and 2.6-8.1 m), in 379 s of wall time on the loaded 2-core machine. The PPO figures are
for the same machine and seed, per 200-step episode (4 envs, ``HEXAPOD_RUN``; the random
policy about 0.0 m): ``ppo`` 0.26 / 0.68 / 0.74 / 0.77 m after 25k / 50k / 75k / 100k steps,
``popsan-ppo`` 0.48 / 0.82 m after 25k / 50k; hence ``HEXAPOD_STEPS`` = 50k (on the old,
torque-driven robot the test took 100k). Under the same load 50k steps took 171 s (``ppo``)
and 354 s (``popsan-ppo``).

One seed is not a result that holds across machines: torch's float32 kernels round differently
on another CPU, and a 15k-step TD3 run diverges from there. On an AMD EPYC (2026-12-19) the
hopper runs above gave, seeds 0-2, ``popsan-td3`` -0.5, 37.8, 37.8 (its ``tanh`` saturated: one
constant action) while ``td3`` passed (173.3 on seed 1). That was with one learning rate for
actor and critic; with the agents' own actor learning rate (``actor_lr_scale`` 0.1,
``td3.yaml``), ``popsan-td3`` gave 170.5, 38.4, 177.5, 198.7 (seeds 0-3) and ``td3`` 193.0,
174.3 (seeds 0-1). Hence the hopper runs keep ``actor_lr_scale`` 0.1 and pass on any of three seeds.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from snn_bench.agents import make_model
from snn_bench.envs.hexapod import walked
from stable_baselines3.common.vec_env import DummyVecEnv

import snn_bench  # noqa: F401  (registers SnnBench/*)

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("one_thread")]

EPISODES = 5
HOPPER = "SnnBench/Hopper-v0"
HOPPER_STEPS = 15_000
HOPPER_SEEDS = (0, 1, 2)
HOPPER_RUN = {
    "learning_starts": 1000,
    "learning_rate": 1e-3,
    "batch_size": 64,
    "policy_kwargs": {"net_arch": [64, 64], "actor_lr_scale": 0.1},
}
HEXAPOD = "SnnBench/Hexapod-v0"
HEXAPOD_SAC_STEPS = 20_000
HEXAPOD_SAC_SEEDS = (0, 1)
HEXAPOD_EVAL = 10
HEXAPOD_WALKED = 8
HEXAPOD_EPISODE_STEPS = 200
HEXAPOD_STEPS = 50_000
HEXAPOD_MARGIN_M = 0.25
HEXAPOD_RUN = {
    "n_steps": 512,
    "batch_size": 256,
    "n_epochs": 5,
    "learning_rate": 3e-4,
    "gamma": 0.95,
    "policy_kwargs": {"net_arch": {"pi": [64, 64], "vf": [64, 64]}, "actor_lr_scale": 1.0},
}
HEXAPOD_ENVS = 4


def episodes(env_id: str, policy, max_steps: int | None = None) -> tuple[float, float]:
    """Mean return and mean forward distance (``info["distance_m"]`` summed per episode) of
    ``policy(obs, env)`` over ``EPISODES`` seeded episodes of a fresh ``env_id``."""
    env = gym.make(env_id, max_episode_steps=max_steps)
    env.action_space.seed(100)
    returns, distances = [], []
    for episode in range(EPISODES):
        obs, _ = env.reset(seed=100 + episode)
        total = distance = 0.0
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs, env))
            total += float(reward)
            distance += info["distance_m"]
            done = terminated or truncated
        returns.append(total)
        distances.append(distance)
    env.close()
    return float(np.mean(returns)), float(np.mean(distances))


def trained(model):
    """The deterministic policy of ``model`` on raw observations."""
    normalizer = model.get_vec_normalize_env()
    normalizer.training = False
    return lambda obs, env: model.predict(normalizer.normalize_obs(obs), deterministic=True)[0]


def uniform(obs, env):
    return env.action_space.sample()


@pytest.mark.timeout(1200)
@pytest.mark.parametrize("name", ["popsan-td3", "td3"])
def test_hopper_beats_a_random_policy(name):
    """``popsan-td3`` and its baseline ``td3`` on ``SnnBench/Hopper-v0``: return >= 3 x the
    random policy's and >= it + 60 after ``HOPPER_STEPS`` steps, on the first of
    ``HOPPER_SEEDS`` that gets there (it fails when none does)."""
    baseline, baseline_distance = episodes(HOPPER, uniform)
    bar = max(3 * baseline, baseline + 60)
    scores = {}
    for seed in HOPPER_SEEDS:
        model = make_model(name, HOPPER, seed=seed, **HOPPER_RUN)
        model.learn(HOPPER_STEPS)
        scores[seed], distance = episodes(HOPPER, trained(model))
        print(
            f"{name} on {HOPPER}, seed {seed}: return {scores[seed]:.1f} ({distance:.2f} m) vs "
            f"random {baseline:.1f} ({baseline_distance:.2f} m) after {HOPPER_STEPS} steps"
        )
        if scores[seed] >= bar:
            break
    assert max(scores.values()) >= bar, (scores, baseline)


@pytest.mark.timeout(900)
@pytest.mark.parametrize("name", ["popsan-ppo", "ppo"])
def test_hexapod_walks_further_than_a_random_policy(name):
    """``popsan-ppo`` and its baseline ``ppo`` on ``SnnBench/Hexapod-v0``: forward distance
    per 200-step episode >= the random policy's + ``HEXAPOD_MARGIN_M`` after
    ``HEXAPOD_STEPS`` steps (4 envs)."""
    venv = DummyVecEnv(
        [lambda: gym.make(HEXAPOD, max_episode_steps=HEXAPOD_EPISODE_STEPS)] * HEXAPOD_ENVS
    )
    model = make_model(name, venv, seed=0, **HEXAPOD_RUN)
    model.learn(HEXAPOD_STEPS)
    score, distance = episodes(HEXAPOD, trained(model), HEXAPOD_EPISODE_STEPS)
    baseline, baseline_distance = episodes(HEXAPOD, uniform, HEXAPOD_EPISODE_STEPS)
    print(
        f"{name} on {HEXAPOD}: {distance:.3f} m (return {score:.1f}) vs random "
        f"{baseline_distance:.3f} m ({baseline:.1f}) after {HEXAPOD_STEPS} steps"
    )
    assert distance >= baseline_distance + HEXAPOD_MARGIN_M, (distance, baseline_distance)


@pytest.mark.timeout(1500)
def test_sac_walks_on_the_hexapod_after_the_short_budget():
    """``sac`` on ``SnnBench/Hexapod-v0`` at alpha 0, with its shipped hyperparameters: after
    ``HEXAPOD_SAC_STEPS`` steps it walks (the harness's rule) in >= ``HEXAPOD_WALKED`` of
    ``HEXAPOD_EVAL`` deterministic episodes, on the first of ``HEXAPOD_SAC_SEEDS`` that does
    (it fails when none does)."""
    counts = {}
    for seed in HEXAPOD_SAC_SEEDS:
        model = make_model("sac", HEXAPOD, seed=seed)
        model.learn(HEXAPOD_SAC_STEPS)
        policy = trained(model)
        env = gym.make(HEXAPOD)
        distances = []
        for episode in range(HEXAPOD_EVAL):
            obs, _ = env.reset(seed=100 + episode)
            distance, done = 0.0, False
            while not done:
                obs, _, terminated, truncated, info = env.step(policy(obs, env))
                distance += info["distance_m"]
                done = terminated or truncated
            distances.append(distance)
        env.close()
        counts[seed] = sum(walked(d) for d in distances)
        print(
            f"sac on {HEXAPOD}, seed {seed}: walked {counts[seed]} of {HEXAPOD_EVAL}, {distances}"
        )
        if counts[seed] >= HEXAPOD_WALKED:
            break
    assert max(counts.values()) >= HEXAPOD_WALKED, counts
