"""Low-precision deployment check: a spiking actor with its weights quantised to 8 bits.

The SDDPG and PopSAN authors deployed their actors to Loihi with low-precision weights after
layer-wise rescaling (Tang et al., IROS 2020; Tang et al., CoRL 2020). :func:`quantize_weights`
emulates that on a deep copy: every weight tensor of the spiking core (the connection layers
of :func:`snn_bench.scoring.counting.core_connection_layers`, i.e. not the encoder/decoder,
which run on the host in full precision) gets its own symmetric scale
``s = max|W| / (2**(bits-1) - 1)`` and is replaced by ``round(W / s) * s`` (integers in
``[-(2**(bits-1) - 1), 2**(bits-1) - 1]``, kept as floats: fake quantisation). Biases are left
in full precision. :func:`evaluate_quantized` scores the copy next to the original on the same
seeded episodes.
"""

from __future__ import annotations

import copy
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from .counting import core_connection_layers
from .evaluation import evaluate
from .metrics import REWARD, SUCCESS_RATE


def quantize_tensor(weight: torch.Tensor, bits: int = 8) -> torch.Tensor:
    """``weight`` rounded to ``bits``-bit symmetric integers times one scale (a new tensor)."""
    levels = 2 ** (bits - 1) - 1
    peak = weight.detach().abs().max()
    if peak == 0:
        return weight.detach().clone()
    scale = peak / levels
    return torch.round(weight.detach() / scale).clamp_(-levels, levels) * scale


def quantize_weights(model: nn.Module, bits: int = 8) -> nn.Module:
    """A deep copy of ``model`` with every spiking-core weight quantised (per-layer scale).

    The original is not touched.

    Raises:
        ValueError: ``bits`` is not an int in [2, 16], or the model has no connection layer.
    """
    if isinstance(bits, bool) or not isinstance(bits, int) or not 2 <= bits <= 16:
        raise ValueError(f"bits must be an int in [2, 16], got {bits!r}")
    quantized = copy.deepcopy(model)
    layers = core_connection_layers(quantized)
    if not layers:
        raise ValueError(f"{type(model).__name__} has no connection layer to quantise")
    with torch.no_grad():
        for layer in layers:
            layer.weight.copy_(quantize_tensor(layer.weight, bits))
    return quantized


def _forward_action(module: nn.Module, obs: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        return module(torch.as_tensor(obs, dtype=torch.float32)[None])[0].cpu().numpy()


def evaluate_quantized(
    make_env: Callable[[], gym.Env],
    actor: nn.Module,
    episodes: int = 10,
    seed: int = 0,
    act: Callable[[nn.Module, np.ndarray], np.ndarray] = _forward_action,
    bits: int = 8,
    full_precision: dict | None = None,
) -> dict:
    """Evaluate ``actor`` in full precision and with ``bits``-bit weights, on the same episodes.

    Args:
        make_env: builds a fresh env (called once per evaluation; the envs are closed).
        actor: the network to quantise (e.g. a PopSAN actor, or an SB3 ``model.policy``).
        episodes, seed: as :func:`snn_bench.scoring.evaluation.evaluate`.
        act: ``act(network, obs) -> action``; default: ``network(obs[None])[0]`` as numpy. For
            an SB3 model's ``model.policy``, :func:`snn_bench.agents.policy_fn` with the
            model's normalisation: ``lambda policy, obs: policy_fn(model, network=policy)(obs)``.
        bits: weight precision.
        full_precision: the full-precision evaluation of these episodes if it was already
            made (e.g. with its operations counted); it is then not run again.

    Returns:
        ``{"bits", "full_precision", "quantized", "reward_change", "success_rate_change"}``:
        the two evaluations' task metrics, the change of mean reward (quantised minus full),
        and the change of success rate (None where the env defines no success).
    """
    quantized = quantize_weights(actor, bits)
    results = {} if full_precision is None else {"full_precision": full_precision}
    for key, network in (("full_precision", actor), ("quantized", quantized)):
        if key in results:
            continue
        env = make_env()
        try:
            results[key] = evaluate(env, lambda obs, n=network: act(n, obs), episodes, seed)
        finally:
            env.close()
    full, low = results["full_precision"], results["quantized"]
    success_change = None
    if full[SUCCESS_RATE] is not None and low[SUCCESS_RATE] is not None:
        success_change = low[SUCCESS_RATE] - full[SUCCESS_RATE]
    return {
        "bits": bits,
        **results,
        "reward_change": low[REWARD]["mean"] - full[REWARD]["mean"],
        "success_rate_change": success_change,
    }
