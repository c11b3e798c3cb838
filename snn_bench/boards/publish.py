"""Publishing a run's rows as its cells finish: the run's ``leaderboard.json`` and, when
asked, the merge into a checked-in leaderboard with each row's first-seed trace beside it."""

from __future__ import annotations

import shutil
from pathlib import Path

from ..harness.cell_folder import CellFolder
from ..harness.run_folder import LEADERBOARD_FILE
from . import board_file, paper_rows, results


class Publisher:
    """Writes the leaderboards as cells finish, not only at the end of the run: on each poll
    where a cell has finished since the last write, the run's ``leaderboard.json`` (and the
    ``--leaderboard`` / ``--publish`` target) get the rows of every cell finished so far. A run
    that is cut off keeps the rows of its finished cells; a key's row holds the seeds finished
    so far, and the next write replaces it."""

    def __init__(
        self,
        target: Path | None,
        publish: bool,
        run_dir: Path,
        suite: str,
        budget: str,
        cells,
        folders,
    ) -> None:
        self.target, self.publish = target, publish
        self.run_dir, self.suite, self.budget = run_dir, suite, budget
        self.cells, self.folders = cells, folders
        self.published: set[Path] = set()
        self.entries: list[dict] = []  # the rows of the last write

    def poll(self) -> None:
        done = {f for f in self.folders if CellFolder(f).has(CellFolder.METRICS)}
        if done <= self.published:
            return
        finished, _, _ = outcomes(self.cells, self.folders)
        self.entries = write_leaderboards(
            self.target, self.publish, self.run_dir, self.suite, self.budget, finished
        )
        self.published = done


def write_leaderboards(
    target: Path | None, publish: bool, run_dir: Path, suite: str, budget: str, finished
) -> list[dict]:
    """The run's own ``leaderboard.json`` and, when asked, the merge into the target file
    (with each entry's first-seed trace copied beside it, so the page has it)."""
    if not finished:
        return []
    traces = {}
    for cell, _, folder in finished:
        if CellFolder(folder).has(CellFolder.TRACE):
            traces.setdefault(cell.key, f"{folder.name}/{CellFolder.TRACE}")
    entries = results.build_entries(finished, run_dir.name, traces)
    board_file.merge(run_dir / LEADERBOARD_FILE, entries, suite, budget)
    if target is not None:
        trace_dir = target.parent / "traces" / suite
        trace_dir.mkdir(parents=True, exist_ok=True)
        published = []
        for entry in entries:
            if entry["trace"]:
                name = "".join(ch if ch.isalnum() else "_" for ch in entry["key"]) + ".json"
                shutil.copyfile(run_dir / entry["trace"], trace_dir / name)
                entry = {**entry, "trace": f"traces/{suite}/{name}"}
            published.append(entry)
        if publish:
            published += paper_rows.published_entries(suite)
        board_file.merge(target, published, suite, budget, replace_published=publish)
    return entries


def outcomes(cells, folders) -> tuple[list, list, list]:
    """(finished, failed, skipped) cells of a run: ``(cell, metrics, folder)`` for the finished,
    ``(cell, why)`` for the others (a cell that is neither: "did not finish")."""
    finished, failed, skipped = [], [], []
    for cell, path in zip(cells, folders, strict=True):
        folder = CellFolder(path)
        if folder.has(folder.METRICS):
            finished.append((cell, folder.read(folder.METRICS), path))
        elif folder.has(folder.SKIPPED):
            skipped.append((cell, folder.skipped_reason()))
        else:
            failed.append((cell, folder.error()))
    return finished, failed, skipped
