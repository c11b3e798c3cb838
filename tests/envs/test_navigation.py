"""Mapless navigation (``envs/navigation.py``): sensing, kinematics, collisions, rewards, worlds,
curriculum and bad input, each checked against numbers computed independently in this file.
"""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest
import yaml
from scipy import ndimage
from snn_bench.envs import make_test_world, navigation
from snn_bench.envs._nav_world import WORLD_DIR, dump_world
from snn_bench.envs.navigation import (
    MaplessNavCurriculumEnv,
    MaplessNavEnv,
)

import snn_bench
from snn_bench.harness import released

BEAMS = np.radians(85.0 - 10.0 * np.arange(18))
REFERENCE = released.reference_dir() / "sddpg-navigation"
REFERENCE_TEST_WORLD = REFERENCE / "worlds" / "sddpg-test.json"
REFERENCE_STAGES = REFERENCE / "worlds" / "sddpg-training-stages.raw.json"


def rect(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def room(half: float, thickness: float = 0.5):
    o = half + thickness
    return [
        rect(-o, -o, o, -half),
        rect(-o, half, o, o),
        rect(-o, -half, -half, half),
        rect(half, -half, o, half),
    ]


def pair_world(pairs, obstacles=(), half=3.0, **extra) -> dict:
    return {
        "name": "hand-made",
        "collision_distance": extra.pop("collision_distance", 0.1),
        "walls": room(half),
        "obstacles": [list(map(list, p)) for p in obstacles],
        "pairs": [{"start": list(s), "goal": list(g)} for s, g in pairs],
        **extra,
    }


def edges_of(polygons) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points of every polygon edge."""
    a = np.concatenate([np.asarray(p, float) for p in polygons])
    b = np.concatenate([np.roll(np.asarray(p, float), -1, axis=0) for p in polygons])
    return a, b


def distance_to_edges(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest edge (orthogonal projection, clamped)."""
    p = points[:, None, :]
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0.0, 1.0)
    return np.min(np.linalg.norm(p - (a + t[..., None] * ab), axis=-1), axis=1)


def inside_any(points: np.ndarray, polygons) -> np.ndarray:
    """Even-odd point-in-polygon test against each polygon."""
    inside = np.zeros(len(points), dtype=bool)
    for poly in polygons:
        poly = np.asarray(poly, float)
        hit = np.zeros(len(points), dtype=bool)
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0), strict=True):
            straddles = (ya > points[:, 1]) != (yb > points[:, 1])
            with np.errstate(divide="ignore", invalid="ignore"):
                x_cross = xa + (points[:, 1] - ya) * (xb - xa) / (yb - ya)
            hit ^= straddles & (points[:, 0] < x_cross)
        inside |= hit
    return inside


def clearance_of(points, polygons) -> np.ndarray:
    a, b = edges_of(polygons)
    d = distance_to_edges(np.asarray(points, float).reshape(-1, 2), a, b)
    return np.where(inside_any(np.asarray(points, float).reshape(-1, 2), polygons), -1.0, d)


def homogeneous_ranges(pose, polygons, max_range: float) -> np.ndarray:
    """Lidar ranges by homogeneous-coordinate line intersection (independent of the env)."""
    x, y, yaw = pose
    a, b = edges_of(polygons)
    ones = np.ones((len(a), 1))
    edge_lines = np.cross(np.hstack([a, ones]), np.hstack([b, ones]))
    ranges = np.full(len(BEAMS), max_range)
    for j, angle in enumerate(yaw + BEAMS):
        d = np.array([math.cos(angle), math.sin(angle)])
        ray_line = np.cross([x, y, 1.0], [x + d[0], y + d[1], 1.0])
        meet = np.cross(edge_lines, ray_line)
        ok = np.abs(meet[:, 2]) > 1e-12
        point = meet[ok, :2] / meet[ok, 2:3]
        along = point - a[ok]
        seg = b[ok] - a[ok]
        s = np.sum(along * seg, axis=1) / np.sum(seg * seg, axis=1)
        t = (point - [x, y]) @ d
        valid = (s >= -1e-12) & (s <= 1 + 1e-12) & (t >= 0)
        if valid.any():
            ranges[j] = min(max_range, float(t[valid].min()))
    return ranges


# --- sensing --------------------------------------------------------------------------------


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, math.pi / 4])
def test_lidar_in_a_square_room_matches_the_closed_form(yaw):
    env = MaplessNavEnv(world=pair_world([((0.0, 0.0, yaw), (1.0, 1.0))], half=2.0))
    _, info = env.reset(seed=0)
    angles = yaw + BEAMS
    expected = 2.0 / np.maximum(np.abs(np.cos(angles)), np.abs(np.sin(angles)))
    np.testing.assert_allclose(info["scan_m"], expected, rtol=0, atol=1e-12)


