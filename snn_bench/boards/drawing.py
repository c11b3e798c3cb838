"""The drawing kit of the page's plots: inline SVG, panel grids, grouping, trace fields.

Every plot is a bare :class:`matplotlib.figure.Figure` (no pyplot, no GUI backend) turned into
inline SVG by :func:`svg` (text kept as text, ids made unique per plot). Spiking agents are
drawn orange, DNN agents blue; published rows hollow, hatched or dashed. Plot makers (here in
:mod:`snn_bench.boards.plots`, and the env families' own) take a :class:`~.board.Board` and
return ``(figure or None, note)``: a figure not drawn says why in its note.
"""

from __future__ import annotations

import io
import math
import re
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..scoring.energy import DNN_PROFILE, SNN_PROFILE
from .board import Board, display_order

MAX_PANELS = 12

MAX_POINTS = 1000
"""Trace series longer than this are subsampled evenly for drawing."""

SNN_COLOR = "tab:orange"

DNN_COLOR = "tab:blue"


def energy_point(entry: Mapping) -> tuple[str, float] | None:
    """The entry's energy per inference to plot: on ``loihi`` for a spiking agent, on ``cpu``
    for a DNN, else on its first profile by name; None without a positive energy."""
    energy = {name: joules for name, joules in entry["energy"].items() if joules > 0}
    preferred = SNN_PROFILE if entry["spiking"] else DNN_PROFILE
    if preferred in energy:
        return preferred, float(energy[preferred])
    if energy:
        name = sorted(energy)[0]
        return name, float(energy[name])
    return None


def svg(figure: Figure, salt: str) -> str:
    """``figure`` as inline SVG whose ids are prefixed with ``salt``. Text stays ``<text>`` (the
    browser's sans-serif), not glyph outlines: the page is almost half the size, and searchable."""
    buffer = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": salt, "svg.fonttype": "none"}):
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    text = buffer.getvalue()
    text = re.sub(r"<metadata>.*?</metadata>", "", text[text.index("<svg") :], flags=re.S)
    # One page holds several SVGs: prefix every id and internal reference with the plot's id;
    # a repeated id (matplotlib names identical raster images alike) gets a number too.
    seen: dict[str, int] = defaultdict(int)

    def unique(match: re.Match) -> str:
        seen[match[1]] += 1
        suffix = "" if seen[match[1]] == 1 else f"-{seen[match[1]]}"
        return f'id="{salt}-{match[1]}{suffix}"'

    text = re.sub(r'\bid="([^"]+)"', unique, text)
    return re.sub(r'(href="|url\()#([^")]+)', lambda m: f"{m[1]}#{salt}-{m[2]}", text)


def panels(
    count: int, width: float = 4.5, height: float = 3.4, max_cols: int = 3
) -> tuple[Figure, list[Axes]]:
    cols = min(count, max_cols)
    rows = math.ceil(count / cols)
    figure = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = figure.subplots(rows, cols, squeeze=False).ravel().tolist()
    for extra in axes[count:]:
        extra.set_visible(False)
    return figure, axes[:count]


def group(entries: Iterable[dict], key: Callable[[dict], Any]) -> dict[Any, list[dict]]:
    groups: dict[Any, list[dict]] = defaultdict(list)
    for entry in entries:
        groups[key(entry)].append(entry)
    return dict(groups)


def more_note(count: int) -> str | None:
    return (
        f"Only the first {MAX_PANELS} of {count} panels are drawn." if count > MAX_PANELS else None
    )


def traces(
    board: Board,
    needed: Sequence[tuple[str, ...]],
    optional: Sequence[tuple[str, ...]] = (),
    limit: int = MAX_PANELS,
    order: Callable[[dict], Any] = lambda e: (e["source"], display_order(e)),
) -> tuple[list[tuple[dict, dict[tuple[str, ...], np.ndarray]]], int, list[str]]:
    """In ``order``, the first ``limit`` entries whose trace has every field of ``needed``
    (paths into the trace's JSON, and what it has of ``optional``) as float arrays with one
    row per step; how many entries have such a trace; and notes on the traces that are named
    but missing, unreadable or malformed."""
    found, count, problems = [], 0, []
    for entry in sorted(board.data["entries"], key=order):
        name = entry.get("trace")
        if not name:
            continue
        trace = board.trace(name)
        if isinstance(trace, str):
            problems.append(f"{entry['key']}: trace {name} unreadable ({trace})")
            continue
        if not all(dig(trace, path) is not None for path in needed):
            continue
        count += 1
        if len(found) == limit:
            continue
        try:
            fields = {
                path: np.asarray(dig(trace, path), dtype=float)
                for path in (*needed, *optional)
                if dig(trace, path) is not None
            }
        except (ValueError, TypeError) as error:
            problems.append(f"{entry['key']}: trace {name} malformed ({error})")
            count -= 1
            continue
        found.append((entry, fields))
    return found, count, problems


def dig(data: Any, path: Sequence[str]) -> Any:
    """``data[path[0]][path[1]]...``, or None where a level is missing."""
    for key in path:
        if not isinstance(data, Mapping) or key not in data:
            return None
        data = data[key]
    return data


def trace_note(problems: Sequence[str]) -> str | None:
    return "Skipped: " + "; ".join(problems) if problems else None


def thin(array: np.ndarray) -> np.ndarray:
    if len(array) <= MAX_POINTS:
        return array
    return array[np.linspace(0, len(array) - 1, MAX_POINTS).astype(int)]
