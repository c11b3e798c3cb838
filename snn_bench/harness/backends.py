"""Where cells run: ``local`` (a process pool on this machine) or ``ray`` (one Ray task a cell).

Both run :func:`run_guarded` on each (cell, folder) job, so both leave the same run folder
(:mod:`snn_bench.harness.cell_folder`); the caller watches the folders' ``progress.json``
files through ``on_poll`` while the jobs run and gets one :class:`Outcome` per job.

- ``local``: one fresh ``multiprocessing`` process per cell, started with ``spawn`` (no forked
  torch or MuJoCo state; a cell's peak memory is its own), ``threads`` torch threads each
  (default one), ``workers`` processes at once (default: the cores over ``threads``). A worker
  that dies (killed, out of memory) fails its cell, not the run. An interrupted run (Ctrl-C,
  SIGTERM) terminates its workers, whenever it comes (also between two cells); their cells
  keep their last checkpoint for ``--resume``.
- ``ray``: each cell is a ``ray.remote(num_cpus=threads)`` task on a local Ray runtime started here
  with ``workers`` CPUs, or on an existing cluster (``address``, e.g. ``"auto"``). The cell
  writes its folder where the task runs, so on a multi-machine cluster the run folder must be
  on storage every node sees (a shared file system). Ray is the optional extra
  ``pip install snn-bench[ray]``.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .cell_folder import CellFolder

BACKENDS = ("local", "ray")
POLL_S = 1.0


@dataclass(frozen=True)
class Outcome:
    """How one job ended: ``ok`` with its metrics, or not with its error message."""

    cell_dir: str
    ok: bool
    error: str | None = None


def run_guarded(cell: dict[str, Any], cell_dir: str, threads: int = 1) -> Outcome:
    """Run one cell (:func:`snn_bench.harness.cell_runner.run_cell` with ``threads`` torch
    threads); an exception is written to the cell's ``error.json`` (message and traceback)
    and returned, never raised."""
    try:
        from .cell_runner import run_cell

        run_cell(cell, cell_dir, threads)
    except Exception as exc:  # a failed cell is recorded, the others go on
        message = f"{type(exc).__name__}: {exc}"
        CellFolder(cell_dir).write_error(message, traceback.format_exc())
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
    threads: int = 1,
) -> list[Outcome]:
    """Run every ``(cell, cell_dir)`` job on ``backend``, each cell with ``threads`` torch
    threads (a Ray task asks for as many CPUs), ``workers`` cells at once (default: the cores
    over ``threads``); outcomes in job order.

    Raises:
        ValueError: unknown backend, or ``ray`` without Ray installed.
    """
    workers = workers or max(1, default_workers() // threads)
    if backend == "local":
        return _run_local(jobs, workers, on_poll, threads)
    if backend == "ray":
        return _run_ray(jobs, workers, address, on_poll, threads)
    raise ValueError(f"unknown backend {backend!r}; backends: {', '.join(BACKENDS)}")


def _set_worker_env(threads: int) -> None:
    os.environ["OMP_NUM_THREADS"] = str(threads)
    os.environ["MKL_NUM_THREADS"] = str(threads)


def _run_local(jobs, workers: int, on_poll, threads: int) -> list[Outcome]:
    """Up to ``workers`` cell processes at once, a new one as each ends; ``on_poll`` every
    ``POLL_S`` seconds. On any exception (Ctrl-C, SIGTERM as ``SystemExit``) the running cell
    processes are terminated and joined before it propagates."""
    context = multiprocessing.get_context("spawn")
    waiting = list(jobs)
    running: dict[int, tuple[Any, Any, str]] = {}  # sentinel -> (process, pipe end, folder)
    outcomes: dict[str, Outcome] = {}
    try:
        while waiting or running:
            while waiting and len(running) < workers:
                cell, folder = waiting.pop(0)
                receive, send = context.Pipe(duplex=False)
                process = context.Process(target=_local_job, args=(cell, folder, send, threads))
                process.start()
                send.close()
                running[process.sentinel] = (process, receive, folder)
            for sentinel in multiprocessing.connection.wait(list(running), timeout=POLL_S):
                process, receive, folder = running.pop(sentinel)
                process.join()
                outcomes[folder] = _local_outcome(process, receive, folder)
            if on_poll is not None:
                on_poll()
    except BaseException:  # interrupted: stop the cells, keep their checkpoints
        for process, _, _ in running.values():
            process.terminate()
        for process, _, _ in running.values():
            process.join(timeout=60)
        raise
    return [outcomes[folder] for _, folder in jobs]


def _local_job(cell: dict[str, Any], cell_dir: str, send, threads: int) -> None:
    _set_worker_env(threads)
    send.send(run_guarded(cell, cell_dir, threads))
    send.close()


def _local_outcome(process, receive, folder: str) -> Outcome:
    """What the ended cell process sent, or, if it died first, a failure written to its
    ``error.json``."""
    if receive.poll():
        try:
            return receive.recv()
        except EOFError:
            pass
    return _died(folder, f"worker process died (exit code {process.exitcode})")


def _died(folder: str, message: str) -> Outcome:
    CellFolder(folder).write_error(message, None)
    return Outcome(folder, False, message)


def _run_ray(jobs, workers: int, address: str | None, on_poll, threads: int) -> list[Outcome]:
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
        task = ray.remote(num_cpus=threads, max_retries=0)(_ray_job)
        refs = {task.remote(cell, folder, threads): folder for cell, folder in jobs}
        pending = list(refs)
        outcomes: dict[str, Outcome] = {}
        while pending:
            done, pending = ray.wait(pending, num_returns=len(pending), timeout=POLL_S)
            for ref in done:
                folder = refs[ref]
                try:
                    outcomes[folder] = ray.get(ref)
                except Exception as exc:  # the task's process died
                    outcomes[folder] = _died(folder, f"ray task died: {type(exc).__name__}: {exc}")
            if on_poll is not None:
                on_poll()
    finally:
        if started_here:
            ray.shutdown()
    return [outcomes[folder] for _, folder in jobs]


def _ray_job(cell: dict[str, Any], cell_dir: str, threads: int) -> Outcome:
    _set_worker_env(threads)
    return run_guarded(cell, cell_dir, threads)
