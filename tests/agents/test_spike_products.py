"""The spike products of the fp32 mode equal the dense ones within float32 rounding.

:func:`snn_bench.agents.kernels.spike_linear` adds up the weight columns of the inputs that
spiked instead of multiplying by every zero (given the timesteps its input holds, once for all
the steps at which an input spikes), and computes the weight gradient the same way;
:func:`snn_bench.agents.kernels.time_weighted_input` gives PopSAN's encoder its gradient from
one product over the batch instead of one over all ``T`` steps. Both reorder float32 sums, so
they are compared with the dense path:

* on weights of a coarse binary grid (multiples of 1/8), where every sum is exact in any
  order, outputs are ``torch.equal`` and gradients equal within a few float32 ulps;
* on random weights, each current within the standard bound of a reordered sum,
  ``(n + 1) * 2^-24 * (|b| + sum |W|)`` over the ``n`` spikes of its row;
* everything else (real-valued or dense input, float64, a hooked encoder) takes the dense
  path bit for bit.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch
from snn_bench.agents import PopSanActor, kernels
from snn_bench.agents.popsan import SpikeInputForward
from torch import nn

EPS = 2.0**-24


def _spikes(rows: int, cols: int, density: float, seed: int = 0) -> torch.Tensor:
    generator = torch.Generator().manual_seed(seed)
    return (torch.rand(rows, cols, generator=generator) < density).float()


def _activations(batch: int, cols: int, seed: int = 0) -> torch.Tensor:
    """Activations ``[batch, cols]`` in ``[0, 1)``, most near 0 (as the encoder's)."""
    generator = torch.Generator().manual_seed(seed)
    return torch.rand(batch, cols, generator=generator) ** 4


def _spike_trains(steps: int, batch: int, cols: int, seed: int = 0) -> torch.Tensor:
    """Regular spike trains ``[steps * batch, cols]`` (time-major), as PopSAN's encoder makes
    them: most inputs silent, an input that spikes mostly spiking at several steps."""
    a = _activations(batch, cols, seed)
    return kernels.regular_spikes(a, steps, 0.999).reshape(steps * batch, cols)


def _dense_twin(actor: PopSanActor) -> PopSanActor:
    """``actor`` with plain ``nn.Linear`` layers and the encoder trained through its own
    backward pass: the dense path."""
    twin = copy.deepcopy(actor)
    for layer in twin.layers:
        del layer.forward
    twin.encoder.register_forward_hook(lambda m, i, o: None)  # a hook: no time weights
    return twin


def _run(actor: PopSanActor, obs: torch.Tensor, upstream: torch.Tensor):
    actor.zero_grad(set_to_none=True)
    out = actor.pre_tanh(obs)
    (out * upstream).sum().backward()
    return out.detach(), {name: p.grad.clone() for name, p in actor.named_parameters()}


@pytest.mark.parametrize("density", [0.02, 0.11, 0.3])
@pytest.mark.parametrize("steps", [1, 5, 7, kernels.SPIKE_MAX_STEPS + 1])
def test_spike_linear_equals_dense_on_a_grid(density: float, steps: int, binary_grid) -> None:
    """Any ``steps`` (90 rows: 7 does not divide them and 9 is above ``SPIKE_MAX_STEPS``, so
    their rows are summed one by one) and independent spikes: the groups of inputs spiking at
    the same steps are small."""
    generator = torch.Generator().manual_seed(1)
    layer = nn.Linear(300, 64)
    binary_grid(layer, generator)
    x = _spikes(90, 300, density).requires_grad_()
    g = torch.randint(-8, 9, (90, 64), generator=generator) / 8
    got = kernels.spike_linear(x, layer.weight, layer.bias, steps)
    want = nn.functional.linear(x, layer.weight, layer.bias)
    assert torch.equal(got, want)
    grads = torch.autograd.grad(got, (x, layer.weight, layer.bias), g)
    wants = torch.autograd.grad(want, (x, layer.weight, layer.bias), g)
    for a, b in zip(grads, wants, strict=True):
        assert torch.equal(a, b)


@pytest.mark.parametrize("steps", [1, 5])
def test_spike_linear_within_the_rounding_bound_of_a_reordered_sum(steps: int) -> None:
    """The hexapod's layer 1 on spike trains of 5 steps, grouped by the steps at which each
    input spikes (``steps=5``) or row by row (``steps=1``); the weight gradient's group sums
    span several blocks of samples (``kernels._SUMS_BYTES``)."""
    torch.manual_seed(2)
    layer = nn.Linear(1120, 256)
    x = _spike_trains(5, 128, 1120)
    assert 0.05 < float(x.mean()) < 0.3
    n_groups = int(kernels._spike_groups(x, steps)[1][-1])
    assert n_groups * 256 * 4 > 2 * kernels._SUMS_BYTES
    got = kernels.spike_linear(x, layer.weight, layer.bias, steps).double()
    exact = nn.functional.linear(x.double(), layer.weight.double(), layer.bias.double())
    n = x.sum(1, keepdim=True).double()
    scale = layer.bias.double().abs() + x.double() @ layer.weight.double().abs().t()
    assert bool(((got - exact).abs() <= (n + 1) * EPS * scale).all())
    g = torch.randn(640, 256)
    weight = layer.weight.detach().requires_grad_()
    (gw,) = torch.autograd.grad(kernels.spike_linear(x, weight, layer.bias, steps), weight, g)
    exact_gw = g.double().t() @ x.double()
    count = x.sum(0).double()
    bound = (count + 1) * EPS * (g.double().abs().t() @ x.double())
    assert bool(((gw.double() - exact_gw).abs() <= bound).all())


@pytest.mark.parametrize("steps", [1, 3, 5, kernels.SPIKE_MAX_STEPS])
def test_spike_groups_rebuild_the_spikes_and_count_them(steps: int) -> None:
    """The groups of :func:`kernels._spike_groups_nb` give back every spike of every sample
    and step, the inputs of a group in ascending order, and the spike count that decides
    between the spike product and the dense one."""
    batch, cols = 40, 70
    x = _spike_trains(steps, batch, cols, seed=steps)
    most = min(cols, (1 << steps) - 1)
    gptr = np.empty(batch + 1, np.int32)
    gcode, gstart = np.empty(batch * most + 1, np.int32), np.empty(batch * most + 1, np.int32)
    idx = np.empty(batch * cols, np.int32)
    binary, spikes = kernels._spike_groups_nb(x.numpy(), steps, gptr, gcode, gstart, idx)
    assert binary and spikes == int(x.sum())
    rebuilt = torch.zeros(steps, batch, cols)
    for b in range(batch):
        codes = gcode[gptr[b] : gptr[b + 1]]
        assert len(set(codes.tolist())) == len(codes) and (codes > 0).all()
        for g in range(gptr[b], gptr[b + 1]):
            inputs = idx[gstart[g] : gstart[g + 1]]
            assert len(inputs) and (np.diff(inputs) > 0).all()
            for t in range(steps):
                rebuilt[t, b, inputs] = float(gcode[g] >> t & 1)
    assert torch.equal(rebuilt.reshape(steps * batch, cols), x)
    x[3, 5] = 0.5
    assert not kernels._spike_groups_nb(x.numpy(), steps, gptr, gcode, gstart, idx)[0]


def test_dense_spikes_take_the_dense_product_bit_for_bit() -> None:
    """Above :data:`kernels.SPIKE_DENSITY_LIMIT` (counted over all steps) the layer multiplies
    densely, with enough rows for the spike product otherwise."""
    layer = nn.Linear(30, 8)
    x = _spikes(kernels.SPIKE_MIN_ROWS * 5, 30, kernels.SPIKE_DENSITY_LIMIT + 0.2)
    assert torch.equal(kernels.spike_linear(x, layer.weight, layer.bias, 5), layer(x))


@pytest.mark.parametrize(
    "x",
    [
        torch.rand(20, 30),  # real values
        _spikes(20, 30, 0.7),  # dense spikes
        _spikes(20, 30, 0.1).double(),  # float64
        torch.zeros(0, 30),  # empty
        _spikes(kernels.SPIKE_MIN_ROWS - 1, 30, 0.1),  # few rows
    ],
    ids=["real", "dense", "float64", "empty", "few-rows"],
)
def test_spike_linear_is_linear_elsewhere(x: torch.Tensor) -> None:
    layer = nn.Linear(30, 8).to(x.dtype)
    assert torch.equal(kernels.spike_linear(x, layer.weight, layer.bias), layer(x))


def test_a_layer_follows_its_weight_through_data_updates() -> None:
    """SB3's target networks are updated through ``.data`` (no version bump): nothing about
    the weight may be kept between calls."""
    torch.manual_seed(3)
    layer = nn.Linear(50, 20)
    forward = SpikeInputForward(layer)
    x = _spikes(80, 50, 0.2)
    for _ in range(2):
        want = nn.functional.linear(x, layer.weight, layer.bias)
        torch.testing.assert_close(forward(x), want, rtol=0, atol=1e-5)
        layer.weight.data.mul_(0.5)


@pytest.mark.parametrize("spikes", ["deterministic", "stochastic"])
def test_time_weights_are_the_encoders_straight_through_gradient(spikes: str) -> None:
    torch.manual_seed(4)
    actor = PopSanActor(6, 2, encoder=spikes)
    a = torch.rand(7, 60, dtype=torch.float64, requires_grad=True)
    g = torch.randn(actor.timesteps, 7, 60, dtype=torch.float64)
    torch.manual_seed(5)
    (want,) = torch.autograd.grad(actor.encoder.spike_trains(a), a, g)
    weights = actor.encoder.time_weights()
    got = sum(w * g[t] for t, w in enumerate(weights))
    torch.testing.assert_close(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("batch", [1, 32])
def test_popsan_actor_equals_the_dense_path_on_a_grid(batch: int, binary_grid) -> None:
    generator = torch.Generator().manual_seed(6)
    actor = PopSanActor(12, 3, hidden=(64, 48))
    for part in (*actor.layers, actor.decoder):
        binary_grid(part, generator)
    twin = _dense_twin(actor)
    obs = 1.5 * torch.randn(batch, 12, generator=generator)
    upstream = torch.randint(-4, 5, (batch, 3), generator=generator) * actor.timesteps / 4
    out, grads = _run(actor, obs, upstream)
    want, wants = _run(twin, obs, upstream)
    assert torch.equal(out, want)
    for name, grad in grads.items():
        torch.testing.assert_close(grad, wants[name], rtol=1e-5, atol=1e-6, msg=name)
    forwards = [layer.__dict__["forward"] for layer in actor.layers]
    assert all(isinstance(f, SpikeInputForward) and f.steps == actor.timesteps for f in forwards)


def test_popsan_actor_close_to_the_dense_path_on_random_weights() -> None:
    """The hexapod's actor: currents differ by rounding only, so a spike differs only where a
    membrane potential sits at the threshold; with none flipped, everything is close."""
    torch.manual_seed(7)
    actor = PopSanActor(112, 18)
    twin = _dense_twin(actor)
    obs = torch.randn(64, 112).clamp(-3, 3)
    spikes: dict[str, list[torch.Tensor]] = {"sparse": [], "dense": []}
    for name, net in (("sparse", actor), ("dense", twin)):
        hooks = [
            n.register_forward_hook(lambda m, i, o, seen=spikes[name]: seen.append(o))
            for n in net.neurons
        ]
        with torch.no_grad():
            net(obs)
        for h in hooks:
            h.remove()
    flipped = sum(int((a != b).sum()) for a, b in zip(*spikes.values(), strict=True))
    total = sum(s.numel() for s in spikes["dense"])
    assert flipped <= 1e-4 * total, (flipped, total)
    if flipped == 0:
        upstream = torch.randn(64, 18)
        out, grads = _run(actor, obs, upstream)
        want, wants = _run(twin, obs, upstream)
        torch.testing.assert_close(out, want, rtol=1e-5, atol=1e-5)
        for name, grad in grads.items():
            scale = float(wants[name].abs().max())
            torch.testing.assert_close(grad, wants[name], rtol=1e-4, atol=1e-5 * scale, msg=name)


def test_an_observed_encoder_takes_the_dense_path() -> None:
    actor = PopSanActor(4, 2, hidden=(16, 8))
    seen = []
    actor.encoder.register_forward_hook(lambda m, i, o: seen.append(o))
    actor(torch.randn(3, 4)).sum().backward()
    assert len(seen) == 1 and seen[0].shape == (5, 3, 40)
    assert actor.encoder.mean.grad is not None


def test_a_global_hook_sees_the_encoder() -> None:
    actor = PopSanActor(4, 2, hidden=(16, 8))
    seen = []
    handle = nn.modules.module.register_module_forward_hook(
        lambda m, i, o: seen.append(m) if m is actor.encoder else None
    )
    try:
        actor(torch.randn(3, 4)).sum().backward()
    finally:
        handle.remove()
    assert seen == [actor.encoder]


@pytest.mark.parametrize(
    ("batch", "steps", "dtype", "scale"),
    [
        (64, 5, torch.float32, 1.0),  # grouped from the activations
        (20, 7, torch.float32, 1.0),  # grouped, one group per code of 7 bits
        (8, 5, torch.float32, 1.0),  # too few rows: made, then multiplied densely
        (64, 9, torch.float32, 1.0),  # too many steps to group: made, summed row by row
        (64, 5, torch.float32, 4.0),  # too many spikes: made, then multiplied densely
        (64, 5, torch.float64, 1.0),  # float64: made, then multiplied densely
    ],
    ids=["grouped", "grouped-7", "few-rows", "steps-9", "dense", "float64"],
)
def test_regular_spike_linear_is_spike_linear_of_the_spikes_bit_for_bit(
    batch: int, steps: int, dtype: torch.dtype, scale: float
) -> None:
    """The layer-1 current made from the activations (the spikes never stored where they are
    grouped) is ``spike_linear`` of the encoder's spikes, value and gradients."""
    torch.manual_seed(9)
    a = (scale * _activations(batch, 90, seed=steps)).clamp(max=1).to(dtype)
    layers = [nn.Linear(90, 24).to(dtype) for _ in range(2)]
    layers[1].load_state_dict(layers[0].state_dict())
    g = torch.randn(steps * batch, 24, dtype=dtype)
    got = kernels.regular_spike_linear(a, steps, 0.999, layers[0].weight, layers[0].bias)
    x = kernels.regular_spikes(a, steps, 0.999).reshape(steps * batch, 90)
    want = kernels.spike_linear(x, layers[1].weight, layers[1].bias, steps)
    assert torch.equal(got, want)
    (got * g).sum().backward()
    (want * g).sum().backward()
    for mine, theirs in zip(layers[0].parameters(), layers[1].parameters(), strict=True):
        assert torch.equal(mine.grad, theirs.grad)


def test_popsan_layers_are_input_major_and_so_are_their_gradients() -> None:
    """PopSAN's layer weights are laid out as their transposes, the layout the spike products
    read; the weight gradients come in the same layout (autograd keeps them without a copy) and
    Adam steps them as it does contiguous weights."""
    torch.manual_seed(10)
    actor = PopSanActor(12, 3, hidden=(64, 48))
    twin = copy.deepcopy(actor)
    for layer in twin.layers:
        layer.weight = nn.Parameter(layer.weight.detach().contiguous())
    obs = torch.randn(32, 12)
    made = []  # the weight gradients as the spike products make them, before autograd stores them
    for layer in actor.layers:
        layer.weight.register_hook(lambda grad: made.append(grad.stride()))
    optimisers = [torch.optim.Adam(net.parameters(), lr=1e-3, fused=True) for net in (actor, twin)]
    for _ in range(2):
        for net, optimiser in zip((actor, twin), optimisers, strict=True):
            optimiser.zero_grad(set_to_none=True)
            net(obs).square().sum().backward()
            optimiser.step()
    strides = [(1, layer.out_features) for layer in actor.layers]
    assert [layer.weight.stride() for layer in actor.layers] == strides
    assert sorted(made) == sorted(strides * 2)  # each layer's, each step
    for layer, other in zip(actor.layers, twin.layers, strict=True):
        assert torch.equal(layer.weight, other.weight)


def test_unseen_encoder_spikes_give_the_module_path_bit_for_bit() -> None:
    """Layer 1's current from the activations (nothing observing the encoder or layer 1)
    equals the path through the two modules, trained and without a graph."""
    torch.manual_seed(11)
    actor = PopSanActor(30, 4, hidden=(64, 48))
    twin = copy.deepcopy(actor)
    seen = []
    twin.layers[0].register_forward_hook(lambda m, i, o: seen.append(i[0].shape))
    obs = torch.randn(40, 30).clamp(-3, 3)
    upstream = torch.randn(40, 4)
    assert actor._encoder_spikes_unseen(obs) and not twin._encoder_spikes_unseen(obs)
    out, grads = _run(actor, obs, upstream)
    want, wants = _run(twin, obs, upstream)
    assert torch.equal(out, want)
    for name, grad in grads.items():
        assert torch.equal(grad, wants[name]), name
    with torch.no_grad():
        assert torch.equal(actor(obs), twin(obs))
    assert seen == [(5 * 40, 300)] * 2


@pytest.mark.parametrize(("shape", "steps"), [((5, 4, 3), 5), ((4, 3), 0), ((4, 3), 2.0)])
def test_regular_spike_linear_rejects_bad_input(shape: tuple[int, ...], steps) -> None:
    layer = nn.Linear(3, 2)
    with pytest.raises(ValueError, match="regular_spike_linear"):
        kernels.regular_spike_linear(torch.rand(shape), steps, 0.999, layer.weight, layer.bias)
