"""Helpers every SnnBench environment shares: action validation and clipping.

Every env calls :func:`validate_action` first thing in ``step``. It guarantees the contract of
``../shared/spec/envs.md``: a mis-shaped, non-numeric or non-finite action raises a
``ValueError`` that names the env and the problem *before* any state changes (so the env stays
usable and behaves as if the bad call never happened); a finite out-of-range action is clipped
to the Box and the number of clipped elements is reported (``info["clipped_actions"]``).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

_REAL_KINDS = "fiu"
"""NumPy dtype kinds an action may have: floating point, signed and unsigned integers (never
bool, complex, text, bytes, objects or dates, which NumPy would otherwise convert)."""


def validate_action(env_name: str, action, space: spaces.Box) -> tuple[np.ndarray, int]:
    """Check ``action`` against the Box ``space`` and clip it.

    Args:
        env_name: the env's id or class name, used in error messages.
        action: anything array-like.
        space: the env's action Box.

    Returns:
        ``(clipped, n_clipped)``: the action as an array of ``space.dtype`` clipped to the Box,
        and how many elements had to be clipped.

    Raises:
        ValueError: the action is not an array of real numbers (e.g. text, even numeric text,
            bool, complex or objects), has the wrong shape, or holds NaN/inf.
    """
    try:
        arr = np.asarray(action)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{env_name}: action must be numeric with shape {space.shape}, got {action!r} ({exc})"
        ) from None
    if arr.dtype.kind not in _REAL_KINDS:
        raise ValueError(
            f"{env_name}: action dtype {arr.dtype} is not a real number type (float or int), "
            f"got {action!r}"
        )
    if arr.dtype != space.dtype:  # the common case, the Box's own dtype, needs no cast
        arr = arr.astype(np.float64)
    if arr.shape != space.shape:
        raise ValueError(f"{env_name}: action has shape {arr.shape}, expected {space.shape}")
    # maximum/minimum propagate NaN, so an in-range finite action is the only one that comes
    # out unchanged: the isfinite scan runs only for actions that were clipped or are NaN.
    clipped = np.minimum(np.maximum(arr, space.low), space.high)
    n_clipped = int(np.count_nonzero(clipped != arr))
    if n_clipped and not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr)).tolist()
        raise ValueError(f"{env_name}: action holds non-finite values (NaN or inf) at {bad}")
    return clipped.astype(space.dtype, copy=False), n_clipped


def env_name(env) -> str:
    """The registered id of ``env`` if it was made with ``gym.make``, else its class name."""
    spec = getattr(env, "spec", None)
    return spec.id if spec is not None else type(env).__name__
