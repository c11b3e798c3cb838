"""``SnnBench/Hexapod-v0``, the authors' robot: the compiled model pinned, the observation and
reward against an independent reading of dm_control's named accessors (the authors' code's
way) and against a recorded rollout, the dm_control task, the start, both CoT formulas, walked,
and blow-up handling. The generic contract (checkers, bad input) is in
tests/envs/test_generic.py."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from snn_bench.envs.cot import cost_of_transport, paper_cost_of_transport
from snn_bench.envs.hexapod import (
    ACTUATORS,
    HINGES,
    LEGS,
    OBS_SIZE,
    OBSERVATION_PARTS,
    TOE_TORQUE_ORDER,
    WALKED_MIN_DISTANCE_M,
    HexapodEnv,
    load_dm_env,
    walked,
)

import snn_bench  # noqa: F401  (registers SnnBench/*)

ENV_ID = "SnnBench/Hexapod-v0"
ROLLOUT = Path(__file__).with_name("data") / "hexapod_rollout.npz"
"""20 steps from ``reset(seed=0)`` under :func:`rollout_actions`, recorded with
:func:`record_rollout` (``python tests/envs/test_hexapod.py`` rewrites it)."""
MODEL_CHECKSUM = "79ff091a730a5964"
"""The first 16 hex digits of :func:`model_checksum` for dm-control 1.0.54's quadruped.xml
(MuJoCo 4.2.0)."""


def rollout_actions(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, len(ACTUATORS))).astype(np.float32)


def model_checksum(model: mujoco.MjModel) -> str:
    """SHA-256 of the model arrays that make the robot (masses, geometry, joints, tendons,
    equality constraints, actuators, sensors), rounded to 9 significant digits."""
    digest = hashlib.sha256()
    for name in (
        "body_mass",
        "body_inertia",
        "body_pos",
        "body_quat",
        "geom_size",
        "geom_pos",
        "geom_friction",
        "jnt_range",
        "jnt_axis",
        "dof_damping",
        "dof_armature",
        "wrap_prm",
        "tendon_adr",
        "eq_data",
        "actuator_gainprm",
        "actuator_biasprm",
        "actuator_dynprm",
        "actuator_ctrlrange",
        "actuator_trnid",
        "sensor_type",
        "sensor_objid",
    ):
        values = np.asarray(getattr(model, name), dtype=np.float64)
        digest.update(np.array([float(f"{v:.9g}") for v in values.ravel()]).tobytes())
    return digest.hexdigest()[:16]


def authors_reading(physics, alpha: float, ctrl: np.ndarray) -> tuple[np.ndarray, float]:
    """The observation and reward as the authors' code reads them: dm_control's named
    accessors (``egocentric_state``, ``torso_velocity``, ``torso_upright``, ``imu``,
    ``force_torque``) and ``v + s - alpha * sum(a^2)``; independent of the env's readout."""
    named = physics.named.data
    hinges = list(HINGES)
    toes = [f"force_toe_{leg}" for leg in LEGS] + [f"torque_toe_{leg}" for leg in TOE_TORQUE_ORDER]
    upright = float(named.xmat["torso", "zz"])
    obs = np.hstack(
        (
            named.qpos[hinges],
            named.qvel[hinges],
            physics.data.act,
            named.sensordata["velocimeter"],
            [upright],
            named.sensordata["imu_accel"],
            named.sensordata["imu_gyro"],
            np.arcsinh(np.hstack([named.sensordata[name] for name in toes])),
        )
    )
    survive = 1.0 if upright > -0.8 else 0.0
    return obs, named.sensordata["velocimeter"][0] + survive - alpha * float(ctrl @ ctrl)


def authors_cot_energy(physics) -> float:
    """``0.001 * sum_j |tau_j| |qdot_j|`` as the authors' code sums it, from named sensors."""
    named = physics.named.data
    total = 0.0
    for leg in LEGS:
        hip = named.sensordata[f"torque_hip_{leg}"]
        torques = {
            "yaw": hip[2],
            "pitch": hip[1],
            "knee": named.sensordata[f"torque_knee_{leg}"][1],
            "ankle": named.sensordata[f"torque_ankle_{leg}"][2],
        }
        for kind, torque in torques.items():
            total += abs(torque) * abs(named.qvel[f"{kind}_{leg}"].item())
    return 0.001 * total


