"""Cost of transport (CoT) of one episode, from the per-step ``info`` of any SnnBench env.

The metric of Naya et al., "Spiking Neural Network Discovers Energy-Efficient Hexapod Motion
in Deep Reinforcement Learning", IEEE Access 9, 150345-150354, 2021::

    CoT = sum_t P_t * dt / (m * g * d),    d = sum_t distance_m_t

with ``P_t = info["power_w"]`` (``sum_i |tau_i * qdot_i|`` at the end of control step t),
``dt = env.unwrapped.dt`` the control step, ``m = info["total_mass_kg"]`` and ``d`` the forward
distance the torso made over the episode. It is dimensionless: energy spent per unit weight
and distance. When the robot did not move forward (``d <= 0``, or ``d <= min_distance_m`` when
that is given) the CoT is undefined and reported as ``None`` (null in JSON), never as infinity.

"Forward" is what each env's ``info["distance_m"]`` says: for ``SnnBench/Hexapod-v0`` the
torso's horizontal displacement along its own heading (the horizontal projection of the torso
x axis), the same progress its reward's ``forward`` term pays for, so a gait that turns round
and walks towards world -x still has a CoT; for the Gymnasium locomotion wrappers
(``SnnBench/HalfCheetah-v0`` ...) world +x, the direction their reward pays for.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._common import check_number


def cost_of_transport(
    power_w: Sequence[float],
    distance_m: Sequence[float],
    total_mass_kg: float,
    dt_s: float,
    g: float = 9.81,
    *,
    min_distance_m: float = 0.0,
) -> float | None:
    """The cost of transport of one episode, or ``None`` if the robot did not move forward.

    Args:
        power_w: ``info["power_w"]`` of every step of the episode (W, each >= 0).
        distance_m: ``info["distance_m"]`` of the same steps (m, signed; forward is positive).
        total_mass_kg: ``info["total_mass_kg"]`` (kg, > 0).
        dt_s: the env's control step, ``env.unwrapped.dt`` (s, > 0).
        g: gravitational acceleration (m/s^2, > 0).
        min_distance_m: the forward distance (m, finite, >= 0) the episode must exceed to have
            a CoT; 0 by default. A robot that spins or shuffles on the spot makes a distance
            of about 0 of either sign, whose CoT would be a meaningless huge number: pass
            e.g. :data:`snn_bench.envs.hexapod.WALKED_MIN_DISTANCE_M` to report only gaits
            that walked.

    Returns:
        ``sum(power_w) * dt_s / (total_mass_kg * g * sum(distance_m))``, or ``None`` when
        ``sum(distance_m) <= min_distance_m`` (including an empty episode).

    Raises:
        ValueError: the sequences differ in length or are not 1-D, a value is not finite, a
            power is negative, the mass, ``dt_s`` or ``g`` is not a finite positive number, or
            ``min_distance_m`` is not a finite number >= 0.
    """
    power = _finite_vector("power_w", power_w)
    distance = _finite_vector("distance_m", distance_m)
    if power.shape != distance.shape:
        raise ValueError(
            f"power_w and distance_m must have one value per step each, got {power.size} "
            f"and {distance.size} values"
        )
    if np.any(power < 0.0):
        raise ValueError(f"power_w must be >= 0 (a sum of |tau * qdot|), got {power.min()}")
    mass = check_number("total_mass_kg", total_mass_kg, 0.0, low_open=True)
    dt = check_number("dt_s", dt_s, 0.0, low_open=True)
    gravity = check_number("g", g, 0.0, low_open=True)
    threshold = check_number("min_distance_m", min_distance_m, 0.0)
    travelled = float(np.sum(distance))
    if travelled <= threshold:
        return None
    return float(np.sum(power)) * dt / (mass * gravity * travelled)


def _finite_vector(name: str, values: Sequence[float]) -> np.ndarray:
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a sequence of numbers ({exc})") from None
    if array.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one value per step), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        bad = np.flatnonzero(~np.isfinite(array)).tolist()
        raise ValueError(f"{name} holds non-finite values at steps {bad}")
    return array
