"""Hexapod walking with an energy penalty: ``SnnBench/Hexapod-v0``, the seed paper's robot.

Description
    A six-legged robot learns to walk forward (along its own heading) on flat ground while paying
    ``alpha * sum(a^2)`` for its actions: the task of Naya et al., "Spiking Neural Network
    Discovers Energy-Efficient Hexapod Motion in Deep Reinforcement Learning", IEEE Access 9,
    150345-150354, 2021 (doi:10.1109/ACCESS.2021.3126311), who swept ``alpha`` over 0.0, 0.2,
    0.4, 0.6, 0.8 and 1.0. A large ``alpha`` makes standing still a local optimum worth about
    1000 per episode (the paper's "stopped" line); the benchmark asks which agents still walk,
    and at what cost of transport.

    The robot is the one the authors' code trains (public repository
    Katsumi-N/hexapod_walk_snn: ``agent/hexapod.xml``, ``agent/hexapod.py``,
    ``dm_suite_env.py``): dm_control's suite quadruped extended to six legs and driven by
    position servos. :func:`model_xml` builds it from the installed dm-control's
    ``suite/quadruped.xml`` (Copyright DeepMind Technologies, Apache License 2.0; read from the
    package at run time, not copied), with the authors' changes, as facts:

    - the walk task's model (dm_control's ``quadruped.make_model``: no walls, ball, target,
      terrain or rangefinder sensors);
    - torso ellipsoid ``.45 .35 .2`` with density 670 (quadruped: ``.3 .27 .2``, 1000); the
      ``torso_touch`` box ``.27``; the four hips at ``(+-.3, +-.2, 0)`` (quadruped ``+-.2``)
      with the quadruped's yaws (45, -45, -135, 135 degrees);
    - two more legs, ``middle_left`` at ``(0, .2, 0)`` facing 90 degrees and ``middle_right``
      at ``(0, -.2, 0)`` facing -90 degrees, each the quadruped's hip / knee / ankle / toe chain
      with its joints, geoms, classes, tendons (``coupling_*`` equality-coupled, ``extend_*``,
      ``lift_*``) and three servos (``yaw_*``, ``lift_*``, ``extend_*``: dm_control's
      ``general`` actuators, gain 1000, bias ``0 -1000``, first-order filter 0.1 s);
    - eyes and egocentric camera 0.2 m further forward; sites ``hip_*``, ``knee_*``,
      ``ankle_*`` at each leg body's origin, with torque sensors there, force and torque
      sensors on all six toes, and a ``subtreelinvel`` sensor of the torso.

    Compiled: 147.3 kg, 26 bodies, 24 hinges (per leg ``yaw, pitch, knee, ankle``) and the free
    joint ``root``, 18 tendons, 6 equality constraints, 18 actuators; physics timestep 0.005 s,
    4 physics steps per action (control step ``dt`` = 0.02 s). Legs, in the order used
    everywhere below (:data:`LEGS`): ``front_left, front_right, back_right, back_left,
    middle_left, middle_right``.

    It is built the dm_control way: :class:`HexapodPhysics` (a ``dm_control.mujoco.Physics``
    with the suite quadruped's named accessors) and :class:`HexapodTask` (a
    ``dm_control.suite.base.Task``); :func:`load_dm_env` returns them as a dm_control
    ``control.Environment`` whose actions are in actuator units. :class:`HexapodEnv`, the
    Gymnasium env, steps the same physics with MuJoCo's raw ``mj_step`` calls as dm_control's
    ``legacy_step`` does (``mj_step2``, 3 x ``mj_step``, ``mj_step1``), so positions,
    velocities and the sensors computed from them (uprightness, velocimeter) are current, and
    acceleration-stage sensors (accelerometer, force and torque) those of the last physics step.
    Both read the observation through one :class:`HexapodReadout` and compute the reward with
    the task's one :meth:`HexapodTask.terms` (tested to give identical observations and
    rewards, and to equal a reading of dm_control's named accessors, the authors' code's way).

Action Space
    ``Box(-1, 1, (18,), float32)``: servo targets in actuator order, leg by leg ``yaw, lift,
    extend`` (index ``3 * leg + k``), rescaled linearly to each actuator's ``ctrlrange``
    (yaw ``[-1, 1]``, lift ``[-1, 1.1]``, extend ``[-.8, .8]``): ``a = low + (u + 1) (high -
    low) / 2``, as the authors' pfrl ``NormalizeActionSpace``. The action 0 is the middle of
    each range (lift 0.05). A mis-shaped or non-finite action raises ``ValueError``; a finite
    out-of-range one is clipped to ``[-1, 1]`` and counted in ``info["clipped_actions"]``.

Observation Space
    ``Box(float32, (112,))``, the suite quadruped's ``egocentric_state``, ``torso_velocity``,
    ``torso_upright``, ``imu`` and ``force_torque``, in this order:

    =========  ============================================================================
    index      value
    =========  ============================================================================
    0-23       hinge positions (rad): ``4*l + j``, j = yaw, pitch, knee, ankle (model order)
    24-47      hinge velocities (rad/s), same order
    48-65      actuator activations (the servos' filtered targets), ``48 + 3*l + k``
    66-68      velocimeter: torso linear velocity in the torso frame (m/s; x forward)
    69         uprightness: torso z axis dotted with world z (1 upright, -1 upside down)
    70-75      accelerometer (70-72, m/s^2) then gyro (73-75, rad/s), torso frame
    76-93      ``arcsinh`` of the toe forces (N), ``76 + 3*l + c`` in :data:`LEGS` order
    94-111     ``arcsinh`` of the toe torques (N m), legs in :data:`TOE_TORQUE_ORDER`
    =========  ============================================================================

    ``l`` is the leg's index in :data:`LEGS`; :data:`OBSERVATION_PARTS` names the slices.
    Bounds: uprightness ``[-1, 1]``, everything else the float32 range.

Rewards
    ``reward = forward + survive + energy``, the three terms in ``info["reward_terms"]``
    (they sum exactly to the reward):

    - ``forward = forward_reward_weight * v`` with ``v`` the velocimeter's x at the end of the
      step (m/s, ``info["x_velocity"]``): the authors' ``torso_velocity()[0]``;
    - ``survive``: ``survive_reward`` while uprightness >= ``upright_threshold`` (-0.8), 0 on
      the step it turns over;
    - ``energy = -alpha * sum_i a_i^2`` with ``a`` the rescaled (actuator-unit) action.

    With the default weights (1 and 1) this is the seed paper's ``v + s - alpha * sum(a^2)``.
    Standing still earns about 1000 per episode.

Forward Progress
    ``info["distance_m"]`` is the torso's horizontal displacement along its heading over the
    step (:func:`snn_bench.envs.walking.forward_progress`: the mean of the displacement's
    projections on the horizontal torso x axis at the step's start and end): the forward
    motion the reward pays for, integrated over the step and independent of yaw. Its episode
    sum is the ``d`` of the physical cost of transport and of :func:`walked`.

Cost of Transport
    Two per-episode figures, from the per-step ``info``:

    - the physical one, :func:`snn_bench.envs.cot.cost_of_transport`: ``sum_t P_t dt /
      (m g d)`` with ``P_t = info["power_w"]``, the servos' mechanical power ``sum_i
      |actuator_force_i * actuator_velocity_i|`` (W) at the end of the step;
    - the seed paper's, :func:`snn_bench.envs.cot.paper_cost_of_transport`, from the authors'
      code: ``sum_t E_t / (900 sum_t |v_t|)`` with ``E_t = info["paper_cot_energy"] = 0.001 *
      sum_j |tau_j| |qdot_j|`` over the 24 hinges (their ``get_energy()``), ``tau`` read from
      the torque sensors at the leg sites (yaw: the hip site's z component, pitch: the hip's
      y, knee: the knee's y, ankle: the ankle's z, as their code reads them; the ankle hinge
      turns about y, so its term is the authors' choice, kept), ``v_t`` the velocimeter x and
      900 N their constant weight (the model weighs 1445 N). It is on another scale than the
      physical CoT; Table 2 of the paper reports it.

Starting State
    The compiled pose (all hinges 0, servos at rest), turned about the vertical by a yaw drawn
    from ``U(0, 2 pi)`` with the env's ``np_random`` when ``random_initial_yaw`` (the default,
    as the paper), then dropped from the lowest height, on a 1 cm grid from 0, at which it
    touches nothing (dm_control's ``_find_non_contacting_height``). The authors' code draws the
    quaternion ``(w, 0, 0, -1)`` with ``w`` one component of a normalised ``randn(4)``, which
    puts the yaw between 90 and 270 degrees, not uniformly; this env draws it uniformly.

Episode End
    Terminated when turned over: uprightness below ``upright_threshold`` (-0.8, upside down).
    Truncated after 1000 steps (20 s) by the registration's ``max_episode_steps``. A physics
    blow-up (MuJoCo's bad position, velocity or acceleration warning, or a non-finite
    observation) truncates the step with ``info["sim_unstable"] = True``, zero reward and a
    finite observation; the next ``reset`` recovers. The env never raises on a blow-up.

Info
    ``power_w``, ``paper_cot_energy`` (see Cost of Transport); ``distance_m`` (see Forward
    Progress); ``x_velocity`` (the velocimeter x, m/s); ``total_mass_kg`` (147.3, also in the
    ``reset`` info); ``reward_terms`` (see Rewards); ``clipped_actions``; ``sim_unstable``.

Arguments
    ``gym.make("SnnBench/Hexapod-v0", alpha=0.8)``; every kwarg of :class:`HexapodEnv`:

    - ``alpha`` (float, default 0.0, in ``[0, 1]``): weight of the energy penalty;
    - ``upright_threshold`` (float, default -0.8, in ``[-1, 1)``): turned over below this;
    - ``random_initial_yaw`` (bool, default True): start facing a random direction;
    - ``forward_reward_weight`` (float, default 1.0, ``>= 0``): weight of the forward term;
    - ``survive_reward`` (float, default 1.0, ``>= 0``): reward per step while upright;
    - ``render_mode`` (``None`` or ``"rgb_array"``): frames from dm_control's ``x`` camera,
      which tracks the robot's centre of mass;
    - ``width``, ``height`` (int, default 640 x 480): size of rendered frames.

    A bad value or an unknown kwarg raises ``ValueError`` naming it.

Walked
    :func:`walked`: an episode walked when its summed ``distance_m`` is at least
    :data:`WALKED_MIN_DISTANCE_M` (1 m).

Version History
    v0: first release of this robot (2026-12). Until then ``SnnBench/Hexapod-v0`` was the
    torque-driven robot now registered as ``SnnBench/HexapodTorque-v0``.
"""

