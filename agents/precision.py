"""Arithmetic precision of the spiking networks' spike x weight products.

``"fp32"`` (the default) is the exact time-batched pass: every ``nn.Linear`` runs in the
network's own dtype and the result is bit-for-bit the step-by-step definition.

``"bf16"`` (fast mode) runs the products on the matrix units (AMX / AVX512-BF16 on a CPU,
tensor cores on a GPU) in bfloat16; the weights, biases, neuron states and the optimiser stay
in float32 (the master copies). One layer computes, with ``s`` its input and ``W`` its weight::

    forward     I    = float32(bf16(s) @ bf16(W)^T) + b
    backward    dL/ds = float32(bf16(g) @ bf16(W))         (g = dL/dI, float32)
                dL/dW = float32(bf16(g)^T @ bf16(s))
                dL/db = sum of g over the rows, in float32 (as the fp32 mode)

Accumulation: the products accumulate in float32 inside the matrix unit (oneDNN on a CPU,
cuBLAS on a GPU) and their result is rounded once to bfloat16, the only output dtype a CPU
bfloat16 ``torch.mm`` has (PyTorch 2.13: no float32-output ``mm`` for bfloat16 inputs on the
CPU). Spikes are exactly 0 or 1, so ``bf16(s) = s``; the error of a current is then the
weights' rounding plus that one output rounding, each at most the unit roundoff
``u = 2^-8`` of bfloat16's 8 significant bits::

    |I_bf16 - I_fp32| <= 2u * sum_i s_i |W_i|   (plus the float32 accumulation's ~n 2^-24)

The exact 3-way split of a float32 weight into bfloat16 parts (hi + mid + lo) would remove the
weights' share, but not the output rounding (each part's product is rounded to bfloat16 too),
so it costs 3 products for at most half the error: this module does the plain products. The
gradients carry the same bound with ``g``'s rounding added (``3u`` for ``dL/ds``, ``2u``
for ``dL/dW``, relative to the sums of absolute terms). A spike differs from the fp32 mode's
only where a membrane potential sits within the propagated error of the threshold (tested in
``tests/agents/test_precision.py``, with the measured fraction).

Speed depends on the CPU. Dense bfloat16 products are faster than the fp32 mode only where
they outrun its spike products (which skip the inputs that did not spike): on an AMD EPYC Zen
5 (AVX512-BF16 alone, no AMX) PopSAN's forward + backward at batch 256 measured 0.87 x fp32's
speed through the dense products, 1.40 x through the fused path below (2026-12-25,
``tests/benchmarks/README.md``).

PopSAN's training batches on a CPU without AMX tiles (:func:`bf16_on_tiles`) compute the same
mode differently (:mod:`.fused_batch`): the forward sums each layer's bfloat16-rounded weights
over the spikes in float32 (within the bound above, without its output rounding), the input
gradients are the same bfloat16 products as here, and the weight gradients stay the float32
sums over the spikes.

Only layers whose input is spikes take the fast path; a layer fed real values (the Linear+IF
encoder of :mod:`.rate_snn`, reading the raw observation) stays in the network's dtype.

Support: the fast path needs bfloat16 matrix units, :func:`bf16_supported` (a CPU with AMX-BF16
or AVX512-BF16, a CUDA GPU with native bfloat16). Elsewhere a network asked for ``"bf16"``
computes in fp32 and says so once with :func:`warnings.warn`. Setting the environment variable
:data:`NO_BF16_ENV` (``SNN_BENCH_NO_BF16=1``) makes :func:`bf16_supported` answer False on any
device, so a machine with the units behaves as one without (how the tests emulate an AVX2-only
CPU on an AMX one).
"""

from __future__ import annotations

import functools
import os
import warnings

import torch
from torch import nn

PRECISIONS = ("fp32", "bf16")
"""Accepted values of a network's or policy's ``precision``."""
NO_BF16_ENV = "SNN_BENCH_NO_BF16"
"""Environment variable: set to ``1`` to treat every device as having no bfloat16 units."""


def check_precision(precision: str, who: str) -> str:
    """``precision`` if it is one of :data:`PRECISIONS`, else ValueError naming ``who``."""
    if not isinstance(precision, str) or precision not in PRECISIONS:
        raise ValueError(f"{who}: precision must be one of {PRECISIONS}, got {precision!r}")
    return precision


@functools.cache
def bf16_supported(device_type: str) -> bool:
    """Whether ``device_type`` (``"cpu"``, ``"cuda"``, ...) multiplies bfloat16 matrices in
    hardware: AMX tiles or AVX512-BF16 on a CPU, native bfloat16 on a CUDA GPU. False on every
    device when :data:`NO_BF16_ENV` is ``1`` (read once per device type: the answer is cached)."""
    if os.environ.get(NO_BF16_ENV, "0") == "1":
        return False
    if device_type == "cpu":
        return torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported()
    if device_type == "cuda":
        return torch.cuda.is_available() and torch.cuda.is_bf16_supported(including_emulation=False)
    return False


