"""Export a trained spiking network to NIR (the Neuromorphic Intermediate Representation,
package ``nir``), the format Lava (Loihi), SpiNNaker2, snnTorch and others read.

:func:`to_nir` (and :func:`export_nir`, which also writes the file) takes a
:class:`.popsan.PopSanActor` (:func:`popsan_to_nir`), a :class:`.sddpg.SddpgActor`
(:func:`sddpg_to_nir`) or a :class:`.rate_snn.RateSNN` (:func:`rate_snn_to_nir`). All NIR
export lives in this module.

PopSanActor (:func:`popsan_to_nir`). Graph (node names in quotes, one edge after the other)::

    "input" (Input, obs_dim * enc_pop encoder spikes per step)
      -> "fc0" (Affine) -> "lif0" (CubaLIF) -> "fc1" (Affine) -> "lif1" (CubaLIF) -> ...
      -> "decoder" (Affine, act_dim x act_dim * dec_pop, block-diagonal) -> "output" (Output)

Current-based LIF as ``nir.CubaLIF``. NIR's neuron is continuous-time,
``tau_syn dI/dt = -I + w_in S``, ``tau_mem dv/dt = (v_leak - v) + r I``, spike when
``v > v_threshold``, then ``v = v_reset``. Discretised with forward Euler at step ``dt``, the
current updated before the voltage (as snnTorch's ``Synaptic`` neuron and NIR's importers
do), it is PopSAN's ``c_t = dc c_{t-1} + x_t``, ``v_t = dv v_{t-1} (1 - s_{t-1}) + c_t``
exactly when::

    tau_syn = dt / (1 - dc)     w_in = tau_syn / dt = 1 / (1 - dc)
    tau_mem = dt / (1 - dv)     r    = tau_mem / dt = 1 / (1 - dv)
    v_leak = 0   v_threshold = vth   v_reset = 0 (PopSAN zeroes the membrane after a spike)

Assumptions: ``0 <= dc < 1`` and ``0 <= dv < 1`` (finite time constants); a reader runs
``timesteps`` steps per inference from zero state and thresholds strictly (``v > vth``).

The Euler step ``dt``. Only the ratios ``dt / tau`` define the network, so ``dt`` scales the
time constants and nothing else, but a reader must simulate with the ``dt`` the constants were
exported for. ``dt`` is stored in the metadata, yet not every reader looks there: snnTorch's
``import_from_nir`` (snnTorch 1.0) fixes ``dt = 1e-4`` and ignores the metadata, and refuses a
``CubaLIF`` whose ``r`` is not ``tau_mem / 1e-4``. The default, :data:`DEFAULT_DT` = ``1e-4``,
is therefore snnTorch's: the default PopSAN and SDDPG graphs import as
``snn.Synaptic(alpha=dc, beta=dv, threshold=vth, reset_mechanism="zero", reset_delay=False)``
layers that reproduce the actor's spikes exactly (tested with the real importer). The rate
SNNs' graphs are valid NIR for a reader that follows the node definitions, but snnTorch 1.0's
importer does not read them: it has no mapping for ``CubaLI`` (the readout) and turns ``IF``
into a leaky neuron (``snn.Leaky(beta=0.9)``, only for ``r = 1``).

Encoder and decoder. PopSAN's population encoder (Gaussian receptive fields and the regular
spike generator ``v += A; s = v > 0.999; v -= 0.999 s``) has no NIR primitive; on Loihi it ran
on the x86 host. The graph therefore starts at the encoder's spikes, and the encoder's
parameters travel in the graph metadata (``encoder_mean``, ``encoder_std`` ``[obs_dim,
enc_pop]``, ``encoder_threshold``, ``encoder_spikes``). The decoder is an ``Affine`` node
applied to the output spikes at every step: since it is affine, the mean of its outputs over
the ``timesteps`` steps equals the decoder applied to the firing rates, and the action is
``tanh`` of that mean (metadata ``readout``).

SddpgActor (:func:`sddpg_to_nir`). The spiking core as PopSAN's (``Affine`` -> ``CubaLIF``
per layer, the same time-constant mapping); the signed-rate encoder has no NIR primitive (it
runs on the host), so the graph starts at its spike channels and the encoder's scales and
signs travel in the metadata; the rate decoder is an ``Affine`` node ``2 I, -1`` applied to
the output spikes at every step, whose mean over the ``T`` steps is the action.

RateSNN (:func:`rate_snn_to_nir`). Graph::

    "input" -> "fc0" (Affine) -> "if0" (IF) -> ... -> "fc{L}" (Affine) -> "readout" (CubaLI)
      -> "output"

The ``"fc{i}"`` are :meth:`.rate_snn.RateSNN.connection_layers` in order. With the Linear+IF
encoder, ``"input"`` is the raw input, fed unchanged at every step, and ``"fc0" -> "if0"`` is
the encoder's ``Linear`` and IF neurons. With the Poisson encoder, which has no NIR primitive
(it runs on the host), ``"input"`` is its spikes and its bounds travel in the metadata
(``encoder_low``, ``encoder_high``: ``rate = clip((x - low) / (high - low), 0, 1)``, one
Bernoulli draw per step). NIR's ``IF``, ``dv/dt = r I``, spike when ``v > v_threshold``, then
``v = v_reset``, is, with forward Euler at step ``dt``, the reset-to-zero IF
``v_t = v_{t-1} (1 - s_{t-1}) + x_t`` exactly when ``r = 1 / dt``, ``v_threshold = vth``,
``v_reset = 0``. NIR has no reset by subtraction (``v -= vth``, the default of
:class:`.neurons.IF`), so a network with ``reset="subtract"`` is refused rather than exported
as a different network. The :class:`.neurons.NonFiringLIF` readout ``c_t = dc c_{t-1} + x_t``,
``v_t = dv v_{t-1} + c_t`` is ``nir.CubaLI`` (``CubaLIF`` without the threshold) with the same
Euler discretisation and constants as ``CubaLIF`` above (``tau_syn = dt / (1 - dc)``,
``w_in = 1 / (1 - dc)``, ``tau_mem = dt / (1 - dv)``, ``r = 1 / (1 - dv)``, ``v_leak = 0``;
``dc = 0`` gives ``tau_syn = dt``, i.e. ``I_t = x_t``); the network's value is its ``v`` (the
output node) at the last of the ``timesteps`` steps (metadata ``readout``).
"""

