"""MuJoCo locomotion, the PopSAN tasks: ``SnnBench/HalfCheetah-v0``, ``Hopper-v0``,
``Walker2d-v0`` and ``Ant-v0``.

Description
    Gymnasium's own v5 environments, unchanged in dynamics, reward and termination, wrapped by
    :class:`LocomotionInfo` so that the harness can score cost of transport on them like on the
    hexapod. PopSAN (Tang et al., "Deep Reinforcement Learning with Population-Coded Spiking
    Neural Network for Continuous Control", CoRL 2020) reports its results on these tasks.

Action Space
    Gymnasium's v5 action Box (already ``[-1, 1]`` float32 for all four), validated: a
    mis-shaped or non-finite action raises ``ValueError``; a finite out-of-range one is clipped.

Observation Space
    Gymnasium's v5 observation, cast to float32 (the suite's convention); bounds stay
    ``(-inf, inf)`` as in Gymnasium.

Rewards
    Gymnasium's v5 reward, unchanged (for in-range actions; out-of-range ones are clipped
    first, so Gymnasium's control cost sees the clipped action). ``info["reward_terms"]``
    holds its named terms (``forward``, ``ctrl``, and ``survive``/``contact`` where the task
    has them), which sum to the reward up to floating-point rounding (Gymnasium adds them in
    its own order).

Starting State, Episode End
    As Gymnasium v5; the 1000-step time limit comes from the registration.

Info (added to Gymnasium's own keys)
    ``power_w``: ``sum_i |actuator_force_i * actuator_velocity_i|`` at the end of the step (W),
    with the actuator velocity ``gear_i * qvel_i`` of the step's final state (every actuator of
    these models drives one joint; MuJoCo's own ``actuator_velocity`` after Gymnasium's step is
    one physics substep older);
    ``x_velocity``: forward velocity of the torso (m/s, Gymnasium's value);
    ``distance_m``: world +x displacement of the torso made this step (m): Gymnasium's forward,
    the direction its v5 reward pays for, so a gait that turns away loses reward and distance
    alike (the hexapod instead measures forward along the torso's own heading);
    ``total_mass_kg``: the model's total mass (with ``env.unwrapped.dt``, Gymnasium's control
    step, this is what :func:`snn_bench.envs.cot.cost_of_transport` needs);
    ``reward_terms``: see Rewards; ``clipped_actions``: action elements clipped this step;
    ``sim_unstable``: True when the physics blew up (MuJoCo's bad position, velocity or
    acceleration warning fired, after which MuJoCo resets the state itself, or the observation
    is not finite); the step is then truncated with zero reward, power, distance and
    ``x_velocity`` and a finite observation, and the next ``reset`` recovers. Each blow-up is
    reported once: the wrapper clears MuJoCo's warning counters after reporting it.

Arguments
    ``task``: one of ``HalfCheetah``, ``Hopper``, ``Walker2d``, ``Ant``; every other kwarg goes
    to Gymnasium's v5 constructor unchanged (e.g. ``ctrl_cost_weight``).

Model loading
    Gymnasium's v5 class builds the env, but its model is compiled by :func:`compile_model`:
    Gymnasium's ``half_cheetah.xml`` sets the compiler attribute ``settotalmass``, which MuJoCo
    (4.x) compiles with a deprecation warning printed on every build; :func:`compile_model`
    applies it after compiling instead, to the same model, array for array, and so the same
    rollouts. The other three models have no such attribute and compile as before.

Version History
    v0: first release, on Gymnasium v5.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.envs.registration import load_env_creator

from ._common import env_name, validate_action

TASKS = ("HalfCheetah", "Hopper", "Walker2d", "Ant")
_BAD_STATE = slice(mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQACC + 1)


class LocomotionInfo(gym.Wrapper):
    """Adds the suite's shared info keys and action validation to a Gymnasium v5 MuJoCo env."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        base = env.observation_space
        self.observation_space = spaces.Box(
            low=base.low.astype(np.float32),
            high=base.high.astype(np.float32),
            shape=base.shape,
            dtype=np.float32,
        )
        model = env.unwrapped.model
        if np.any(model.actuator_trntype != mujoco.mjtTrn.mjTRN_JOINT):
            raise ValueError(f"{env_name(env)}: power_w needs every actuator to drive one joint")
        self._dofs = model.jnt_dofadr[model.actuator_trnid[:, 0]]
        self._gear = model.actuator_gear[:, 0].copy()
        self._total_mass = float(np.sum(model.body_mass))
        self._x = 0.0

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._x = float(info["x_position"])
        return obs.astype(np.float32), info

    def step(self, action):
        clipped, n_clipped = validate_action(env_name(self), action, self.action_space)
        obs, reward, terminated, truncated, info = self.env.step(clipped)
        data = self.env.unwrapped.data
        bad_state = data.warning.number[_BAD_STATE]
        unstable = bool(np.count_nonzero(bad_state)) or not np.all(np.isfinite(obs))
        terms = {
            key.removeprefix("reward_"): float(value)
            for key, value in info.items()
            if key.startswith("reward_")
        }
        x = float(info["x_position"])
        if unstable:
            bad_state[:] = 0
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
            reward = 0.0
            truncated = True
            terms = dict.fromkeys(terms, 0.0)
            power = distance = 0.0
            info["x_velocity"] = 0.0
        else:
            velocity = self._gear * data.qvel[self._dofs]
            power = float(np.sum(np.abs(data.actuator_force * velocity)))
            distance = x - self._x
        info["power_w"] = power
        info["distance_m"] = distance
        info["total_mass_kg"] = self._total_mass
        info["reward_terms"] = terms
        info["clipped_actions"] = n_clipped
        info["sim_unstable"] = unstable
        if np.isfinite(x):
            self._x = x
        return obs.astype(np.float32), float(reward), terminated, truncated, info