HAND_MADE = [
    [[-2.0, 1.0], [-1.0, 1.2], [-1.5, 2.0]],  # triangle
    [[0.5, 0.5], [2.0, 0.5], [2.0, 1.0], [1.0, 1.0], [1.0, 2.2], [0.5, 2.2]],  # L shape
    [[-1.5, -2.0], [-0.3, -1.2], [-0.5, -0.9], [-1.7, -1.7]],  # rotated bar
    [[1.0, -1.5], [2.4, -1.5], [2.4, -1.48], [1.0, -1.48]],  # 2 cm sliver
    [[-2.6, -0.4], [-2.2, -0.4], [-2.2, 0.4], [-2.6, 0.4]],  # box near the wall
]


def test_lidar_matches_an_independent_ray_segment_computation():
    rng = np.random.default_rng(0)
    polygons = room(3.0) + HAND_MADE
    poses = []
    while len(poses) < 60:
        x, y = rng.uniform(-2.9, 2.9, 2)
        if clearance_of([x, y], polygons)[0] > 0.15:
            poses.append((x, y, rng.uniform(-math.pi, math.pi)))
    world = pair_world([(p, (0.0, 0.0)) for p in poses], HAND_MADE)
    for max_range in (10.0, 1.5):
        env = MaplessNavEnv(world=world, lidar_max_range=max_range)
        for i, pose in enumerate(poses):
            _, info = env.reset(seed=0, options={"pair": i})
            expected = homogeneous_ranges(pose, polygons, max_range)
            np.testing.assert_allclose(info["scan_m"], expected, rtol=0, atol=1e-9, err_msg=f"{i}")


def test_observation_encodes_goal_velocity_and_beams():
    goal_left = pair_world([((0.0, 0.0, 0.0), (0.0, 2.0))])
    env = MaplessNavEnv(world=goal_left)
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (22,)
    assert obs[0] == pytest.approx(math.pi / 2) and obs[1] == pytest.approx(0.3 / 2.0)
    assert obs[2] == 0.0 and obs[3] == 0.0
    np.testing.assert_allclose(obs[4:], np.minimum(1, 0.35 / info["scan_m"]), rtol=1e-6)
    obs, *_ = env.step(np.array([-1.0, 1.0], dtype=np.float32))  # left 0.05, right 0.5 m/s
    assert obs[2] == pytest.approx(0.275) and obs[3] == pytest.approx(1.8)
    obs, *_ = env.step(np.array([1.0, 1.0], dtype=np.float32))
    assert obs[2] == pytest.approx(0.5) and obs[3] == 0.0
    assert env.observation_space.contains(obs)


def test_lidar_noise_is_seeded_and_of_the_stated_size():
    world = pair_world([((0.0, 0.0, 0.0), (1.0, 1.0))], half=2.0)
    clean = MaplessNavEnv(world=world).reset(seed=0)[1]["scan_m"]
    noisy = [
        MaplessNavEnv(world=world, lidar_noise=True).reset(seed=s)[1]["scan_m"] for s in range(40)
    ]
    again = MaplessNavEnv(world=world, lidar_noise=True).reset(seed=3)[1]["scan_m"]
    np.testing.assert_array_equal(again, noisy[3])
    errors = np.array(noisy) - clean
    assert 0.008 < errors.std() < 0.012 and abs(errors.mean()) < 0.002


# --- kinematics and collisions --------------------------------------------------------------


def reference_step(pose, action, polygons, threshold):
    """Brute force: every 0.01 s substep on the exact unicycle arc, each checked for collision."""
    left, right = 0.05 + (np.clip(np.asarray(action, np.float64), -1, 1) + 1) * 0.225
    v, omega = (left + right) / 2, (right - left) / 0.25
    a, b = edges_of(polygons)
    x, y, yaw = pose
    for k in range(1, 11):
        t = 0.01 * k
        if abs(omega) > 1e-12:
            px = x + v / omega * (math.sin(yaw + omega * t) - math.sin(yaw))
            py = y - v / omega * (math.cos(yaw + omega * t) - math.cos(yaw))
        else:
            px, py = x + v * t * math.cos(yaw), y + v * t * math.sin(yaw)
        if distance_to_edges(np.array([[px, py]]), a, b)[0] < threshold:
            return (px, py, yaw + omega * t), True
    return (px, py, yaw + omega * t), False


def test_kinematics_and_substep_collisions_match_a_brute_force_reference():
    data = json.loads((WORLD_DIR / "stage4.json").read_text())
    polygons = data["walls"] + data["obstacles"]
    env = gym.make("SnnBench/MaplessNav-Stage4-v0")
    rng = np.random.default_rng(1)
    _, info = env.reset(seed=4)
    collisions = 0
    for _ in range(1500):
        action = rng.uniform(-1, 1, 2).astype(np.float32)
        expected, collided = reference_step(info["pose"], action, polygons, 0.35)
        _, _, terminated, truncated, info = env.step(action)
        assert info["collision"] == collided
        np.testing.assert_allclose(info["pose"][:2], expected[:2], rtol=0, atol=1e-9)
        assert math.remainder(info["pose"][2] - expected[2], 2 * math.pi) == pytest.approx(
            0, abs=1e-9
        )
        collisions += collided
        if terminated or truncated:
            _, info = env.reset()
    assert collisions >= 5