from __future__ import annotations

import copy
import functools
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from dm_control.rl import control
from dm_control.suite import common, quadruped
from gymnasium import spaces

from . import _walking_kernels as kernels
from ._common import action_array, env_name, non_finite_action_error
from .walking import (
    WALKED_MIN_DISTANCE_M,
    WalkerEnv,
    WalkerPhysics,
    WalkerReadout,
    WalkerTask,
    dm_environment,
    forward_progress,
    make_task,
    sensor_addresses,
    span,
    walked,
)

__all__ = ["WALKED_MIN_DISTANCE_M", "forward_progress", "walked"]

LEGS = ("front_left", "front_right", "back_right", "back_left", "middle_left", "middle_right")
"""The legs in model order: the quadruped's four, then the two middle legs."""
TOE_TORQUE_ORDER = (
    "middle_left",
    "middle_right",
    "front_left",
    "front_right",
    "back_right",
    "back_left",
)
"""The order of the toe torques in the observation (the authors' model's sensor order)."""
HINGES = tuple(f"{kind}_{leg}" for leg in LEGS for kind in ("yaw", "pitch", "knee", "ankle"))
ACTUATORS = tuple(f"{kind}_{leg}" for leg in LEGS for kind in ("yaw", "lift", "extend"))
N_SUBSTEPS = 4
"""Physics steps per action (0.005 s each)."""
OBS_SIZE = 112
JOINT_POSITIONS = slice(0, 24)
JOINT_VELOCITIES = slice(24, 48)
ACTIVATIONS = slice(48, 66)
TORSO_VELOCITY = slice(66, 69)
TORSO_UPRIGHT = slice(69, 70)
IMU = slice(70, 76)
"""Accelerometer (70-72) then gyro (73-75)."""
TOE_FORCES = slice(76, 94)
TOE_TORQUES = slice(94, 112)
OBSERVATION_PARTS = {
    "joint_positions": JOINT_POSITIONS,
    "joint_velocities": JOINT_VELOCITIES,
    "activations": ACTIVATIONS,
    "torso_velocity": TORSO_VELOCITY,
    "torso_upright": TORSO_UPRIGHT,
    "imu": IMU,
    "toe_forces": TOE_FORCES,
    "toe_torques": TOE_TORQUES,
}
"""The observation's named parts, in order (the module docstring's table); the dm_control
task's observation dict has these keys."""
REWARD_TERMS = ("forward", "survive", "energy")
PAPER_COT_SCALE = 0.001
"""The factor of the authors' per-step CoT energy, ``0.001 * sum_j |tau_j| |qdot_j|``."""
PAPER_COT_TORQUES = {
    "yaw": ("hip", 2),
    "pitch": ("hip", 1),
    "knee": ("knee", 1),
    "ankle": ("ankle", 2),
}
"""Per hinge kind, the leg site whose torque sensor the authors' CoT reads and the component."""
_MIDDLE_LEGS = {"middle_left": (".0 .2 0", "0 0 90"), "middle_right": (".0 -.2 0", "0 0 -90")}
_HIPS = {
    "front_left": ".3 .2 0",
    "front_right": ".3 -.2 0",
    "back_right": "-.3 -.2 0",
    "back_left": "-.3 .2 0",
}
_EYES_FORWARD_M = 0.2
_NAME = "Hexapod-v0"
_OWNER = "hexapod model"
_FLOAT32_MAX = float(np.finfo(np.float32).max)
_MAX_DROP_TRIES = 10_000


