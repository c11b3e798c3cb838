"""Time batching is bit-for-bit the step-by-step definition (``snn_bench.agents.neurons``).

The reference here is a naive loop written from the neurons' documented equations: for every
timestep, for every layer, the ``nn.Linear`` on that step's spikes, then the neuron update, all
through autograd (surrogates as their ``torch.autograd.Function``). The implementation runs each
matrix product once over all ``T`` steps and the neuron recurrence fused over time with a
hand-written backward pass. Outputs and gradients must be ``torch.equal``.

Neuron recurrences are compared on random values. The whole actor is compared with weights,
biases and output gradients on a coarse binary grid (multiples of 1/8, float64): then every
sum a matrix product forms is exact, whatever order BLAS adds in (a ``[T * B, n]`` product and
``T`` products of ``[B, n]`` need not round alike), so any difference left is the
implementation's.
"""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import PopSanActor, kernels, make_surrogate
from snn_bench.agents.surrogate import SURROGATES

DC, DV, VTH = 0.5, 0.75, 0.5


def naive_lif(x, dc, dv, vth, spike):
    c = v = s = torch.zeros_like(x[0])
    out = []
    for t in range(x.shape[0]):
        c = dc * c + x[t]
        v = dv * v * (1 - s) + c
        s = spike(v - vth)
        out.append(s)
    return torch.stack(out)


def naive_if(x, vth, reset, spike):
    v = s = torch.zeros_like(x[0])
    out = []
    for t in range(x.shape[0]):
        v = (v * (1 - s) if reset == "zero" else v - vth * s) + x[t]
        s = spike(v - vth)
        out.append(s)
    return torch.stack(out)


def naive_readout(x, dc, dv):
    c = v = torch.zeros_like(x[0])
    for t in range(x.shape[0]):
        c = dc * c + x[t]
        v = dv * v + c
    return v


class _StraightThrough(torch.autograd.Function):
    """``s = v > threshold`` forward, ``ds/dv = 1`` backward (PopSAN's encoder spike)."""

    @staticmethod
    def forward(ctx, v, threshold):
        return (v > threshold).to(v.dtype)

    @staticmethod
    def backward(ctx, grad):
        return grad, None


def naive_actor(actor: PopSanActor, obs: torch.Tensor) -> torch.Tensor:
    """PopSAN step by step (spec equations); returns the decoder output before tanh."""
    enc, T = actor.encoder, actor.timesteps
    a = torch.exp(-0.5 * ((obs.unsqueeze(-1) - enc.mean) / enc.std) ** 2).reshape(len(obs), -1)
    state = [
        [torch.zeros(len(obs), layer.out_features, dtype=obs.dtype)] * 3 for layer in actor.layers
    ]
    v_enc = torch.zeros_like(a)
    count = 0
    for _ in range(T):
        v_enc = v_enc + a
        s = _StraightThrough.apply(v_enc, enc.threshold)
        v_enc = v_enc - s * enc.threshold
        for layer, neuron, st in zip(actor.layers, actor.neurons, state, strict=True):
            c, v, prev = st
            c = neuron.dc * c + layer(s)
            v = neuron.dv * v * (1 - prev) + c
            s = neuron.surrogate(v - neuron.vth)
            st[:] = [c, v, s]
        count = count + s
    rates = count / T
    dec = actor.decoder
    return (rates.view(-1, dec.act_dim, dec.pop) * dec.weight).sum(-1) + dec.bias


@pytest.mark.parametrize("backend", ["numba", "torch"])
@pytest.mark.parametrize("name", sorted(SURROGATES))
@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_lif_matches_naive_loop(backend, name, dtype):
    torch.manual_seed(1)
    sg = make_surrogate(name)
    x = (0.8 * torch.randn(6, 5, 67, dtype=dtype)).requires_grad_()
    g = torch.randn(6, 5, 67, dtype=dtype)
    ref = naive_lif(x, DC, DV, VTH, sg)
    (ref_grad,) = torch.autograd.grad(ref, x, g)
    out = kernels.lif_sequence(x, DC, DV, VTH, sg, backend)
    (grad,) = torch.autograd.grad(out, x, g)
    assert 0.05 < ref.mean().item() < 0.6
    assert torch.equal(out, ref) and torch.equal(grad, ref_grad)
    with torch.no_grad():
        assert torch.equal(kernels.lif_sequence(x, DC, DV, VTH, sg, backend), ref)


