"""One cell: build the agent, train it with mid-cell checkpoints, score it, write its folder.

:func:`run_cell` is what a worker process (or a Ray task) runs for one
:class:`~snn_bench.suites.Cell`.

Training
    ``make_model(agent, venv, seed=..., **overrides)`` on a ``DummyVecEnv`` of ``n_envs`` copies
    of the env, each wrapped in SB3's ``Monitor`` (``train_<i>.monitor.csv``) and in
    :class:`SeededEpisodes`, then ``model.learn`` in chunks that end at every checkpoint and
    every learning-curve evaluation (``learn(chunk, reset_num_timesteps=False)``, which carries
    the last observation over, so chunked training is SB3's own loop, uninterrupted). On-policy
    chunks are whole rollouts (``n_steps * n_envs``), so the step counts are rounded up to them.
    SB3's learning-rate and clip-range *schedules* would see each chunk as the whole run; every
    shipped config uses constants.

Checkpoints (``checkpoint_every`` steps)
    ``checkpoint/``: the model (weights and optimiser states, ``model.save``), the replay
    buffer's filled rows, the ``VecNormalize`` statistics, the RNG states (Python, NumPy,
    torch), each env copy's episode-in-progress (its reset seed and the actions since), the
    monitor files' lengths, and the learning curve so far; written into a temp folder and
    swapped in with renames, ``state.json`` last, so a kill at any moment leaves the previous
    complete checkpoint. Resuming restores all of it and *replays* the episode in progress
    (the envs are deterministic under a seed and the same actions), so a resumed cell continues
    exactly where the checkpoint was: same learning curve and same final weights as an
    uninterrupted run (tested). What a kill loses is the steps since the last checkpoint.

Scoring (after training), into ``metrics.json``
    The deterministic evaluation of :func:`snn_bench.evaluation.evaluate` over ``eval_episodes``
    (seeds ``EVAL_SEED + 1000 * seed + i``; with the cell's ``eval_pairs``, episode ``i`` plays
    the world's fixed start-goal pair ``i``), with the policy network's operations counted and
    priced on every energy profile; for the hexapod, per episode the reward without the survival
    term (Naya et al.'s Table 1 reports it) and whether it walked
    (``snn_bench.envs.hexapod.walked`` on the summed forward progress), the cost of transport
    then over the episodes that walked (and, on ``SnnBench/Hexapod-v0``, the paper's own CoT
    formula, ``paper_cot``, over the same episodes: ``snn_bench.envs.cot``); for spiking
    agents the same evaluation with 8-bit weights (``snn_bench.quantize``) and the actor
    exported to NIR (``actor.nir``); and a small trace of one episode (``trace.json``, well
    under 1 MB): torso height and vertical velocity per step on the hexapod (the centre-of-mass
    phase portrait of Naya et al.'s Figs. 5-7), and for a PopSAN actor the first two principal
    components of the raw (normalised) observations, of the spike counts of an untrained
    encoder of the same shape and of the trained encoder's
    (Naya et al.'s Fig. 4).
"""

from __future__ import annotations

import collections
import math
import pickle
import random
import resource
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import snn_bench  # noqa: F401  (registers the env ids)

from . import quantize
from .agents import (
    AGENTS,
    PopSanActor,
    PopulationEncoder,
    RateSNN,
    SddpgActor,
    export_nir,
    policy_fn,
    save_model,
)
from .envs.cot import paper_cost_of_transport
from .envs.walking import WALKED_MIN_DISTANCE_M, walked
from .evaluation import evaluate
from .metrics import cot_summary
from .reference import PUBLISHED_AGENTS, MissingReference, load_published, reference_dir
from .runs import PROGRESS_FILE, SKIPPED_FILE, json_safe, provenance, read_json, write_json
from .suites import Cell

EVAL_SEED = 1_000_000
"""Base seed of the final evaluation's episodes (far from the training seeds)."""
CURVE_SEED = 2_000_000
"""Base seed of the learning-curve evaluations."""
PROGRESS_EVERY_S = 2.0
"""How often a training cell rewrites ``progress.json``."""
RATE_WINDOW_S = 30.0
"""The window of the steps/s in ``progress.json`` (at least this long, from its writes)."""
TRACE_STEPS = 400
"""Steps of the analysis trace (bounded so that ``trace.json`` stays small)."""
SPIKING_NETWORKS = (PopSanActor, SddpgActor, RateSNN)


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


