"""``SnnBench/HexapodTorque-v0``: physics sanity, the documented observation and reward, forward
progress (one definition for reward, distance, CoT and ``walked``), CoT, rendering, and blow-up
handling. The generic contract is in tests/envs/test_generic.py."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from snn_bench.envs.cot import cost_of_transport
from snn_bench.envs.hexapod_torque import (
    ACTUATED_JOINTS,
    LEGS,
    N_SUBSTEPS,
    OBS_SIZE,
    OBSERVATION_PARTS,
    WALKED_MIN_DISTANCE_M,
    HexapodTorqueEnv,
    load_dm_env,
    walked,
)

ENV_ID = "SnnBench/HexapodTorque-v0"
TRIPOD = np.array([0.0, 1.0, 0.0, 1.0, 0.0, 1.0]) * np.pi
"""Gait phase of legs lf, lm, lr, rf, rm, rr: tripods {lf, lr, rm} and {lm, rf, rr}."""


def tripod_gait(step: int, dt: float, hz: float = 1.5) -> np.ndarray:
    """Open-loop tripod gait: a leg swings forward lifted (pitch < 0) and pushes back down."""
    phase = 2.0 * np.pi * hz * step * dt + TRIPOD
    yaw, pitch, elbow = np.sin(phase), -np.cos(phase), np.zeros(len(LEGS))
    return np.stack([yaw, pitch, elbow], axis=1).ravel().astype(np.float32)


SPIN = np.tile([-1.0, 1.0, 1.0], 3).tolist() + [1.0] * 9
"""Multiplies the tripod gait: the left legs' yaw reversed, so they step back while the right
legs step forward, and the robot turns on the spot (anticlockwise)."""


def random_actions(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, len(ACTUATED_JOINTS)))


RANDOM_TORQUES = random_actions(1000, seed=7)


def heading_progress(qpos_before: np.ndarray, qpos_after: np.ndarray) -> float:
    """The documented forward progress, from the root joint's ``qpos`` (position, quaternion
    w x y z) before and after a step, independently of the env's xpos/xmat reading."""

    def heading(q: np.ndarray) -> np.ndarray:
        w, x, y, z = q[3:7] / np.linalg.norm(q[3:7])
        axis = np.array([1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z)])
        return axis / np.linalg.norm(axis)

    displacement = qpos_after[0:2] - qpos_before[0:2]
    return 0.5 * float(displacement @ heading(qpos_before) + displacement @ heading(qpos_after))


def yaw_of(qpos: np.ndarray) -> float:
    w, x, y, z = qpos[3:7]
    return math.atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))


def run_episode(env: gym.Env, policy, steps: int = 1000) -> list[dict]:
    """Step ``policy(t)`` until the episode ends or ``steps``; the infos of every step."""
    infos = []
    for t in range(steps):
        _, _, terminated, truncated, info = env.step(policy(t))
        infos.append(info)
        if terminated or truncated:
            break
    return infos


def episode_cot(env: gym.Env, infos: list[dict], **kwargs) -> float | None:
    return cost_of_transport(
        [i["power_w"] for i in infos],
        [i["distance_m"] for i in infos],
        infos[0]["total_mass_kg"],
        env.unwrapped.dt,
        **kwargs,
    )


def test_model_matches_the_spec():
    env = HexapodTorqueEnv()
    model = env.physics.model
    assert env.observation_space.shape == (OBS_SIZE,) == (112,)
    assert env.action_space.shape == (18,)
    assert model.nu == 18 and model.njnt == 25  # 24 leg joints + the torso's free joint
    kinds = [model.jnt_type[j] for j in range(1, model.njnt)]
    assert kinds.count(mujoco.mjtJoint.mjJNT_HINGE) == 18
    assert kinds.count(mujoco.mjtJoint.mjJNT_SLIDE) == 6
    assert model.opt.timestep == 0.005 and env.dt == pytest.approx(0.02)
    assert env.physics.total_mass() == pytest.approx(3.9)
    np.testing.assert_array_equal(model.actuator_gear[:, 0], 6.0)
    hinges = model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    np.testing.assert_array_equal(model.jnt_stiffness[hinges], 40.0)
    slides = model.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE
    np.testing.assert_array_equal(model.jnt_stiffness[slides], 800.0)