@pytest.mark.parametrize("backend", ["numba", "torch"])
@pytest.mark.parametrize("reset", ["subtract", "zero"])
@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_if_matches_naive_loop(backend, reset, dtype):
    torch.manual_seed(2)
    sg = make_surrogate("arctan")
    x = (0.7 * torch.randn(7, 3, 1100, dtype=dtype)).requires_grad_()  # > one kernel chunk
    g = torch.randn_like(x)
    ref = naive_if(x, 1.0, reset, sg)
    (ref_grad,) = torch.autograd.grad(ref, x, g)
    out = kernels.if_sequence(x, 1.0, reset == "zero", sg, backend)
    (grad,) = torch.autograd.grad(out, x, g)
    assert torch.equal(out, ref) and torch.equal(grad, ref_grad)


@pytest.mark.parametrize("backend", ["numba", "torch"])
def test_readout_matches_naive_loop(backend):
    torch.manual_seed(3)
    x = torch.randn(5, 4, 9, dtype=torch.float64, requires_grad=True)
    g = torch.randn(4, 9, dtype=torch.float64)
    ref = naive_readout(x, DC, DV)
    (ref_grad,) = torch.autograd.grad(ref, x, g)
    out = kernels.leaky_readout(x, DC, DV, backend)
    (grad,) = torch.autograd.grad(out, x, g)
    assert torch.equal(out, ref) and torch.equal(grad, ref_grad)


@pytest.mark.parametrize("batch", [1, 3])
def test_popsan_actor_matches_naive_loop(batch, binary_grid):
    generator = torch.Generator().manual_seed(4)
    actor = PopSanActor(3, 2, enc_pop=4, dec_pop=5, hidden=(24, 16)).double()
    for part in (*actor.layers, actor.decoder):
        binary_grid(part, generator)
    obs = 1.5 * torch.randn(batch, 3, dtype=torch.float64, generator=generator)
    # output gradients: multiples of T / 4, so that dividing the rates by T stays exact
    upstream = torch.randint(-4, 5, (batch, 2), generator=generator) * actor.timesteps / 4

    def grads(out):
        params = list(actor.parameters())
        return torch.autograd.grad((out * upstream).sum(), params)

    rates = []
    handles = [
        n.register_forward_hook(lambda m, a, o: rates.append(o.mean())) for n in actor.neurons
    ]
    out = actor.pre_tanh(obs)
    for h in handles:
        h.remove()
    assert all(0.05 < r < 0.95 for r in rates), rates  # every layer spikes, not always
    ref = naive_actor(actor, obs)
    assert torch.equal(out, ref)
    assert torch.equal(actor(obs), torch.tanh(ref))
    for got, want in zip(grads(actor.pre_tanh(obs)), grads(naive_actor(actor, obs)), strict=True):
        assert torch.equal(got, want)


def test_torch_backend_equals_numba_on_encoder():
    torch.manual_seed(5)
    a = torch.rand(4, 1500, requires_grad=True)
    g = torch.randn(5, 4, 1500)
    outs = []
    for backend in ("numba", "torch"):
        s = kernels.regular_spikes(a, 5, 0.999, backend)
        outs.append((s, *torch.autograd.grad(s, a, g)))
    assert all(torch.equal(x, y) for x, y in zip(*outs, strict=True))


def test_backend_validation():
    with pytest.raises(ValueError, match="unknown backend"):
        kernels.lif_sequence(torch.zeros(2, 3), DC, DV, VTH, make_surrogate(), "cuda-magic")
    with pytest.raises(ValueError, match="numba backend needs"):
        kernels.lif_sequence(
            torch.zeros(2, 3, dtype=torch.float16), DC, DV, VTH, make_surrogate(), "numba"
        )
