"""PopSAN's forward and backward over a training batch as one autograd node.

The module path (:meth:`.popsan.PopSanActor.pre_tanh_batch`) calls the encoder, every layer
and every neuron as a module, and records a graph of about twenty autograd nodes and views a
call; at HalfCheetah's batch of 100 that bookkeeping is about as much time as its kernels.
:func:`pre_tanh` runs the same kernels of :mod:`.kernels` in the same order without a module
call or a graph (the receptive fields, layer 1's spike groups from the activations, each
layer's grouped spike product and LIF loop, the hidden spikes' groups, the decoder's torch
operations), and :class:`_Whole` is the one node whose backward runs their gradients (the
decoder's, each LIF backward, the grouped weight gradients, the dense input gradients of
layers 2 and up by :func:`.cpu_gemm.mm`, layer 1's time-weighted gradient into the encoder and
the receptive fields' backward): the same values and gradients as the module path, bit for
bit (tested in ``tests/agents/test_fused_batch.py``). The forward's kernels take the
parameters' NumPy views kept by :mod:`.param_views` and write into NumPy arrays: making the
views and the kernels' torch outputs call by call cost 90 of 910 us of HalfCheetah's forward
at batch 100 (2-core AMD EPYC, AVX2, 2026-12-22).

:class:`.popsan.PopSanActor` takes it for float32 CPU batches of at least
:data:`.kernels.SPIKE_MIN_ROWS` rows over all steps when nothing observes any of its modules
(no hook, no operation counter, no instance ``forward`` but the fp32 layers'
:class:`.popsan.SpikeInputForward`) and its encoder is the deterministic one. Where a layer's
spikes are denser than :data:`.kernels.SPIKE_DENSITY_LIMIT` it multiplies that layer densely,
as the module path does, with autograd's formulas for its gradients.

In bf16 mode (every layer in bf16, :mod:`.precision`) on a CPU whose bfloat16 products do not
run on AMX tiles (:func:`.precision.bf16_on_tiles`), a batch runs here too, and differs from
fp32 in three places: each layer's spike product sums its weights rounded to bfloat16 (a
product of a spike and a bfloat16 weight, accumulated in float32, as the dense bf16 product
accumulates it, without its rounding of the sum), a layer multiplied densely goes through
:func:`.precision.bf16_linear`, and the three dense input-gradient products (layers 3 and 2,
and layer 1's time-weighted product into the encoder) run in bfloat16
(:func:`.precision.bf16_mm`). The weight gradients stay the float32 sums over the spikes. So
the values stay within the bf16 mode's error bound, not equal to the module path's bf16 values
(tested in ``tests/agents/test_fused_bf16.py``). On an AMD EPYC Zen 5 (AVX512-BF16, no AMX;
2026-12-25) ``PopSanActor(112, 18)``'s forward + backward at batch 256 took 14.6 ms through
the dense bf16 module path and 12.6 ms in fp32; here, in bf16, 8.6 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from . import cpu_gemm, kernels, param_views
from .population import PopulationDecoder, PopulationEncoder
from .precision import bf16_linear, bf16_mm


@dataclass
class _Run:
    """What one forward leaves for the backward (``rates`` and ``y`` set at its end)."""

    a: torch.Tensor  # receptive-field activations [B, O, P]
    rates: torch.Tensor | None  # the output population's rates [B, act_dim * pop]
    currents: list[torch.Tensor]  # each layer's input currents [T, B, N]
    groups: list[tuple | None]  # each layer's input spike groups (None: multiplied densely)
    inputs: list[torch.Tensor | None]  # a densely multiplied layer's input spikes [T * B, K]
    y: torch.Tensor | None  # the decoder output [B, act_dim]


def _bf16_rounded(weight: np.ndarray) -> np.ndarray:
    """``weight``'s values rounded to bfloat16 (to nearest even), as a new float32 array."""
    return torch.from_numpy(weight).to(torch.bfloat16).to(torch.float32).numpy()


def _input_grad(g: torch.Tensor, weight: torch.Tensor, bf16: bool, dense: bool) -> torch.Tensor:
    """``g @ weight``, the gradient into a layer's input spikes, by the product the module path
    takes for that layer: bfloat16 in bf16 mode, autograd's ``mm`` of ``F.linear`` for a
    densely multiplied layer, else :func:`.cpu_gemm.mm` (as :func:`.kernels.spike_linear`'s
    backward)."""
    if bf16:
        return bf16_mm(g, weight)
    return g.mm(weight) if dense else cpu_gemm.mm(g, weight)


