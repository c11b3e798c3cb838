"""Helpers every SnnBench environment shares: action validation and kwarg checks.

Every env calls :func:`validate_action` first thing in ``step``. It guarantees the suite's
action contract: a mis-shaped, non-numeric or non-finite action raises a ``ValueError`` that
names the env and the problem *before* any state changes (so the env stays usable and behaves
as if the bad call never happened); a finite out-of-range action is clipped to the Box and the
number of clipped elements is reported (``info["clipped_actions"]``).

The ``check_*`` functions are the one set of constructor-argument checks the envs (and
:mod:`snn_bench.envs.cot`) use: each returns the value in its canonical type or raises a
``ValueError`` ``"<owner>: <name> must be <what>, got <value>"`` (``owner``, e.g. the env's
name, is optional). Booleans are never numbers, and text is never a number, even numeric text.
"""

from __future__ import annotations

import math
from collections.abc import Collection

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
    arr = action_array(env_name, action, space)
    # maximum/minimum propagate NaN, so an in-range finite action is the only one that comes
    # out unchanged: the isfinite scan runs only for actions that were clipped or are NaN.
    clipped = np.minimum(np.maximum(arr, space.low), space.high)
    n_clipped = int(np.count_nonzero(clipped != arr))
    if n_clipped and not np.all(np.isfinite(arr)):
        raise non_finite_action_error(env_name, arr)
    return clipped.astype(space.dtype, copy=False), n_clipped


def action_array(env_name: str, action, space: spaces.Box) -> np.ndarray:
    """The first half of :func:`validate_action`: ``action`` as an array of real numbers of
    the Box's shape (of ``space.dtype`` if it had it, else float64), not yet checked for NaN/inf
    or clipped.

    Raises:
        ValueError: as :func:`validate_action`, but for NaN/inf.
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
    return arr


def non_finite_action_error(env_name: str, action: np.ndarray) -> ValueError:
    """The ``ValueError`` for an ``action`` array that holds NaN or inf, naming where."""
    bad = np.flatnonzero(~np.isfinite(action)).tolist()
    return ValueError(f"{env_name}: action holds non-finite values (NaN or inf) at {bad}")


def env_name(env) -> str:
    """The registered id of ``env`` if it was made with ``gym.make``, else its class name."""
    spec = getattr(env, "spec", None)
    return spec.id if spec is not None else type(env).__name__


def is_int(value) -> bool:
    """Whether ``value`` is a Python or NumPy integer (not a bool)."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def is_number(value) -> bool:
    """Whether ``value`` is a finite real Python or NumPy number (not a bool)."""
    real = isinstance(value, int | float | np.integer | np.floating)
    return real and not isinstance(value, bool | np.bool_) and math.isfinite(value)


def check_number(
    name: str,
    value,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    owner: str = "",
) -> float:
    """``value`` as a float, checked to be a finite number between ``low`` and ``high``.

    ``low``/``high`` are included unless ``low_open``/``high_open``; infinite ones are no bound.

    Raises:
        ValueError: ``"<owner>: <name> must be a finite number <range>, got <value>"``.
    """
    if is_number(value):
        above = value > low if low_open else value >= low
        if above and (value < high if high_open else value <= high):
            return float(value)
    if math.isinf(low) and math.isinf(high):
        bounds = ""
    elif math.isinf(high):
        bounds = f" {'>' if low_open else '>='} {low:g}"
    elif math.isinf(low):
        bounds = f" {'<' if high_open else '<='} {high:g}"
    else:
        bounds = f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    raise ValueError(f"{_prefix(owner)}{name} must be a finite number{bounds}, got {value!r}")


def check_int(name: str, value, low: int = 1, *, owner: str = "") -> int:
    """``value`` as an int, checked to be an integer ``>= low``.

    Raises:
        ValueError: ``"<owner>: <name> must be an integer >= <low>, got <value>"``.
    """
    if is_int(value) and value >= low:
        return int(value)
    raise ValueError(f"{_prefix(owner)}{name} must be an integer >= {low}, got {value!r}")


def check_bool(name: str, value, *, owner: str = "") -> bool:
    """``value`` as a bool, checked to be a Python or NumPy bool (not 0/1 or text)."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise ValueError(f"{_prefix(owner)}{name} must be a bool, got {value!r}")


def check_choice(name: str, value, choices: Collection, *, owner: str = ""):
    """``value``, checked to be one of ``choices`` (e.g. a render mode, with ``None``)."""
    if any(
        value is choice or (type(value) is type(choice) and value == choice) for choice in choices
    ):
        return value
    raise ValueError(f"{_prefix(owner)}{name} must be one of {list(choices)}, got {value!r}")


def _prefix(owner: str) -> str:
    return f"{owner}: " if owner else ""