def effective_precision(precision: str, device: torch.device, who: str) -> str:
    """The precision a network asked for ``precision`` computes in on ``device``: ``"fp32"``
    with a warning (naming ``who``) where ``"bf16"`` has no hardware support."""
    if precision == "bf16" and not bf16_supported(device.type):
        warnings.warn(
            f"{who}: precision='bf16' needs bfloat16 matrix units (AMX-BF16 or AVX512-BF16 on "
            f"a CPU, a bfloat16 CUDA GPU); this {device.type} has none, computing in fp32",
            RuntimeWarning,
            stacklevel=3,
        )
        return "fp32"
    return precision


@functools.cache
def bf16_on_tiles() -> bool:
    """Whether this CPU multiplies bfloat16 matrices on AMX tiles. There a bf16 PopSAN layer's
    dense products are the fast path (about ten times the float32 rate, a Xeon, 2026-12-15);
    on a CPU with AVX512-BF16 alone (four times: 314 against 76 GFLOP/s on one thread of an AMD
    EPYC Zen 5, 2026-12-25) the fp32 mode's spike products outran them, so a bf16 PopSAN actor's
    training batches take :mod:`.fused_batch` there, with bfloat16 in its dense products only."""
    return torch.cpu._is_amx_tile_supported()


def bf16_mm(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``a @ b`` with bfloat16 operands, in ``a``'s dtype: the products accumulated in float32
    and the result rounded once to bfloat16 (module docstring)."""
    return torch.mm(a.to(torch.bfloat16), b.to(torch.bfloat16)).to(a.dtype)


class _Bf16Linear(torch.autograd.Function):
    """``x @ W^T + b`` with bfloat16 products, float32 (the inputs' dtype) everywhere else."""

    @staticmethod
    def forward(ctx, x, weight, bias):
        xb, wb = x.to(torch.bfloat16), weight.to(torch.bfloat16)
        ctx.save_for_backward(xb, wb)
        ctx.has_bias = bias is not None
        out = torch.mm(xb, wb.t()).to(x.dtype)
        return out.add_(bias) if bias is not None else out

    @staticmethod
    def backward(ctx, g):
        xb, wb = ctx.saved_tensors
        gb = g.to(torch.bfloat16)
        gx = torch.mm(gb, wb).to(g.dtype) if ctx.needs_input_grad[0] else None
        gw = None
        if ctx.needs_input_grad[1]:  # in the weight's layout (PopSAN's are input-major)
            input_major = wb.stride(0) == 1 and wb.shape[1] > 1
            gw = (torch.mm(xb.t(), gb).t() if input_major else torch.mm(gb.t(), xb)).to(g.dtype)
        gbias = g.sum(0) if ctx.has_bias and ctx.needs_input_grad[2] else None
        return gx, gw, gbias


def bf16_linear(x: torch.Tensor, layer: nn.Linear) -> torch.Tensor:
    """``layer(x)`` for a 2-D ``x`` with the products in bfloat16 (module docstring); output
    and gradients in ``x``'s dtype."""
    return _Bf16Linear.apply(x, layer.weight, layer.bias)


class _Bf16Forward:
    """The instance-level ``forward`` of an ``nn.Linear`` in bf16 mode: :func:`bf16_linear`."""

    def __init__(self, layer: nn.Linear):
        self.layer = layer

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return bf16_linear(x, self.layer)


def set_layer_precision(layer: nn.Linear, precision: str) -> None:
    """Make ``layer`` (a plain ``nn.Linear`` fed spikes) compute in ``precision``.

    ``"bf16"`` shadows its ``forward`` with an instance attribute calling :func:`bf16_linear`
    (the layer stays an ``nn.Linear``: same type, parameters and state dict; called as a
    module, so forward hooks and :class:`snn_bench.scoring.counting.OpCounter` see the same input);
    ``"fp32"`` removes it, leaving exactly ``nn.Linear.forward``.
    """
    if precision == "bf16":
        if not isinstance(layer.__dict__.get("forward"), _Bf16Forward):
            layer.forward = _Bf16Forward(layer)
    elif isinstance(layer.__dict__.get("forward"), _Bf16Forward):
        del layer.forward


def layer_precision(layer: nn.Linear) -> str:
    """The precision ``layer`` computes in (:func:`set_layer_precision`)."""
    return "bf16" if isinstance(layer.__dict__.get("forward"), _Bf16Forward) else "fp32"
