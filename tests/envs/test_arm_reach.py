"""``SnnBench/ArmReachDense-v0`` / ``ArmReachSparse-v0`` and ``ProximityCurriculum``.

(Importing ``snn_bench.envs.arm_reach`` imports ``snn_bench``, which registers the ids.)

The physics is checked against numbers computed here independently of PyBullet: the effector
position from a forward kinematics written from the link lengths of ``shared/spec/envs.md``
section 2, and table crossings from the table's box dimensions.
"""

from __future__ import annotations

import gc
import math
import pickle
from pathlib import Path

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils import seeding
from snn_bench.envs.arm_reach import (
    GOAL_BATCH,
    GOAL_MAX_DRAWS,
    TABLE_TOP_Z,
    TABLE_X,
    TABLE_Y,
    ArmReachEnv,
    ProximityCurriculum,
    UniformBox,
)

IDS = ("SnnBench/ArmReachDense-v0", "SnnBench/ArmReachSparse-v0")
SHOULDER_Z = 1.11
UPPER_ARM = 0.35
FOREARM, FOREARM_LOWER, WRIST, HAND = 0.15, 0.25, 0.065, 0.10  # sum: 0.565 m to the effector
SPEC_LIMITS = [(-math.pi / 2, math.pi / 2), (-math.pi / 2, 0.0), (0.0, math.pi)]


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    if axis == "z":
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # about +y


def _forward_kinematics(q: np.ndarray) -> np.ndarray:
    """Effector position of the six joint angles, by chaining rotations and link offsets.

    Joint 1 turns about z at the shoulder, joint 2 about -y (negative tilts forward, +x),
    joint 3 about +y at the end of the upper arm, joint 4 about the forearm's axis 0.15 m
    further, joint 5 about y 0.25 m further, joint 6 about the hand's axis 0.065 m further;
    the effector is 0.10 m beyond joint 6.
    """
    up = np.array([0.0, 0.0, 1.0])
    rot = _rot("z", q[0]) @ _rot("y", -q[1])
    pos = np.array([0.0, 0.0, SHOULDER_Z]) + rot @ (UPPER_ARM * up)
    rot = rot @ _rot("y", q[2])
    pos = pos + rot @ (FOREARM * up)
    rot = rot @ _rot("z", q[3])
    pos = pos + rot @ (FOREARM_LOWER * up)
    rot = rot @ _rot("y", q[4])
    pos = pos + rot @ (WRIST * up)
    rot = rot @ _rot("z", q[5])
    return pos + rot @ (HAND * up)


def _make(env_id: str = IDS[0], **kwargs) -> ArmReachEnv:
    return gym.make(env_id, **kwargs)


def _arm_states(env) -> list[float]:
    physics = env.unwrapped.physics
    return [s[0] for s in p.getJointStates(physics.arm, range(6), physicsClientId=physics.client)]


def _rollout(env, seed: int, actions: np.ndarray) -> list:
    """Observations, rewards, flags and infos of a seeded run of ``actions`` with resets."""
    record = [env.reset(seed=seed)]
    for action in actions:
        step = env.step(action)
        record.append(step)
        if step[2] or step[3]:
            record.append(env.reset())
    return record


def _assert_same(a, b) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for u, v in zip(x, y, strict=True):
            if isinstance(u, np.ndarray):
                np.testing.assert_array_equal(u, v)
            else:
                assert u == v


def test_joint_limits_and_lengths_are_the_specs():
    env = _make()
    physics = env.unwrapped.physics
    np.testing.assert_allclose(
        np.c_[physics.joint_low[:3], physics.joint_high[:3]], SPEC_LIMITS, atol=1e-12
    )
    env.reset(seed=0)
    assert env.unwrapped.effector_position() == pytest.approx((0.0, 0.0, 1.11 + 0.915), abs=1e-6)
    client = physics.client
    centre_of_mass = p.getBasePositionAndOrientation(physics.arm, physicsClientId=client)[0]
    inertial_offset = p.getDynamicsInfo(physics.arm, -1, physicsClientId=client)[3]
    base_frame = np.subtract(centre_of_mass, inertial_offset)
    np.testing.assert_allclose(base_frame, (0.0, 0.0, 1.00), atol=1e-9)
    shoulder = p.getLinkState(physics.arm, 0, physicsClientId=client)[4]
    np.testing.assert_allclose(shoulder, (0.0, 0.0, 1.11), atol=1e-6)
    env.close()


