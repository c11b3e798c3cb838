"""From finished cells to leaderboard entries and the table a person reads at a glance.

:func:`build_entries` groups the cells of a run by leaderboard key (everything but the seed)
and aggregates each scalar score across seeds with :func:`snn_bench.metrics.aggregate_seeds`
(mean, std, interquartile mean with its scipy-bootstrap 95% interval): per seed the mean
episode return, success rate, final distance to goal, mean cost of transport over the episodes
that walked, reward without survival and walked rate (hexapod), and the 8-bit evaluation's mean
return. Energy and operation counts per inference are averaged over seeds. :func:`table`
prints one row per entry: reward, success, CoT, synops and MACs per inference, energy per
inference on ``loihi`` for spiking agents and on ``cpu``/``gpu``/``jetson_arm`` for DNN agents,
and the DNN/SNN energy ratio (the DNN twin, :func:`energy_ratio`: same algorithm and
network size on the same env, on ``cpu``, over the spiking agent on ``loihi``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..harness.cells import Cell, cell_key
from ..scoring.energy import DNN_PROFILES, SNN_PROFILE
from ..scoring.metrics import aggregate_seeds
from .tables import joules
from .twins import energy_ratio


def _per_seed(metrics: Mapping[str, Any]) -> dict[str, float | None]:
    scores = metrics["scores"]
    cot = scores.get("cot") or {}
    rws = scores.get("reward_without_survival") or {}
    walked = scores.get("walked") or {}
    paper_cot = scores.get("paper_cot") or {}
    quantized = scores.get("quantized_8bit") or {}
    return {
        "reward": scores["reward"]["mean"],
        "success_rate": scores.get("success_rate"),
        "distance_to_goal": scores.get("distance_to_goal"),
        "cot": cot.get("mean"),
        "reward_without_survival": rws.get("mean"),
        "walked_rate": walked.get("rate"),
        "paper_cot": paper_cot.get("mean"),
        "quantized_reward": (quantized.get("reward") or {}).get("mean"),
    }


def _aggregate(values: Sequence[float | None]) -> dict | None:
    present = [v for v in values if v is not None]
    return aggregate_seeds(present) if present else None


def _mean_dicts(dicts: Sequence[Mapping[str, Any] | None]) -> dict[str, float] | None:
    present = [d for d in dicts if d]
    if not present:
        return None
    keys = [k for k in present[0] if all(isinstance(d.get(k), int | float) for d in present)]
    return {k: float(np.mean([d[k] for d in present])) for k in keys}


def _curve(curves: Sequence[Mapping[str, list]]) -> dict[str, list] | None:
    lengths = {len(c["steps"]) for c in curves}
    if not curves or lengths == {0} or len(lengths) != 1:
        return None
    values = np.asarray([c["mean"] for c in curves], dtype=float)
    return {
        "steps": list(curves[0]["steps"]),
        "mean": values.mean(axis=0).tolist(),
        "std": values.std(axis=0).tolist(),
    }


def build_entries(
    finished: Sequence[tuple[Cell, Mapping[str, Any], Path]],
    run_name: str | None,
    trace_path: Mapping[str, str] | None = None,
) -> list[dict[str, Any]]:
    """Leaderboard entries (``source: "measured"``) of the finished cells of one run.

    Args:
        finished: ``(cell, metrics.json content, cell folder)`` of every finished cell.
        run_name: the run folder's name, recorded in each entry.
        trace_path: per entry key, the trace path to record (default: none).
    """
    groups: dict[str, list[tuple[Cell, Mapping[str, Any]]]] = {}
    for cell, metrics, _ in finished:
        groups.setdefault(cell.key, []).append((cell, metrics))
    entries = []
    for key, members in groups.items():
        members.sort(key=lambda m: m[0].seed)
        cell, first = members[0]
        per_seed = [_per_seed(m) for _, m in members]
        metric_names = per_seed[0].keys()
        metrics: dict[str, Any] = {
            name: _aggregate([p[name] for p in per_seed]) for name in metric_names
        }
        curve = _curve([m["learning_curve"] for _, m in members])
        if curve is not None:
            metrics["learning_curve"] = curve
        metrics["per_seed"] = [
            {"seed": c.seed, "label": c.label, **p, "wall_time_s": m["wall_time_s"]}
            for (c, m), p in zip(members, per_seed, strict=True)
        ]
        entries.append(
            {
                "key": cell_key(
                    cell.env_id, cell.env_kwargs, cell.agent, cell.agent_overrides, cell.budget
                ),
                "env_id": cell.env_id,
                "env_kwargs": dict(cell.env_kwargs),
                "agent": cell.agent,
                "agent_overrides": dict(cell.agent_overrides),
                "algorithm": first["algorithm"],
                "spiking": bool(first["spiking"]),
                "precision": first["precision"],
                "budget": cell.budget,
                "steps": int(first["steps"]),
                "seeds": [c.seed for c, _ in members],
                "source": "measured",
                "metrics": metrics,
                "energy": _mean_dicts([m["scores"]["energy"] for _, m in members]) or {},
                "ops": _mean_dicts([m["scores"]["ops"] for _, m in members]),
                "hardware": first["hardware"],
                "versions": first["versions"],
                "git_commit": first["git_commit"],
                "wall_time_s": float(sum(m["wall_time_s"] for _, m in members)),
                "run": run_name,
                "trace": (trace_path or {}).get(key),
                "notes": _notes(cell, first),
            }
        )
    return entries


def _notes(cell: Cell, metrics: Mapping[str, Any]) -> str:
    notes = []
    if cell.label != cell.agent:
        notes.append(f"label {cell.label}")
    if cell.agent.startswith("published-"):
        notes.append(f"the authors' released weights, scored here: {metrics['citation']}")
    return "; ".join(notes)


def _fmt(value: float | None, digits: int = 3) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}g}"


def _reward_text(entry: Mapping[str, Any], per_cell: Mapping[str, Any]) -> str:
    reward = entry["metrics"]["reward"]
    if reward["n"] > 1:
        return f"{reward['mean']:.1f} +- {reward['std']:.1f} ({reward['n']} seeds)"
    stats = per_cell["scores"]["reward"]
    return f"{stats['mean']:.1f} +- {stats['std']:.1f}"


def table(
    entries: Sequence[Mapping[str, Any]],
    labels: Mapping[str, str],
    first_cells: Mapping[str, Mapping[str, Any]],
    failed: Sequence[tuple[Cell, str]] = (),
    skipped: Sequence[tuple[Cell, str]] = (),
):
    """A ``rich.table.Table`` of the entries (module docstring), failed cells listed last.

    Args:
        entries: from :func:`build_entries`.
        labels: per entry key, the agent's label in the suite.
        first_cells: per entry key, the metrics of its first seed (for the episode spread).
        failed: ``(cell, error)`` of cells that failed.
        skipped: ``(cell, reason)`` of published agents' cells whose weights were missing.
    """
    from rich.table import Table

    out = Table(title="snn-bench results", show_lines=False)
    for name, justify in (
        ("env", "left"),
        ("agent", "left"),
        ("steps", "right"),
        ("reward", "right"),
        ("success", "right"),
        ("CoT", "right"),
        ("synops/inf", "right"),
        ("MACs/inf", "right"),
        ("energy/inf", "left"),
        ("DNN/SNN energy", "right"),
    ):
        out.add_column(name, justify=justify)
    for entry in entries:
        ops = entry["ops"] or {}
        metrics = entry["metrics"]
        profiles = (SNN_PROFILE,) if entry["spiking"] else DNN_PROFILES
        energy = " | ".join(f"{p} {joules(entry['energy'].get(p))}" for p in profiles)
        kwargs = " ".join(f"{k}={v}" for k, v in sorted(entry["env_kwargs"].items()))
        success = metrics["success_rate"]
        cot = metrics["cot"]
        ratio = energy_ratio(entry, entries)
        out.add_row(
            f"{entry['env_id'].removeprefix('SnnBench/')} {kwargs}".strip(),
            labels.get(entry["key"], entry["agent"]) + (" (SNN)" if entry["spiking"] else ""),
            str(entry["steps"]),
            _reward_text(entry, first_cells[entry["key"]]),
            _fmt(success["mean"], 2) if success else "-",
            _fmt(cot["mean"]) if cot else "-",
            _fmt(ops.get("synops")),
            _fmt(ops.get("dense_macs") if not entry["spiking"] else ops.get("macs")),
            energy,
            f"{ratio:.1f}x" if ratio is not None else "-",
        )
    for status, rows in (("FAILED", failed), ("SKIPPED", skipped)):
        for cell, why in rows:
            out.add_row(
                cell.env_id.removeprefix("SnnBench/"), cell.label, status, why[:60], *("",) * 6
            )
    return out