def compile_model(path: str) -> mujoco.MjModel:
    """The MJCF model at ``path``, compiled as ``mujoco.MjModel.from_xml_path`` compiles it, but
    without MuJoCo's deprecation warning for a ``<compiler settotalmass="M">`` attribute.

    Such a model is compiled with the attribute cleared, then scaled the way the warning
    advises: ``mj_setTotalmass`` (every body's mass and inertia times one factor, to total M)
    and ``mj_setConst`` (the constants derived from them). The two statistics the compiler also
    derives from the masses, which ``mj_setConst`` leaves alone, are set as the compiler sets
    them: ``stat.meanmass``, the mean mass of the bodies other than the world, and
    ``stat.meaninertia``, the mean diagonal of the joint-space inertia matrix at ``qpos0`` (the
    constraint solver scales its tolerance by it). Both are summed in index order, as MuJoCo
    sums them, so for Gymnasium's ``half_cheetah.xml`` the result equals the compiler's to the
    bit (tested). A model without the attribute is compiled as ``from_xml_path`` compiles it.
    """
    spec = mujoco.MjSpec.from_file(path)
    total_mass = spec.compiler.settotalmass
    if total_mass <= 0:
        return spec.compile()
    spec.compiler.settotalmass = -1.0
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_setTotalmass(model, total_mass)
    mujoco.mj_setConst(model, data)
    model.stat.meanmass = _mean_in_order(model.body_mass[1:])
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    unit, column = np.zeros(model.nv), np.zeros(model.nv)
    diagonal = []
    for dof in range(model.nv):
        unit[dof] = 1.0
        mujoco.mj_mulM(model, data, column, unit)
        diagonal.append(column[dof])
        unit[dof] = 0.0
    model.stat.meaninertia = _mean_in_order(diagonal)
    return model


def _mean_in_order(values: Sequence[float] | np.ndarray) -> float:
    """The mean of ``values`` summed left to right in float64, as MuJoCo's C loops sum (numpy's
    pairwise and Python's compensated ``sum`` can differ in the last bit)."""
    total = 0.0
    for value in values:
        total += float(value)
    return total / len(values)


def build_env(env_class: type[MujocoEnv], **kwargs) -> MujocoEnv:
    """``env_class(**kwargs)`` for a Gymnasium MuJoCo env class, its model compiled by
    :func:`compile_model` instead of ``mujoco.MjModel.from_xml_path``.

    ``MujocoEnv.__init__`` loads the model by calling ``self._initialize_simulation()``; the new
    instance gets its own for the duration of ``__init__`` only. So the env stays an instance of
    Gymnasium's class, with its spaces, its checks and its pickling (which rebuilds it from its
    constructor arguments, the Gymnasium way, to the same model).
    """
    env = env_class.__new__(env_class)
    env._initialize_simulation = functools.partial(_initialize_simulation, env)
    try:
        env_class.__init__(env, **kwargs)
    finally:
        del env._initialize_simulation
    return env


def _initialize_simulation(env: MujocoEnv) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """What ``MujocoEnv._initialize_simulation`` returns, the model compiled by
    :func:`compile_model`: the model of ``env.fullpath`` with its offscreen framebuffer grown
    (never shrunk) to the render size, and fresh data for it."""
    model = compile_model(env.fullpath)
    visual = model.vis.global_
    visual.offwidth = max(visual.offwidth, env.width)
    visual.offheight = max(visual.offheight, env.height)
    return model, mujoco.MjData(model)


def make_locomotion(task: str, **kwargs) -> LocomotionInfo:
    """Build Gymnasium's ``<task>-v5`` env (without its registration wrappers) with
    :func:`build_env` and wrap it."""
    if task not in TASKS:
        raise ValueError(f"unknown locomotion task {task!r}; choose one of {TASKS}")
    creator = load_env_creator(gym.spec(f"{task}-v5").entry_point)
    return LocomotionInfo(build_env(creator, **kwargs))
