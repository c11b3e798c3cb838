"""Cost of transport (CoT) of one episode, from the per-step ``info`` of any SnnBench env.

Two definitions: :func:`cost_of_transport`, the physical one below, for every env that reports
power; and :func:`paper_cost_of_transport`, the seed paper's own formula from its authors' code,
for ``SnnBench/Hexapod-v0`` (another scale: it stands beside the paper's Table 2).

The physical CoT, the metric of Naya et al., "Spiking Neural Network Discovers Energy-Efficient
Hexapod Motion in Deep Reinforcement Learning", IEEE Access 9, 150345-150354, 2021::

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
    power, distance = _per_step("power_w", power_w, "distance_m", distance_m, "|tau * qdot|")
    mass = check_number("total_mass_kg", total_mass_kg, 0.0, low_open=True)
    dt = check_number("dt_s", dt_s, 0.0, low_open=True)
    gravity = check_number("g", g, 0.0, low_open=True)
    threshold = check_number("min_distance_m", min_distance_m, 0.0)
    travelled = float(np.sum(distance))
    if travelled <= threshold:
        return None
    return float(np.sum(power)) * dt / (mass * gravity * travelled)


def _per_step(
    name: str, values: Sequence[float], other_name: str, other: Sequence[float], summed: str
) -> tuple[np.ndarray, np.ndarray]:
    """Two finite 1-D per-step sequences of one length, the first non-negative (a sum of
    ``summed``), as float64 arrays; ``ValueError`` naming the bad one otherwise."""
    first, second = _finite_vector(name, values), _finite_vector(other_name, other)
    if first.shape != second.shape:
        raise ValueError(
            f"{name} and {other_name} must have one value per step each, got {first.size} "
            f"and {second.size} values"
        )
    if np.any(first < 0.0):
        raise ValueError(f"{name} must be >= 0 (a sum of {summed}), got {first.min()}")
    return first, second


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


PAPER_WEIGHT_N = 900.0
"""The weight ``m g`` (N) the authors' CoT divides by: a constant of their code
(``cost_of_transport.py``: "mg=600 -> 900, the legs' weight included"), not the model's
147.3 kg x 9.81 = 1445 N."""


def paper_cost_of_transport(
    energy: Sequence[float],
    x_velocity: Sequence[float],
    weight_n: float = PAPER_WEIGHT_N,
) -> float | None:
    """The seed paper's cost of transport of one episode, as the authors' code computes it.

    Naya et al. 2021 (Table 2), from their code (public repository Katsumi-N/hexapod_walk_snn,
    ``cost_of_transport.py`` over the per-step ``get_energy()`` and velocimeter x that
    ``dm_suite_env.py`` logs)::

        CoT_paper = sum_t E_t / (900 * sum_t |v_t|)

    with ``E_t = info["paper_cot_energy"]`` (``0.001 * sum_j |tau_j| |qdot_j|`` over the 24
    hinges, :mod:`snn_bench.envs.hexapod`), ``v_t = info["x_velocity"]`` (the velocimeter's
    x, m/s) and 900 N their constant weight (:data:`PAPER_WEIGHT_N`). It is not
    :func:`cost_of_transport`: its numerator is not a work (no ``dt``, a factor 0.001) and its
    denominator sums speeds, not distances, so it is on another scale; report it beside the
    physical CoT, never instead of it.

    Returns:
        The ratio, or ``None`` when ``sum_t |v_t| = 0`` (including an empty episode).

    Raises:
        ValueError: the sequences differ in length or are not 1-D, a value is not finite, an
            energy is negative, or ``weight_n`` is not a finite positive number.
    """
    work, velocity = _per_step("energy", energy, "x_velocity", x_velocity, "|tau| |qdot|")
    weight = check_number("weight_n", weight_n, 0.0, low_open=True)
    speed_sum = float(np.sum(np.abs(velocity)))
    if speed_sum <= 0.0:
        return None
    return float(np.sum(work)) / (weight * speed_sum)