@pytest.mark.parametrize(
    "weights", [{}, {"forward_reward_weight": 0.5, "survive_reward": 0.25}], ids=["default", "set"]
)
def test_fast_step_equals_the_dm_control_task(weights):
    """The Gymnasium env's raw-mjData loop gives the dm_control Task's observation and reward,
    bit for bit, with the default reward weights and with others."""
    env = HexapodTorqueEnv(alpha=0.4, reset_noise_scale=0.0, **weights)
    dm_env = load_dm_env(alpha=0.4, reset_noise_scale=0.0, **weights)
    obs, _ = env.reset(seed=0)
    step = dm_env.reset()
    parts = step.observation
    assert list(parts) == list(OBSERVATION_PARTS)
    assert sum(v.size for v in parts.values()) == OBS_SIZE
    np.testing.assert_array_equal(np.concatenate(list(parts.values())).astype(np.float32), obs)
    for action in random_actions(40).astype(np.float32):
        obs, reward, terminated, _, _ = env.step(action)
        step = dm_env.step(action)
        flat = np.concatenate(list(step.observation.values())).astype(np.float32)
        np.testing.assert_array_equal(flat, obs)
        assert step.reward == reward
        assert (step.discount == 0.0) == terminated


def test_named_observation_parts_tile_the_documented_table():
    starts = [part.start for part in OBSERVATION_PARTS.values()]
    stops = [part.stop for part in OBSERVATION_PARTS.values()]
    assert starts == [0, 24, 48, 66, 69, 70, 76, 94] and stops == [*starts[1:], OBS_SIZE]


def test_reward_weights_scale_their_terms_only():
    """``forward_reward_weight`` and ``survive_reward`` (Ant-v5 style) scale the forward and
    survive terms; the physics, the observation and the info keys do not change."""
    actions = [tripod_gait(t, 0.02) for t in range(40)]
    plain, weighted = (
        gym.make(ENV_ID, alpha=0.2),
        gym.make(ENV_ID, alpha=0.2, forward_reward_weight=2.5, survive_reward=0.1),
    )
    for env in (plain, weighted):
        env.reset(seed=4)
    for action in actions:
        obs, reward, _, _, info = plain.step(action)
        obs_w, reward_w, _, _, info_w = weighted.step(action)
        np.testing.assert_array_equal(obs, obs_w)
        assert info_w["x_velocity"] == info["x_velocity"] == info["reward_terms"]["forward"]
        terms, terms_w = info["reward_terms"], info_w["reward_terms"]
        assert terms_w["forward"] == 2.5 * terms["forward"]
        assert (terms["survive"], terms_w["survive"]) == (1.0, 0.1)
        assert terms_w["energy"] == terms["energy"]
        assert reward_w == sum(terms_w.values())