class EpisodeTerms(gym.Wrapper):
    """Sums ``info["reward_terms"]`` and the :data:`SUMMED_INFO` keys an env reports per
    episode during evaluation; with ``pairs``, the ``i``-th
    reset plays the world's fixed start-goal pair ``i`` (reset option ``pair``: the navigation
    test world)."""

    SUMMED_INFO = ("distance_m", "paper_cot_energy")
    """Per-step info values summed over an episode (``distance_m`` is always there, 0 for an
    env without it; the others only where the env reports them); ``abs_x_velocity`` sums
    ``|info["x_velocity"]|`` (the paper's CoT denominator)."""

    def __init__(self, env: gym.Env, pairs: bool = False) -> None:
        super().__init__(env)
        self.episodes: list[dict[str, float]] = []
        self._pairs = pairs
        self._resets = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._pairs:
            options = {**(options or {}), "pair": self._resets}
        self._resets += 1
        self.episodes.append({"distance_m": 0.0})
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        sums = self.episodes[-1]
        for name in self.SUMMED_INFO:
            if name in info:
                sums[name] = sums.get(name, 0.0) + float(info[name])
        if "x_velocity" in info:
            sums["abs_x_velocity"] = sums.get("abs_x_velocity", 0.0) + abs(info["x_velocity"])
        for name, value in info.get("reward_terms", {}).items():
            sums[name] = sums.get(name, 0.0) + float(value)
        return obs, reward, terminated, truncated, info


class _Progress(BaseCallback):
    """Writes ``progress.json`` every :data:`PROGRESS_EVERY_S` seconds and stops training at
    ``max_episodes`` finished episodes.

    Its steps/s is the rate over the last :data:`RATE_WINDOW_S` seconds, so that the display's
    ETA follows the current phase (an off-policy agent's random warm-up runs many times faster
    than its learning steps)."""

    def __init__(self, cell_dir: Path, state: dict[str, Any], cell: Cell) -> None:
        super().__init__()
        self.cell_dir, self.state, self.cell = cell_dir, state, cell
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
            write_progress(self.cell_dir, self.state, self.cell, self.num_timesteps, rate)
        return self.cell.max_episodes is None or self.state["episodes"] < self.cell.max_episodes


