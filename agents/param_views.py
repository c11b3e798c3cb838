"""NumPy views of a PopSAN actor's parameters and constants, for its fused batch path.

:func:`.fused_batch.pre_tanh` hands :mod:`.kernels`' compiled loops the actor's parameters as
NumPy arrays. Making those views and the constant arrays anew in every kernel call cost about
a tenth of a HalfCheetah training batch's forward (90 of 910 us at batch 100, 2-core AMD EPYC
with AVX2, 2026-12-22). :func:`views` makes them once and keeps them while the parameters keep
their memory:

* an in-place change (an optimizer step, SB3's target update through ``.data``,
  ``load_state_dict``) is seen through the views, which share the parameters' memory;
* a parameter given new memory (``p.data = ...``, ``.to(...)``, a module replaced) changes
  the key (each parameter's ``data_ptr`` and shape, and the neurons' constants), so the views
  are made again. The views keep the memory they point into alive, so no new tensor can take
  a viewed address unless it views that same memory;
* a weight not laid out input-major (its transpose not contiguous, e.g. a user's plain
  ``nn.Parameter``), or any other parameter not contiguous, is copied into a contiguous array
  on every call, never kept.

The cache is keyed weakly by the encoder module, outside the actor (a ``deepcopy`` or pickle
of the actor never carries it).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from .kernels import _gauss_constants


@dataclass(frozen=True)
class ActorArrays:
    """One actor's arrays (float32; each a view of its parameter where contiguous)."""

    key: tuple
    mean: np.ndarray  # the encoder's means, flat [obs_dim * pop]
    std: np.ndarray  # its widths, flat
    gauss: np.ndarray  # the receptive fields' constants (-0.5, lowest exponent, -inf)
    weights: tuple[np.ndarray, ...]  # each layer's weight transposed, [K, N]
    biases: tuple[np.ndarray, ...]  # each layer's bias [N]
    lif: np.ndarray  # [L, 4]: each layer's neurons' (dc, dv, vth, 1)


_CACHE: weakref.WeakKeyDictionary[nn.Module, ActorArrays] = weakref.WeakKeyDictionary()


def _view(t: torch.Tensor) -> np.ndarray:
    """``t``'s memory as a C-contiguous array: a view where ``t`` is contiguous, else a copy."""
    return np.ascontiguousarray(t.detach().numpy())


def views(encoder: nn.Module, layers: nn.ModuleList, neurons: nn.ModuleList) -> ActorArrays:
    """The arrays of a float32 CPU actor's encoder, layers (each with a bias) and neurons
    (module docstring): kept from an earlier call while their key holds, else made (and kept
    where every parameter is viewed, not copied)."""
    # the modules' own dicts, read directly: ``module.weight`` goes through
    # ``nn.Module.__getattr__``, about 1 us a read, and this runs on every call
    mean, std = encoder._parameters["mean"], encoder._parameters["std"]
    layer_list = list(layers._modules.values())
    neuron_list = list(neurons._modules.values())
    weights = [layer._parameters["weight"] for layer in layer_list]
    biases = [layer._parameters["bias"] for layer in layer_list]
    plain = (mean, std, *biases)
    key = (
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
        gauss=_gauss_constants(mean),
        weights=tuple(_view(w.t()) for w in weights),
        biases=tuple(_view(b) for b in biases),
        lif=np.array([(n.dc, n.dv, n.vth, 1.0) for n in neuron_list], np.float32),
    )
    if all(t.is_contiguous() for t in (*(w.t() for w in weights), *plain)):
        _CACHE[encoder] = arrays
    else:
        _CACHE.pop(encoder, None)
    return arrays