from __future__ import annotations

from itertools import pairwise
from pathlib import Path

import nir
import numpy as np
import torch
from torch import nn

from .neurons import IF, CurrentLIF, NonFiringLIF
from .popsan import PopSanActor
from .rate_coding import LinearIFEncoder, PoissonEncoder
from .rate_snn import RateSNN
from .sddpg import SddpgActor

DEFAULT_DT = 1e-4
"""Euler step (s) the exported time constants refer to: snnTorch's importer's fixed ``dt``
(module docstring); only ``dt / tau`` matters."""


def cuba_lif_parameters(dc: float, dv: float, dt: float = DEFAULT_DT) -> dict[str, float]:
    """NIR ``CubaLIF``/``CubaLI`` constants (``tau_syn``, ``tau_mem``, ``w_in``, ``r``)
    equivalent to the decays ``dc``, ``dv`` at Euler step ``dt`` (see the module docstring).

    Raises:
        ValueError: a decay outside ``[0, 1)`` or a non-positive ``dt``.
    """
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    for name, decay in (("dc", dc), ("dv", dv)):
        if not 0 <= decay < 1:
            raise ValueError(
                f"NIR export needs 0 <= {name} < 1 (a finite time constant), got {decay}"
            )
    tau_syn, tau_mem = dt / (1 - dc), dt / (1 - dv)
    return {"tau_syn": tau_syn, "tau_mem": tau_mem, "w_in": tau_syn / dt, "r": tau_mem / dt}


def to_nir(net: PopSanActor | RateSNN | SddpgActor, dt: float = DEFAULT_DT) -> nir.NIRGraph:
    """The NIR graph of ``net``: :func:`popsan_to_nir`, :func:`sddpg_to_nir` or
    :func:`rate_snn_to_nir` by its type.

    Raises:
        ValueError: another kind of network, or one these functions refuse.
    """
    if isinstance(net, PopSanActor):
        return popsan_to_nir(net, dt)
    if isinstance(net, SddpgActor):
        return sddpg_to_nir(net, dt)
    if isinstance(net, RateSNN):
        return rate_snn_to_nir(net, dt)
    raise ValueError(
        f"to_nir exports a PopSanActor, RateSNN or SddpgActor, got {type(net).__name__}"
    )


