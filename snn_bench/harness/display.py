"""The progress display of a run: a rich display on a terminal, log lines otherwise."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from .cell_folder import CellFolder


class Display:
    """Progress of the running cells: a rich display on a terminal, log lines otherwise."""

    LOG_EVERY_S = 30.0

    def __init__(self, jobs: list[tuple[Any, Path]], total: int, done_before: int) -> None:
        self.jobs, self.total, self.done_before = jobs, total, done_before
        self.live = sys.stderr.isatty()
        self._logged: dict[Path, float] = {}
        self._finished: set[Path] = set()
        self._tasks: dict[Path, Any] = {}
        self.progress = None
        if self.live:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )

            self.progress = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[info]}"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
            )
            self.overall = self.progress.add_task(
                "cells", total=total, completed=done_before, info=""
            )
            self.progress.start()

    def poll(self) -> None:
        for index, (_, folder) in enumerate(self.jobs):
            if folder in self._finished:
                continue
            try:
                state = CellFolder(folder).read(CellFolder.PROGRESS)
            except (OSError, ValueError):
                continue
            finished = CellFolder(folder).finished()
            name = f"[{self.done_before + index + 1}/{self.total}] {folder.name}"
            reward = state.get("last_eval_reward")
            info = f"{state['steps_per_s']:.0f} steps/s" if state["steps_per_s"] else state["phase"]
            if reward is not None:
                info += f", last eval {reward:.1f}"
            if self.progress is not None:
                if folder not in self._tasks:
                    self._tasks[folder] = self.progress.add_task(
                        name, total=state["total"], info=""
                    )
                self.progress.update(self._tasks[folder], completed=state["steps"], info=info)
                if finished:
                    self.progress.remove_task(self._tasks[folder])
                    self.progress.advance(self.overall)
            else:
                now = time.monotonic()
                if finished or now - self._logged.get(folder, -1e9) >= self.LOG_EVERY_S:
                    self._logged[folder] = now
                    left = state["total"] - state["steps"]
                    eta = (
                        f", ETA {left / state['steps_per_s']:.0f} s" if state["steps_per_s"] else ""
                    )
                    status = "finished" if finished else f"{state['steps']}/{state['total']} steps"
                    print(f"{name}: {status} ({info}{eta})", file=sys.stderr, flush=True)
            if finished:
                self._finished.add(folder)

    def close(self) -> None:
        if self.progress is not None:
            self.progress.stop()
