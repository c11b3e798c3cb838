"""The seed papers' published numbers as leaderboard rows (``source: "published"``).

:func:`published_entries` builds schema-valid rows from ``snn_bench/data/published.yaml``, each
with its citation and table; ``--publish`` merges them beside the measured rows.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping
from functools import cache
from typing import Any

import yaml

from ..harness.cells import cell_key
from .board_file import DATA, METRIC_NAMES, validate_entry


@cache
def _published_data() -> dict:
    return yaml.safe_load((DATA / "published.yaml").read_text(encoding="utf-8"))


def published_entries(suite: str) -> list[dict]:
    """The papers' published rows for ``suite`` (``snn_bench/data/published.yaml``), as
    schema-valid leaderboard entries with ``source: "published"``; empty for a suite the
    papers have no rows for. Each call returns fresh copies."""
    data = _published_data()
    entries = []
    for group in data["hexapod_sweeps"]:
        entries += _filtered(group, _sweep_rows(group), suite)
    for group in data["groups"]:
        entries += _filtered(group, group["rows"], suite)
    built = [_published_entry(data["agents"], group, row) for group, row in entries]
    for i, entry in enumerate(built):
        validate_entry(entry, f"published.yaml row {i} for suite {suite!r}")
    return built


def _filtered(group: Mapping, rows: Iterable[Mapping], suite: str) -> list[tuple[Mapping, Mapping]]:
    if suite not in group["suites"]:
        return []
    wanted = group["suites"][suite] or {}
    return [
        (group, row)
        for row in rows
        if all(row.get("env_kwargs", {}).get(k) == v for k, v in wanted.items())
    ]


def _sweep_rows(group: Mapping) -> list[dict]:
    rows = []
    for row in group["rows"]:
        for alpha, (mean, sd), cot in zip(
            group["alphas"], row["reward_without_survival"], row["cot"], strict=True
        ):
            walked = cot != "X"
            rows.append(
                {
                    "agent": row["agent"],
                    "label": row["label"],
                    "paper_table": group["paper_table"],
                    "steps": row["steps"],
                    "budget": row["budget"],
                    "env_kwargs": {"alpha": alpha},
                    "metrics": {
                        "reward_without_survival": {
                            "n": group["reward_evaluations"],
                            "mean": mean,
                            "std": sd,
                        },
                        # Table 2 uses the authors' own formula: the measured paper_cot
                        "paper_cot": {"n": 1, "mean": cot, "std": None} if walked else None,
                        "walked_rate": {"n": 1, "mean": 1.0 if walked else 0.0, "std": None},
                    },
                }
            )
    return rows


def _published_entry(agents: Mapping, group: Mapping, row: Mapping) -> dict:
    env_kwargs = copy.deepcopy(row.get("env_kwargs", {}))
    overrides = copy.deepcopy(row.get("agent_overrides", {}))
    budget = row.get("budget", group.get("budget"))
    metrics: dict[str, Any] = dict.fromkeys(METRIC_NAMES)
    for name, value in row.get("metrics", {}).items():
        is_aggregate = isinstance(value, Mapping) and "mean" in value
        metrics[name] = (
            {
                "n": value["n"],
                "mean": value["mean"],
                "std": value["std"],
                "iqm": None,
                "iqm_ci": None,
            }
            if is_aggregate
            else copy.deepcopy(value)
        )
    notes = " ".join(n for n in (group.get("notes"), row.get("notes")) if n)
    entry = {
        "key": cell_key(group["env_id"], env_kwargs, row["agent"], overrides, budget),
        "env_id": group["env_id"],
        "env_kwargs": env_kwargs,
        "agent": row["agent"],
        "agent_overrides": overrides,
        "algorithm": agents[row["agent"]]["algorithm"],
        "spiking": agents[row["agent"]]["spiking"],
        "precision": "unreported",
        "budget": budget,
        "steps": row["steps"],
        "seeds": [],
        "source": "published",
        "citation": " ".join(group["citation"].split()),
        "paper_table": f"{row['paper_table']}; the paper's agent: {row['label']}",
        "simulator": group["simulator"],
        "metrics": metrics,
        "energy": dict(row.get("energy", {})),
        "ops": None,
        "hardware": {},
        "versions": {},
        "git_commit": None,
        "wall_time_s": None,
        "run": None,
    }
    if notes:
        entry["notes"] = " ".join(notes.split())
    return entry
