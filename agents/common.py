"""What the spiking networks share: input validation at their public boundary (a bad
observation never reaches a network), argument checks and the time-batched feed-forward pass."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
import torch
from torch import nn

from .precision import check_precision, effective_precision, set_layer_precision


def check_input(x: torch.Tensor, size: int, dtype: torch.dtype, who: str) -> bool:
    """Validate one network input; return True if it is batched.

    ``x`` must be a ``torch.Tensor`` of ``dtype`` with shape ``(size,)`` or ``(batch, size)``,
    non-empty, and hold only finite values.

    Raises:
        ValueError: naming ``who`` and the problem (type, dtype, shape, NaN/inf).
    """
    if not isinstance(x, torch.Tensor):
        raise ValueError(f"{who}: observation must be a torch.Tensor, got {type(x).__name__}")
    if x.dtype != dtype:
        raise ValueError(f"{who}: observation dtype {x.dtype} does not match the network's {dtype}")
    if x.dim() not in (1, 2) or x.shape[-1] != size or x.numel() == 0:
        raise ValueError(
            f"{who}: observation shape {tuple(x.shape)}, expected ({size},) or (batch, {size})"
        )
    if not _all_finite(x):
        raise ValueError(f"{who}: observation holds non-finite values (NaN or inf)")
    return x.dim() == 2


def _all_finite(x: torch.Tensor) -> bool:
    """Whether every element is finite (NumPy on the CPU: one fast call for small inputs)."""
    if x.device.type == "cpu" and x.dtype in (torch.float32, torch.float64):
        return bool(np.isfinite(x.detach().numpy()).all())
    return bool(torch.isfinite(x).all())


def check_positive_int(value: int, name: str, who: str) -> int:
    """``value`` if it is a positive ``int`` (not a bool), else ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{who}: {name} must be a positive int, got {value!r}")
    return value


def check_sizes(sizes: Iterable[int], name: str, who: str) -> tuple[int, ...]:
    """A non-empty tuple of positive ints (layer widths), else ValueError."""
    sizes = tuple(sizes)
    if not sizes:
        raise ValueError(f"{who}: {name} must hold at least one layer size")
    for s in sizes:
        check_positive_int(s, name, who)
    return sizes


OBSERVE = "observe"
"""The attribute by which an instance ``forward`` that only watches its module (an operation
counter's, :class:`snn_bench.scoring.counting.OpCounter`) offers ``observe(args, output)``:
what it does on a call, without running the module, given the call's arguments and output.
Such a forward names the forward it calls as ``wraps``. A network that computes its modules in
one fused pass may then skip their calls and hand each observer what the call would have seen
(:func:`.small_batch.pre_tanh`)."""


def unobserved_forward(module: nn.Module) -> object | None:
    """``module``'s instance ``forward`` under an observer (:data:`OBSERVE`), or the instance
    ``forward`` itself if it is none; None if it has none (or only an observer of the class's
    ``forward``)."""
    forward = module.__dict__.get("forward")
    if forward is not None and callable(getattr(forward, OBSERVE, None)):
        forward = getattr(forward, "wraps", None)
        if getattr(forward, "__self__", None) is module:  # the class's bound forward
            return None if getattr(forward, "__func__", None) is type(module).forward else forward
    return forward


def run_layers(
    spikes: torch.Tensor, layers: Iterable[nn.Linear], neurons: Iterable[nn.Module]
) -> torch.Tensor:
    """Feed spikes ``[T, batch, n]`` through ``Linear -> neuron`` pairs, time-batched.

    Each ``nn.Linear`` of ``layers`` is called once, as a module, on the input of all ``T``
    steps, ``[T * batch, in]`` (time-major); its neuron module gets the currents
    ``[T, batch, out]`` and returns the next spikes. Returns the last neuron's output.
    """
    steps = spikes.shape[0]
    for layer, neuron in zip(layers, neurons, strict=True):
        current = layer(spikes.reshape(steps * spikes.shape[1], -1))
        spikes = neuron(current.view(steps, -1, layer.out_features))
    return spikes


class CheckedNetwork(nn.Module):
    """Base of the spiking networks a user calls directly (PopSAN, SDDPG, the rate SNNs).

    ``net(x)`` validates ``x`` with :func:`check_input` (a ``torch.Tensor`` of the network's
    dtype, shape ``(input_size,)`` or ``(batch, input_size)``, non-empty, finite; ValueError
    naming the network and the problem otherwise) before anything runs, then computes
    :meth:`forward_batch` on it as a batch and returns an unbatched output for an unbatched
    input.

    Inside a Stable-Baselines3 policy the check belongs to ``predict``, not to every training
    forward pass (where it costs a host synchronisation on a GPU): the policies in
    :mod:`.policies` set :attr:`check_inputs` to False on the networks they build and call
    :meth:`check` on each observation batch that ``predict`` gets.

    Precision (:mod:`.precision`): :attr:`precision` ``"fp32"`` (default, exact) or
    ``"bf16"`` (spike x weight products of every layer of :attr:`layers`, whose input is
    spikes, in bfloat16; :func:`.precision.set_layer_precision`).
    It is resolved when set, against the parameters' device, and again on a call whose input
    is on another device type: ``"bf16"`` without bfloat16 matrix units computes in fp32 after
    one warning. (Resolving when set, not on the first call, keeps the layers as they are
    inside an operation count, :class:`snn_bench.scoring.counting.OpCounter`.)

    Subclasses define ``input_size``, ``layers`` (whose first ``nn.Linear`` gives the dtype)
    and :meth:`forward_batch`.
    """

    check_inputs: bool = True
    """Validate the input of every call (False inside an SB3 policy, which checks in predict)."""
    input_size: int
    layers: nn.ModuleList
    _precision: str = "fp32"
    _resolved_on: str | None = None

    @property
    def precision(self) -> str:
        """The precision asked for: ``"fp32"`` or ``"bf16"`` (ValueError for anything else)."""
        return self._precision

    @precision.setter
    def precision(self, value: str) -> None:
        self._precision = check_precision(value, type(self).__name__)
        self._resolved_on = None
        self._resolve_precision(self.layers[0].weight.device)

    def _set_layer_precision(self, precision: str) -> None:
        for layer in self.layers:
            set_layer_precision(layer, precision)

    def _resolve_precision(self, device: torch.device) -> None:
        """Set the layers' precision for ``device`` (once per device type)."""
        if self._resolved_on != device.type:
            self._set_layer_precision(
                effective_precision(self._precision, device, type(self).__name__)
            )
            self._resolved_on = device.type

    def check(self, x: torch.Tensor) -> bool:
        """Validate ``x`` (:func:`check_input`); True if it is batched."""
        return check_input(x, self.input_size, self.layers[0].weight.dtype, type(self).__name__)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.per_sample(self.forward_batch, x)

    def forward_batch(self, x: torch.Tensor) -> torch.Tensor:
        """The network on a batch ``[batch, input_size]`` (no validation)."""
        raise NotImplementedError

    def per_sample(
        self, batch_fn: Callable[[torch.Tensor], torch.Tensor], x: torch.Tensor
    ) -> torch.Tensor:
        """``batch_fn`` applied to ``x`` ``[input_size]`` or ``[batch, input_size]``, validated
        first where :attr:`check_inputs` says so; the output unbatched for an unbatched ``x``."""
        batched = self.check(x) if self.check_inputs else x.dim() == 2
        if self._precision != "fp32":
            self._resolve_precision(x.device)
        out = batch_fn(x.reshape(-1, self.input_size))
        return out if batched else out.view(out.shape[1:])
