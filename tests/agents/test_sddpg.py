"""SDDPG's spiking actor (Tang et al., IROS 2020): structure, definition, NIR, SB3 policy."""

from __future__ import annotations

import math
from itertools import pairwise

import gymnasium as gym
import nir
import numpy as np
import pytest
import torch
from snn_bench.agents import SddpgActor, SddpgPolicy, export_sddpg_nir, sddpg_to_nir
from snn_bench.agents.sddpg import NAV_INPUT_SCALES, NAV_INPUT_SIGNED
from stable_baselines3 import DDPG
from test_nir_export import _simulate

import snn_bench  # noqa: F401  (registers the envs)
from snn_bench.scoring.counting import OpCounter

NAV = "SnnBench/MaplessNav-Stage1-v0"


def nav_observations(n: int = 64, seed: int = 0) -> torch.Tensor:
    env = gym.make(NAV)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    out = []
    for _ in range(n):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
    return torch.as_tensor(np.array(out))


def test_structure_matches_the_published_weights():
    actor = SddpgActor()
    assert [tuple(layer.weight.shape) for layer in actor.layers] == [
        (256, 24),
        (256, 256),
        (256, 256),
        (2, 256),
    ]
    assert [tuple(layer.bias.shape) for layer in actor.layers] == [(256,), (256,), (256,), (2,)]
    assert all(isinstance(layer, torch.nn.Linear) for layer in actor.layers)
    for neuron in actor.neurons:
        assert (neuron.dc, neuron.dv, neuron.vth) == (0.5, 0.75, 0.5)
        assert (neuron.surrogate.name, neuron.surrogate.param) == ("rectangular", 0.5)
    assert actor.timesteps == 5 and actor.encoder.channels == 24 and actor.obs_dim == 22


def test_input_channels_are_tang_et_als():
    assert NAV_INPUT_SCALES[:4] == (math.pi, 1.0, 0.5, 2.0) and len(NAV_INPUT_SCALES) == 22
    assert NAV_INPUT_SIGNED[:4] == (True, False, False, True) and sum(NAV_INPUT_SIGNED) == 2
    beams = [0.1 * k / 17 for k in range(18)]
    obs = torch.tensor([[-math.pi / 4, 0.3, 0.25, 1.0, *beams]])
    expected = torch.tensor([[0.0, 0.25, 0.3, 0.5, 0.5, 0.0, *beams]])
    torch.testing.assert_close(SddpgActor().encoder.rates(obs), expected)


def reference_actions(actor: SddpgActor, spikes: torch.Tensor) -> torch.Tensor:
    """The step-by-step current-LIF definition (``snn_bench.agents.neurons``) on given input
    spikes ``[T, B, 24]``."""
    state = [None] * len(actor.layers)
    total = 0
    for s in spikes:
        for i, (layer, neuron) in enumerate(zip(actor.layers, actor.neurons, strict=True)):
            x = layer(s)
            c, v, prev = state[i] or (torch.zeros_like(x),) * 3
            c = neuron.dc * c + x
            v = neuron.dv * v * (1 - prev) + c
            s = (v > neuron.vth).to(x.dtype)
            state[i] = (c, v, s)
        total = total + s
    return 2 * total / spikes.shape[0] - 1


def test_time_batched_forward_is_the_step_by_step_definition():
    torch.manual_seed(0)
    actor = SddpgActor().double()
    obs = nav_observations().double()
    torch.manual_seed(1)
    actions = actor(obs)
    torch.manual_seed(1)
    spikes = actor.encoder(obs)
    assert torch.equal(actions, reference_actions(actor, spikes))
    steps = torch.arange(6, dtype=torch.float64) * 0.4 - 1  # multiples of 2 / T, minus 1
    assert torch.all((actions[..., None] - steps).abs().min(-1).values < 1e-12)


def test_layers_see_time_batched_binary_spikes_and_gradients_reach_the_weights():
    actor = SddpgActor()
    seen = []
    for layer in actor.layers:
        layer.register_forward_pre_hook(lambda m, args: seen.append(args[0]))
    obs = nav_observations(8)
    actor(obs).sum().backward()
    assert [tuple(x.shape) for x in seen] == [(40, 24), (40, 256), (40, 256), (40, 256)]
    assert all(set(x.detach().unique().tolist()) <= {0.0, 1.0} for x in seen)
    assert all(layer.weight.grad is not None for layer in actor.layers)
    single = actor(obs[0])
    assert single.shape == (2,)


def test_operation_counting_sees_the_spiking_core():
    actor = SddpgActor()
    obs = nav_observations(10)
    with torch.no_grad(), OpCounter(actor) as counter:
        for o in obs:
            actor(o[None])
            counter.end_inference()
    counts = counter.result()
    assert counts.timesteps == 5 and counts.neurons == 3 * 256 + 2
    assert counts.macs == 0 and counts.synops > 0  # every layer input is spikes
    assert counts.encoder_ops == 24 * 5 and counts.decoder_ops == 2
    assert counts.dense_synops == 5 * (24 * 256 + 2 * 256 * 256 + 256 * 2)


@pytest.mark.parametrize(
    "obs, message",
    [
        (np.zeros(22, np.float32), "torch.Tensor"),
        (torch.zeros(21), "shape"),
        (torch.zeros(3, 22, 1), "shape"),
        (torch.zeros(22, dtype=torch.float64), "dtype"),
        (torch.tensor([math.nan] + [0.0] * 21), "non-finite"),
        (torch.tensor([0.0] * 21 + [math.inf]), "non-finite"),
    ],
)
def test_bad_observations_are_rejected_before_the_network(obs, message):
    actor = SddpgActor()
    calls = []
    actor.encoder.register_forward_pre_hook(lambda m, args: calls.append(1))
    with pytest.raises(ValueError, match=message):
        actor(obs)
    assert not calls


