"""The plug-in interface of an env family (:class:`Family`) and the family of no family."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

PlotMaker = Callable[[Any], tuple[Any, str | None]]
"""A board (:class:`snn_bench.boards.board.Board`) -> (matplotlib figure or None, note)."""


@dataclass(frozen=True)
class Plot:
    """One plot a family adds to each suite's page: its id, title and maker."""

    id: str
    title: str
    maker: PlotMaker


@dataclass(frozen=True)
class Family:
    """What the harness knows of one env family; the methods' defaults add nothing.

    Attributes:
        name: the family's name.
        env_ids: env ids it claims exactly.
        prefixes: env id prefixes it claims.
        reports_success: its envs report ``info["is_success"]`` (drawn in the success plot).
    """

    name: str
    env_ids: tuple[str, ...] = ()
    prefixes: tuple[str, ...] = ()
    reports_success: bool = False

    def summed(self, info: Mapping) -> Mapping[str, float]:
        """Extra values of one step's ``info`` an evaluation sums per episode."""
        return {}

    def episode_options(self, index: int) -> dict:
        """Reset options of episode ``index`` of an evaluation on fixed pairs (``eval_pairs``).

        Raises:
            ValueError: the family's worlds have no fixed pairs.
        """
        raise ValueError(f"{self.name} envs have no fixed start-goal pairs (eval_pairs)")

    def scores(self, episodes: Sequence[Mapping[str, float]], result: dict) -> dict[str, Any]:
        """Extra scores of an evaluation (``episodes``: the per-episode sums; ``result``: the
        scores so far), merged into the cell's scores (replacing keys it repeats)."""
        return {}

    def trace_step(self, env: gym.Env) -> Mapping[str, Mapping[str, float]]:
        """What the analysis trace records of ``env`` per step: ``{group: {series: value}}``."""
        return {}

    def plots(self) -> Sequence[Plot]:
        """The family's plots on each suite's page (drawn, or noted why not)."""
        return ()


GENERIC = Family("generic")
"""The family of an env no family claims."""