def test_effector_matches_hand_derived_forward_kinematics():
    env = _make()
    physics = env.unwrapped.physics
    rng = np.random.default_rng(0)
    low, high = physics.joint_low, physics.joint_high
    for q in rng.uniform(low, high, size=(50, 6)):
        physics.place(q.tolist())
        np.testing.assert_allclose(physics.effector_position(), _forward_kinematics(q), atol=1e-6)
    env.close()


def test_observation_layout_and_normalisation():
    raw_env, norm_env = _make(normalize_obs=False), _make()
    raw, _ = raw_env.reset(seed=5)
    norm, _ = norm_env.reset(seed=5)
    action = norm_env.unwrapped.angles_to_action((0.3, -0.4, 0.6))
    raw, *_ = raw_env.step(action)
    norm, *_ = norm_env.step(action)
    env = raw_env.unwrapped
    q = np.array([*env.joint_angles])
    np.testing.assert_allclose(raw[:3], _forward_kinematics(q), atol=1e-6)
    np.testing.assert_allclose(raw[3:6], env.goal, atol=1e-6)
    np.testing.assert_allclose(raw[6:], [0.3, -0.4, 0.6, 0.0, 0.0, 0.0], atol=1e-6)
    shoulder = np.array([0.0, 0.0, 1.11])
    mid = np.array([0.0, -math.pi / 4, math.pi / 2, 0.0, 0.0, 0.0])
    half = np.array([math.pi / 2, math.pi / 4, math.pi / 2, math.pi, math.pi / 2, math.pi])
    expected = np.concatenate([raw[:3] - shoulder, raw[3:6] - shoulder, (raw[6:] - mid) / half])
    np.testing.assert_allclose(norm, expected, atol=1e-6)
    for e in (raw_env, norm_env):
        assert np.all(np.isfinite(e.observation_space.low))
        assert np.all(np.isfinite(e.observation_space.high))
        e.close()


def test_goals_lie_over_the_table_and_the_cylinder_marks_them():
    env = _make(normalize_obs=False)
    physics = env.unwrapped.physics
    heights = []
    for seed in range(40):
        obs, _ = env.reset(seed=seed)
        x, y, z = env.unwrapped.goal
        assert 0.13 <= x <= 0.87 and -0.57 <= y <= 0.57
        assert 1.13 <= z <= 1.50
        heights.append(z)
        np.testing.assert_allclose(obs[3:6], (x, y, z), atol=1e-6)
        np.testing.assert_allclose(
            _forward_kinematics([*env.unwrapped.goal_joint_angles, 0, 0, 0]), (x, y, z), atol=1e-6
        )
        cylinder = p.getBasePositionAndOrientation(physics.target, physicsClientId=physics.client)
        np.testing.assert_allclose(cylinder[0], (x, y, z), atol=1e-6)
    assert np.ptp(heights) > 0.15, "goal heights should spread over the band"
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_commanding_the_goal_joint_angles_succeeds(env_id):
    env = _make(env_id)
    for seed in range(30):
        env.reset(seed=seed)
        action = env.unwrapped.angles_to_action(env.unwrapped.goal_joint_angles)
        _, reward, terminated, truncated, info = env.step(action)
        assert info["is_success"] and terminated and not truncated
        assert not info["table_violation"]
        assert info["distance_to_goal"] < 1e-4
        assert reward == 10.0
    env.close()


def test_commanding_the_goal_joint_angles_succeeds_with_dynamic_motion():
    env = _make(motion="dynamic")
    for seed in range(8):
        env.reset(seed=seed)
        action = env.unwrapped.angles_to_action(env.unwrapped.goal_joint_angles)
        _, reward, terminated, _, info = env.step(action)
        assert info["is_success"] and terminated and reward == 10.0
        assert info["distance_to_goal"] < 0.005
    env.close()


