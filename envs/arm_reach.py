"""Robot-arm reach with dense and sparse rewards (PyBullet): ``SnnBench/ArmReachDense-v0`` and
``SnnBench/ArmReachSparse-v0``.

Description
    A 6-DoF arm with HoLLiE-like kinematics stands on a bracket at the edge of a table and must
    bring its effector to a target cylinder, commanding only its first three joints (shoulder
    yaw, shoulder pitch, elbow pitch); joints 4-6 (forearm roll, wrist pitch, wrist roll) exist
    in the model and are held at 0. One step is one *reach*: the action is an absolute joint
    target and the arm moves there at once. The task follows "Spiking neural networks for
    robotic arm reaching with reinforcement learning" (the seed paper on arm reach; its venue
    is not known to this project), which trained a HoLLiE arm in the Neurorobotics Platform
    (NRP) on its first three joints with TD3 and with spiking networks. From it come the
    setting (the HoLLiE arm trained on its first three joints, a dense distance reward, success
    within a distance threshold, the mean final distance reported beside the success rate, 8
    tries per episode) and its reference results (NRP, 3 joints, TD3 with the dense reward, 10k
    episodes): success 0.87 at 10 cm and 0.54 at 5 cm; its own SNN agents reached 0.0-0.28,
    best 0.7. The arm's lengths are those of the public NRP HoLLiE model; the rest (the
    rewards' values, the table-crossing rule, the motions) is this benchmark's design.

    The world is built in PyBullet (DIRECT mode, headless) from two URDFs written for this
    project, ``assets/hollie_arm.urdf`` and ``assets/table.urdf``. Each env owns one PyBullet
    client (``p.connect(p.DIRECT)``) and passes its id to every call, so two envs in one process
    never share state; ``close()`` disconnects it (so does garbage collection).

    Geometry (world frame: z up, floor at z = 0, the table in front of the arm along +x):
    the arm's base plate is at (0, 0, 1.00) m, the shoulder (joints 1 and 2) at (0, 0, 1.11) m,
    the upper arm is 0.35 m long and forearm + wrist + hand reach 0.565 m further to the effector.
    With all joints at 0 the arm points straight up. Joint 1 turns about z (``[-pi/2, pi/2]``),
    joint 2 tilts the upper arm forward over the table as it goes negative (``[-pi/2, 0]``),
    joint 3 bends the forearm further forward and down (``[0, pi]``). So, with
    ``r = 0.35 sin(-q2) + 0.565 sin(q3 - q2)``, the effector is at
    ``(r cos q1, r sin q1, 1.11 + 0.35 cos q2 + 0.565 cos(q3 - q2))``. The table top spans
    x in [0.10, 0.90] m, y in [-0.60, 0.60] m, with its upper face at z = 1.10 m; its top slab and
    four legs are the obstacle. Only links from the upper arm on carry collision geometry: the
    link cylinders (radii 0.045, 0.04, 0.035, 0.035 m) and the hand's box; the base and the
    shoulder housing stay clear of the table at every yaw, and the elbow and wrist housings
    (up to 1 cm wider than their links) are drawn only. Self-collision is not modelled.

Action Space
    ``Box(-1, 1, (3,), float32)`` (a ``UniformBox``: a ``Box`` whose ``sample()`` draws what
    Gymnasium's would from the same seed, in a tenth of the time): absolute targets of joints
    1-3, mapped linearly to their limits (-1 -> lower limit, +1 -> upper limit). Mis-shaped or
    non-finite actions raise ``ValueError`` naming the env; finite out-of-range ones are
    clipped and counted.

    ``motion="kinematic"`` (default): the arm moves along a straight line in joint space from
    its current pose to the target in ``path_substeps`` equal substeps; at each substep the arm
    is placed there (``resetJointState``) and checked against the table with PyBullet's
    closest-point query (``getClosestPoints`` at distance 0: touching or penetrating counts), so
    a crossing is caught on the way, not only at the end. ``motion="dynamic"``: the six joints
    are driven by PyBullet position control (forces up to each joint's URDF effort limit,
    gravity on) for ``settle_time`` seconds of simulation at ``sim_timestep`` (default 0.5 s at
    1/240 s: 120 steps), with the same table check after every step. The motor targets move
    along the same straight joint-space line (joints 4-6 towards 0) during the first
    ``ramp_fraction`` (0.5) of the settle time and then hold the target, like a joint-trajectory
    controller; commanding a step change instead makes joint 2 overshoot under gravity. A goal
    is then reached to within about 0.5 mm; the arm keeps whatever small velocity it has
    left. In both modes a crossing stops the motion and returns
    the arm to its pose before the reach (at rest in the dynamic mode).

Observation Space
    ``Box(-1, 1, (12,), float32)`` with ``normalize_obs=True`` (default), else the raw values in
    metres and radians with bounds ``[-1, 1] x 1 m`` around the shoulder and the joint limits:

    ====== =============================== ==================================================
    index  value                           normalised as
    ====== =============================== ==================================================
    0-2    effector x, y, z (m)            ``(p - (0, 0, 1.11)) / 1.0``: relative to the
                                           shoulder, in metres (the reach is 0.915 m)
    3-5    cylinder (goal) x, y, z (m)     as 0-2
    6-11   joint angles q1 ... q6 (rad)    ``(q - mid) / half_range`` of each joint's URDF
                                           limits: q1 [-pi/2, pi/2], q2 [-pi/2, 0],
                                           q3 [0, pi], q4 [-pi, pi], q5 [-pi/2, pi/2],
                                           q6 [-pi, pi]
    ====== =============================== ==================================================

    In the kinematic mode q4-q6 are exactly 0. In the dynamic mode the measured angles are
    reported, clipped to the limits (Bullet's limit constraint lets them overshoot by a few
    milliradians).

Rewards
    ``reward="dense"``: ``success_reward`` (10) on success, else ``-distance(ee, goal)`` (m).
    ``reward="sparse"``: ``success_reward`` on success, else ``step_penalty`` (-1).
    In both, a reach that would pass through the table earns ``violation_penalty`` (-5)
    instead of the sparse step penalty, and on top of the dense distance (measured at the
    restored pose); such a reach is never a success. ``info["reward_terms"]`` holds
    ``success``, ``distance`` (dense) or ``step`` (sparse), and ``violation``; they sum exactly
    to the reward. A step whose dynamic simulation became non-finite earns 0 (all terms 0).

Starting State
    The arm stands upright at rest (all six joints at 0, effector at (0, 0, 2.025) m). The goal
    is the effector position of a random configuration of joints 1-3, drawn uniformly within
    the limits from the env's seeded generator until one satisfies: the effector lies over the
    table top at least ``cylinder_radius`` inside its edges, at a height between
    ``goal_height_range`` above the table's upper face (default 0.03-0.40 m), the configuration
    does not touch the table, and the straight joint-space path from the starting pose to it is
    clear in ``path_substeps`` checked substeps. So every goal is reachable in one reach
    (``env.unwrapped.goal_joint_angles`` holds the configuration; in the dynamic mode the
    position motors track that path closely, not exactly). A visual-only red cylinder
    (``cylinder_radius`` x ``cylinder_height``) is drawn centred on the goal: with the lowest
    goals it stands on the table top, higher goals hover above it like a marker.

Episode End
    Terminated on success: ``distance(ee, goal) < proximity`` (default 0.05 m) after a reach
    that did not cross the table. Truncated after ``tries_per_episode`` reaches (default 8)
    without success, or at once when the dynamic simulation produced non-finite state (the
    observation then shows the pose before the reach, and the next ``reset`` rebuilds the
    PyBullet world).
    The registration sets no ``max_episode_steps``: the env counts its own tries, so
    ``gym.make(id, tries_per_episode=20)`` gives 20-reach episodes and ``env.spec`` shows
    ``max_episode_steps=None``.

Info
    ``is_success`` (bool), ``distance_to_goal`` (m, after the reach), ``reward_terms`` (see
    Rewards), ``clipped_actions`` (action elements clipped this step), ``table_violation``
    (bool, this reach would have passed through the table and was undone), ``sim_unstable``
    (bool, the dynamic simulation produced non-finite state; always False in the kinematic
    mode), ``tries_left`` (reaches left in this episode). ``reset`` returns ``is_success``,
    ``distance_to_goal``, ``table_violation`` and ``sim_unstable`` (all for the start pose).

Arguments
    ``reward`` ("dense" | "sparse"), ``motion`` ("kinematic" | "dynamic"),
    ``tries_per_episode=8``, ``proximity=0.05`` (m), ``success_reward=10.0``,
    ``step_penalty=-1.0`` (sparse only), ``violation_penalty=-5.0``, ``path_substeps=8``
    (kinematic), ``settle_time=0.5`` (s, dynamic), ``ramp_fraction=0.5`` (dynamic),
    ``sim_timestep=1/240`` (s, dynamic), ``goal_height_range=(0.03, 0.40)`` (m above the
    table's upper face),
    ``cylinder_radius=0.03`` and ``cylinder_height=0.06`` (m, the drawn target; the radius is
    also the goal's margin from the table edges), ``normalize_obs=True``,
    ``render_mode`` (None | "rgb_array"), ``render_width=480``, ``render_height=360`` (pixels).
    The defaults of ``tries_per_episode`` (the paper's 8), ``proximity``, the rewards,
    ``path_substeps`` and the geometry are the benchmark's design; ``settle_time``,
    ``ramp_fraction``, ``sim_timestep``, ``goal_height_range``, the cylinder size and the
    image size are this module's choices.
    ``proximity`` may be changed between episodes (``ProximityCurriculum`` does).

    Pickling rebuilds the PyBullet world from these arguments and restores the generator and
    the episode (pose, goal, tries), so a copy continues exactly like the original in the
    kinematic mode; in the dynamic mode joint positions, velocities and motor targets are
    restored but Bullet's internal solver caches are not, so a copy is only guaranteed to
    agree to rounding (it matched bit for bit in the tests).

Rendering
    ``render_mode="rgb_array"`` returns a ``(render_height, render_width, 3)`` uint8 image from
    PyBullet's TinyRenderer (CPU, works headless), looking past the arm onto the table.
    ``metadata["render_fps"]`` is 2: one frame per reach of the dynamic mode's 0.5 s.

Version History
    v0: first release.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
import weakref
from collections import deque
from pathlib import Path
from types import ModuleType
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._common import check_choice, check_int, check_number, env_name, validate_action


def _import_without_banner(name: str) -> ModuleType:
    """Module ``name``, imported with the process's stderr (file descriptor 2) pointed at the
    null device, then restored.

    PyBullet's C extension writes ``pybullet build time: <date>`` to file descriptor 2 when it
    is first imported, below ``sys.stderr``, so only the descriptor can silence it. Anything
    else written to stderr during that import is lost too; an exception it raises still comes
    out, after stderr is restored. Already imported, the module is returned as it is.
    """
    if name in sys.modules:
        return sys.modules[name]
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        return importlib.import_module(name)
    finally:
        os.dup2(saved, 2)
        os.close(saved)


p = _import_without_banner("pybullet")

ASSETS = Path(__file__).resolve().parent / "assets"
ARM_URDF = ASSETS / "hollie_arm.urdf"
TABLE_URDF = ASSETS / "table.urdf"

BASE_POSITION = (0.0, 0.0, 1.00)
SHOULDER = (0.0, 0.0, 1.11)
SHOULDER_Z = SHOULDER[2]
UPPER_ARM = 0.35
FOREARM_TO_EFFECTOR = 0.565
POSITION_SCALE = 1.0
TABLE_TOP_Z = 1.10
TABLE_X = (0.10, 0.90)
TABLE_Y = (-0.60, 0.60)
HOME = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
ARM_JOINTS = (0, 1, 2, 3, 4, 5)
COMMANDED = 3
EFFECTOR_LINK = 6
GRAVITY = -9.81
GOAL_BATCH = 16
GOAL_MAX_DRAWS = 2000
# Goal draws whose closed-form effector position (module doc, Geometry) lies more than this
# outside the goal region are rejected without asking PyBullet; PyBullet's link frames agree
# with the formula to about 1e-7 m, so no draw PyBullet would accept is ever rejected.
FK_MARGIN = 1e-4
CAMERA = {"target": (0.35, 0.0, 1.15), "distance": 2.0, "yaw": -130.0, "pitch": -25.0, "fov": 50.0}
_NAME = "ArmReach"
REWARDS = ("dense", "sparse")
MOTIONS = ("kinematic", "dynamic")


def _positive(name: str, value, high: float = math.inf, *, high_open: bool = False) -> float:
    """``value`` as a float in ``(0, high]`` (or ``(0, high)``), else a ValueError naming it."""
    return check_number(name, value, 0.0, high, low_open=True, high_open=high_open, owner=_NAME)


class UniformBox(spaces.Box):
    """A bounded float :class:`gymnasium.spaces.Box` whose ``sample()`` is one uniform draw.

    Gymnasium's ``Box.sample`` sorts the coordinates into bounded, half-bounded and unbounded
    ones and draws each kind separately (about 30 us for 3 coordinates); for a Box bounded on
    every side that comes down to ``np_random.uniform(low, high)`` cast to the dtype (the
    draws of the other kinds are empty and consume no random numbers). NumPy's ``uniform``
    with array bounds is ``low + (high - low) * random()`` element by element, after checks
    that cost most of its time, so this computes that directly: the same samples from the same
    seed, bit for bit, and the generator left in the same state (tested). Everything else is
    ``Box``'s.
    """

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        super().__init__(low, high, shape, dtype, seed)
        if self.dtype.kind != "f" or not self.is_bounded("both"):
            raise ValueError(f"UniformBox must be bounded on every side and float, got {self}")
        self._low64 = self.low.astype(np.float64)
        self._span64 = self.high.astype(np.float64) - self._low64

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        if mask is not None or probability is not None:
            return super().sample(mask, probability)
        draw = self._low64 + self._span64 * self.np_random.random(self.shape)
        return draw.astype(self.dtype)


class ArmPhysics:
    """The PyBullet world of one env: its own DIRECT client with the arm, the table, the target.

    Every call passes this client's id. ``close()`` disconnects; so does garbage collection of
    an unclosed instance (a ``weakref.finalize``), so no client outlives its env.
    """

    def __init__(self, sim_timestep: float, cylinder_radius: float, cylinder_height: float):
        client = p.connect(p.DIRECT)
        if client < 0:
            raise RuntimeError("PyBullet could not open a DIRECT client")
        self.client = client
        self._finalizer = weakref.finalize(self, p.disconnect, physicsClientId=client)
        self.arm = p.loadURDF(
            str(ARM_URDF), BASE_POSITION, useFixedBase=True, physicsClientId=client
        )
        self.table = p.loadURDF(str(TABLE_URDF), useFixedBase=True, physicsClientId=client)
        p.setGravity(0.0, 0.0, GRAVITY, physicsClientId=client)
        p.setPhysicsEngineParameter(fixedTimeStep=sim_timestep, physicsClientId=client)
        infos = [p.getJointInfo(self.arm, j, physicsClientId=client) for j in ARM_JOINTS]
        self.joint_low = np.array([info[8] for info in infos])
        self.joint_high = np.array([info[9] for info in infos])
        self.efforts = [info[10] for info in infos]
        visual = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=cylinder_radius,
            length=cylinder_height,
            rgbaColor=(0.85, 0.1, 0.1, 1.0),
            physicsClientId=client,
        )
        self.target = p.createMultiBody(
            baseMass=0.0, baseVisualShapeIndex=visual, physicsClientId=client
        )
        self.home_effector = self.effector_position()  # the arm is loaded at HOME

    @property
    def closed(self) -> bool:
        """Whether the client has been disconnected."""
        return not self._finalizer.alive

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        self._finalizer()

    def place(self, q: tuple[float, ...] | list[float]) -> None:
        """Put the first ``len(q)`` joints at ``q`` at rest (kinematic placement)."""
        p.resetJointStatesMultiDof(
            self.arm, ARM_JOINTS[: len(q)], [[angle] for angle in q], physicsClientId=self.client
        )

    def touches_table(self) -> bool:
        """Whether any arm link touches or penetrates the table (closest-point query)."""
        return bool(p.getClosestPoints(self.arm, self.table, 0.0, physicsClientId=self.client))

    def sweep(
        self, start: tuple[float, ...], end: tuple[float, ...], substeps: int, end_known_clear=False
    ) -> bool:
        """Move joints 1-3 from ``start`` to ``end`` in ``substeps`` checked kinematic substeps.

        Returns True if the whole path is clear (the arm is then at ``end`` exactly), False at
        the first substep that touches the table (the arm is left there). With
        ``end_known_clear`` the caller has already found ``end`` itself clear of the table, so
        the last substep only places the arm there.
        """
        reset, closest = p.resetJointStatesMultiDof, p.getClosestPoints
        arm, table, client = self.arm, self.table, self.client
        joints = ARM_JOINTS[:COMMANDED]
        a0, a1, a2 = start
        d0, d1, d2 = end[0] - a0, end[1] - a1, end[2] - a2
        for k in range(1, substeps + 1):
            if k == substeps:
                pose = [[end[0]], [end[1]], [end[2]]]
            else:
                f = k / substeps
                pose = [[a0 + f * d0], [a1 + f * d1], [a2 + f * d2]]
            reset(arm, joints, pose, physicsClientId=client)
            if k == substeps and end_known_clear:
                break
            if closest(arm, table, 0.0, physicsClientId=client):
                return False
        return True

    def drive(self, start: list[float], end: list[float], ramp_steps: int, steps: int) -> bool:
        """Position-control all six joints from ``start`` to ``end`` for ``steps`` sim steps.

        The motor targets move along the straight joint-space line during the first
        ``ramp_steps`` steps and then stay at ``end``. Returns True if the arm never touched
        the table, False at the first step that did.
        """
        client, arm, table = self.client, self.arm, self.table
        step, closest = p.stepSimulation, p.getClosestPoints
        delta = [b - a for a, b in zip(start, end, strict=True)]
        for k in range(1, steps + 1):
            if k < ramp_steps:
                f = k / ramp_steps
                self.hold([a + f * d for a, d in zip(start, delta, strict=True)])
            elif k == ramp_steps:
                self.hold(end)
            step(physicsClientId=client)
            if closest(arm, table, 0.0, physicsClientId=client):
                return False
        return True

    def hold(self, target: list[float]) -> None:
        """Set the six position motors' targets (forces up to the URDF effort limits)."""
        p.setJointMotorControlArray(
            self.arm,
            ARM_JOINTS,
            p.POSITION_CONTROL,
            targetPositions=target,
            forces=self.efforts,
            physicsClientId=self.client,
        )

    def joint_states(self) -> tuple[list[float], list[float]]:
        """Positions and velocities of the six arm joints."""
        states = p.getJointStates(self.arm, ARM_JOINTS, physicsClientId=self.client)
        return [s[0] for s in states], [s[1] for s in states]

    def set_joint_states(self, q: list[float], qd: list[float]) -> None:
        """Put the six arm joints at positions ``q`` with velocities ``qd``."""
        for joint, (angle, rate) in enumerate(zip(q, qd, strict=True)):
            p.resetJointState(self.arm, joint, angle, rate, physicsClientId=self.client)

    def effector_position(self) -> tuple[float, float, float]:
        """World position of the effector frame (PyBullet's forward kinematics)."""
        return p.getLinkState(self.arm, EFFECTOR_LINK, physicsClientId=self.client)[4]

    def place_target(self, position: tuple[float, float, float]) -> None:
        """Centre the target cylinder on ``position``."""
        p.resetBasePositionAndOrientation(
            self.target, position, (0.0, 0.0, 0.0, 1.0), physicsClientId=self.client
        )

    def render(self, width: int, height: int) -> np.ndarray:
        """An RGB image of the scene from PyBullet's TinyRenderer."""
        view = p.computeViewMatrixFromYawPitchRoll(
            CAMERA["target"], CAMERA["distance"], CAMERA["yaw"], CAMERA["pitch"], 0.0, 2
        )
        projection = p.computeProjectionMatrixFOV(CAMERA["fov"], width / height, 0.05, 10.0)
        _, _, rgba, _, _ = p.getCameraImage(
            width,
            height,
            view,
            projection,
            lightDirection=(-0.4, 0.6, 1.0),
            shadow=1,
            renderer=p.ER_TINY_RENDERER,
            physicsClientId=self.client,
        )
        return np.ascontiguousarray(np.reshape(rgba, (height, width, 4))[:, :, :3], np.uint8)


