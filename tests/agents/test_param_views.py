"""PopSAN's fused batch path follows every change of its parameters through its kept views.

:func:`snn_bench.agents.param_views.views` keeps NumPy views of an actor's parameters between
calls of :func:`snn_bench.agents.fused_batch.pre_tanh` (batch 40 here: 200 rows over 5 steps).
Whatever changes a parameter -- in place, with new memory, in another layout, a neuron's
constant -- the next call must equal the module path's (a forward hook on the decoder sends a
call there), bit for bit.
"""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import PopSanActor, fused_batch, param_views

pytestmark = pytest.mark.usefixtures("one_thread")


def _module_path(actor: PopSanActor, obs: torch.Tensor) -> torch.Tensor:
    handle = actor.decoder.register_forward_hook(lambda m, i, o: None)
    try:
        return actor.pre_tanh(obs)
    finally:
        handle.remove()


def _agrees(actor: PopSanActor, obs: torch.Tensor) -> None:
    assert torch.equal(actor.pre_tanh(obs), _module_path(actor, obs))


@torch.no_grad()
def test_follows_every_change_of_the_parameters(batch_sizes):
    calls = batch_sizes(fused_batch)
    torch.manual_seed(3)
    actor = PopSanActor(5, 2, hidden=(32,))
    obs = 1.5 * torch.randn(40, 5, generator=torch.Generator().manual_seed(4))
    _agrees(actor, obs)
    modules = (actor.encoder, actor.layers, actor.neurons)
    kept = param_views.views(*modules)
    assert param_views.views(*modules) is kept  # nothing changed: the same views

    actor.layers[0].weight.add_(0.125)  # in place, as an optimizer step
    actor.decoder.bias.sub_(0.5)
    _agrees(actor, obs)
    assert param_views.views(*modules) is kept

    actor.neurons[0].vth = 0.25  # a neuron's constant
    _agrees(actor, obs)
    kept = param_views.views(*modules)

    first = actor.layers[0]
    first.weight.data = -first.weight.data  # new memory, still input-major
    _agrees(actor, obs)
    assert param_views.views(*modules) is not kept

    second = actor.layers[1]
    second.weight.data = second.weight.data.contiguous()  # new memory, output-major
    assert not second.weight.t().is_contiguous()
    _agrees(actor, obs)
    second.weight.mul_(0.5)  # in place in that layout: copied on every call, never kept
    _agrees(actor, obs)
    assert param_views.views(*modules) is not param_views.views(*modules)
    assert calls == [40] * 6