@pytest.mark.parametrize("motion", ["kinematic", "dynamic"])
def test_a_pose_through_the_table_is_penalised_and_undone(motion):
    """Lying the upper arm flat over the table puts it 4.5 cm into the top (radius 0.045 m
    around z = 1.11 m, top face at 1.10 m)."""
    for env_id in IDS:
        env = _make(env_id, motion=motion)
        obs0, info0 = env.reset(seed=1)
        before = _arm_states(env)
        _, reward, terminated, truncated, info = env.step(
            env.unwrapped.angles_to_action((0.0, -math.pi / 2, 0.0))
        )
        obs, *_ = env.step(env.unwrapped.angles_to_action((0.0, 0.0, 0.0)))
        assert info["table_violation"] and not info["is_success"] and not terminated
        assert info["reward_terms"]["violation"] == -5.0
        if env_id.endswith("Dense-v0"):
            assert reward == pytest.approx(-5.0 - info0["distance_to_goal"], abs=1e-4)
            assert info["reward_terms"]["distance"] == -info["distance_to_goal"]
        else:
            assert reward == -5.0 and info["reward_terms"]["step"] == 0.0
        np.testing.assert_allclose(_arm_states(env), before, atol=1e-3)
        assert not env.unwrapped.physics.touches_table()
        np.testing.assert_allclose(obs, obs0, atol=1e-3)
        env.close()


def test_a_crossing_is_caught_on_the_way_not_only_at_the_end():
    """Swinging from one side of the arm to the other with the forearm pointing down: both
    ends are clear of the table (the arm stays in the plane x = 0, the table starts at
    x = 0.10), the middle of the path is not."""
    side = (-math.pi / 2, -1.2, 1.8)
    other_side = (math.pi / 2, -1.2, 1.8)
    assert _forward_kinematics([*other_side, 0, 0, 0])[2] < 1.0  # forearm reaches below the top
    caught = {}
    for substeps in (1, 8):
        env = _make(path_substeps=substeps)
        env.reset(seed=0)
        for q in ((side[0], 0.0, 0.0), side):
            assert not env.step(env.unwrapped.angles_to_action(q))[4]["table_violation"]
        _, _, _, _, info = env.step(env.unwrapped.angles_to_action(other_side))
        caught[substeps] = info["table_violation"]
        expected = side if caught[substeps] else other_side
        np.testing.assert_allclose(env.unwrapped.joint_angles[:3], expected, atol=1e-6)
        env.close()
    assert caught == {1: False, 8: True}


@pytest.mark.parametrize("env_id", IDS)
def test_rewards_follow_their_definition(env_id):
    env = _make(env_id)
    rng = np.random.default_rng(2)
    env.reset(seed=2)
    seen = set()
    for action in rng.uniform(-1, 1, size=(300, 3)).astype(np.float32):
        _, reward, terminated, truncated, info = env.step(action)
        terms = info["reward_terms"]
        assert reward == sum(terms.values())
        if info["is_success"]:
            expected = 10.0
        elif env_id.endswith("Dense-v0"):
            expected = -info["distance_to_goal"] + (-5.0 if info["table_violation"] else 0.0)
        else:
            expected = -5.0 if info["table_violation"] else -1.0
        assert reward == pytest.approx(expected, abs=1e-12)
        seen.add(info["table_violation"])
        if terminated or truncated:
            env.reset()
    assert seen == {True, False}
    env.close()


def test_episodes_last_tries_per_episode_reaches():
    assert gym.spec(IDS[0]).max_episode_steps is None
    for tries in (8, 3):
        env = _make(tries_per_episode=tries) if tries != 8 else _make()
        env.reset(seed=0)
        lefts = []
        for _ in range(tries):
            _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
            lefts.append(info["tries_left"])
            assert not terminated
        assert truncated and lefts == list(range(tries - 1, -1, -1))
        env.close()


