"""PopSAN: the population-coded spiking actor network (Tang et al., CoRL 2020).

Tang, Kumar, Yoo & Michmizos, "Deep Reinforcement Learning with Population-Coded Spiking
Neural Network for Continuous Control", 4th Conference on Robot Learning (CoRL 2020).

Network, for ``T = timesteps`` steps per inference::

    obs [B, obs_dim] --PopulationEncoder--> spikes [T, B, obs_dim * enc_pop]
      --Linear--> CurrentLIF (hidden[0]) --Linear--> CurrentLIF (hidden[1]) ...
      --Linear--> CurrentLIF (act_dim * dec_pop) --PopulationDecoder--> [B, act_dim] --tanh-->

Time batching: each ``nn.Linear`` in :attr:`PopSanActor.layers` is called once per inference,
as a module, on the input spikes of all ``T`` steps at once, shape ``[T * B, in_features]``,
time-major (row ``t * B + b`` is sample ``b`` at step ``t``); its forward hooks therefore see
binary spikes of that shape. Each neuron module in :attr:`PopSanActor.neurons` receives the
currents ``[T, B, n]`` and runs its recurrence fused over time (:mod:`.kernels`). The result
is bit-for-bit the step-by-step definition (tested).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import pairwise

import torch
from torch import nn

from .common import CheckedNetwork, check_sizes, run_layers
from .neurons import CurrentLIF
from .population import PopulationDecoder, PopulationEncoder
from .surrogate import Surrogate


class PopSanActor(CheckedNetwork):
    """The PopSAN deterministic actor: observation in, action in ``[-1, 1]`` out.

    Args:
        obs_dim, act_dim: observation and action sizes.
        enc_pop, dec_pop: neurons per observation / action dimension (Tang et al.: 10, 10).
        hidden: sizes of the hidden LIF layers (Tang et al.: 256, 256).
        timesteps: ``T``, simulation steps per inference (Tang et al.: 5).
        encoder: ``"deterministic"`` (regular spikes, Tang et al.'s default) or
            ``"stochastic"`` (Bernoulli), see :class:`.population.PopulationEncoder`.
        mean_range, std: the encoder's initial receptive fields (Tang et al.: ``(-3, 3)``,
            ``sqrt(0.15)``).
        dc, dv, vth, surrogate: the :class:`.neurons.CurrentLIF` of every layer (Tang et al.:
            0.5, 0.75, 0.5, rectangular).
        precision: ``"fp32"`` (exact) or ``"bf16"`` (every layer's spike x weight products in
            bfloat16), see :mod:`.precision` and :class:`.common.CheckedNetwork`.

    Attributes:
        encoder: :class:`.population.PopulationEncoder`, ``mean``/``std`` ``[obs_dim, enc_pop]``.
        layers: ``nn.ModuleList`` of the ``nn.Linear`` connection layers in order,
            ``obs_dim * enc_pop -> hidden... -> act_dim * dec_pop``.
        neurons: ``nn.ModuleList`` of the :class:`.neurons.CurrentLIF` after each layer.
        decoder: :class:`.population.PopulationDecoder`, ``weight`` ``[act_dim, dec_pop]``,
            ``bias`` ``[act_dim]``.
        timesteps: ``T`` (read by operation counting).

    ``actor(obs)`` takes the observation as it reaches the encoder (normalise before), shape
    ``[obs_dim]`` or ``[batch, obs_dim]`` in the actor's dtype (float32 unless ``.double()``),
    and returns ``tanh`` of the decoder output, shape ``[act_dim]`` or ``[batch, act_dim]``;
    :meth:`pre_tanh` returns the decoder output itself (SAC's Gaussian mean).

    Raises:
        ValueError: (on call) an observation that is not a tensor, has the wrong shape or
            dtype, or holds NaN/inf; it never reaches the network
            (:class:`.common.CheckedNetwork`).
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        *,
        enc_pop: int = 10,
        dec_pop: int = 10,
        hidden: Sequence[int] = (256, 256),
        timesteps: int = 5,
        encoder: str = "deterministic",
        mean_range: tuple[float, float] = (-3.0, 3.0),
        std: float = math.sqrt(0.15),
        dc: float = 0.5,
        dv: float = 0.75,
        vth: float = 0.5,
        surrogate: str | Surrogate = "rectangular",
        precision: str = "fp32",
    ):
        super().__init__()
        hidden = check_sizes(hidden, "hidden", "PopSanActor")
        self.obs_dim, self.act_dim, self.timesteps = obs_dim, act_dim, timesteps
        self.encoder = PopulationEncoder(
            obs_dim, enc_pop, timesteps, spikes=encoder, mean_range=mean_range, std=std
        )
        self.decoder = PopulationDecoder(act_dim, dec_pop)
        sizes = (obs_dim * enc_pop, *hidden, act_dim * dec_pop)
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in pairwise(sizes))
        self.neurons = nn.ModuleList(CurrentLIF(dc, dv, vth, surrogate) for _ in self.layers)
        self.precision = precision

    @property
    def input_size(self) -> int:
        return self.obs_dim

    def pre_tanh(self, obs: torch.Tensor) -> torch.Tensor:
        """The decoder output (before ``tanh``) for ``obs``; shapes as :meth:`forward`."""
        return self.per_sample(self.pre_tanh_batch, obs)

    def pre_tanh_batch(self, obs: torch.Tensor) -> torch.Tensor:
        """:meth:`pre_tanh` of a batch ``[batch, obs_dim]`` (no validation)."""
        spikes = run_layers(self.encoder(obs), self.layers, self.neurons)
        return self.decoder(spikes)

    def forward_batch(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.pre_tanh_batch(obs))

    def extra_repr(self) -> str:
        return f"obs_dim={self.obs_dim}, act_dim={self.act_dim}, timesteps={self.timesteps}"
