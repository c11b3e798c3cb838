"""A cell, the unit the harness trains in one process, and its leaderboard key.

A :class:`Cell` is plain data (env, env kwargs, agent, overrides, seed, budget and what the
budget says about steps and evaluation), so that it can be sent to a worker process or a Ray
task and written into its folder. :func:`cell_key` names the group of cells that differ only in
the seed: the key of a leaderboard row.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class Cell:
    """One training run: an env (with kwargs), an agent (with overrides), a seed, a budget.

    Everything :func:`snn_bench.harness.cell_runner.run_cell` needs, as plain data (JSON round
    trip with :meth:`to_dict` / :meth:`from_dict`), so that a cell can be sent to a worker
    process or a Ray task and written into its folder.
    """

    suite: str
    env_id: str
    env_kwargs: Mapping[str, Any]
    agent: str
    label: str
    agent_overrides: Mapping[str, Any]
    seed: int
    budget: str
    steps: int
    eval_episodes: int
    eval_interval: int
    eval_curve_episodes: int
    checkpoint_every: int
    max_episodes: int | None = None
    eval_env_id: str | None = None
    eval_env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    eval_pairs: bool = False

    @property
    def key(self) -> str:
        """The leaderboard key of the cell's group: everything but the seed
        (:func:`cell_key`)."""
        return cell_key(self.env_id, self.env_kwargs, self.agent, self.agent_overrides, self.budget)

    @property
    def name(self) -> str:
        """``<env>-<kwargs>-<label>-s<seed>`` (``Hexapod-v0-alpha0.8-popsan-sac-s0``): what
        ``--only`` matches, and the run folder's name after its index."""
        env = self.env_id.split("/")[-1]
        kwargs = "".join(f"-{k}{v}" for k, v in sorted(self.env_kwargs.items()))
        text = f"{env}{kwargs}-{self.label}-s{self.seed}"
        return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)

    def folder_name(self, index: int) -> str:
        """``<index>-<name>``, readable and unique within a run."""
        return f"{index:03d}-{self.name}"

    def to_dict(self) -> dict[str, Any]:
        """The cell as JSON-ready data."""
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Cell:
        """The cell :meth:`to_dict` wrote."""
        return cls(**data)


def cell_key(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    agent: str,
    agent_overrides: Mapping[str, Any],
    budget: str,
) -> str:
    """The key of one cell: ``"<env_id>[ <kwargs>] | <agent>[ <overrides>] | <budget>"``.

    Kwargs and overrides are written as compact JSON with sorted keys, left out when empty;
    a float with an integral value is written as an integer (``alpha=1.0`` and ``alpha=1`` are
    one cell). Example: ``'SnnBench/Hexapod-v0 {"alpha":0.8} | popsan-sac | short'``.

    Raises:
        ValueError: a name is empty or contains ``|`` or whitespace; kwargs are not a mapping
            with string keys of JSON values (str, finite number, bool, None, list, mapping).
    """
    parts = []
    for label, name, kwargs_label, kwargs in (
        ("env_id", env_id, "env_kwargs", env_kwargs),
        ("agent", agent, "agent_overrides", agent_overrides),
        ("budget", budget, "", None),
    ):
        if not isinstance(name, str) or not name or "|" in name or name != "".join(name.split()):
            raise ValueError(
                f"cell_key: {label} must be a non-empty name without '|' or spaces, got {name!r}"
            )
        if kwargs is None:
            parts.append(name)
            continue
        if not isinstance(kwargs, Mapping):
            raise ValueError(f"cell_key: {kwargs_label} must be a mapping, got {kwargs!r}")
        canonical = _canonical(kwargs, kwargs_label)
        text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
        parts.append(f"{name} {text}" if canonical else name)
    return " | ".join(parts)


def _canonical(value: Any, where: str) -> Any:
    if isinstance(value, Mapping):
        if not all(isinstance(k, str) for k in value):
            raise ValueError(f"cell_key: {where}: keys must be strings, got {list(value)!r}")
        return {k: _canonical(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v, where) for v in value]
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"cell_key: {where} must be finite, got {value!r}")
        return int(number) if number.is_integer() else number
    raise ValueError(
        f"cell_key: {where} must be a JSON value, got {type(value).__name__} {value!r}"
    )
