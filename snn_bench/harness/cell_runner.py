"""One cell from start to finished folder: train (or load a released network), score, write.

:func:`run_cell` is what a worker process (or a Ray task) runs for one
:class:`~snn_bench.harness.cells.Cell`; every file it writes goes through the cell's
:class:`~snn_bench.harness.cell_folder.CellFolder`.

Scoring (after training), into ``metrics.json``
    The deterministic evaluation of :func:`snn_bench.scoring.evaluation.evaluate` over
    ``eval_episodes`` (seeds ``EVAL_SEED + 1000 * seed + i``; with the cell's ``eval_pairs``,
    episode ``i`` plays the world's fixed start-goal pair ``i``), with the policy network's
    operations counted and priced on every energy profile; the env family's own scores
    (:mod:`snn_bench.families`: for the hexapod the reward without survival, walked, and the
    CoT over the episodes that walked); for spiking agents the same evaluation with 8-bit
    weights (:mod:`snn_bench.scoring.quantize`) and the actor exported to NIR (``actor.nir``);
    and a small trace of one episode (``trace.json``, :mod:`snn_bench.scoring.traces`).
"""

from __future__ import annotations

import resource
import time
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import torch

from ..agents import AGENTS, export_nir, save_model
from ..families import family_of
from ..scoring.evaluation import evaluate
from ..scoring.metrics import REWARD, SUCCESS_RATE
from ..scoring.policies import Scored
from ..scoring.quantize import evaluate_quantized
from ..scoring.traces import trace
from .cell_folder import CellFolder
from .cells import Cell
from .evaluation_env import eval_env, eval_target
from .provenance import provenance
from .released import RELEASED_AGENTS, MissingReference, load_released, reference_dir
from .training import train, write_progress

EVAL_SEED = 1_000_000
"""Base seed of the final evaluation's episodes (far from the training seeds)."""


@dataclass(frozen=True)
class _Agent:
    """What a cell's config and metrics say of its agent."""

    algorithm: str
    spiking: bool
    citation: str
    hyperparameters: dict[str, Any]


def run_cell(cell_data: dict[str, Any], cell_dir: str, threads: int = 1) -> dict[str, Any] | None:
    """Train and score one cell into ``cell_dir`` (created if missing); resume from its last
    checkpoint if it has one. A released agent (:mod:`snn_bench.harness.released`) is scored
    without training; if its weight files are missing the cell writes ``skipped.json`` (the
    paths looked for) and returns None. Returns what ``metrics.json`` holds.

    ``threads`` torch threads (default one: cells run side by side, one per core). A resumed
    cell continues exactly where its checkpoint was when it runs with the thread count it
    started with; another count changes the floating-point summation order, not the method.
    """
    torch.set_num_threads(threads)
    cell = Cell.from_dict(cell_data)
    folder = CellFolder(cell_dir).create()
    started = time.perf_counter()
    folder.write(folder.CELL, cell.to_dict())
    if cell.agent in RELEASED_AGENTS:
        try:
            policy = load_released(cell.agent)
        except MissingReference as exc:
            folder.write_skipped(str(exc))
            return None
        agent = _released(cell)
        _write_config(folder, cell, agent)
        state = {"steps": 0, "episodes": 0, "train_wall_s": 0.0, "curve": {"steps": [], "mean": []}}
        scored = Scored.of_released(policy)
    else:
        agent = _trained(cell)
        _write_config(folder, cell, agent)
        model, state = train(cell, folder)
        state["phase"] = "scoring"
        write_progress(folder, state, cell, state["steps"], 0.0)
        save_model(model, folder.file(folder.MODEL))
        scored = Scored.of_model(model)
    folder.write(folder.CURVE, state["curve"])
    metrics = _metrics(cell, agent, state, score(cell, scored, folder), started)
    state["phase"] = "done"
    write_progress(folder, state, cell, state["steps"], 0.0)
    folder.write(folder.METRICS, metrics)
    return folder.read(folder.METRICS)


def _released(cell: Cell) -> _Agent:
    released = RELEASED_AGENTS[cell.agent]
    files = [str(reference_dir() / f) for f in released.files]
    return _Agent(released.algorithm, released.spiking, released.citation, {"files": files})


def _trained(cell: Cell) -> _Agent:
    spec = AGENTS[cell.agent]
    hp = _plain(spec.resolved_hyperparameters(cell.env_id, cell.agent_overrides))
    return _Agent(spec.algorithm.__name__, spec.spiking, spec.citation, hp)


def _write_config(folder: CellFolder, cell: Cell, agent: _Agent) -> None:
    folder.write(
        folder.CONFIG,
        {
            "cell": cell.to_dict(),
            "algorithm": agent.algorithm,
            "spiking": agent.spiking,
            "citation": agent.citation,
            "hyperparameters": agent.hyperparameters,
            **provenance(),
        },
    )


def _metrics(cell: Cell, agent: _Agent, state: dict, scores: dict, started: float) -> dict:
    return {
        "cell": cell.to_dict(),
        "algorithm": agent.algorithm,
        "spiking": agent.spiking,
        "citation": agent.citation,
        "precision": _precision(agent.hyperparameters),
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


def score(cell: Cell, scored: Scored, folder: CellFolder) -> dict[str, Any]:
    """Every score of a trained model or released policy (module docstring, "Scoring"); writes
    the NIR graph and the trace into ``folder``."""
    env_id, env_kwargs = eval_target(cell)
    family = family_of(env_id)
    seed = EVAL_SEED + 1000 * cell.seed
    env = eval_env(cell)
    try:
        result = evaluate(env, scored.act, cell.eval_episodes, seed, count_ops=scored.counted)
        result.update(family.scores(env.episodes[: cell.eval_episodes], result))
    finally:
        env.close()
    if scored.quantizable is not None:
        low = evaluate_quantized(
            lambda: eval_env(cell),
            scored.quantizable,
            cell.eval_episodes,
            seed,
            act=scored.act_with,
            full_precision=result,
        )
        result["quantized_8bit"] = {
            REWARD: low["quantized"][REWARD],
            SUCCESS_RATE: low["quantized"][SUCCESS_RATE],
            "reward_change": low["reward_change"],
        }
    if scored.spiking is not None:
        try:
            export_nir(scored.spiking, folder.file(folder.NIR))
            result["nir"] = {"file": folder.NIR, "error": None}
        except ValueError as exc:  # a network NIR cannot express (recorded, not fatal)
            result["nir"] = {"file": None, "error": str(exc)}
    record = family.trace_step
    folder.write(folder.TRACE, trace(gym.make(env_id, **env_kwargs), scored, seed, record))
    return result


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
