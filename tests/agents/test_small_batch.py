"""PopSAN's compiled forward for a few observations equals the module-by-module path.

:func:`snn_bench.agents.small_batch.pre_tanh` runs a whole :class:`PopSanActor` in one numba
function when a call needs no graph and has fewer than ``SPIKE_MIN_ROWS`` rows over its steps
(an agent choosing an action). Its currents add their terms in another order than the matrix
product, so the actors here have weights and biases on a binary grid (multiples of 1/8), where
every current is exact in any order: then every spike is the module path's and the outputs
differ at most by the decoder's rounding. Every call that something observes (a hook, an
instance ``forward`` other than an op counter's), that records a graph, or that is not float32
on the CPU with the deterministic encoder takes the module path.
"""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import PopSanActor, kernels, small_batch

pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture
def calls(batch_sizes) -> list[int]:
    """The batch sizes :func:`small_batch.pre_tanh` was called with."""
    return batch_sizes(small_batch)


def _on_a_grid(actor: PopSanActor, seed: int, binary_grid) -> PopSanActor:
    generator = torch.Generator().manual_seed(seed)
    for part in (*actor.layers, actor.decoder):
        binary_grid(part, generator)
    return actor


def _module_path(actor: PopSanActor, obs: torch.Tensor) -> torch.Tensor:
    actor._small_batch_inference = lambda obs: False
    try:
        return actor.pre_tanh(obs)
    finally:
        del actor._small_batch_inference


@pytest.mark.parametrize(("obs_dim", "act_dim"), [(17, 6), (112, 18), (3, 2)])
def test_equals_the_module_path(obs_dim, act_dim, calls, binary_grid):
    torch.manual_seed(obs_dim)
    hidden = (256, 256) if obs_dim > 3 else (24, 5)
    actor = _on_a_grid(PopSanActor(obs_dim, act_dim, hidden=hidden), obs_dim, binary_grid)
    generator = torch.Generator().manual_seed(1)
    for batch in (1, 2, 5, 12):
        obs = 1.5 * torch.randn(batch, obs_dim, generator=generator)
        with torch.no_grad():
            fast, slow = actor.pre_tanh(obs), _module_path(actor, obs)
            assert torch.equal(actor(obs), torch.tanh(fast))
        torch.testing.assert_close(fast, slow, rtol=1e-6, atol=1e-6)  # the decoder's rounding
    assert calls == [1, 1, 2, 2, 5, 5, 12, 12]
    single = 1.5 * torch.randn(obs_dim, generator=generator)
    with torch.no_grad():
        assert actor(single).shape == (act_dim,)


def test_the_module_path_takes_every_other_call(calls, observed_calls):
    actor = PopSanActor(4, 2, hidden=(16,))
    obs = torch.randn(3, 4)
    actor.pre_tanh(obs)  # a graph: the parameters require gradients
    with torch.no_grad():
        actor.pre_tanh(torch.randn(13, 4))  # 13 x 5 steps >= SPIKE_MIN_ROWS
        assert 12 * actor.timesteps < kernels.SPIKE_MIN_ROWS
        observed_calls(actor, obs)
        assert calls == []
        actor.pre_tanh(obs)
    assert calls == [3]
    for p in actor.parameters():
        p.requires_grad_(False)
    actor.pre_tanh(obs)  # grad mode on, but nothing requires a gradient
    assert calls == [3, 3]


def test_follows_in_place_weight_updates(calls):
    actor = PopSanActor(4, 2, hidden=(16,))
    obs = torch.randn(1, 4)
    with torch.no_grad():
        before = actor.pre_tanh(obs)
        actor.decoder.bias.data += 1.0
        assert torch.allclose(actor.pre_tanh(obs), before + 1.0)
    assert calls == [1, 1]


@pytest.mark.parametrize(("obs_dim", "act_dim"), [(17, 6), (112, 18)])
def test_an_op_counter_counts_the_same_on_both_paths(obs_dim, act_dim, calls, binary_grid):
    from snn_bench.scoring.counting import OpCounter

    torch.manual_seed(obs_dim)
    actor = _on_a_grid(PopSanActor(obs_dim, act_dim), obs_dim + 1, binary_grid)
    generator = torch.Generator().manual_seed(2)
    batches = [1.5 * torch.randn(b, obs_dim, generator=generator) for b in (1, 3, 12, 1)]

    def counts(fast: bool) -> dict:
        if not fast:
            actor._small_batch_inference = lambda obs: False
        try:
            with OpCounter(actor) as counter, torch.no_grad():
                for obs in batches:
                    actor(obs)
                    counter.end_inference(len(obs))
            return counter.result().as_dict()
        finally:
            actor.__dict__.pop("_small_batch_inference", None)

    fast, slow = counts(True), counts(False)
    assert calls == [1, 3, 12, 1]
    assert fast == slow
    assert fast["synops"] > 0 and fast["spikes"] > 0 and fast["encoder_ops"] > 0
    assert "forward" not in actor.encoder.__dict__  # the counter has left
