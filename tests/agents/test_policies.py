"""SB3 policies: every algorithm learns a little, save/load is exact, heads are as specified."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from snn_bench.agents import (
    AGENTS,
    DnnPPOPolicy,
    DnnSACPolicy,
    DnnTD3Policy,
    PopSanActor,
    PopSanPPOPolicy,
    PopSanSACPolicy,
    PopSanTD3Policy,
    make_model,
)
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.utils import update_learning_rate

OWN = ["popsan-td3", "popsan-ddpg", "popsan-sac", "popsan-ppo", "td3", "ddpg", "sac", "ppo"]
SMALL = {"net_arch": [32, 32]}
SMALL_PPO = {"net_arch": {"pi": [32, 32], "vf": [32, 32]}}


pytestmark = pytest.mark.usefixtures("one_thread")


def _tiny(name: str) -> dict:
    """Overrides for a fast run of agent ``name``."""
    if AGENTS[name].algorithm is PPO:
        return {
            "n_envs": 1,
            "n_steps": 64,
            "batch_size": 32,
            "n_epochs": 2,
            "policy_kwargs": SMALL_PPO,
        }
    return {"learning_starts": 32, "batch_size": 32, "policy_kwargs": SMALL}


def _actor_and_critic(model) -> tuple[torch.nn.Module, torch.nn.Module]:
    """The networks of ``model``'s policy that act and that evaluate."""
    policy = model.policy
    if isinstance(model, PPO):
        return policy.action_net, policy.value_net
    return policy.actor, policy.critic


@pytest.mark.parametrize("name", OWN)
def test_learn_128_steps(name):
    """A smoke test of SB3's training loop with each agent: ``learn(128)`` takes exactly 128
    env steps and its gradient steps change both the actor and the critic (learning itself
    is tested in ``test_learning.py``)."""
    model = make_model(name, "Pendulum-v1", seed=0, **_tiny(name))
    before = [[p.detach().clone() for p in net.parameters()] for net in _actor_and_critic(model)]
    model.learn(128)
    assert model.num_timesteps == 128
    for old, net in zip(before, _actor_and_critic(model), strict=True):
        changed = [not torch.equal(a, b) for a, b in zip(old, net.parameters(), strict=True)]
        assert any(changed), f"no parameter of {type(net).__name__} changed"
    action, _ = model.predict(np.zeros(3, dtype=np.float32), deterministic=True)
    assert action.shape == (1,) and action.dtype == np.float32


CASES = [
    (TD3, PopSanTD3Policy, {"learning_starts": 16, "batch_size": 16, "policy_kwargs": SMALL}),
    (DDPG, PopSanTD3Policy, {"learning_starts": 16, "batch_size": 16, "policy_kwargs": SMALL}),
    (SAC, PopSanSACPolicy, {"learning_starts": 16, "batch_size": 16, "policy_kwargs": SMALL}),
    (
        PPO,
        PopSanPPOPolicy,
        {"n_steps": 32, "batch_size": 16, "n_epochs": 1, "policy_kwargs": SMALL_PPO},
    ),
]


@pytest.mark.parametrize(("algo", "policy", "kwargs"), CASES)
def test_save_load_gives_identical_actions(tmp_path, algo, policy, kwargs):
    env = gym.make("Pendulum-v1")
    kwargs = {
        **kwargs,
        "policy_kwargs": {
            **kwargs["policy_kwargs"],
            "actor_lr_scale": 0.5,
            "popsan_kwargs": {"enc_pop": 6, "timesteps": 4},
        },
    }
    model = algo(policy, env, seed=0, **kwargs)
    model.learn(64)
    obs = np.random.default_rng(0).normal(size=(16, 3)).astype(np.float32)
    expected, _ = model.predict(obs, deterministic=True)
    model.save(tmp_path / "model.zip")
    loaded = algo.load(tmp_path / "model.zip")
    got, _ = loaded.predict(obs, deterministic=True)
    assert np.array_equal(got, expected)
    assert loaded.policy.popsan_kwargs == {"enc_pop": 6, "timesteps": 4}
    assert loaded.policy.actor_lr_scale == 0.5
    # the policy alone, through _get_constructor_parameters
    model.policy.save(tmp_path / "policy.pt")
    alone = type(model.policy).load(tmp_path / "policy.pt")
    got, _ = alone.predict(obs, deterministic=True)
    assert np.array_equal(got, expected)


def _first_param(module: torch.nn.Module) -> torch.Tensor:
    return next(module.parameters())


@pytest.mark.parametrize("policy", [DnnTD3Policy, PopSanTD3Policy])
def test_actor_learning_rate_scale(policy):
    env = gym.make("Pendulum-v1")
    model = TD3(
        policy,
        env,
        learning_rate=0.1,
        seed=0,
        policy_kwargs={**SMALL, "actor_lr_scale": 0.25, "optimizer_class": torch.optim.SGD},
    )
    actor, critic = model.actor, model.critic
    # SB3 re-applies its learning rate before every update; the scale must survive that
    update_learning_rate(actor.optimizer, 0.2)
    update_learning_rate(critic.optimizer, 0.2)
    for net in (actor, critic):
        net.optimizer.zero_grad()
        for p in net.parameters():
            p.grad = torch.ones_like(p)
    a0, c0 = _first_param(actor).detach().clone(), _first_param(critic).detach().clone()
    actor.optimizer.step()
    critic.optimizer.step()
    torch.testing.assert_close(_first_param(actor) - a0, torch.full_like(a0, -0.2 * 0.25))
    torch.testing.assert_close(_first_param(critic) - c0, torch.full_like(c0, -0.2))
    assert actor.optimizer.param_groups[0]["lr"] == 0.2  # restored after the step
    assert actor.optimizer.state_dict()["param_groups"][0]["lr_scale"] == 0.25