@functools.cache
def model_xml() -> str:
    """The hexapod's MJCF, built from the installed dm-control's ``suite/quadruped.xml``.

    Its ``<include>`` files are dm_control's ``suite.common.ASSETS``; the module docstring lists
    every change from the quadruped. Cached: the same string for every env.
    """
    root = ET.fromstring(quadruped.make_model(walls_and_ball=False))
    torso = _find(root, ".//body[@name='torso']")
    torso_geom = _find(torso, "geom[@name='torso']")
    torso_geom.set("size", ".45 .35 .2")
    torso_geom.set("density", "670")
    _find(torso, "site[@name='torso_touch']").set("size", ".27 .27 .27")
    for leg, pos in _HIPS.items():
        _find(torso, f"body[@name='hip_{leg}']").set("pos", pos)
    _move_forward(_find(torso, "camera[@name='egocentric']"), "pos")
    for side in ("l", "r"):
        _move_forward(_find(torso, f"geom[@name='eye_{side}']"), "fromto")
        _move_forward(_find(torso, f"site[@name='pupil_{side}']"), "pos")
    template = _find(torso, "body[@name='hip_front_left']")
    for leg, (pos, euler) in _MIDDLE_LEGS.items():
        hip = _renamed(template, leg)
        hip.set("pos", pos)
        hip.set("euler", euler)
        torso.append(hip)
    for leg in LEGS:
        for part in ("hip", "knee", "ankle"):
            body = _find(torso, f".//body[@name='{part}_{leg}']")
            body.append(ET.Element("site", name=f"{part}_{leg}", size=".02", group="4"))
    for section in ("tendon", "equality", "actuator"):
        element = _find(root, section)
        front_left = [c for c in element if "front_left" in c.get("name", "")]
        for leg in _MIDDLE_LEGS:
            element.extend(_renamed(child, leg) for child in front_left)
    _add_sensors(_find(root, "sensor"))
    return ET.tostring(root, encoding="unicode")


