"""What the two hexapods share: forward progress along the heading, the ``walked`` rule, the
MuJoCo address helpers, the blow-up check, and the bases of the dm_control way each is built in
(:class:`WalkerReadout`, :class:`WalkerPhysics`, :class:`WalkerTask`) and of its Gymnasium env
(:class:`WalkerEnv`).

Used by :mod:`.hexapod` (``SnnBench/Hexapod-v0``, the seed paper's robot) and
:mod:`.hexapod_torque` (``SnnBench/HexapodTorque-v0``, the paper's prose version); each env's
module docstring is its spec and says how it uses these.
"""

from __future__ import annotations

import collections
import inspect
import math

import gymnasium as gym
import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base

from ._common import check_bool, check_choice, check_int, check_number
from ._walking_kernels import progress

WALKED_MIN_DISTANCE_M = 1.0
"""Forward progress (m) over an episode from which it counts as walking (:func:`walked`).

1 m in the 20 s of an episode is 0.05 m/s. On both hexapods it separates standing still,
random actions and spinning in place (well under 1 m) from a gait (metres), measured and tested
per robot in ``tests/envs/test_hexapod.py`` and ``tests/envs/test_hexapod_torque.py``.
"""
BAD_STATE = slice(mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQACC + 1)
"""MuJoCo's bad position, velocity and acceleration warnings: a physics blow-up."""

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
    return float(progress(*start, *end))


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


def make_task(task_class: type, kwargs: dict, random, owner: str):
    """``task_class(**kwargs, random=random)``; an unknown kwarg is a ``ValueError`` naming it
    and ``owner`` (the env's name)."""
    unknown = set(kwargs) - (set(inspect.signature(task_class).parameters) - {"random"})
    if unknown:
        raise ValueError(f"{owner}: unknown kwarg(s) {sorted(unknown)}")
    return task_class(**kwargs, random=random)


def dm_environment(physics, task, n_substeps: int, steps: int = 1000) -> control.Environment:
    """A dm_control ``control.Environment`` of ``steps`` control steps of ``n_substeps``
    physics steps each (dm_env API; it raises ``PhysicsError`` on a blow-up)."""
    time_limit = steps * n_substeps * physics.model.opt.timestep
    return control.Environment(physics, task, time_limit=time_limit, n_sub_steps=n_substeps)


class WalkerEnv(gym.Env[np.ndarray, np.ndarray]):
    """The Gymnasium side both hexapods share: the ``render_mode`` and frame-size checks, the
    raw MuJoCo views of a dm_control physics bound for a fast step, offscreen rendering from a
    named camera, and pickling without the raw views (rebuilt on unpickling).

    Subclasses set :attr:`name` and :attr:`camera`, build their task and physics (whose
    ``readout`` is what a step reads) and call ``super().__init__``; their ``step`` uses
    ``self._model``, ``self._data``, ``self._ctrl`` and ``self._readout``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}
    name = ""
    """The env's name in error messages, e.g. ``"Hexapod-v0"``."""
    camera = ""
    """The model camera :meth:`render` draws from."""
    n_substeps = 4
    """Physics steps per action."""

    _CACHED = ("_model", "_data", "_opt", "_ctrl", "_readout", "_renderer")
    """Raw MuJoCo views and the renderer: rebuilt after unpickling, never pickled."""

    def __init__(self, physics, render_mode: str | None, width: int, height: int):
        modes = (None, *self.metadata["render_modes"])
        self.render_mode = check_choice("render_mode", render_mode, modes, owner=self.name)
        self._frame_size = (
            check_int("height", height, owner=self.name),
            check_int("width", width, owner=self.name),
        )
        self.physics = physics
        self._total_mass = physics.total_mass()
        self._bind()

    @property
    def dt(self) -> float:
        """Control step (s): :attr:`n_substeps` physics steps of the model's timestep."""
        return self._opt.timestep * self.n_substeps

    def _bind(self) -> None:
        """Cache the raw ``mjModel``/``mjData`` and the physics' readout for the fast step."""
        self._model, self._data = self.physics.model.ptr, self.physics.data.ptr
        self._opt, self._ctrl = self._model.opt, self._data.ctrl
        self._readout = self.physics.readout
        self._renderer = None

    def render(self) -> np.ndarray | None:
        """An RGB frame (uint8, height x width x 3) from :attr:`camera`."""
        if self.render_mode is None:
            gym.logger.warn(f"{self.name}: render() called without render_mode='rgb_array'")
            return None
        if self._renderer is None:
            height, width = self._frame_size
            visual = self._model.vis.global_
            visual.offwidth, visual.offheight = (
                max(width, visual.offwidth),
                max(height, visual.offheight),
            )
            self._renderer = mujoco.Renderer(self._model, height, width)
        self._renderer.update_scene(self._data, camera=self.camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in self._CACHED}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind()


