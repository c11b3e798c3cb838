"""Rate-coded spiking networks with a membrane-potential readout (seed paper on arm reach).

The spiking actors *and* critics of ``snn-td3-poisson``, ``snn-td3-linif``,
``snn-a2c-poisson`` and ``snn-a2c-linif`` (the seed paper on arm reach, "Spiking neural
networks for robotic arm reaching with reinforcement learning"). One network, for
``T = timesteps`` steps::

    x [B, n] --encoder--> spikes [T, B, .] --Linear--> IF (128) ... --Linear--> NonFiringLIF
      --> final membrane potential [B, out]  (real-valued: an action, a Q-value, a value)

Encoders (:mod:`.rate_coding`):

* ``"poisson"``: :class:`.rate_coding.PoissonEncoder`, the input normalised to ``[0, 1]``
  with fixed bounds (``low``/``high``, e.g. the observation space's), Bernoulli spikes; then
  one ``Linear -> IF`` per entry of ``hidden``.
* ``"linif"``: :class:`.rate_coding.LinearIFEncoder`, the raw input through a learnable
  ``Linear`` into IF neurons at every step; it *is* the first hidden layer (width
  ``hidden[0]``), the other entries of ``hidden`` follow as ``Linear -> IF``.

Either way the connection layers have the shapes of an MLP with hidden sizes ``hidden``
(:meth:`RateSNN.connection_layers`), the same as its DNN twin. Sizes (this project's choice;
the paper only names "small" and "large" with layers of 128): :data:`SIZES`, ``small`` = one
hidden layer of 128, ``large`` = two. ``T`` is one of :data:`TIMESTEPS` (4, 8, 16).

Neurons: :class:`.neurons.IF` (``vth`` 1.0, reset by subtraction, rectangular surrogate) in
the hidden layers, :class:`.neurons.NonFiringLIF` (``dc`` 0.5, ``dv`` 0.75) as the readout.
Time batching as in :mod:`.popsan`: each ``nn.Linear`` runs once per inference on all ``T``
steps, ``[T * B, in]``, time-major; each neuron module runs its recurrence fused over time.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

import torch
from torch import nn

from .common import CheckedNetwork, check_positive_int, check_sizes, run_layers
from .neurons import IF, NonFiringLIF
from .rate_coding import LinearIFEncoder, PoissonEncoder
from .surrogate import Surrogate

ENCODERS = ("poisson", "linif")
"""Input encodings of :class:`RateSNN`."""
SIZES: dict[str, tuple[int, ...]] = {"small": (128,), "large": (128, 128)}
"""Hidden layer widths of the named variants."""
TIMESTEPS = (4, 8, 16)
"""Accepted simulation lengths ``T``."""


def check_variant(encoder: str, size: str, timesteps: int, who: str) -> tuple[int, ...]:
    """Validate an (encoder, size, T) choice; return the hidden widths of ``size``.

    Raises:
        ValueError: an unknown encoder or size, or ``timesteps`` not in :data:`TIMESTEPS`.
    """
    if encoder not in ENCODERS:
        raise ValueError(f"{who}: encoder must be one of {ENCODERS}, got {encoder!r}")
    if size not in SIZES:
        raise ValueError(f"{who}: size must be one of {sorted(SIZES)}, got {size!r}")
    if isinstance(timesteps, bool) or timesteps not in TIMESTEPS:
        raise ValueError(f"{who}: timesteps must be one of {TIMESTEPS}, got {timesteps!r}")
    return SIZES[size]


class RateSNN(CheckedNetwork):
    """A rate-coded spiking MLP with a non-firing LIF readout (see the module docstring).

    Args:
        in_features, out_features: input size and number of readout neurons.
        hidden: widths of the IF layers (e.g. ``SIZES["small"]``).
        timesteps: ``T``, one of :data:`TIMESTEPS`.
        encoder: ``"poisson"`` or ``"linif"``.
        low, high: the Poisson encoder's input bounds (required for ``"poisson"``, unused for
            ``"linif"``); finite, ``high > low``.
        seed: the Poisson encoder's random stream (None: torch's global generator).
        vth, reset, surrogate: the :class:`.neurons.IF` neurons.
        dc, dv: the :class:`.neurons.NonFiringLIF` readout.
        precision: ``"fp32"`` (exact) or ``"bf16"`` (the products of :attr:`layers`, whose
            input is spikes, in bfloat16; the Linear+IF encoder reads real values and stays
            in the network's dtype), see :mod:`.precision`.

    Attributes:
        encoder: :class:`.rate_coding.PoissonEncoder` or :class:`.rate_coding.LinearIFEncoder`.
        layers: ``nn.ModuleList`` of the ``nn.Linear`` layers after the encoder, the last one
            driving the readout.
        neurons: ``nn.ModuleList`` of the :class:`.neurons.IF` after each layer but the last.
        readout: :class:`.neurons.NonFiringLIF`.
        timesteps: ``T`` (read by operation counting).

    ``net(x)``: ``x`` ``[in_features]`` or ``[batch, in_features]`` in the network's dtype;
    returns the final membrane potentials ``[out_features]`` or ``[batch, out_features]``.

    Raises:
        ValueError: bad arguments; (on call) an input that is not a tensor, has the wrong shape
            or dtype, or holds NaN/inf.
    """

    def __init__(
        self,
        in_features: int,
        out_features: int,
        hidden: Sequence[int] = SIZES["small"],
        timesteps: int = 8,
        *,
        encoder: str = "poisson",
        low: Sequence[float] | torch.Tensor | None = None,
        high: Sequence[float] | torch.Tensor | None = None,
        seed: int | None = None,
        vth: float = 1.0,
        reset: str = "subtract",
        surrogate: str | Surrogate = "rectangular",
        dc: float = 0.5,
        dv: float = 0.75,
        precision: str = "fp32",
    ):
        super().__init__()
        who = "RateSNN"
        hidden = check_sizes(hidden, "hidden", who)
        check_positive_int(in_features, "in_features", who)
        check_positive_int(out_features, "out_features", who)
        if isinstance(timesteps, bool) or timesteps not in TIMESTEPS:
            raise ValueError(f"{who}: timesteps must be one of {TIMESTEPS}, got {timesteps!r}")
        if encoder == "poisson":
            if low is None or high is None:
                raise ValueError(f"{who}: the poisson encoder needs finite input bounds low/high")
            self.encoder = PoissonEncoder(low, high, timesteps, seed)
            if self.encoder.channels != in_features:
                raise ValueError(
                    f"{who}: {self.encoder.channels} input bounds for {in_features} inputs"
                )
            sizes = (in_features, *hidden, out_features)
        elif encoder == "linif":
            self.encoder = LinearIFEncoder(
                in_features, hidden[0], timesteps, vth=vth, reset=reset, surrogate=surrogate
            )
            sizes = (*hidden, out_features)
        else:
            raise ValueError(f"{who}: encoder must be one of {ENCODERS}, got {encoder!r}")
        self.in_features, self.out_features = in_features, out_features
        self.encoding, self.timesteps = encoder, timesteps
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in pairwise(sizes))
        self.neurons = nn.ModuleList(IF(vth, reset, surrogate) for _ in self.layers[:-1])
        self.readout = NonFiringLIF(dc, dv)
        self.precision = precision

    def connection_layers(self) -> list[nn.Linear]:
        """Every ``nn.Linear`` in order, the Linear+IF encoder's first."""
        first = [self.encoder.linear] if isinstance(self.encoder, LinearIFEncoder) else []
        return [*first, *self.layers]

    @property
    def input_size(self) -> int:
        return self.in_features

    def forward_batch(self, x: torch.Tensor) -> torch.Tensor:
        return run_layers(self.encoder(x), self.layers, [*self.neurons, self.readout])

    def extra_repr(self) -> str:
        return (
            f"in_features={self.in_features}, out_features={self.out_features}, "
            f"encoder={self.encoding}, timesteps={self.timesteps}"
        )
