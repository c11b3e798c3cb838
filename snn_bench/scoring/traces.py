"""The small analysis trace of one evaluation episode (``trace.json``, well under 1 MB).

Per step, what the env family records (:class:`snn_bench.families.Family.trace_step`, e.g. the
hexapod's torso height and vertical velocity: the centre-of-mass phase portrait of Naya et
al.'s Figs. 5-7); for a PopSAN actor the first two principal components of the raw
(normalised) observations, of the spike counts of an untrained encoder of the same shape and
of the trained encoder's (Naya et al.'s Fig. 4).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from ..agents import PopSanActor, PopulationEncoder
from .policies import Scored

TRACE_STEPS = 400
"""Steps of the trace at most (bounded so that ``trace.json`` stays small)."""

StepRecord = Callable[[gym.Env], Mapping[str, Mapping[str, float]]]
"""The env -> ``{group: {series: value}}`` recorded after each reset and step."""


def trace(env: gym.Env, scored: Scored, seed: int, record: StepRecord) -> dict[str, Any]:
    """The trace of one episode of ``env`` (closed here) from ``reset(seed=seed)``."""
    encoded: list[np.ndarray] = []
    hook = None
    if isinstance(scored.spiking, PopSanActor):
        hook = scored.spiking.encoder.register_forward_hook(
            lambda _m, _i, out: encoded.append(out.detach().sum(0).reshape(-1).numpy())
        )
    observations: list[np.ndarray] = []
    series: dict[str, dict[str, list[float]]] = {}
    try:
        obs, _ = env.reset(seed=seed)
        torch.manual_seed(seed)
        for _ in range(TRACE_STEPS):
            observations.append(scored.normalize(obs))
            for group, values in record(env).items():
                for name, value in values.items():
                    series.setdefault(group, {}).setdefault(name, []).append(float(value))
            obs, _, terminated, truncated, _ = env.step(scored.act(obs))
            if terminated or truncated:
                break
    finally:
        if hook is not None:
            hook.remove()
        env.close()
    out: dict[str, Any] = {"env_id": env.spec.id if env.spec else None, "steps": len(observations)}
    out.update(series)
    if encoded:
        raw = np.asarray(observations, dtype=np.float32)
        out["pca"] = {
            "raw": pca2(raw),
            "untrained": pca2(_untrained_spike_counts(scored.spiking.encoder, raw)),
            "encoded": pca2(np.asarray(encoded[: len(observations)])),
        }
    return out


def _untrained_spike_counts(encoder: PopulationEncoder, observations: np.ndarray) -> np.ndarray:
    """Spike counts per neuron of a population encoder of ``encoder``'s shape at its initial
    parameters (Tang et al.'s initialisation; Naya et al.'s Fig. 4(b)), one row per observation."""
    fresh = PopulationEncoder(
        encoder.obs_dim,
        encoder.pop,
        encoder.timesteps,
        spikes=encoder.spikes,
        threshold=encoder.threshold,
    )
    with torch.no_grad():
        return fresh(torch.as_tensor(observations)).sum(0).numpy()


def pca2(data: np.ndarray) -> dict[str, Any]:
    """The first two principal components of the rows of ``data`` and their explained variance."""
    centred = data - data.mean(axis=0)
    _, singular, vt = np.linalg.svd(centred, full_matrices=False)
    variance = singular**2
    ratio = variance[:2] / variance.sum() if variance.sum() > 0 else np.zeros(2)
    return {
        "components": np.round(centred @ vt[:2].T, 4).tolist(),
        "explained_variance_ratio": ratio.tolist(),
    }
