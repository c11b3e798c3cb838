"""Input checks at the public boundary only: a network called by a user and a policy's
``predict`` validate observations; the policies' training forward passes do not."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch
from snn_bench.agents import (
    PopSanActor,
    PopSanPPOPolicy,
    PopSanSACPolicy,
    PopSanTD3Policy,
    RateSnnA2CPolicy,
    RateSnnTD3Policy,
    SddpgPolicy,
)
from snn_bench.agents.common import CheckedNetwork
from stable_baselines3 import A2C, DDPG, PPO, SAC, TD3

import snn_bench  # noqa: F401  (registers the envs)

pytestmark = pytest.mark.usefixtures("one_thread")

POPSAN = {"popsan_kwargs": {"timesteps": 2}, "net_arch": [8]}
RATE = {"encoder": "linif", "timesteps": 4}
CASES = {
    "popsan-td3": (TD3, PopSanTD3Policy, "Pendulum-v1", POPSAN, "PopSanActor"),
    "popsan-sac": (SAC, PopSanSACPolicy, "Pendulum-v1", POPSAN, "PopSanActor"),
    "popsan-ppo": (
        PPO,
        PopSanPPOPolicy,
        "Pendulum-v1",
        {"popsan_kwargs": {"timesteps": 2}, "net_arch": {"pi": [8], "vf": [8]}},
        "PopSanActor",
    ),
    "sddpg": (DDPG, SddpgPolicy, "SnnBench/MaplessNav-Stage1-v0", {}, "SddpgActor"),
    "snn-td3": (TD3, RateSnnTD3Policy, "Pendulum-v1", RATE, "TanhRateSNN"),
    "snn-a2c": (A2C, RateSnnA2CPolicy, "Pendulum-v1", RATE, "RateSNN"),
}


def _training_forward(policy, obs: torch.Tensor) -> None:
    """What the algorithm's update calls on a replay or rollout batch."""
    if hasattr(policy, "evaluate_actions"):  # PPO / A2C
        actions = torch.zeros(len(obs), *policy.action_space.shape)
        policy.evaluate_actions(obs, actions)
    elif hasattr(policy.actor, "action_log_prob"):  # SAC
        policy.actor.action_log_prob(obs)
    else:  # TD3 / DDPG: actor and critic
        policy.critic(obs, policy.actor(obs))


@pytest.mark.parametrize("name", sorted(CASES))
def test_predict_checks_and_training_forward_does_not(name, monkeypatch):
    algo, policy_class, env_id, kwargs, network = CASES[name]
    model = algo(policy_class, gym.make(env_id), policy_kwargs=copy.deepcopy(kwargs), seed=0)
    nets = [m for m in model.policy.modules() if isinstance(m, CheckedNetwork)]
    assert nets and not any(net.check_inputs for net in nets)
    calls = []
    original = CheckedNetwork.check
    monkeypatch.setattr(CheckedNetwork, "check", lambda s, x: calls.append(1) or original(s, x))
    obs_dim = model.observation_space.shape[0]
    _training_forward(model.policy, torch.rand(16, obs_dim))
    assert not calls  # no validation, no host synchronisation, in the update
    model.predict(np.zeros(obs_dim, dtype=np.float32))
    assert len(calls) == 1
    bad = np.zeros(obs_dim, dtype=np.float32)
    bad[1] = np.nan
    with pytest.raises(ValueError, match=f"^{network}: observation holds non-finite values"):
        model.predict(bad)


def test_a_user_facing_network_keeps_its_checks():
    actor = PopSanActor(3, 1, hidden=(8,))
    assert actor.check_inputs
    with pytest.raises(ValueError, match="^PopSanActor: observation holds non-finite values"):
        actor(torch.tensor([0.0, float("inf"), 0.0]))
    with pytest.raises(ValueError, match=r"PopSanActor: observation shape \(4,\)"):
        actor.pre_tanh(torch.zeros(4))
