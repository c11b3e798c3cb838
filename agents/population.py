"""PopSAN's population coding: observations to spike trains and spike trains to actions.

After Tang et al., "Deep Reinforcement Learning with Population-Coded Spiking Neural Network
for Continuous Control", CoRL 2020 (PopSAN). Both are small ``torch.nn.Module``s with learnable
parameters; for operation counting (``snn_bench.scoring.counting``) they declare ``op_role``
``"encoder"``/``"decoder"``: on Loihi they ran on the x86 host, outside the spiking core.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from . import kernels
from .common import check_positive_int

SPIKE_MODES = ("deterministic", "stochastic")


class PopulationEncoder(nn.Module):
    """Gaussian receptive fields, ``pop`` neurons per observation dimension, then spikes.

    For observation dimension ``i`` and neuron ``j`` (learnable ``mean`` and ``std``, both
    ``[obs_dim, pop]``)::

        A_ij = exp(-0.5 * ((o_i - mean_ij) / std_ij)^2)

    (0 where the exponent is below :data:`.kernels.LOWEST_EXPONENT`, -87 in float32: such an
    activation never makes a spike, and the CPU's ``exp`` is several times slower there).

    Spike trains over ``T = timesteps`` steps, either ``"deterministic"`` (regular spikes; the
    PopSAN default)::

        v += A;  s = v > threshold;  v -= threshold * s        (threshold 0.999)

    or ``"stochastic"``: ``s_t ~ Bernoulli(A)`` independently at every step
    (:func:`.kernels.bernoulli_spikes`, the rate encoders' generator, from torch's global
    random generator, so seeding torch makes it reproducible). Both pass gradients straight
    through the spike (``ds/dv = 1``, resp. ``ds_t/dA = 1``), so ``mean`` and ``std`` learn.

    Initialisation (Tang et al.): means evenly spaced over ``mean_range`` = ``(-3, 3)``
    (endpoints included; the middle for ``pop = 1``), ``std = sqrt(0.15)``. Observations are
    expected z-scored and clipped to +-3 before they get here.

    Shape: ``[batch, obs_dim]`` in; ``[T, batch, obs_dim * pop]`` spikes out, the population
    axis flattened observation-major (neuron ``j`` of dimension ``i`` at ``i * pop + j``).
    """

    op_role = "encoder"

    def __init__(
        self,
        obs_dim: int,
        pop: int = 10,
        timesteps: int = 5,
        *,
        spikes: str = "deterministic",
        mean_range: tuple[float, float] = (-3.0, 3.0),
        std: float = math.sqrt(0.15),
        threshold: float = 0.999,
    ):
        super().__init__()
        for name, value in (("obs_dim", obs_dim), ("pop", pop), ("timesteps", timesteps)):
            check_positive_int(value, name, "PopulationEncoder")
        if spikes not in SPIKE_MODES:
            raise ValueError(
                f"PopulationEncoder: spikes must be one of {SPIKE_MODES}, got {spikes!r}"
            )
        low, high = (float(v) for v in mean_range)
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ValueError(f"PopulationEncoder: bad mean_range {mean_range!r}")
        if not (math.isfinite(std) and std > 0):
            raise ValueError(f"PopulationEncoder: std must be > 0, got {std}")
        self.obs_dim, self.pop, self.timesteps = obs_dim, pop, timesteps
        self.spikes = spikes
        self.threshold = float(threshold)
        centres = torch.linspace(low, high, pop) if pop > 1 else torch.tensor([(low + high) / 2])
        self.mean = nn.Parameter(centres.repeat(obs_dim, 1))
        self.std = nn.Parameter(torch.full((obs_dim, pop), float(std)))

    def activation(self, obs: torch.Tensor) -> torch.Tensor:
        """Receptive-field activations ``A`` ``[batch, obs_dim, pop]`` in ``[0, 1]``."""
        return kernels.gaussian_field(obs, self.mean, self.std)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.spike_trains(self.activation(obs).reshape(obs.shape[0], -1))

    def spike_trains(self, a: torch.Tensor) -> torch.Tensor:
        """The spikes ``[T, batch, obs_dim * pop]`` of activations ``a`` ``[batch, obs_dim *
        pop]`` (the second half of :meth:`forward`)."""
        if self.spikes == "deterministic":
            return kernels.regular_spikes(a, self.timesteps, self.threshold)
        return kernels.bernoulli_spikes(a, self.timesteps)

    def time_weights(self) -> tuple[float, ...]:
        """The straight-through gradient as weights per step: ``dL/dA = sum_t w_t dL/ds_t``.

        ``"stochastic"``: ``w_t = 1``. ``"deterministic"``: the backward pass of
        ``v_t = v_{t-1} + A - threshold * s_{t-1}`` with ``ds/dv = 1`` gives
        ``dL/dv_t = dL/ds_t + (1 - threshold) dL/dv_{t+1}``, so
        ``w_t = sum_{j=0..t} (1 - threshold)^j``.
        """
        if self.spikes == "stochastic":
            return (1.0,) * self.timesteps
        leak = 1.0 - self.threshold
        return tuple(sum(leak**j for j in range(t + 1)) for t in range(self.timesteps))

    def extra_repr(self) -> str:
        return (
            f"obs_dim={self.obs_dim}, pop={self.pop}, timesteps={self.timesteps}, "
            f"spikes={self.spikes}"
        )


class PopulationDecoder(nn.Module):
    """Per action dimension, a learnable weighted sum of its population's firing rates.

    With spike trains ``s`` ``[T, batch, act_dim * pop]`` (population axis action-major),
    rates ``r = sum_t s_t / T`` and, for action ``k``::

        y_k = sum_j weight_kj * r_{k * pop + j} + bias_k

    ``weight`` ``[act_dim, pop]``, ``bias`` ``[act_dim]``, initialised like PopSAN's grouped
    ``Conv1d`` (PyTorch's default: uniform in ``+-1/sqrt(pop)``). No output nonlinearity: the
    actor applies ``tanh`` for deterministic actions.

    Shape: ``[T, batch, act_dim * pop]`` spikes in, ``[batch, act_dim]`` out.
    """

    op_role = "decoder"

    def __init__(self, act_dim: int, pop: int = 10):
        super().__init__()
        check_positive_int(act_dim, "act_dim", "PopulationDecoder")
        check_positive_int(pop, "pop", "PopulationDecoder")
        self.act_dim, self.pop = act_dim, pop
        bound = 1.0 / math.sqrt(pop)
        self.weight = nn.Parameter(torch.empty(act_dim, pop).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.empty(act_dim).uniform_(-bound, bound))

    def forward(self, spikes: torch.Tensor) -> torch.Tensor:
        return self.readout(self.rates(spikes))

    @staticmethod
    def rates(spikes: torch.Tensor) -> torch.Tensor:
        """The firing rates ``sum_t s_t / T`` ``[batch, act_dim * pop]`` of ``spikes``."""
        return spikes.sum(0) / spikes.shape[0]

    def readout(self, rates: torch.Tensor) -> torch.Tensor:
        """``y`` ``[batch, act_dim]`` of the rates (the weighted sums above)."""
        return (rates.view(-1, self.act_dim, self.pop) * self.weight).sum(-1) + self.bias

    def count_ops(self, args: tuple, output: torch.Tensor) -> int:
        """MACs of one call: one per output neuron and sample (its rate times its weight)."""
        return args[0][0].numel()

    def extra_repr(self) -> str:
        return f"act_dim={self.act_dim}, pop={self.pop}"
