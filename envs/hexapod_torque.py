"""Hexapod walking with an energy penalty: ``SnnBench/HexapodTorque-v0``.

The paper's prose version of the seed paper's hexapod; ``SnnBench/Hexapod-v0``
(:mod:`.hexapod`) is the robot the authors' code trains. Until 2026-12 this robot was
``SnnBench/Hexapod-v0``; the leaderboard rows measured on it carry this id.

Description
    A six-legged robot learns to walk forward (along its own heading) on flat ground while paying
    ``alpha * sum(a^2)`` for its actions: the task of Naya et al., "Spiking Neural Network
    Discovers Energy-Efficient Hexapod Motion in Deep Reinforcement Learning", IEEE Access 9,
    150345-150354, 2021 (doi:10.1109/ACCESS.2021.3126311), who built their hexapod in dm_control
    and swept ``alpha`` over 0.0, 0.2, 0.4, 0.6, 0.8 and 1.0. A large ``alpha`` makes standing
    still, with zero torque, a local optimum worth about 1000 per episode (the paper's
    "stopped" line); the benchmark asks which agents still walk, and at what cost of transport
    (:func:`snn_bench.envs.cot.cost_of_transport`).

    The model is ``assets/hexapod_torque.xml`` (this project's own): a 0.6 x 0.24 x 0.08 m torso and
    six legs, 3.9 kg in all. Legs, in the order used everywhere below: ``lf, lm, lr, rf, rm,
    rr`` (left front, left middle, left rear, then right). Each leg has a 2-DoF shoulder
    (``yaw``: + moves the foot forward; ``pitch``: + presses the foot down), a 1-DoF ``elbow``
    (+ moves the foot inward) and a passive ``wrist``, a sprung slide along the shin (+ retracts
    the foot; 800 N/m). The hinges are springs of 40 N m/rad about the standing pose, so zero
    torque stands. 24 leg joints, 18 torque motors (the hinges), physics timestep 0.005 s, 4
    physics steps per action (control step ``dt`` = 0.02 s).

    It is built the dm_control way: :class:`HexapodTorquePhysics` (a
    ``dm_control.mujoco.Physics``) and :class:`HexapodTorqueTask` (a
    ``dm_control.suite.base.Task``); :func:`load_dm_env` returns them as a dm_control
    ``control.Environment``. :class:`HexapodTorqueEnv`, the Gymnasium env, steps the same
    physics with MuJoCo's raw ``mj_step`` calls. Both read the observation, the torso pose and
    the power through the physics' one :class:`HexapodTorqueReadout` and compute the reward
    with the task's one :meth:`HexapodTorqueTask.terms` (tested to give identical observations and
    rewards). The observation's parts are named slices (:data:`OBSERVATION_PARTS`). Like
    dm_control (``legacy_step``), a step ends with ``mj_step1``, so positions, velocities and
    the quantities derived from them (uprightness, velocimeter, gyro, actuator velocities) are
    current; acceleration-stage sensors (accelerometer, toe force and torque) are those of the
    last physics step.

Action Space
    ``Box(-1, 1, (18,), float32)``: motor commands in actuator order, leg by leg ``yaw, pitch,
    elbow`` (index ``3 * leg + k``), each times its gear, 6 N m, is the joint torque. A
    mis-shaped or non-finite action raises ``ValueError``; a finite out-of-range one is clipped
    and counted in ``info["clipped_actions"]``.

Observation Space
    ``Box(float32, (112,))``, in this order (``l`` = leg index 0..5 in the order above):

    =========  ============================================================================
    index      value
    =========  ============================================================================
    0-23       joint positions: ``4*l + j`` with j = yaw, pitch, elbow (rad), wrist (m);
               0 is the standing pose
    24-47      joint velocities, same order (rad/s, m/s)
    48-65      motor torques on the joints: ``48 + 3*l + k``, k = yaw, pitch, elbow (N m)
    66-68      torso linear velocity in the torso frame: x forward, y left, z up (m/s)
    69         uprightness: torso z axis dotted with world z (1 upright, -1 upside down)
    70-72      gyro: torso angular velocity in the torso frame (rad/s)
    73-75      accelerometer in the torso frame (m/s^2; about +9.81 in z at rest)
    76-93      ``arcsinh`` of the toe force (N): ``76 + 3*l + c``, c = x, y, z
    94-111     ``arcsinh`` of the toe torque (N m): ``94 + 3*l + c``
    =========  ============================================================================

    Toe force and torque are MuJoCo's force/torque sensors at the toe site: the interaction
    between the foot and the shin, in the foot frame (x away from the torso, z up the shin;
    standing still, the six z forces sum to minus the weight the shins carry, about -35.9 N).
    Bounds: uprightness ``[-1, 1]``, torques ``[-6, 6]``, everything else the float32 range.

Rewards
    ``reward = forward + survive + energy``, the three terms in ``info["reward_terms"]``
    (they sum exactly to the reward), weighted as Gymnasium's ``Ant-v5`` weights its terms:

    - ``forward = forward_reward_weight * v`` with ``v`` the torso's forward progress this
      step (see Forward Progress) divided by the control step, m/s (``info["x_velocity"]``);
    - ``survive``: ``survive_reward`` while not fallen, 0 on the step it falls;
    - ``energy = -alpha * sum_i a_i^2`` with ``a`` the clipped action.

    With the default weights (1 and 1) this is the seed paper's ``v + s - alpha * sum(a^2)``.

Forward Progress
    One definition serves the reward's ``forward`` term, ``info["distance_m"]``,
    ``info["x_velocity"]``, the cost of transport and :func:`walked`: the torso's horizontal
    displacement along its own heading. The heading is the horizontal projection of the torso's
    x axis (the direction its head points, whatever the yaw). With ``d`` the torso's horizontal
    displacement over the step and ``h0``, ``h1`` the unit headings at its start and end, the
    step's progress is ``(d . h0 + d . h1) / 2`` (m): positive walking head first, negative
    walking backwards, about 0 sideways or turning on the spot, and the same for a gait facing
    any direction. A heading whose horizontal projection is shorter than 1e-6 (torso x axis
    vertical, a fallen robot) counts 0 in that mean. This is the per-step integral of the
    torso-frame forward velocity that the seed paper rewards, made yaw-independent for
    distance and CoT too (a robot that turns round and walks towards world -x still walks
    forward).

Starting State
    Standing pose (toes touching the floor, torso level at 0.17 m; the wrist springs then
    settle by about 1 cm), with the 18 hinge angles (rad) and angular velocities (rad/s) each
    drawn from ``U(-reset_noise_scale, reset_noise_scale)`` with the env's ``np_random``;
    facing world +x, or with ``random_initial_yaw=True`` turned about the vertical by a yaw drawn
    from ``U(0, 2 pi)`` after the hinges (as the seed paper starts its episodes).

Episode End
    Terminated when fallen: uprightness below ``upright_threshold``. Truncated after 1000
    steps (20 s) by the registration's ``max_episode_steps``. A physics blow-up (MuJoCo's bad
    position, velocity or acceleration warning, or a non-finite observation) truncates the
    step with ``info["sim_unstable"] = True``, zero reward and a finite observation; the next
    ``reset`` recovers. The env never raises on a blow-up.

Info
    ``power_w``: ``sum_i |actuator_force_i * actuator_velocity_i|`` at the end of the step (W);
    ``distance_m``: the torso's forward progress this step (m, see Forward Progress; its sum
    over an episode is the ``d`` of the cost of transport and of :func:`walked`);
    ``x_velocity``: ``distance_m / dt``, the mean forward velocity over the step (m/s; the
    reward's ``forward`` term); ``total_mass_kg``: 3.9
    (also in the ``reset`` info); ``reward_terms``: see Rewards; ``clipped_actions``: action
    elements clipped this step; ``sim_unstable``: see Episode End.

Arguments
    ``gym.make("SnnBench/HexapodTorque-v0", alpha=0.8)``; every kwarg of :class:`HexapodTorqueEnv`:

    - ``alpha`` (float, default 0.0, in ``[0, 1]``): weight of the energy penalty;
    - ``upright_threshold`` (float, default 0.5, in ``[-1, 1)``): fallen below this
      uprightness (0.5: the torso tilted more than 60 degrees);
    - ``reset_noise_scale`` (float, default 0.05, ``>= 0``): starting-state jitter;
    - ``random_initial_yaw`` (bool, default False): start each episode facing a random
      direction (see Starting State);
    - ``forward_reward_weight`` (float, default 1.0, ``>= 0``): weight of the forward term;
    - ``survive_reward`` (float, default 1.0, ``>= 0``): reward per step while not fallen;
    - ``render_mode`` (``None`` or ``"rgb_array"``): frames from a camera that tracks the robot;
    - ``width``, ``height`` (int, default 640 x 480): size of rendered frames.

    A bad value or an unknown kwarg raises ``ValueError`` naming it.

Walked
    :func:`walked` is the rule for "this episode walked": a forward-progress sum of at least
    :data:`WALKED_MIN_DISTANCE_M`.

Version History
    v0: first release (as ``SnnBench/Hexapod-v0``; renamed 2026-12, unchanged).
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
from dm_control.rl import control
from gymnasium import spaces

from ._common import (
    check_number,
    env_name,
    validate_action,
)
from .walking import (
    WALKED_MIN_DISTANCE_M,
    Pose,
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

MODEL_PATH = Path(__file__).with_name("assets") / "hexapod_torque.xml"
LEGS = ("lf", "lm", "lr", "rf", "rm", "rr")
ACTUATED_JOINTS = tuple(f"{kind}_{leg}" for leg in LEGS for kind in ("yaw", "pitch", "elbow"))
LEG_JOINTS = tuple(f"{kind}_{leg}" for leg in LEGS for kind in ("yaw", "pitch", "elbow", "wrist"))
N_SUBSTEPS = 4
"""Physics steps per action (0.005 s each)."""
OBS_SIZE = 112
JOINT_POSITIONS = slice(0, 24)
JOINT_VELOCITIES = slice(24, 48)
ACTUATOR_TORQUES = slice(48, 66)
TORSO_VELOCITY = slice(66, 69)
TORSO_UPRIGHT = slice(69, 70)
IMU = slice(70, 76)
"""Gyro (70-72) then accelerometer (73-75)."""
TOE_FORCES = slice(76, 94)
TOE_TORQUES = slice(94, 112)
OBSERVATION_PARTS = {
    "joint_positions": JOINT_POSITIONS,
    "joint_velocities": JOINT_VELOCITIES,
    "actuator_torques": ACTUATOR_TORQUES,
    "torso_velocity": TORSO_VELOCITY,
    "torso_upright": TORSO_UPRIGHT,
    "imu": IMU,
    "toe_forces": TOE_FORCES,
    "toe_torques": TOE_TORQUES,
}
"""The observation's named parts, in order (the module docstring's table); the dm_control
task's observation dict has these keys."""
REWARD_TERMS = ("forward", "survive", "energy")
_NAME = "HexapodTorque-v0"
_OWNER = "hexapod_torque.xml"
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class HexapodTorqueReadout(WalkerReadout):
    """What a step of the hexapod reads from MuJoCo: observation, torso pose, power, blow-up.

    The one definition :class:`HexapodTorqueTask` (dm_control) and :class:`HexapodTorqueEnv`
    (Gymnasium) both use, built once per ``MjData`` from views into it and preallocated
    buffers, so each read is a few NumPy calls on memory MuJoCo has already written.

    Args:
        model: the hexapod's ``mujoco.MjModel`` (``assets/hexapod_torque.xml``).
        data: an ``MjData`` of it, read live.

    Raises:
        ValueError: the model's joints or sensors are not laid out as the observation needs.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        joints = [model.joint(name) for name in LEG_JOINTS]
        self._bind_torso(model, data)
        leg_dofs = span([j.dofadr[0] for j in joints], _OWNER)
        motor_dofs = [model.joint(name).dofadr[0] for name in ACTUATED_JOINTS]
        if motor_dofs != [leg_dofs.start + 4 * (i // 3) + i % 3 for i in range(len(motor_dofs))]:
            raise ValueError(f"hexapod_torque.xml: motor dofs {motor_dofs} are not 3 of 4 per leg")
        # The motors' joint torques: a strided (leg, yaw/pitch/elbow) view, flattened in order.
        motor_torques = data.qfrc_actuator[leg_dofs].reshape(len(LEGS), 4)[:, :3]
        toe_names = [f"toe_{kind}_{leg}" for kind in ("force", "torque") for leg in LEGS]
        toes = span(sensor_addresses(model, toe_names), _OWNER)
        self._toe_sensors = data.sensordata[toes]
        self._toes = np.empty(self._toe_sensors.size)
        self._parts = (
            data.qpos[span([j.qposadr[0] for j in joints], _OWNER)],
            data.qvel[leg_dofs],
            motor_torques,
            data.sensordata[span(sensor_addresses(model, ["torso_velocimeter"]), _OWNER)],
            self._upright,
            data.sensordata[
                span(sensor_addresses(model, ["torso_gyro", "torso_accelerometer"]), _OWNER)
            ],
            self._toes,
        )
        sizes = [part.size for part in self._parts]
        layout = (*list(OBSERVATION_PARTS.values())[:6], slice(TOE_FORCES.start, TOE_TORQUES.stop))
        expected = [part.stop - part.start for part in layout]
        if sizes != expected:
            raise ValueError(
                f"hexapod_torque.xml: observation parts of sizes {sizes}, not {expected}"
            )

    def observation(self) -> np.ndarray:
        """The 112 observation values (float32, a new array), as the module docstring lists."""
        np.arcsinh(self._toe_sensors, out=self._toes)
        return np.concatenate(self._parts, axis=None, dtype=np.float32)


class HexapodTorquePhysics(WalkerPhysics):
    """The hexapod's MuJoCo physics; ``readout`` is its :class:`HexapodTorqueReadout`."""

    readout_class = HexapodTorqueReadout
    readout: HexapodTorqueReadout


