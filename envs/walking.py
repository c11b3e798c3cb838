"""What the two hexapods share: forward progress along the heading, the ``walked`` rule, the
MuJoCo address helpers and the blow-up check.

Used by :mod:`.hexapod` (``SnnBench/Hexapod-v0``, the seed paper's robot) and
:mod:`.hexapod_torque` (``SnnBench/HexapodTorque-v0``, the paper's prose version); each env's
module docstring is its spec and says how it uses these.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ._common import check_number

WALKED_MIN_DISTANCE_M = 1.0
"""Forward progress (m) over an episode from which it counts as walking (:func:`walked`).

1 m in the 20 s of an episode is 0.05 m/s. On both hexapods it separates standing still,
random actions and spinning in place (well under 1 m) from a gait (metres), measured and tested
per robot in ``tests/envs/test_hexapod.py`` and ``tests/envs/test_hexapod_torque.py``.
"""
BAD_STATE = slice(mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQACC + 1)
"""MuJoCo's bad position, velocity and acceleration warnings: a physics blow-up."""
_MIN_HEADING = 1e-6

Pose = tuple[float, float, float, float]
"""``(x, y, hx, hy)``: the torso's horizontal position (m) and its x axis's horizontal part."""


def walked(distance_m_total: float, min_distance_m: float = WALKED_MIN_DISTANCE_M) -> bool:
    """Whether an episode walked: its summed ``info["distance_m"]`` is at least ``min_distance_m``.

    Raises:
        ValueError: either argument is not a finite number, or ``min_distance_m <= 0``.
    """
    distance = check_number("distance_m_total", distance_m_total, owner="walked")
    return distance >= check_number(
        "min_distance_m", min_distance_m, 0.0, low_open=True, owner="walked"
    )


def forward_progress(start: Pose, end: Pose) -> float:
    """The torso's horizontal displacement along its heading between two poses (m).

    With ``d`` the horizontal displacement and ``h0``, ``h1`` the unit headings (the horizontal
    projection of the torso's x axis) at ``start`` and ``end``: ``(d . h0 + d . h1) / 2``.
    Positive walking head first, negative walking backwards, about 0 sideways or turning on the
    spot, the same for a gait facing any direction. A heading shorter than 1e-6 (torso x axis
    vertical) contributes 0.
    """
    x0, y0, hx0, hy0 = start
    x1, y1, hx1, hy1 = end
    dx, dy = x1 - x0, y1 - y0
    return 0.5 * (_along(dx, dy, hx0, hy0) + _along(dx, dy, hx1, hy1))


def _along(dx: float, dy: float, hx: float, hy: float) -> float:
    norm = math.hypot(hx, hy)
    return (dx * hx + dy * hy) / norm if norm > _MIN_HEADING else 0.0


def torso_pose(xpos: np.ndarray, xmat: np.ndarray) -> Pose:
    """The :data:`Pose` of a body from its ``data.xpos`` row and flat ``data.xmat`` row."""
    return xpos.item(0), xpos.item(1), xmat.item(0), xmat.item(3)


def span(addresses: list[int], owner: str) -> slice:
    """The slice covering ``addresses``, which the model (named by ``owner``) keeps consecutive.

    Raises:
        ValueError: the addresses are not consecutive and increasing.
    """
    start = int(addresses[0])
    if list(addresses) != list(range(start, start + len(addresses))):
        raise ValueError(f"{owner}: expected consecutive addresses, got {addresses}")
    return slice(start, start + len(addresses))


def sensor_addresses(model: mujoco.MjModel, names: list[str]) -> list[int]:
    """The ``sensordata`` addresses of the sensors ``names``, in that order."""
    addresses = []
    for name in names:
        sensor = model.sensor(name)
        addresses.extend(range(sensor.adr[0], sensor.adr[0] + sensor.dim[0]))
    return addresses


def blew_up(bad_state_warnings: np.ndarray, observation: np.ndarray) -> bool:
    """Whether MuJoCo warned of a bad state (``data.warning.number[BAD_STATE]``, a view) or
    ``observation`` is not finite; clears the warnings so that the next blow-up is reported."""
    # ndarray methods, not NumPy's Python-level functions: this runs every step. The float64
    # sum of float32 values cannot overflow, so it is finite exactly when every value is.
    if bad_state_warnings.any() or not math.isfinite(observation.sum(dtype=np.float64)):
        bad_state_warnings[:] = 0
        return True
    return False
