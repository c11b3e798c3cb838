"""A leaderboard file as the page reads it (:class:`Board`), and how its entries are named.

:class:`Board` holds one validated file, orders its rows for display and reads the cells'
trace files it names (once each). The label functions name an entry in tables and plots: its
env (id without the ``SnnBench/`` namespace, kwargs as compact JSON), its agent (with the
overrides), a short series label for legends and a panel title.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from . import board_file

_NAMESPACE = "SnnBench/"


@dataclass(frozen=True)
class Board:
    """One leaderboard file and its validated content."""

    path: Path
    data: dict
    _trace_cache: dict[str, dict | str] = field(default_factory=dict, compare=False, repr=False)

    def trace(self, name: str) -> dict | str:
        """The parsed trace file ``name`` (relative to this file's folder, or absolute), or why
        it cannot be read; each file is read once."""
        if name not in self._trace_cache:
            path = Path(name) if Path(name).is_absolute() else self.path.parent / name
            try:
                parsed = json.loads(path.read_text(encoding="utf-8"))
                self._trace_cache[name] = (
                    parsed if isinstance(parsed, dict) else "not a JSON object"
                )
            except (OSError, ValueError) as error:
                self._trace_cache[name] = str(error)
        return self._trace_cache[name]

    @property
    def anchor(self) -> str:
        """An HTML id prefix from the file name."""
        return re.sub(r"[^A-Za-z0-9_-]", "-", self.path.stem)

    def rows(self, source: str) -> list[dict]:
        """The entries of one source, by env id, env kwargs (numbers by value), agent, budget."""
        return sorted((e for e in self.data["entries"] if e["source"] == source), key=display_order)


def display_order(entry: Mapping) -> tuple:
    kwargs = tuple(
        (k, (0, float(v), "") if isinstance(v, int | float) else (1, 0.0, json.dumps(v)))
        for k, v in sorted(entry["env_kwargs"].items())
    )
    return entry["env_id"], kwargs, agent_label(entry), entry["budget"]


def _compact(kwargs: Mapping) -> str:
    return json.dumps(kwargs, sort_keys=True, separators=(",", ":")) if kwargs else ""


def env_label(entry: Mapping) -> str:
    name = entry["env_id"].removeprefix(_NAMESPACE)
    kwargs = _compact(entry["env_kwargs"])
    return f"{name} {kwargs}" if kwargs else name


def agent_label(entry: Mapping) -> str:
    overrides = _compact(entry["agent_overrides"])
    return f"{entry['agent']} {overrides}" if overrides else entry["agent"]


def _leaves(kwargs: Mapping) -> list[str]:
    items = []
    for key, value in sorted(kwargs.items()):
        if isinstance(value, Mapping):
            items += _leaves(value)
        else:
            items.append(f"{key}={json.dumps(value)}".replace('"', ""))
    return items


def series_label(entry: Mapping) -> str:
    """A short label for plots: agent, its overrides' leaf values, and the budget (published:
    ``paper`` and the steps)."""
    label = " ".join([entry["agent"], *_leaves(entry["agent_overrides"])])
    if entry["source"] == "published":
        steps = entry["steps"]
        return f"paper: {label}" + ("" if steps is None else f" ({steps // 1000}k steps)")
    return f"{label} ({entry['budget']})"


def panel_title(entry: Mapping) -> str:
    return " ".join([entry["env_id"].removeprefix(_NAMESPACE), *_leaves(entry["env_kwargs"])])


def load_boards(paths) -> list[Board]:
    """The validated leaderboard files ``paths`` as boards.

    Raises:
        LeaderboardError: a file is missing, not JSON or schema-invalid.
    """
    return [Board(Path(p), board_file.load(p)) for p in paths]
