"""Mid-cell checkpoints (every ``checkpoint_every`` steps) and the exact resume from them.

A checkpoint (the cell folder's ``checkpoint/``) holds the model (weights and optimiser states,
:func:`snn_bench.agents.save_model`, with its ``VecNormalize`` statistics), the replay buffer's
filled rows, the RNG states (Python, NumPy, torch), each env copy's episode in progress (its
reset seed and the actions since), the monitor files' lengths, and the training state with the
learning curve so far; it is written into a staging folder and swapped in with renames, the
state last, so a kill at any moment leaves the previous complete checkpoint. :func:`resume`
restores all of it and *replays* the episode in progress (the envs are deterministic under a
seed and the same actions), so a resumed cell continues exactly where the checkpoint was: same
learning curve and same final weights as an uninterrupted run (tested). What a kill loses is
the steps since the last checkpoint.
"""

from __future__ import annotations

import pickle
import random
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from ..agents import routed_products, save_model
from ..storage import json_safe, read_json, write_bytes, write_json
from .cell_folder import CellFolder

_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def save(model: BaseAlgorithm, folder: CellFolder, state: dict) -> None:
    """Write a checkpoint of ``model`` and the training ``state`` (module docstring)."""
    tmp = folder.new_checkpoint()
    save_model(model, tmp / folder.MODEL)
    if isinstance(model, OffPolicyAlgorithm):
        _save_buffer(model, tmp / folder.CHECKPOINT_REPLAY)
    envs = model.get_env().unwrapped
    extra = {
        "rng": {
            "python": random.getstate(),
            "numpy": np.random.get_state(),  # noqa: NPY002  (SB3 draws from the global one)
            "torch": torch.get_rng_state(),
        },
        "envs": [e.snapshot() for e in envs.envs],
        "monitor_bytes": [folder.monitor_file(i).stat().st_size for i in range(len(envs.envs))],
    }
    write_bytes(tmp / folder.CHECKPOINT_EXTRA, pickle.dumps(extra))
    write_json(tmp / folder.CHECKPOINT_STATE, json_safe(state))
    folder.commit_checkpoint()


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


def resume(
    folder: CellFolder,
    checkpoint: Path,
    algorithm: type[BaseAlgorithm],
    make_venv: Callable[[], DummyVecEnv],
) -> tuple[BaseAlgorithm, dict]:
    """The model and training state of ``checkpoint``, on the training envs ``make_venv``
    builds (after the monitor files are cut back to their length at the checkpoint), each env
    copy replayed to its episode in progress."""
    extra = pickle.loads((checkpoint / folder.CHECKPOINT_EXTRA).read_bytes())  # noqa: S301
    for i, size in enumerate(extra["monitor_bytes"]):
        with open(folder.monitor_file(i), "r+b") as handle:
            handle.truncate(size)
    raw = make_venv()
    for env, snapshot in zip(raw.envs, extra["envs"], strict=True):
        env.restore(snapshot)
    venv = raw
    normalizer = folder.checkpoint_normalizer(checkpoint)
    if normalizer is not None:
        venv = VecNormalize.load(str(normalizer), raw)
    model = routed_products(algorithm.load(checkpoint / folder.MODEL, env=venv, force_reset=False))
    if isinstance(model, OffPolicyAlgorithm):
        _load_buffer(model, checkpoint / folder.CHECKPOINT_REPLAY)
    random.setstate(extra["rng"]["python"])
    np.random.set_state(extra["rng"]["numpy"])  # noqa: NPY002  (SB3 draws from the global one)
    torch.set_rng_state(extra["rng"]["torch"])
    return model, read_json(checkpoint / folder.CHECKPOINT_STATE)