def popsan_to_nir(actor: PopSanActor, dt: float = DEFAULT_DT) -> nir.NIRGraph:
    """The NIR graph of a :class:`.popsan.PopSanActor` (module docstring)::

        "input" -> "fc0" (Affine) -> "lif0" (CubaLIF) -> ... -> "decoder" (Affine) -> "output"

    Metadata: ``dt``, ``timesteps``, ``encoder_mean``, ``encoder_std``, ``encoder_threshold``,
    ``encoder_spikes``, ``readout``.

    Raises:
        ValueError: ``actor`` is not a PopSanActor, or its decays have no finite NIR time
            constant.
    """
    if not isinstance(actor, PopSanActor):
        raise ValueError(f"popsan_to_nir exports a PopSanActor, got {type(actor).__name__}")
    nodes = _input_node(actor.layers[0].in_features) | _lif_chain(actor.layers, actor.neurons, dt)
    decoder = actor.decoder
    weight = _array(decoder.weight)
    block = np.zeros((decoder.act_dim, decoder.act_dim * decoder.pop), dtype=weight.dtype)
    for k in range(decoder.act_dim):
        block[k, k * decoder.pop : (k + 1) * decoder.pop] = weight[k]
    nodes["decoder"] = nir.Affine(weight=block, bias=_array(decoder.bias))
    encoder = actor.encoder
    metadata = {
        "source": "snn_bench.agents.PopSanActor (Tang et al., CoRL 2020)",
        "dt": float(dt),
        "timesteps": int(actor.timesteps),
        "encoder_mean": _array(encoder.mean),
        "encoder_std": _array(encoder.std),
        "encoder_threshold": float(encoder.threshold),
        "encoder_spikes": encoder.spikes,
        "readout": "action = tanh(mean over timesteps of the output node)",
    }
    return _graph(nodes, decoder.act_dim, metadata)


def sddpg_to_nir(actor: SddpgActor, dt: float = DEFAULT_DT) -> nir.NIRGraph:
    """The NIR graph of a :class:`.sddpg.SddpgActor` (module docstring)::

        "input" (24 spike channels) -> "fc0" (Affine) -> "lif0" (CubaLIF) -> ... -> "lif3"
          -> "decoder" (Affine: 2 x spikes - 1) -> "output" (2)

    Metadata: ``dt``, ``timesteps``, ``encoder_scales``, ``encoder_signed`` (per observation),
    ``encoder_channels`` (``[observation index, sign]`` per input channel), ``readout``.

    Raises:
        ValueError: ``actor`` is not an :class:`.sddpg.SddpgActor`, or its decays have no
            finite NIR time constant.
    """
    if not isinstance(actor, SddpgActor):
        raise ValueError(f"sddpg_to_nir exports an SddpgActor, got {type(actor).__name__}")
    encoder = actor.encoder
    nodes = _input_node(encoder.channels) | _lif_chain(actor.layers, actor.neurons, dt)
    dtype = nodes["fc0"].weight.dtype
    decoder = actor.decoder
    nodes["decoder"] = nir.Affine(
        weight=decoder.scale * np.eye(actor.act_dim, dtype=dtype),
        bias=np.full(actor.act_dim, decoder.offset, dtype=dtype),
    )
    gain = _array(encoder.gain)
    channels = np.stack([_array(encoder.source), np.sign(gain).astype(np.int64)], axis=1)
    metadata = {
        "source": "snn_bench.agents.SddpgActor (Tang et al., IROS 2020)",
        "dt": float(dt),
        "timesteps": int(actor.timesteps),
        "encoder_scales": np.array(encoder.scales),
        "encoder_signed": np.array(encoder.signed),
        "encoder_channels": channels,
        "readout": "action = mean over timesteps of the output node",
    }
    return _graph(nodes, actor.act_dim, metadata)


def rate_snn_to_nir(net: RateSNN, dt: float = DEFAULT_DT) -> nir.NIRGraph:
    """The NIR graph of a :class:`.rate_snn.RateSNN` (module docstring)::

        "input" -> "fc0" (Affine) -> "if0" (IF) -> ... -> "readout" (CubaLI) -> "output"

    Metadata: ``dt``, ``timesteps``, ``encoder`` (``"poisson"`` or ``"linif"``), ``input``
    (what the input node receives at each step), ``encoder_low``/``encoder_high`` (Poisson
    only), ``readout``.

    Raises:
        ValueError: ``net`` is not a RateSNN; its IF neurons reset by subtraction (NIR's ``IF``
            only resets to ``v_reset``); its readout decays have no finite NIR time constant;
            ``dt <= 0``.
    """
    if not isinstance(net, RateSNN):
        raise ValueError(f"rate_snn_to_nir exports a RateSNN, got {type(net).__name__}")
    encoder = net.encoder
    neurons: list[IF] = list(net.neurons)
    if isinstance(encoder, LinearIFEncoder):
        neurons.insert(0, encoder.neuron)
    if any(neuron.reset != "zero" for neuron in neurons):
        raise ValueError(
            "rate_snn_to_nir: NIR's IF neuron resets the membrane to v_reset after a spike and "
            "has no reset by subtraction (v -= vth); build the RateSNN with reset='zero' to "
            "export it"
        )
    layers = net.connection_layers()
    dtype = layers[0].weight.detach().cpu().numpy().dtype
    readout = _cuba_li(net.readout, net.out_features, dtype, dt)
    nodes = _input_node(net.in_features)
    for i, layer in enumerate(layers):
        nodes[f"fc{i}"] = nir.Affine(weight=_array(layer.weight), bias=_array(layer.bias))
        if i < len(neurons):
            n = layer.out_features
            nodes[f"if{i}"] = nir.IF(
                r=np.full((n,), 1.0 / dt, dtype=dtype),
                v_threshold=np.full((n,), neurons[i].vth, dtype=dtype),
                v_reset=np.zeros((n,), dtype=dtype),
            )
    nodes["readout"] = readout
    metadata = {
        "source": "snn_bench.agents.rate_snn.RateSNN",
        "dt": float(dt),
        "timesteps": int(net.timesteps),
        "encoder": net.encoding,
        "readout": "value = the output node (the readout's v) at the last of timesteps steps",
    }
    if isinstance(encoder, PoissonEncoder):
        low = encoder.low.detach().cpu().double()
        metadata["input"] = "Bernoulli spikes, rate clip((x - low) / (high - low), 0, 1)"
        metadata["encoder_low"] = low.numpy().copy()
        metadata["encoder_high"] = (low + 1.0 / encoder.inv_range.double()).numpy().copy()
    else:
        metadata["input"] = "the raw input x, the same at every step"
    return _graph(nodes, net.out_features, metadata)


