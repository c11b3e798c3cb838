"""Each spiking row's DNN twin, and the DNN/SNN energy ratio of the two."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..scoring.energy import DNN_PROFILE, SNN_PROFILE


def energy_ratio(entry: Mapping[str, Any], entries: Sequence[Mapping[str, Any]]) -> float | None:
    """For a spiking entry: its DNN twin's (:func:`dnn_twin`) energy per inference on
    ``cpu`` over this entry's on ``loihi``. None when there is no twin."""
    twin = dnn_twin(entry, entries)
    if twin is None:
        return None
    return twin["energy"][DNN_PROFILE] / entry["energy"][SNN_PROFILE]


def dnn_twin(
    entry: Mapping[str, Any], entries: Sequence[Mapping[str, Any]]
) -> Mapping[str, Any] | None:
    """The DNN twin of a spiking entry with an energy on ``loihi``, None when there is none.

    The twin is a DNN entry on the same env and env kwargs at the same budget (a row trained
    for 200k steps is no twin of one trained for 20k): of the same algorithm if there is one,
    and among those the network of the same size. The size is read from the counted
    operations: a spiking network's dense-equivalent MACs per timestep (``dense_macs`` over
    ``timesteps``) equal those of a dense network of its layers, so the twin is the DNN whose
    ``dense_macs`` are closest to them (in ratio). A suite with two DNN sizes per algorithm (the
    arm-reach paper's small and large networks) so pairs each spiking agent with its own size.
    """
    if not entry["spiking"] or not entry["energy"].get(SNN_PROFILE):
        return None
    twins = [
        e
        for e in entries
        if not e["spiking"]
        and e["env_id"] == entry["env_id"]
        and e["env_kwargs"] == entry["env_kwargs"]
        and e.get("budget") == entry.get("budget")
        and e["energy"].get(DNN_PROFILE)
    ]
    if not twins:
        return None
    per_step = _dense_macs_per_timestep(entry)
    return min(
        twins,
        key=lambda e: (e["algorithm"] != entry["algorithm"], _size_mismatch(per_step, e)),
    )


def _dense_macs_per_timestep(entry: Mapping[str, Any]) -> float | None:
    ops = entry.get("ops") or {}
    if not ops.get("dense_macs") or not ops.get("timesteps"):
        return None
    return ops["dense_macs"] / ops["timesteps"]


def _size_mismatch(per_step: float | None, dnn: Mapping[str, Any]) -> float:
    """``|log(DNN dense MACs / the spiking network's per timestep)|``; 0 when either is
    unknown (then every DNN of the algorithm is as good a twin, the first wins)."""
    dense = (dnn.get("ops") or {}).get("dense_macs")
    if not per_step or not dense:
        return 0.0
    return abs(float(np.log(dense / per_step)))
