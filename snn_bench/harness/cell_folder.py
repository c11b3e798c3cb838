"""One cell's folder: the name of every file in it, and every read and write of them.

Layout (``runs/<timestamp>/<index>-<cell name>/``)::

    cell.json            the cell (env, kwargs, agent, overrides, seed, budget, steps)
    config.json          resolved hyperparameters, versions, git commit, machine
    progress.json        steps done, steps/s, last eval reward, phase (the progress display)
    train_<i>.monitor.csv   SB3 Monitor of training env copy i: one line per episode
    checkpoint/          the latest mid-cell checkpoint (snn_bench.harness.checkpoints):
                         model.zip, model.zip.vecnormalize.pkl, replay/, extra.pkl, state.json
    learning_curve.json  eval reward every eval_interval steps
    model.zip, model.zip.vecnormalize.pkl   the final model and its normaliser
    metrics.json         the cell's scores (its presence marks the cell done)
    error.json           why the cell failed (its presence marks it failed)
    skipped.json         why a released agent's cell did not run (its weights missing)
    actor.nir, trace.json   a spiking actor's NIR graph; the small analysis trace

Every file is written through :mod:`snn_bench.storage` (atomic, the umask's mode). The model
and its normaliser are written by :func:`snn_bench.agents.save_model`, which names the
normaliser ``<model>.vecnormalize.pkl``; a checkpoint holds the same pair under the same names.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from ..storage import json_safe, read_json, write_json


class CellFolder:
    """The folder of one cell (created by :meth:`create`; nothing is written before)."""

    CELL = "cell.json"
    CONFIG = "config.json"
    PROGRESS = "progress.json"
    CURVE = "learning_curve.json"
    METRICS = "metrics.json"
    ERROR = "error.json"
    SKIPPED = "skipped.json"
    TRACE = "trace.json"
    NIR = "actor.nir"
    MODEL = "model.zip"
    NORMALIZER = f"{MODEL}.vecnormalize.pkl"
    """The name :func:`snn_bench.agents.save_model` gives the ``VecNormalize`` statistics."""
    CHECKPOINT = "checkpoint"
    CHECKPOINT_STATE = "state.json"
    """Written last into a checkpoint: its presence marks the checkpoint complete."""
    CHECKPOINT_EXTRA = "extra.pkl"
    CHECKPOINT_REPLAY = "replay"
    LEGACY_NORMALIZER = "vecnormalize.pkl"
    """The normaliser's name in checkpoints written before the two names were one."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def __repr__(self) -> str:
        return f"CellFolder({str(self.path)!r})"

    @property
    def name(self) -> str:
        """The folder's name (``<index>-<cell name>``)."""
        return self.path.name

    def create(self) -> CellFolder:
        """Make the folder (and its parents) if missing; returns itself."""
        self.path.mkdir(parents=True, exist_ok=True)
        return self

    def file(self, name: str) -> Path:
        """The path of the file called ``name`` (one of the class's names)."""
        return self.path / name

    def has(self, name: str) -> bool:
        """Whether the file ``name`` exists."""
        return (self.path / name).exists()

    def write(self, name: str, data: Any) -> None:
        """Write ``data`` (made JSON-safe) into the JSON file ``name``."""
        write_json(self.path / name, json_safe(data))

    def read(self, name: str) -> Any:
        """The content of the JSON file ``name``."""
        return read_json(self.path / name)

    # the cell's outcome ------------------------------------------------------------------

    def state(self) -> str:
        """``"done"`` (metrics written), ``"failed"`` (error written), ``"skipped"`` (a released
        agent's weights were missing), ``"partial"`` (a checkpoint exists) or ``"new"``."""
        for name, state in ((self.METRICS, "done"), (self.ERROR, "failed")):
            if self.has(name):
                return state
        if self.has(self.SKIPPED):
            return "skipped"
        return "partial" if self.latest_checkpoint() is not None else "new"

    def finished(self) -> bool:
        """Whether the cell ended: done, failed or skipped."""
        return any(self.has(n) for n in (self.METRICS, self.ERROR, self.SKIPPED))

    def write_error(self, message: str, traceback: str | None) -> None:
        """Mark the cell failed: ``error.json`` with the message and traceback."""
        self.create().write(self.ERROR, {"error": message, "traceback": traceback})

    def error(self) -> str:
        """Why the cell failed (``"did not finish"`` when it neither failed nor finished)."""
        return self.read(self.ERROR)["error"] if self.has(self.ERROR) else "did not finish"

    def write_skipped(self, reason: str) -> None:
        """Mark the cell skipped: ``skipped.json`` with the reason."""
        self.write(self.SKIPPED, {"reason": reason})

    def skipped_reason(self) -> str:
        """Why the cell was skipped."""
        return self.read(self.SKIPPED)["reason"]

    def forget_outcome(self) -> None:
        """Remove a failure or skip, so that the cell runs again (its cause may be gone)."""
        for name in (self.ERROR, self.SKIPPED):
            self.file(name).unlink(missing_ok=True)

    # training files ----------------------------------------------------------------------

    def monitor_prefix(self, index: int) -> str:
        """What SB3's ``Monitor`` is given for env copy ``index`` (it adds ``.monitor.csv``)."""
        return str(self.path / f"train_{index}")

    def monitor_file(self, index: int) -> Path:
        """The monitor file of training env copy ``index``."""
        return self.path / f"train_{index}.monitor.csv"

    def checkpoint_dirs(self) -> tuple[Path, Path, Path]:
        """``(current, staging, previous)``: the checkpoint, the folder a new one is written
        into, and where the current one waits while the new one is swapped in."""
        current = self.path / self.CHECKPOINT
        return (
            current,
            current.with_name(f"{self.CHECKPOINT}.tmp"),
            current.with_name(f"{self.CHECKPOINT}.old"),
        )

    def new_checkpoint(self) -> Path:
        """An empty staging folder for the next checkpoint."""
        _, staging, _ = self.checkpoint_dirs()
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir()
        return staging

    def commit_checkpoint(self) -> None:
        """Swap the staging folder in as the checkpoint: the current one steps aside first,
        so that a kill at any moment leaves one complete checkpoint."""
        current, staging, previous = self.checkpoint_dirs()
        shutil.rmtree(previous, ignore_errors=True)
        if current.exists():
            current.rename(previous)
        staging.rename(current)
        shutil.rmtree(previous, ignore_errors=True)

    def latest_checkpoint(self) -> Path | None:
        """The newest complete checkpoint (the current, else the one set aside), or None."""
        current, _, previous = self.checkpoint_dirs()
        for folder in (current, previous):
            if (folder / self.CHECKPOINT_STATE).exists():
                return folder
        return None

    def checkpoint_normalizer(self, checkpoint: Path) -> Path | None:
        """The normaliser file of ``checkpoint``, None when the model has none."""
        for name in (self.NORMALIZER, self.LEGACY_NORMALIZER):
            if (checkpoint / name).exists():
                return checkpoint / name
        return None
