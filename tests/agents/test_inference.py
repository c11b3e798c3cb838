"""``policy_fn``: one trained agent -> ``obs -> action`` with its saved normalisation applied."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch
from snn_bench.agents import make_model, policy_fn
from snn_bench.agents.inference import PolicyFn
from torch import nn

from snn_bench.scoring.evaluation import evaluate
from snn_bench.scoring.quantize import evaluate_quantized

pytestmark = pytest.mark.usefixtures("one_thread")


def _trained(name: str = "popsan-td3"):
    model = make_model(name, "Pendulum-v1", seed=0, learning_starts=16, batch_size=16)
    model.learn(48)
    return model


def test_applies_the_models_normalisation_without_updating_it():
    model = _trained()
    normalizer = model.get_vec_normalize_env()
    assert normalizer.training  # still training: policy_fn must not touch the statistics
    mean, var = normalizer.obs_rms.mean.copy(), normalizer.obs_rms.var.copy()
    count = normalizer.obs_rms.count
    raw = np.array([0.3, -0.9, 4.0], dtype=np.float32)
    act = policy_fn(model)
    action = act(raw)
    assert action.shape == (1,)
    scaled = np.clip((raw - mean) / np.sqrt(var + normalizer.epsilon), -3.0, 3.0)
    expected, _ = model.policy.predict(scaled.astype(np.float32), deterministic=True)
    np.testing.assert_array_equal(action, expected)
    unnormalised, _ = model.policy.predict(raw, deterministic=True)
    assert not np.array_equal(action, unnormalised)  # the normalisation did apply
    for _ in range(3):
        act(raw)
    assert np.array_equal(normalizer.obs_rms.mean, mean) and normalizer.obs_rms.count == count
    assert np.array_equal(normalizer.obs_rms.var, var)


def test_a_model_without_normalisation_predicts_raw_observations():
    model = make_model("sddpg", "SnnBench/MaplessNav-Stage1-v0", seed=0, learning_starts=4)
    assert model.get_vec_normalize_env() is None
    obs = model.observation_space.sample()
    torch.manual_seed(3)
    expected, _ = model.predict(obs, deterministic=True)
    torch.manual_seed(3)
    np.testing.assert_array_equal(policy_fn(model)(obs), expected)


def test_network_runs_in_place_of_the_models_policy():
    model = _trained()
    other = copy.deepcopy(model.policy)
    with torch.no_grad():
        for p in other.actor.parameters():
            p.mul_(0.5)
    raw = np.array([0.3, -0.9, 4.0], dtype=np.float32)
    scaled = model.get_vec_normalize_env().normalize_obs(raw)
    expected, _ = other.predict(scaled, deterministic=True)
    np.testing.assert_array_equal(policy_fn(model, network=other)(raw), expected)
    assert not np.array_equal(policy_fn(model)(raw), expected)


def test_stochastic_actions_differ_from_deterministic():
    model = _trained("popsan-sac")
    raw = np.array([0.3, -0.9, 4.0], dtype=np.float32)
    act: PolicyFn = policy_fn(model, deterministic=False)
    samples = np.stack([act(raw) for _ in range(8)])
    assert len(np.unique(samples)) > 1


def test_wraps_a_published_policy():
    from snn_bench.agents import PublishedPolicy

    class Half(PublishedPolicy):
        def forward(self, obs: torch.Tensor) -> torch.Tensor:
            return self.actor(obs.float())

    policy = Half(nn.Linear(3, 2), obs_dim=3, act_dim=2)
    obs = np.array([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(policy_fn(policy)(obs), policy.predict(obs)[0])
    with pytest.raises(ValueError, match="deterministic=True"):
        policy_fn(policy, deterministic=False)
    with pytest.raises(ValueError, match="network"):
        policy_fn(policy, network=_trained().policy)


def test_bad_arguments():
    with pytest.raises(ValueError, match="SB3 model .* or a published policy"):
        policy_fn(nn.Linear(3, 1))
    model = make_model("td3", "Pendulum-v1", seed=0)
    with pytest.raises(ValueError, match="deterministic must be a bool"):
        policy_fn(model, deterministic=1)
    with pytest.raises(ValueError, match="network must be an SB3 policy"):
        policy_fn(model, network=nn.Linear(3, 1))


def test_quantised_copy_of_a_model_acts_with_the_models_normalisation():
    model = _trained()
    seen = []

    def act(network, obs):
        seen.append(network)
        return policy_fn(model, network=network)(obs)

    result = evaluate_quantized(
        lambda: gym.make("Pendulum-v1", max_episode_steps=20), model.policy, 1, act=act
    )
    assert seen[0] is model.policy and seen[-1] is not model.policy  # full, then the 8-bit copy
    full = evaluate(gym.make("Pendulum-v1", max_episode_steps=20), policy_fn(model), 1)
    assert result["full_precision"]["reward"]["returns"] == full["reward"]["returns"]