def test_observation_layout_index_by_index():
    env = HexapodTorqueEnv(reset_noise_scale=0.0)
    env.reset(seed=0)
    physics = env.physics
    action = random_actions(1)[0].astype(np.float32)
    obs, *_ = env.step(action)
    data = physics.data
    np.testing.assert_array_equal(obs[0:24], data.qpos[7:31].astype(np.float32))
    np.testing.assert_array_equal(obs[24:48], data.qvel[6:30].astype(np.float32))
    np.testing.assert_array_equal(obs[48:66], (6.0 * action.astype(np.float64)).astype(np.float32))
    quat = data.qpos[3:7]
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, quat)
    torso_frame_velocity = rotation.reshape(3, 3).T @ data.qvel[0:3]
    np.testing.assert_allclose(obs[66:69], torso_frame_velocity, rtol=1e-5, atol=1e-6)
    assert obs[69] == pytest.approx(1.0 - 2.0 * (quat[1] ** 2 + quat[2] ** 2), abs=1e-6)
    np.testing.assert_allclose(obs[70:73], data.qvel[3:6], rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(
        obs[73:76], physics.named.data.sensordata["torso_accelerometer"].astype(np.float32)
    )
    for leg, name in enumerate(LEGS):
        force = physics.named.data.sensordata[f"toe_force_{name}"]
        torque = physics.named.data.sensordata[f"toe_torque_{name}"]
        np.testing.assert_array_equal(
            obs[76 + 3 * leg : 79 + 3 * leg], np.arcsinh(force).astype(np.float32)
        )
        np.testing.assert_array_equal(
            obs[94 + 3 * leg : 97 + 3 * leg], np.arcsinh(torque).astype(np.float32)
        )


def test_zero_action_stands_for_the_whole_episode():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    start = physics.torso_position()
    survive, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(np.zeros(18, dtype=np.float32))
        survive += info["reward_terms"]["survive"]
        steps += 1
    drift = np.linalg.norm(physics.torso_position() - start)
    assert (steps, terminated, truncated) == (1000, False, True)
    assert survive == 1000.0
    assert drift < 0.05, f"torso drifted {drift:.4f} m"
    assert physics.torso_upright() > 0.999
    # At rest: the accelerometer reads gravity, the shins carry all but the feet's weight.
    np.testing.assert_allclose(obs[73:76], [0.0, 0.0, 9.81], atol=1e-3)
    model = physics.model
    feet = sum(model.body(f"foot_{leg}").mass[0] for leg in LEGS)
    carried = -np.sinh(obs[78:94:3].astype(np.float64)).sum()
    assert carried == pytest.approx((physics.total_mass() - feet) * 9.81, rel=1e-3)


def test_random_torques_do_not_topple_it():
    env = gym.make(ENV_ID)
    env.reset(seed=2)
    lowest = 1.0
    for action in random_actions(1000, seed=2).astype(np.float32):
        _, _, terminated, truncated, _ = env.step(action)
        lowest = min(lowest, env.unwrapped.physics.torso_upright())
        assert not terminated
    assert truncated and lowest > 0.9


def test_tripod_gait_walks_forward():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    start = physics.torso_position()
    distance = 0.0
    for t in range(250):
        _, _, terminated, truncated, info = env.step(tripod_gait(t, env.unwrapped.dt))
        assert not (terminated or truncated)
        distance += info["distance_m"]
    moved = physics.torso_position() - start
    assert moved[0] > 0.3, f"the gait made only {moved[0]:.3f} m in 5 s"
    assert abs(moved[1]) < 0.5 * moved[0]
    # Facing +x and walking nearly straight, progress along the heading is about world x.
    assert distance == pytest.approx(moved[0], rel=0.01)


def test_distance_sums_the_heading_projected_displacement_from_qpos():
    """``distance_m`` of every step of a yawed walk against :func:`heading_progress` of the
    root ``qpos`` before and after it; ``x_velocity`` and the reward's ``forward`` term are the
    same progress over ``dt``."""
    env = gym.make(ENV_ID)
    env.reset(seed=1)
    physics = env.unwrapped.physics
    with physics.reset_context():
        physics.named.data.qpos["root"][3:7] = [math.cos(0.6), 0.0, 0.0, math.sin(0.6)]
    qpos = physics.data.qpos
    dt, total, expected = env.unwrapped.dt, 0.0, 0.0
    for t in range(300):
        before = qpos[0:7].copy()
        _, reward, _, _, info = env.step(tripod_gait(t, dt))
        progress = heading_progress(before, qpos[0:7])
        assert info["distance_m"] == pytest.approx(progress, rel=1e-9, abs=1e-15)
        assert info["x_velocity"] == info["distance_m"] / dt == info["reward_terms"]["forward"]
        total += info["distance_m"]
        expected += progress
    assert total == pytest.approx(expected, rel=1e-9)
    assert total > 0.3  # walked head first, at 1.2 rad (69 degrees) from world x


def test_the_same_gait_facing_minus_x_has_the_same_distance_and_cot():
    """The tripod gait for a whole episode facing +x and again yawed by 180 degrees at reset:
    the physics is the same up to rounding, so distance and CoT agree within 1 % (measured:
    0.05 % and 0.25 %), though the second walk goes towards world -x."""
    results = []
    for yaw in (0.0, math.pi):
        env = gym.make(ENV_ID)
        env.reset(seed=0)
        physics = env.unwrapped.physics
        with physics.reset_context():
            physics.named.data.qpos["root"][3:7] = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        infos = run_episode(env, lambda t, env=env: tripod_gait(t, env.unwrapped.dt))
        assert len(infos) == 1000
        world_dx = float(physics.data.qpos[0])
        results.append((sum(i["distance_m"] for i in infos), episode_cot(env, infos), world_dx))
    (ahead, cot_ahead, dx_ahead), (behind, cot_behind, dx_behind) = results
    assert dx_ahead > 1.5 and dx_behind < -1.5
    assert behind == pytest.approx(ahead, rel=0.01)
    assert cot_behind == pytest.approx(cot_ahead, rel=0.01)
    assert walked(ahead) and walked(behind)


def test_spinning_on_the_spot_makes_no_progress_and_has_no_cot():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    qpos = env.unwrapped.physics.data.qpos
    dt, turned, infos = env.unwrapped.dt, 0.0, []
    for t in range(1000):
        yaw = yaw_of(qpos)
        infos.append(env.step(np.float32(SPIN) * tripod_gait(t, dt))[4])
        turned += math.remainder(yaw_of(qpos) - yaw, math.tau)
    distance = sum(i["distance_m"] for i in infos)
    assert turned > math.pi, f"the spin turned only {math.degrees(turned):.0f} degrees"
    assert abs(distance) < 0.01 * WALKED_MIN_DISTANCE_M
    assert sum(i["power_w"] for i in infos) > 0.0
    assert not walked(distance)
    assert episode_cot(env, infos, min_distance_m=WALKED_MIN_DISTANCE_M) is None


@pytest.mark.parametrize(
    ("name", "policy", "walks"),
    [
        ("standing", lambda t: np.zeros(18, dtype=np.float32), False),
        ("random torques", lambda t: RANDOM_TORQUES[t], False),
        ("tripod gait", lambda t: tripod_gait(t, 0.02), True),
    ],
)
def test_walked_threshold_separates_standing_and_random_torques_from_a_gait(name, policy, walks):
    """:data:`WALKED_MIN_DISTANCE_M` against whole episodes: standing and random torques stay an
    order of magnitude below it, the scripted tripod gait clearly above it (its docstring)."""
    env = gym.make(ENV_ID)
    env.reset(seed=7)
    distance = sum(i["distance_m"] for i in run_episode(env, policy))
    assert walked(distance) == walks
    if walks:
        assert distance > 1.5 * WALKED_MIN_DISTANCE_M, f"{name}: {distance:.3f} m"
    else:
        assert abs(distance) < 0.2 * WALKED_MIN_DISTANCE_M, f"{name}: {distance:.3f} m"


def test_walked_is_the_documented_threshold_and_checks_its_input():
    assert WALKED_MIN_DISTANCE_M == 1.0
    assert walked(1.0) and not walked(0.999) and walked(0.5, min_distance_m=0.5)
    for bad in ({"distance_m_total": math.nan}, {"distance_m_total": "2"}, {"min_distance_m": 0}):
        with pytest.raises(ValueError, match="walked: (distance_m_total|min_distance_m)"):
            walked(**{"distance_m_total": 2.0, **bad})


def test_random_initial_yaw_turns_the_start_and_keeps_the_rest():
    """Off: every episode faces +x. On: the yaw is drawn from the env's seed (reproducible,
    spread over the circle), the hinges' jitter is the same as without it, and the robot
    walks head first whichever way it faces."""
    default = gym.make(ENV_ID)
    plain, _ = default.reset(seed=3)
    assert yaw_of(default.unwrapped.physics.data.qpos) == 0.0
    env = gym.make(ENV_ID, random_initial_yaw=True)
    qpos = env.unwrapped.physics.data.qpos
    yaws = []
    for seed in range(8):
        obs, _ = env.reset(seed=seed)
        yaws.append(yaw_of(qpos))
        if seed == 3:
            np.testing.assert_array_equal(obs[:48], plain[:48])
            env.reset(seed=3)
            assert yaw_of(qpos) == yaws[-1]
    assert np.ptp(np.cos(yaws)) > 1.0 and np.ptp(np.sin(yaws)) > 1.0
    env.reset(seed=5)
    start = qpos[0:2].copy()
    infos = run_episode(env, lambda t: tripod_gait(t, 0.02), steps=250)
    heading = np.array([math.cos(yaws[5]), math.sin(yaws[5])])
    assert sum(i["distance_m"] for i in infos) > 0.3
    assert float((qpos[0:2] - start) @ heading) > 0.3


def test_flipped_start_terminates():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    with physics.reset_context():
        physics.named.data.qpos["root"] = [0.0, 0.0, 0.3, 0.0, 1.0, 0.0, 0.0]  # upside down
    _, reward, terminated, truncated, info = env.step(np.zeros(18, dtype=np.float32))
    assert terminated and not truncated
    assert info["reward_terms"]["survive"] == 0.0
    assert reward == info["reward_terms"]["forward"]


@pytest.mark.parametrize(("threshold", "ends"), [(0.5, True), (0.2, False)])
def test_upright_threshold_is_the_fall_criterion(threshold, ends):
    env = gym.make(ENV_ID, upright_threshold=threshold)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    tilt = math.radians(70.0)  # uprightness cos(70 deg) = 0.342, held in the air
    with physics.reset_context():
        physics.named.data.qpos["root"] = [0, 0, 1.0, math.cos(tilt / 2), math.sin(tilt / 2), 0, 0]
    _, _, terminated, _, _ = env.step(np.zeros(18, dtype=np.float32))
    assert physics.torso_upright() == pytest.approx(math.cos(tilt), abs=1e-3)
    assert terminated == ends


def test_reward_terms_sum_exactly_and_alpha_scales_only_the_energy_term():
    actions = random_actions(60, seed=1) * 1.3  # some out of range: clipped, then penalised
    runs = {}
    for alpha in (0.0, 0.3, 1.0):
        env = gym.make(ENV_ID, alpha=alpha)
        obs, _ = env.reset(seed=5)
        runs[alpha] = [(obs, None, None)]
        for action in actions:
            obs, reward, _, _, info = env.step(action)
            terms = info["reward_terms"]
            assert list(terms) == ["forward", "survive", "energy"]
            assert sum(terms.values()) == reward
            clipped = np.clip(action, -1.0, 1.0).astype(np.float32).astype(np.float64)
            assert terms["energy"] == -alpha * float(clipped @ clipped)
            assert terms["forward"] == info["x_velocity"]
            runs[alpha].append((obs, reward, terms))
    for (obs0, _, terms0), (obs3, _, terms3), (obs1, _, terms1) in zip(*runs.values(), strict=True):
        np.testing.assert_array_equal(obs0, obs3)
        np.testing.assert_array_equal(obs0, obs1)
        if terms0 is None:
            continue
        for key in ("forward", "survive"):
            assert terms0[key] == terms3[key] == terms1[key]
        assert terms3["energy"] == 0.3 * terms1["energy"]
        assert terms0["energy"] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"alpha": -0.1}, "alpha"),
        ({"alpha": 1.01}, "alpha"),
        ({"alpha": math.nan}, "alpha"),
        ({"alpha": "0.5"}, "alpha"),
        ({"alpha": True}, "alpha"),
        ({"upright_threshold": 1.0}, "upright_threshold"),
        ({"upright_threshold": -1.5}, "upright_threshold"),
        ({"reset_noise_scale": -0.01}, "reset_noise_scale"),
        ({"reset_noise_scale": math.inf}, "reset_noise_scale"),
        ({"random_initial_yaw": 1}, "random_initial_yaw"),
        ({"forward_reward_weight": -1.0}, "forward_reward_weight"),
        ({"survive_reward": math.inf}, "survive_reward"),
        ({"speed": 2.0}, "unknown kwarg"),
        ({"random": 3}, "unknown kwarg"),
        ({"width": 0}, "width"),
        ({"height": 2.5}, "height"),
    ],
)
def test_bad_kwargs_raise_a_clear_value_error(kwargs, message):
    with pytest.raises(ValueError, match=f"HexapodTorque-v0: {message}"):
        gym.make(ENV_ID, **kwargs)


