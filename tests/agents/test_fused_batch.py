"""PopSAN's fused batch path equals the module path, values and gradients, bit for bit.

:func:`snn_bench.agents.fused_batch.pre_tanh` runs the module path's kernels in the same order
without module calls, with one autograd node for the whole actor; every float32 CPU batch of at
least ``SPIKE_MIN_ROWS`` rows over its steps that nothing observes takes it. A forward hook on
the decoder (which changes nothing) sends the same call down the module path, the reference.
Both paths take their dense input gradients from :mod:`snn_bench.agents.cpu_gemm`, so each
comparison runs with either of its libraries (the ``gemm_library`` fixture).
"""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import PopSanActor, fused_batch

pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture
def calls(batch_sizes) -> list[int]:
    """The batch sizes :func:`fused_batch.pre_tanh` was called with."""
    return batch_sizes(fused_batch)


def _run(actor: PopSanActor, obs: torch.Tensor, module_path: bool):
    """The actor's output and the gradients of a fixed function of it: every parameter's and
    the observation's."""
    handle = actor.decoder.register_forward_hook(lambda m, i, o: None) if module_path else None
    actor.zero_grad(set_to_none=True)
    obs = obs.clone().requires_grad_()
    out = actor.pre_tanh(obs)
    (out * torch.linspace(-1, 1, out.shape[-1])).square().sum().backward()
    if handle is not None:
        handle.remove()
    grads = {name: p.grad for name, p in actor.named_parameters()}
    return out.detach(), {**grads, "observation": obs.grad}


@pytest.mark.parametrize(
    ("obs_dim", "act_dim", "batch"), [(17, 6, 100), (112, 18, 256), (3, 2, 13)]
)
def test_equals_the_module_path_bit_for_bit(obs_dim, act_dim, batch, calls, gemm_library):
    torch.manual_seed(obs_dim)
    hidden = (256, 256) if obs_dim > 3 else (24, 5)
    actor = PopSanActor(obs_dim, act_dim, hidden=hidden)
    obs = 1.5 * torch.randn(batch, obs_dim)
    modules = (actor.encoder, actor.layers, actor.neurons, actor.decoder, actor.timesteps, False)
    with torch.no_grad():  # every layer takes the spike product here
        assert all(g is not None for g in fused_batch._forward(obs, modules).groups)
    fused, fused_grads = _run(actor, obs, module_path=False)
    assert calls == [batch]
    assert type(actor.pre_tanh(obs).grad_fn).__name__ == "_WholeBackward"
    reference, grads = _run(actor, obs, module_path=True)
    assert calls == [batch, batch]
    assert torch.equal(fused, reference)
    for name, grad in grads.items():
        assert grad is not None and torch.equal(fused_grads[name], grad), name
    with torch.no_grad():
        assert torch.equal(actor.pre_tanh(obs), reference)  # without a graph: no node
    assert calls == [batch, batch, batch]


def test_the_module_path_takes_observed_and_other_calls(calls, observed_calls):
    actor = PopSanActor(4, 2, hidden=(16,))
    obs = torch.randn(20, 4)
    actor.pre_tanh(torch.randn(3, 4))  # too few rows: 3 x 5 steps < SPIKE_MIN_ROWS
    observed_calls(actor, obs)
    assert calls == []
    actor.pre_tanh(obs)
    assert calls == [20]


@pytest.mark.parametrize("dense", [0, 2])
def test_a_layer_too_dense_for_the_spike_product_multiplies_densely(dense, calls, gemm_library):
    """Layer ``dense`` (index) gets spikes of density about 1 and is multiplied densely."""
    torch.manual_seed(0)
    actor = PopSanActor(5, 2, hidden=(32, 32))
    with torch.no_grad():
        if dense == 0:  # receptive fields as wide as the observations: dense spikes
            actor.encoder.std.fill_(50.0)
        else:  # layer 2's neurons fire at every step: layer 3's input has density 1
            actor.layers[1].bias.fill_(10.0)
    obs = torch.randn(40, 5)
    modules = (actor.encoder, actor.layers, actor.neurons, actor.decoder, actor.timesteps, False)
    with torch.no_grad():
        groups = fused_batch._forward(obs, modules).groups
    assert [g is None for g in groups] == [i == dense for i in range(3)]
    fused, fused_grads = _run(actor, obs, module_path=False)
    assert calls == [40]
    reference, grads = _run(actor, obs, module_path=True)
    assert torch.equal(fused, reference)
    for name, grad in grads.items():
        assert torch.equal(fused_grads[name], grad), name


def test_a_weight_changed_before_the_backward_raises():
    actor = PopSanActor(5, 2, hidden=(32,))
    out = actor.pre_tanh(torch.randn(20, 5))
    assert type(out.grad_fn).__name__ == "_WholeBackward"
    with torch.no_grad():
        actor.layers[1].weight.add_(1.0)
    with pytest.raises(RuntimeError, match="modified by an inplace operation"):
        out.sum().backward()