def _array(t: torch.Tensor) -> np.ndarray:
    return t.detach().cpu().numpy().copy()


def _input_node(size: int) -> dict[str, nir.NIRNode]:
    return {"input": nir.Input(input_type={"input": np.array([size])})}


def _lif_chain(layers: nn.ModuleList, neurons: nn.ModuleList, dt: float) -> dict[str, nir.NIRNode]:
    """``"fc{i}"`` (Affine) and ``"lif{i}"`` (CubaLIF) for each ``Linear -> CurrentLIF``."""
    nodes: dict[str, nir.NIRNode] = {}
    for i, (layer, neuron) in enumerate(zip(layers, neurons, strict=True)):
        weight = _array(layer.weight)
        nodes[f"fc{i}"] = nir.Affine(weight=weight, bias=_array(layer.bias))
        nodes[f"lif{i}"] = _cuba_lif(neuron, layer.out_features, weight.dtype, dt)
    return nodes


def _graph(nodes: dict[str, nir.NIRNode], out_size: int, metadata: dict) -> nir.NIRGraph:
    """The chain ``nodes`` (in order) into an ``"output"`` node of ``out_size``."""
    nodes = nodes | {"output": nir.Output(output_type={"output": np.array([out_size])})}
    return nir.NIRGraph(nodes=nodes, edges=list(pairwise(nodes)), metadata=metadata)


def _cuba_li(neuron: NonFiringLIF, n: int, dtype: np.dtype, dt: float) -> nir.CubaLI:
    constants = cuba_lif_parameters(neuron.dc, neuron.dv, dt)
    return nir.CubaLI(
        tau_syn=np.full((n,), constants["tau_syn"], dtype=dtype),
        tau_mem=np.full((n,), constants["tau_mem"], dtype=dtype),
        r=np.full((n,), constants["r"], dtype=dtype),
        v_leak=np.zeros((n,), dtype=dtype),
        w_in=np.full((n,), constants["w_in"], dtype=dtype),
    )


def _cuba_lif(neuron: CurrentLIF, n: int, dtype: np.dtype, dt: float) -> nir.CubaLIF:
    constants = cuba_lif_parameters(neuron.dc, neuron.dv, dt)

    def full(value: float) -> np.ndarray:
        return np.full((n,), value, dtype=dtype)

    return nir.CubaLIF(
        tau_syn=full(constants["tau_syn"]),
        tau_mem=full(constants["tau_mem"]),
        r=full(constants["r"]),
        v_leak=full(0.0),
        v_threshold=full(neuron.vth),
        v_reset=full(0.0),
        w_in=full(constants["w_in"]),
    )


def export_nir(
    net: PopSanActor | RateSNN | SddpgActor, path: str | Path, dt: float = DEFAULT_DT
) -> nir.NIRGraph:
    """Write :func:`to_nir` of ``net`` to ``path`` (``nir.write``, HDF5) and return it."""
    graph = to_nir(net, dt)
    nir.write(str(path), graph)
    return graph


def export_sddpg_nir(actor: SddpgActor, path: str | Path, dt: float = DEFAULT_DT) -> nir.NIRGraph:
    """:func:`export_nir` of an :class:`.sddpg.SddpgActor` (ValueError for anything else)."""
    if not isinstance(actor, SddpgActor):
        raise ValueError(f"export_sddpg_nir exports an SddpgActor, got {type(actor).__name__}")
    return export_nir(actor, path, dt)