class WalkerReadout:
    """The reads both hexapods' readouts share, from views into ``data`` of the body ``torso``:
    torso pose and uprightness, actuator power and the blow-up check. A subclass's
    ``__init__`` calls :meth:`_bind_torso` and adds its observation."""

    def _bind_torso(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Bind the shared views."""
        torso = model.body("torso").id
        self._upright = data.xmat[torso, 8:9]
        self._xpos, self._xmat = data.xpos[torso], data.xmat[torso]
        self._actuator_force, self._actuator_velocity = data.actuator_force, data.actuator_velocity
        self._bad_state_warnings = data.warning.number[BAD_STATE]

    def pose(self) -> Pose:
        """The torso's :data:`Pose`, for :func:`forward_progress`."""
        return torso_pose(self._xpos, self._xmat)

    def upright(self) -> float:
        """Uprightness: the torso's z axis dotted with world z (1 upright, -1 upside down)."""
        return float(self._upright[0])

    def power(self) -> float:
        """Mechanical power of all actuators, ``sum |actuator_force * actuator_velocity|``
        (W)."""
        return float(np.dot(np.abs(self._actuator_force), np.abs(self._actuator_velocity)))

    def blew_up(self, observation: np.ndarray) -> bool:
        """Whether the physics blew up (:func:`blew_up`)."""
        return blew_up(self._bad_state_warnings, observation)


class WalkerPhysics(dm_mujoco.Physics):
    """A hexapod's MuJoCo physics; ``readout`` is its :attr:`readout_class` over its data."""

    readout_class: type[WalkerReadout] = WalkerReadout
    readout: WalkerReadout

    def _reload_from_data(self, data) -> None:
        super()._reload_from_data(data)
        self.readout = self.readout_class(self.model.ptr, self.data.ptr)

    def torso_upright(self) -> float:
        """Uprightness: the torso's z axis dotted with world z (1 upright, -1 upside down)."""
        return self.readout.upright()

    def torso_position(self) -> np.ndarray:
        """Torso position in the world frame (m)."""
        return self.named.data.xpos["torso"].copy()

    def actuator_power(self) -> float:
        """Mechanical power of all actuators, sum |actuator_force * actuator_velocity| (W)."""
        return self.readout.power()

    def total_mass(self) -> float:
        """Total mass of the robot (kg)."""
        return float(self.model.body_mass.sum())


class WalkerTask(base.Task):
    """The task both hexapods share: reward ``w_f * v + s - alpha * sum(a^2)`` in three terms,
    the episode ending below an uprightness threshold; the observation dict of the class's
    :attr:`observation_parts`. A subclass states its kwargs and defaults in its own
    ``__init__``, defines ``initialize_pose`` and ``reward_terms``.

    Raises:
        ValueError: a kwarg is not a number (or bool) in its range, naming :attr:`name`.
    """

    name = ""
    """The env's name in error messages."""
    observation_parts: dict[str, slice] = {}
    """The observation's named slices, in order."""

    def __init__(
        self,
        alpha: float,
        upright_threshold: float,
        random_initial_yaw: bool,
        forward_reward_weight: float,
        survive_reward: float,
        random=None,
    ):
        owner = self.name
        self.alpha = check_number("alpha", alpha, 0.0, 1.0, owner=owner)
        self.upright_threshold = check_number(
            "upright_threshold", upright_threshold, -1.0, 1.0, high_open=True, owner=owner
        )
        self.random_initial_yaw = check_bool("random_initial_yaw", random_initial_yaw, owner=owner)
        self.forward_reward_weight = check_number(
            "forward_reward_weight", forward_reward_weight, 0.0, owner=owner
        )
        self.survive_reward = check_number("survive_reward", survive_reward, 0.0, owner=owner)
        super().__init__(random=random)

    def initialize_episode(self, physics: WalkerPhysics) -> None:
        """Start from the env's starting state (``initialize_pose``), drawn from the task's
        ``random``."""
        self.initialize_pose(physics, self.random)
        super().initialize_episode(physics)

    def get_observation(self, physics: WalkerPhysics) -> collections.OrderedDict:
        """The readout's observation split into :attr:`observation_parts`."""
        flat = physics.readout.observation()
        return collections.OrderedDict(
            (name, flat[part]) for name, part in self.observation_parts.items()
        )

    def is_fallen(self, upright: float) -> bool:
        """Whether uprightness ``upright`` is below ``upright_threshold``."""
        return upright < self.upright_threshold

    def terms(self, velocity: float, fallen: bool, ctrl_squared: float) -> dict[str, float]:
        """The reward's terms ``forward``, ``survive``, ``energy`` from the step's forward
        velocity (m/s), whether it fell and ``sum ctrl^2`` of the control applied; the reward
        is their sum."""
        return {
            "forward": self.forward_reward_weight * velocity,
            "survive": 0.0 if fallen else self.survive_reward,
            "energy": -self.alpha * ctrl_squared,
        }

    def get_reward(self, physics: WalkerPhysics) -> float:
        """``forward + survive + energy``."""
        return sum(self.reward_terms(physics).values())

    def get_termination(self, physics: WalkerPhysics) -> float | None:
        """Discount 0 when fallen, else ``None`` (the episode goes on)."""
        return 0.0 if self.is_fallen(physics.readout.upright()) else None
