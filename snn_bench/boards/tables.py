"""The page's tables: the summary (each SNN beside its DNN twin), the measured rows and the
papers' published rows, as Markdown and as HTML, and how their numbers are written."""

from __future__ import annotations

import html
from collections.abc import Iterable, Mapping, Sequence

from .board import agent_label, env_label
from .drawing import energy_point
from .twins import dnn_twin, energy_ratio

MEASURED_HEADER = (
    "env",
    "agent",
    "SNN",
    "budget",
    "steps",
    "seeds",
    "reward",
    "success",
    "CoT",
    "paper CoT",
    "walked",
    "reward w/o survival",
    "8-bit reward",
    "energy / inference",
    "run",
)

PUBLISHED_HEADER = (
    "env",
    "agent",
    "SNN",
    "budget",
    "steps",
    "reward w/o survival",
    "success",
    "distance",
    "CoT",
    "paper CoT",
    "walked",
    "energy / inference",
    "source",
)


def _cell_columns(e: Mapping) -> list[str]:
    """The columns both tables start with: env, agent, SNN, budget, steps."""
    return [
        env_label(e),
        agent_label(e),
        "yes" if e["spiking"] else "no",
        e["budget"],
        _count(e["steps"]),
    ]


def measured_rows(entries: Sequence[dict]) -> list[list[str]]:
    return [
        [
            *_cell_columns(e),
            " ".join(str(s) for s in e["seeds"]),
            aggregate_text(e["metrics"]["reward"]),
            aggregate_text(e["metrics"]["success_rate"]),
            aggregate_text(e["metrics"]["cot"]),
            aggregate_text(e["metrics"].get("paper_cot")),
            aggregate_text(e["metrics"]["walked_rate"]),
            aggregate_text(e["metrics"]["reward_without_survival"]),
            aggregate_text(e["metrics"]["quantized_reward"]),
            _energy_text(e, preferred_only=True),
            e["run"] or "",
        ]
        for e in entries
    ]


def published_rows(entries: Sequence[dict], refs: Mapping[str, int]) -> list[list[str]]:
    return [
        [
            *_cell_columns(e),
            aggregate_text(e["metrics"]["reward_without_survival"]),
            aggregate_text(e["metrics"]["success_rate"]),
            aggregate_text(e["metrics"]["distance_to_goal"]),
            aggregate_text(e["metrics"]["cot"]),
            aggregate_text(e["metrics"].get("paper_cot")),
            _walked(e["metrics"]["walked_rate"]),
            _energy_text(e, preferred_only=False),
            f"[{refs[e['citation']]}] {e['paper_table']}",
        ]
        for e in entries
    ]


def references(entries: Iterable[dict]) -> dict[str, int]:
    refs: dict[str, int] = {}
    for e in entries:
        refs.setdefault(e["citation"], len(refs) + 1)
    return refs


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return [line(header), line(["---"] * len(header)), *(line(r) for r in rows)]


def html_table(header: Sequence[str], rows: Sequence[Sequence[str]], sortable: bool = False) -> str:
    """An HTML table; ``sortable``: a click on a header sorts by that column (the page's
    script, :data:`snn_bench.boards.page.SORT_SCRIPT`)."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    kind = ' class="sortable"' if sortable else ""
    return f"<table{kind}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _number(value: float) -> str:
    return f"{value:.4g}"


def _count(value: int | None) -> str:
    return "" if value is None else f"{value:,}"


def aggregate_text(metric: Mapping | None) -> str:
    if metric is None:
        return ""
    text = _number(metric["mean"])
    return text if metric["std"] is None else f"{text} ± {_number(metric['std'])}"


def _walked(metric: Mapping | None) -> str:
    if metric is None:
        return ""
    return "yes" if metric["mean"] >= 1.0 else ("X" if metric["mean"] == 0.0 else "partly")


def joules(value: float | None) -> str:
    """``value`` joules with a unit (``"3.2 uJ"``); ``"-"`` for None."""
    if value is None:
        return "-"
    for scale, unit in ((1.0, "J"), (1e-3, "mJ"), (1e-6, "uJ"), (1e-9, "nJ")):
        if abs(value) >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value / 1e-12:.3g} pJ"


def _energy_text(entry: Mapping, *, preferred_only: bool) -> str:
    if preferred_only:
        point = energy_point(entry)
        return "" if point is None else f"{point[0]} {joules(point[1])}"
    return ", ".join(f"{name} {joules(j)}" for name, j in entry["energy"].items())


SUMMARY_HEADER = (
    "env",
    "budget",
    "SNN",
    "DNN twin",
    "reward SNN / DNN",
    "success SNN / DNN",
    "walked SNN / DNN",
    "energy / inference SNN / DNN",
    "DNN / SNN energy",
)


def summary_rows(entries: Sequence[dict]) -> list[list[str]]:
    """One row per measured spiking entry with a DNN twin
    (:func:`snn_bench.boards.twins.dnn_twin`): the two side by side."""
    rows = []
    for entry in entries:
        twin = dnn_twin(entry, entries)
        if twin is None:
            continue
        pair = (entry, twin)
        rows.append(
            [
                env_label(entry),
                entry["budget"],
                agent_label(entry),
                agent_label(twin),
                *(
                    " / ".join(_mean(e["metrics"][name]) for e in pair)
                    for name in ("reward", "success_rate", "walked_rate")
                ),
                " / ".join(_energy_text(e, preferred_only=True) for e in pair),
                f"{energy_ratio(entry, entries):.1f}x",
            ]
        )
    return rows


def _mean(metric: Mapping | None) -> str:
    return "-" if metric is None else _number(metric["mean"])
