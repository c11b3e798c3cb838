"""Fused time recurrences of the spiking neurons and spike encoders, with their exact backward.

A feed-forward SNN does not need to loop over time around its matrix products: once a layer's
input current for all ``T`` steps is known (one matrix product over ``[T * batch, in]``), only
the neuron's elementwise recurrence runs step by step. This module runs that recurrence in one
compiled loop (numba, for float32/float64 tensors on the CPU) or in a tight loop of elementwise
torch ops (any other device or dtype), and computes the backward pass through time by hand.

Exactness contract: every neuron and encoder function here performs, element by element, the
same floating-point operations in the same order as the step-by-step definitions
(:mod:`.neurons`) evaluated by autograd, including where two gradient contributions meet
(IEEE addition is commutative, and no value here receives more than two contributions, except
an encoder activation, which sums its ``T`` contributions last step first, as autograd's
engine does). Outputs and gradients are therefore bit-identical to the naive loop (tested in
``tests/agents/test_time_batching.py``); numba compiles without fast-math, so nothing is
reassociated or fused into FMAs.

Layout: every sequence tensor is time-major, ``[T, *shape]``; kernels see it as ``[T, E]``.

Public entry points (autograd-aware; gradients flow to the inputs):

* :func:`lif_sequence` — current-based LIF, ``c_t = dc c_{t-1} + x_t``,
  ``v_t = dv v_{t-1} (1 - s_{t-1}) + c_t``, ``s_t = H(v_t - vth)``.
* :func:`if_sequence` — IF, ``v_t = v_{t-1} - vth s_{t-1} + x_t`` (reset by subtraction) or
  ``v_t = v_{t-1} (1 - s_{t-1}) + x_t`` (reset to zero), ``s_t = H(v_t - vth)``.
* :func:`leaky_readout` — non-firing current-based LIF; returns ``v_{T-1}``.
* :func:`regular_spikes` — PopSAN's deterministic encoder spikes, ``v += a``, ``s = v > th``,
  ``v -= th s``, straight-through gradient ``ds/dv = 1``.
* :func:`bernoulli_spikes` — ``s_t ~ Bernoulli(a)`` for each step, straight-through ``ds/da = 1``.
* :func:`gaussian_field` — PopSAN's receptive fields ``exp(-0.5 ((o - mean) / std)^2)``, the
  torch expression's operations and gradients in one compiled loop around ``torch.exp``
  (0 where the exponent is below :data:`LOWEST_EXPONENT`, at the edge of the normal range).

Spike products (not bit-exact; within float32 rounding, see their docstrings):

* :func:`spike_linear` — a layer fed binary spikes: the sum of the weight columns of the
  inputs that spiked (once for all the steps at which an input spikes), and its weight
  gradient over the spikes only.
* :func:`regular_spike_linear` — :func:`spike_linear` of :func:`regular_spikes`, the spikes'
  groups found from the activations without making the spikes.
* :func:`time_weighted_input` — the gradient a spike generator with a straight-through,
  time-weighted gradient gets through the layer it feeds, from one product over the batch.

Memory: the neuron Functions save only their input currents; the backward pass recomputes the
forward recurrence chunk by chunk (cheaper than storing and reloading the potentials).
Double backward is not supported.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from numba import njit

from . import cpu_gemm
from .precision import bf16_mm
from .surrogate import Surrogate

BACKENDS = ("auto", "numba", "torch")
"""``auto``: numba for float32/float64 CPU tensors, torch otherwise."""


def _use_numba(x: torch.Tensor, backend: str) -> bool:
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; known: {BACKENDS}")
    native = x.device.type == "cpu" and x.dtype in (torch.float32, torch.float64)
    if backend == "numba" and not native:
        raise ValueError(f"the numba backend needs a float32/float64 CPU tensor, got {x.dtype}")
    return native if backend == "auto" else backend == "numba"


def _constants(x: torch.Tensor, *values: float) -> np.ndarray:
    """Scalars in the tensor's dtype, so the compiled loop rounds exactly as torch does."""
    return np.array(values, dtype=np.float32 if x.dtype == torch.float32 else np.float64)


def _surrogate_constants(sg: Surrogate) -> tuple[float, float, float]:
    """``(param, pi/2 * param, param/2)``: the scalars :mod:`.surrogate` multiplies by."""
    return sg.param, math.pi / 2 * sg.param, sg.param / 2


