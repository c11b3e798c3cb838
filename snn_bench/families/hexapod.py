"""The hexapod family: ``SnnBench/Hexapod-v0`` (the authors' robot) and ``HexapodTorque-v0``.

Scores (Naya et al. 2021), per evaluation episode: the reward without the survival term (their
Table 1 reports it) and whether it walked (``snn_bench.envs.hexapod.walked`` on the summed
forward progress); the physical cost of transport then only over the episodes that walked (a
crawl of millimetres has a positive distance and an enormous, meaningless CoT), and, where the
env reports its energy (``SnnBench/Hexapod-v0``), the paper's own CoT formula ``paper_cot``
(``snn_bench.envs.cot.paper_cost_of_transport``) over the same episodes. The trace records the
torso height and vertical velocity per step (the centre-of-mass phase portraits of Figs. 5-7).
Plots: CoT and reward without survival against alpha beside the paper's Tables 2 and 1, and
the phase portraits.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from ..envs.cot import paper_cost_of_transport
from ..envs.walking import WALKED_MIN_DISTANCE_M, walked
from ..scoring.metrics import cot_summary
from .base import Family, Plot

if TYPE_CHECKING:
    from ..boards.board import Board

AUTHORS_ROBOT = "SnnBench/Hexapod-v0"
"""The paper's robot: the env its published rows and the alpha plots are of."""
PHASE_ALPHA = 0.6
"""The alpha of the paper's phase portraits (Naya et al. 2021, Figs. 5-7): drawn first."""
HEIGHT = ("com", "height_m")
VELOCITY = ("com", "vertical_velocity_m_s")


class Hexapod(Family):
    """The hexapod rules (module docstring)."""

    def summed(self, info: Mapping) -> Mapping[str, float]:
        """The paper's CoT terms: its energy and ``|x velocity|`` (the denominator)."""
        sums = {}
        if "paper_cot_energy" in info:
            sums["paper_cot_energy"] = float(info["paper_cot_energy"])
        if "x_velocity" in info:
            sums["abs_x_velocity"] = abs(float(info["x_velocity"]))
        return sums

    def scores(self, episodes: Sequence[Mapping[str, float]], result: dict) -> dict[str, Any]:
        """Reward without survival, walked, and CoT (and the paper's) over the walked."""
        rewards = result["reward"]["returns"]
        without = [r - t.get("survive", 0.0) for r, t in zip(rewards, episodes, strict=True)]
        flags = [walked(t["distance_m"]) for t in episodes]
        scores: dict[str, Any] = {}
        if all("paper_cot_energy" in t for t in episodes):
            scores["paper_cot"] = cot_summary(
                [
                    paper_cost_of_transport([t["paper_cot_energy"]], [t["abs_x_velocity"]])
                    if flag
                    else None
                    for t, flag in zip(episodes, flags, strict=True)
                ]
            )
        scores["reward_without_survival"] = {
            "mean": float(np.mean(without)),
            "std": float(np.std(without)),
            "per_episode": without,
        }
        scores["walked"] = {
            "rate": float(np.mean(flags)),
            "per_episode": flags,
            "distance_m": [t["distance_m"] for t in episodes],
            "min_distance_m": WALKED_MIN_DISTANCE_M,
        }
        cots = result["cot"]["per_episode"]
        scores["cot"] = cot_summary([c if w else None for c, w in zip(cots, flags, strict=True)])
        return scores

    def trace_step(self, env: gym.Env) -> Mapping[str, Mapping[str, float]]:
        """The torso's height and vertical velocity."""
        physics = env.unwrapped.physics
        return {
            HEIGHT[0]: {
                HEIGHT[1]: float(physics.torso_position()[2]),
                VELOCITY[1]: float(physics.data.qvel[2]),
            }
        }

    def plots(self) -> Sequence[Plot]:
        """CoT and reward without survival against alpha; the phase portraits."""
        return (
            Plot(
                "cot-vs-alpha",
                "Cost of transport against alpha (hexapod), beside the paper's Table 2",
                _cot_vs_alpha,
            ),
            Plot(
                "reward-without-survival-vs-alpha",
                "Reward without survival against alpha (hexapod), beside the paper's Table 1",
                _rws_vs_alpha,
            ),
            Plot(
                "com-phase-portraits",
                "Centre-of-mass phase portraits (hexapod traces)",
                _phase_portraits,
            ),
        )


FAMILY = Hexapod("hexapod", env_ids=(AUTHORS_ROBOT, "SnnBench/HexapodTorque-v0"))


def _hexapod_rows(board: Board, source: str) -> list[dict]:
    return [
        e
        for e in board.rows(source)
        if e["env_id"] == AUTHORS_ROBOT and isinstance(e["env_kwargs"].get("alpha"), int | float)
    ]