def test_nir_export_reads_back_with_the_structure_and_parameters(tmp_path):
    torch.manual_seed(0)
    actor = SddpgActor().double()
    export_sddpg_nir(actor, tmp_path / "sddpg.nir")
    graph = nir.read(tmp_path / "sddpg.nir")
    names = ["input", "fc0", "lif0", "fc1", "lif1", "fc2", "lif2", "fc3", "lif3"]
    assert graph.edges == list(pairwise([*names, "decoder", "output"]))
    assert list(graph.nodes["input"].input_type["input"]) == [24]
    assert list(graph.nodes["output"].output_type["output"]) == [2]
    dt = graph.metadata["dt"]
    for i, (layer, neuron) in enumerate(zip(actor.layers, actor.neurons, strict=True)):
        fc, lif = graph.nodes[f"fc{i}"], graph.nodes[f"lif{i}"]
        assert isinstance(fc, nir.Affine) and isinstance(lif, nir.CubaLIF)
        assert np.array_equal(fc.weight, layer.weight.detach().numpy())
        assert np.array_equal(fc.bias, layer.bias.detach().numpy())
        np.testing.assert_allclose(1 - dt / lif.tau_syn, neuron.dc, rtol=1e-12)
        np.testing.assert_allclose(1 - dt / lif.tau_mem, neuron.dv, rtol=1e-12)
        assert np.all(lif.v_threshold == 0.5) and lif.v_threshold.shape == (layer.out_features,)
    decoder = graph.nodes["decoder"]
    assert np.array_equal(decoder.weight, 2 * np.eye(2)) and np.array_equal(decoder.bias, [-1, -1])
    meta = graph.metadata
    assert int(meta["timesteps"]) == 5
    assert np.array_equal(meta["encoder_scales"], NAV_INPUT_SCALES)
    assert np.array_equal(meta["encoder_signed"], NAV_INPUT_SIGNED)
    assert meta["encoder_channels"][:6].tolist() == [
        [0, 1],
        [0, -1],
        [1, 1],
        [2, 1],
        [3, 1],
        [3, -1],
    ]
    # and the graph, simulated from its nodes alone, acts like the actor
    obs = nav_observations().double()
    torch.manual_seed(2)
    with torch.no_grad():
        expected = actor(obs).numpy()
    torch.manual_seed(2)
    spikes = actor.encoder(obs).numpy()
    np.testing.assert_allclose(_simulate(graph, spikes).mean(0), expected, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="SddpgActor"):
        sddpg_to_nir(torch.nn.Linear(2, 2))


def test_ddpg_policy_saves_and_loads_with_identical_actions(tmp_path):
    env = gym.make(NAV)
    model = DDPG(SddpgPolicy, env, learning_starts=32, batch_size=16, seed=0)
    model.learn(64)
    assert isinstance(model.policy.actor.mu, SddpgActor)
    assert [layer.out_features for layer in model.critic.qf0 if hasattr(layer, "out_features")] == [
        512,
        512,
        512,
        1,
    ]
    model.save(tmp_path / "sddpg")
    loaded = DDPG.load(tmp_path / "sddpg", env=env)
    obs = nav_observations(20).numpy()
    torch.manual_seed(3)
    a = model.predict(obs, deterministic=True)[0]
    torch.manual_seed(3)
    b = loaded.predict(obs, deterministic=True)[0]
    assert np.array_equal(a, b)
    bad = obs[:1].copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        loaded.predict(bad, deterministic=True)


def test_policy_with_a_private_spike_stream(tmp_path):
    env = gym.make(NAV)
    kwargs = {"sddpg_kwargs": {"seed": 11, "timesteps": 8}}
    model = DDPG(SddpgPolicy, env, learning_starts=10, policy_kwargs=kwargs, seed=0)
    assert model.policy.actor.mu.timesteps == 8 and model.policy.actor.mu.encoder.seed == 11
    model.save(tmp_path / "m")
    obs = nav_observations(5).numpy()
    first = DDPG.load(tmp_path / "m").predict(obs, deterministic=True)[0]
    torch.manual_seed(123)  # the global stream does not matter
    assert np.array_equal(first, DDPG.load(tmp_path / "m").predict(obs, deterministic=True)[0])


def test_output_bias_initialisation():
    assert not torch.all(SddpgActor().layers[-1].bias == 0.26)  # PyTorch's default
    assert torch.all(SddpgActor(output_bias=0.26).layers[-1].bias == 0.26)
    policy = DDPG(SddpgPolicy, NAV, seed=0).policy
    assert torch.all(policy.actor.mu.layers[-1].bias == 0.26)  # trained from mid-range speeds
    kwargs = {"sddpg_kwargs": {"output_bias": None}}
    assert not torch.all(
        DDPG(SddpgPolicy, NAV, policy_kwargs=kwargs).actor.mu.layers[-1].bias == 0.26
    )
    # with no synaptic input, 0.26 alone fires an output neuron at 3 of 5 steps
    with torch.no_grad():
        spikes = SddpgActor().neurons[-1](torch.full((5, 1, 1), 0.26))
    assert spikes.flatten().tolist() == [0.0, 1.0, 0.0, 1.0, 1.0]
    with pytest.raises(ValueError, match="output_bias"):
        SddpgActor(output_bias=math.nan)


def test_policy_needs_the_navigation_observation():
    with pytest.raises(ValueError, match="22 observations"):
        DDPG(SddpgPolicy, "Pendulum-v1")
