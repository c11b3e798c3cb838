"""The evaluation loop on real envs and on a scripted one, with and without counting."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces
from snn_bench.envs.cot import cost_of_transport
from torch import nn

import snn_bench  # noqa: F401  (registers SnnBench/*)
from snn_bench.scoring import energy
from snn_bench.scoring.evaluation import COUNT_NAMES, control_rate_hz, evaluate
from snn_bench.scoring.metrics import METRIC_NAMES


class Walk1D(gym.Env):
    """Scripted: walk from x = 0 to a goal at x = 1 by steps of 0.1 * action; 1 W per unit of
    |action|; 2 kg; dt 0.1 s; success within 0.05 m; truncated after 30 steps."""

    dt = 0.1
    observation_space = spaces.Box(-10.0, 10.0, (1,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.steps = 0.0, 0
        return np.array([self.x], np.float32), {}

    def step(self, action):
        move = 0.1 * float(action[0])
        self.x += move
        self.steps += 1
        distance = abs(1.0 - self.x)
        info = {
            "is_success": distance < 0.05,
            "distance_to_goal": distance,
            "power_w": abs(float(action[0])),
            "distance_m": move,
            "total_mass_kg": 2.0,
        }
        obs = np.array([self.x], np.float32)
        return obs, -distance, bool(info["is_success"]), self.steps >= 30, info


def mlp_policy(seed: int = 0):
    torch.manual_seed(seed)
    net = nn.Sequential(nn.Linear(3, 32), nn.ReLU(), nn.Linear(32, 1), nn.Tanh())

    def act(obs):
        with torch.no_grad():
            return 2.0 * net(torch.as_tensor(obs)[None])[0].numpy()

    return net, act


def test_scripted_env_metrics_are_exact():
    forward = evaluate(Walk1D(), lambda obs: np.ones(1, np.float32), episodes=2, seed=3)
    assert tuple(forward)[: len(METRIC_NAMES)] == METRIC_NAMES
    assert forward["reward"]["returns"] == pytest.approx([-4.5, -4.5])
    assert forward["success_rate"] == 1.0 and forward["distance_to_goal"] == pytest.approx(0.0)
    assert forward["cot"]["mean"] == pytest.approx(1.0 / (2.0 * 9.81 * 1.0))
    assert forward["episode_length"]["lengths"] == [10, 10]
    assert all(forward[key] is None for key in COUNT_NAMES)
    backward = evaluate(Walk1D(), lambda obs: -np.ones(1, np.float32), episodes=1, seed=3)
    assert backward["success_rate"] == 0.0
    assert backward["cot"] == {
        "mean": None,
        "std": None,
        "walked": 0,
        "not_walked": 1,
        "per_episode": [None],
    }


def test_counted_evaluation_matches_uncounted_and_reports_energy():
    env = gym.make("Pendulum-v1", max_episode_steps=50)
    net, act = mlp_policy()
    plain = evaluate(env, act, episodes=2, seed=7)
    counted = evaluate(env, act, episodes=2, seed=7, count_ops=net)
    assert counted["reward"] == plain["reward"]  # counting does not change actions
    ops = counted["ops"]
    assert ops["inferences"] == 100 and ops["dense_macs"] == 3 * 32 + 32 * 1
    assert ops["synops"] == 0 and 3 * 32 <= ops["macs"] <= ops["dense_macs"]
    assert control_rate_hz(env) == 20.0
    assert set(counted["energy"]) == set(energy.load_profiles())
    for name, joules in counted["energy"].items():
        assert joules == pytest.approx(energy.energy_per_inference(ops, name).joules)
        assert counted["chip_power_w"][name] == pytest.approx(joules * 20.0)
    assert counted["loihi_time_s"] == pytest.approx(energy.time_per_inference(ops))
    assert plain["cot"] is None  # Pendulum reports no power


def test_evaluation_is_reproducible_including_torch_randomness():
    def noisy(obs):
        return np.clip(torch.rand(1).numpy() * 4 - 2, -2, 2).astype(np.float32)

    env = gym.make("Pendulum-v1", max_episode_steps=20)
    torch.manual_seed(123)
    expected_next = torch.rand(1)
    torch.manual_seed(123)
    first = evaluate(env, noisy, episodes=2, seed=1)
    assert torch.rand(1) == expected_next  # the caller's torch RNG is untouched
    assert evaluate(env, noisy, episodes=2, seed=1) == first
    assert evaluate(env, noisy, episodes=2, seed=2) != first


def test_cot_on_a_real_locomotion_env_equals_cost_of_transport():
    env = gym.make("SnnBench/HalfCheetah-v0", max_episode_steps=200)
    action = np.full(env.action_space.shape, 0.5, np.float32)
    result = evaluate(env, lambda obs: action, episodes=1, seed=4)
    env.reset(seed=4)
    power, distance, mass = [], [], None
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(action)
        power.append(info["power_w"])
        distance.append(info["distance_m"])
        mass = info["total_mass_kg"]
        done = terminated or truncated
    expected = cost_of_transport(power, distance, mass, env.unwrapped.dt)
    assert result["cot"]["per_episode"] == [expected]


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="episodes"):
        evaluate(Walk1D(), lambda obs: obs, episodes=0)
    unused, _ = mlp_policy()
    with pytest.raises(ValueError, match="never ran during the evaluation"):
        evaluate(Walk1D(), lambda obs: np.ones(1, np.float32), episodes=1, count_ops=unused)