def record_rollout() -> dict[str, np.ndarray]:
    env = gym.make(ENV_ID, alpha=0.4)
    obs, _ = env.reset(seed=0)
    observations, rewards, energies = [obs], [], []
    for action in rollout_actions(20):
        obs, reward, _, _, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        energies.append(info["paper_cot_energy"])
    return {
        "observations": np.asarray(observations),
        "rewards": np.asarray(rewards),
        "paper_cot_energy": np.asarray(energies),
    }


def test_compiled_model_is_pinned():
    """Mass, counts and a checksum of the model arrays: a dm-control upgrade that changes the
    quadruped fails here, loudly."""
    env = HexapodEnv()
    model = env.physics.model
    assert env.physics.total_mass() == pytest.approx(147.3, abs=0.05)
    assert (model.nbody, model.njnt, model.ntendon, model.neq, model.nu) == (26, 25, 18, 6, 18)
    hinge = model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    assert int(hinge.sum()) == 24 and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert tuple(model.joint(j).name for j in np.flatnonzero(hinge)) == HINGES
    assert tuple(model.actuator(i).name for i in range(model.nu)) == ACTUATORS
    assert model.opt.timestep == 0.005 and env.dt == pytest.approx(0.02)
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], 1000.0)
    np.testing.assert_allclose(model.actuator_biasprm[:, :2], [[0.0, -1000.0]] * 18)
    np.testing.assert_allclose(model.actuator_dynprm[:, 0], 0.1)
    ranges = {"yaw": (-1.0, 1.0), "lift": (-1.0, 1.1), "extend": (-0.8, 0.8)}
    for i, name in enumerate(ACTUATORS):
        np.testing.assert_allclose(model.actuator_ctrlrange[i], ranges[name.split("_")[0]])
    assert model_checksum(model) == MODEL_CHECKSUM


def test_named_observation_parts_tile_the_documented_table():
    starts = [part.start for part in OBSERVATION_PARTS.values()]
    stops = [part.stop for part in OBSERVATION_PARTS.values()]
    assert starts == [0, 24, 48, 66, 69, 70, 76, 94] and stops == [*starts[1:], OBS_SIZE]


def test_observation_and_reward_equal_the_authors_reading():
    """From the same physics state and action, our observation and reward equal dm_control's
    named accessors read as the authors' code reads them, to float32 rounding."""
    env = gym.make(ENV_ID, alpha=0.4)
    obs, _ = env.reset(seed=3)
    physics = env.unwrapped.physics
    low, high = physics.model.actuator_ctrlrange.T
    expected, _ = authors_reading(physics, 0.4, np.zeros(18))
    np.testing.assert_array_equal(obs, expected.astype(np.float32))
    for action in rollout_actions(60, seed=3):
        obs, reward, _, _, info = env.step(action)
        ctrl = low + (action.astype(np.float64) + 1.0) * 0.5 * (high - low)  # pfrl's rescale
        np.testing.assert_allclose(physics.data.ctrl, ctrl, rtol=0, atol=1e-12)
        expected, expected_reward = authors_reading(physics, 0.4, ctrl)
        np.testing.assert_array_equal(obs, expected.astype(np.float32))
        assert reward == pytest.approx(expected_reward, rel=1e-12, abs=1e-12)
        assert info["x_velocity"] == physics.named.data.sensordata["velocimeter"][0]
        assert info["paper_cot_energy"] == pytest.approx(authors_cot_energy(physics), rel=1e-12)