def _find(element: ET.Element, path: str) -> ET.Element:
    found = element.find(path)
    if found is None:
        raise ValueError(f"dm_control's quadruped.xml has no {path}: a changed dm-control?")
    return found


def _move_forward(element: ET.Element, attribute: str) -> None:
    """Add :data:`_EYES_FORWARD_M` to every x of ``attribute`` (``pos`` or ``fromto``)."""
    values = [float(v) for v in element.get(attribute, "").split()]
    for i in range(0, len(values), 3):
        values[i] += _EYES_FORWARD_M
    element.set(attribute, " ".join(f"{v:g}" for v in values))


def _renamed(element: ET.Element, leg: str) -> ET.Element:
    """A deep copy of a front-left element with every ``front_left`` in its attributes
    (names, joint, tendon and site references) replaced by ``leg``."""
    clone = copy.deepcopy(element)
    for node in clone.iter():
        for key, value in node.attrib.items():
            node.set(key, value.replace("front_left", leg))
    return clone


def _add_sensors(sensors: ET.Element) -> None:
    """Toe force sensors in :data:`LEGS` order then toe torques in :data:`TOE_TORQUE_ORDER`,
    the leg-site torque sensors and the torso's ``subtreelinvel``."""
    children = list(sensors)
    first_torque = next(
        i for i, c in enumerate(children) if c.get("name") == "torque_toe_front_left"
    )
    new = [ET.Element("force", name=f"force_toe_{leg}", site=f"toe_{leg}") for leg in _MIDDLE_LEGS]
    new += [
        ET.Element("torque", name=f"torque_toe_{leg}", site=f"toe_{leg}") for leg in _MIDDLE_LEGS
    ]
    for i, element in enumerate(new):
        sensors.insert(first_torque + i, element)
    for leg in LEGS:
        for part in ("hip", "knee", "ankle"):
            sensors.append(ET.Element("torque", name=f"torque_{part}_{leg}", site=f"{part}_{leg}"))
    sensors.append(ET.Element("subtreelinvel", name="torso_subtreelinvel", body="torso"))


