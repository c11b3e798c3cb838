"""Training one cell: chunked ``learn`` with mid-cell checkpoints and a learning curve.

``make_model(agent, venv, seed=..., **overrides)`` on a ``DummyVecEnv`` of ``n_envs`` copies
of the env, each wrapped in SB3's ``Monitor`` (the cell folder's ``train_<i>.monitor.csv``) and
in :class:`SeededEpisodes`, then ``model.learn`` in chunks that end at every checkpoint and
every learning-curve evaluation (``learn(chunk, reset_num_timesteps=False)``, which carries
the last observation over, so chunked training is SB3's own loop, uninterrupted). On-policy
chunks are whole rollouts (``n_steps * n_envs``), so the step counts are rounded up to them.
SB3's learning-rate and clip-range *schedules* would see each chunk as the whole run; every
shipped config uses constants. Checkpoints and the exact resume: :mod:`.checkpoints`.
"""

from __future__ import annotations

import collections
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv

import snn_bench  # noqa: F401  (registers the env ids)

from ..agents import AGENTS, policy_fn
from ..scoring.evaluation import evaluate
from . import checkpoints
from .cell_folder import CellFolder
from .cells import Cell
from .evaluation_env import eval_env

CURVE_SEED = 2_000_000
"""Base seed of the learning-curve evaluations."""


PROGRESS_EVERY_S = 2.0
"""How often a training cell rewrites ``progress.json``."""


RATE_WINDOW_S = 30.0
"""The window of the steps/s in ``progress.json`` (at least this long, from its writes)."""


class SeededEpisodes(gym.Wrapper):
    """Seeds every episode so that the one in progress can be rebuilt after a restart.

    A reset without a seed (SB3's automatic resets) draws one from this wrapper's own
    generator; :meth:`snapshot` returns that generator, the current episode's seed and options
    and the actions taken since, and :meth:`restore` on a fresh copy of the env replays them
    (the envs are deterministic under a seed and the same actions), leaving it exactly where
    the original was.
    """

    def __init__(self, env: gym.Env, seed: int) -> None:
        super().__init__(env)
        self._rng = np.random.default_rng(seed)
        self._episode: dict[str, Any] = {"seed": None, "options": None, "actions": []}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is None:
            seed = int(self._rng.integers(2**31 - 1))
        self._episode = {"seed": int(seed), "options": options, "actions": []}
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        self._episode["actions"].append(np.array(action, copy=True))
        return self.env.step(action)

    def snapshot(self) -> dict[str, Any]:
        """Everything :meth:`restore` needs, picklable."""
        return {"rng": self._rng.bit_generator.state, "episode": self._episode}

    def restore(self, snapshot: dict[str, Any]) -> None:
        """Rebuild the episode in progress of :meth:`snapshot` (reset, then replay)."""
        episode = snapshot["episode"]
        self.reset(seed=episode["seed"], options=episode["options"])
        for action in episode["actions"]:
            self.step(action)
        self._rng.bit_generator.state = snapshot["rng"]


class _Progress(BaseCallback):
    """Writes ``progress.json`` every :data:`PROGRESS_EVERY_S` seconds and stops training at
    ``max_episodes`` finished episodes.

    Its steps/s is the rate over the last :data:`RATE_WINDOW_S` seconds, so that the display's
    ETA follows the current phase (an off-policy agent's random warm-up runs many times faster
    than its learning steps)."""

    def __init__(self, folder: CellFolder, state: dict[str, Any], cell: Cell) -> None:
        super().__init__()
        self.folder, self.state, self.cell = folder, state, cell
        self._last = 0.0
        self._samples: collections.deque[tuple[float, int]] = collections.deque()

    def _on_step(self) -> bool:
        dones = self.locals.get("dones")
        if dones is not None:
            self.state["episodes"] += int(np.sum(dones))
        now = time.perf_counter()
        if not self._samples:
            self._samples.append((now, self.num_timesteps))
        if now - self._last >= PROGRESS_EVERY_S:
            self._last = now
            self._samples.append((now, self.num_timesteps))
            while len(self._samples) > 2 and now - self._samples[1][0] >= RATE_WINDOW_S:
                self._samples.popleft()
            then, steps_then = self._samples[0]
            rate = (self.num_timesteps - steps_then) / max(now - then, 1e-9)
            write_progress(self.folder, self.state, self.cell, self.num_timesteps, rate)
        return self.cell.max_episodes is None or self.state["episodes"] < self.cell.max_episodes


def write_progress(folder: CellFolder, state: dict, cell: Cell, steps: int, rate: float) -> None:
    """``progress.json``: steps done of the total, steps/s, last eval reward, phase."""
    curve = state["curve"]
    folder.write(
        folder.PROGRESS,
        {
            "phase": state.get("phase", "training"),
            "steps": int(steps),
            "total": int(cell.steps),
            "steps_per_s": float(rate),
            "last_eval_reward": curve["mean"][-1] if curve["mean"] else None,
        },
    )