def test_unknown_render_mode_is_refused():
    with pytest.raises(ValueError, match="HexapodTorque-v0: render_mode"):
        HexapodTorqueEnv(render_mode="human")


def test_alpha_range_ends_are_accepted():
    for alpha in (0.0, 1, 0.8):
        assert gym.make(ENV_ID, alpha=alpha).unwrapped.task.alpha == float(alpha)


def test_reset_jitters_only_the_hinges_with_the_seed():
    env = gym.make(ENV_ID, reset_noise_scale=0.05)
    first, _ = env.reset(seed=3)
    again, _ = env.reset(seed=3)
    other, _ = env.reset(seed=4)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first[:24], other[:24])
    q = first[:24].reshape(6, 4)
    assert np.all(np.abs(q[:, :3]) <= 0.05) and np.any(q[:, :3] != 0.0)
    np.testing.assert_array_equal(q[:, 3], 0.0)  # wrist slides start at rest
    still, _ = gym.make(ENV_ID, reset_noise_scale=0.0).reset(seed=3)
    np.testing.assert_array_equal(still[:48], 0.0)


def test_info_keys_and_cot_of_a_scripted_walk_match_mujoco():
    """Power, distance and mass in ``info`` against MuJoCo's own data, and the CoT from them
    against a CoT integrated here from joint torques, joint velocities and torso positions."""
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    model, data = env.unwrapped.physics.model.ptr, env.unwrapped.physics.data.ptr
    dofs = [model.joint(name).dofadr[0] for name in ACTUATED_JOINTS]
    dt = model.opt.timestep * N_SUBSTEPS
    mass = float(np.sum(model.body_mass))
    energy_j, travelled, infos = 0.0, 0.0, []
    for t in range(150):
        qpos_before = data.qpos[0:7].copy()
        _, _, _, _, info = env.step(tripod_gait(t, dt))
        power = float(np.sum(np.abs(data.qfrc_actuator[dofs] * data.qvel[dofs])))
        assert info["power_w"] == pytest.approx(power, rel=1e-9, abs=1e-12)
        assert info["power_w"] == env.unwrapped.physics.actuator_power()
        progress = heading_progress(qpos_before, data.qpos[0:7])
        assert info["distance_m"] == pytest.approx(progress, rel=1e-9, abs=1e-15)
        travelled += progress
        assert info["x_velocity"] == pytest.approx(info["distance_m"] / dt, rel=1e-12)
        assert info["total_mass_kg"] == mass
        assert info["clipped_actions"] == 0 and info["sim_unstable"] is False
        energy_j += power * dt
        infos.append(info)
    assert travelled > 0.1
    expected = energy_j / (mass * 9.81 * travelled)
    cot = episode_cot(env, infos)
    assert cot == pytest.approx(expected, rel=1e-9)
    assert 0.1 < cot < 50.0


