"""The env a cell is evaluated on: its ``eval_env`` (else its training env), with the env
family's per-episode sums and, with ``eval_pairs``, the family's fixed start-goal pairs."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from ..families import family_of
from ..scoring.episodes import EpisodeTerms
from .cells import Cell


def eval_target(cell: Cell) -> tuple[str, dict[str, Any]]:
    """``(env id, env kwargs)`` the cell is evaluated on."""
    return cell.eval_env_id or cell.env_id, dict(cell.eval_env_kwargs or cell.env_kwargs)


def eval_env(cell: Cell) -> EpisodeTerms:
    """A fresh evaluation env of ``cell`` (the caller closes it)."""
    env_id, env_kwargs = eval_target(cell)
    family = family_of(env_id)
    options = family.episode_options if cell.eval_pairs else None
    return EpisodeTerms(gym.make(env_id, **env_kwargs), extra=family.summed, options=options)
