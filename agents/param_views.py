"""NumPy views of a PopSAN actor's parameters and constants, for its compiled paths.

:func:`.fused_batch.pre_tanh` and :func:`.small_batch.pre_tanh` hand :mod:`.kernels`'
compiled loops the actor's parameters as NumPy arrays. Making those views and the constant
arrays anew on every call cost about a tenth of a HalfCheetah training batch's forward (90 of
910 us at batch 100) and about a third of a batch-1 forward, on a 2-core AMD EPYC (AVX2).
:func:`views` makes them once and keeps them while the parameters keep their memory:

* an in-place change (an optimizer step, SB3's target update through ``.data``,
  ``load_state_dict``) is seen through the views, which share the parameters' memory;
* a parameter given new memory (``p.data = ...``, ``.to(...)``, a module replaced) changes
  the key (each parameter's ``data_ptr`` and shape, and the neurons' and encoder's constants),
  so the views are made again. The views keep the memory they point into alive, so no new
  tensor can take a viewed address unless it views that same memory;
* a weight not laid out input-major (its transpose not contiguous, e.g. a user's plain
  ``nn.Parameter``), or any other parameter not contiguous, is copied into a contiguous array
  on every call, never kept.

The cache is keyed weakly by the encoder module, outside the actor (a ``deepcopy`` or pickle
of the actor never carries it).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from .kernels import LOWEST_EXPONENT


@dataclass(frozen=True)
class ActorArrays:
    """One actor's arrays (float32, each a view of its parameter where the field says so)."""

    key: tuple
    mean: np.ndarray  # the encoder's means, flat [obs_dim * pop] (view)
    std: np.ndarray  # its widths, flat (view)
    gauss: np.ndarray  # the receptive fields' constants (-0.5, lowest exponent, -inf)
    threshold: np.ndarray  # (the encoder's threshold,)
    encoder_steps: np.ndarray  # (the encoder's threshold, T)
    weights: tuple[np.ndarray, ...]  # each layer's weight transposed, [K, N] (view if input-major)
    biases: tuple[np.ndarray, ...]  # each layer's bias [N] (view)
    lif: np.ndarray  # [L, 4]: each layer's neurons' (dc, dv, vth, 1)
    decoder_weight: np.ndarray  # [act_dim, pop] (view)
    decoder_bias: np.ndarray  # [act_dim] (view)


_CACHE: weakref.WeakKeyDictionary[nn.Module, ActorArrays] = weakref.WeakKeyDictionary()


def _view(t: torch.Tensor) -> np.ndarray:
    """``t``'s memory as a C-contiguous array: a view where ``t`` is contiguous, else a copy."""
    return np.ascontiguousarray(t.detach().numpy())


def views(
    encoder: nn.Module,
    layers: nn.ModuleList,
    neurons: nn.ModuleList,
    decoder: nn.Module,
    steps: int,
) -> ActorArrays:
    """The arrays of a float32 CPU actor's modules (module docstring), every layer with a
    bias: kept from an earlier call while its key holds, else made (and kept where every
    weight is input-major)."""
    # the modules' own dicts, read directly: ``module.weight`` goes through
    # ``nn.Module.__getattr__``, about 1 us a read, and this runs on every call
    mean, std = encoder._parameters["mean"], encoder._parameters["std"]
    layer_list = list(layers._modules.values())
    neuron_list = list(neurons._modules.values())
    weights = [layer._parameters["weight"] for layer in layer_list]
    biases = [layer._parameters["bias"] for layer in layer_list]
    dec_weight, dec_bias = decoder._parameters["weight"], decoder._parameters["bias"]
    plain = (mean, std, *biases, dec_weight, dec_bias)
    key = (
        steps,
        encoder.threshold,
        *((n.dc, n.dv, n.vth) for n in neuron_list),
        *((p.data_ptr(), p.shape) for p in (*weights, *plain)),
    )
    kept = _CACHE.get(encoder)
    if kept is not None and kept.key == key:
        return kept
    arrays = ActorArrays(
        key=key,
        mean=_view(mean).reshape(-1),
        std=_view(std).reshape(-1),
        gauss=np.array((-0.5, LOWEST_EXPONENT[torch.float32], -math.inf), np.float32),
        threshold=np.array((encoder.threshold,), np.float32),
        encoder_steps=np.array((encoder.threshold, steps), np.float32),
        weights=tuple(_view(w.t()) for w in weights),
        biases=tuple(_view(b) for b in biases),
        lif=np.array([(n.dc, n.dv, n.vth, 1.0) for n in neuron_list], np.float32),
        decoder_weight=_view(dec_weight),
        decoder_bias=_view(dec_bias),
    )
    if all(t.is_contiguous() for t in (*(w.t() for w in weights), *plain)):
        _CACHE[encoder] = arrays
    else:
        _CACHE.pop(encoder, None)
    return arrays
