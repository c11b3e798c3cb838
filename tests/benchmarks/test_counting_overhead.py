"""Energy counting overhead: an evaluation with operation counting against the same evaluation
without it, same episodes, same run.

Target (``shared/spec/quality.md``): counting costs <= 1.2 x the uncounted evaluation time.
Measured on ``SnnBench/HalfCheetah-v0`` (a suite env the harness scores; 200-step episodes)
for three policies: an SB3 ``TD3`` ``MlpPolicy`` with the spec's 256-256 actor driven through
``model.predict`` (what the harness calls), a small time-batched spiking actor written here
(T = 5, current-based LIF in a Python loop, each layer's matrix product run once over all
timesteps), and the real ``PopSanActor`` of ``popsan-td3`` (17 x 10 population encoder,
256-256 LIF, 6 x 10 decoder, T = 5; its neurons run in the numba kernels). The ratio is the
median over back-to-back pairs of the same episode counted and uncounted (the machines are
shared and noisy) and is recorded in ``benchmark.extra_info["counted_over_uncounted"]``.
"""

from __future__ import annotations

import statistics
import time

import gymnasium as gym
import pytest
import torch
from snn_bench.agents import PopSanActor
from torch import nn

import snn_bench  # noqa: F401  (registers SnnBench/*)
from snn_bench.scoring.evaluation import evaluate

TARGET = 1.2
STEPS = 200  # one episode


class LIF(nn.Module):
    """Current-based LIF over a time-batched input ``[T * batch, n]`` (agents.md defaults)."""

    is_spiking_neuron = True

    def __init__(self, timesteps: int):
        super().__init__()
        self.timesteps = timesteps

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        steps = x.reshape(self.timesteps, -1, x.shape[-1])
        current = torch.zeros_like(steps[0])
        volt = torch.zeros_like(steps[0])
        spike = torch.zeros_like(steps[0])
        out = []
        for x_t in steps:
            current = 0.5 * current + x_t
            volt = 0.75 * volt * (1 - spike) + current
            spike = (volt > 0.5).to(x.dtype)
            out.append(spike)
        return torch.cat(out)


class SpikingActor(nn.Module):
    """obs -> 64 LIF -> 64 LIF -> act LIF, rate read-out; input repeated over T (real valued)."""

    def __init__(self, obs_dim: int, act_dim: int, timesteps: int = 5):
        super().__init__()
        self.timesteps = timesteps
        self.layers = nn.ModuleList(
            [nn.Linear(obs_dim, 64), nn.Linear(64, 64), nn.Linear(64, act_dim)]
        )
        self.neurons = nn.ModuleList([LIF(timesteps) for _ in self.layers])

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.repeat(self.timesteps, 1)
        for layer, neuron in zip(self.layers, self.neurons, strict=True):
            x = neuron(layer(x))
        return x.reshape(self.timesteps, -1, x.shape[-1]).mean(0)


def _sb3_policy(env):
    from stable_baselines3 import TD3

    model = TD3("MlpPolicy", env, policy_kwargs={"net_arch": [256, 256]}, seed=0)
    return model.policy, lambda obs: model.predict(obs, deterministic=True)[0]


def _spiking_policy(env):
    torch.manual_seed(0)
    actor = SpikingActor(env.observation_space.shape[0], env.action_space.shape[0])
    scale = float(env.action_space.high[0])

    def act(obs):
        with torch.no_grad():
            rates = actor(torch.as_tensor(obs)[None])[0]
        return (scale * (2 * rates - 1)).numpy()

    return actor, act


def _popsan_policy(env):
    torch.manual_seed(0)
    actor = PopSanActor(env.observation_space.shape[0], env.action_space.shape[0])

    def act(obs):
        with torch.no_grad():
            return actor(torch.as_tensor(obs, dtype=torch.float32)).numpy()

    return actor, act


def _paired_ratio(env, network, act, pairs: int) -> tuple[float, float, float]:
    """Median over ``pairs`` of counted/uncounted time of the same episode, run back to back in
    alternating order (so a burst of load on this shared machine hits one pair, not the
    median); also the median times of each."""
    plain, counted = [], []
    for i in range(pairs):
        for with_counting in (i % 2 == 0, i % 2 == 1):
            start = time.perf_counter()
            evaluate(env, act, episodes=1, seed=i, count_ops=network if with_counting else None)
            (counted if with_counting else plain).append(time.perf_counter() - start)
    ratios = [c / p for c, p in zip(counted, plain, strict=True)]
    return statistics.median(ratios), statistics.median(plain), statistics.median(counted)


@pytest.mark.parametrize(
    "make_policy", [_sb3_policy, _spiking_policy, _popsan_policy], ids=["sb3-td3", "snn", "popsan"]
)
def test_counting_overhead(benchmark, make_policy, one_thread):
    env = gym.make("SnnBench/HalfCheetah-v0", max_episode_steps=STEPS)
    network, act = make_policy(env)
    ratio, plain, counted = _paired_ratio(env, network, act, 1 if benchmark.disabled else 15)
    result = benchmark(evaluate, env, act, episodes=1, seed=0, count_ops=network)
    benchmark.extra_info.update(
        counted_over_uncounted=ratio,
        uncounted_step_us=plain / STEPS * 1e6,
        counted_step_us=counted / STEPS * 1e6,
        target=TARGET,
    )
    assert result["ops"]["inferences"] == STEPS
    if not benchmark.disabled:
        assert ratio <= TARGET, f"counting costs {ratio:.2f}x the uncounted evaluation"