def _alpha_plot(board: Board, metric: str, ylabel: str, table: str) -> tuple[Any, str | None]:
    from matplotlib.figure import Figure

    from ..boards.board import series_label
    from ..boards.drawing import group

    measured, published = _hexapod_rows(board, "measured"), _hexapod_rows(board, "published")
    if not measured and not published:
        return None, f"Not drawn: no {AUTHORS_ROBOT} entry with an alpha."
    agents = sorted({e["agent"] for e in measured + published})
    colors = {agent: f"C{i % 10}" for i, agent in enumerate(agents)}
    longest = max((e["steps"] or 0 for e in published), default=0)
    figure = Figure(figsize=(11, 4), layout="constrained")
    left, right = figure.subplots(1, 2, sharey=True)
    for ax, rows, title in (
        (left, measured, "measured"),
        (right, published, f"paper ({table})"),
    ):
        ax.set(title=title, xlabel="alpha", ylabel=ylabel)
        if not rows:
            ax.text(0.5, 0.5, f"no {title} rows", ha="center", transform=ax.transAxes)
            continue
        for label, series in sorted(group(rows, series_label).items()):
            series.sort(key=lambda e: e["env_kwargs"]["alpha"])
            alphas = [e["env_kwargs"]["alpha"] for e in series]
            values = [e["metrics"].get(metric) for e in series]
            first = series[0]
            style = "-o" if first["spiking"] else "--s"
            color = colors[first["agent"]]
            shorter = first["source"] == "published" and (first["steps"] or 0) < longest
            mean = [np.nan if v is None else v["mean"] for v in values]
            std = [0.0 if v is None or v["std"] is None else v["std"] for v in values]
            ax.errorbar(
                alphas,
                mean,
                yerr=std,
                fmt=style,
                label=label,
                markersize=4,
                color=color,
                alpha=0.45 if shorter else 1.0,
            )
            missing = [a for a, v in zip(alphas, values, strict=True) if v is None]
            ax.plot(missing, [0.0] * len(missing), "x", color=color, markersize=8)
        ax.legend(fontsize="xx-small", ncol=2)
    figure.suptitle(
        "one colour per agent; solid: SNN, dashed: DNN; faint: the paper's shorter training; "
        "x at zero: no value (did not walk)",
        fontsize="small",
    )
    return figure, None if measured else "No measured hexapod rows yet: the paper's side only."


def _cot_vs_alpha(board: Board) -> tuple[Any, str | None]:
    return _alpha_plot(board, "paper_cot", "cost of transport (the paper's formula)", "Table 2")


def _rws_vs_alpha(board: Board) -> tuple[Any, str | None]:
    return _alpha_plot(board, "reward_without_survival", "reward without survival", "Table 1")


def _phase_portraits(board: Board) -> tuple[Any, str | None]:
    from ..boards.board import display_order, panel_title, series_label
    from ..boards.drawing import DNN_COLOR, SNN_COLOR, more_note, panels, thin, trace_note, traces

    found, count, problems = traces(
        board,
        (HEIGHT, VELOCITY),
        order=lambda e: (e["env_kwargs"].get("alpha") != PHASE_ALPHA, display_order(e)),
    )
    if not found:
        reason = "Not drawn: no entry has a trace with com.height_m and com.vertical_velocity_m_s."
        return None, " ".join(filter(None, (reason, trace_note(problems))))
    drawable = []
    for entry, trace in found:
        height, velocity = trace[HEIGHT], trace[VELOCITY]
        if height.ndim == 1 and height.shape == velocity.shape and len(height) >= 2:
            drawable.append((entry, trace))
        else:
            problems.append(
                f"{entry['key']}: com.height_m and com.vertical_velocity_m_s must be "
                "equal-length lists of at least 2 numbers"
            )
    found = drawable
    if not found:
        return None, trace_note(problems)
    shown = found
    figure, axes = panels(len(shown), width=3.6, height=3.2)
    for ax, (entry, trace) in zip(axes, shown, strict=True):
        height, velocity = thin(trace[HEIGHT]), thin(trace[VELOCITY])
        color = SNN_COLOR if entry["spiking"] else DNN_COLOR
        ax.plot(height, velocity, linewidth=0.6, color=color)
        ax.set(
            title=f"{series_label(entry)}\n{panel_title(entry)}",
            xlabel="torso height z (m)",
            ylabel="dz/dt (m/s)",
        )
        ax.title.set_fontsize("x-small")
    return figure, " ".join(filter(None, (more_note(count), trace_note(problems)))) or None
