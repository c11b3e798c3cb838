"""Float32 matrix products on the CPU through the faster of PyTorch's two libraries for them.

PyTorch multiplies float32 matrices on an x86 CPU with Intel MKL's ``sgemm``. On AMD CPUs MKL
runs its AVX2 code even where the core has AVX-512, while oneDNN (PyTorch's other CPU library,
``torch.ops.mkldnn._linear_pointwise``) picks its kernels by the instructions the core has.
Measured on one thread of an AMD EPYC Zen 5 (family 26 model 2, AVX-512, AVX512-BF16, no AMX;
2026-12-25): ``[1280 x 256] @ [256 x 1120]`` MKL 89 GFLOP/s, oneDNN 204 (NumPy's OpenBLAS
158); a TD3 critic layer ``[100 x 400] @ [400 x 300]`` forward 280 against 136 us, its two
gradients 261 / 275 against 131 / 145 us. With oneDNN limited to AVX2
(``ONEDNN_MAX_CPU_ISA=AVX2``, what an AVX2-only EPYC has) the two libraries were within
10 % of each other, and oneDNN's per-call cost made it slower below about a million
multiply-adds (``[100 x 17] @ [17 x 400]``: 21 against 18 us).

So the rule (:func:`onednn_chosen`, read once): oneDNN on an AMD CPU whose capability PyTorch
reports as AVX-512, MKL everywhere else (on Intel CPUs MKL runs its AVX-512 and AMX code
itself). The environment variable :data:`GEMM_ENV` (``SNN_BENCH_GEMM``) overrides it:
``mkl`` or ``onednn`` on any CPU (e.g. to compare the two, or to run the oneDNN path anywhere),
``auto`` (the default) the rule. A product smaller than :data:`MIN_MACS` multiply-adds, one
that is not float32 on the CPU, or one in a build without oneDNN stays with ``torch.mm`` /
``F.linear``.

The two libraries sum the same terms in different orders, so their results differ within
float32 rounding (the error bound of a reordered sum; tested against ``F.linear`` and
``torch.mm``); each library repeats its own results bit for bit.

Used by PopSAN's dense input-gradient products (:mod:`.kernels`, :mod:`.fused_batch`) and, via
:func:`route_linears`, by every ``nn.Linear`` of the SB3 policies the registry builds (the DNN
baselines and the spiking agents' critics alike), so both sides of a comparison get the faster
library.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn

GEMM_ENV = "SNN_BENCH_GEMM"
"""Environment variable choosing the float32 products' library: ``auto``, ``mkl``, ``onednn``."""
GEMM_CHOICES = ("auto", "mkl", "onednn")
"""Accepted values of :data:`GEMM_ENV`."""
MIN_MACS = 1 << 20
"""Products with fewer multiply-adds stay with ``torch.mm`` / ``F.linear`` (oneDNN's per-call
cost outweighs its speed there; module docstring)."""


def _cpu_vendor() -> str:
    """The ``vendor_id`` of ``/proc/cpuinfo`` (empty where there is none, e.g. not Linux)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""
    for line in text.splitlines():
        if line.startswith("vendor_id"):
            return line.split(":", 1)[1].strip()
    return ""


def amd_with_avx512() -> bool:
    """Whether this is an AMD CPU (``/proc/cpuinfo``) whose capability PyTorch reports as
    AVX-512: where MKL runs below the core's instructions (module docstring)."""
    avx512 = torch.backends.cpu.get_cpu_capability().startswith("AVX512")
    return avx512 and _cpu_vendor() == "AuthenticAMD"


@functools.cache
def onednn_chosen() -> bool:
    """Whether large float32 CPU products go to oneDNN (module docstring): :data:`GEMM_ENV`
    if set, else an AMD CPU with AVX-512; False where this PyTorch build's oneDNN product is
    missing or wrong (:func:`_onednn_works`). Read once (cached).

    Raises:
        ValueError: :data:`GEMM_ENV` set to a value not in :data:`GEMM_CHOICES`, or ``onednn``
            where the product does not work.
    """
    choice = os.environ.get(GEMM_ENV, "auto") or "auto"
    if choice not in GEMM_CHOICES:
        raise ValueError(f"{GEMM_ENV}={choice!r}: expected one of {GEMM_CHOICES}")
    if choice == "mkl":
        return False
    if choice == "auto" and not amd_with_avx512():
        return False
    available = _onednn_works()
    if choice == "onednn" and not available:
        raise ValueError(
            f"{GEMM_ENV}=onednn: this PyTorch build has no working oneDNN float32 product "
            "(torch.ops.mkldnn._linear_pointwise); use auto or mkl"
        )
    return available


