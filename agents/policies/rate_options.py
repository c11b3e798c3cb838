"""The options of the rate-coded SNN policies (``RateSnnTD3Policy``, ``RateSnnA2CPolicy``).

Flat policy kwargs: ``encoder`` (``"poisson"`` or ``"linif"``), ``size`` (``"small"``: one
hidden layer of 128, ``"large"``: two; :data:`..rate_snn.SIZES`), ``timesteps`` (4, 8 or 16),
``obs_bounds`` (below) and ``spike_seed`` (None: the Poisson encoders draw from torch's global
generator; an int: each draws from its own generator seeded with it,
:class:`..rate_coding.BernoulliEncoder`). ``size`` sets ``net_arch``; a ``net_arch`` passed as
well must agree (SB3 passes it back on ``load``).

Poisson input bounds: the observation space's ``low``/``high`` (they must be finite), or
``obs_bounds=(low, high)`` for every observation dim, e.g. ``(-3, 3)`` behind SB3's
``VecNormalize(clip_obs=3)``; a critic's action inputs use the action space's ``[-1, 1]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.type_aliases import Schedule

from ..rate_snn import SIZES, check_variant


def _bounds(
    space: spaces.Space, obs_bounds: Sequence[float] | None, who: str
) -> tuple[np.ndarray, np.ndarray]:
    """Flattened Poisson bounds of the observation: the space's, or ``obs_bounds`` for all."""
    if not isinstance(space, spaces.Box):
        raise ValueError(f"{who}: the rate SNNs need a Box observation space, got {space}")
    if obs_bounds is not None:
        low, high = (float(v) for v in obs_bounds)
        return np.full(space.shape, low).ravel(), np.full(space.shape, high).ravel()
    low, high = space.low.astype(np.float64).ravel(), space.high.astype(np.float64).ravel()
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise ValueError(
            f"{who}: the poisson encoder needs finite observation bounds; this space has "
            f"low={space.low}, high={space.high}: pass obs_bounds=(low, high), e.g. (-3, 3) "
            "behind VecNormalize(clip_obs=3)"
        )
    return low, high


class RateSnnOptions:
    """Policy mixin: the rate-SNN policy kwargs (module docstring), validated and saved with
    the policy, and the :class:`..rate_snn.RateSNN` kwargs of each network. ``net_arch`` is
    :meth:`arch_of` the ``size``."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        *,
        encoder: str = "poisson",
        size: str = "small",
        timesteps: int = 8,
        obs_bounds: Sequence[float] | None = None,
        spike_seed: int | None = None,
        **kwargs: Any,
    ):
        who = type(self).__name__
        check_variant(encoder, size, timesteps, who)
        arch = self.arch_of(list(SIZES[size]))
        if net_arch is not None and net_arch != arch:
            raise ValueError(
                f"{who}: net_arch {net_arch!r} disagrees with size={size!r} ({arch!r}); "
                "set the size only"
            )
        if obs_bounds is not None:
            obs_bounds = tuple(float(v) for v in obs_bounds)
            if (
                len(obs_bounds) != 2
                or not np.isfinite(obs_bounds).all()
                or not (obs_bounds[1] > obs_bounds[0])
            ):
                raise ValueError(f"{who}: obs_bounds must be finite (low, high), got {obs_bounds}")
        self.encoder, self.size, self.timesteps = encoder, size, timesteps
        self.obs_bounds, self.spike_seed = obs_bounds, spike_seed
        super().__init__(observation_space, action_space, lr_schedule, arch, **kwargs)

    @staticmethod
    def arch_of(hidden: list[int]) -> list[int] | dict[str, list[int]]:
        """The policy's ``net_arch`` for the hidden widths of a size."""
        return hidden

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            encoder=self.encoder,
            size=self.size,
            timesteps=self.timesteps,
            obs_bounds=self.obs_bounds,
            spike_seed=self.spike_seed,
        )
        return data

    def _net_kwargs(
        self, extra_low: Sequence[float] = (), extra_high: Sequence[float] = ()
    ) -> dict[str, Any]:
        """RateSNN kwargs for the observation (plus inputs bounded by ``extra_*``)."""
        kwargs: dict[str, Any] = dict(
            hidden=SIZES[self.size],
            timesteps=self.timesteps,
            encoder=self.encoder,
            seed=self.spike_seed,
        )
        if self.encoder == "poisson":
            low, high = _bounds(self.observation_space, self.obs_bounds, type(self).__name__)
            kwargs.update(low=[*low, *extra_low], high=[*high, *extra_high])
        return kwargs