def _flat(t: torch.Tensor) -> np.ndarray:
    """The ``[T, E]`` NumPy view of a contiguous time-major CPU tensor (shares memory)."""
    return t.detach().numpy().reshape(t.shape[0], t.numel() // t.shape[0])


# ----------------------------------------------------------------------------- numba kernels
# Each kernel walks the elements in chunks of _CHUNK (state in L1 cache), every chunk through
# all timesteps; the inner loops are branch-free so that LLVM vectorises them. ``p`` holds the
# constants in the data dtype; each kernel's comment gives their order.

_CHUNK = 1024


@njit(cache=True, nogil=True, error_model="numpy")
def _derivative(v, vth, kind, p, k, out):
    """``out[:m] = sigma'(v - vth)`` as :meth:`SpikeFunction.derivative` computes it;
    ``p[k:k+4] = (one, param, pi/2 * param, param/2)``. Numpy's error model: the divisions
    of the fast-sigmoid and arctan derivatives vectorise (no check for a zero divisor)."""
    one = p[k]
    if kind == 0:
        w = p[k + 1]
        for i in range(v.shape[0]):
            out[i] = (abs(v[i] - vth) < w) * one  # arithmetic, not a branch: vectorises
    elif kind == 1:
        slope = p[k + 1]
        for i in range(v.shape[0]):
            d = slope * abs(v[i] - vth) + one
            out[i] = one / (d * d)
    else:
        c1, c2 = p[k + 2], p[k + 3]
        for i in range(v.shape[0]):
            a = c1 * (v[i] - vth)
            out[i] = (one / (a * a + one)) * c2


@njit(cache=True, nogil=True, inline="always")
def _lif_step(xt, p, c, v, s, s_out, v_out, save_v):
    """One timestep for a chunk: update the state ``c``, ``v``, ``s`` in place from the input
    ``xt``, write the spikes to ``s_out`` and, if ``save_v``, the potentials to ``v_out``;
    p = (dc, dv, vth, one)."""
    dc, dv, vth, one = p[0], p[1], p[2], p[3]
    for i in range(xt.shape[0]):
        ci = dc * c[i] + xt[i]
        vi = dv * v[i] * (one - s[i]) + ci
        c[i] = ci
        v[i] = vi
        s[i] = (vi - vth) > 0
        s_out[i] = s[i]
        if save_v:
            v_out[i] = vi


@njit(cache=True, nogil=True)
def _lif_forward_nb(x, p, s_out):  # p = (dc, dv, vth, one)
    n_t, n = x.shape
    c = np.empty(_CHUNK, x.dtype)
    v = np.empty(_CHUNK, x.dtype)
    s = np.empty(_CHUNK, x.dtype)
    for lo in range(0, n, _CHUNK):
        hi = min(lo + _CHUNK, n)
        c[:] = 0
        v[:] = 0
        s[:] = 0
        for t in range(n_t):
            _lif_step(x[t, lo:hi], p, c, v, s, s_out[t, lo:hi], v, False)


@njit(cache=True, nogil=True)
def _lif_backward_nb(gs, x, p, kind, gx):  # p = (dc, dv, vth, one, param, c1, c2)
    n_t, n = gs.shape
    dc, dv, vth, one = p[0], p[1], p[2], p[3]
    c = np.empty(_CHUNK, gs.dtype)
    v = np.empty(_CHUNK, gs.dtype)
    s = np.empty(_CHUNK, gs.dtype)
    # the chunk's forward pass, recomputed; step t at [t * _CHUNK, t * _CHUNK + m) (1-D
    # buffers: rows of a local 2-D array defeat LLVM's vectoriser)
    vs = np.empty(n_t * _CHUNK, gs.dtype)
    ss = np.empty(n_t * _CHUNK, gs.dtype)
    gv = np.empty(_CHUNK, gs.dtype)  # gradient w.r.t. v_{t+1}, then v_t
    gc = np.empty(_CHUNK, gs.dtype)  # gradient w.r.t. c_{t+1}, then c_t
    d = np.empty(_CHUNK, gs.dtype)
    for lo in range(0, n, _CHUNK):
        hi = min(lo + _CHUNK, n)
        m = hi - lo
        c[:] = 0
        v[:] = 0
        s[:] = 0
        for t in range(n_t):
            row = slice(t * _CHUNK, t * _CHUNK + m)
            _lif_step(x[t, lo:hi], p, c, v, s, ss[row], vs[row], True)
        for t in range(n_t - 1, -1, -1):
            row = slice(t * _CHUNK, t * _CHUNK + m)
            gt, vt, st, out = gs[t, lo:hi], vs[row], ss[row], gx[t, lo:hi]
            _derivative(vt, vth, kind, p, 3, d)
            if t == n_t - 1:
                for i in range(m):
                    gi = gt[i] * d[i]
                    gv[i] = gi
                    gc[i] = gi
                    out[i] = gi
            else:
                for i in range(m):
                    # s_t resets v_{t+1} through (1 - s_t); v_t leaks into v_{t+1} as dv * v_t
                    g = gt[i] + (-(gv[i] * (dv * vt[i])))
                    gvi = g * d[i] + gv[i] * (one - st[i]) * dv
                    gci = gvi + gc[i] * dc
                    gv[i] = gvi
                    gc[i] = gci
                    out[i] = gci


@njit(cache=True, nogil=True, inline="always")
def _if_step(xt, p, to_zero, v, s, s_out, v_out, save_v):
    """One IF timestep for a chunk, as :func:`_lif_step`; p = (vth, one)."""
    vth, one = p[0], p[1]
    for i in range(xt.shape[0]):
        vi = v[i] * (one - s[i]) + xt[i] if to_zero else v[i] - vth * s[i] + xt[i]
        v[i] = vi
        s[i] = (vi - vth) > 0
        s_out[i] = s[i]
        if save_v:
            v_out[i] = vi


@njit(cache=True, nogil=True)
def _if_forward_nb(x, p, to_zero, s_out):  # p = (vth, one)
    n_t, n = x.shape
    v = np.empty(_CHUNK, x.dtype)
    s = np.empty(_CHUNK, x.dtype)
    for lo in range(0, n, _CHUNK):
        hi = min(lo + _CHUNK, n)
        v[:] = 0
        s[:] = 0
        for t in range(n_t):
            _if_step(x[t, lo:hi], p, to_zero, v, s, s_out[t, lo:hi], v, False)


@njit(cache=True, nogil=True)
def _if_backward_nb(gs, x, p, kind, to_zero, gx):  # p = (vth, one, param, c1, c2)
    n_t, n = gs.shape
    vth, one = p[0], p[1]
    v = np.empty(_CHUNK, gs.dtype)
    s = np.empty(_CHUNK, gs.dtype)
    vs = np.empty(n_t * _CHUNK, gs.dtype)  # the chunk's forward pass, as in _lif_backward_nb
    ss = np.empty(n_t * _CHUNK, gs.dtype)
    d = np.empty(_CHUNK, gs.dtype)
    for lo in range(0, n, _CHUNK):
        hi = min(lo + _CHUNK, n)
        m = hi - lo
        v[:] = 0
        s[:] = 0
        for t in range(n_t):
            row = slice(t * _CHUNK, t * _CHUNK + m)
            _if_step(x[t, lo:hi], p, to_zero, v, s, ss[row], vs[row], True)
        for t in range(n_t - 1, -1, -1):
            row = slice(t * _CHUNK, t * _CHUNK + m)
            gt, vt, st, out = gs[t, lo:hi], vs[row], ss[row], gx[t, lo:hi]
            _derivative(vt, vth, kind, p, 1, d)
            if t == n_t - 1:
                for i in range(m):
                    out[i] = gt[i] * d[i]
            elif to_zero:
                nxt = gx[t + 1, lo:hi]
                for i in range(m):
                    g = gt[i] + (-(nxt[i] * vt[i]))
                    out[i] = g * d[i] + nxt[i] * (one - st[i])
            else:
                nxt = gx[t + 1, lo:hi]
                for i in range(m):
                    g = gt[i] + (-nxt[i]) * vth
                    out[i] = g * d[i] + nxt[i]


@njit(cache=True, nogil=True)
def _readout_forward_nb(x, p, v_out):  # p = (dc, dv)
    n_t, n = x.shape
    dc, dv = p[0], p[1]
    c = np.zeros(n, x.dtype)
    v_out[:] = 0
    for t in range(n_t):
        for i in range(n):
            c[i] = dc * c[i] + x[t, i]
            v_out[i] = dv * v_out[i] + c[i]


@njit(cache=True, nogil=True)
def _readout_backward_nb(g, n_t, p, gx):  # p = (dc, dv)
    dc, dv = p[0], p[1]
    gv = g.copy()
    gx[n_t - 1] = g
    for t in range(n_t - 2, -1, -1):
        for i in range(g.shape[0]):
            gv[i] = gv[i] * dv
            gx[t, i] = gv[i] + gx[t + 1, i] * dc


@njit(cache=True, nogil=True)
def _regular_forward_nb(a, p, s_out):  # p = (threshold,)
    n_t, n = s_out.shape
    th = p[0]
    v = np.empty(_CHUNK, a.dtype)
    for lo in range(0, n, _CHUNK):
        hi = min(lo + _CHUNK, n)
        m = hi - lo
        al = a[lo:hi]
        v[:m] = 0
        for t in range(n_t):
            st = s_out[t, lo:hi]
            for i in range(m):
                vi = v[i] + al[i]
                st[i] = vi > th
                v[i] = vi - st[i] * th


@njit(cache=True, nogil=True)
def _regular_backward_nb(gs, p, ga):  # p = (threshold,)
    n_t, n = gs.shape
    th = p[0]
    gv = np.empty(_CHUNK, gs.dtype)  # gradient w.r.t. v_{t+1}, then v_t
    for lo in range(0, n, _CHUNK):
        hi = min(lo + _CHUNK, n)
        m = hi - lo
        out = ga[lo:hi]
        last = gs[n_t - 1, lo:hi]
        for i in range(m):
            gv[i] = last[i]
            out[i] = last[i]
        for t in range(n_t - 2, -1, -1):
            gt = gs[t, lo:hi]
            for i in range(m):
                gvi = gv[i] + (gt[i] + (-gv[i]) * th)
                gv[i] = gvi
                out[i] = out[i] + gvi


@njit(cache=True, nogil=True, inline="always")
def _repeat_row(row, pop, out):
    """``out[i * pop + j] = row[i]``: an observation laid out as its population's neurons."""
    for i in range(row.shape[0]):
        for j in range(pop):
            out[i * pop + j] = row[i]


# The receptive-field kernels divide with numpy's error model (no check for a zero divisor,
# which would stop LLVM vectorising the loop; a zero std gives inf/nan, as torch does) and
# loop over the flat ``obs_dim * pop`` neurons, the observation repeated per neuron first
# (a population of 10 is too short a loop to vectorise).


@njit(cache=True, nogil=True, error_model="numpy")
def _gauss_exponent_nb(obs, mean, std, p, q):  # p = (-0.5, lowest, -inf); mean, std flat
    """``q = -0.5 * ((obs[:, :, None] - mean) / std) ** 2`` with torch's operations, ``-inf``
    where it is below ``lowest`` (its ``exp`` is then exactly 0); ``q`` flat per sample."""
    mhalf, lowest, minus_inf = p[0], p[1], p[2]
    n_neurons = mean.shape[0]
    o = np.empty(n_neurons, obs.dtype)
    for b in range(obs.shape[0]):
        _repeat_row(obs[b], n_neurons // obs.shape[1], o)
        qb = q[b]
        for k in range(n_neurons):
            z = (o[k] - mean[k]) / std[k]
            qk = (z * z) * mhalf
            qb[k] = minus_inf if qk < lowest else qk  # a nan stays nan, as in torch


@njit(cache=True, nogil=True, error_model="numpy")
def _gauss_backward_nb(ga, a, obs, mean, std, p, g_d, g_std):  # p = (-0.5, 2)
    """Autograd's backward of ``exp(-0.5 * ((obs - mean) / std) ** 2)`` for the incoming
    ``ga``, before the sums over the batch: ``g_d`` (w.r.t. ``obs - mean``) and ``g_std``
    (``ga``, ``a``, ``g_d``, ``g_std`` flat per sample, ``mean``, ``std`` flat)."""
    mhalf, two = p[0], p[1]
    n_neurons = mean.shape[0]
    o = np.empty(n_neurons, obs.dtype)
    for b in range(ga.shape[0]):
        _repeat_row(obs[b], n_neurons // obs.shape[1], o)
        gab, ab, gdb, gsb = ga[b], a[b], g_d[b], g_std[b]
        for k in range(n_neurons):
            s = std[k]
            d = o[k] - mean[k]
            gz = ((gab[k] * ab[k]) * mhalf) * (two * (d / s))
            gdb[k] = gz / s
            gsb[k] = (-gz) * ((d / s) / s)


# Spike x weight products: a layer whose input is binary spikes adds up the weight rows of its
# inputs that spiked instead of multiplying by every zero (PopSAN's encoder spikes into layer 1
# have density about 0.11, its hidden layers about 0.27). Its input holds ``steps`` timesteps
# of each sample (row ``t * B + b``), and an input that spikes at one step mostly spikes at
# several (2.3-2.8 spikes per input that spikes at all, on the hexapod and HalfCheetah): each
# input's spike pattern over the steps is a ``steps``-bit code, the inputs of a sample that share
# a code form a group, and the weight rows of a group are added once, not once per step. A
# sample's output at step ``t`` is the bias plus the sums of its groups whose code has bit ``t``.
# The weight gradient likewise adds, per input, one sum of the output gradient over a group's
# steps per sample. Groups, sample by sample (CSR): sample ``b``'s are ``gptr[b]:gptr[b+1]``;
# group ``g`` has code ``gcode[g]`` and its inputs at ``idx[gstart[g]:gstart[g+1]]``.


@njit(cache=True, nogil=True, inline="always")
def _popcount(c):
    """The number of 1 bits of ``c >= 0`` (an input's spikes, from its code)."""
    n = 0
    while c:
        n += c & 1
        c >>= 1
    return n


@njit(cache=True, nogil=True, inline="always")
def _add_groups(code, active, count, pos, gcode, gstart, idx, g, n):
    """Append one sample's groups, its inputs' codes in ``code`` (0: no spike), to the CSR at
    group ``g`` and index ``n`` (scratch: ``active`` ``[K]``, ``count`` zeroed and ``pos``
    ``[2^steps]``). Returns (the next ``g``, the next ``n``, the sample's spikes)."""
    m = 0
    for k in range(code.shape[0]):  # branch-free compress: write always, advance if active
        active[m] = k
        m += code[k] != 0
    for i in range(m):
        count[code[active[i]]] += 1
    spikes = 0
    for c in range(1, count.shape[0]):  # groups in ascending code
        if count[c]:
            gcode[g] = c
            gstart[g] = n
            pos[c] = n
            n += count[c]
            spikes += count[c] * _popcount(c)
            count[c] = 0
            g += 1
    for i in range(m):
        k = active[i]
        c = code[k]
        idx[pos[c]] = k
        pos[c] += 1
    return g, n, spikes


@njit(cache=True, nogil=True)
def _spike_groups_nb(x, steps, gptr, gcode, gstart, idx):
    """The groups (above) of ``x`` ``[steps * B, K]``; capacities: ``gptr`` ``B + 1``,
    ``gcode`` and ``gstart`` ``B * min(K, 2^steps - 1) + 1``, ``idx`` ``B * K``. Returns
    (whether every value is 0 or 1, the number of spikes)."""
    n_rows, n_cols = x.shape
    n_batch = n_rows // steps
    code = np.empty(n_cols, np.int32)
    active = np.empty(n_cols, np.int32)
    count = np.zeros(1 << steps, np.int32)
    pos = np.empty(1 << steps, np.int32)
    bad = np.int32(0)
    spikes = 0
    n = 0
    g = 0
    for b in range(n_batch):
        gptr[b] = g
        code[:] = 0
        for t in range(steps):
            row = x[t * n_batch + b]
            bit = np.int32(1 << t)
            for k in range(n_cols):  # branch-free, int32 throughout: vectorises
                code[k] |= np.int32(row[k] != 0) * bit
                bad |= np.int32(row[k] != 0) & np.int32(row[k] != 1)
        g, n, found = _add_groups(code, active, count, pos, gcode, gstart, idx, g, n)
        spikes += found
    gptr[n_batch] = g
    gstart[g] = n
    return bad == 0, spikes


@njit(cache=True, nogil=True)
def _regular_groups_nb(a, steps, p, gptr, gcode, gstart, idx):  # p = (threshold,)
    """The groups of the regular spikes of float32 ``a`` ``[B, K]`` over ``steps`` steps
    (:func:`_regular_forward_nb`'s operations, the spikes never stored), in the capacities of
    :func:`_spike_groups_nb`. Returns the number of spikes."""
    n_batch, n_cols = a.shape
    th = p[0]
    code = np.empty(n_cols, np.int32)
    v = np.empty(n_cols, a.dtype)
    active = np.empty(n_cols, np.int32)
    count = np.zeros(1 << steps, np.int32)
    pos = np.empty(1 << steps, np.int32)
    spikes = 0
    n = 0
    g = 0
    for b in range(n_batch):
        gptr[b] = g
        ab = a[b]
        code[:] = 0
        v[:] = 0
        for t in range(steps):
            bit = np.int32(1 << t)
            for k in range(n_cols):
                vk = v[k] + ab[k]
                fire = vk > th
                v[k] = vk - np.float32(fire) * th
                code[k] |= np.int32(fire) * bit
        g, n, found = _add_groups(code, active, count, pos, gcode, gstart, idx, g, n)
        spikes += found
    gptr[n_batch] = g
    gstart[g] = n
    return spikes


@njit(cache=True, nogil=True, inline="always")
def _sum_rows(o, m, src, rows, q, end):
    """``o[:m] = sum of src[rows[i], :m] for i in [q, end)`` (0 if empty), in
    :func:`_add_rows`' order, its first pass (of eight, four, two or one rows, the most there
    are) written rather than added to a zeroed ``o`` (no memset a row)."""
    n = end - q
    if n >= 8:
        w0, w1, w2, w3 = src[rows[q]], src[rows[q + 1]], src[rows[q + 2]], src[rows[q + 3]]
        w4, w5, w6, w7 = src[rows[q + 4]], src[rows[q + 5]], src[rows[q + 6]], src[rows[q + 7]]
        for j in range(m):
            o[j] = ((w0[j] + w1[j]) + (w2[j] + w3[j])) + ((w4[j] + w5[j]) + (w6[j] + w7[j]))
        _add_rows(o, m, src, rows, q + 8, end)
    elif n >= 4:
        w0, w1, w2, w3 = src[rows[q]], src[rows[q + 1]], src[rows[q + 2]], src[rows[q + 3]]
        for j in range(m):
            o[j] = (w0[j] + w1[j]) + (w2[j] + w3[j])
        _add_rows(o, m, src, rows, q + 4, end)
    elif n >= 2:
        w0, w1 = src[rows[q]], src[rows[q + 1]]
        for j in range(m):
            o[j] = w0[j] + w1[j]
        _add_rows(o, m, src, rows, q + 2, end)
    elif n == 1:
        w = src[rows[q]]
        for j in range(m):
            o[j] = w[j]
    else:
        for j in range(m):
            o[j] = 0


@njit(cache=True, nogil=True, inline="always")
def _add_rows(o, m, src, rows, q, end):
    """``o[:m] += sum of src[rows[i], :m] for i in [q, end)``: passes of eight rows, then one
    of four, of two and of one for the rest, each pass's rows added pairwise before they reach
    ``o`` (one load and store of ``o`` per pass)."""
    while q + 8 <= end:
        w0, w1, w2, w3 = src[rows[q]], src[rows[q + 1]], src[rows[q + 2]], src[rows[q + 3]]
        w4, w5, w6, w7 = src[rows[q + 4]], src[rows[q + 5]], src[rows[q + 6]], src[rows[q + 7]]
        for j in range(m):
            o[j] += ((w0[j] + w1[j]) + (w2[j] + w3[j])) + ((w4[j] + w5[j]) + (w6[j] + w7[j]))
        q += 8
    if q + 4 <= end:
        w0, w1, w2, w3 = src[rows[q]], src[rows[q + 1]], src[rows[q + 2]], src[rows[q + 3]]
        for j in range(m):
            o[j] += (w0[j] + w1[j]) + (w2[j] + w3[j])
        q += 4
    if q + 2 <= end:
        w0, w1 = src[rows[q]], src[rows[q + 1]]
        for j in range(m):
            o[j] += w0[j] + w1[j]
        q += 2
    if q < end:
        w = src[rows[q]]
        for j in range(m):
            o[j] += w[j]


@njit(cache=True, nogil=True)
def _spike_product_nb(steps, gptr, gcode, gstart, idx, wt, bias, out):
    """``out[t * B + b] = bias + the sums of wt[k] over the inputs k of each of sample b's
    groups whose code has bit t`` (``wt`` is the weight transposed, ``[K, N]``): each group's
    rows summed once into ``acc`` (row 0 the bias), then each step's output summed from the
    rows of ``acc`` it takes, listed in ``sel``."""
    n_rows, n_out = out.shape
    n_batch = n_rows // steps
    most = 1
    for b in range(n_batch):
        most = max(most, gptr[b + 1] - gptr[b])
    acc = np.empty((most + 1, n_out), out.dtype)
    sel = np.empty(most + 1, np.int32)
    for j in range(n_out):
        acc[0, j] = bias[j]
    sel[0] = 0
    for b in range(n_batch):
        g0, g1 = gptr[b], gptr[b + 1]
        for g in range(g0, g1):
            _sum_rows(acc[g - g0 + 1], n_out, wt, idx, gstart[g], gstart[g + 1])
        for t in range(steps):
            n = 1
            for g in range(g0, g1):  # branch-free: write always, advance if the code has bit t
                sel[n] = g - g0 + 1
                n += gcode[g] >> t & 1
            _sum_rows(out[t * n_batch + b], n_out, acc, sel, 0, n)


_SUMS_BYTES = 256 * 1024
"""The weight gradient's group sums are made and gathered in blocks of samples of about this
many bytes, which stay in a core's L2 cache (512 KiB on the AMD EPYC measured) between the
two: 25 samples of PopSAN's hexapod batch (about 10 groups of 256 floats a sample). Its three
layers' weight gradients at batch 256 in blocks of 8, 16, 32 and 64 samples and in one block:
3.32, 2.70, 2.52, 2.60 and 2.91 ms (AMD EPYC, one thread)."""


@njit(cache=True, nogil=True)
def _spike_weight_grad_nb(steps, gptr, gcode, gstart, idx, g, gwt):
    """``gwt[k] = sum over the groups of input k of (the sum of g[t * B + b] over the steps t
    of the group's code)``: the weight gradient transposed, ``[K, N]``. Block by block of
    samples (:data:`_SUMS_BYTES`), each group's gradient is summed once (in ``sums``, from
    the rows of ``g`` its code takes, listed in ``sel``), then the block's groups are gathered
    input by input (its CSR turned into columns) into ``gwt``: written by the first block,
    added to by the others."""
    n_rows, n_out = g.shape
    n_cols = gwt.shape[0]
    n_batch = n_rows // steps
    n_groups = gptr[n_batch]
    per_sample = max(1, n_groups // max(1, n_batch)) * n_out * g.itemsize
    block = max(1, _SUMS_BYTES // per_sample)
    most = 1
    for b0 in range(0, n_batch, block):
        most = max(most, gptr[min(b0 + block, n_batch)] - gptr[b0])
    sums = np.empty((most, n_out), g.dtype)
    sel = np.empty(steps, np.int32)
    cptr = np.empty(n_cols + 1, np.int64)
    fill = np.empty(n_cols, np.int64)
    rows = np.empty(gstart[n_groups], np.int32)
    for b0 in range(0, max(n_batch, 1), block):
        b1 = min(b0 + block, n_batch)
        q0, q1 = gptr[b0], gptr[b1]
        for b in range(b0, b1):
            for q in range(gptr[b], gptr[b + 1]):
                c = gcode[q]
                n = 0
                for t in range(steps):  # branch-free: write always, advance if c has bit t
                    sel[n] = t * n_batch + b
                    n += c >> t & 1
                _sum_rows(sums[q - q0], n_out, g, sel, 0, n)
        cptr[:] = 0
        for i in range(gstart[q0], gstart[q1]):
            cptr[idx[i] + 1] += 1
        for k in range(n_cols):
            cptr[k + 1] += cptr[k]
            fill[k] = cptr[k]
        for q in range(q0, q1):
            for i in range(gstart[q], gstart[q + 1]):
                k = idx[i]
                rows[fill[k]] = q - q0
                fill[k] += 1
        for k in range(n_cols):
            if b0 == 0:
                _sum_rows(gwt[k], n_out, sums, rows, cptr[k], cptr[k + 1])
            else:
                _add_rows(gwt[k], n_out, sums, rows, cptr[k], cptr[k + 1])


# ---------------------------------------------------------------- torch twins of the kernels


def _lif_forward_torch(x, dc, dv, vth):
    """Spikes and membrane potentials ``[T, ...]``."""
    c = torch.zeros_like(x[0])
    v = torch.zeros_like(x[0])
    s = torch.zeros_like(x[0])
    spikes, volts = torch.empty_like(x), torch.empty_like(x)
    for t in range(x.shape[0]):
        c = dc * c + x[t]
        v = dv * v * (1.0 - s) + c
        s = ((v - vth) > 0).to(x.dtype)
        spikes[t], volts[t] = s, v
    return spikes, volts


def _lif_backward_torch(gs, x, dc, dv, vth, sg):
    s, v = _lif_forward_torch(x, dc, dv, vth)
    gx = torch.empty_like(gs)
    gv_next = gc_next = None
    for t in range(gs.shape[0] - 1, -1, -1):
        g = gs[t]
        if gv_next is not None:
            g = g + (-(gv_next * (dv * v[t])))
        gv = g * sg.derivative(v[t] - vth)
        if gv_next is not None:
            gv = gv + gv_next * (1.0 - s[t]) * dv
        gc = gv if gc_next is None else gv + gc_next * dc
        gv_next, gc_next = gv, gc
        gx[t] = gc
    return gx


def _if_forward_torch(x, vth, to_zero):
    v = torch.zeros_like(x[0])
    s = torch.zeros_like(x[0])
    spikes, volts = torch.empty_like(x), torch.empty_like(x)
    for t in range(x.shape[0]):
        v = v * (1.0 - s) + x[t] if to_zero else v - vth * s + x[t]
        s = ((v - vth) > 0).to(x.dtype)
        spikes[t], volts[t] = s, v
    return spikes, volts


def _if_backward_torch(gs, x, vth, to_zero, sg):
    s, v = _if_forward_torch(x, vth, to_zero)
    gx = torch.empty_like(gs)
    gv_next = None
    for t in range(gs.shape[0] - 1, -1, -1):
        g = gs[t]
        if gv_next is not None:
            g = g + (-(gv_next * v[t])) if to_zero else g + (-gv_next) * vth
        gv = g * sg.derivative(v[t] - vth)
        if gv_next is not None:
            gv = gv + gv_next * (1.0 - s[t]) if to_zero else gv + gv_next
        gv_next = gv
        gx[t] = gv
    return gx


def _readout_forward_torch(x, dc, dv):
    c = torch.zeros_like(x[0])
    v = torch.zeros_like(x[0])
    for t in range(x.shape[0]):
        c = dc * c + x[t]
        v = dv * v + c
    return v


def _readout_backward_torch(g, n_t, dc, dv):
    gx = torch.empty((n_t, *g.shape), dtype=g.dtype, device=g.device)
    gv = gc = g
    gx[n_t - 1] = gc
    for t in range(n_t - 2, -1, -1):
        gv = gv * dv
        gc = gv + gc * dc
        gx[t] = gc
    return gx


def _regular_forward_torch(a, n_t, th):
    v = torch.zeros_like(a)
    spikes = torch.empty((n_t, *a.shape), dtype=a.dtype, device=a.device)
    for t in range(n_t):
        v = v + a
        s = (v > th).to(a.dtype)
        spikes[t] = s
        v = v - s * th
    return spikes


def _regular_backward_torch(gs, th):
    ga = gv_next = None
    for t in range(gs.shape[0] - 1, -1, -1):
        g = gs[t] if gv_next is None else gv_next + (gs[t] + (-gv_next) * th)
        ga = g if ga is None else ga + g
        gv_next = g
    return ga


# ------------------------------------------------------------------------ autograd Functions


def _lif_forward(x, dc, dv, vth, native):
    if not native:
        return _lif_forward_torch(x, dc, dv, vth)[0]
    s = torch.empty_like(x)
    _lif_forward_nb(_flat(x), _constants(x, dc, dv, vth, 1.0), _flat(s))
    return s


class _LIF(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, dc, dv, vth, sg, native):
        ctx.save_for_backward(x)
        ctx.args = (dc, dv, vth, sg, native)
        return _lif_forward(x, dc, dv, vth, native)

    @staticmethod
    def backward(ctx, gs):
        (x,) = ctx.saved_tensors
        dc, dv, vth, sg, native = ctx.args
        if not native:
            return _lif_backward_torch(gs, x, dc, dv, vth, sg), None, None, None, None, None
        return _lif_backward(gs.contiguous(), x, dc, dv, vth, sg), None, None, None, None, None


def _lif_backward(gs, x, dc, dv, vth, sg):
    """The compiled LIF backward: the currents' gradient for the spikes' ``gs`` (contiguous)."""
    gx = torch.empty_like(gs)
    p = _constants(gs, dc, dv, vth, 1.0, *_surrogate_constants(sg))
    _lif_backward_nb(_flat(gs), _flat(x), p, sg.kind, _flat(gx))
    return gx


def _if_forward(x, vth, to_zero, native):
    if not native:
        return _if_forward_torch(x, vth, to_zero)[0]
    s = torch.empty_like(x)
    _if_forward_nb(_flat(x), _constants(x, vth, 1.0), to_zero, _flat(s))
    return s


class _IF(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, vth, to_zero, sg, native):
        ctx.save_for_backward(x)
        ctx.args = (vth, to_zero, sg, native)
        return _if_forward(x, vth, to_zero, native)

    @staticmethod
    def backward(ctx, gs):
        (x,) = ctx.saved_tensors
        vth, to_zero, sg, native = ctx.args
        if not native:
            return _if_backward_torch(gs, x, vth, to_zero, sg), None, None, None, None
        gs = gs.contiguous()
        gx = torch.empty_like(gs)
        p = _constants(gs, vth, 1.0, *_surrogate_constants(sg))
        _if_backward_nb(_flat(gs), _flat(x), p, sg.kind, to_zero, _flat(gx))
        return gx, None, None, None, None


def _readout_forward(x, dc, dv, native):
    if not native:
        return _readout_forward_torch(x, dc, dv)
    x = x.contiguous()
    v = torch.empty_like(x[0])
    _readout_forward_nb(_flat(x), _constants(x, dc, dv), v.view(-1).numpy())
    return v


class _Readout(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, dc, dv, native):
        ctx.args = (x.shape[0], dc, dv, native)
        return _readout_forward(x, dc, dv, native)

    @staticmethod
    def backward(ctx, g):
        n_t, dc, dv, native = ctx.args
        if not native:
            return _readout_backward_torch(g, n_t, dc, dv), None, None, None
        g = g.contiguous()
        gx = torch.empty((n_t, *g.shape), dtype=g.dtype)
        _readout_backward_nb(g.view(-1).numpy(), n_t, _constants(g, dc, dv), _flat(gx))
        return gx, None, None, None


def _regular_forward(a, n_t, th, native):
    if not native:
        return _regular_forward_torch(a, n_t, th)
    s = torch.empty((n_t, *a.shape), dtype=a.dtype)
    _regular_forward_nb(a.detach().contiguous().view(-1).numpy(), _constants(a, th), _flat(s))
    return s


class _RegularSpikes(torch.autograd.Function):
    @staticmethod
    def forward(ctx, a, n_t, th, native):
        ctx.args = (th, native)
        return _regular_forward(a, n_t, th, native)

    @staticmethod
    def backward(ctx, gs):
        th, native = ctx.args
        if not native:
            return _regular_backward_torch(gs, th), None, None, None
        gs = gs.contiguous()
        ga = torch.empty_like(gs[0])
        _regular_backward_nb(_flat(gs), _constants(gs, th), ga.view(-1).numpy())
        return ga, None, None, None


def _bernoulli_forward(a, n_t, generator):
    u = torch.rand((n_t, *a.shape), generator=generator, dtype=a.dtype, device=a.device)
    return (u < a).to(a.dtype)


class _BernoulliSpikes(torch.autograd.Function):
    @staticmethod
    def forward(ctx, a, n_t, generator):
        return _bernoulli_forward(a, n_t, generator)

    @staticmethod
    def backward(ctx, gs):
        ga = gs[-1]
        for t in range(gs.shape[0] - 2, -1, -1):
            ga = ga + gs[t]
        return ga, None, None


LOWEST_EXPONENT = {torch.float32: -87.0, torch.float64: -708.0}
"""Below these exponents :func:`gaussian_field` returns 0 (``exp(-87)`` = 1.6e-38 is near
float32's smallest normal number, 1.2e-38; ``exp(-708)`` = 3.3e-308 float64's); any other
dtype: no limit."""


def _gauss_torch(obs: torch.Tensor, mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    q = -0.5 * ((obs.unsqueeze(-1) - mean) / std) ** 2
    lowest = LOWEST_EXPONENT.get(q.dtype)
    return torch.exp(q) if lowest is None else torch.exp(q.clamp(min=lowest)) * (q >= lowest)


def _gauss_constants(x: torch.Tensor) -> np.ndarray:
    """:func:`_gauss_exponent_nb`'s ``p`` for data of ``x``'s dtype."""
    return _constants(x, -0.5, LOWEST_EXPONENT[x.dtype], -math.inf)


def _gauss_activations(obs, mean, std, p):
    """The receptive fields' activations ``[B, O * P]`` (a tensor) of NumPy ``obs`` ``[B, O]``
    and flat ``mean``, ``std``: the exponents compiled, then ``torch.exp`` in place."""
    q = np.empty((obs.shape[0], mean.shape[0]), obs.dtype)
    _gauss_exponent_nb(obs, mean, std, p, q)
    return torch.from_numpy(q).exp_()


def _gauss_forward(obs, mean, std):
    a = _gauss_activations(
        obs.detach().numpy(),
        mean.detach().view(-1).numpy(),
        std.detach().view(-1).numpy(),
        _gauss_constants(obs),
    )
    return a.view(obs.shape[0], *mean.shape)


class _Gauss(torch.autograd.Function):
    @staticmethod
    def forward(ctx, obs, mean, std):
        a = _gauss_forward(obs, mean, std)
        ctx.save_for_backward(obs, mean, std, a)
        return a

    @staticmethod
    def backward(ctx, ga):
        return _gauss_backward(ga.contiguous(), *ctx.saved_tensors, ctx.needs_input_grad[0])


def _gauss_backward(ga, obs, mean, std, a, obs_grad):
    """The receptive fields' gradients ``(obs or None, mean, std)`` for the activations'
    ``ga`` (contiguous), ``a`` the activations."""
    g_d, g_std = torch.empty_like(a), torch.empty_like(a)
    _gauss_backward_nb(
        _flat(ga),
        _flat(a),
        obs.detach().numpy(),
        mean.detach().view(-1).numpy(),
        std.detach().view(-1).numpy(),
        _constants(a, -0.5, 2.0),
        _flat(g_d),
        _flat(g_std),
    )
    # autograd's reductions to the broadcast shapes (sum_to), as torch computes them
    g_obs = g_d.sum(-1) if obs_grad else None
    return g_obs, (-g_d).sum(0), g_std.sum(0)


def _spike_product(groups, weight, bias):
    steps, gptr = groups[0], groups[1]
    wt = weight.detach().t().contiguous()
    out = torch.empty(((len(gptr) - 1) * steps, weight.shape[0]), dtype=weight.dtype)
    b = bias.detach() if bias is not None else torch.zeros(weight.shape[0], dtype=weight.dtype)
    _spike_product_nb(*groups, wt.numpy(), b.numpy(), out.numpy())
    return out


class _SpikeLinear(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, weight, bias, groups):
        ctx.save_for_backward(weight)
        ctx.groups = groups
        ctx.has_bias = bias is not None
        return _spike_product(groups, weight, bias)

    @staticmethod
    def backward(ctx, g):
        (weight,) = ctx.saved_tensors
        g = g.contiguous()
        gx = cpu_gemm.mm(g, weight) if ctx.needs_input_grad[0] else None
        gw = _spike_weight_grad(ctx.groups, g, weight) if ctx.needs_input_grad[1] else None
        gb = g.sum(0) if ctx.has_bias and ctx.needs_input_grad[2] else None
        return gx, gw, gb, None


def _spike_weight_grad(groups, g, weight):
    """The weight gradient of the spike product of ``groups`` for the output's ``g``
    (contiguous), in the weight's layout (autograd keeps it as is)."""
    gw = torch.empty_like(weight)
    _spike_weight_grad_nb(*groups, g.numpy(), gw.t().numpy())
    return gw


class _TimeWeightedInput(torch.autograd.Function):
    @staticmethod
    def forward(ctx, current, a, weight, weights):
        ctx.save_for_backward(weight)
        ctx.weights = weights
        return current.view_as(current)

    @staticmethod
    def backward(ctx, g):
        (weight,) = ctx.saved_tensors
        return g, _time_weighted_grad(g, ctx.weights, weight), None, None


def _time_weighted_grad(g, weights, weight, bf16=False):
    """``(sum_t weights[t] g_t) @ weight`` for ``g`` ``[T * B, N]``
    (:func:`time_weighted_input`); the product by :func:`.cpu_gemm.mm`, in bfloat16 where
    ``bf16`` (:func:`.precision.bf16_mm`)."""
    steps = g.view(len(weights), -1, g.shape[-1])
    combined = steps[-1] * weights[-1]
    for t in range(len(weights) - 2, -1, -1):
        combined = combined + steps[t] * weights[t]
    return bf16_mm(combined, weight) if bf16 else cpu_gemm.mm(combined, weight)


# ----------------------------------------------------------------------------- entry points


def _needs_graph(*tensors: torch.Tensor) -> bool:
    return torch.is_grad_enabled() and any(t.requires_grad for t in tensors)


def lif_sequence(
    x: torch.Tensor, dc: float, dv: float, vth: float, sg: Surrogate, backend: str = "auto"
) -> torch.Tensor:
    """Spikes ``[T, *shape]`` of current-based LIF neurons driven by currents ``x``
    ``[T, *shape]`` (state zero at ``t = 0``); surrogate ``sg`` in the backward pass."""
    native = _use_numba(x, backend)
    x = x.contiguous() if native else x
    if _needs_graph(x):
        return _LIF.apply(x, dc, dv, vth, sg, native)
    return _lif_forward(x, dc, dv, vth, native)


def if_sequence(
    x: torch.Tensor, vth: float, to_zero: bool, sg: Surrogate, backend: str = "auto"
) -> torch.Tensor:
    """Spikes ``[T, *shape]`` of IF neurons driven by ``x`` ``[T, *shape]``; reset to zero if
    ``to_zero`` else by subtracting ``vth``."""
    native = _use_numba(x, backend)
    x = x.contiguous() if native else x
    if _needs_graph(x):
        return _IF.apply(x, vth, to_zero, sg, native)
    return _if_forward(x, vth, to_zero, native)


def leaky_readout(x: torch.Tensor, dc: float, dv: float, backend: str = "auto") -> torch.Tensor:
    """Final membrane potential ``v_{T-1}`` ``[*shape]`` of non-firing current-based LIF
    neurons driven by ``x`` ``[T, *shape]``."""
    native = _use_numba(x, backend)
    if _needs_graph(x):
        return _Readout.apply(x, dc, dv, native)
    return _readout_forward(x, dc, dv, native)


def regular_spikes(
    a: torch.Tensor, timesteps: int, threshold: float, backend: str = "auto"
) -> torch.Tensor:
    """PopSAN's deterministic spike trains ``[T, *shape]`` for activations ``a`` ``[*shape]``."""
    native = _use_numba(a, backend)
    if _needs_graph(a):
        return _RegularSpikes.apply(a, timesteps, threshold, native)
    return _regular_forward(a, timesteps, threshold, native)


def bernoulli_spikes(
    a: torch.Tensor, timesteps: int, generator: torch.Generator | None = None
) -> torch.Tensor:
    """Independent Bernoulli(``a``) spikes at each of ``timesteps`` steps, ``[T, *shape]`` in
    ``a``'s dtype: ``s_t = 1 if u_t < a else 0`` with ``u_t ~ U[0, 1)`` drawn for all steps at
    once from ``generator`` (None: torch's global generator). Straight-through gradient
    ``ds_t/da = 1``: ``a`` gets the sum of its ``T`` spikes' gradients (last step first); the
    spikes' values are exactly 0 and 1. The one Bernoulli spike generator of the package
    (PopSAN's stochastic encoder and the rate encoders)."""
    if _needs_graph(a):
        return _BernoulliSpikes.apply(a, timesteps, generator)
    return _bernoulli_forward(a, timesteps, generator)


def gaussian_field(
    obs: torch.Tensor, mean: torch.Tensor, std: torch.Tensor, backend: str = "auto"
) -> torch.Tensor:
    """Receptive-field activations ``exp(-0.5 * ((obs[:, :, None] - mean) / std) ** 2)``,
    ``[batch, O, P]`` for ``obs`` ``[batch, O]`` and ``mean``, ``std`` ``[O, P]``, 0 where the
    exponent is below :data:`LOWEST_EXPONENT` (such an activation never makes a spike, and the
    CPU computes an ``exp`` whose result is subnormal or underflows several times slower: 1.0
    vs 0.29 ms for ``[256, 112, 10]`` hexapod activations on a 2-core AMD EPYC, 11 % of them
    below). Elsewhere the same floating-point operations and gradients as that torch
    expression, with fewer kernel launches (one compiled loop around ``torch.exp``)."""
    tensors = (obs, mean, std)
    if not all(_use_numba(t, backend) for t in tensors) or len({t.dtype for t in tensors}) > 1:
        return _gauss_torch(obs, mean, std)
    obs, mean, std = (t.contiguous() for t in tensors)
    if _needs_graph(obs, mean, std):
        return _Gauss.apply(obs, mean, std)
    return _gauss_forward(obs, mean, std)


SPIKE_DENSITY_LIMIT = 0.4
"""Above this fraction of spiking inputs :func:`spike_linear` multiplies densely. Measured on a
2-core AMD EPYC with AVX2 (2026-12-21), forward and weight gradient against the dense ones, on
regular spike trains of 5 steps, 1280 rows, 256 outputs, 170 to 1120 inputs: 0.38-0.55 x the
dense time at density 0.10, 0.55-0.67 x at 0.18, 0.78-1.06 x at 0.31, 1.0-1.07 x at 0.45."""
SPIKE_MIN_ROWS = 64
"""Below this many rows :func:`spike_linear` multiplies densely: the spike product reads the
weight transposed, and copying it into that layout (made per call, unless the weight is laid
out input-major as PopSAN's are: a weight can change without a version bump, e.g. SB3's target
updates through ``.data``, so no copy is cached) costs more than a small dense product."""
SPIKE_MAX_STEPS = 8
"""The most timesteps :func:`spike_linear` groups a sample's inputs by (its ``2^steps``
spike patterns are counted per sample); more steps are summed row by row."""


def spike_linear(
    x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None, steps: int = 1
) -> torch.Tensor:
    """``x @ weight^T + bias`` for a layer fed spikes, ``x`` ``[R, K]``, ``weight`` ``[N, K]``;
    ``steps``: how many timesteps of each sample ``x`` holds, time-major (row ``t * B + b``),
    a hint for speed only (any value gives the same result within the bound below).

    For a float32 CPU ``x`` of at least :data:`SPIKE_MIN_ROWS` rows of only 0s and 1s with at
    most :data:`SPIKE_DENSITY_LIMIT` ones, each output row is ``bias`` plus the sum of the
    weight columns of the row's spikes, and the weight gradient is, per input ``k``, the sum of
    the output gradient rows where ``k`` spiked. Both run in compiled loops over the spikes'
    indices, the inputs of a sample that spike at the same steps added once for all those steps
    (the groups of the section above :func:`_spike_groups_nb`; ``steps`` of 1 to
    :data:`SPIKE_MAX_STEPS` that divides ``R``, else one group per row): about
    ``1 / density`` times fewer operations than the dense product and its weight gradient,
    and fewer again by the spikes per input that spikes. The input gradient stays the dense
    ``g @ weight`` (:func:`.cpu_gemm.mm`). Every product of a spike and a weight is exact, so
    the result differs from the dense product only in the order of the additions: within
    float32 rounding,
    ``|error| <= (spikes + 1) * 2^-24 * (|bias| + sum of |W| over the spikes)`` per element
    (the standard bound of a sum in any order). Any other input (another dtype or device, real
    values, denser spikes, few rows) gets :func:`torch.nn.functional.linear`, bit for bit.
    """
    if x.dim() != 2 or not _groupable(x, x.shape[0], weight):
        return torch.nn.functional.linear(x, weight, bias)
    if not (1 <= steps <= SPIKE_MAX_STEPS and x.shape[0] % steps == 0):
        steps = 1
    x = x.contiguous()
    groups = _spike_groups(x.detach(), steps)
    if groups is None:
        return torch.nn.functional.linear(x, weight, bias)
    return _grouped_linear(x, weight, bias, groups)


def _spike_groups(x, steps):
    """The groups of the spikes of contiguous ``x`` ``[steps * B, K]`` (``steps`` dividing its
    rows, at most :data:`SPIKE_MAX_STEPS`), or None if ``x`` holds a value other than 0 and 1
    or more than :data:`SPIKE_DENSITY_LIMIT` ones."""
    arrays = _group_arrays(x.shape[0] // steps, x.shape[1], steps)
    binary, spikes = _spike_groups_nb(x.numpy(), steps, *arrays)
    return (steps, *arrays) if binary and spikes <= SPIKE_DENSITY_LIMIT * x.numel() else None


def _regular_groups(a, steps, threshold):
    """The groups of the regular spikes of contiguous ``a`` ``[B, K]`` over ``steps`` steps
    (at most :data:`SPIKE_MAX_STEPS`), or None if they would hold more than
    :data:`SPIKE_DENSITY_LIMIT` ones."""
    arrays = _group_arrays(a.shape[0], a.shape[1], steps)
    spikes = _regular_groups_nb(a.numpy(), steps, _constants(a, threshold), *arrays)
    return (steps, *arrays) if spikes <= SPIKE_DENSITY_LIMIT * steps * a.numel() else None


def regular_spike_linear(
    a: torch.Tensor, steps: int, threshold: float, weight: torch.Tensor, bias: torch.Tensor | None
) -> torch.Tensor:
    """``spike_linear(s, weight, bias, steps)`` of the regular spikes of activations ``a``
    ``[B, K]``, ``s = regular_spikes(a, steps, threshold)`` as ``[steps * B, K]``, with ``a``
    taken without a graph (the caller gives it its gradient, e.g. by
    :func:`time_weighted_input`): the same value and weight and bias gradients, bit for bit.

    Where :func:`spike_linear` would group the spikes (float32 on the CPU, at least
    :data:`SPIKE_MIN_ROWS` rows, at most :data:`SPIKE_MAX_STEPS` steps, a fraction of at most
    :data:`SPIKE_DENSITY_LIMIT` spikes), the same groups are found from ``a`` directly, in one
    compiled loop: the spikes (``steps * B * K`` floats, 5.7 MB for PopSAN's hexapod batch of
    256) are never made, written and read back. Otherwise the spikes are made and multiplied as
    :func:`spike_linear` would.

    Raises:
        ValueError: ``a`` is not 2-D or ``steps`` is not a positive int.
    """
    if a.dim() != 2 or isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(
            f"regular_spike_linear: need activations [B, K] and steps >= 1, got shape "
            f"{tuple(a.shape)} and steps {steps!r}"
        )
    a = a.detach()
    rows = steps * a.shape[0]
    if steps <= SPIKE_MAX_STEPS and _groupable(a, rows, weight):
        groups = _regular_groups(a.contiguous(), steps, threshold)
        if groups is not None:
            return _grouped_linear(None, weight, bias, groups)
    x = regular_spikes(a, steps, threshold).view(rows, -1)
    return spike_linear(x, weight, bias, steps)


def _groupable(x: torch.Tensor, rows: int, weight: torch.Tensor) -> bool:
    """Whether a 2-D spike input ``x`` (or the activations of one) for ``rows`` rows of
    spikes may take the spike product: float32 on the CPU as ``weight``, at least
    :data:`SPIKE_MIN_ROWS` rows, at least one input."""
    return (
        rows >= SPIKE_MIN_ROWS
        and x.shape[1] > 0
        and x.device.type == "cpu"
        and x.dtype == weight.dtype == torch.float32
    )


def _group_arrays(n_batch: int, n_cols: int, steps: int) -> tuple[np.ndarray, ...]:
    """Empty ``(gptr, gcode, gstart, idx)`` of the capacities :func:`_spike_groups_nb` needs."""
    most = n_batch * min(n_cols, (1 << steps) - 1) + 1
    return (
        np.empty(n_batch + 1, np.int32),
        np.empty(most, np.int32),
        np.empty(most, np.int32),
        np.empty(n_batch * n_cols, np.int32),
    )


def _grouped_linear(x, weight, bias, groups):
    """The spike product of ``groups`` (of the spikes ``x``, or None where they were never
    made), with its gradients where a graph is recorded."""
    if _needs_graph(weight, *(() if x is None else (x,)), *(() if bias is None else (bias,))):
        return _SpikeLinear.apply(x, weight, bias, groups)
    return _spike_product(groups, weight, bias)


def time_weighted_input(
    current: torch.Tensor, a: torch.Tensor, weight: torch.Tensor, weights: tuple[float, ...]
) -> torch.Tensor:
    """``current`` ``[T * B, N]`` (a layer's output for input spikes ``s_t`` of all ``T``
    steps), given the gradient it would pass, through those spikes, to the activations ``a``
    ``[B, K]`` that made them, when the spike generator's straight-through gradient is
    ``dL/da = sum_t weights[t] * dL/ds_t`` (:meth:`.population.PopulationEncoder.time_weights`).

    With ``dL/ds_t = g_t @ weight`` that is ``dL/da = (sum_t weights[t] g_t) @ weight``: one
    ``[B, N] x [N, K]`` product instead of the ``[T * B, N] x [N, K]`` one and the generator's
    backward recursion (the same value within float32 rounding: the sums are reordered and
    the recursion's constant factors multiplied out). The value of ``current`` is returned
    unchanged and its own gradient passes through; ``weight`` gets nothing here (the layer
    gives it its gradient). Call it on the output of a layer whose input spikes were made from
    ``a`` without a graph.
    """
    if not _needs_graph(a):
        return current
    return _TimeWeightedInput.apply(current, a, weight.detach(), weights)