def _onednn_works() -> bool:
    """Whether this PyTorch build has oneDNN's float32 linear product (an operator PyTorch keeps
    for its compiler, not a public API) and it multiplies a small example right."""
    if not (
        torch.backends.mkldnn.is_available() and hasattr(torch.ops.mkldnn, "_linear_pointwise")
    ):
        return False
    a = torch.arange(6, dtype=torch.float32).view(2, 3)
    b = torch.arange(12, dtype=torch.float32).view(4, 3)
    try:
        return bool(torch.equal(_product(a, b), a.mm(b.t())))
    except RuntimeError:
        return False


def _onednn(a: torch.Tensor, b: torch.Tensor, macs: int) -> bool:
    """Whether a product of ``macs`` multiply-adds of ``a`` and ``b`` goes to oneDNN."""
    return (
        macs >= MIN_MACS
        and a.dtype == b.dtype == torch.float32
        and a.device.type == b.device.type == "cpu"
        and onednn_chosen()
    )


def _product(a: torch.Tensor, b_t: torch.Tensor) -> torch.Tensor:
    """``a @ b_t^T`` by oneDNN, ``a`` ``[M, K]``, ``b_t`` ``[N, K]`` (any strides)."""
    return torch.ops.mkldnn._linear_pointwise(a, b_t, None, "none", [], "")


def mm(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``a @ b`` for ``a`` ``[M, K]`` and ``b`` ``[K, N]``, by the library of the module
    docstring. Not differentiable through oneDNN: for products inside a backward or under
    ``torch.no_grad``."""
    if _onednn(a, b, a.shape[0] * a.shape[1] * b.shape[1]):
        return _product(a, b.t())
    return a.mm(b)


class _Linear(torch.autograd.Function):
    """``x @ weight^T + bias`` with its three gradients, every product by oneDNN."""

    @staticmethod
    def forward(ctx, x, weight, bias):
        ctx.save_for_backward(x, weight)
        ctx.has_bias = bias is not None
        rows = x.reshape(-1, x.shape[-1])
        out = torch.ops.mkldnn._linear_pointwise(rows, weight, bias, "none", [], "")
        return out.view(*x.shape[:-1], weight.shape[0])

    @staticmethod
    def backward(ctx, g):
        x, weight = ctx.saved_tensors
        g_rows = g.reshape(-1, g.shape[-1])
        gx = gw = gb = None
        if ctx.needs_input_grad[0]:
            gx = _product(g_rows, weight.t()).view(x.shape)
        if ctx.needs_input_grad[1]:
            gw = _product(g_rows.t(), x.reshape(-1, x.shape[-1]).t())
        if ctx.has_bias and ctx.needs_input_grad[2]:
            gb = g_rows.sum(0)
        return gx, gw, gb


def linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None = None):
    """``F.linear(x, weight, bias)``, differentiable, its products (forward and both
    gradients) by the library of the module docstring."""
    macs = x.numel() // max(x.shape[-1], 1) * weight.shape[0] * weight.shape[1] if x.dim() else 0
    if x.dim() >= 2 and _onednn(x, weight, macs):
        return _Linear.apply(x, weight, bias)
    return F.linear(x, weight, bias)


class LinearForward:
    """The instance-level ``forward`` of an ``nn.Linear``: :func:`linear` of its parameters.
    The layer stays an ``nn.Linear`` (its state dict, optimiser and saved models unchanged)."""

    def __init__(self, layer: nn.Linear):
        self.layer = layer

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return linear(x, self.layer.weight, self.layer.bias)


def route_linears(module: nn.Module, skip: tuple[type, ...] = ()) -> int:
    """Give every plain ``nn.Linear`` in ``module`` a :class:`LinearForward`, where
    :func:`onednn_chosen` (else nothing changes, bit for bit). Skipped: the subtrees of modules
    of the ``skip`` types (networks that pick their own products) and layers that already have
    an instance-level ``forward``. Returns how many layers it routed."""
    if not onednn_chosen():
        return 0
    routed = 0
    stack = [module]
    while stack:
        current = stack.pop()
        if isinstance(current, skip):
            continue
        if type(current) is nn.Linear and "forward" not in current.__dict__:
            current.forward = LinearForward(current)
            routed += 1
        stack.extend(current.children())
    return routed