def write_progress(cell_dir: Path, state: dict, cell: Cell, steps: int, rate: float) -> None:
    """``progress.json``: steps done of the total, steps/s, last eval reward, phase."""
    curve = state["curve"]
    write_json(
        cell_dir / PROGRESS_FILE,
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


def _train_venv(cell: Cell, cell_dir: Path, n_envs: int, append: bool) -> DummyVecEnv:
    def builder(i: int) -> Callable[[], gym.Env]:
        def build() -> gym.Env:
            env = Monitor(
                make_env(cell.env_id, dict(cell.env_kwargs)),
                str(cell_dir / f"train_{i}"),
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


def build_model(cell: Cell, cell_dir: Path, append: bool = False) -> BaseAlgorithm:
    """The cell's SB3 model on its monitored, seeded training envs."""
    spec = AGENTS[cell.agent]
    hp = spec.resolved_hyperparameters(cell.env_id, cell.agent_overrides)
    venv = _train_venv(cell, cell_dir, int(hp.get("n_envs", 1)), append)
    return spec.make_model(venv, seed=cell.seed, **dict(cell.agent_overrides))


def _save_checkpoint(model: BaseAlgorithm, cell_dir: Path, state: dict) -> None:
    tmp = cell_dir / "checkpoint.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    model.save(tmp / "model.zip")
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        normalizer.save(str(tmp / "vecnormalize.pkl"))
    if isinstance(model, OffPolicyAlgorithm):
        _save_buffer(model, tmp / "replay")
    envs = model.get_env().unwrapped
    extra = {
        "rng": {
            "python": random.getstate(),
            "numpy": np.random.get_state(),  # noqa: NPY002  (SB3 draws from the global one)
            "torch": torch.get_rng_state(),
        },
        "envs": [e.snapshot() for e in envs.envs],
        "monitor_bytes": [
            (cell_dir / f"train_{i}.monitor.csv").stat().st_size for i in range(len(envs.envs))
        ],
    }
    with open(tmp / "extra.pkl", "wb") as handle:
        pickle.dump(extra, handle)
    write_json(tmp / "state.json", json_safe(state))
    final, old = cell_dir / "checkpoint", cell_dir / "checkpoint.old"
    shutil.rmtree(old, ignore_errors=True)
    if final.exists():
        final.rename(old)
    tmp.rename(final)
    shutil.rmtree(old, ignore_errors=True)


def _latest_checkpoint(cell_dir: Path) -> Path | None:
    for name in ("checkpoint", "checkpoint.old"):
        if (cell_dir / name / "state.json").exists():
            return cell_dir / name
    return None


_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _save_buffer(model: OffPolicyAlgorithm, folder: Path) -> None:
    """The replay buffer's filled rows, one ``.npy`` file per array (read back memory-mapped,
    so a resume never holds two copies of a large buffer)."""
    buffer = model.replay_buffer
    rows = buffer.buffer_size if buffer.full else buffer.pos
    folder.mkdir()
    for name in _BUFFER_ARRAYS:
        array = getattr(buffer, name, None)
        if array is not None:
            np.save(folder / f"{name}.npy", array[:rows])
    write_json(folder / "position.json", {"pos": int(buffer.pos), "full": bool(buffer.full)})


def _load_buffer(model: OffPolicyAlgorithm, folder: Path) -> None:
    buffer = model.replay_buffer
    for name in _BUFFER_ARRAYS:
        path = folder / f"{name}.npy"
        if path.exists():
            saved = np.load(path, mmap_mode="r")
            getattr(buffer, name)[: saved.shape[0]] = saved
    position = read_json(folder / "position.json")
    buffer.pos, buffer.full = position["pos"], position["full"]


def _resume(cell: Cell, cell_dir: Path, checkpoint: Path) -> tuple[BaseAlgorithm, dict]:
    with open(checkpoint / "extra.pkl", "rb") as handle:
        extra = pickle.load(handle)  # noqa: S301  (our own file, written by _save_checkpoint)
    for i, size in enumerate(extra["monitor_bytes"]):
        with open(cell_dir / f"train_{i}.monitor.csv", "r+b") as handle:
            handle.truncate(size)
    spec = AGENTS[cell.agent]
    hp = spec.resolved_hyperparameters(cell.env_id, cell.agent_overrides)
    raw = _train_venv(cell, cell_dir, int(hp.get("n_envs", 1)), append=True)
    for env, snapshot in zip(raw.envs, extra["envs"], strict=True):
        env.restore(snapshot)
    venv = raw
    if (checkpoint / "vecnormalize.pkl").exists():
        venv = VecNormalize.load(str(checkpoint / "vecnormalize.pkl"), raw)
    model = spec.algorithm.load(checkpoint / "model.zip", env=venv, force_reset=False)
    if isinstance(model, OffPolicyAlgorithm):
        _load_buffer(model, checkpoint / "replay")
    random.setstate(extra["rng"]["python"])
    np.random.set_state(extra["rng"]["numpy"])  # noqa: NPY002  (SB3 draws from the global one)
    torch.set_rng_state(extra["rng"]["torch"])
    return model, read_json(checkpoint / "state.json")


def _curve_point(cell: Cell, model: BaseAlgorithm, index: int) -> float:
    env = EpisodeTerms(make_env(*_eval_env(cell)), cell.eval_pairs)
    try:
        result = evaluate(
            env, policy_fn(model), cell.eval_curve_episodes, CURVE_SEED + 1000 * index
        )
    finally:
        env.close()
    return float(result["reward"]["mean"])


def train(cell: Cell, cell_dir: Path) -> tuple[BaseAlgorithm, dict]:
    """Train ``cell`` to its step budget, from its last checkpoint if there is one.

    Returns:
        The trained model and the training state (``steps``, ``episodes``, ``curve``, and the
        seconds spent in ``learn``, in learning-curve evaluations and in checkpoints:
        ``train_wall_s``, ``eval_wall_s``, ``checkpoint_wall_s``, summed over sittings).
    """
    checkpoint = _latest_checkpoint(cell_dir)
    if checkpoint is not None:
        model, state = _resume(cell, cell_dir, checkpoint)
    else:
        torch.manual_seed(cell.seed)
        model = build_model(cell, cell_dir)
        state = {
            "steps": 0,
            "episodes": 0,
            "train_wall_s": 0.0,
            "eval_wall_s": 0.0,
            "checkpoint_wall_s": 0.0,
            "curve": {"steps": [], "mean": []},
        }
    ends, evals, checkpoints = _marks(cell, _rollout(model))
    callback = _Progress(cell_dir, state, cell)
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
        if end in checkpoints and not stopped:
            _save_checkpoint(model, cell_dir, state)
        state["checkpoint_wall_s"] += time.perf_counter() - start
        if stopped:
            break
    return model, state


@dataclass(frozen=True)
class Scored:
    """What scoring needs of a trained model or a published policy.

    Attributes:
        act: one raw observation -> one action (:func:`snn_bench.agents.policy_fn`).
        counted: the network whose operations are counted during the evaluation.
        spiking: the spiking actor (PopSAN, SDDPG or rate SNN), None for a DNN.
        act_8bit: ``act`` with the spiking core's weights quantised to 8 bits (spiking only).
        normalize: the observation as the network's input sees it (for the trace).
    """

    act: Callable[[np.ndarray], np.ndarray]
    counted: torch.nn.Module
    spiking: torch.nn.Module | None
    act_8bit: Callable[[np.ndarray], np.ndarray] | None
    normalize: Callable[[np.ndarray], np.ndarray]

    @classmethod
    def of_model(cls, model: BaseAlgorithm) -> Scored:
        """A trained SB3 model (its ``VecNormalize`` applied by ``policy_fn``)."""
        network = _spiking_module(model.policy)
        normalizer = model.get_vec_normalize_env()
        low = quantize.quantize_weights(model.policy) if network is not None else None
        return cls(
            act=policy_fn(model),
            counted=model.policy,
            spiking=network,
            act_8bit=policy_fn(model, network=low) if low is not None else None,
            normalize=normalizer.normalize_obs if normalizer is not None else _identity,
        )

    @classmethod
    def of_published(cls, policy: torch.nn.Module) -> Scored:
        """A published policy (it applies its own input transformation)."""
        network = _spiking_module(policy)
        return cls(
            act=policy_fn(policy),
            counted=policy,
            spiking=network,
            act_8bit=policy_fn(quantize.quantize_weights(policy)) if network is not None else None,
            normalize=_identity,
        )


def _identity(obs: np.ndarray) -> np.ndarray:
    return obs


def _spiking_module(network: torch.nn.Module) -> torch.nn.Module | None:
    """The spiking actor inside ``network`` (PopSAN, SDDPG or rate SNN), None for a DNN."""
    for module in network.modules():
        if isinstance(module, SPIKING_NETWORKS):
            return module
    return None


HEXAPOD_ENV_IDS = ("SnnBench/Hexapod-v0", "SnnBench/HexapodTorque-v0")
"""The envs scored with the hexapod's walked rule, reward without survival and CoT."""


def _hexapod_scores(terms: list[dict[str, float]], rewards: list[float]) -> dict[str, Any]:
    """Reward without survival and walked per episode; the paper's CoT (over the episodes that
    walked) where the env reports its energy (``SnnBench/Hexapod-v0``)."""
    without = [r - t.get("survive", 0.0) for r, t in zip(rewards, terms, strict=True)]
    flags = [walked(t["distance_m"]) for t in terms]
    paper = {}
    if all("paper_cot_energy" in t for t in terms):
        paper["paper_cot"] = cot_summary(
            [
                paper_cost_of_transport([t["paper_cot_energy"]], [t["abs_x_velocity"]])
                if flag
                else None
                for t, flag in zip(terms, flags, strict=True)
            ]
        )
    return {
        **paper,
        "reward_without_survival": {
            "mean": float(np.mean(without)),
            "std": float(np.std(without)),
            "per_episode": without,
        },
        "walked": {
            "rate": float(np.mean(flags)),
            "per_episode": flags,
            "distance_m": [t["distance_m"] for t in terms],
            "min_distance_m": WALKED_MIN_DISTANCE_M,
        },
    }


def _eval_env(cell: Cell) -> tuple[str, dict[str, Any]]:
    return cell.eval_env_id or cell.env_id, dict(cell.eval_env_kwargs or cell.env_kwargs)


def score(cell: Cell, scored: Scored, cell_dir: Path) -> dict[str, Any]:
    """Every score of a trained model or published policy (module docstring, "Scoring")."""
    env_id, env_kwargs = _eval_env(cell)
    seed = EVAL_SEED + 1000 * cell.seed
    env = EpisodeTerms(make_env(env_id, env_kwargs), cell.eval_pairs)
    try:
        result = evaluate(env, scored.act, cell.eval_episodes, seed, count_ops=scored.counted)
        terms = env.episodes[: cell.eval_episodes]
    finally:
        env.close()
    if env_id in HEXAPOD_ENV_IDS:
        result.update(_hexapod_scores(terms, result["reward"]["returns"]))
        # CoT over the episodes that walked by the same rule (a crawl of millimetres has a
        # positive distance and an enormous, meaningless CoT)
        flags = result["walked"]["per_episode"]
        cots = result["cot"]["per_episode"]
        result["cot"] = cot_summary([c if w else None for c, w in zip(cots, flags, strict=True)])
    if scored.act_8bit is not None:
        env = EpisodeTerms(make_env(env_id, env_kwargs), cell.eval_pairs)
        try:
            quantized = evaluate(env, scored.act_8bit, cell.eval_episodes, seed)
        finally:
            env.close()
        result["quantized_8bit"] = {
            "reward": quantized["reward"],
            "success_rate": quantized["success_rate"],
            "reward_change": quantized["reward"]["mean"] - result["reward"]["mean"],
        }
    if scored.spiking is not None:
        try:
            export_nir(scored.spiking, cell_dir / "actor.nir")
            result["nir"] = {"file": "actor.nir", "error": None}
        except ValueError as exc:  # a network NIR cannot express (recorded, not fatal)
            result["nir"] = {"file": None, "error": str(exc)}
    write_json(cell_dir / "trace.json", json_safe(trace(cell, scored, seed)))
    return result


def trace(cell: Cell, scored: Scored, seed: int) -> dict[str, Any]:
    """The small analysis trace of one evaluation episode (module docstring)."""
    env_id, env_kwargs = _eval_env(cell)
    env = make_env(env_id, env_kwargs)
    encoded: list[np.ndarray] = []
    hook = None
    if isinstance(scored.spiking, PopSanActor):
        hook = scored.spiking.encoder.register_forward_hook(
            lambda _m, _i, out: encoded.append(out.detach().sum(0).reshape(-1).numpy())
        )
    observations, height, vz = [], [], []
    try:
        obs, _ = env.reset(seed=seed)
        torch.manual_seed(seed)
        for _ in range(TRACE_STEPS):
            observations.append(scored.normalize(obs))
            if env_id in HEXAPOD_ENV_IDS:
                physics = env.unwrapped.physics
                height.append(float(physics.torso_position()[2]))
                vz.append(float(physics.data.qvel[2]))
            obs, _, terminated, truncated, _ = env.step(scored.act(obs))
            if terminated or truncated:
                break
    finally:
        if hook is not None:
            hook.remove()
        env.close()
    out: dict[str, Any] = {"env_id": env_id, "steps": len(observations)}
    if height:
        out["com"] = {"height_m": height, "vertical_velocity_m_s": vz}
    if encoded:
        raw = np.asarray(observations, dtype=np.float32)
        out["pca"] = {
            "raw": _pca2(raw),
            "untrained": _pca2(_untrained_spike_counts(scored.spiking.encoder, raw)),
            "encoded": _pca2(np.asarray(encoded[: len(observations)])),
        }
    return out


def _untrained_spike_counts(encoder: PopulationEncoder, observations: np.ndarray) -> np.ndarray:
    """Spike counts per neuron of a population encoder of ``encoder``'s shape at its initial
    parameters (Tang et al.'s initialisation; Naya et al.'s Fig. 4(b)), one row per observation."""
    fresh = PopulationEncoder(
        encoder.obs_dim,
        encoder.pop,
        encoder.timesteps,
        spikes=encoder.spikes,
        threshold=encoder.threshold,
    )
    with torch.no_grad():
        return fresh(torch.as_tensor(observations)).sum(0).numpy()


def _pca2(data: np.ndarray) -> dict[str, Any]:
    """The first two principal components of the rows of ``data`` and their explained variance."""
    centred = data - data.mean(axis=0)
    _, singular, vt = np.linalg.svd(centred, full_matrices=False)
    variance = singular**2
    ratio = variance[:2] / variance.sum() if variance.sum() > 0 else np.zeros(2)
    return {
        "components": np.round(centred @ vt[:2].T, 4).tolist(),
        "explained_variance_ratio": ratio.tolist(),
    }


def run_cell(cell_data: dict[str, Any], cell_dir: str, threads: int = 1) -> dict[str, Any] | None:
    """Train and score one cell into ``cell_dir`` (created if missing); resume from its last
    checkpoint if it has one. A published agent (:mod:`snn_bench.reference`) is scored
    without training; if its weight files are missing the cell writes ``skipped.json`` (the
    paths looked for) and returns None. Returns what ``metrics.json`` holds.

    ``threads`` torch threads (default one: cells run side by side, one per core). A resumed
    cell continues exactly where its checkpoint was when it runs with the thread count it
    started with; another count changes the floating-point summation order, not the method.
    """
    torch.set_num_threads(threads)
    cell = Cell.from_dict(cell_data)
    folder = Path(cell_dir)
    folder.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    write_json(folder / "cell.json", cell.to_dict())
    if cell.agent in PUBLISHED_AGENTS:
        published = PUBLISHED_AGENTS[cell.agent]
        try:
            policy = load_published(cell.agent)
        except MissingReference as exc:
            write_json(folder / SKIPPED_FILE, {"reason": str(exc)})
            return None
        algorithm, spiking, citation, hp = (
            published.algorithm,
            published.spiking,
            published.citation,
            {"files": [str(reference_dir() / f) for f in published.files]},
        )
        state = {"steps": 0, "episodes": 0, "train_wall_s": 0.0, "curve": {"steps": [], "mean": []}}
        scored = Scored.of_published(policy)
    else:
        spec = AGENTS[cell.agent]
        algorithm, spiking, citation = spec.algorithm.__name__, spec.spiking, spec.citation
        hp = _plain(spec.resolved_hyperparameters(cell.env_id, cell.agent_overrides))
    write_json(
        folder / "config.json",
        json_safe(
            {
                "cell": cell.to_dict(),
                "algorithm": algorithm,
                "spiking": spiking,
                "citation": citation,
                "hyperparameters": hp,
                **provenance(),
            }
        ),
    )
    if cell.agent not in PUBLISHED_AGENTS:
        model, state = train(cell, folder)
        state["phase"] = "scoring"
        write_progress(folder, state, cell, state["steps"], 0.0)
        save_model(model, folder / "model.zip")
        scored = Scored.of_model(model)
    write_json(folder / "learning_curve.json", state["curve"])
    scores = score(cell, scored, folder)
    metrics = json_safe(
        {
            "cell": cell.to_dict(),
            "algorithm": algorithm,
            "spiking": spiking,
            "citation": citation,
            "precision": _precision(hp),
            "steps": state["steps"],
            "episodes": state["episodes"],
            "train_wall_s": state["train_wall_s"],
            "train_steps_per_s": state["steps"] / state["train_wall_s"]
            if state["train_wall_s"]
            else None,
            "wall_time_s": time.perf_counter() - started,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "learning_curve": state["curve"],
            "scores": scores,
            **provenance(),
        }
    )
    state["phase"] = "done"
    write_progress(folder, state, cell, state["steps"], 0.0)
    write_json(folder / "metrics.json", metrics)
    return metrics


def _precision(hyperparameters: dict[str, Any]) -> str:
    """The arithmetic precision a cell trained its actor in: the ``precision`` override (or
    policy keyword), ``"fp32"`` when none is set."""
    policy_kwargs = hyperparameters.get("policy_kwargs") or {}
    return str(hyperparameters.get("precision") or policy_kwargs.get("precision") or "fp32")


def _plain(value: Any) -> Any:
    """Hyperparameters as JSON-able data (classes and functions by name)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return getattr(value, "__name__", repr(value))
