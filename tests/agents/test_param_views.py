"""PopSAN's compiled paths follow every change of its parameters through their kept views.

:func:`snn_bench.agents.param_views.views` keeps NumPy views of an actor's parameters between
calls of :func:`snn_bench.agents.small_batch.pre_tanh` (batch 1 here) and
:func:`snn_bench.agents.fused_batch.pre_tanh` (batch 40: 200 rows over 5 steps). Whatever
changes a parameter -- in place, with new memory, in another layout, a neuron's constant --
the next call must equal the module path's (a forward hook on the decoder sends a call there).
Weights on a binary grid make every sum exact, so both paths agree bit for bit.
"""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import PopSanActor, fused_batch, param_views, small_batch

pytestmark = pytest.mark.usefixtures("one_thread")


def _module_path(actor: PopSanActor, obs: torch.Tensor) -> torch.Tensor:
    handle = actor.decoder.register_forward_hook(lambda m, i, o: None)
    try:
        return actor.pre_tanh(obs)
    finally:
        handle.remove()


@pytest.fixture(params=[1, 40], ids=["small-batch", "fused-batch"])
def batch(request, batch_sizes) -> tuple[int, list[int]]:
    """A batch size and the list of the batch sizes its compiled path was called with."""
    size = request.param
    return size, batch_sizes(small_batch if size == 1 else fused_batch)


def _grid_actor(binary_grid) -> PopSanActor:
    actor = PopSanActor(5, 2, hidden=(32,))
    generator = torch.Generator().manual_seed(3)
    for part in (*actor.layers, actor.decoder):
        binary_grid(part, generator)
    return actor


def _agrees(actor: PopSanActor, obs: torch.Tensor) -> None:
    fast, reference = actor.pre_tanh(obs), _module_path(actor, obs)
    torch.testing.assert_close(fast, reference, rtol=1e-6, atol=1e-6)  # the decoder's rounding


@torch.no_grad()
def test_follows_every_change_of_the_parameters(batch, binary_grid):
    size, calls = batch
    actor = _grid_actor(binary_grid)
    obs = 1.5 * torch.randn(size, 5, generator=torch.Generator().manual_seed(4))
    _agrees(actor, obs)
    modules = (actor.encoder, actor.layers, actor.neurons, actor.decoder, actor.timesteps)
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
    assert len(calls) == 6 and set(calls) == {size}
