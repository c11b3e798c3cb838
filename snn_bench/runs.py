"""Run folders: ``runs/<timestamp>/`` with one folder per cell, atomic files, resume state.

Layout of one run (``python -m snn_bench.run`` makes one per invocation)::

    runs/2026-12-15T10-00-00/
        run.json                 the suite, budget, options and every cell (a resume reads it)
        000-Hexapod-v0-alpha0.8-popsan-ppo-s0/
            cell.json            the cell (env, kwargs, agent, overrides, seed, budget, steps)
            config.json          resolved hyperparameters, versions, git commit, machine
            progress.json        steps done, steps/s, last eval reward (the progress display)
            monitor.csv          SB3 Monitor: one line per training episode
            checkpoint/          latest mid-cell checkpoint (see snn_bench.train)
            learning_curve.json  eval reward every eval_interval steps
            model.zip, model.zip.vecnormalize.pkl   the final model and its normaliser
            metrics.json         the cell's scores (its presence marks the cell done)
            error.json           why the cell failed (its presence marks it failed)
            skipped.json         why a published agent's cell did not run (its weights missing)
            actor.nir, trace.json   spiking actors' NIR graph; the small analysis trace

Every JSON file is written atomically (a temp file in the same folder, then ``os.replace``), so
a killed run never leaves a half-written file behind.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import tempfile
from collections.abc import Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

RUN_FILE = "run.json"
CELL_FILE = "cell.json"
METRICS_FILE = "metrics.json"
ERROR_FILE = "error.json"
SKIPPED_FILE = "skipped.json"
PROGRESS_FILE = "progress.json"
PACKAGES = (
    "snn-bench",
    "gymnasium",
    "mujoco",
    "dm-control",
    "pybullet",
    "torch",
    "stable-baselines3",
    "numpy",
    "numba",
    "nir",
)
"""Packages whose versions every cell records."""


class RunError(ValueError):
    """A run folder that cannot be made or resumed; the message names the folder."""


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` as JSON to ``path`` atomically (temp file + ``os.replace``)."""
    write_bytes(path, (json.dumps(data, indent=1, allow_nan=False) + "\n").encode())


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same folder + ``os.replace``)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_json(path: Path) -> Any:
    """The JSON in ``path``."""
    return json.loads(Path(path).read_text())


def new_run_dir(out: str | Path) -> Path:
    """A new, empty ``<out>/<UTC timestamp>/`` folder (a suffix keeps two runs in the same second
    apart).

    Raises:
        RunError: ``out`` cannot be created or written.
    """
    out = Path(out)
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H-%M-%S")
    try:
        out.mkdir(parents=True, exist_ok=True)
        for suffix in ("", *(f"-{i}" for i in range(1, 1000))):
            path = out / f"{stamp}{suffix}"
            try:
                path.mkdir()
            except FileExistsError:
                continue
            return path
    except OSError as exc:
        raise RunError(f"cannot write the output folder {str(out)!r}: {exc.strerror}") from None
    raise RunError(f"{out}: too many runs started in the same second")


def load_run(path: str | Path) -> dict[str, Any]:
    """The ``run.json`` of the run folder ``path``.

    Raises:
        RunError: ``path`` is not a folder, has no (readable, valid) ``run.json``.
    """
    path = Path(path)
    if not path.is_dir():
        raise RunError(f"--resume {str(path)!r}: not a folder")
    try:
        run = read_json(path / RUN_FILE)
    except OSError:
        raise RunError(f"--resume {str(path)!r}: not a run folder (no {RUN_FILE})") from None
    except json.JSONDecodeError as exc:
        raise RunError(f"--resume {str(path)!r}: {RUN_FILE} is not valid JSON ({exc})") from None
    if not isinstance(run, dict) or not isinstance(run.get("cells"), list):
        raise RunError(f"--resume {str(path)!r}: {RUN_FILE} lists no cells")
    return run


def cell_state(cell_dir: Path) -> str:
    """``"done"`` (metrics written), ``"failed"`` (error written), ``"skipped"`` (a published
    agent's weights were missing), ``"partial"`` (a checkpoint exists) or ``"new"``."""
    if (cell_dir / METRICS_FILE).exists():
        return "done"
    if (cell_dir / ERROR_FILE).exists():
        return "failed"
    if (cell_dir / SKIPPED_FILE).exists():
        return "skipped"
    if (cell_dir / "checkpoint" / "state.json").exists():
        return "partial"
    return "new"


def versions() -> dict[str, str | None]:
    """Installed versions of :data:`PACKAGES` and Python (None: not installed)."""
    found: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def git_commit(folder: Path | None = None) -> str | None:
    """The git commit of the source tree (``HEAD``, ``+dirty`` when it has local changes), None
    when it is not a git checkout."""
    where = folder or Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=where,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def machine() -> dict[str, Any]:
    """CPU model, core count, OS, GPU name (None without CUDA) and this process's torch
    threads (None without torch)."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    gpu = threads = None
    try:
        import torch

        threads = torch.get_num_threads()
        if torch.cuda.is_available():
            gpu = torch.cuda.get_device_name(0)
    except ImportError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "os": platform.platform(),
        "hostname": platform.node(),
        "gpu": gpu,
        "torch_threads": threads,
    }


def provenance() -> dict[str, Any]:
    """What every cell records about where it ran: versions, git commit, machine."""
    return {"versions": versions(), "git_commit": git_commit(), "hardware": machine()}


def json_safe(value: Any) -> Any:
    """``value`` with numpy scalars/arrays turned into plain JSON types and non-finite floats
    into None (JSON has no NaN)."""
    import math

    import numpy as np

    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
