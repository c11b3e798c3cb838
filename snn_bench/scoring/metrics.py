"""Task metrics of an evaluation: reward, success, distance to goal, cost of transport, and
their aggregation across seeds.

Small pieces with one job each: :class:`EpisodeRecorder` turns one episode's steps into an
:class:`Episode`; the functions below summarise a list of episodes (or of per-seed values)
into plain dicts keyed by the fixed metric names (the constants), ready for JSON. A metric the
env does not define (no ``is_success``, no ``distance_to_goal``, no ``power_w``) is ``None``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from ..envs.cot import cost_of_transport

REWARD = "reward"
EPISODE_LENGTH = "episode_length"
SUCCESS_RATE = "success_rate"
DISTANCE_TO_GOAL = "distance_to_goal"
COT = "cot"
METRIC_NAMES = (REWARD, EPISODE_LENGTH, SUCCESS_RATE, DISTANCE_TO_GOAL, COT)
"""The keys of :func:`episode_metrics`, in order."""


@dataclass(frozen=True)
class Episode:
    """What one evaluation episode scored."""

    episode_return: float
    length: int
    success: bool | None
    """``info["is_success"]`` of the last step; None when the env does not report it."""
    final_distance: float | None
    """``info["distance_to_goal"]`` of the last step; None when the env does not report it."""
    cot: float | None
    """Cost of transport; None when the robot did not walk or the env reports no power."""
    reports_power: bool
    """Whether every step reported ``power_w``, ``distance_m`` and ``total_mass_kg``."""


@dataclass
class EpisodeRecorder:
    """Accumulates one episode step by step; :meth:`finish` gives its :class:`Episode`.

    Args:
        dt_s: the env's control step (``env.unwrapped.dt``), needed for the cost of transport;
            None when the env has none (then no CoT).
    """

    dt_s: float | None = None
    _return: float = 0.0
    _length: int = 0
    _last_info: Mapping = field(default_factory=dict)
    _power: list[float] = field(default_factory=list)
    _distance: list[float] = field(default_factory=list)
    _mass: float | None = None
    _reports_power: bool = True

    def record(self, reward: float, info: Mapping) -> None:
        """Add one step's reward and info."""
        self._return += float(reward)
        self._length += 1
        self._last_info = info
        if self._reports_power and all(
            k in info for k in ("power_w", "distance_m", "total_mass_kg")
        ):
            self._power.append(float(info["power_w"]))
            self._distance.append(float(info["distance_m"]))
            self._mass = float(info["total_mass_kg"])
        else:
            self._reports_power = False

    def finish(self) -> Episode:
        """The finished episode's scores."""
        info = self._last_info
        success = bool(info["is_success"]) if "is_success" in info else None
        distance = float(info["distance_to_goal"]) if "distance_to_goal" in info else None
        reports_power = self._reports_power and self._length > 0 and self.dt_s is not None
        cot = None
        if reports_power:
            cot = cost_of_transport(self._power, self._distance, self._mass, self.dt_s)
        return Episode(
            episode_return=self._return,
            length=self._length,
            success=success,
            final_distance=distance,
            cot=cot,
            reports_power=reports_power,
        )


def reward_stats(returns: Sequence[float]) -> dict:
    """``{"mean", "std", "returns"}`` of episode returns (std with ddof=0, as SB3's
    ``evaluate_policy``).

    Raises:
        ValueError: no returns.
    """
    values = _values("returns", returns)
    return {"mean": float(values.mean()), "std": float(values.std()), "returns": values.tolist()}


def success_rate(episodes: Sequence[Episode]) -> float | None:
    """Fraction of episodes whose last step reported ``is_success``; None if none reports it."""
    flags = [e.success for e in episodes if e.success is not None]
    return float(np.mean(flags)) if flags else None


def mean_final_distance(episodes: Sequence[Episode]) -> float | None:
    """Mean of the last step's ``distance_to_goal``; None if the env does not report it."""
    distances = [e.final_distance for e in episodes if e.final_distance is not None]
    return float(np.mean(distances)) if distances else None


def cot_summary(cots: Sequence[float | None]) -> dict:
    """``{"mean", "std", "walked", "not_walked", "per_episode"}`` over per-episode CoTs.

    ``None`` entries are episodes that did not walk (``cost_of_transport`` gave None); mean and
    std (ddof=0) are over the others, None when no episode walked.
    """
    walked = np.asarray([c for c in cots if c is not None], dtype=np.float64)
    return {
        "mean": float(walked.mean()) if walked.size else None,
        "std": float(walked.std()) if walked.size else None,
        "walked": int(walked.size),
        "not_walked": len(cots) - int(walked.size),
        "per_episode": list(cots),
    }


def episode_metrics(episodes: Sequence[Episode]) -> dict:
    """Every task metric of an evaluation, keyed by :data:`METRIC_NAMES`.

    ``cot`` is None unless the env reports power (``power_w``/``distance_m``/``total_mass_kg``).

    Raises:
        ValueError: no episodes.
    """
    if not episodes:
        raise ValueError("episode_metrics needs at least one episode")
    lengths = np.asarray([e.length for e in episodes])
    return {
        REWARD: reward_stats([e.episode_return for e in episodes]),
        EPISODE_LENGTH: {"mean": float(lengths.mean()), "lengths": lengths.tolist()},
        SUCCESS_RATE: success_rate(episodes),
        DISTANCE_TO_GOAL: mean_final_distance(episodes),
        COT: cot_summary([e.cot for e in episodes])
        if all(e.reports_power for e in episodes)
        else None,
    }


def interquartile_mean(values: Sequence[float]) -> float:
    """Mean of the middle 50% (``scipy.stats.trim_mean(values, 0.25)``; Agarwal et al., "Deep
    Reinforcement Learning at the Edge of the Statistical Precipice", NeurIPS 2021)."""
    return float(stats.trim_mean(_values("values", values), 0.25))


def aggregate_seeds(
    values: Sequence[float],
    confidence_level: float = 0.95,
    n_resamples: int = 9999,
    seed: int = 0,
) -> dict:
    """Aggregate one metric across seeds: ``{"n", "mean", "std", "iqm", "iqm_ci"}``.

    ``std`` is the sample standard deviation (ddof=1; None for one seed). ``iqm_ci`` is the
    ``confidence_level`` percentile bootstrap interval of the interquartile mean from
    ``scipy.stats.bootstrap`` (``n_resamples``, resampling seeded by ``seed``), as ``[low,
    high]``; None for a single seed. The percentile method is used because BCa is undefined on
    the few, often tied, values a seed sweep gives.

    Raises:
        ValueError: no values, or a non-finite one.
    """
    data = _values("values", values)
    result = {
        "n": int(data.size),
        "mean": float(data.mean()),
        "std": float(data.std(ddof=1)) if data.size > 1 else None,
        "iqm": interquartile_mean(data),
        "iqm_ci": None,
    }
    if data.size > 1:
        interval = stats.bootstrap(
            (data,),
            lambda x, axis: stats.trim_mean(x, 0.25, axis=axis),
            vectorized=True,
            n_resamples=n_resamples,
            confidence_level=confidence_level,
            method="percentile",
            rng=np.random.default_rng(seed),
        ).confidence_interval
        result["iqm_ci"] = [float(interval.low), float(interval.high)]
    return result


def _values(name: str, values: Sequence[float]) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64).ravel()
    if array.size == 0:
        raise ValueError(f"{name}: need at least one value")
    if not all(math.isfinite(v) for v in array):
        raise ValueError(f"{name}: every value must be finite, got {array.tolist()}")
    return array