class HexapodTorqueTask(WalkerTask):
    """Walk forward: reward ``w_f * v + s - alpha * sum(a^2)``; the episode ends when it falls.

    ``v`` is the step's :func:`forward_progress` over the control step, from the torso pose
    recorded in :meth:`before_step`.

    Args:
        alpha: energy-penalty weight, in ``[0, 1]``.
        upright_threshold: fallen below this uprightness, in ``[-1, 1)``.
        reset_noise_scale: half-width of the uniform jitter of the starting hinges, ``>= 0``.
        random_initial_yaw: start facing a yaw drawn from ``U(0, 2 pi)``.
        forward_reward_weight: weight of the forward velocity in the reward, ``>= 0``.
        survive_reward: reward per step while not fallen, ``>= 0``.
        random: as for ``base.Task`` (a ``RandomState``, a seed or ``None``).

    Raises:
        ValueError: a kwarg is not a number in its range.
    """

    name = _NAME
    observation_parts = OBSERVATION_PARTS

    def __init__(
        self,
        alpha: float = 0.0,
        upright_threshold: float = 0.5,
        reset_noise_scale: float = 0.05,
        random_initial_yaw: bool = False,
        forward_reward_weight: float = 1.0,
        survive_reward: float = 1.0,
        random=None,
    ):
        self.reset_noise_scale = check_number(
            "reset_noise_scale", reset_noise_scale, 0.0, owner=_NAME
        )
        self._start_pose: Pose = (0.0, 0.0, 1.0, 0.0)
        super().__init__(
            alpha,
            upright_threshold,
            random_initial_yaw,
            forward_reward_weight,
            survive_reward,
            random,
        )

    def initialize_pose(self, physics: HexapodTorquePhysics, rng) -> None:
        """Jitter the hinges of the standing pose (qpos0) by ``U(-scale, scale)`` from ``rng``,
        then, with ``random_initial_yaw``, turn the torso by a yaw drawn from ``U(0, 2 pi)``.

        ``rng`` is a NumPy ``Generator`` or ``RandomState``; call inside
        ``physics.reset_context()``.
        """
        hinges = list(ACTUATED_JOINTS)
        scale = self.reset_noise_scale
        physics.named.data.qpos[hinges] = rng.uniform(-scale, scale, len(hinges))
        physics.named.data.qvel[hinges] = rng.uniform(-scale, scale, len(hinges))
        if self.random_initial_yaw:
            half = 0.5 * rng.uniform(0.0, 2.0 * math.pi)
            physics.named.data.qpos["root"][3:7] = [math.cos(half), 0.0, 0.0, math.sin(half)]

    def before_step(self, action, physics: HexapodTorquePhysics) -> None:
        """Apply ``action`` and record the torso's pose, from which the step's progress counts."""
        self._start_pose = physics.readout.pose()
        super().before_step(action, physics)

    def reward_terms(self, physics: HexapodTorquePhysics) -> dict[str, float]:
        """:meth:`terms` of the step ``physics`` has just made."""
        progress = forward_progress(self._start_pose, physics.readout.pose())
        velocity = progress / (physics.timestep() * N_SUBSTEPS)
        fallen = self.is_fallen(physics.readout.upright())
        return self.terms(velocity, fallen, float(physics.data.ctrl.dot(physics.data.ctrl)))


