"""Where cells run: ``local`` (a process pool on this machine) or ``ray`` (one Ray task a cell).

Both run :func:`run_guarded` on each (cell, folder) job, so both leave the same run folder
(:mod:`snn_bench.runs`); the caller watches the folders' ``progress.json`` files through
``on_poll`` while the jobs run and gets one :class:`Outcome` per job.

- ``local``: ``concurrent.futures.ProcessPoolExecutor`` with the ``spawn`` start method (no
  forked torch or MuJoCo state), one fresh process per cell (``max_tasks_per_child=1``, so a
  cell's peak memory is its own), one torch thread each, ``workers`` processes at once
  (default: the number of cores). A worker that dies (killed, out of memory) fails its cell,
  not the run. An interrupted run (Ctrl-C, SIGTERM) terminates its workers; their cells keep
  their last checkpoint for ``--resume``.
- ``ray``: each cell is a ``ray.remote(num_cpus=1)`` task on a local Ray runtime started here
  with ``workers`` CPUs, or on an existing cluster (``address``, e.g. ``"auto"``). The cell
  writes its folder where the task runs, so on a multi-machine cluster the run folder must be
  on storage every node sees (a shared file system). Ray is the optional extra
  ``pip install snn-bench[ray]``.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .runs import ERROR_FILE, write_json

BACKENDS = ("local", "ray")
POLL_S = 1.0


@dataclass(frozen=True)
class Outcome:
    """How one job ended: ``ok`` with its metrics, or not with its error message."""

    cell_dir: str
    ok: bool
    error: str | None = None


def run_guarded(cell: dict[str, Any], cell_dir: str) -> Outcome:
    """Run one cell (:func:`snn_bench.train.run_cell`); an exception is written to the cell's
    ``error.json`` (message and traceback) and returned, never raised."""
    try:
        from .train import run_cell

        run_cell(cell, cell_dir)
    except Exception as exc:  # a failed cell is recorded, the others go on
        message = f"{type(exc).__name__}: {exc}"
        Path(cell_dir).mkdir(parents=True, exist_ok=True)
        write_json(
            Path(cell_dir) / ERROR_FILE,
            {"error": message, "traceback": traceback.format_exc()},
        )
        return Outcome(cell_dir, False, message)
    return Outcome(cell_dir, True)


def default_workers() -> int:
    """The number of cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def run_jobs(
    jobs: Sequence[tuple[dict[str, Any], str]],
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    on_poll: Callable[[], None] | None = None,
) -> list[Outcome]:
    """Run every ``(cell, cell_dir)`` job on ``backend``; outcomes in job order.

    Raises:
        ValueError: unknown backend, or ``ray`` without Ray installed.
    """
    workers = workers or default_workers()
    if backend == "local":
        return _run_local(jobs, workers, on_poll)
    if backend == "ray":
        return _run_ray(jobs, workers, address, on_poll)
    raise ValueError(f"unknown backend {backend!r}; backends: {', '.join(BACKENDS)}")


def _set_worker_env() -> None:
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"


def _run_local(jobs, workers: int, on_poll) -> list[Outcome]:
    if not jobs:
        return []
    context = multiprocessing.get_context("spawn")
    outcomes: dict[str, Outcome] = {}
    with cf.ProcessPoolExecutor(
        max_workers=min(workers, len(jobs)),
        mp_context=context,
        max_tasks_per_child=1,
        initializer=_set_worker_env,
    ) as pool:
        futures = {pool.submit(run_guarded, cell, folder): folder for cell, folder in jobs}
        pending = set(futures)
        try:
            _wait_local(futures, pending, outcomes, on_poll)
        except BaseException:  # interrupted (Ctrl-C, SIGTERM): stop the cells, keep checkpoints
            for process in list(pool._processes.values()):  # noqa: SLF001  (no public handle)
                process.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return [outcomes[folder] for _, folder in jobs]


def _wait_local(futures, pending, outcomes: dict[str, Outcome], on_poll) -> None:
    """Collect the pool's outcomes as cells finish, polling the display in between."""
    while pending:
        done, pending = cf.wait(pending, timeout=POLL_S)
        for future in done:
            folder = futures[future]
            try:
                outcomes[folder] = future.result()
            except Exception as exc:  # the worker process died (killed, out of memory)
                message = f"worker process died: {type(exc).__name__}: {exc}"
                write_json(Path(folder) / ERROR_FILE, {"error": message, "traceback": None})
                outcomes[folder] = Outcome(folder, False, message)
        if on_poll is not None:
            on_poll()


def _run_ray(jobs, workers: int, address: str | None, on_poll) -> list[Outcome]:
    try:
        import ray
    except ImportError:
        raise ValueError("--backend ray needs Ray: pip install 'snn-bench[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            ray.init(address=address, **options)
        else:
            ray.init(num_cpus=workers, **options)
    try:
        task = ray.remote(num_cpus=1, max_retries=0)(_ray_job)
        refs = {task.remote(cell, folder): folder for cell, folder in jobs}
        pending = list(refs)
        outcomes: dict[str, Outcome] = {}
        while pending:
            done, pending = ray.wait(pending, num_returns=len(pending), timeout=POLL_S)
            for ref in done:
                folder = refs[ref]
                try:
                    outcomes[folder] = ray.get(ref)
                except Exception as exc:  # the task's process died
                    message = f"ray task died: {type(exc).__name__}: {exc}"
                    write_json(Path(folder) / ERROR_FILE, {"error": message, "traceback": None})
                    outcomes[folder] = Outcome(folder, False, message)
            if on_poll is not None:
                on_poll()
    finally:
        if started_here:
            ray.shutdown()
    return [outcomes[folder] for _, folder in jobs]


def _ray_job(cell: dict[str, Any], cell_dir: str) -> Outcome:
    _set_worker_env()
    return run_guarded(cell, cell_dir)