def _reference_goal(env, rng: np.random.Generator) -> tuple[tuple, tuple]:
    """The goal draw as the module doc states it, every draw asked of PyBullet: uniform joint
    1-3 angles in batches of ``GOAL_BATCH``, the first whose PyBullet effector position lies in
    the region, that does not touch the table and whose path from the start pose is clear in
    ``path_substeps`` checked substeps (each placed, then queried)."""
    unwrapped, physics = env.unwrapped, env.unwrapped.physics
    margin = 0.03  # the default cylinder_radius
    x_lo, x_hi = TABLE_X[0] + margin, TABLE_X[1] - margin
    y_lo, y_hi = TABLE_Y[0] + margin, TABLE_Y[1] - margin
    z_lo, z_hi = (TABLE_TOP_Z + h for h in unwrapped.goal_height_range)
    low, high = physics.joint_low[:3], physics.joint_high[:3]
    n = unwrapped.path_substeps
    for _ in range(GOAL_MAX_DRAWS // GOAL_BATCH):
        for q in rng.uniform(low, high, size=(GOAL_BATCH, 3)).tolist():
            physics.place(q)
            x, y, z = physics.effector_position()
            if not (x_lo <= x <= x_hi and y_lo <= y <= y_hi and z_lo <= z <= z_hi):
                continue
            clear = True
            for k in range(1, n + 1):
                physics.place([k / n * a for a in q] if k < n else q)
                if physics.touches_table():
                    clear = False
                    break
            if clear:
                return tuple(q), (x, y, z)
    raise AssertionError("no goal")


@pytest.mark.parametrize(
    "kwargs", [{}, {"goal_height_range": (0.0, 0.06)}, {"path_substeps": 3}, {"path_substeps": 1}]
)
def test_goal_draws_are_the_reference_draws(kwargs):
    """The env skips draws by the closed-form kinematics and does not re-query the goal pose in
    its sweep; its goals must be exactly those of the plain draw, seed by seed."""
    env, referee = _make(**kwargs), _make(**kwargs)
    for seed in range(60):
        env.reset(seed=seed)
        rng, _ = seeding.np_random(seed)
        goal_q, goal = _reference_goal(referee, rng)
        assert env.unwrapped.goal_joint_angles == goal_q
        assert env.unwrapped.goal == goal
        assert env.unwrapped.np_random.bit_generator.state == rng.bit_generator.state
    env.close()
    referee.close()


def test_reset_reports_the_start_pose_it_reads():
    env = _make(normalize_obs=False)
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        effector = env.unwrapped.effector_position()
        assert tuple(obs[:3].tolist()) == tuple(np.float32(effector).tolist())
        assert info["distance_to_goal"] == math.dist(effector, env.unwrapped.goal)
    env.close()


def test_action_space_samples_like_gymnasium_box():
    box, ours = gym.spaces.Box(-1.0, 1.0, (3,), np.float32), _make().action_space
    assert isinstance(ours, UniformBox) and isinstance(ours, gym.spaces.Box)
    assert ours == box and repr(ours) == repr(box)
    for space in (
        UniformBox(-1.0, 1.0, (3,), np.float32),
        UniformBox(np.array([-2.0, 0.0]), np.array([3.0, 1e-3]), dtype=np.float64),
        UniformBox(-1.0, 1.0, (2, 4), np.float32),
    ):
        twin = gym.spaces.Box(space.low, space.high, space.shape, space.dtype)
        space.seed(11)
        twin.seed(11)
        for _ in range(500):
            a, b = space.sample(), twin.sample()
            assert a.dtype == b.dtype and a.shape == b.shape
            np.testing.assert_array_equal(a, b)
        assert space.np_random.bit_generator.state == twin.np_random.bit_generator.state
        assert pickle.loads(pickle.dumps(space)).sample().shape == space.shape
    with pytest.raises(gym.error.Error, match="mask"):
        ours.sample(mask=np.ones(3))
    with pytest.raises(ValueError, match="bounded"):
        UniformBox(-np.inf, 1.0, (3,))
    with pytest.raises(ValueError, match="float"):
        UniformBox(0, 5, (3,), np.int64)


def test_two_envs_never_share_pybullet_state():
    actions = np.random.default_rng(3).uniform(-1, 1, size=(40, 3)).astype(np.float32)
    alone = [_rollout(_make(), seed, actions) for seed in (1, 2)]
    a, b = _make(), _make()
    assert a.unwrapped.physics.client != b.unwrapped.physics.client
    together = [[a.reset(seed=1)], [b.reset(seed=2)]]
    for action in actions:
        for env, record in ((a, together[0]), (b, together[1])):
            step = env.step(action)
            record.append(step)
            if step[2] or step[3]:
                record.append(env.reset())
    for mine, reference in zip(together, alone, strict=True):
        _assert_same(mine, reference)


def _rss_mb() -> float:
    return int(Path("/proc/self/statm").read_text().split()[1]) * 4096 / 2**20


def test_each_env_owns_its_client_and_close_frees_it():
    env = _make()
    client = env.unwrapped.physics.client
    env.close()
    env.close()
    assert env.unwrapped.physics.closed
    assert p.getConnectionInfo(physicsClientId=client)["isConnected"] == 0
    unclosed = _make()
    client = unclosed.unwrapped.physics.client
    del unclosed
    gc.collect()
    assert p.getConnectionInfo(physicsClientId=client)["isConnected"] == 0

    clients = set()
    for i in range(60):
        env = _make()
        env.reset(seed=i)
        env.step(env.action_space.sample())
        clients.add(env.unwrapped.physics.client)
        env.close()
        if i == 9:
            rss = _rss_mb()
    assert len(clients) == 1, "a closed env's client id must be free for the next env"
    assert _rss_mb() - rss < 20.0


def test_pickled_copy_continues_the_same():
    actions = np.random.default_rng(4).uniform(-1, 1, size=(40, 3)).astype(np.float32)
    for motion in ("kinematic", "dynamic"):
        env = _make(motion=motion)
        env.reset(seed=4)
        for action in actions[:3]:
            env.step(action)
        copy = pickle.loads(pickle.dumps(env))
        assert copy.unwrapped.physics.client != env.unwrapped.physics.client
        runs = []
        for e in (env, copy):
            record = []
            for action in actions[3:]:
                step = e.step(action)
                record.append(step)
                if step[2] or step[3]:
                    record.append(e.reset())  # unseeded: the restored generator draws the goal
            runs.append(record)
        if motion == "kinematic":
            _assert_same(*runs)
        else:
            for x, y in zip(*runs, strict=True):
                np.testing.assert_allclose(x[0], y[0], atol=1e-6)
        env.close()
        copy.close()


def test_dynamic_motion_is_deterministic_and_recovers_from_a_blow_up():
    actions = np.random.default_rng(6).uniform(-1, 1, size=(12, 3)).astype(np.float32)
    _assert_same(
        _rollout(_make(motion="dynamic"), 6, actions), _rollout(_make(motion="dynamic"), 6, actions)
    )
    env = _make(motion="dynamic")
    obs0, _ = env.reset(seed=0)
    env.unwrapped.physics.set_joint_states([math.nan] * 6, [0.0] * 6)
    obs, reward, terminated, truncated, info = env.step(np.zeros(3, np.float32))
    assert info["sim_unstable"] and truncated and not terminated and reward == 0.0
    assert env.observation_space.contains(obs)
    np.testing.assert_array_equal(obs, obs0)
    env.reset(seed=0)
    _, reward, *_ = env.step(env.unwrapped.angles_to_action(env.unwrapped.goal_joint_angles))
    assert reward == 10.0
    env.close()


def test_rgb_array_shows_arm_table_and_cylinder(tmp_path):
    env = _make(render_mode="rgb_array")
    env.reset(seed=3)
    goal_q = np.array(env.unwrapped.goal_joint_angles)
    env.step(env.unwrapped.angles_to_action(0.8 * goal_q))
    frame = env.render()
    env.close()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
    iio.imwrite(tmp_path / "arm_reach.png", frame)
    rgb = frame.astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    red = (r > 150) & (g < 60) & (b < 60)  # the target cylinder
    wood = (r > 90) & (r - b > 40) & (g > 50) & (g - b > 15) & (r - g > 20)  # the table
    blue = (b > 100) & (b - r > 50)  # the arm's joint housings
    assert red.sum() > 30 and wood.sum() > 5000 and blue.sum() > 200


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"reward": "shaped"}, "reward"),
        ({"motion": "teleport"}, "motion"),
        ({"tries_per_episode": 0}, "tries_per_episode"),
        ({"path_substeps": 2.5}, "path_substeps"),
        ({"proximity": -0.1}, "proximity"),
        ({"proximity": math.nan}, "proximity"),
        ({"success_reward": math.inf}, "success_reward"),
        ({"step_penalty": "minus one"}, "step_penalty"),
        ({"tries_per_episode": "8"}, "tries_per_episode"),
        ({"goal_height_range": 0.3}, "goal_height_range"),
        ({"goal_height_range": (0.4, 0.1)}, "goal_height_range"),
        ({"settle_time": 0.001}, "settle_time"),
        ({"ramp_fraction": 0.0}, "ramp_fraction"),
        ({"render_mode": "human"}, "render_mode"),
    ],
)
def test_bad_kwargs_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ArmReachEnv(**kwargs)


