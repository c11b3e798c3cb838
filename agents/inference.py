"""The one evaluation entry point: a trained agent as an ``obs -> action`` function.

:func:`policy_fn` turns what :func:`snn_bench.agents.make_model` / ``load_model`` return (an
SB3 model) or a published policy (``load_published_*``) into a function from one observation,
exactly as the env gives it, to one action. An SB3 model sees its observations as in training:
its ``VecNormalize`` (attached by ``make_model``, restored by ``load_model``) is applied with
``normalize_obs``, which reads the running statistics and never updates them. No caller applies
normalisation by hand.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.policies import BasePolicy

from .published import PublishedPolicy

PolicyFn = Callable[[np.ndarray], np.ndarray]
"""One observation -> one action (numpy)."""


def policy_fn(
    model: BaseAlgorithm | PublishedPolicy,
    deterministic: bool = True,
    *,
    network: BasePolicy | None = None,
) -> PolicyFn:
    """``obs -> action`` for a trained SB3 model or a published policy.

    Args:
        model: an SB3 model (its ``VecNormalize``, if any, is applied to each observation,
            read-only) or a :class:`PublishedPolicy` (its ``predict`` applies the agent's own
            input transformation).
        deterministic: SB3's ``deterministic`` (no exploration noise / the distribution's
            mode). Published policies support only ``True``.
        network: for an SB3 model, the policy to run in place of ``model.policy`` with the
            model's normalisation (e.g. its 8-bit copy from
            :func:`snn_bench.scoring.quantize.quantize_weights`); None: ``model.policy``.

    Returns:
        A function of one raw observation returning one action, as ``model.predict`` returns
        it (the policy's action space, before the env's own clipping).

    Raises:
        ValueError: ``model`` is neither kind, ``deterministic`` is not a bool,
            ``deterministic=False`` for a published policy, or ``network`` is not an SB3
            policy or is given with a published policy.
    """
    if not isinstance(deterministic, bool):
        raise ValueError(f"deterministic must be a bool, got {deterministic!r}")
    if network is not None and not (
        isinstance(network, BasePolicy) and isinstance(model, BaseAlgorithm)
    ):
        raise ValueError(
            f"network must be an SB3 policy run with an SB3 model's normalisation, got "
            f"{type(network).__name__} for {type(model).__name__}"
        )
    if isinstance(model, PublishedPolicy):
        if not deterministic:
            raise ValueError(
                f"{type(model).__name__} supports only deterministic=True (no exploration noise)"
            )
        return lambda obs: model.predict(obs, deterministic=True)[0]
    if isinstance(model, BaseAlgorithm):
        normalizer = model.get_vec_normalize_env()
        policy = model.policy if network is None else network

        def act(obs: np.ndarray) -> np.ndarray:
            if normalizer is not None:
                obs = normalizer.normalize_obs(obs)
            return policy.predict(obs, deterministic=deterministic)[0]

        return act
    raise ValueError(
        f"policy_fn takes an SB3 model (make_model/load_model) or a published policy "
        f"(load_published_*), got {type(model).__name__}"
    )
