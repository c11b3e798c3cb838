"""PopSAN: the population-coded spiking actor network (Tang et al., CoRL 2020).

Tang, Kumar, Yoo & Michmizos, "Deep Reinforcement Learning with Population-Coded Spiking
Neural Network for Continuous Control", 4th Conference on Robot Learning (CoRL 2020).

Network, for ``T = timesteps`` steps per inference::

    obs [B, obs_dim] --PopulationEncoder--> spikes [T, B, obs_dim * enc_pop]
      --Linear--> CurrentLIF (hidden[0]) --Linear--> CurrentLIF (hidden[1]) ...
      --Linear--> CurrentLIF (act_dim * dec_pop) --PopulationDecoder--> [B, act_dim] --tanh-->

Time batching: each ``nn.Linear`` in :attr:`PopSanActor.layers` is called once per inference,
as a module (layer 1 only where something observes it or the encoder, see below), on the
input spikes of all ``T`` steps at once, shape ``[T * B, in_features]``, time-major (row
``t * B + b`` is sample ``b`` at step ``t``); its forward hooks therefore see binary spikes of
that shape. Each neuron module in :attr:`PopSanActor.neurons` receives the currents
``[T, B, n]`` and runs its recurrence fused over time (:mod:`.kernels`).

Spike products (fp32 mode, float32 on the CPU): every layer's input is binary spikes (the
encoder's into layer 1 have density about 0.11 on the hexapod, the hidden layers' about 0.27),
so each layer computes through :class:`SpikeInputForward` (:func:`.kernels.spike_linear`: the
sum of the weight columns of the inputs that spiked, each sample's inputs that spike at the
same steps added once for all of them, and a weight gradient over the spikes only). While
the encoder is trained and nothing observes it (no hook on it, no instance ``forward``), its
spikes reach layer 1 without a graph and
:func:`.kernels.time_weighted_input` gives it its straight-through gradient from one
``[B, N] x [N, K]`` product instead of the ``[T * B, N] x [N, K]`` input gradient of layer 1
and the encoder's backward recursion. Whenever nothing observes the encoder and layer 1 (the
deterministic encoder, no hook on either, no instance ``forward`` but layer 1's
:class:`SpikeInputForward`: no operation counter), trained or not, the encoder's spikes are
not made at all: layer 1's current comes from the activations by
:func:`.kernels.regular_spike_linear` (the same value and gradients, bit for bit), and the
encoder and layer 1 are not called as modules. The spike products and the time-weighted
gradient reorder float32 sums only: the result equals the dense path within float32
rounding (a spike differs only where a membrane potential sits within that rounding of the
threshold; tested in ``tests/agents/test_spike_products.py``).
In float64 and off the CPU the layers multiply densely and the result is bit-for-bit the
step-by-step definition (tested in ``tests/agents/test_time_batching.py``).

A batch of at least :data:`.kernels.SPIKE_MIN_ROWS` rows over all steps, float32 on the CPU,
with nothing observing any module (no hook, no operation counter), runs as
:func:`.fused_batch.pre_tanh`: the same kernels in the same order without a module call, and
one autograd node for the whole actor where a graph is recorded, the same values and
gradients bit for bit (tested in ``tests/agents/test_fused_batch.py``). In bf16 mode, on a CPU
whose bfloat16 products do not run on AMX tiles, such a batch runs there too, with bfloat16 in
its dense products only (:mod:`.fused_batch`; within the bf16 mode's bounds, tested in
``tests/agents/test_fused_bf16.py``); on AMX a bf16 actor keeps the module path's dense bf16
products.

A few observations without a graph (an agent choosing its next action: fewer than
:data:`.kernels.SPIKE_MIN_ROWS` rows over all steps, float32 on the CPU, nothing observing any
module but an operation counter) run as :func:`.small_batch.pre_tanh`: the whole actor in one
compiled loop, within float32 rounding of the module path, the counter handed what each module
would have seen (tested in ``tests/agents/test_small_batch.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import pairwise

import torch
from torch import nn
from torch.nn.modules.module import _global_forward_hooks, _global_forward_pre_hooks

from . import fused_batch, kernels, small_batch
from .common import CheckedNetwork, check_sizes, run_layers, unobserved_forward
from .neurons import CurrentLIF
from .population import PopulationDecoder, PopulationEncoder
from .precision import bf16_on_tiles, layer_precision
from .surrogate import Surrogate


class SpikeInputForward:
    """The instance-level ``forward`` of an ``nn.Linear`` fed the spikes of ``steps``
    timesteps at once in fp32: :func:`.kernels.spike_linear` (the spike product on float32
    CPU spikes, ``F.linear`` otherwise). The layer stays an ``nn.Linear``, called as a
    module."""

    def __init__(self, layer: nn.Linear, steps: int = 1):
        self.layer = layer
        self.steps = steps

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return kernels.spike_linear(x, self.layer.weight, self.layer.bias, self.steps)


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
            ``obs_dim * enc_pop -> hidden... -> act_dim * dec_pop``; each ``weight``
            ``[out, in]`` is laid out input-major (the memory of ``weight.t().contiguous()``,
            strides ``(1, out)``), the layout the spike products and the batch-1 pass read,
            so no call copies it; its gradient and Adam's moments take the same layout.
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
        for layer in self.layers:  # input-major: the spike products read W^T row by row
            layer.weight = nn.Parameter(layer.weight.detach().t().contiguous().t())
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
        modules = (self.encoder, self.layers, self.neurons, self.decoder)
        if self._small_batch_inference(obs):
            return small_batch.pre_tanh(obs, *modules, self.timesteps)
        fused = self._fused_batch(obs)
        if fused is not None:
            return fused_batch.pre_tanh(
                obs.contiguous(), *modules, self.timesteps, bf16=fused == "bf16"
            )
        unseen = self._encoder_spikes_unseen(obs)
        if not (unseen or self._encoder_gradient_by_time_weights(obs)):
            return self.decoder(run_layers(self.encoder(obs), self.layers, self.neurons))
        enc, first = self.encoder, self.layers[0]
        a = enc.activation(obs).reshape(obs.shape[0], -1)
        if unseen:
            current = kernels.regular_spike_linear(
                a, self.timesteps, enc.threshold, first.weight, first.bias
            )
        else:
            current = first(enc.spike_trains(a.detach()).view(-1, first.in_features))
        current = kernels.time_weighted_input(current, a, first.weight, enc.time_weights())
        spikes = self.neurons[0](current.view(self.timesteps, -1, first.out_features))
        return self.decoder(run_layers(spikes, self.layers[1:], self.neurons[1:]))

    def _encoder_gradient_by_time_weights(self, obs: torch.Tensor) -> bool:
        """Whether this call trains the encoder through :func:`.kernels.time_weighted_input`
        (module docstring): a graph is being recorded and :meth:`_encoder_unobserved`."""
        enc = self.encoder
        return (
            torch.is_grad_enabled()
            and (enc.mean.requires_grad or enc.std.requires_grad or obs.requires_grad)
            and self._encoder_unobserved(obs)
        )

    def _encoder_spikes_unseen(self, obs: torch.Tensor) -> bool:
        """Whether nothing could see the encoder's spikes into layer 1 (module docstring), so
        that layer 1's current comes from the receptive fields' activations directly
        (:func:`.kernels.regular_spike_linear`): :meth:`_encoder_unobserved`, the deterministic
        encoder of its exact class, and layer 1 an ``nn.Linear`` with its fp32
        :class:`SpikeInputForward`, without a hook or another instance ``forward`` (an
        operation counter's observer included)."""
        enc, first = self.encoder, self.layers[0]
        forward = first.__dict__.get("forward")
        return (
            self._encoder_unobserved(obs)
            and type(enc) is PopulationEncoder
            and enc.spikes == "deterministic"
            and type(first) is nn.Linear
            and type(forward) is SpikeInputForward
            and forward.layer is first
            and not (first._forward_hooks or first._forward_pre_hooks)
        )

    def _encoder_unobserved(self, obs: torch.Tensor) -> bool:
        """Float32 on the CPU, layer 1 in fp32, and nothing observing the encoder module (no
        hook of its own or global, no instance ``forward``)."""
        enc, first = self.encoder, self.layers[0]
        return (
            obs.device.type == "cpu"
            and obs.dtype == first.weight.dtype == torch.float32
            and layer_precision(first) == "fp32"
            and "forward" not in enc.__dict__
            and not (enc._forward_hooks or enc._forward_pre_hooks)
            and not (_global_forward_hooks or _global_forward_pre_hooks)
        )

    def _small_batch_inference(self, obs: torch.Tensor) -> bool:
        """Whether this call runs as :func:`.small_batch.pre_tanh` (its module docstring): no
        graph (grad mode off, or nothing requires a gradient), float32 on the CPU, fewer than
        :data:`.kernels.SPIKE_MIN_ROWS` rows over all steps, the deterministic encoder, and
        every module of its exact class, with no hook (its own or global) and no instance
        ``forward`` but the fp32 layers' :class:`SpikeInputForward`, each possibly under an
        observer (:data:`.common.OBSERVE`)."""
        if obs.shape[0] * self.timesteps >= kernels.SPIKE_MIN_ROWS:
            return False
        if torch.is_grad_enabled() and (
            obs.requires_grad or any(p.requires_grad for p in self.parameters())
        ):
            return False
        return self._plain_modules(obs, observed=True)

    def _fused_batch(self, obs: torch.Tensor) -> str | None:
        """The precision this call runs :func:`.fused_batch.pre_tanh` in (its module
        docstring), None where it does not: at least :data:`.kernels.SPIKE_MIN_ROWS` rows over
        all steps and :meth:`_plain_modules`, nothing observed; ``"bf16"`` where every layer is
        in bf16 and the CPU's bfloat16 products do not run on AMX tiles
        (:func:`.precision.bf16_on_tiles`: there the module path's dense bf16 products are
        the fast ones)."""
        if obs.shape[0] * self.timesteps < kernels.SPIKE_MIN_ROWS:
            return None
        bf16 = layer_precision(self.layers[0]) == "bf16"
        if (bf16 and bf16_on_tiles()) or not self._plain_modules(obs, observed=False, bf16=bf16):
            return None
        return "bf16" if bf16 else "fp32"

    def _plain_modules(self, obs: torch.Tensor, observed: bool, bf16: bool = False) -> bool:
        """A float32 CPU ``obs``, the deterministic encoder, and every module of its exact
        class, with no hook (its own or global) and no instance ``forward`` but the fp32
        layers' :class:`SpikeInputForward` (where ``bf16``: every layer's bf16 ``forward`` of
        :func:`.precision.set_layer_precision` instead); each possibly under an observer
        (:data:`.common.OBSERVE`) where ``observed``."""
        if obs.dtype != torch.float32 or obs.device.type != "cpu":
            return False
        if _global_forward_hooks or _global_forward_pre_hooks:
            return False
        enc, dec, layers, neurons = self.encoder, self.decoder, self.layers, self.neurons
        if not (type(enc) is PopulationEncoder and type(dec) is PopulationDecoder):
            return False
        # the modules' own dicts, read directly: ``module.weight`` goes through
        # ``nn.Module.__getattr__``, about 1 us a read, and this runs on every call
        layer_list = list(layers._modules.values())
        neuron_list = list(neurons._modules.values())
        mean = enc._parameters["mean"]
        if mean.device.type != "cpu":
            return False

        def forward_of(module: nn.Module) -> object | None:
            return unobserved_forward(module) if observed else module.__dict__.get("forward")

        for layer in layer_list:
            forward = forward_of(layer)
            params = layer._parameters
            precision_ok = (
                layer_precision(layer) == "bf16" if bf16 else type(forward) is SpikeInputForward
            )
            if not (
                type(layer) is nn.Linear
                and precision_ok
                and forward.layer is layer
                and params["bias"] is not None
                and params["weight"].dtype == params["bias"].dtype == torch.float32
            ):
                return False
        plain = (self, enc, dec, layers, neurons, *neuron_list)
        others = (mean, enc._parameters["std"], *dec._parameters.values())
        return (
            enc.spikes == "deterministic"
            and all(p.dtype == obs.dtype for p in others)
            and all(type(n) is CurrentLIF for n in neuron_list)
            and all(forward_of(m) is None for m in plain)
            and not any(m._forward_hooks or m._forward_pre_hooks for m in (*plain, *layer_list))
        )

    def _set_layer_precision(self, precision: str) -> None:
        super()._set_layer_precision(precision)
        if precision == "fp32":
            for layer in self.layers:
                if not isinstance(layer.__dict__.get("forward"), SpikeInputForward):
                    layer.forward = SpikeInputForward(layer, self.timesteps)

    def forward_batch(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.pre_tanh_batch(obs))

    def extra_repr(self) -> str:
        return f"obs_dim={self.obs_dim}, act_dim={self.act_dim}, timesteps={self.timesteps}"