def test_walking_backwards_has_no_cost_of_transport():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    dt = env.unwrapped.dt
    flip_yaw = np.tile([-1.0, 1.0, 1.0], len(LEGS)).astype(np.float32)
    infos = [env.step(flip_yaw * tripod_gait(t, dt))[4] for t in range(100)]
    distance = [i["distance_m"] for i in infos]
    assert sum(distance) < -0.05
    power = [i["power_w"] for i in infos]
    assert min(power) >= 0.0 and sum(power) > 0.0
    assert cost_of_transport(power, distance, infos[0]["total_mass_kg"], dt) is None


def test_huge_timestep_blow_up_never_raises():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    model = env.unwrapped.physics.model
    model.opt.timestep = 1.0
    unstable = False
    for action in random_actions(20).astype(np.float32):
        obs, reward, _, truncated, info = env.step(action)
        assert env.observation_space.contains(obs) and math.isfinite(reward)
        if info["sim_unstable"]:
            unstable = truncated
            break
    assert unstable
    model.opt.timestep = 0.005
    env.reset(seed=0)
    assert not env.step(np.zeros(18, dtype=np.float32))[4]["sim_unstable"]


_NO_GL = re.compile(r"\b(gl|egl|opengl|glfw|osmesa|gladloadgl|display|context)\b", re.IGNORECASE)
"""Words (whole words only) by which a missing GL backend's error message is recognised."""