class HexapodReadout(WalkerReadout):
    """What a step of the hexapod reads from MuJoCo: observation, torso pose, velocity, power,
    the paper's CoT energy, blow-up.

    The one definition :class:`HexapodTask` (dm_control) and :class:`HexapodEnv` (Gymnasium)
    both use, built once per ``MjData`` from views into it: an observation plan and the index
    arrays of the compiled reads (:mod:`._walking_kernels`).

    Args:
        model: the hexapod's ``mujoco.MjModel`` (:func:`model_xml`).
        data: an ``MjData`` of it, read live.

    Raises:
        ValueError: the model's joints or sensors are not laid out as the observation needs.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        hinge_ids = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
        names = tuple(model.joint(int(j)).name for j in hinge_ids)
        if names != HINGES:
            raise ValueError(f"{_OWNER}: hinges {names}, expected {HINGES}")
        dofs = [int(model.jnt_dofadr[j]) for j in hinge_ids]
        self._bind_torso(model, data)
        toe_names = [f"force_toe_{leg}" for leg in LEGS]
        toe_names += [f"torque_toe_{leg}" for leg in TOE_TORQUE_ORDER]
        velocimeter = span(sensor_addresses(model, ["velocimeter"]), _OWNER)
        self._velocimeter = data.sensordata[velocimeter]
        sensors = kernels.SENSORDATA
        parts = (
            (kernels.QPOS, span([int(model.jnt_qposadr[j]) for j in hinge_ids], _OWNER), 0),
            (kernels.QVEL, span(dofs, _OWNER), 0),
            (kernels.ACT, slice(0, model.na), 0),
            (sensors, velocimeter, 0),
            (kernels.XMAT, slice(8, 9), 0),
            (sensors, span(sensor_addresses(model, ["imu_accel", "imu_gyro"]), _OWNER), 0),
            (sensors, span(sensor_addresses(model, toe_names), _OWNER), 1),
        )
        sizes = [part.stop - part.start for _, part, _ in parts]
        layout = (*list(OBSERVATION_PARTS.values())[:6], slice(TOE_FORCES.start, TOE_TORQUES.stop))
        expected = [part.stop - part.start for part in layout]
        if sizes != expected:
            raise ValueError(f"{_OWNER}: observation parts of sizes {sizes}, not {expected}")
        self._plan = np.array(
            [(source, part.start, part.stop - part.start, asinh) for source, part, asinh in parts],
            dtype=np.int64,
        )
        torques = [
            sensor_addresses(model, [f"torque_{site}_{leg}"])[component]
            for leg in LEGS
            for site, component in PAPER_COT_TORQUES.values()
        ]
        self._sources = (data.qpos, data.qvel, data.act, data.sensordata, self._xmat)
        self.start = np.empty(kernels.POSE_SIZE)
        """The torso pose before the step, written by :meth:`set_ctrl`."""
        self._ctrl_args = (data.ctrl, self._xpos, self._xmat, self.start)
        self.out = np.empty(kernels.N_OUT)
        """The scalars of the last :meth:`read_step` (indexed by ``_walking_kernels.DISTANCE``
        ...)."""
        self._step_args = (
            self._plan,
            *self._sources[:4],
            self._xpos,
            self._xmat,
            self._actuator_force,
            self._actuator_velocity,
            data.ctrl,
            self._bad_state_warnings,
            np.array(torques, dtype=np.int64),
            np.array(dofs, dtype=np.int64),
            self.start,
        )

    def set_ctrl(self, action, low, high, mid, half) -> int:
        """Write ``data.ctrl = mid + half * clip(action, low, high)`` and the torso pose into
        :attr:`start`; the number of clipped elements, or -1 (nothing written) for a
        non-finite action (:func:`._walking_kernels.set_ctrl`)."""
        return kernels.set_ctrl(action, low, high, mid, half, *self._ctrl_args)

    def observation(self) -> np.ndarray:
        """The 112 observation values (float32, a new array), as the module docstring lists."""
        obs = np.empty(OBS_SIZE, dtype=np.float32)
        kernels.fill_observation(self._plan, *self._sources, obs)
        return obs

    def read_step(self) -> tuple[np.ndarray, bool]:
        """``(observation, blew_up)`` after a step's physics; unless it blew up, :attr:`out`
        holds the step's forward progress from :attr:`start`, uprightness, power (W), the
        paper's CoT energy before its :data:`PAPER_COT_SCALE` (module docstring, Cost of
        Transport) and ``sum ctrl^2`` (:func:`._walking_kernels.read_step`, which also clears
        the bad-state warnings)."""
        obs = np.empty(OBS_SIZE, dtype=np.float32)
        return obs, kernels.read_step(*self._step_args, obs, self.out)

    def forward_velocity(self) -> float:
        """The velocimeter's x: the torso's forward velocity in its own frame (m/s)."""
        return float(self._velocimeter[0])


class HexapodPhysics(WalkerPhysics):
    """The hexapod's MuJoCo physics with the suite quadruped's accessors; ``readout`` is its
    :class:`HexapodReadout`."""

    readout_class = HexapodReadout
    readout: HexapodReadout

    @classmethod
    def build(cls) -> HexapodPhysics:
        """The physics of :func:`model_xml`."""
        return cls.from_xml_string(model_xml(), assets=common.ASSETS)

    def torso_velocity(self) -> np.ndarray:
        """The velocimeter: torso linear velocity in the torso frame (m/s)."""
        return self.named.data.sensordata["velocimeter"].copy()


class HexapodTask(WalkerTask):
    """Walk forward: reward ``w_f * v + s - alpha * sum(a^2)``; the episode ends upside down.

    ``v`` is the velocimeter's x after the step; ``a`` the control in actuator units.

    Args:
        alpha: energy-penalty weight, in ``[0, 1]``.
        upright_threshold: turned over below this uprightness, in ``[-1, 1)``.
        random_initial_yaw: start facing a yaw drawn from ``U(0, 2 pi)``.
        forward_reward_weight: weight of the forward velocity in the reward, ``>= 0``.
        survive_reward: reward per step while upright, ``>= 0``.
        random: as for ``base.Task`` (a ``RandomState``, a seed or ``None``).

    Raises:
        ValueError: a kwarg is not a number in its range.
    """

    name = _NAME
    observation_parts = OBSERVATION_PARTS

    def __init__(
        self,
        alpha: float = 0.0,
        upright_threshold: float = -0.8,
        random_initial_yaw: bool = True,
        forward_reward_weight: float = 1.0,
        survive_reward: float = 1.0,
        random=None,
    ):
        super().__init__(
            alpha,
            upright_threshold,
            random_initial_yaw,
            forward_reward_weight,
            survive_reward,
            random,
        )

    def initialize_pose(self, physics: HexapodPhysics, rng) -> None:
        """Reset ``physics`` to the compiled pose, turned by a yaw drawn from ``U(0, 2 pi)``
        from ``rng`` (a NumPy ``Generator`` or ``RandomState``) when ``random_initial_yaw``,
        at the lowest non-contacting height on a 1 cm grid; leaves the physics forwarded.

        Raises:
            RuntimeError: no such height within 100 m (a broken model).
        """
        yaw = rng.uniform(0.0, 2.0 * math.pi) if self.random_initial_yaw else 0.0
        quaternion = (math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw))
        model, data = physics.model.ptr, physics.data.ptr
        for attempt in range(_MAX_DROP_TRIES):
            mujoco.mj_resetData(model, data)
            data.qpos[0:3] = 0.0, 0.0, 0.01 * attempt
            data.qpos[3:7] = quaternion
            mujoco.mj_forward(model, data)
            if data.ncon == 0:
                return
        raise RuntimeError(f"{_NAME}: no non-contacting start height found")

    def reward_terms(self, physics: HexapodPhysics) -> dict[str, float]:
        """:meth:`terms` of the step ``physics`` has just made."""
        readout = physics.readout
        turned_over = self.is_fallen(readout.upright())
        ctrl_squared = kernels.squared_sum(physics.data.ctrl)
        return self.terms(readout.forward_velocity(), turned_over, ctrl_squared)


def load_dm_env(random=None, **task_kwargs) -> control.Environment:
    """The task as a dm_control ``control.Environment`` (dm_env API, 1000 steps of 0.02 s,
    actions in actuator units).

    ``random`` and ``task_kwargs`` are :class:`HexapodTask`'s. dm_control raises
    ``PhysicsError`` on a blow-up; :class:`HexapodEnv` truncates instead.
    """
    return dm_environment(HexapodPhysics.build(), _task(task_kwargs, random), N_SUBSTEPS)


class HexapodEnv(WalkerEnv):
    """``SnnBench/Hexapod-v0``; the module docstring is the spec."""

    name = _NAME
    camera = "x"

    def __init__(
        self,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        **task_kwargs,
    ):
        """``task_kwargs``: :class:`HexapodTask`'s (``alpha`` ... ``survive_reward``, module
        docstring, Arguments)."""
        self.task = _task(task_kwargs)
        super().__init__(HexapodPhysics.build(), render_mode, width, height)
        low, high = self.physics.model.actuator_ctrlrange.T.copy()
        self._ctrl_mid, self._ctrl_half = 0.5 * (high + low), 0.5 * (high - low)
        self.action_space = spaces.Box(-1.0, 1.0, (len(ACTUATORS),), np.float32)
        self._low, self._high = self.action_space.low, self.action_space.high
        bound = np.full(OBS_SIZE, _FLOAT32_MAX, dtype=np.float32)
        bound[TORSO_UPRIGHT] = 1.0
        self.observation_space = spaces.Box(-bound, bound, dtype=np.float32)

    def to_ctrl(self, action: np.ndarray) -> np.ndarray:
        """An action in ``[-1, 1]`` rescaled to the actuators' ``ctrlrange`` (Action Space)."""
        return self._ctrl_mid + self._ctrl_half * np.asarray(action, dtype=np.float64)

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.task.initialize_pose(self.physics, self.np_random)
        return self._readout.observation(), {"total_mass_kg": self._total_mass}

    def step(self, action) -> tuple[np.ndarray, float, bool, bool, dict]:
        name = env_name(self)
        action = action_array(name, action, self.action_space)
        model, data, readout = self._model, self._data, self._readout
        n_clipped = readout.set_ctrl(action, self._low, self._high, self._ctrl_mid, self._ctrl_half)
        if n_clipped < 0:
            raise non_finite_action_error(name, action)
        mujoco.mj_step2(model, data)
        mujoco.mj_step(model, data, N_SUBSTEPS - 1)
        mujoco.mj_step1(model, data)
        obs, unstable = readout.read_step()
        if unstable:
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
            terminated = False
            distance = velocity = power = paper_energy = 0.0
            terms = dict.fromkeys(REWARD_TERMS, 0.0)
        else:
            out = readout.out
            distance, power = float(out[kernels.DISTANCE]), float(out[kernels.POWER])
            paper_energy = PAPER_COT_SCALE * float(out[kernels.PAPER_ENERGY])
            velocity = readout.forward_velocity()
            terminated = self.task.is_fallen(float(out[kernels.UPRIGHT]))
            terms = self.task.terms(velocity, terminated, float(out[kernels.CTRL_SQUARED]))
        info = {
            "power_w": power,
            "paper_cot_energy": paper_energy,
            "x_velocity": velocity,
            "distance_m": distance,
            "total_mass_kg": self._total_mass,
            "reward_terms": terms,
            "clipped_actions": n_clipped,
            "sim_unstable": unstable,
        }
        return obs, sum(terms.values()), terminated, unstable, info


def _task(kwargs: dict, random=None) -> HexapodTask:
    """:class:`HexapodTask` from env kwargs; an unknown kwarg is a ``ValueError`` naming it."""
    return make_task(HexapodTask, kwargs, random, _NAME)
