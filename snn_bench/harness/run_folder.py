"""Run folders: ``runs/<timestamp>/`` with ``run.json`` and one folder per cell.

Layout of one run (``python -m snn_bench.run`` makes one per invocation)::

    runs/2026-12-15T10-00-00/
        run.json                 the suite, budget, options and every cell (a resume reads it)
        leaderboard.json         the run's rows, rewritten as cells finish
        000-Hexapod-v0-alpha0.8-popsan-ppo-s0/   a cell folder (snn_bench.harness.cell_folder)
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..storage import read_json, write_json

RUN_FILE = "run.json"
LEADERBOARD_FILE = "leaderboard.json"


class RunError(ValueError):
    """A run folder that cannot be made or resumed; the message names the folder."""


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


def write_run(path: Path, plan: dict[str, Any]) -> None:
    """Write the run's ``run.json`` (what :func:`load_run` reads back)."""
    write_json(path / RUN_FILE, plan)
