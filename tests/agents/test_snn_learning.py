"""SDDPG and the rate-coded SNN agents really learn: a short run beats a random policy.

Trained and random policies are scored on the same seeded episodes of a fresh env (the
trained one through the model's frozen ``VecNormalize`` statistics, where it has them).

* Rate SNNs (``snn-td3-*``, ``snn-a2c-*``) on ``SnnBench/ArmReachDense-v0`` (8 reaches per
  episode, reward minus the distance, -5 for a reach through the table): a uniformly random
  policy scores about -32 per episode, mostly from table crossings; within these budgets the
  agents learn at least to stop crossing the table (about -8), some also to reach.
  Their DNN twins (``td3`` with ``net_arch=[128]``, ``a2c``) reach the same -8 in the same
  budgets.
* Linear+IF rate SNNs (``snn-td3-linif``, ``snn-a2c-linif``) also on Gymnasium's
  ``InvertedPendulum-v5`` (+1 per step while the pole stays up; random about 5): real
  closed-loop control, not only avoidance. The Poisson variants are left out there: in budgets
  this short their returns vary from 9 to 27 between settings, so a test would be a coin toss.
* ``sddpg`` on ``SnnBench/MaplessNav-Stage1-v0``: success rate over 50 episodes against the
  random policy's (about 0.1), after 8,000 steps with a gradient step every 4.

The budgets replace the papers' settings (hundreds of thousands of steps): larger learning
rates, small batches, a short random warm-up, and ``gamma = 0.9`` for the arm (nearly a
one-step task).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from snn_bench.agents import make_model, policy_fn

pytestmark = pytest.mark.usefixtures("one_thread")

ARM = "SnnBench/ArmReachDense-v0"
NAV = "SnnBench/MaplessNav-Stage1-v0"
TD3_RUN = {"learning_starts": 200, "batch_size": 64, "gamma": 0.9}
A2C_RUN = {"gamma": 0.9}
SDDPG_STEPS = 8000
SDDPG_RUN = {
    "learning_starts": 500,
    "learning_rate": 1e-3,
    "batch_size": 64,
    "train_freq": 4,
    "action_noise": 0.3,
    "policy_kwargs": {"actor_lr_scale": 0.1},
}
PENDULUM = "InvertedPendulum-v5"
PENDULUM_RUNS = {
    "snn-td3-linif": (
        3000,
        {
            "learning_starts": 500,
            "learning_rate": 1e-3,
            "batch_size": 64,
            "policy_kwargs": {"timesteps": 4, "actor_lr_scale": 1.0},
        },
    ),
    "snn-a2c-linif": (20000, {"learning_rate": 1e-3, "policy_kwargs": {"timesteps": 4}}),
}
RUNS = {
    "snn-td3-poisson": (1000, TD3_RUN | {"policy_kwargs": {"timesteps": 4, "actor_lr_scale": 1.0}}),
    "snn-td3-linif": (1000, TD3_RUN | {"policy_kwargs": {"timesteps": 4, "actor_lr_scale": 1.0}}),
    "snn-a2c-poisson": (8000, A2C_RUN | {"policy_kwargs": {"timesteps": 4}}),
    "snn-a2c-linif": (8000, A2C_RUN | {"policy_kwargs": {"timesteps": 4}}),
}


def score(env_id: str, policy, episodes: int, seed: int = 100) -> tuple[float, float]:
    """Mean return and success rate of ``policy(obs, env)`` over seeded episodes."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    returns, successes = [], []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        total, done, info = 0.0, False, {}
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs, env))
            total += reward
            done = terminated or truncated
        returns.append(total)
        successes.append(bool(info.get("is_success", False)))
    return float(np.mean(returns)), float(np.mean(successes))


def trained_policy(model):
    act = policy_fn(model)
    return lambda obs, env: act(obs)


def random_policy(obs, env):
    return env.action_space.sample()


def train(name: str, env_id: str, steps: int, overrides: dict):
    model = make_model(name, env_id, seed=0, **overrides)
    model.learn(steps)
    return model


@pytest.mark.slow
@pytest.mark.timeout(240)
@pytest.mark.parametrize("name", sorted(RUNS))
def test_rate_snn_agent_beats_random_policy(name):
    steps, overrides = RUNS[name]
    model = train(name, ARM, steps, overrides)
    torch.manual_seed(0)
    trained, _ = score(ARM, trained_policy(model), episodes=20)
    baseline, _ = score(ARM, random_policy, episodes=20)
    print(f"{name}: return {trained:.2f} vs random {baseline:.2f} after {steps} steps")
    assert trained > baseline + 10, (trained, baseline)


@pytest.mark.slow
@pytest.mark.timeout(240)
@pytest.mark.parametrize("name", sorted(PENDULUM_RUNS))
def test_linif_agent_balances_the_pendulum(name):
    steps, overrides = PENDULUM_RUNS[name]
    model = train(name, PENDULUM, steps, overrides)
    torch.manual_seed(0)
    trained, _ = score(PENDULUM, trained_policy(model), episodes=5)
    baseline, _ = score(PENDULUM, random_policy, episodes=5)
    print(f"{name}: return {trained:.1f} vs random {baseline:.1f} after {steps} steps")
    assert trained >= max(3 * baseline, baseline + 20), (trained, baseline)


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_sddpg_reaches_the_goal_more_often_than_random():
    model = train("sddpg", NAV, SDDPG_STEPS, SDDPG_RUN)
    torch.manual_seed(0)
    trained_return, trained = score(NAV, trained_policy(model), episodes=50)
    random_return, baseline = score(NAV, random_policy, episodes=50)
    print(
        f"sddpg: success {trained:.2f} (return {trained_return:.1f}) vs random {baseline:.2f} "
        f"({random_return:.1f}) after {SDDPG_STEPS} steps"
    )
    assert trained >= baseline + 0.3, (trained, baseline)
