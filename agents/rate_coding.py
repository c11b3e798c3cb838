"""Rate coding: real-valued inputs to spike trains, and spike trains back to values.

Encoders (input ``[batch, n]``, output time-major spikes ``[T, batch, channels]``):

* :class:`PoissonEncoder` (the seed paper on arm reach, "Spiking neural networks for robotic
  arm reaching with reinforcement learning"): each input is
  normalised to ``[0, 1]`` with fixed bounds, ``x' = clip((x - low) / (high - low), 0, 1)``,
  and every timestep draws ``s_t ~ Bernoulli(x')`` independently.
* :class:`SignedRateEncoder` (SDDPG, Tang et al., IROS 2020): each input is divided by a fixed
  scale; a *signed* input becomes two channels, ``clip(x / scale, 0, 1)`` and
  ``clip(-x / scale, 0, 1)`` (positive first), an unsigned one the first of these; then
  Bernoulli spikes as above.
* :class:`LinearIFEncoder` (seed paper on arm reach): a learnable ``nn.Linear`` fed the raw
  input at every timestep, into :class:`.neurons.IF` neurons; no normalisation.

Decoder: :class:`RateDecoder`, firing rate (spike count / T) mapped affinely, e.g. to
``2 * rate - 1`` for actions in ``[-1, 1]``.

Random draws. The two Bernoulli encoders draw from torch's global generator by default
(``seed=None``): ``torch.manual_seed`` — which SB3's ``set_random_seed`` and the harness's
seeded evaluation call — makes them reproducible. With an int ``seed`` (or after
:meth:`BernoulliEncoder.manual_seed`) an encoder draws from its own ``torch.Generator``
(one per device, seeded with ``seed``), independent of anything else in the process.

Gradients. An observation is data: it gets no gradient, only the weights downstream learn.
An input that requires grad — the action a TD3/DDPG actor feeds a spiking critic, through
which the actor learns — gets the straight-through estimate ``ds_t / dx' = 1`` for every
step (:func:`.kernels.bernoulli_spikes`, as PopSAN's stochastic encoder), times the
normalisation's derivative; the spikes' values stay exactly 0 and 1.

Operation counting (``snn_bench.scoring.counting``): the Bernoulli encoders and the rate
decoder carry ``op_role`` ``"encoder"``/``"decoder"`` (they run on the host, outside the
spiking core, one operation per output element); :class:`LinearIFEncoder` is part of the
spiking core (its ``nn.Linear`` counts MACs — its input is real-valued — over all ``T`` steps,
its IF neurons count updates and spikes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import nn

from . import kernels
from .common import check_positive_int
from .neurons import IF
from .surrogate import Surrogate


class BernoulliEncoder(nn.Module):
    """Base of the Bernoulli (Poisson-rate) encoders: rates ``[batch, C]`` to spikes.

    Subclasses define :meth:`rates`; ``forward(x)`` returns ``[T, batch, C]`` spikes from
    :func:`.kernels.bernoulli_spikes` (``s_t = 1 if u_t < rate else 0``, ``u_t ~ U[0, 1)``
    drawn for all steps at once, in the input's dtype). See the module docstring for the
    random streams and the gradient.

    Args:
        timesteps: ``T``, spike trains' length (read by operation counting).
        seed: None (torch's global generator) or an int (a private generator).
    """

    op_role = "encoder"

    def __init__(self, timesteps: int, seed: int | None = None):
        super().__init__()
        self.timesteps = check_positive_int(timesteps, "timesteps", type(self).__name__)
        self.seed: int | None = None
        self._generators: dict[str, torch.Generator] = {}
        if seed is not None:
            self.manual_seed(seed)

    def manual_seed(self, seed: int) -> None:
        """Draw from a private generator seeded with ``seed`` from now on (re-seeds it)."""
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(
                f"{type(self).__name__}: seed must be a non-negative int, got {seed!r}"
            )
        self.seed = seed
        self._generators.clear()

    def _generator(self, device: torch.device) -> torch.Generator | None:
        if self.seed is None:
            return None
        key = str(device)
        if key not in self._generators:
            generator = torch.Generator(device=device)
            generator.manual_seed(self.seed)
            self._generators[key] = generator
        return self._generators[key]

    @property
    def channels(self) -> int:
        """Number of output channels ``C``."""
        raise NotImplementedError

    def rates(self, x: torch.Tensor) -> torch.Tensor:
        """Firing probabilities ``[batch, C]`` in ``[0, 1]`` for inputs ``x`` ``[batch, n]``."""
        raise NotImplementedError

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        p = self.rates(x)
        return kernels.bernoulli_spikes(p, self.timesteps, self._generator(p.device))

    def extra_repr(self) -> str:
        return f"channels={self.channels}, timesteps={self.timesteps}, seed={self.seed}"


def _as_vector(values: Sequence[float] | torch.Tensor, name: str, who: str) -> torch.Tensor:
    t = torch.as_tensor(values, dtype=torch.float64).flatten()
    if t.numel() == 0 or not bool(torch.isfinite(t).all()):
        raise ValueError(f"{who}: {name} must be a non-empty sequence of finite numbers")
    return t


class PoissonEncoder(BernoulliEncoder):
    """Poisson-rate encoder: ``x' = clip((x - low) / (high - low), 0, 1)``, ``s_t ~ Bernoulli(x')``.

    Args:
        low, high: per-input bounds (sequences of ``n`` finite numbers, ``high > low``), e.g.
            the observation space's ``low``/``high``.
        timesteps: ``T``.
        seed: see :class:`BernoulliEncoder`.

    Shape: ``[batch, n]`` in, ``[T, batch, n]`` spikes out.
    """

    def __init__(
        self,
        low: Sequence[float] | torch.Tensor,
        high: Sequence[float] | torch.Tensor,
        timesteps: int,
        seed: int | None = None,
    ):
        super().__init__(timesteps, seed)
        low = _as_vector(low, "low", "PoissonEncoder")
        high = _as_vector(high, "high", "PoissonEncoder")
        if low.shape != high.shape or not bool((high > low).all()):
            raise ValueError(
                "PoissonEncoder: low and high must have the same length and high > low, "
                f"got {low.tolist()} and {high.tolist()}"
            )
        self.register_buffer("low", low.float())
        self.register_buffer("inv_range", (1.0 / (high - low)).float())

    @property
    def channels(self) -> int:
        return self.low.numel()

    def rates(self, x: torch.Tensor) -> torch.Tensor:
        return ((x - self.low) * self.inv_range).clamp(0.0, 1.0)


class SignedRateEncoder(BernoulliEncoder):
    """Signed rate encoder (SDDPG): a signed input becomes a positive and a negative channel.

    For input ``i`` with scale ``k_i``: unsigned, one channel ``clip(x_i / k_i, 0, 1)``;
    signed, two adjacent channels ``clip(x_i / k_i, 0, 1)``, ``clip(-x_i / k_i, 0, 1)``. Channels
    follow the inputs' order. Then Bernoulli spikes.

    Args:
        scales: positive per-input scales (``n`` of them).
        signed: per-input flags, same length.
        timesteps: ``T``.
        seed: see :class:`BernoulliEncoder`.

    Shape: ``[batch, n]`` in, ``[T, batch, n + number of signed inputs]`` spikes out.
    """

    def __init__(
        self,
        scales: Sequence[float],
        signed: Sequence[bool],
        timesteps: int,
        seed: int | None = None,
    ):
        super().__init__(timesteps, seed)
        scales = _as_vector(scales, "scales", "SignedRateEncoder")
        signed = tuple(bool(s) for s in signed)
        if len(signed) != scales.numel() or not bool((scales > 0).all()):
            raise ValueError(
                "SignedRateEncoder: scales must be positive and signed must have one flag "
                f"per input, got {scales.tolist()} and {signed}"
            )
        source, gain = [], []
        for i, (k, s) in enumerate(zip(scales.tolist(), signed, strict=True)):
            source.append(i)
            gain.append(1.0 / k)
            if s:
                source.append(i)
                gain.append(-1.0 / k)
        self.inputs = scales.numel()
        self.scales: tuple[float, ...] = tuple(scales.tolist())
        self.signed = signed
        self.register_buffer("source", torch.tensor(source), persistent=False)
        self.register_buffer("gain", torch.tensor(gain, dtype=torch.float32))

    @property
    def channels(self) -> int:
        return self.source.numel()

    def rates(self, x: torch.Tensor) -> torch.Tensor:
        return (x.index_select(-1, self.source) * self.gain).clamp(0.0, 1.0)


class LinearIFEncoder(nn.Module):
    """Linear + IF encoder: ``x_t = W x + b`` at every step into IF neurons.

    The raw input is fed at each of the ``T`` steps: :attr:`linear` runs once, as a module, on
    the input repeated over time, ``[T * batch, n]`` (time-major), so that it does (and
    operation counting sees) the work of ``T`` steps; :attr:`neuron` (an
    :class:`.neurons.IF`) integrates the currents ``[T, batch, out]``.

    Args:
        in_features, out_features: sizes of the input and of the IF population.
        timesteps: ``T``.
        vth, reset, surrogate: the :class:`.neurons.IF` (defaults 1.0, subtract, rectangular).

    Shape: ``[batch, in_features]`` in, ``[T, batch, out_features]`` spikes out.
    """

    def __init__(
        self,
        in_features: int,
        out_features: int,
        timesteps: int,
        *,
        vth: float = 1.0,
        reset: str = "subtract",
        surrogate: str | Surrogate = "rectangular",
    ):
        super().__init__()
        self.timesteps = check_positive_int(timesteps, "timesteps", "LinearIFEncoder")
        self.linear = nn.Linear(in_features, out_features)
        self.neuron = IF(vth, reset, surrogate)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        steps, batch = self.timesteps, x.shape[0]
        repeated = x.unsqueeze(0).expand(steps, *x.shape).reshape(steps * batch, -1)
        current = self.linear(repeated)
        return self.neuron(current.view(steps, batch, self.linear.out_features))

    def extra_repr(self) -> str:
        return f"timesteps={self.timesteps}"


class RateDecoder(nn.Module):
    """Firing rate to value: ``y = scale * (sum_t s_t / T) + offset`` per neuron.

    With the defaults ``scale = 2``, ``offset = -1`` (SDDPG) a rate in ``[0, 1]`` becomes an
    action in ``[-1, 1]``. No parameters.

    Shape: ``[T, batch, n]`` spikes in, ``[batch, n]`` out.
    """

    op_role = "decoder"

    def __init__(self, scale: float = 2.0, offset: float = -1.0):
        super().__init__()
        self.scale, self.offset = float(scale), float(offset)
        if not (math.isfinite(self.scale) and math.isfinite(self.offset)):
            raise ValueError(f"RateDecoder: scale and offset must be finite, got {scale}, {offset}")

    def forward(self, spikes: torch.Tensor) -> torch.Tensor:
        rates = spikes.sum(0) / spikes.shape[0]
        return rates * self.scale + self.offset

    def extra_repr(self) -> str:
        return f"scale={self.scale}, offset={self.offset}"
