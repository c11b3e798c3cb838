"""Spiking neuron layers, each a small ``torch.nn.Module`` run over all timesteps at once.

Every neuron module takes the input currents of *all* ``T`` timesteps, time-major
``[T, *shape]`` (e.g. ``[T, batch, n]``: one matrix product of the layer below over
``[T * batch, in]`` gives them), and returns its output for all steps. State (current,
membrane potential, last spike) lives only inside one forward call and starts at zero, so
nothing leaks between calls, between networks or between threads; there is no registry of
neuron instances and nothing to reset. The return value is always one tensor.

The recurrences run fused (:mod:`.kernels`): one compiled loop over time per layer, with a
hand-written backward pass through time that is bit-identical to autograd through the
step-by-step definition below. Hyperparameters are constructor kwargs.

Operation counting (``snn_bench.scoring.counting``) recognises these modules by their class
attributes: ``is_spiking_neuron = True`` (every output element is one neuron update, every
non-zero element one spike) and, for the readout, ``fires = False``.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from . import kernels
from .surrogate import Surrogate, make_surrogate


def _check_sequence(x: torch.Tensor, who: str) -> None:
    if not isinstance(x, torch.Tensor) or not x.is_floating_point():
        raise ValueError(f"{who}: input must be a floating-point tensor [T, ...], got {x!r}")
    if x.dim() < 1 or x.shape[0] < 1:
        raise ValueError(f"{who}: input must be time-major [T, ...] with T >= 1, got {x.shape}")


def _check_finite(value: float, name: str, who: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{who}: {name} must be finite, got {value}")
    return value


class CurrentLIF(nn.Module):
    """Current-based leaky integrate-and-fire neurons (PopSAN's and SDDPG's neuron).

    Per timestep ``t`` with input current ``x_t`` (``W s^{l-1}_t + b``), from zero state::

        c_t = dc * c_{t-1} + x_t
        v_t = dv * v_{t-1} * (1 - s_{t-1}) + c_t
        s_t = H(v_t - vth)

    i.e. the membrane resets to zero after a spike. Defaults ``dc = 0.5``, ``dv = 0.75``,
    ``vth = 0.5`` are Tang et al.'s (CoRL 2020, PopSAN code ``NEURON_CDECAY``,
    ``NEURON_VDECAY``, ``NEURON_VTH``). Gradients use ``surrogate`` on ``u = v - vth``
    (a name from :data:`.surrogate.SURROGATES` or a :class:`.surrogate.Surrogate`).

    Shape: ``[T, *shape]`` currents in, ``[T, *shape]`` spikes (0/1, input dtype) out.
    """

    is_spiking_neuron = True

    def __init__(
        self,
        dc: float = 0.5,
        dv: float = 0.75,
        vth: float = 0.5,
        surrogate: str | Surrogate = "rectangular",
    ):
        super().__init__()
        self.dc = _check_finite(dc, "dc", "CurrentLIF")
        self.dv = _check_finite(dv, "dv", "CurrentLIF")
        self.vth = _check_finite(vth, "vth", "CurrentLIF")
        self.surrogate = make_surrogate(surrogate)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_sequence(x, "CurrentLIF")
        return kernels.lif_sequence(x, self.dc, self.dv, self.vth, self.surrogate)

    def extra_repr(self) -> str:
        return f"dc={self.dc}, dv={self.dv}, vth={self.vth}, surrogate={self.surrogate.name}"


class IF(nn.Module):
    """Integrate-and-fire neurons (no leak), for the rate-coded SNNs.

    Per timestep, from zero state, with ``reset="subtract"`` (default)::

        v_t = v_{t-1} - vth * s_{t-1} + x_t
        s_t = H(v_t - vth)

    or with ``reset="zero"``: ``v_t = v_{t-1} * (1 - s_{t-1}) + x_t``. Default ``vth = 1.0``.

    Shape: ``[T, *shape]`` currents in, ``[T, *shape]`` spikes out.
    """

    is_spiking_neuron = True
    RESETS = ("subtract", "zero")

    def __init__(
        self,
        vth: float = 1.0,
        reset: str = "subtract",
        surrogate: str | Surrogate = "rectangular",
    ):
        super().__init__()
        if reset not in self.RESETS:
            raise ValueError(f"IF: reset must be one of {self.RESETS}, got {reset!r}")
        self.vth = _check_finite(vth, "vth", "IF")
        self.reset = reset
        self.surrogate = make_surrogate(surrogate)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_sequence(x, "IF")
        return kernels.if_sequence(x, self.vth, self.reset == "zero", self.surrogate)

    def extra_repr(self) -> str:
        return f"vth={self.vth}, reset={self.reset}, surrogate={self.surrogate.name}"


class NonFiringLIF(nn.Module):
    """Non-firing current-based LIF readout: the membrane-potential decoder.

    :class:`CurrentLIF` with an infinite threshold (it never spikes, so it never resets)::

        c_t = dc * c_{t-1} + x_t
        v_t = dv * v_{t-1} + c_t

    and the output is the final membrane potential ``v_{T-1}``: a real value (a Q-value, an
    action) read out of a spiking network. ``dc = 0`` gives a plain leaky integrator
    ``v_t = dv * v_{t-1} + x_t``. Defaults as :class:`CurrentLIF`.

    Shape: ``[T, *shape]`` currents in, ``[*shape]`` final membrane potentials out.
    """

    is_spiking_neuron = True
    fires = False

    def __init__(self, dc: float = 0.5, dv: float = 0.75):
        super().__init__()
        self.dc = _check_finite(dc, "dc", "NonFiringLIF")
        self.dv = _check_finite(dv, "dv", "NonFiringLIF")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_sequence(x, "NonFiringLIF")
        return kernels.leaky_readout(x, self.dc, self.dv)

    def extra_repr(self) -> str:
        return f"dc={self.dc}, dv={self.dv}"
