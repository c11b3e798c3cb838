"""The plots every suite's page has (learning curves, reward against energy, success rates,
the PCA of the PopSAN traces), and :func:`plots`, which draws them and each env family's.

Measured rows and the papers' published rows are drawn apart (published: hollow or hatched
marks, dashed lines, or their own panel). A plot whose data is absent is not drawn: the page
says why in its place.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import EngFormatter, NullFormatter

from ..families import families, family_of
from ..families.base import Plot
from ..scoring.energy import DNN_PROFILE, SNN_PROFILE
from .board import Board, agent_label, env_label, panel_title, series_label
from .drawing import (
    DNN_COLOR,
    MAX_PANELS,
    SNN_COLOR,
    energy_point,
    group,
    more_note,
    panels,
    svg,
    thin,
    trace_note,
    traces,
)

MAX_PCA_CELLS = 4


@dataclass(frozen=True)
class DrawnPlot:
    """One figure of the page: its SVG, or the reason it was not drawn."""

    id: str
    title: str
    svg: str | None
    note: str | None = None


def plots(board: Board) -> list[DrawnPlot]:
    """Every plot of one leaderboard file (:data:`GENERIC_PLOTS`, then each env family's),
    drawn or with the reason it is not."""
    result = []
    for spec in (*GENERIC_PLOTS, *(p for family in families() for p in family.plots())):
        plot_id = f"{board.anchor}-{spec.id}"
        figure, note = spec.maker(board)
        drawn = None if figure is None else svg(figure, plot_id)
        result.append(DrawnPlot(plot_id, spec.title, drawn, note))
    return result


def _learning_curves(board: Board) -> tuple[Figure | None, str | None]:
    rows = [e for e in board.rows("measured") if e["metrics"].get("learning_curve")]
    rows = [e for e in rows if e["metrics"]["learning_curve"]["steps"]]
    if not rows:
        return None, "Not drawn: no measured entry has a learning curve."
    # One panel per env and step count: a 200k-step curve beside 20k-step ones would squeeze them.
    groups = group(rows, lambda e: (env_label(e), e["steps"]))
    shown = sorted(groups)[:MAX_PANELS]
    figure, axes = panels(len(shown))
    for ax, (env, steps) in zip(axes, shown, strict=True):
        for entry in groups[env, steps]:
            curve = entry["metrics"]["learning_curve"]
            at, mean, std = (np.asarray(curve[k], dtype=float) for k in ("steps", "mean", "std"))
            style = "-" if entry["spiking"] else "--"
            (line,) = ax.plot(at, mean, style, label=series_label(entry), marker=".")
            ax.fill_between(at, mean - std, mean + std, alpha=0.2, color=line.get_color())
        ax.set(xlabel="steps", ylabel="eval reward")
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))  # 200k, not 200000 (ticks overlap)
        ax.set_title(f"{panel_title(groups[env, steps][0])}, {steps:,} steps", fontsize="small")
        ax.legend(fontsize="x-small")
    return figure, more_note(len(groups))


def _reward_vs_energy(board: Board) -> tuple[Figure | None, str | None]:
    measured = [
        e
        for e in board.rows("measured")
        if e["metrics"]["reward"] is not None and energy_point(e) is not None
    ]
    if not measured:
        return None, "Not drawn: no measured entry has both a reward and an energy."
    groups = group(measured, env_label)
    published = group(
        (e for e in board.rows("published") if energy_point(e) is not None), lambda e: e["env_id"]
    )
    shown = sorted(groups)[:MAX_PANELS]
    figure, axes = panels(len(shown))
    for ax, env in zip(axes, shown, strict=True):
        for entry in groups[env]:
            profile, joules = energy_point(entry)
            reward = entry["metrics"]["reward"]
            color = SNN_COLOR if entry["spiking"] else DNN_COLOR
            ax.errorbar(
                joules,
                reward["mean"],
                yerr=reward["std"] or 0.0,
                fmt="o",
                color=color,
                label=f"{series_label(entry)} [{profile}]",
            )
        _published_energies(ax, published.get(groups[env][0]["env_id"], []))
        ax.set_xscale("log")
        low, high = ax.get_xlim()
        ax.set_xlim(low / 3, high * 3)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set(xlabel="energy per inference (J)", ylabel="reward")
        ax.set_title(panel_title(groups[env][0]), fontsize="small")
        ax.legend(fontsize="x-small")
    figure.suptitle(
        f"SNN (orange) at {SNN_PROFILE}, DNN (blue) at {DNN_PROFILE}; dotted: published energies",
        fontsize="small",
    )
    return figure, more_note(len(groups))


def _success_rates(board: Board) -> tuple[Figure | None, str | None]:
    rows = [
        e
        for e in board.data["entries"]
        if family_of(e["env_id"]).reports_success and e["metrics"]["success_rate"]
    ]
    if not any(e["source"] == "measured" for e in rows):
        return None, "Not drawn: no measured navigation or reach entry has a success rate."
    groups = group(rows, env_label)
    shown = sorted(groups)[:MAX_PANELS]
    tallest = max(len(groups[env]) for env in shown)
    figure, axes = panels(len(shown), width=8.0, height=1.2 + 0.22 * tallest, max_cols=1)
    for ax, env in zip(axes, shown, strict=True):
        series = sorted(groups[env], key=lambda e: (e["source"], agent_label(e)))
        for i, entry in enumerate(series):
            rate = entry["metrics"]["success_rate"]
            color = SNN_COLOR if entry["spiking"] else DNN_COLOR
            published = entry["source"] == "published"
            ax.barh(
                i,
                rate["mean"],
                xerr=rate["std"] or 0.0,
                color="white" if published else color,
                edgecolor=color,
                hatch="//" if published else None,
            )
        ax.set_yticks(range(len(series)), [series_label(e) for e in series], fontsize=6)
        ax.set(xlabel="success rate", xlim=(0, 1.05))
        ax.set_title(panel_title(series[0]), fontsize="small")
    figure.suptitle("SNN orange, DNN blue; hatched: published", fontsize="small")
    return figure, more_note(len(groups))


_PCA_PANELS = (
    ("raw", "(a) raw observations"),
    ("untrained", "(b) untrained encoder"),
    ("encoded", "(c) trained encoder"),
)


def _observation_pca(board: Board) -> tuple[Figure | None, str | None]:
    found, count, problems = traces(
        board,
        (("pca", "raw", "components"), ("pca", "encoded", "components")),
        optional=[
            ("pca", part, field)
            for part, _ in _PCA_PANELS
            for field in ("components", "explained_variance_ratio")
        ],
        limit=MAX_PCA_CELLS,
    )
    if not found:
        reason = "Not drawn: no entry has a trace with pca.raw and pca.encoded components."
        return None, " ".join(filter(None, (reason, trace_note(problems))))
    panels = [
        (p, t) for p, t in _PCA_PANELS if any(("pca", p, "components") in f for _, f in found)
    ]
    figure = Figure(figsize=(3.8 * len(panels), 3.6 * len(found)), layout="constrained")
    axes = figure.subplots(len(found), len(panels), squeeze=False)
    for row, (entry, trace) in zip(axes, found, strict=True):
        for ax, (part, title) in zip(row, panels, strict=True):
            ax.set_title(
                f"{title}\n{series_label(entry)}\n{panel_title(entry)}", fontsize="x-small"
            )
            points = trace.get(("pca", part, "components"))
            if points is None:
                ax.text(0.5, 0.5, "not in the trace", ha="center", transform=ax.transAxes)
                continue
            if points.ndim != 2 or not points.size:
                ax.text(0.5, 0.5, "no components per step", ha="center", transform=ax.transAxes)
                continue
            points = thin(points)
            if points.shape[1] < 2:
                points = np.hstack([points, np.zeros((len(points), 2 - points.shape[1]))])
            ax.scatter(
                points[:, 0],
                points[:, 1],
                c=np.arange(len(points)),
                s=3,
                cmap="viridis",
                rasterized=True,
            )
            ratio = trace.get(("pca", part, "explained_variance_ratio"))
            labels = [f"PC {i + 1}" for i in range(2)]
            if ratio is not None and ratio.size >= 2:
                labels = [
                    f"{label} ({100 * r:.0f}%)" for label, r in zip(labels, ratio, strict=False)
                ]
            ax.set(xlabel=labels[0], ylabel=labels[1])
    note = "Colour: step in the episode."
    if len(panels) < len(_PCA_PANELS):
        note += " No trace has the untrained encoder's components (pca.untrained)."
    if count > len(found):
        note += f" Only the first {len(found)} of {count} cells with a trace are drawn."
    return figure, " ".join(filter(None, (note, trace_note(problems))))


def _published_energies(ax: Axes, entries: Sequence[dict]) -> None:
    """The papers' energies on ``ax``: a hollow point with a reward, else a dotted line."""
    for entry in entries:
        color = SNN_COLOR if entry["spiking"] else DNN_COLOR
        for profile, joules in entry["energy"].items():
            if joules <= 0:
                continue
            if entry["metrics"]["reward"] is None:
                ax.axvline(joules, color=color, linestyle=":", linewidth=1)
                ax.annotate(
                    f"paper: {entry['agent']} on {profile}",
                    (joules, 0.02),
                    xycoords=("data", "axes fraction"),
                    rotation=90,
                    fontsize=6,
                )
            else:
                ax.plot(
                    joules,
                    entry["metrics"]["reward"]["mean"],
                    "o",
                    mfc="none",
                    color=color,
                    label=f"{series_label(entry)} [{profile}]",
                )


GENERIC_PLOTS = (
    Plot(
        "learning-curves",
        "Learning curves (evaluation reward, mean ± std across seeds)",
        _learning_curves,
    ),
    Plot(
        "reward-vs-energy",
        "Reward against energy per inference (SNN vs DNN)",
        _reward_vs_energy,
    ),
    Plot(
        "success-rates",
        "Success rates on navigation and reach",
        _success_rates,
    ),
    Plot(
        "observation-pca",
        "PCA of observations and encoder spikes (PopSAN traces)",
        _observation_pca,
    ),
)
"""The plots of every suite; the env families add theirs after these."""
