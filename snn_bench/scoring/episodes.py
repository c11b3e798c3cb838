"""Per-episode sums of an evaluation: the reward terms and the info values an env reports.

:class:`EpisodeTerms` wraps the env an evaluation plays: every step it adds the step's
``info["reward_terms"]`` and ``info["distance_m"]`` (0 for an env without it) to the episode's
sums, and whatever else ``extra`` picks from the info (an env family's own values, e.g. the
hexapod's energy for the paper's cost of transport). With ``options``, the ``i``-th reset gets
``options(i)`` as reset options (e.g. the navigation test world's fixed start-goal pair ``i``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import gymnasium as gym

SumsOf = Callable[[Mapping], Mapping[str, float]]
"""One step's info -> the values to add to the episode's sums."""


def _nothing(_info: Mapping) -> Mapping[str, float]:
    return {}


class EpisodeTerms(gym.Wrapper):
    """Sums per episode (module docstring); :attr:`episodes` holds one dict per reset."""

    def __init__(
        self,
        env: gym.Env,
        extra: SumsOf = _nothing,
        options: Callable[[int], dict] | None = None,
    ) -> None:
        super().__init__(env)
        self.episodes: list[dict[str, float]] = []
        self._extra, self._options = extra, options
        self._resets = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._options is not None:
            options = {**(options or {}), **self._options(self._resets)}
        self._resets += 1
        self.episodes.append({"distance_m": 0.0})
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        sums = self.episodes[-1]
        values = dict(info.get("reward_terms", {}))
        if "distance_m" in info:
            values["distance_m"] = info["distance_m"]
        values.update(self._extra(info))
        for name, value in values.items():
            sums[name] = sums.get(name, 0.0) + float(value)
        return obs, reward, terminated, truncated, info
