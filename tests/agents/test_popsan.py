"""PopSanActor: structure, layout, hooks, dtypes, bad input, population coding."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from snn_bench.agents import (
    CurrentLIF,
    PopSanActor,
    PopulationDecoder,
    PopulationEncoder,
    kernels,
)
from torch import nn

pytestmark = pytest.mark.usefixtures("one_thread")


def test_structure_is_inspectable():
    actor = PopSanActor(17, 6)
    assert actor.encoder.mean.shape == actor.encoder.std.shape == (17, 10)
    assert [(m.in_features, m.out_features) for m in actor.layers] == [
        (170, 256),
        (256, 256),
        (256, 60),
    ]
    assert all(type(m) is nn.Linear for m in actor.layers)
    assert isinstance(actor.layers, nn.ModuleList)
    assert all(isinstance(n, CurrentLIF) for n in actor.neurons)
    assert actor.decoder.weight.shape == (6, 10) and actor.decoder.bias.shape == (6,)
    assert actor.timesteps == 5
    small = PopSanActor(3, 2, enc_pop=4, dec_pop=3, hidden=(8,), timesteps=7)
    assert [(m.in_features, m.out_features) for m in small.layers] == [(12, 8), (8, 6)]
    assert small.encoder.timesteps == 7


def test_encoder_initialisation_is_tang_et_al():
    enc = PopulationEncoder(2, pop=5)
    assert torch.allclose(enc.mean, torch.tensor([-3.0, -1.5, 0.0, 1.5, 3.0]).repeat(2, 1))
    assert torch.allclose(enc.std, torch.full((2, 5), math.sqrt(0.15)))
    assert PopulationEncoder(1, pop=1).mean.item() == 0.0


def test_encoder_layout_is_observation_major_and_regular():
    enc = PopulationEncoder(2, pop=3, timesteps=4)
    with torch.no_grad():
        enc.mean.copy_(torch.tensor([[0.0, 5.0, 9.0], [9.0, 9.0, 0.0]]))
    spikes = enc(torch.tensor([[0.0, 0.0]]))
    # A = 1 exactly at a centre, ~0 far away: neurons (0, 0) and (1, 2) fire at every step
    assert spikes.shape == (4, 1, 6)
    assert spikes[:, 0].tolist() == [[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]] * 4
    # A = 0.5: v = 0.5, 1.0 (spike, v -> 0.001), 0.501, 1.001 (spike)
    half = math.sqrt(2 * math.log(2) * 0.15)
    spikes = PopulationEncoder(1, pop=1, timesteps=4)(torch.tensor([[half]]))
    assert spikes.view(-1).tolist() == [0.0, 1.0, 0.0, 1.0]


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
@pytest.mark.parametrize("backend", ["numba", "torch"])
def test_receptive_fields_are_zero_below_the_lowest_exponent(dtype, backend):
    edge = (-2 * kernels.LOWEST_EXPONENT[dtype]) ** 0.5  # -0.5 z^2 = the lowest exponent
    z = torch.tensor([1.0, edge - 0.01, edge + 0.01, edge + 5.0], dtype=dtype)
    mean = (-z).view(1, 4).requires_grad_(True)
    obs, std = torch.zeros(1, 1, dtype=dtype), torch.ones(1, 4, dtype=dtype)
    a = kernels.gaussian_field(obs, mean, std, backend)
    exact = torch.exp(-0.5 * ((obs.unsqueeze(-1) - mean) / std) ** 2).detach()
    assert torch.equal(a.detach()[0, 0, :2], exact[0, 0, :2])
    assert (a.detach()[0, 0, :2] > 0).all() and (a.detach()[0, 0, 2:] == 0).all()
    (grad,) = torch.autograd.grad(a.sum(), mean)
    assert torch.isfinite(grad).all() and (grad[0, :2] != 0).all() and (grad[0, 2:] == 0).all()


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_receptive_fields_equal_the_torch_expression_bit_for_bit(dtype):
    """The compiled loops (flat over a sample's neurons, so they vectorise) give the torch
    expression's values and gradients bit for bit, at a size past any vector width and a
    population of 10 (not a multiple of it), some exponents below the lowest; a zero
    ``std`` at its mean gives nan as torch does, not an error."""
    gen = torch.Generator().manual_seed(0)
    obs = (2 * torch.randn(37, 13, generator=gen, dtype=dtype)).clamp(-3, 3)
    mean = torch.linspace(-3, 3, 10, dtype=dtype).repeat(13, 1)
    std = 0.05 + 0.5 * torch.rand(13, 10, generator=gen, dtype=dtype)
    upstream = torch.randn(37, 13, 10, generator=gen, dtype=dtype)
    results = []
    for backend in ("numba", "torch"):
        inputs = [t.clone().requires_grad_(True) for t in (obs, mean, std)]
        a = kernels.gaussian_field(*inputs, backend)
        results.append([a.detach(), *torch.autograd.grad(a, inputs, upstream)])
    assert all(torch.equal(x, y) for x, y in zip(*results, strict=True))
    a = results[0][0]
    assert (a == 0).float().mean() > 0.01 and (a > 0).float().mean() > 0.5
    at_mean = [torch.zeros(1, 1, dtype=dtype), torch.zeros(1, 2, dtype=dtype)]
    for backend in ("numba", "torch"):
        a = kernels.gaussian_field(*at_mean, torch.tensor([[0.0, 1.0]], dtype=dtype), backend)
        assert torch.isnan(a[0, 0, 0]) and a[0, 0, 1] == 1


def test_stochastic_encoder_rate_and_gradient():
    torch.manual_seed(0)
    enc = PopulationEncoder(1, pop=1, timesteps=4000, spikes="stochastic")
    obs = torch.tensor([[0.3]])
    spikes = enc(obs)
    a = enc.activation(obs).item()
    assert abs(spikes.mean().item() - a) < 0.03
    spikes.sum().backward()  # straight through: d(sum of spikes)/dA = T
    z = (0.3 - enc.mean.item()) / enc.std.item()
    expected = 4000 * a * z / enc.std.item()  # dA/dmean = A z / std
    assert enc.mean.grad.item() == pytest.approx(expected, rel=1e-6)


def test_decoder_weighted_rates():
    dec = PopulationDecoder(2, pop=2)
    with torch.no_grad():
        dec.weight.copy_(torch.tensor([[1.0, 2.0], [-1.0, 0.5]]))
        dec.bias.copy_(torch.tensor([0.1, -0.2]))
    spikes = torch.zeros(4, 1, 4)
    spikes[:, 0, 0] = 1.0  # action 0, neuron 0: rate 1
    spikes[:2, 0, 3] = 1.0  # action 1, neuron 1: rate 0.5
    out = dec(spikes)
    torch.testing.assert_close(out, torch.tensor([[1.1, 0.05]]))
    assert dec.count_ops((spikes,), out) == 4


def test_actions_batched_and_single():
    """The action is ``tanh`` of the decoder output, depends on the observation, and a single
    observation gives exactly its row of the batched result."""
    torch.manual_seed(0)
    actor = PopSanActor(5, 3)
    obs = 2 * torch.randn(8, 5)
    out = actor(obs)
    assert out.shape == (8, 3)
    assert len(torch.unique(out[:, 0])) > 1, "the same action for every observation"
    assert torch.equal(actor(obs[2]), out[2])
    assert torch.equal(actor.pre_tanh(obs).tanh(), out)


def test_works_in_float64():
    actor = PopSanActor(4, 2).double()
    out = actor(torch.randn(3, 4, dtype=torch.float64))
    assert out.dtype == torch.float64
    out.sum().backward()
    assert actor.layers[0].weight.grad.dtype == torch.float64


def test_torch_fallback_is_bit_identical(monkeypatch):
    """Off the CPU (or in another dtype) the kernels run as torch ops: same bits."""
    torch.manual_seed(0)
    actor = PopSanActor(4, 2, hidden=(32, 16)).double()
    obs = torch.randn(6, 4, dtype=torch.float64)

    def run():
        actor.zero_grad()
        out = actor(obs)
        out.sum().backward()
        return [out.detach(), *(p.grad.clone() for p in actor.parameters())]

    native = run()
    monkeypatch.setattr(kernels, "_use_numba", lambda x, backend: False)
    fallback = run()
    assert all(torch.equal(a, b) for a, b in zip(native, fallback, strict=True))
    low = PopSanActor(4, 2, hidden=(16,)).to(torch.bfloat16)  # no numba kernel for bfloat16
    assert low(torch.randn(3, 4).to(torch.bfloat16)).dtype == torch.bfloat16


def test_hooks_see_time_batched_binary_spikes():
    actor = PopSanActor(4, 2, hidden=(16, 8))
    seen = []
    for layer in actor.layers:
        layer.register_forward_hook(lambda m, args, out: seen.append(args[0]))
    actor(torch.randn(3, 4))
    assert [tuple(x.shape) for x in seen] == [(15, 40), (15, 16), (15, 8)]
    assert all(bool(((x == 0) | (x == 1)).all()) for x in seen)
    # time-major rows: row t * batch + b is sample b at step t
    single = []
    actor.layers[0].register_forward_hook(lambda m, args, out: single.append(args[0]))
    obs = torch.randn(3, 4)
    actor(obs)
    batched = single[-1].view(5, 3, 40)
    actor(obs[1:2])
    assert torch.equal(single[-1], batched[:, 1])


def test_state_does_not_leak_between_calls_or_actors():
    torch.manual_seed(0)
    a, b = PopSanActor(4, 2), PopSanActor(4, 2)
    obs = torch.randn(2, 4)
    first = a(obs)
    b(torch.randn(2, 4))
    a(torch.randn(5, 4))
    assert torch.equal(a(obs), first)


@pytest.mark.parametrize(
    ("obs", "message"),
    [
        (torch.zeros(3), "shape"),
        (torch.zeros(2, 5), "shape"),
        (torch.zeros(1, 2, 4), "shape"),
        (torch.zeros(0, 4), "shape"),
        (torch.zeros(4, dtype=torch.float64), "dtype"),
        (torch.zeros(4, dtype=torch.int32), "dtype"),
        (torch.tensor([0.0, float("nan"), 0.0, 0.0]), "non-finite"),
        (torch.tensor([[0.0, 0.0, float("inf"), 0.0]]), "non-finite"),
        (np.zeros(4, dtype=np.float32), "torch.Tensor"),
    ],
)
def test_bad_observations_are_rejected_before_the_network(obs, message):
    actor = PopSanActor(4, 2)
    calls = []
    actor.encoder.register_forward_pre_hook(lambda m, args: calls.append(1))
    with pytest.raises(ValueError, match=message):
        actor(obs)
    assert not calls


@pytest.mark.parametrize(
    "kwargs",
    [
        {"hidden": (0, 4)},
        {"timesteps": 0},
        {"enc_pop": 1.5},
        {"encoder": "poisson"},
        {"std": -1.0},
        {"dec_pop": 0},
    ],
)
def test_bad_constructor_arguments(kwargs):
    with pytest.raises(ValueError):
        PopSanActor(4, 2, **kwargs)