@pytest.mark.parametrize("threshold", [0.003, 0.05, 0.18, 0.35])
def test_the_robot_cannot_pass_through_a_thin_wall_at_full_speed(threshold):
    # a 2 mm wall: 0.05 m control steps would jump it (x = 1.00 -> 1.05); 5 mm substeps cannot
    wall = rect(1.013, -1.0, 1.015, 1.0)
    world = pair_world([((0.0, 0.0, 0.0), (-2.0, 0.0))], [wall], collision_distance=threshold)
    env = MaplessNavEnv(world=world)
    env.reset(seed=0)
    for _ in range(40):
        _, reward, terminated, _, info = env.step(np.ones(2, dtype=np.float32))
        assert info["pose"][0] < 1.013
        if terminated:
            break
    assert info["collision"] and reward == -20.0
    first_bad = next(k for k in range(1, 400) if 1.013 - 0.005 * k < threshold)
    assert info["pose"][0] == pytest.approx(0.005 * first_bad, abs=1e-9)
    assert info["path_m"] == pytest.approx(0.005 * first_bad, abs=1e-9)


# --- rewards --------------------------------------------------------------------------------


def test_progress_success_and_collision_rewards():
    world = pair_world([((0.0, 0.0, 0.0), (0.62, 0.0)), ((2.0, 0.0, 0.0), (-2.0, 0.0))])
    env = MaplessNavEnv(world=world)
    _, info = env.reset(seed=0, options={"pair": 0})
    rewards = []
    while True:
        d_prev = info["distance_to_goal"]
        _, reward, terminated, truncated, info = env.step(np.ones(2, dtype=np.float32))
        assert sum(info["reward_terms"].values()) == reward and not truncated
        rewards.append(reward)
        if terminated:
            break
        assert reward == pytest.approx(15 * (d_prev - info["distance_to_goal"]))
        assert reward == pytest.approx(0.75)
    assert info["is_success"] and not info["collision"] and rewards[-1] == 30.0
    assert len(rewards) == 3 and info["distance_to_goal"] == pytest.approx(0.47)
    # the wall face is at x = 3: the robot stops at the first substep within 0.1 m of it
    _, info = env.reset(options={"pair": 1})
    for _ in range(30):
        _, reward, terminated, _, info = env.step(np.ones(2, dtype=np.float32))
        if terminated:
            break
    assert info["collision"] and not info["is_success"] and reward == -20.0
    assert info["reward_terms"] == {"goal": 0.0, "collision": -20.0, "progress": 0.0}
    assert info["pose"][0] == pytest.approx(2.905, abs=1e-9)


def test_reward_numbers_are_kwargs():
    world = pair_world([((0.0, 0.0, 0.0), (0.62, 0.0))])
    env = MaplessNavEnv(world=world, goal_reward=5.0, goal_radius=0.6, progress_reward_weight=2.0)
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.ones(2, dtype=np.float32))
    assert terminated and reward == 5.0 and info["is_success"]
    env = MaplessNavEnv(world=world, progress_reward_weight=2.0)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.ones(2, dtype=np.float32))
    assert reward == pytest.approx(2.0 * 0.05)
    env = MaplessNavEnv(world=world, collision_reward=-1.0, collision_distance=2.96)
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.ones(2, dtype=np.float32))
    assert terminated and info["collision"] and reward == -1.0


def go_to_goal(obs: np.ndarray) -> np.ndarray:
    """A proportional controller on the goal heading, slowing down near obstacles ahead."""
    heading = float(obs[0])
    speed = 0.9 - 0.9 * min(1.0, abs(heading))
    return np.clip([speed - 2.5 * heading, speed + 2.5 * heading], -1, 1).astype(np.float32)


GO_TO_GOAL_BOUNDS = {1: (0.9, 1.0), 2: (0.0, 0.5), 3: (0.0, 0.1), 4: (0.0, 0.5)}
"""Success-rate bounds of the scripted controller per stage: it solves the free room; the
walls of the paper's stages 2-4 stand in its straight line (measured, seed 0, 50 episodes:
50, 5, 0 and 6 successes)."""


@pytest.mark.parametrize("stage", [1, 2, 3, 4])
def test_the_scripted_go_to_goal_baseline_on_each_stage(stage, record_property):
    env = gym.make(f"SnnBench/MaplessNav-Stage{stage}-v0")
    successes, collisions, episodes = 0, 0, 50
    obs, _ = env.reset(seed=0)
    for _ in range(episodes):
        while True:
            obs, _, terminated, truncated, info = env.step(go_to_goal(obs))
            if terminated or truncated:
                successes += info["is_success"]
                collisions += info["collision"]
                obs, _ = env.reset()
                break
    record_property("go_to_goal_success_rate", successes / episodes)
    print(f"\nstage {stage}: go-to-goal {successes}/{episodes} goals, {collisions} collisions")
    low, high = GO_TO_GOAL_BOUNDS[stage]
    assert low <= successes / episodes <= high


# --- worlds ---------------------------------------------------------------------------------


