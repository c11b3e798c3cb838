"""The evaluation loop the harness scores every cell with.

:func:`evaluate` runs seeded episodes of a policy in an env and returns the task metrics of
:mod:`snn_bench.metrics`; with ``count_ops`` it also counts the policy network's operations per
inference (:mod:`snn_bench.counting`) and turns them into energy, power and Loihi time
(:mod:`snn_bench.energy`, an emulation that excludes static power).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from contextlib import nullcontext

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from . import energy
from .counting import OpCounter
from .metrics import Episode, EpisodeRecorder, episode_metrics

OPS = "ops"
ENERGY = "energy"
CHIP_POWER = "chip_power_w"
LOIHI_TIME = "loihi_time_s"
COUNT_NAMES = (OPS, ENERGY, CHIP_POWER, LOIHI_TIME)
"""Keys :func:`evaluate` adds to the task metrics (None when operations are not counted)."""


def control_rate_hz(env: gym.Env) -> float | None:
    """How many actions per second the env takes (``1 / env.unwrapped.dt``), None if unknown."""
    dt = getattr(env.unwrapped, "dt", None)
    return 1.0 / float(dt) if dt else None


def evaluate(
    env: gym.Env,
    policy_fn: Callable[[np.ndarray], np.ndarray],
    episodes: int = 10,
    seed: int = 0,
    count_ops: nn.Module | None = None,
    timesteps: int | None = None,
    profiles: Mapping[str, energy.DeviceProfile] | None = None,
) -> dict:
    """Run ``episodes`` episodes and score them.

    Episode ``i`` starts from ``env.reset(seed=seed + i)``; torch's global RNG is seeded with
    ``seed`` for the duration (and restored afterwards), so a policy with stochastic spike
    encoding is reproducible too. ``policy_fn`` maps one observation to one action and should
    be deterministic: for a trained model or a published policy, build it with
    :func:`snn_bench.agents.policy_fn` (``policy_fn(model)``), which applies the model's saved
    ``VecNormalize`` as in training.

    Args:
        env: a Gymnasium env (not closed here).
        policy_fn: observation -> action.
        episodes: number of episodes (>= 1).
        seed: base seed.
        count_ops: the network ``policy_fn`` runs (e.g. ``model.policy``); its operations are
            counted per action. None: no counting (the count keys are None).
        timesteps: T per inference for the counter (default: what the network declares).
        profiles: device profiles for the energy keys (default: the shipped table).

    Returns:
        The keys of :data:`snn_bench.metrics.METRIC_NAMES` plus ``ops`` (the
        :class:`~snn_bench.counting.OpCounts` dict, per inference), ``energy`` (joules per
        inference per profile), ``chip_power_w`` (the network's chip power, watts per profile at
        the env's control rate, not the env's motor ``info["power_w"]``; None if the env has no
        ``dt``) and ``loihi_time_s`` (seconds per inference on Loihi).

    Raises:
        ValueError: ``episodes`` is not a positive int, or ``count_ops`` has nothing to count
            or never ran (not the network ``policy_fn`` uses).
    """
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a positive int, got {episodes!r}")
    counter = OpCounter(count_ops, timesteps) if count_ops is not None else None
    dt = getattr(env.unwrapped, "dt", None)
    with torch.random.fork_rng(devices=[]), counter if counter is not None else nullcontext():
        torch.manual_seed(seed)
        env.action_space.seed(seed)
        records = [_episode(env, policy_fn, seed + i, dt, counter) for i in range(episodes)]
    result = episode_metrics(records)
    result.update(dict.fromkeys(COUNT_NAMES))
    if counter is not None:
        counts = counter.result()
        if not (
            counts.dense_macs or counts.neuron_updates or counts.encoder_ops + counts.decoder_ops
        ):
            raise ValueError(
                f"count_ops ({type(count_ops).__name__}) never ran during the evaluation: pass "
                "the network that policy_fn calls (e.g. model.policy for an SB3 model)"
            )
        table = energy.load_profiles() if profiles is None else profiles
        joules = energy.energy_table(counts, table)
        hz = control_rate_hz(env)
        result[OPS] = counts.as_dict()
        result[ENERGY] = joules
        result[CHIP_POWER] = {k: energy.power_w(j, hz) for k, j in joules.items()} if hz else None
        if "loihi" in table:
            result[LOIHI_TIME] = energy.time_per_inference(counts, "loihi", table)
    return result


def _episode(
    env: gym.Env,
    policy_fn: Callable[[np.ndarray], np.ndarray],
    seed: int,
    dt: float | None,
    counter: OpCounter | None,
) -> Episode:
    recorder = EpisodeRecorder(dt_s=dt)
    obs, _ = env.reset(seed=seed)
    done = False
    while not done:
        action = policy_fn(obs)
        if counter is not None:
            counter.end_inference()
        obs, reward, terminated, truncated, info = env.step(action)
        recorder.record(reward, info)
        done = terminated or truncated
    return recorder.finish()
