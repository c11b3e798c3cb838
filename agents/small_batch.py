"""PopSAN's forward pass for a few observations without a graph, in one compiled loop.

An agent choosing its next action runs its actor at batch 1. There, the arithmetic of
:class:`.popsan.PopSanActor` is small (``PopSanActor(17, 6)``: about 0.1 M additions of weights
over the spikes of ``T = 5`` steps), and the time went to the forty-odd tensor operations and
kernel calls around it: 415 us against 55-75 us for a same-size MLP, on a 2-core AMD EPYC
(AVX2). :func:`pre_tanh` runs the whole actor (receptive fields, regular spikes, every
``Linear -> CurrentLIF`` pair, the decoder) per sample and per step in one numba function,
after the encoder's own receptive fields: 234-279 us there.

The receptive fields are the encoder's own (:meth:`.population.PopulationEncoder.activation`);
the rest is the modules' arithmetic, operation for operation, in float32: the regular spikes,
each layer's current as ``bias`` plus the weights of the inputs that spiked, the LIF update of
:func:`.kernels.lif_sequence` (its own step function), the decoder's rates and weighted sums.
Only a current rounds differently from the module path: it adds its terms in another order
than the matrix product (within float32 rounding, as :func:`.kernels.spike_linear`; exactly
equal where every sum is exact, e.g. weights on a binary grid). A spike can therefore differ
only where a potential lies within that rounding of its threshold.

Which calls take this path is :meth:`.popsan.PopSanActor.pre_tanh_batch`'s choice (no graph,
float32 on the CPU, fewer than :data:`.kernels.SPIKE_MIN_ROWS` rows over all steps, no hook on
any module and no instance ``forward`` but an observer's, :data:`.common.OBSERVE`). An
operation counter's observers get the spikes the modules would have passed: a counted
evaluation takes this path too.
"""

from __future__ import annotations

import numpy as np
import torch
from numba import njit
from torch import nn

from .common import OBSERVE
from .kernels import _lif_step


@njit(cache=True, nogil=True)
def _forward_nb(acts, enc, n_steps, weights, biases, lif, dec_w, dec_b, out, enc_out, spikes_out):
    """``out[b]`` = the decoder output of sample ``b`` for its receptive-field activations
    ``acts[b]`` (``[B, O * P]``); ``enc_out`` ``[T, B, O * P]`` and each of ``spikes_out``
    ``[T, B, N]`` get the encoder's and each layer's spikes.

    ``enc`` = (threshold, ``n_steps``); ``weights``, ``biases``: each layer's weight
    transposed, ``[K, N]`` (PopSAN's input-major layout), and ``[N]`` bias; ``lif``
    ``[L, 4]`` = (dc, dv, vth, 1) per layer; ``dec_w`` ``[A, Pd]``, ``dec_b`` ``[A]``; every
    float array float32.
    """
    n_batch, n_in = acts.shape
    n_layers = len(weights)
    width = n_in
    for wt in weights:
        width = max(width, wt.shape[1])
    threshold, steps = enc[0], enc[1]
    v_enc = np.empty(n_in, np.float32)
    s_in = np.empty(width, np.float32)  # the spikes into the next layer
    idx = np.empty(width, np.int64)  # their indices
    c = np.empty((n_layers, width), np.float32)
    v = np.empty((n_layers, width), np.float32)
    s = np.empty((n_layers, width), np.float32)
    count = np.empty(dec_w.shape[0] * dec_w.shape[1], np.float32)
    for b in range(n_batch):
        a = acts[b]
        v_enc[:] = 0
        c[:] = 0
        v[:] = 0
        s[:] = 0
        count[:] = 0
        for step in range(n_steps):
            n = 0
            for k in range(n_in):  # regular spikes, then their indices
                vk = v_enc[k] + a[k]
                s_in[k] = vk > threshold
                v_enc[k] = vk - s_in[k] * threshold
                idx[n] = k
                n += s_in[k] != 0
            enc_out[step, b] = s_in[:n_in]
            for layer in range(n_layers):
                wt, bias = weights[layer], biases[layer]
                n_out = wt.shape[1]
                x = s_in  # the currents overwrite the input spikes (their indices are in idx)
                x[:n_out] = 0
                for q in range(n):  # the weights of each input that spiked, row by row
                    row = wt[idx[q]]
                    for j in range(n_out):
                        x[j] += row[j]
                for j in range(n_out):
                    x[j] = bias[j] + x[j]
                sl = s[layer]
                _lif_step(
                    x[:n_out],
                    lif[layer],
                    c[layer],
                    v[layer],
                    sl,
                    spikes_out[layer][step, b],
                    v[layer],
                    False,
                )
                n = 0
                for j in range(n_out):
                    idx[n] = j
                    n += sl[j] != 0
            last = s[n_layers - 1]
            for j in range(count.shape[0]):
                count[j] += last[j]
        n_act, dec_pop = dec_w.shape
        for k in range(n_act):
            y = np.float32(0)
            for j in range(dec_pop):
                y += (count[k * dec_pop + j] / steps) * dec_w[k, j]
            out[b, k] = y + dec_b[k]


def _array(t: torch.Tensor) -> np.ndarray:
    return np.ascontiguousarray(t.detach().numpy())


def pre_tanh(
    obs: torch.Tensor,
    encoder: nn.Module,
    layers: nn.ModuleList,
    neurons: nn.ModuleList,
    decoder: nn.Module,
    timesteps: int,
) -> torch.Tensor:
    """The decoder output ``[B, act_dim]`` of a PopSAN actor's modules for float32 CPU
    observations ``obs`` ``[B, obs_dim]`` (no graph; module docstring). A module whose
    instance ``forward`` is an observer (:data:`.common.OBSERVE`) is handed what its call would
    have seen, in the module path's order, except the currents, which are not kept: a layer's
    observer gets its input spikes and ``None`` for its output, a neuron's ``(None,)`` for its
    input and its spikes."""
    batch = obs.shape[0]
    out = torch.empty((batch, decoder.act_dim), dtype=torch.float32)
    enc_out = torch.empty((timesteps, batch, layers[0].in_features), dtype=torch.float32)
    spikes = [torch.empty((timesteps, batch, m.out_features), dtype=torch.float32) for m in layers]
    lif = np.array([(n.dc, n.dv, n.vth, 1.0) for n in neurons], dtype=np.float32)
    enc = np.array((encoder.threshold, timesteps), dtype=np.float32)
    _forward_nb(
        _array(encoder.activation(obs)).reshape(batch, -1),
        enc,
        timesteps,
        tuple(_array(layer.weight.t()) for layer in layers),
        tuple(_array(layer.bias) for layer in layers),
        lif,
        _array(decoder.weight),
        _array(decoder.bias),
        out.numpy(),
        enc_out.numpy(),
        tuple(t.numpy() for t in spikes),
    )
    _observe(encoder, (obs,), enc_out)
    inputs = [enc_out, *spikes[:-1]]
    for layer, neuron, x, s in zip(layers, neurons, inputs, spikes, strict=True):
        _observe(layer, (x.view(timesteps * batch, -1),), None)
        _observe(neuron, (None,), s)
    _observe(decoder, (spikes[-1],), out)
    return out


def _observe(module: nn.Module, args: tuple, output: torch.Tensor | None) -> None:
    observe = getattr(module.__dict__.get("forward"), OBSERVE, None)
    if observe is not None:
        observe(args, output)
