"""Rate-coded SNNs and their SB3 policies (TD3 and A2C): readout, structure, save/load, errors."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import torch
from snn_bench.agents import (
    DnnA2CPolicy,
    LinearIFEncoder,
    PoissonEncoder,
    RateSNN,
    RateSnnA2CPolicy,
    RateSnnTD3Policy,
)
from snn_bench.agents.policies.td3 import SpikingQCritic
from snn_bench.agents.rate_snn import SIZES, TIMESTEPS
from stable_baselines3 import A2C, TD3

from snn_bench.scoring.counting import OpCounter

PENDULUM_LOW, PENDULUM_HIGH = [-1.0, -1.0, -8.0], [1.0, 1.0, 8.0]


def test_membrane_readout_equals_the_hand_computed_potential():
    net = RateSNN(1, 1, hidden=(1,), timesteps=4, encoder="linif").double()
    with torch.no_grad():
        net.encoder.linear.weight.fill_(1.0)
        net.encoder.linear.bias.zero_()
        net.layers[0].weight.fill_(2.0)
        net.layers[0].bias.fill_(0.1)
    # IF (vth 1, subtract) driven by 0.6: v = 0.6, 1.2 (spike), 0.8, 1.4 (spike)
    # readout currents 0.1, 2.1, 0.1, 2.1 with dc = 0.5, dv = 0.75:
    # c = 0.1, 2.15, 1.175, 2.6875;  v = 0.1, 2.225, 2.84375, 4.8203125
    out = net(torch.tensor([[0.6]], dtype=torch.float64))
    torch.testing.assert_close(out, torch.tensor([[4.8203125]], dtype=torch.float64))


def test_structure_matches_the_dnn_twin():
    for encoder in ("poisson", "linif"):
        net = RateSNN(
            3, 2, SIZES["large"], 8, encoder=encoder, low=PENDULUM_LOW, high=PENDULUM_HIGH
        )
        shapes = [tuple(layer.weight.shape) for layer in net.connection_layers()]
        assert shapes == [(128, 3), (128, 128), (2, 128)]
        assert all(isinstance(layer, torch.nn.Linear) for layer in net.layers)
        assert isinstance(net.encoder, PoissonEncoder if encoder == "poisson" else LinearIFEncoder)
    assert SIZES == {"small": (128,), "large": (128, 128)} and TIMESTEPS == (4, 8, 16)


@pytest.mark.parametrize("encoder", ["poisson", "linif"])
def test_layers_are_time_batched_and_counted(encoder):
    net = RateSNN(3, 1, timesteps=4, encoder=encoder, low=PENDULUM_LOW, high=PENDULUM_HIGH)
    seen = []
    for layer in net.connection_layers():
        layer.register_forward_pre_hook(lambda m, args: seen.append(tuple(args[0].shape)))
    with torch.no_grad(), OpCounter(net) as counter:
        net(torch.full((1, 3), 0.3))
        counter.end_inference()
    counts = counter.result()
    assert seen == [(4, 3), (4, 128)]
    assert counts.timesteps == 4 and counts.neurons == 128 + 1  # IF layer + readout
    if encoder == "poisson":  # the first layer is fed spikes, the encoder is host work
        assert counts.encoder_ops == 4 * 3 and counts.dense_synops == 4 * (3 * 128 + 128)
    else:  # the first layer is fed the raw input at every step
        assert counts.encoder_ops == 0 and counts.macs == 4 * 3 * 128


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"timesteps": 5}, "timesteps must be one of"),
        ({"encoder": "rate"}, "encoder must be one of"),
        ({"encoder": "poisson", "low": None}, "finite input bounds"),
        ({"encoder": "poisson", "low": [0.0], "high": [1.0]}, "1 input bounds for 3 inputs"),
        ({"hidden": ()}, "at least one"),
        ({"hidden": (0,)}, "positive int"),
    ],
)
def test_bad_arguments(kwargs, message):
    base = {"encoder": "linif", "low": PENDULUM_LOW, "high": PENDULUM_HIGH}
    with pytest.raises(ValueError, match=message):
        RateSNN(3, 1, **(base | kwargs))


@pytest.mark.parametrize(
    "x, message",
    [
        ([0.0, 0.0, 0.0], "torch.Tensor"),
        (torch.zeros(2, 4), "shape"),
        (torch.zeros(3, dtype=torch.float64), "dtype"),
        (torch.tensor([0.0, math.nan, 0.0]), "non-finite"),
    ],
)
def test_bad_inputs_are_rejected(x, message):
    net = RateSNN(3, 1, encoder="linif")
    with pytest.raises(ValueError, match=message):
        net(x)


TD3_CASES = [
    {"encoder": "poisson", "size": "small", "timesteps": 4},
    {"encoder": "linif", "size": "large", "timesteps": 16},
]
A2C_CASES = [
    (RateSnnA2CPolicy, {"encoder": "poisson", "size": "large", "timesteps": 8}),
    (RateSnnA2CPolicy, {"encoder": "linif", "size": "small", "timesteps": 4}),
    (DnnA2CPolicy, {"size": "large"}),
]


def _same_actions(model, loaded, obs) -> None:
    torch.manual_seed(5)
    a = model.predict(obs, deterministic=True)[0]
    torch.manual_seed(5)
    b = loaded.predict(obs, deterministic=True)[0]
    assert np.array_equal(a, b)


def _observations(env_id: str, n: int = 16) -> np.ndarray:
    env = gym.make(env_id)
    env.observation_space.seed(0)
    return np.array([env.observation_space.sample() for _ in range(n)])


@pytest.mark.parametrize("kwargs", TD3_CASES)
def test_td3_policy_is_spiking_and_round_trips(tmp_path, kwargs):
    model = TD3(
        RateSnnTD3Policy,
        "Pendulum-v1",
        learning_starts=32,
        batch_size=16,
        seed=0,
        policy_kwargs=kwargs,
    )
    model.learn(64)
    actor, critic = model.policy.actor.mu, model.policy.critic
    assert isinstance(actor, RateSNN) and isinstance(critic, SpikingQCritic)
    assert len(critic.q_networks) == 2 and all(isinstance(q, RateSNN) for q in critic.q_networks)
    assert critic.q_networks[0].in_features == 4  # observation and action
    assert actor.timesteps == kwargs["timesteps"] and actor.encoding == kwargs["encoder"]
    assert [m.out_features for m in actor.connection_layers()][:-1] == list(SIZES[kwargs["size"]])
    if kwargs["encoder"] == "poisson":  # the critic normalises the action with [-1, 1]
        assert critic.q_networks[0].encoder.low.tolist() == [*PENDULUM_LOW, -1.0]
    model.save(tmp_path / "td3")
    _same_actions(model, TD3.load(tmp_path / "td3"), _observations("Pendulum-v1"))


@pytest.mark.parametrize("policy, kwargs", A2C_CASES)
def test_a2c_policy_round_trips(tmp_path, policy, kwargs):
    model = A2C(policy, "Pendulum-v1", n_steps=8, seed=0, policy_kwargs=kwargs)
    model.learn(32)
    if policy is RateSnnA2CPolicy:
        extractor = model.policy.mlp_extractor
        assert isinstance(extractor.policy_net, RateSNN) and extractor.policy_net.out_features == 1
        assert isinstance(extractor.value_net, RateSNN) and extractor.value_net.out_features == 1
        assert isinstance(model.policy.action_net, torch.nn.Identity)
    else:
        arch = model.policy.net_arch
        assert arch == {"pi": list(SIZES["large"]), "vf": list(SIZES["large"])}
    model.save(tmp_path / "a2c")
    _same_actions(model, A2C.load(tmp_path / "a2c"), _observations("Pendulum-v1"))


def test_a2c_policy_takes_discrete_actions():
    model = A2C(
        RateSnnA2CPolicy, "CartPole-v1", n_steps=8, seed=0, policy_kwargs={"encoder": "linif"}
    )
    model.learn(16)
    assert model.policy.mlp_extractor.policy_net.out_features == 2  # logits
    assert model.predict(np.zeros(4, np.float32))[0] in (0, 1)


def test_poisson_needs_bounds_or_takes_them():
    with pytest.raises(ValueError, match="finite observation bounds"):
        A2C(RateSnnA2CPolicy, "CartPole-v1", policy_kwargs={"encoder": "poisson"})
    model = A2C(RateSnnA2CPolicy, "CartPole-v1", policy_kwargs={"obs_bounds": (-3, 3)}, seed=0)
    assert model.policy.mlp_extractor.value_net.encoder.low.tolist() == [-3.0] * 4


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"size": "huge"}, "size must be one of"),
        ({"timesteps": 32}, "timesteps must be one of"),
        ({"encoder": "population"}, "encoder must be one of"),
        ({"net_arch": [64]}, "disagrees with size"),
        ({"obs_bounds": (1.0, -1.0)}, "obs_bounds"),
    ],
)
def test_bad_policy_kwargs(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TD3(RateSnnTD3Policy, "Pendulum-v1", policy_kwargs=kwargs)
    with pytest.raises(ValueError, match=message):
        A2C(RateSnnA2CPolicy, "Pendulum-v1", policy_kwargs=kwargs)


def test_predict_rejects_non_finite_observations():
    model = TD3(RateSnnTD3Policy, "Pendulum-v1", policy_kwargs={"encoder": "linif"}, seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        model.predict(np.array([0.0, np.inf, 0.0], np.float32))
    with pytest.raises(ValueError):
        model.predict(np.zeros(5, np.float32))