def load_dm_env(random=None, **task_kwargs) -> control.Environment:
    """The task as a dm_control ``control.Environment`` (dm_env API, 1000 steps of 0.02 s).

    ``random`` and ``task_kwargs`` are :class:`HexapodTorqueTask`'s. dm_control raises
    ``PhysicsError`` on a blow-up; :class:`HexapodTorqueEnv` truncates instead.
    """
    return dm_environment(
        HexapodTorquePhysics.from_xml_path(str(MODEL_PATH)), _task(task_kwargs, random), N_SUBSTEPS
    )


class HexapodTorqueEnv(WalkerEnv):
    """``SnnBench/HexapodTorque-v0``; the module docstring is the spec."""

    name = _NAME
    camera = "track"

    def __init__(
        self,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        **task_kwargs,
    ):
        """``task_kwargs``: :class:`HexapodTorqueTask`'s (``alpha`` ... ``survive_reward``, module
        docstring, Arguments)."""
        self.task = _task(task_kwargs)
        super().__init__(
            HexapodTorquePhysics.from_xml_path(str(MODEL_PATH)), render_mode, width, height
        )
        gear = self.physics.model.actuator_gear[:, 0]
        self.action_space = spaces.Box(-1.0, 1.0, (len(ACTUATED_JOINTS),), np.float32)
        high = np.full(OBS_SIZE, _FLOAT32_MAX, dtype=np.float32)
        high[ACTUATOR_TORQUES] = gear
        high[TORSO_UPRIGHT] = 1.0
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        with self.physics.reset_context():
            self.task.initialize_pose(self.physics, self.np_random)
        return self._readout.observation(), {"total_mass_kg": self._total_mass}

    def step(self, action) -> tuple[np.ndarray, float, bool, bool, dict]:
        action, n_clipped = validate_action(env_name(self), action, self.action_space)
        model, data, readout, ctrl = self._model, self._data, self._readout, self._ctrl
        start = readout.pose()
        ctrl[:] = action
        mujoco.mj_step2(model, data)
        mujoco.mj_step(model, data, N_SUBSTEPS - 1)
        mujoco.mj_step1(model, data)
        obs = readout.observation()
        unstable = readout.blew_up(obs)
        if unstable:
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
            terminated = False
            distance = velocity = power = 0.0
            terms = dict.fromkeys(REWARD_TERMS, 0.0)
        else:
            distance = forward_progress(start, readout.pose())
            velocity = distance / (self._opt.timestep * N_SUBSTEPS)
            terminated = self.task.is_fallen(readout.upright())
            terms = self.task.terms(velocity, terminated, float(ctrl.dot(ctrl)))
            power = readout.power()
        info = {
            "power_w": power,
            "x_velocity": velocity,
            "distance_m": distance,
            "total_mass_kg": self._total_mass,
            "reward_terms": terms,
            "clipped_actions": n_clipped,
            "sim_unstable": unstable,
        }
        return obs, sum(terms.values()), terminated, unstable, info


def _task(kwargs: dict, random=None) -> HexapodTorqueTask:
    """:class:`HexapodTorqueTask` from env kwargs (an unknown kwarg is a ``ValueError``)."""
    return make_task(HexapodTorqueTask, kwargs, random, _NAME)