def test_proximity_is_checked_when_changed():
    env = ArmReachEnv()
    env.proximity = 0.1
    assert env.proximity == 0.1
    with pytest.raises(ValueError, match="proximity"):
        env.proximity = 0.0
    env.close()


def test_unreachable_goal_band_is_reported():
    with pytest.raises(RuntimeError, match="goal_height_range"):
        ArmReachEnv(goal_height_range=(1.5, 2.0)).reset(seed=0)


def _oracle(env, scale: float = 1.0) -> np.ndarray:
    """Command ``scale`` times the goal's joint angles (1.0: exactly the goal)."""
    return env.unwrapped.angles_to_action(scale * np.array(env.unwrapped.goal_joint_angles))


def test_curriculum_shrinks_to_its_floor_when_the_agent_succeeds():
    env = ProximityCurriculum(_make())
    _, info = env.reset(seed=0)
    assert info["curriculum"] == {"proximity": 0.20, "success_rate": 0.0, "episodes": 0}
    seen = [info["curriculum"]["proximity"]]
    for _ in range(20 * 12):
        _, _, terminated, _, info = env.step(_oracle(env))
        assert terminated
        _, info = env.reset()
        if info["curriculum"]["proximity"] != seen[-1]:
            seen.append(info["curriculum"]["proximity"])
        assert env.unwrapped.proximity == info["curriculum"]["proximity"]
    expected = [max(0.02, 0.20 * 0.8**k) for k in range(12)]
    np.testing.assert_allclose(seen, expected)
    assert env.proximity == 0.02


