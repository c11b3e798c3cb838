"""Spiking neuron modules against hand-computed sequences of their documented equations."""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import IF, CurrentLIF, NonFiringLIF


def _column(values: list[float], dtype=torch.float64) -> torch.Tensor:
    """A ``[T, 1]`` input sequence for one neuron."""
    return torch.tensor(values, dtype=dtype).view(-1, 1)


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_current_lif_hand_computed(dtype):
    # dc 0.5, dv 0.75, vth 0.5, by hand:
    # t0: c = 1,    v = 1                       -> spike
    # t1: c = 0.5,  v = 0.75 * 1 * 0 + 0.5 = 0.5 -> no spike (strictly above vth)
    # t2: c = 0.5,  v = 0.75 * 0.5 + 0.5 = 0.875 -> spike
    # t3: c = 0.75, v = 0 + 0.75 = 0.75          -> spike (reset to zero after t2's spike)
    spikes = CurrentLIF()(_column([1.0, 0.0, 0.25, 0.5], dtype))
    assert spikes.dtype == dtype
    assert spikes.view(-1).tolist() == [1.0, 0.0, 1.0, 1.0]


def test_current_lif_kwargs_change_dynamics():
    x = _column([0.3, 0.3, 0.3])
    # no current decay, no leak, threshold 0.8: c = 0.3, 0.3, 0.3 (dc = 0); v = 0.3, 0.6, 0.9
    assert CurrentLIF(dc=0.0, dv=1.0, vth=0.8)(x).view(-1).tolist() == [0.0, 0.0, 1.0]
    # default decays: c = 0.3, 0.45, 0.525; v = 0.3, 0.675 (spike), 0.525 (spike)
    assert CurrentLIF()(x).view(-1).tolist() == [0.0, 1.0, 1.0]


def test_current_lif_surrogate_gradient_hand_computed():
    # x = (0.3, 0.2): v0 = 0.3 (u0 = -0.2, no spike), c1 = 0.35, v1 = 0.225 + 0.35 = 0.575
    # (u1 = 0.075, spike). With the rectangular surrogate (1 inside |u| < 0.5):
    # ds1/dx0 = sg(u1) * (dv * (1 - s0) + dc - dv * v0 * sg(u0)) = 0.75 + 0.5 - 0.225 = 1.025
    x = _column([0.3, 0.2]).requires_grad_()
    spikes = CurrentLIF()(x)
    assert spikes.view(-1).tolist() == [0.0, 1.0]
    (grad,) = torch.autograd.grad(spikes[1].sum(), x)
    torch.testing.assert_close(grad.view(-1), torch.tensor([1.025, 1.0], dtype=torch.float64))


@pytest.mark.parametrize(
    ("reset", "expected"),
    [
        # subtract: v = 0.75, 1.5 (spike), 1.5 - 1 + 0.75 = 1.25 (spike), 1.0 (not above 1)
        ("subtract", [0.0, 1.0, 1.0, 0.0]),
        # zero: v = 0.75, 1.5 (spike), 0 + 0.75, 1.5 (spike)
        ("zero", [0.0, 1.0, 0.0, 1.0]),
    ],
)
def test_if_hand_computed(reset, expected):
    assert IF(reset=reset)(_column([0.75] * 4)).view(-1).tolist() == expected


def test_if_threshold_kwarg():
    assert IF(vth=0.5)(_column([0.375, 0.375])).view(-1).tolist() == [0.0, 1.0]


def test_non_firing_readout_hand_computed():
    x = _column([1.0, 0.0, 0.0])
    # c = 1, 0.5, 0.25; v = 1, 0.75 + 0.5 = 1.25, 0.9375 + 0.25 = 1.1875
    out = NonFiringLIF()(x)
    assert out.shape == (1,)
    assert out.item() == 1.1875
    # dc = 0: a plain leaky integrator, v = 1, 0.75, 0.5625
    assert NonFiringLIF(dc=0.0)(x).item() == 0.5625


def test_non_firing_readout_gradient():
    x = _column([1.0, 2.0, 3.0]).requires_grad_()
    NonFiringLIF(dc=0.0, dv=0.5)(x).sum().backward()
    # v_2 = 0.25 x0 + 0.5 x1 + x2
    assert x.grad.view(-1).tolist() == [0.25, 0.5, 1.0]


@pytest.mark.parametrize("neuron", [CurrentLIF(), IF(), IF(reset="zero"), NonFiringLIF()])
def test_no_state_leaks_between_calls_or_samples(neuron):
    torch.manual_seed(0)
    x = torch.randn(5, 4, 7, dtype=torch.float64)
    first = neuron(x)
    torch.randn(5, 4, 7)  # any other work in between
    assert torch.equal(neuron(x), first)
    # every sample evolves on its own: a batch is the samples side by side
    for b in range(4):
        assert torch.equal(neuron(x[:, b : b + 1]), first[..., b : b + 1, :])
    assert isinstance(first, torch.Tensor)


def test_shapes_and_counting_protocol():
    x = torch.randn(5, 3, 8)
    assert CurrentLIF()(x).shape == (5, 3, 8)
    assert IF()(x).shape == (5, 3, 8)
    assert NonFiringLIF()(x).shape == (3, 8)
    assert CurrentLIF.is_spiking_neuron and IF.is_spiking_neuron
    assert NonFiringLIF.is_spiking_neuron and NonFiringLIF.fires is False


@pytest.mark.parametrize("neuron", [CurrentLIF(), IF(), NonFiringLIF()])
@pytest.mark.parametrize(
    "bad", [torch.zeros(3, dtype=torch.int64), torch.tensor(1.0), torch.zeros(0, 3), [1.0]]
)
def test_bad_input_is_rejected(neuron, bad):
    with pytest.raises(ValueError, match=type(neuron).__name__):
        neuron(bad)


def test_bad_kwargs_are_rejected():
    with pytest.raises(ValueError, match="reset"):
        IF(reset="halfway")
    with pytest.raises(ValueError, match="vth"):
        CurrentLIF(vth=float("nan"))
    with pytest.raises(ValueError, match="unknown surrogate"):
        CurrentLIF(surrogate="sigmoidish")