def _forward(obs: torch.Tensor, modules: tuple) -> _Run:
    """The module path's forward, kernel by kernel, without a graph, for ``modules`` =
    ``(encoder, layers, neurons, decoder, steps, bf16)``: a layer takes the spike product of
    its input's groups, or, where its spikes are denser than
    :data:`.kernels.SPIKE_DENSITY_LIMIT`, the dense product, as the module path's
    :func:`.kernels.spike_linear` does (in bf16 mode: the spike product over the weights
    rounded to bfloat16, the dense product :func:`.precision.bf16_linear`). The kernels get the
    parameters' NumPy views of :func:`.param_views.views` and write into arrays made here."""
    encoder, layers, neurons, decoder, steps, bf16 = modules
    arrays = param_views.views(encoder, layers, neurons)
    weights = tuple(map(_bf16_rounded, arrays.weights)) if bf16 else arrays.weights
    n = obs.shape[0]
    a = kernels._gauss_activations(obs.detach().numpy(), arrays.mean, arrays.std, arrays.gauss)
    groups = kernels._regular_groups(a, steps, encoder.threshold)
    spikes = None
    run = _Run(a.view(n, *encoder.mean.shape), None, [], [], [], None)
    for i, layer in enumerate(layers):
        x = None
        if groups is not None:
            current = np.empty((steps * n, layer.out_features), np.float32)
            kernels._spike_product_nb(*groups, weights[i], arrays.biases[i], current)
            current = torch.from_numpy(current)
        else:
            if spikes is None:  # layer 1: the encoder's spikes, made
                spikes = kernels.regular_spikes(a, steps, encoder.threshold)
            x = spikes.view(steps * n, -1)
            if bf16:
                current = bf16_linear(x, layer)
            else:
                current = torch.nn.functional.linear(x, layer.weight, layer.bias)
        run.groups.append(groups)
        run.inputs.append(x)
        run.currents.append(current.view(steps, n, -1))
        out = np.empty((steps, n * layer.out_features), np.float32)
        kernels._lif_forward_nb(kernels._flat(current.view(steps, n, -1)), arrays.lif[i], out)
        spikes = torch.from_numpy(out).view(steps, n, -1)
        if i + 1 < len(layers):
            groups = kernels._spike_groups(spikes.view(steps * n, -1), steps)
    run.rates = decoder.rates(spikes)
    run.y = decoder.readout(run.rates)
    return run


class _Whole(torch.autograd.Function):
    """The whole actor as one node: inputs ``(run, modules, obs, mean, std, *params)``, the
    output ``run.y``; the backward returns every input's gradient. The inputs are saved for
    the backward, so that one changed in place in between raises autograd's error."""

    @staticmethod
    def forward(ctx, run, modules, obs, mean, std, *params):
        ctx.run, ctx.modules = run, modules
        ctx.save_for_backward(obs, mean, std, *params)
        return run.y

    @staticmethod
    def backward(ctx, gy):
        run, (encoder, layers, neurons, decoder, steps, bf16) = ctx.run, ctx.modules
        obs, mean, std, *params = ctx.saved_tensors
        weights, dec_weight = params[:-2:2], params[-2]
        n = gy.shape[0]
        rates = run.rates.view(-1, decoder.act_dim, decoder.pop)
        # the decoder's autograd formulas: Add, Sum(-1), Mul, View, Div, Sum(0) backward
        g_dec_w = (gy.unsqueeze(-1) * rates).sum(0)
        g_dec_b = gy.sum(0)
        g_rates = (gy.unsqueeze(-1) * dec_weight.detach()).view(n, -1) / steps
        gs = g_rates.expand(steps, *g_rates.shape).contiguous()
        grads: list[torch.Tensor] = []
        for i in range(len(layers) - 1, -1, -1):
            neuron = neurons[i]
            g = kernels._lif_backward(
                gs, run.currents[i], neuron.dc, neuron.dv, neuron.vth, neuron.surrogate
            ).view(steps * n, -1)
            weight = weights[i].detach()
            if run.groups[i] is None:  # a dense layer: autograd's formula of F.linear
                g_weight = run.inputs[i].t().mm(g).t()
            else:
                g_weight = kernels._spike_weight_grad(run.groups[i], g, weight)
            grads[:0] = [g_weight, g.sum(0)]
            if i:
                gs = _input_grad(g, weight, bf16, dense=run.groups[i] is None)
                gs = gs.view(steps, n, -1)
        ga = kernels._time_weighted_grad(g, encoder.time_weights(), weights[0].detach(), bf16)
        g_obs, g_mean, g_std = kernels._gauss_backward(
            ga.view_as(run.a), obs, mean, std, run.a, ctx.needs_input_grad[2]
        )
        return None, None, g_obs, g_mean, g_std, *grads, g_dec_w, g_dec_b


def pre_tanh(
    obs: torch.Tensor,
    encoder: PopulationEncoder,
    layers: nn.ModuleList,
    neurons: nn.ModuleList,
    decoder: PopulationDecoder,
    steps: int,
    bf16: bool = False,
) -> torch.Tensor:
    """The decoder output for ``obs`` ``[B, obs_dim]`` (float32, CPU, contiguous), with one
    autograd node where a graph is recorded (module docstring), in bf16 mode where ``bf16``.
    The modules are the actor's, of their exact classes
    (:class:`.population.PopulationEncoder` deterministic, :class:`.neurons.CurrentLIF`,
    ``nn.Linear`` with a bias)."""
    modules = (encoder, layers, neurons, decoder, steps, bf16)
    with torch.no_grad():
        run = _forward(obs, modules)
    if not torch.is_grad_enabled():
        return run.y
    params = [p for layer in layers for p in (layer.weight, layer.bias)]
    inputs = (obs, encoder.mean, encoder.std, *params, decoder.weight, decoder.bias)
    if not any(t.requires_grad for t in inputs):
        return run.y
    return _Whole.apply(run, modules, *inputs)