def test_curriculum_holds_its_threshold_while_the_agent_fails():
    env = ProximityCurriculum(_make(), window=5)
    env.reset(seed=0)
    for _ in range(10):
        for _ in range(8):
            _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
        assert truncated and not terminated
        env.reset()
    assert info["curriculum"] == {"proximity": 0.20, "success_rate": 0.0, "episodes": 5}


def test_curriculum_threshold_decides_success():
    """A reach that ends several centimetres from the goal succeeds at the curriculum's 0.20 m
    but not at the plain env's 0.05 m."""
    for wrapped in (True, False):
        env = ProximityCurriculum(_make()) if wrapped else _make()
        env.reset(seed=8)
        _, _, _, _, info = env.step(_oracle(env, 0.9))
        assert 0.05 < info["distance_to_goal"] < 0.20
        assert info["is_success"] is wrapped


@pytest.mark.parametrize(
    "kwargs",
    [
        {"floor": 0.3},
        {"floor": 0.0},
        {"start": "wide"},
        {"success_threshold": 1.5},
        {"window": 0},
        {"shrink": 1.0},
    ],
)
def test_curriculum_refuses_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        ProximityCurriculum(_make(), **kwargs)


def test_curriculum_needs_a_proximity_env():
    with pytest.raises(ValueError, match="proximity"):
        ProximityCurriculum(gym.make("CartPole-v1"))
