"""Compiled (numba) per-step reads of the walking robots (``walking.py``, ``hexapod.py``).

A hexapod step after the physics needs a dozen small reads of ``MjData`` (the observation's
parts, the blow-up check, the torso pose, power, the paper's CoT energy, the energy penalty's
``sum ctrl^2``). As NumPy calls each costs a microsecond or more on the cold cache the physics
leaves, about a quarter of the step; here they are two compiled loops, one before the physics
(:func:`set_ctrl`) and one after (:func:`read_step`). They compute what the NumPy
expressions in their docstrings compute (numba compiles without fast-math): the observation
gather and the action clip bit for bit, the sums (summed in order, where NumPy's ``dot`` may
not) to float64 rounding. ``tests/envs/test_walking_kernels.py`` checks each against its
expression, ``tests/envs/test_hexapod.py`` the whole step against the authors' reading and a
recorded rollout.

The observation is gathered by a *plan*: an ``int64`` array of rows ``(source, start, length,
arcsinh)``, each copying ``length`` values from ``start`` of one of the sources ``QPOS``,
``QVEL``, ``ACT``, ``SENSORDATA``, ``XMAT`` (the torso's row of ``data.xmat``), through
``arcsinh`` where that column is 1, into the next ``length`` entries of the observation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

QPOS, QVEL, ACT, SENSORDATA, XMAT = range(5)
"""Sources of a plan row."""
DISTANCE, UPRIGHT, POWER, PAPER_ENERGY, CTRL_SQUARED = range(5)
"""Entries of :func:`read_step`'s ``out``."""
N_OUT = 5
POSE_SIZE = 4
"""A pose ``(x, y, hx, hy)``: torso position and its x axis's horizontal part (``walking.Pose``)."""
MIN_HEADING = 1e-6
"""A heading shorter than this (torso x axis vertical) contributes 0 to forward progress."""


@njit(cache=True)
def _along(dx: float, dy: float, hx: float, hy: float) -> float:
    norm = math.hypot(hx, hy)
    return (dx * hx + dy * hy) / norm if norm > MIN_HEADING else 0.0


@njit(cache=True)
def progress(x0, y0, hx0, hy0, x1, y1, hx1, hy1) -> float:
    """``(d . h0 + d . h1) / 2``: the horizontal displacement ``d`` from ``(x0, y0)`` to
    ``(x1, y1)`` along the unit headings ``h0``, ``h1`` (``walking.forward_progress``)."""
    dx, dy = x1 - x0, y1 - y0
    return 0.5 * (_along(dx, dy, hx0, hy0) + _along(dx, dy, hx1, hy1))


@njit(cache=True)
def set_ctrl(action, low, high, mid, half, ctrl, xpos, xmat, start) -> int:
    """Clip ``action`` to ``[low, high]`` (in its dtype), write ``ctrl = mid + half * clipped``
    (float64) and the torso's pose before the step into ``start``; return how many elements
    were clipped, or -1 (writing nothing) if ``action`` holds a NaN or an infinity."""
    for i in range(action.size):
        if not math.isfinite(action[i]):
            return -1
    n_clipped = 0
    for i in range(action.size):
        clipped = min(max(action[i], low[i]), high[i])
        n_clipped += clipped != action[i]
        ctrl[i] = mid[i] + half[i] * np.float64(clipped)
    start[0], start[1], start[2], start[3] = xpos[0], xpos[1], xmat[0], xmat[3]
    return n_clipped


@njit(cache=True)
def squared_sum(x) -> float:
    """``sum x^2``, summed in order."""
    total = 0.0
    for i in range(x.size):
        total += x[i] * x[i]
    return total


@njit(cache=True)
def _source(source, qpos, qvel, act, sensordata, xmat):
    if source == QPOS:
        return qpos
    if source == QVEL:
        return qvel
    if source == ACT:
        return act
    if source == SENSORDATA:
        return sensordata
    return xmat


@njit(cache=True)
def fill_observation(plan, qpos, qvel, act, sensordata, xmat, obs) -> bool:
    """Gather the observation by ``plan`` into ``obs`` (float32); return whether every value is
    finite (as float32)."""
    k = 0
    for row in range(plan.shape[0]):
        values = _source(plan[row, 0], qpos, qvel, act, sensordata, xmat)
        start, length = plan[row, 1], plan[row, 2]
        if plan[row, 3]:
            for j in range(length):
                obs[k + j] = np.float32(np.arcsinh(values[start + j]))
        else:
            for j in range(length):
                obs[k + j] = np.float32(values[start + j])
        k += length
    total = 0.0
    for j in range(k):
        total += obs[j]
    return math.isfinite(total)


@njit(cache=True)
def read_step(
    plan,
    qpos,
    qvel,
    act,
    sensordata,
    xpos,
    xmat,
    actuator_force,
    actuator_velocity,
    ctrl,
    warnings,
    torques,
    dofs,
    start,
    obs,
    out,
) -> bool:
    """The reads after a step's physics; return whether it blew up.

    Fills ``obs`` (:func:`fill_observation`) and, unless the physics blew up (a nonzero entry
    of ``warnings``, MuJoCo's bad-state counters, which are then cleared, or a non-finite
    observation value), ``out``: ``DISTANCE`` the forward progress from the pose ``start``
    (:func:`progress`), ``UPRIGHT`` ``xmat[8]``, ``POWER`` ``sum |actuator_force| *
    |actuator_velocity|``, ``PAPER_ENERGY`` ``sum |sensordata[torques]| * |qvel[dofs]|``
    (unscaled), ``CTRL_SQUARED`` ``sum ctrl^2``.
    """
    finite = fill_observation(plan, qpos, qvel, act, sensordata, xmat, obs)
    warned = False
    for i in range(warnings.size):
        warned = warned or warnings[i] != 0
    if warned or not finite:
        warnings[:] = 0
        return True
    out[DISTANCE] = progress(
        start[0], start[1], start[2], start[3], xpos[0], xpos[1], xmat[0], xmat[3]
    )
    out[UPRIGHT] = xmat[8]
    power = 0.0
    for i in range(actuator_force.size):
        power += abs(actuator_force[i]) * abs(actuator_velocity[i])
    out[POWER] = power
    energy = 0.0
    for i in range(torques.size):
        energy += abs(sensordata[torques[i]]) * abs(qvel[dofs[i]])
    out[PAPER_ENERGY] = energy
    out[CTRL_SQUARED] = squared_sum(ctrl)
    return False