def free_components(polygons, clearance: float, lo: float, hi: float, cell: float = 0.1):
    """Connected components of grid cells whose centre keeps ``clearance`` from every polygon."""
    centres = np.arange(lo + cell / 2, hi, cell)
    xs, ys = np.meshgrid(centres, centres, indexing="ij")
    points = np.column_stack([xs.ravel(), ys.ravel()])
    free = (clearance_of(points, polygons) > clearance).reshape(xs.shape)
    labels, _ = ndimage.label(free)
    return lambda p: labels[tuple(((np.asarray(p) - lo) // cell).astype(int).T)]


def test_generated_test_world_pairs_are_far_apart_clear_and_connected():
    data = json.loads((WORLD_DIR / "generated-test.json").read_text())
    polygons = data["walls"] + data["obstacles"]
    assert len(data["obstacles"]) == 30 and len(data["pairs"]) == 200
    starts = np.array([p["start"][:2] for p in data["pairs"]])
    goals = np.array([p["goal"] for p in data["pairs"]])
    assert np.all(np.linalg.norm(goals - starts, axis=1) >= 10.0)
    assert np.all(clearance_of(starts, polygons) >= 0.8)
    assert np.all(clearance_of(goals, polygons) >= 0.8)
    component = free_components(polygons, 0.18, -10.0, 10.0)
    assert np.all(component(starts) > 0)
    np.testing.assert_array_equal(component(starts), component(goals))
    assert len(set(component(starts).tolist())) == 1


def test_the_test_world_file_is_what_its_generator_writes():
    path = WORLD_DIR / "generated-test.json"
    assert dump_world(make_test_world.generate()) == path.read_text()
    assert make_test_world.main(["--check"]) == 0
    env = gym.make("SnnBench/MaplessNav-Test-v0", world="generated-test")
    assert env.unwrapped._sim.worlds[0].name == "generated-test"


def test_the_generator_knobs_change_the_world_and_bad_knobs_are_refused():
    data = make_test_world.generate(7, n_obstacles=45, obstacle_gap=0.5, pair_clearance=0.5)
    polygons = data["walls"] + data["obstacles"]
    starts = np.array([p["start"][:2] for p in data["pairs"]])
    goals = np.array([p["goal"] for p in data["pairs"]])
    assert len(data["obstacles"]) == 45 and data["clearance"] == 0.5
    assert (
        clearance_of(starts, polygons).min() >= 0.5 and clearance_of(goals, polygons).min() >= 0.5
    )
    assert clearance_of(starts, polygons).min() < 0.8  # closer than the default clearance allows
    with pytest.raises(ValueError, match="could not place obstacle"):
        make_test_world.generate(n_obstacles=400)
    with pytest.raises(ValueError, match="obstacle_gap must be a number"):
        make_test_world.generate(obstacle_gap=-1.0)
    with pytest.raises(ValueError, match="n_obstacles must be an integer"):
        make_test_world.generate(n_obstacles=2.5)


def test_the_default_test_world_is_the_authors_evaluation_world():
    data = json.loads((WORLD_DIR / "test.json").read_text())
    assert len(data["obstacles"]) == 33 and len(data["pairs"]) == 200
    assert "combra-lab/spiking-ddpg-mapless-navigation" in data["reference"]
    assert "MIT" in data["reference"] and "IROS 2020" in data["reference"]
    if not REFERENCE_TEST_WORLD.is_file():
        pytest.skip(f"the authors' world is not here: {REFERENCE_TEST_WORLD}")
    theirs = json.loads(REFERENCE_TEST_WORLD.read_text())
    for key in ("walls", "obstacles", "pairs", "collision_distance"):
        assert data[key] == theirs[key], key


def test_test_env_plays_the_pairs_in_turn():
    env = gym.make("SnnBench/MaplessNav-Test-v0")
    pairs = json.loads((WORLD_DIR / "test.json").read_text())["pairs"]
    played = [env.reset(seed=0)[1]["pair"]] + [env.reset()[1]["pair"] for _ in range(3)]
    assert played == [0, 1, 2, 3]
    _, info = env.reset(options={"pair": 199})
    assert info["pair"] == 199 and env.reset()[1]["pair"] == 0
    _, info = env.reset(options={"pair": 42})
    np.testing.assert_allclose(info["pose"][:2], pairs[42]["start"][:2])
    np.testing.assert_array_equal(info["goal"], pairs[42]["goal"])
    assert env.unwrapped._sim.fs[0, 10] == 0.18  # the footprint is the collision distance


def _line_blocked(p, q, polygons) -> bool:
    samples = np.linspace(p, q, 400)
    return bool(np.any(inside_any(samples, polygons)))


@pytest.mark.parametrize("stage", [1, 2, 3, 4])
def test_drawn_stages_sample_by_their_rules(stage):
    data = json.loads((WORLD_DIR / f"drawn-stage{stage}.json").read_text())
    polygons = data["walls"] + data["obstacles"]
    env = gym.make(f"SnnBench/MaplessNav-Stage{stage}-v0", world=f"drawn-stage{stage}")
    component = free_components(polygons, 0.35, -6.0, 6.0)
    starts, goals, yaws = [], [], []
    for seed in range(60):
        _, info = env.reset(seed=seed)
        starts.append(info["pose"][:2])
        goals.append(info["goal"])
        yaws.append(info["pose"][2])
    starts, goals = np.array(starts), np.array(goals)
    gap = np.linalg.norm(goals - starts, axis=1)
    assert np.all(clearance_of(goals, polygons) >= 0.5)
    assert np.all(clearance_of(starts, polygons) >= 0.5)
    np.testing.assert_array_equal(component(starts), component(goals))
    assert np.all(component(starts) > 0)
    assert np.ptp(yaws) > 4.0  # yaw uniform over the circle
    if stage == 1:
        assert np.all(starts == 0.0) and np.all(np.abs(goals) <= 3.5) and np.all(gap >= 1.0)
    elif stage == 2:
        assert np.all(np.max(np.abs(goals), axis=1) >= 2.6) and np.all(gap >= 3.0)
    elif stage == 3:
        assert all(
            _line_blocked(s, g, data["obstacles"]) for s, g in zip(starts, goals, strict=True)
        )
    else:
        assert np.all(gap >= 5.0)


def _paper_rules(stage: int) -> dict:
    """The authors' sampling rules of ``stage`` from the shipped world file, spelled out."""
    data = json.loads((WORLD_DIR / f"stage{stage}.json").read_text())
    grid = data["goal_grid"]
    return {
        "env_range": grid["region"],
        "ring": grid["ring"],
        "exclude": grid["exclude"],
        "start": data["start_grid"],
        "min_distance": data["min_start_goal_distance"],
        "polygons": data["walls"] + data["obstacles"],
    }


def _authors_goal_grid(rules: dict) -> np.ndarray:
    """Their ``gen_goal_position_list``: an ``np.mgrid`` over the range at 0.1 m, keeping points
    0.5 m from the first polygon's outline and 0.5 m from (and outside) every other one."""
    x0, y0, x1, y1 = rules["env_range"]
    xs, ys = np.mgrid[x0:x1:0.1, y0:y1:0.1]
    points = np.column_stack([xs.ravel(), ys.ravel()])
    keep = distance_to_edges(points, *edges_of([rules["ring"]])) >= 0.5
    for poly in rules["exclude"]:
        keep &= clearance_of(points, [poly]) >= 0.5
    return points[keep]


def _as_set(points) -> set:
    return {(round(x, 9), round(y, 9)) for x, y in np.asarray(points).tolist()}


@pytest.mark.parametrize("stage", [1, 2, 3, 4])
def test_paper_stages_sample_by_the_authors_rules_over_thousands_of_resets(stage):
    rules = _paper_rules(stage)
    goal_grid = _authors_goal_grid(rules)
    start = rules["start"]
    if start == "goal_grid":
        start_grid = goal_grid
    else:
        x0, y0, x1, y1 = start["region"]
        xs, ys = np.mgrid[x0:x1:0.1, y0:y1:0.1] if x0 < x1 else np.array([[[x0]], [[y0]]])
        start_grid = np.column_stack([xs.ravel(), ys.ravel()])
    world = gym.make(f"SnnBench/MaplessNav-Stage{stage}-v0").unwrapped._sim.worlds[0]
    assert _as_set(world.goal_points) == _as_set(goal_grid)
    assert _as_set(world.start_points) == _as_set(start_grid)
    drawable = [  # goals with some start far enough, by brute force (1000 goals at a time)
        g[
            np.max(np.linalg.norm(g[:, None] - start_grid[None], axis=-1), axis=1)
            >= rules["min_distance"]
        ]
        for g in np.array_split(goal_grid, len(goal_grid) // 1000 + 1)
    ]
    assert _as_set(world.drawable_goals) == _as_set(np.concatenate(drawable))
    envs = gym.make_vec(
        f"SnnBench/MaplessNav-Stage{stage}-v0",
        num_envs=500,
        vectorization_mode="vector_entry_point",
    )
    starts, goals, yaws = [], [], []
    for seed in range(8):  # 4000 resets
        _, info = envs.reset(seed=1000 * seed)
        starts.append(info["pose"][:, :2])
        yaws.append(info["pose"][:, 2])
        goals.append(info["goal"])
    starts, goals, yaws = np.concatenate(starts), np.concatenate(goals), np.concatenate(yaws)
    assert _as_set(goals) <= _as_set(goal_grid) and _as_set(starts) <= _as_set(start_grid)
    assert len(_as_set(goals)) > min(1000, len(goal_grid) // 4)  # spread over the grid
    assert np.all(np.linalg.norm(goals - starts, axis=1) >= rules["min_distance"])
    assert np.all(clearance_of(starts, rules["polygons"]) >= 0.35)
    assert np.all(clearance_of(goals, rules["polygons"]) >= 0.5)
    # yaw uniform on the circle: the mean resultant length of 4000 uniform angles is ~0.014
    assert abs(np.mean(np.exp(1j * yaws))) < 0.05 and np.ptp(yaws) > 6.2
    if stage == 1:
        assert _as_set(starts) == {(8.0, 8.0)}


def test_paper_stage_layouts_equal_the_authors_data_polygon_for_polygon():
    if not REFERENCE_STAGES.is_file():
        pytest.skip(f"the authors' stage data is not here: {REFERENCE_STAGES}")
    raw = json.loads(REFERENCE_STAGES.read_text())["stages"]
    assert sorted(raw) == ["1", "2", "3", "4"]
    for key, theirs in raw.items():
        data = json.loads((WORLD_DIR / f"stage{key}.json").read_text())
        wall, *obstacles = theirs["outer_wall_and_obstacles"]
        ring, *exclude = theirs["goal_exclusion_polygons"]
        assert data["obstacles"] == obstacles, key
        assert data["goal_grid"]["ring"] == ring and data["goal_grid"]["exclude"] == exclude, key
        (x0, x1), (y0, y1) = theirs["env_range"]
        assert data["goal_grid"]["region"] == [x0, y0, x1, y1], key
        assert (data["goal_grid"]["step"], data["goal_grid"]["margin"]) == (0.1, 0.5), key
        assert data["min_start_goal_distance"] == theirs["min_start_goal_distance"], key
        if theirs["robot_init_pose"] is not None:
            x, y = theirs["robot_init_pose"]
            assert data["start_grid"]["region"] == [x, y, x, y], key
        elif theirs["robot_init_pose_range"] is not None:
            (sx0, sx1), (sy0, sy1) = theirs["robot_init_pose_range"]
            assert data["start_grid"] == {"region": [sx0, sy0, sx1, sy1], "step": 0.1}, key
        else:
            assert data["start_grid"] == "goal_grid", key
        # their room wall is the room's outline: four 1 m slabs outside it, inner faces on it
        wx, wy = zip(*wall, strict=True)
        lo_x, hi_x, lo_y, hi_y = min(wx), max(wx), min(wy), max(wy)
        assert len(wall) == 4 and {(lo_x, lo_y), (hi_x, hi_y)} <= set(map(tuple, wall))
        assert data["walls"] == [
            rect(lo_x - 1, lo_y - 1, hi_x + 1, lo_y),
            rect(lo_x - 1, hi_y, hi_x + 1, hi_y + 1),
            rect(lo_x - 1, lo_y, lo_x, hi_y),
            rect(hi_x, lo_y, hi_x + 1, hi_y),
        ], key


@pytest.mark.slow
def test_the_authors_sddpg_beats_their_ddpg_on_the_default_test_world(one_thread):
    """Their released actors on all 200 pairs of ``SnnBench/MaplessNav-Test-v0`` (seed 0 for
    SDDPG's input spikes): SDDPG >= 190 goals and more than DDPG (Tang et al., IROS 2020,
    recorded 198 vs 184 in Gazebo; this simulator gives 195 vs 177)."""
    torch = pytest.importorskip("torch")
    from snn_bench.agents import load_published_ddpg, load_published_sddpg

    files = [REFERENCE / f for f in ("sddpg_bw_5_weights.p", "sddpg_bw_5_bias.p", "ddpg.pt")]
    if not all(f.is_file() for f in files):
        pytest.skip(f"the authors' networks are not here: {files}")
    torch.manual_seed(0)
    policies = {
        "sddpg": load_published_sddpg(files[0], files[1], seed=0),
        "ddpg": load_published_ddpg(files[2]),
    }
    goals = {name: _goals_of_all_pairs(policy) for name, policy in policies.items()}
    print(f"\nauthors' world: SDDPG {goals['sddpg']}/200, DDPG {goals['ddpg']}/200 goals")
    assert goals["sddpg"] >= 190 and goals["sddpg"] > goals["ddpg"]


def _goals_of_all_pairs(policy) -> int:
    """Goals reached by ``policy`` on the 200 pairs of the test world, one robot per pair."""
    envs = gym.make_vec(
        "SnnBench/MaplessNav-Test-v0", num_envs=200, vectorization_mode="vector_entry_point"
    )
    obs, _ = envs.reset(seed=0, options={"pair": list(range(200))})
    done, reached = np.zeros(200, dtype=bool), np.zeros(200, dtype=bool)
    while not done.all():
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = envs.step(action.astype(np.float32))
        reached |= ~done & info["is_success"]
        done |= terminated | truncated
    return int(reached.sum())


# --- curriculum -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("episode", "stage", "limit"),
    [
        (0, 1, 200),
        (99, 1, 299),
        (100, 2, 300),
        (299, 2, 698),
        (300, 3, 400),
        (599, 3, 1000),
        (600, 4, 500),
        (724, 4, 996),
        (725, 4, 1000),
        (5000, 4, 1000),
    ],
)
def test_curriculum_schedule(episode, stage, limit):
    env = gym.make("SnnBench/MaplessNav-Curriculum-v0")
    _, info = env.reset(seed=0, options={"episode": episode})
    assert (info["stage"], info["step_limit"]) == (stage, limit)
    assert env.unwrapped._sim.worlds[stage - 1].name == f"stage{stage}"
    _, info = env.reset()
    expected_next = navigation.Curriculum().schedule(episode + 1)
    assert (info["stage"] - 1, info["step_limit"]) == expected_next


def test_curriculum_advances_by_episode_counts_and_truncates_itself():
    env = gym.make(
        "SnnBench/MaplessNav-Curriculum-v0",
        stages=("stage1", "stage2"),
        stage_episodes=(2, 2),
        base_step_limits=(3, 5),
        step_limit_growth=(1, 2),
    )
    assert env.spec.max_episode_steps is None
    seen = []
    env.reset(seed=0)
    for episode in range(5):
        if episode:
            env.reset()
        steps, info = 0, {}
        while True:
            _, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
            steps += 1
            if terminated or truncated:
                break
        assert truncated and not terminated and steps == info["step_limit"]
        seen.append((info["stage"], info["step_limit"]))
    assert seen == [(1, 3), (1, 4), (2, 5), (2, 7), (2, 9)]
    _, info = env.reset(seed=0)
    assert (info["stage"], info["step_limit"]) == (1, 3)  # a seeded reset restarts it


def test_registry_and_step_limits():
    specs = {s["id"]: s for s in snn_bench.ENV_SPECS if "MaplessNav" in s["id"]}
    assert len(specs) == 6
    for stage, limit in enumerate(navigation.STAGE_STEP_LIMITS, start=1):
        assert gym.spec(f"SnnBench/MaplessNav-Stage{stage}-v0").max_episode_steps == limit
    assert gym.spec("SnnBench/MaplessNav-Test-v0").max_episode_steps == navigation.TEST_STEP_LIMIT
    assert all(
        s["vector_entry_point"].startswith("snn_bench.envs.navigation:") for s in specs.values()
    )


# --- rendering ------------------------------------------------------------------------------


def test_render_shows_walls_robot_goal_and_rays():
    env = gym.make("SnnBench/MaplessNav-Stage1-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(2, dtype=np.float32))
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    renderer = next(iter(env.unwrapped._renderers.values()))
    pose, goal = env.unwrapped._sim.fs[0, :3], env.unwrapped._sim.fs[0, 5:7]
    behind = pose[:2] - 0.1 * np.array([math.cos(pose[2]), math.sin(pose[2])])
    col, row = renderer.to_pixels(behind).astype(int)
    assert tuple(frame[row, col]) == renderer.ROBOT
    col, row = renderer.to_pixels(goal).astype(int)
    assert tuple(frame[row, col]) == renderer.GOAL
    col, row = renderer.to_pixels(np.array([1.5, 8.0])).astype(int)
    assert tuple(frame[row, col]) == renderer.WALL
    assert np.sum(np.all(frame == renderer.RAY, axis=-1)) > 500


# --- bad input ------------------------------------------------------------------------------

VALID = {
    "name": "w",
    "collision_distance": 0.2,
    "walls": room(3.0),
    "start_regions": [[0, 0, 1, 1]],
    "goal_regions": [[-2, -2, -1, -1]],
}


def test_a_user_world_file_in_yaml_works(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(VALID))
    env = gym.make("SnnBench/MaplessNav-Stage1-v0", world=str(path))
    _, info = env.reset(seed=0)
    assert 0 <= info["pose"][0] <= 1 and -2 <= info["goal"][0] <= -1


GRID = {"region": [-2, -2, 2, 2], "step": 0.5, "margin": 0.2, "ring": rect(-2, -2, 2, 2)}
GRID_WORLD = {
    **{k: v for k, v in VALID.items() if not k.endswith("_regions")},
    "goal_grid": GRID,
    "start_grid": "goal_grid",
}


def test_a_grid_world_samples_its_grid_points():
    env = MaplessNavEnv(world={**GRID_WORLD, "min_start_goal_distance": 2.0})
    points = {(x, y) for x in np.arange(-1.5, 2, 0.5) for y in np.arange(-1.5, 2, 0.5)}
    for seed in range(50):
        _, info = env.reset(seed=seed)
        assert tuple(info["goal"]) in points and tuple(info["pose"][:2]) in points
        assert math.dist(info["goal"], info["pose"][:2]) >= 2.0


BROKEN = {
    "syntax": ('{"name": "w",', "not valid JSON"),
    "missing walls": (
        json.dumps({"name": "w", "collision_distance": 0.2}),
        "'walls' is a required property",
    ),
    "two-vertex polygon": (
        json.dumps({**VALID, "obstacles": [[[0, 0], [1, 1]]]}),
        "at obstacles/0",
    ),
    "self-intersecting": (
        json.dumps({**VALID, "obstacles": [[[0, 0], [2, 2], [2, 0], [0, 1]]]}),
        "intersects itself",
    ),
    "no regions or pairs": (
        json.dumps({k: v for k, v in VALID.items() if k != "goal_regions"}),
        "needs either 'pairs'",
    ),
    "typo key": (json.dumps({**VALID, "obstacle": []}), "Additional properties"),
    "bad rectangle": (json.dumps({**VALID, "goal_regions": [[1, 1, 0, 0]]}), "goal_regions[0]"),
    "start in a wall": (
        json.dumps({**VALID, "pairs": [{"start": [3.2, 0, 0], "goal": [0, 0]}]}),
        "pairs[0] starts inside",
    ),
    "impossible sampling": (
        json.dumps({**VALID, "min_start_goal_distance": 50}),
        "no valid start-goal pair",
    ),
    "regions and grids": (
        json.dumps({**VALID, "goal_grid": GRID, "start_grid": "goal_grid"}),
        "either by regions or by grids",
    ),
    "one grid only": (json.dumps({**GRID_WORLD, "start_grid": None}), "at start_grid"),
    "bad start grid name": (json.dumps({**GRID_WORLD, "start_grid": "goals"}), "at start_grid"),
    "zero grid step": (
        json.dumps({**GRID_WORLD, "goal_grid": {**GRID, "step": 0}}),
        "at goal_grid/step",
    ),
    "grid keeps nothing": (
        json.dumps({**GRID_WORLD, "goal_grid": {**GRID, "exclude": [rect(-3, -3, 3, 3)]}}),
        "goal_grid keeps no point",
    ),
    "huge grid": (
        json.dumps({**GRID_WORLD, "goal_grid": {**GRID, "step": 0.001}}),
        "more than 1000000",
    ),
    "self-intersecting ring": (
        json.dumps({**GRID_WORLD, "goal_grid": {**GRID, "ring": [[0, 0], [2, 2], [2, 0], [0, 1]]}}),
        "goal_grid/ring intersects itself",
    ),
    "grid pair impossible": (
        json.dumps({**GRID_WORLD, "min_start_goal_distance": 50}),
        "no goal point has a start point",
    ),
    "negative collision distance": (
        json.dumps({**VALID, "collision_distance": -1}),
        "at collision_distance",
    ),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_invalid_world_files_get_a_clear_error(tmp_path, case):
    text, message = BROKEN[case]
    path = tmp_path / "broken.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"world file .*broken\.json") as error:
        MaplessNavEnv(world=path)
    assert message in str(error.value)


def test_missing_world_file_and_bad_yaml(tmp_path):
    with pytest.raises(ValueError, match="no such file.*built-in worlds: stage1"):
        MaplessNavEnv(world=tmp_path / "nope.json")
    bad = tmp_path / "bad.yml"
    bad.write_text("walls: [[[0, 0]")
    with pytest.raises(ValueError, match=r"bad\.yml: not valid YAML"):
        MaplessNavEnv(world=bad)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"goal_radius": -1.0}, "MaplessNav: goal_radius must be a finite number > 0"),
        ({"collision_distance": 0.0}, "collision_distance must be a finite number > 0"),
        ({"lidar_max_range": float("nan")}, "lidar_max_range must be a finite number > 0"),
        ({"goal_reward": "30"}, "goal_reward must be a finite number"),
        ({"lidar_noise": 1}, "lidar_noise must be a bool"),
        ({"lidar_noise_std": -0.1}, "lidar_noise_std must be a finite number >= 0"),
        ({"world": 42}, "world must be one of"),
        ({"world": "stage9"}, "no such file"),
        ({"render_mode": "ansi"}, r"render_mode must be one of \[None, 'rgb_array'\]"),
        ({"speed": 2}, "unknown navigation kwarg"),
    ],
)
def test_bad_kwargs_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        MaplessNavEnv(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"stage_episodes": (1, 2)}, "stage_episodes needs one value per stage"),
        ({"base_step_limits": (0, 1, 2, 3)}, "base_step_limits must hold integers >= 1"),
        ({"max_step_limit": 0}, "max_step_limit must be an integer >= 1"),
        ({"stages": "stage1"}, "stages must be a non-empty sequence"),
    ],
)
def test_bad_curriculum_kwargs_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        MaplessNavCurriculumEnv(**kwargs)


@pytest.mark.parametrize(
    ("env_id", "options", "message"),
    [
        ("Test", {"pair": 200}, r"'pair' must be an integer in \[0, 200\)"),
        ("Test", {"pair": -1}, "'pair' must be"),
        ("Stage1", {"pair": 0}, "has no fixed pairs"),
        ("Stage1", {"episode": 3}, "needs the curriculum env"),
        ("Curriculum", {"episode": 1.5}, "'episode' must be an integer >= 0"),
        ("Stage1", {"goal": [1, 1]}, r"unknown reset option\(s\) \['goal'\]"),
    ],
)
def test_bad_reset_options_raise_and_leave_no_trace(env_id, options, message):
    clean, tried = (gym.make(f"SnnBench/MaplessNav-{env_id}-v0") for _ in range(2))
    for env in (clean, tried):
        env.reset(seed=5)
        env.step(np.zeros(2, dtype=np.float32))
    with pytest.raises(ValueError, match=message):
        tried.reset(seed=6, options=options)
    expected, got = clean.reset(), tried.reset()
    np.testing.assert_array_equal(expected[0], got[0])
    np.testing.assert_array_equal(expected[1]["pose"], got[1]["pose"])