def make_env(env_id: str, env_kwargs: dict) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)``."""
    return gym.make(env_id, **env_kwargs)


def train_venv(cell: Cell, folder: CellFolder, n_envs: int, append: bool) -> DummyVecEnv:
    def builder(i: int) -> Callable[[], gym.Env]:
        def build() -> gym.Env:
            env = Monitor(
                make_env(cell.env_id, dict(cell.env_kwargs)),
                folder.monitor_prefix(i),
                override_existing=not append,
            )
            return SeededEpisodes(env, seed=cell.seed * 1000 + i)

        return build

    venv = DummyVecEnv([builder(i) for i in range(n_envs)])
    venv.seed(cell.seed)
    return venv


def _rollout(model: BaseAlgorithm) -> int:
    """Steps per learn() chunk unit: a whole rollout on-policy, one step (per env) off-policy."""
    if isinstance(model, OnPolicyAlgorithm):
        return model.n_steps * model.n_envs
    return model.n_envs


def _round_up(value: int, unit: int) -> int:
    return int(math.ceil(value / unit) * unit)


def _marks(cell: Cell, unit: int) -> tuple[list[int], set[int], set[int]]:
    """The chunk ends, and which of them are evaluations (every ``eval_interval`` and the last
    step) and checkpoints (every ``checkpoint_every`` before the last step)."""
    total = _round_up(cell.steps, unit)
    interval = _round_up(cell.eval_interval, unit)
    evals = set(range(interval, total, interval)) | {total}
    every = _round_up(cell.checkpoint_every, unit)
    checkpoints = set(range(every, total, every))
    return sorted(evals | checkpoints), evals, checkpoints


def build_model(cell: Cell, folder: CellFolder, append: bool = False) -> BaseAlgorithm:
    """The cell's SB3 model on its monitored, seeded training envs."""
    spec = AGENTS[cell.agent]
    hp = spec.resolved_hyperparameters(cell.env_id, cell.agent_overrides)
    venv = train_venv(cell, folder, int(hp.get("n_envs", 1)), append)
    return spec.make_model(venv, seed=cell.seed, **dict(cell.agent_overrides))


def _curve_point(cell: Cell, model: BaseAlgorithm, index: int) -> float:
    env = eval_env(cell)
    try:
        result = evaluate(
            env, policy_fn(model), cell.eval_curve_episodes, CURVE_SEED + 1000 * index
        )
    finally:
        env.close()
    return float(result["reward"]["mean"])


def resume(cell: Cell, folder: CellFolder, checkpoint: Path) -> tuple[BaseAlgorithm, dict]:
    """The model and training state of ``cell`` at ``checkpoint``, on fresh training envs
    (:func:`snn_bench.harness.checkpoints.resume`)."""
    spec = AGENTS[cell.agent]
    hp = spec.resolved_hyperparameters(cell.env_id, cell.agent_overrides)
    return checkpoints.resume(
        folder,
        checkpoint,
        spec.algorithm,
        lambda: train_venv(cell, folder, int(hp.get("n_envs", 1)), append=True),
    )


def train(cell: Cell, folder: CellFolder | str | Path) -> tuple[BaseAlgorithm, dict]:
    """Train ``cell`` to its step budget, from its last checkpoint if there is one.

    Returns:
        The trained model and the training state (``steps``, ``episodes``, ``curve``, and the
        seconds spent in ``learn``, in learning-curve evaluations and in checkpoints:
        ``train_wall_s``, ``eval_wall_s``, ``checkpoint_wall_s``, summed over sittings).
    """
    folder = folder if isinstance(folder, CellFolder) else CellFolder(folder)
    checkpoint = folder.latest_checkpoint()
    if checkpoint is not None:
        model, state = resume(cell, folder, checkpoint)
    else:
        torch.manual_seed(cell.seed)
        model = build_model(cell, folder)
        state = {
            "steps": 0,
            "episodes": 0,
            "train_wall_s": 0.0,
            "eval_wall_s": 0.0,
            "checkpoint_wall_s": 0.0,
            "curve": {"steps": [], "mean": []},
        }
    ends, evals, saves = _marks(cell, _rollout(model))
    callback = _Progress(folder, state, cell)
    for end in ends:
        if end <= state["steps"]:
            continue
        start = time.perf_counter()
        model.learn(end - state["steps"], callback=callback, reset_num_timesteps=False)
        state["train_wall_s"] += time.perf_counter() - start
        stopped = model.num_timesteps < end
        state["steps"] = int(model.num_timesteps)
        start = time.perf_counter()
        if end in evals or stopped:
            state["curve"]["steps"].append(state["steps"])
            state["curve"]["mean"].append(_curve_point(cell, model, len(state["curve"]["steps"])))
        state["eval_wall_s"] += time.perf_counter() - start
        start = time.perf_counter()
        if end in saves and not stopped:
            checkpoints.save(model, folder, state)
        state["checkpoint_wall_s"] += time.perf_counter() - start
        if stopped:
            break
    return model, state