def test_bad_actor_lr_scale():
    with pytest.raises(ValueError, match="actor_lr_scale"):
        TD3(DnnTD3Policy, gym.make("Pendulum-v1"), policy_kwargs={"actor_lr_scale": 0.0})


def test_td3_actor_is_popsan_and_critic_is_the_baselines():
    env = gym.make("Pendulum-v1")
    spiking = TD3(PopSanTD3Policy, env, seed=0)
    baseline = TD3(DnnTD3Policy, env, seed=0)
    assert isinstance(spiking.actor.mu, PopSanActor)
    assert [m.out_features for m in spiking.actor.mu.layers] == [256, 256, 10]
    assert {k: v.shape for k, v in spiking.critic.state_dict().items()} == {
        k: v.shape for k, v in baseline.critic.state_dict().items()
    }
    assert type(spiking.critic) is type(baseline.critic)
    ddpg = DDPG(PopSanTD3Policy, env, seed=0)
    assert len(ddpg.critic.q_networks) == 1


def test_sac_heads():
    env = gym.make("Pendulum-v1")
    model = SAC(PopSanSACPolicy, env, seed=0, policy_kwargs={"actor_lr_scale": 0.1})
    actor = model.actor
    obs = torch.randn(4, 3)
    with torch.no_grad():
        actor.log_std.bias.fill_(100.0)
        mean, log_std, _ = actor.get_action_dist_params(obs)
        assert torch.equal(mean, actor.mu.pre_tanh(obs))
        assert torch.equal(log_std, torch.full_like(log_std, 2.0))  # clamped to [-20, 2]
        actor.log_std.bias.fill_(-100.0)
        assert torch.equal(actor.get_action_dist_params(obs)[1], torch.full((4, 1), -20.0))
        # the log-std head: obs -> 256 -> 256 -> act
        assert [m.out_features for m in actor.latent_pi if hasattr(m, "out_features")] == [256, 256]
        assert torch.equal(actor(obs, deterministic=True), torch.tanh(mean))
    groups = actor.optimizer.param_groups
    assert [g["lr_scale"] for g in groups] == [0.1, 1.0]
    assert {id(p) for p in groups[0]["params"]} == {id(p) for p in actor.mu.parameters()}
    assert sum(len(g["params"]) for g in groups) == len(list(actor.parameters()))
    with pytest.raises(ValueError, match="use_sde"):
        SAC(PopSanSACPolicy, env, use_sde=True)
    baseline = SAC(DnnSACPolicy, env, seed=0)
    assert {k: v.shape for k, v in model.critic.state_dict().items()} == {
        k: v.shape for k, v in baseline.critic.state_dict().items()
    }


def test_ppo_heads():
    env = gym.make("Pendulum-v1")
    model = PPO(PopSanPPOPolicy, env, seed=0, policy_kwargs={"actor_lr_scale": 0.1})
    policy = model.policy
    assert isinstance(policy.action_net, PopSanActor)
    assert [m.out_features for m in policy.action_net.layers] == [256, 256, 10]
    assert torch.equal(policy.log_std.detach(), torch.full((1,), -0.5))
    obs = torch.randn(5, 3)
    with torch.no_grad():
        dist = policy.get_distribution(obs)
        assert torch.equal(dist.distribution.mean, policy.action_net.pre_tanh(obs).tanh())
    baseline = PPO(DnnPPOPolicy, env, seed=0)
    assert torch.equal(baseline.policy.log_std.detach(), torch.full((1,), -0.5))
    critic = ("mlp_extractor.value_net", "value_net")
    shapes = [
        {k: v.shape for k, v in p.state_dict().items() if k.startswith(critic)}
        for p in (policy, baseline.policy)
    ]
    assert shapes[0] == shapes[1]
    groups = policy.optimizer.param_groups
    assert [g["lr_scale"] for g in groups] == [0.1, 1.0]
    assert sum(len(g["params"]) for g in groups) == len(list(policy.parameters()))
    critic_ids = {id(p) for p in groups[1]["params"]}
    assert critic_ids == {
        id(p)
        for p in [*policy.mlp_extractor.value_net.parameters(), *policy.value_net.parameters()]
    }


@pytest.mark.parametrize(("algo", "policy", "kwargs"), CASES)
def test_predict_rejects_bad_observations(algo, policy, kwargs):
    model = algo(policy, gym.make("Pendulum-v1"), seed=0, **kwargs)
    with pytest.raises(ValueError, match="non-finite"):
        model.predict(np.array([0.0, np.nan, 0.0], dtype=np.float32))
    with pytest.raises(ValueError):
        model.predict(np.zeros(4, dtype=np.float32))