def _open_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # a missing GL backend shows up as many exception types
        if _NO_GL.search(str(exc)):
            pytest.skip(f"no GL backend for rendering: {exc}")
        raise


def test_render_shows_all_six_legs_from_the_tracking_camera():
    env = gym.make(ENV_ID, render_mode="rgb_array", width=320, height=240)
    env.reset(seed=0)
    for t in range(100):  # walk away from the origin: the camera must follow
        env.step(tripod_gait(t, env.unwrapped.dt))
    model, data = env.unwrapped.physics.model.ptr, env.unwrapped.physics.data.ptr
    _open_renderer(model, 240, 320).close()
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert float(frame.std()) > 10.0
    segmenter = _open_renderer(model, 240, 320)
    segmenter.enable_segmentation_rendering()
    segmenter.update_scene(data, camera="track")
    segments = segmenter.render()
    ids, kinds = segments[..., 0], segments[..., 1]
    segmenter.close()
    env.close()
    geoms = ids[kinds == mujoco.mjtObj.mjOBJ_GEOM]
    pixels = np.bincount(geoms, minlength=model.ngeom)
    for leg in LEGS:
        body_ids = [model.body(f"{part}_{leg}").id for part in ("femur", "tibia", "foot")]
        leg_pixels = pixels[np.isin(model.geom_bodyid, body_ids)].sum()
        assert leg_pixels > 30, f"leg {leg} is hardly visible ({leg_pixels} pixels)"
    torso_pixels = pixels[model.geom("torso").id]
    assert 0.02 < torso_pixels / ids.size < 0.6