def test_recorded_rollout_is_reproduced():
    recorded = np.load(ROLLOUT)
    now = record_rollout()
    np.testing.assert_allclose(now["observations"], recorded["observations"], rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(now["rewards"], recorded["rewards"], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(
        now["paper_cot_energy"], recorded["paper_cot_energy"], rtol=1e-4, atol=1e-6
    )


@pytest.mark.parametrize(
    "weights", [{}, {"forward_reward_weight": 0.5, "survive_reward": 0.25}], ids=["default", "set"]
)
def test_fast_step_equals_the_dm_control_task(weights):
    """The Gymnasium env's raw-mjData loop gives the dm_control task's observation and reward
    bit for bit (the dm_control env takes actions in actuator units)."""
    env = HexapodEnv(alpha=0.4, random_initial_yaw=False, **weights)
    dm_env = load_dm_env(alpha=0.4, random_initial_yaw=False, **weights)
    obs, _ = env.reset(seed=0)
    step = dm_env.reset()
    assert list(step.observation) == list(OBSERVATION_PARTS)
    np.testing.assert_array_equal(np.concatenate(list(step.observation.values())), obs)
    for action in rollout_actions(40):
        obs, reward, terminated, _, _ = env.step(action)
        step = dm_env.step(env.to_ctrl(action))
        np.testing.assert_array_equal(np.concatenate(list(step.observation.values())), obs)
        assert step.reward == reward
        assert (step.discount == 0.0) == terminated


def test_reward_terms_sum_exactly_and_alpha_scales_only_the_energy_term():
    actions = rollout_actions(30, seed=5)
    runs = {}
    for alpha in (0.0, 0.5):
        env = gym.make(ENV_ID, alpha=alpha)
        env.reset(seed=5)
        runs[alpha] = [env.step(a)[1:5:3] for a in actions]
    for (r0, i0), (r5, i5) in zip(runs[0.0], runs[0.5], strict=True):
        assert r0 == sum(i0["reward_terms"].values()) and r5 == sum(i5["reward_terms"].values())
        assert i0["reward_terms"]["forward"] == i5["reward_terms"]["forward"]
        assert i0["reward_terms"]["energy"] == 0.0 > i5["reward_terms"]["energy"]
    env = gym.make(ENV_ID, alpha=1.0)
    env.reset(seed=0)
    info = env.step(np.ones(18, dtype=np.float32))[4]
    high = env.unwrapped.physics.model.actuator_ctrlrange[:, 1]
    assert info["reward_terms"]["energy"] == pytest.approx(-float(high @ high))


def test_zero_action_stands_for_the_whole_episode():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    total = distance = 0.0
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(np.zeros(18, dtype=np.float32))
        total += reward
        distance += info["distance_m"]
        assert not terminated and not info["sim_unstable"]
    assert truncated
    assert env.unwrapped.physics.torso_upright() > 0.99
    assert total == pytest.approx(1000.0, abs=1.0) and abs(distance) < 0.01


def test_random_actions_do_not_walk_and_a_random_policy_stays_upright():
    """The measured side of the walked rule: uniform random servo targets make well under
    :data:`WALKED_MIN_DISTANCE_M` (0.04 m over seed 0's episode)."""
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    distance = 0.0
    for action in rollout_actions(1000, seed=7):
        _, _, terminated, truncated, info = env.step(action)
        distance += info["distance_m"]
        if terminated or truncated:
            break
    assert truncated and not terminated
    assert abs(distance) < 0.25 * WALKED_MIN_DISTANCE_M and not walked(distance)


def test_walked_is_the_documented_threshold_and_checks_its_input():
    assert walked(WALKED_MIN_DISTANCE_M) and not walked(0.99 * WALKED_MIN_DISTANCE_M)
    with pytest.raises(ValueError, match="distance_m_total"):
        walked(float("nan"))


def test_start_is_a_random_yaw_at_the_lowest_height_that_touches_nothing():
    env = HexapodEnv()
    yaws = []
    for seed in range(60):
        env.reset(seed=seed)
        data = env.physics.data
        assert data.ncon == 0 and np.all(data.qpos[7:] == 0.0) and np.all(data.qvel == 0.0)
        w, x, y, z = data.qpos[3:7]
        assert x == 0.0 == y
        yaws.append(math.atan2(2 * w * z, 1 - 2 * z * z) % (2 * math.pi))
        height = float(data.qpos[2])
        assert height == pytest.approx(round(height / 0.01) * 0.01)
        data.qpos[2] = height - 0.01
        mujoco.mj_forward(env.physics.model.ptr, data.ptr)
        assert data.ncon > 0  # a centimetre lower touches the floor
    counts = np.histogram(yaws, bins=4, range=(0.0, 2 * math.pi))[0]
    assert counts.min() >= 5  # every quadrant: uniform, not the authors' 90-270 degrees
    fixed = HexapodEnv(random_initial_yaw=False)
    fixed.reset(seed=1)
    np.testing.assert_array_equal(fixed.physics.data.qpos[3:7], [1.0, 0.0, 0.0, 0.0])
    first, _ = env.reset(seed=11)
    again, _ = env.reset(seed=11)
    np.testing.assert_array_equal(first, again)


def test_upside_down_terminates_without_the_survival_reward():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    with physics.reset_context():
        physics.named.data.qpos["root"][2] = 1.0
        physics.named.data.qpos["root"][3:7] = [0.0, 1.0, 0.0, 0.0]  # turned over about x
    _, _, terminated, _, info = env.step(np.zeros(18, dtype=np.float32))
    assert terminated and info["reward_terms"]["survive"] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"alpha": 1.5}, "alpha"),
        ({"alpha": "0.8"}, "alpha"),
        ({"upright_threshold": 1.0}, "upright_threshold"),
        ({"random_initial_yaw": 1}, "random_initial_yaw"),
        ({"survive_reward": -1.0}, "survive_reward"),
        ({"reset_noise_scale": 0.1}, "unknown kwarg"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_kwargs_raise_a_clear_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        HexapodEnv(**kwargs)


def test_both_cots_of_a_walking_rollout_match_a_hand_computation():
    """A forward push (the robot is shoved along its heading every step while the servos
    track a gait-like pattern): the physical CoT from the actuators' force x velocity, the
    paper's from the named torque sensors, each computed by hand here."""
    env = gym.make(ENV_ID, random_initial_yaw=False)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    power, distance, energy, velocity, hand_power, hand_energy = [], [], [], [], [], []
    for t in range(200):
        phase = 2 * math.pi * 2.0 * t * env.unwrapped.dt
        physics.data.xfrc_applied[physics.model.body("torso").id, 0] = 400.0
        action = np.tile([0.0, math.sin(phase), math.cos(phase)], 6).astype(np.float32)
        _, _, _, _, info = env.step(action)
        power.append(info["power_w"])
        distance.append(info["distance_m"])
        energy.append(info["paper_cot_energy"])
        velocity.append(info["x_velocity"])
        force, speed = physics.data.actuator_force, physics.data.actuator_velocity
        hand_power.append(float(np.sum(np.abs(force * speed))))
        hand_energy.append(authors_cot_energy(physics))
    mass = info["total_mass_kg"]
    assert sum(distance) > WALKED_MIN_DISTANCE_M and sum(velocity) > 0.0
    np.testing.assert_allclose(power, hand_power, rtol=1e-12)
    np.testing.assert_allclose(energy, hand_energy, rtol=1e-12)
    physical = cost_of_transport(power, distance, mass, env.unwrapped.dt)
    assert physical == pytest.approx(sum(hand_power) * 0.02 / (mass * 9.81 * sum(distance)))
    paper = paper_cost_of_transport(energy, velocity)
    assert paper == pytest.approx(sum(hand_energy) / (900.0 * sum(abs(v) for v in velocity)))
    assert paper_cost_of_transport([1.0, 1.0], [-0.5, 0.5]) == pytest.approx(2.0 / 900.0)
    assert paper_cost_of_transport([1.0], [0.0]) is None
    with pytest.raises(ValueError, match="one value per step"):
        paper_cost_of_transport([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="energy must be >= 0"):
        paper_cost_of_transport([-1.0], [1.0])
    with pytest.raises(ValueError, match="weight_n"):
        paper_cost_of_transport([1.0], [1.0], weight_n=0.0)


def test_out_of_range_actions_are_clipped_and_counted():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    action = np.zeros(18, dtype=np.float32)
    action[:3] = [2.0, -3.0, 0.5]
    info = env.step(action)[4]
    assert info["clipped_actions"] == 2
    np.testing.assert_allclose(env.unwrapped.physics.data.ctrl[:3], [1.0, -1.0, 0.4])


@pytest.mark.parametrize("env_id", [ENV_ID, "SnnBench/HexapodTorque-v0"])
def test_corrupted_velocities_truncate_and_reset_recovers(env_id):
    """Both hexapods (their shared :func:`snn_bench.envs.walking.blew_up`)."""
    env = gym.make(env_id)
    env.reset(seed=0)
    for _ in range(2):  # every blow-up is reported, not only the first
        env.unwrapped.physics.data.qvel[:] = np.nan
        obs, reward, terminated, truncated, info = env.step(np.zeros(18, dtype=np.float32))
        assert info["sim_unstable"] and truncated and not terminated
        assert reward == 0.0 == sum(info["reward_terms"].values())
        assert env.observation_space.contains(obs)
    env.reset(seed=0)
    obs, _, _, truncated, info = env.step(np.zeros(18, dtype=np.float32))
    assert not info["sim_unstable"] and not truncated and np.all(np.isfinite(obs))


if __name__ == "__main__":
    ROLLOUT.parent.mkdir(exist_ok=True)
    np.savez_compressed(ROLLOUT, **record_rollout())
    print(f"wrote {ROLLOUT}")