class ArmReachEnv(gym.Env):
    """Reach a target with a 6-DoF HoLLiE-like arm by commanding joints 1-3 (see module doc)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        reward: str = "dense",
        motion: str = "kinematic",
        tries_per_episode: int = 8,
        proximity: float = 0.05,
        success_reward: float = 10.0,
        step_penalty: float = -1.0,
        violation_penalty: float = -5.0,
        path_substeps: int = 8,
        settle_time: float = 0.5,
        ramp_fraction: float = 0.5,
        sim_timestep: float = 1.0 / 240.0,
        goal_height_range: tuple[float, float] = (0.03, 0.40),
        cylinder_radius: float = 0.03,
        cylinder_height: float = 0.06,
        normalize_obs: bool = True,
        render_mode: str | None = None,
        render_width: int = 480,
        render_height: int = 360,
    ):
        check_choice("reward", reward, REWARDS, owner=_NAME)
        check_choice("motion", motion, MOTIONS, owner=_NAME)
        modes = (None, *self.metadata["render_modes"])
        check_choice("render_mode", render_mode, modes, owner=_NAME)
        tries_per_episode, path_substeps, render_width, render_height = (
            check_int(name, value, owner=_NAME)
            for name, value in (
                ("tries_per_episode", tries_per_episode),
                ("path_substeps", path_substeps),
                ("render_width", render_width),
                ("render_height", render_height),
            )
        )
        success_reward, step_penalty, violation_penalty = (
            check_number(name, value, owner=_NAME)
            for name, value in (
                ("success_reward", success_reward),
                ("step_penalty", step_penalty),
                ("violation_penalty", violation_penalty),
            )
        )
        settle_time, sim_timestep, cylinder_radius, cylinder_height = (
            _positive(name, value)
            for name, value in (
                ("settle_time", settle_time),
                ("sim_timestep", sim_timestep),
                ("cylinder_radius", cylinder_radius),
                ("cylinder_height", cylinder_height),
            )
        )
        ramp_fraction = _positive("ramp_fraction", ramp_fraction, 1.0)
        try:
            low, high = (float(h) for h in goal_height_range)
        except (TypeError, ValueError):
            low = high = math.nan
        if not (0.0 <= low < high < math.inf):
            raise ValueError(
                f"goal_height_range must be (low, high) with 0 <= low < high, got "
                f"{goal_height_range!r}"
            )
        settle_steps = round(settle_time / sim_timestep)
        if settle_steps < 1:
            raise ValueError(
                f"settle_time {settle_time} is shorter than one sim_timestep {sim_timestep}"
            )
        self._physics_kwargs = {
            "sim_timestep": sim_timestep,
            "cylinder_radius": cylinder_radius,
            "cylinder_height": cylinder_height,
        }
        self.reward_type = reward
        self.motion = motion
        self.tries_per_episode = tries_per_episode
        self.proximity = proximity
        self.success_reward = success_reward
        self.step_penalty = step_penalty
        self.violation_penalty = violation_penalty
        self.path_substeps = path_substeps
        self.settle_steps = settle_steps
        self.ramp_steps = max(1, round(ramp_fraction * settle_steps))
        self.goal_height_range = (low, high)
        self.normalize_obs = bool(normalize_obs)
        self.render_mode = render_mode
        self.render_width = render_width
        self.render_height = render_height

        self._physics = ArmPhysics(**self._physics_kwargs)
        joint_low, joint_high = self._physics.joint_low, self._physics.joint_high
        self._act_low = joint_low[:COMMANDED].copy()
        self._act_half = 0.5 * (joint_high[:COMMANDED] - joint_low[:COMMANDED])
        self._act_map = tuple(zip(self._act_low.tolist(), self._act_half.tolist(), strict=True))
        self._goal_low = self._act_low
        self._goal_span = (self._act_low + 2.0 * self._act_half) - self._act_low
        self._joint_low, self._joint_high = joint_low, joint_high
        reach = np.full(3, POSITION_SCALE)
        if self.normalize_obs:
            mid, half = 0.5 * (joint_high + joint_low), 0.5 * (joint_high - joint_low)
            self._obs_offset = np.concatenate([SHOULDER, SHOULDER, mid])
            self._obs_scale = 1.0 / np.concatenate([reach, reach, half])
            obs_low, obs_high = np.full(12, -1.0), np.full(12, 1.0)
        else:
            self._obs_offset, self._obs_scale = np.zeros(12), np.ones(12)
            obs_low = np.concatenate([SHOULDER - reach, SHOULDER - reach, joint_low])
            obs_high = np.concatenate([SHOULDER + reach, SHOULDER + reach, joint_high])
        self.observation_space = spaces.Box(
            obs_low.astype(np.float32), obs_high.astype(np.float32), dtype=np.float32
        )
        self.action_space = UniformBox(-1.0, 1.0, shape=(COMMANDED,), dtype=np.float32)

        self._q: tuple[float, ...] = HOME
        self._qd: tuple[float, ...] = HOME
        self._motor_target: list[float] = list(HOME)
        self._goal = (0.0, 0.0, 0.0)
        self._goal_q = (0.0, 0.0, 0.0)
        self._tries = 0
        self._needs_rebuild = False
        self._term_names = ("success", "distance" if reward == "dense" else "step", "violation")
        self._ee = self._physics.effector_position()
        if motion == "dynamic":
            self._physics.hold(self._motor_target)

    @property
    def proximity(self) -> float:
        """Success threshold on the effector-goal distance, metres (settable between episodes)."""
        return self._proximity

    @proximity.setter
    def proximity(self, value: float) -> None:
        self._proximity = _positive("proximity", value)

    @property
    def goal(self) -> tuple[float, float, float]:
        """World position of the goal (the cylinder's centre), metres."""
        return self._goal

    @property
    def goal_joint_angles(self) -> tuple[float, float, float]:
        """The joint 1-3 configuration whose effector position is the goal, radians."""
        return self._goal_q

    @property
    def joint_angles(self) -> tuple[float, ...]:
        """The six joint angles after the last reach, radians."""
        return self._q

    @property
    def physics(self) -> ArmPhysics:
        """This env's PyBullet world, with its own client (``physics.client``)."""
        return self._physics

    def effector_position(self) -> tuple[float, float, float]:
        """World position of the effector now (PyBullet's forward kinematics), metres."""
        return self._physics.effector_position()

    def angles_to_action(self, q: tuple[float, float, float]) -> np.ndarray:
        """The action that commands joints 1-3 to ``q`` (the inverse of the action mapping)."""
        return ((np.asarray(q, dtype=np.float64) - self._act_low) / self._act_half - 1.0).astype(
            np.float32
        )

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if self._needs_rebuild:
            self._physics.close()
            self._physics = ArmPhysics(**self._physics_kwargs)
            self._needs_rebuild = False
        physics = self._physics
        if self.motion == "dynamic":
            physics.set_joint_states(list(HOME), list(HOME))
            physics.hold(list(HOME))
            self._motor_target = list(HOME)
        self._q, self._qd = HOME, HOME
        self._goal_q, self._goal = self._sample_goal()
        physics.place(HOME[:COMMANDED])
        physics.place_target(self._goal)
        self._tries = 0
        self._ee = physics.home_effector
        info = {
            "is_success": False,
            "distance_to_goal": math.dist(self._ee, self._goal),
            "table_violation": False,
            "sim_unstable": False,
        }
        return self._observation(), info

    def _sample_goal(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """A random reachable goal (see Starting State); leaves the arm anywhere.

        Draws come in batches of ``GOAL_BATCH`` from ``np_random`` (``uniform(low, high)``,
        computed as :class:`UniformBox` does) and are tried in order. A draw whose closed-form
        effector position lies more than ``FK_MARGIN`` outside the goal region is skipped
        without a PyBullet call; the rest are placed and checked in PyBullet (its effector
        position is the goal): in the region, not touching the table, and a clear path.
        """
        physics = self._physics
        margin = self._physics_kwargs["cylinder_radius"]
        x_lo, x_hi = TABLE_X[0] + margin, TABLE_X[1] - margin
        y_lo, y_hi = TABLE_Y[0] + margin, TABLE_Y[1] - margin
        z_lo, z_hi = (TABLE_TOP_Z + h for h in self.goal_height_range)
        fx_lo, fx_hi = x_lo - FK_MARGIN, x_hi + FK_MARGIN  # the closed-form prefilter's box
        fy_lo, fy_hi = y_lo - FK_MARGIN, y_hi + FK_MARGIN
        fz_lo, fz_hi = z_lo - FK_MARGIN, z_hi + FK_MARGIN
        low, span = self._goal_low, self._goal_span
        home, cos, sin = HOME[:COMMANDED], math.cos, math.sin
        for _ in range(GOAL_MAX_DRAWS // GOAL_BATCH):
            draws = low + span * self.np_random.random((GOAL_BATCH, COMMANDED))
            for q in draws.tolist():
                q1, q2, q3 = q
                z = SHOULDER_Z + UPPER_ARM * cos(q2) + FOREARM_TO_EFFECTOR * cos(q3 - q2)
                if not fz_lo <= z <= fz_hi:
                    continue
                r = UPPER_ARM * sin(-q2) + FOREARM_TO_EFFECTOR * sin(q3 - q2)
                if not (fx_lo <= r * cos(q1) <= fx_hi and fy_lo <= r * sin(q1) <= fy_hi):
                    continue
                physics.place(q)
                x, y, z = physics.effector_position()
                if not (x_lo <= x <= x_hi and y_lo <= y <= y_hi and z_lo <= z <= z_hi):
                    continue
                if physics.touches_table():
                    continue
                if physics.sweep(home, q, self.path_substeps, end_known_clear=True):
                    return tuple(q), (x, y, z)
        raise RuntimeError(
            f"no reachable goal found in {GOAL_MAX_DRAWS} draws; goal_height_range "
            f"{self.goal_height_range} may lie out of the arm's reach over the table"
        )

    def step(self, action):
        clipped, n_clipped = validate_action(env_name(self), action, self.action_space)
        # low + (a + 1) * half in float64, element by element (as the NumPy expression would)
        pairs = zip(clipped.tolist(), self._act_map, strict=True)
        target = [lo + (a + 1.0) * half for a, (lo, half) in pairs]
        if self.motion == "kinematic":
            clear, unstable = self._reach_kinematic(target), False
        else:
            clear, unstable = self._reach_dynamic(target)
        self._tries += 1
        distance = math.dist(self._ee, self._goal)
        success = clear and not unstable and distance < self.proximity
        terms = self._reward_terms(success, clear, distance, unstable)
        reward = sum(terms.values())
        truncated = unstable or (not success and self._tries >= self.tries_per_episode)
        info = {
            "is_success": success,
            "distance_to_goal": distance,
            "reward_terms": terms,
            "clipped_actions": n_clipped,
            "table_violation": not clear,
            "sim_unstable": unstable,
            "tries_left": max(self.tries_per_episode - self._tries, 0),
        }
        return self._observation(), reward, success, truncated, info

    def _reach_kinematic(self, target: list[float]) -> bool:
        """Sweep to ``target`` (joints 1-3); undo a crossing. Returns whether the path was clear."""
        physics = self._physics
        start = self._q[:COMMANDED]
        clear = physics.sweep(start, target, self.path_substeps)
        if clear:
            self._q = (*target, 0.0, 0.0, 0.0)
        else:
            physics.place(start)
        self._ee = physics.effector_position()
        return clear

    def _reach_dynamic(self, target: list[float]) -> tuple[bool, bool]:
        """Drive to ``target``; undo a crossing. Returns (path clear, simulation unstable).

        Non-finite state leaves the env's pose and effector as before the reach and marks the
        world for a rebuild at the next ``reset``.
        """
        physics = self._physics
        motor_target = [*target, 0.0, 0.0, 0.0]
        clear = physics.drive(list(self._q), motor_target, self.ramp_steps, self.settle_steps)
        q, qd = physics.joint_states()
        ee = physics.effector_position()
        if not all(map(math.isfinite, (*q, *qd, *ee))):
            self._needs_rebuild = True
            return clear, True
        if clear:
            self._q = tuple(np.clip(q, self._joint_low, self._joint_high).tolist())
            self._qd = tuple(qd)
            self._motor_target = motor_target
            self._ee = ee
        else:
            self._qd = HOME
            physics.set_joint_states(list(self._q), list(self._qd))
            physics.hold(self._motor_target)
            self._ee = physics.effector_position()
        return clear, False

    def _reward_terms(
        self, success: bool, clear: bool, distance: float, unstable: bool
    ) -> dict[str, float]:
        if unstable:
            return dict.fromkeys(self._term_names, 0.0)
        violation = 0.0 if clear else self.violation_penalty
        if self.reward_type == "dense":
            return {
                "success": self.success_reward if success else 0.0,
                "distance": 0.0 if success else -distance,
                "violation": violation,
            }
        return {
            "success": self.success_reward if success else 0.0,
            "step": self.step_penalty if clear and not success else 0.0,
            "violation": violation,
        }

    def _observation(self) -> np.ndarray:
        raw = np.array((*self._ee, *self._goal, *self._q), dtype=np.float64)
        return ((raw - self._obs_offset) * self._obs_scale).astype(np.float32)

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self._physics.render(self.render_width, self.render_height)

    def close(self) -> None:
        self._physics.close()
        super().close()

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        del state["_physics"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._physics = ArmPhysics(**self._physics_kwargs)
        qd = self._qd if self.motion == "dynamic" else HOME
        self._physics.set_joint_states(list(self._q), list(qd))
        if self.motion == "dynamic":
            self._physics.hold(self._motor_target)
        self._physics.place_target(self._goal)


class ProximityCurriculum(gym.Wrapper):
    """Shrink the reach env's success ``proximity`` as the agent gets better at it.

    The wrapped env starts with ``proximity = start`` (default 0.20 m). After each episode the
    wrapper records ``info["is_success"]`` of its last step; once ``window`` episodes (default
    20) have been recorded at the current threshold and their success rate is at least
    ``success_threshold`` (default 0.8), the threshold shrinks to
    ``max(floor, proximity * shrink)`` (defaults: floor 0.02 m, shrink 0.8, so 0.20 m reaches
    the floor after 11 shrinks) and the record starts afresh. The new threshold applies from the
    next ``reset``. Its state is in every ``info["curriculum"]``: ``proximity`` (m, in force this
    episode), ``success_rate`` (of the recorded episodes, 0.0 before the first) and ``episodes``
    (recorded at this threshold). The 0.20 m start is the seed paper's proximity ("Spiking
    neural networks for robotic arm reaching with reinforcement learning", Table I).
    """

    def __init__(
        self,
        env: gym.Env,
        start: float = 0.20,
        floor: float = 0.02,
        success_threshold: float = 0.8,
        window: int = 20,
        shrink: float = 0.8,
    ):
        super().__init__(env)
        if not hasattr(env.unwrapped, "proximity"):
            raise ValueError(
                f"ProximityCurriculum needs an env with a 'proximity' attribute, got "
                f"{type(env.unwrapped).__name__}"
            )
        start, floor = _positive("start", start), _positive("floor", floor)
        if floor > start:
            raise ValueError(f"need floor <= start, got floor={floor!r}, start={start!r}")
        success_threshold = _positive("success_threshold", success_threshold, 1.0)
        window = check_int("window", window, owner=_NAME)
        shrink = _positive("shrink", shrink, 1.0, high_open=True)
        self.proximity = start
        self.floor = floor
        self.success_threshold = success_threshold
        self.shrink = shrink
        self._record: deque[bool] = deque(maxlen=window)
        self._active = self.proximity

    @property
    def success_rate(self) -> float:
        """Success rate of the episodes recorded at the current threshold."""
        return sum(self._record) / len(self._record) if self._record else 0.0

    def _state(self) -> dict[str, float | int]:
        return {
            "proximity": self._active,
            "success_rate": self.success_rate,
            "episodes": len(self._record),
        }

    def reset(self, **kwargs):
        self._active = self.proximity
        self.env.unwrapped.proximity = self._active
        obs, info = self.env.reset(**kwargs)
        info["curriculum"] = self._state()
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            self._record.append(bool(info["is_success"]))
            full = len(self._record) == self._record.maxlen
            if full and self.success_rate >= self.success_threshold and self.proximity > self.floor:
                self.proximity = max(self.floor, self.proximity * self.shrink)
                self._record.clear()
        info["curriculum"] = self._state()
        return obs, reward, terminated, truncated, info
