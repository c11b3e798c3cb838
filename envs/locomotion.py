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

Version History
    v0: first release, on Gymnasium v5.
"""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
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


def make_locomotion(task: str, **kwargs) -> LocomotionInfo:
    """Build Gymnasium's ``<task>-v5`` env (without its registration wrappers) and wrap it."""
    if task not in TASKS:
        raise ValueError(f"unknown locomotion task {task!r}; choose one of {TASKS}")
    creator = load_env_creator(gym.spec(f"{task}-v5").entry_point)
    return LocomotionInfo(creator(**kwargs))
