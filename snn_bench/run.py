"""``python -m snn_bench.run``: train and score a grid of cells, print a table, write JSON.

With no arguments it runs the default suite (``quick``: one spiking agent beside its DNN
baseline on each env family, minutes on a laptop CPU) at its default budget, into
``runs/<UTC timestamp>/`` (one folder per cell: :mod:`snn_bench.harness.cell_folder`), and prints
a table
of the scores (:mod:`snn_bench.boards.results`). It writes nothing else: the checked-in
``leaderboards/<suite>.json`` changes only with ``--publish`` (or ``--leaderboard PATH``).

What runs
    ``--suite NAME`` (shipped: ``--list`` shows them) or ``--config FILE`` (your own suite
    YAML, same schema), or an ad-hoc grid: ``--env ID [--env-kwargs K=V ...] --agent NAME
    [--agent NAME ...] [--agent-kwargs K=V ...]``. ``--budget`` picks the budget (``smoke``,
    ``short``, ``paper``, ``paper-200k``), ``--steps`` overrides its step count for every cell,
    ``--seeds`` the suite's seeds, ``--only GLOB ...`` keeps the cells whose name matches (a
    subset of a suite, whose rows still merge into that suite's leaderboard). ``--resume DIR``
    continues a run: finished cells are kept, the others continue from their last checkpoint
    (failed ones start again).

Where it runs
    ``--backend local`` (default; ``--workers`` processes, default the number of cores) or
    ``--backend ray`` (``--address`` of an existing cluster, else a local Ray runtime);
    ``--threads`` torch threads per cell (default 1).

Exit status: 0 when every cell finished, 1 when a cell failed (the others still finish and are
reported), 2 on bad input (one line on stderr naming the bad value, no traceback).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path
from typing import NoReturn

from .harness.backends import BACKENDS


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(prog: str = "python -m snn_bench.run") -> argparse.ArgumentParser:
    """The command line (no heavy imports: ``--help`` is instant)."""
    parser = _Parser(
        prog=prog,
        description=(
            "Train and score spiking and DNN agents on the SnnBench environments. With no "
            "arguments: the default suite ('quick') at its default budget, a table in minutes."
        ),
    )
    what = parser.add_argument_group("what to run")
    what.add_argument("--suite", help="a shipped suite (see --list); default: quick")
    what.add_argument("--config", metavar="FILE", help="your own suite YAML (the suites' schema)")
    what.add_argument("--env", metavar="ID", help="one env id for an ad-hoc grid (with --agent)")
    what.add_argument(
        "--env-kwargs", nargs="+", default=[], metavar="K=V", help="env kwargs, values as YAML"
    )
    what.add_argument(
        "--agent", action="append", default=[], metavar="NAME", help="agent (repeatable)"
    )
    what.add_argument(
        "--agent-kwargs",
        nargs="+",
        default=[],
        metavar="K=V",
        help="hyperparameter overrides for every agent, values as YAML (e.g. learning_starts=1000)",
    )
    what.add_argument(
        "--budget",
        help="smoke, short, paper or paper-200k; --list says what each holds "
        "(default: the suite's)",
    )
    what.add_argument("--steps", type=int, help="training steps per cell (overrides the budget)")
    what.add_argument("--seeds", type=int, nargs="+", help="seeds (default: the suite's)")
    what.add_argument(
        "--only",
        nargs="+",
        metavar="GLOB",
        help="run only the cells whose name (<env>-<kwargs>-<label>-s<seed>, as in the run "
        "folder) matches one of these shell patterns, e.g. '*alpha0.6-*td3-s0'",
    )
    what.add_argument("--resume", metavar="DIR", help="continue the run in DIR")
    _where_options(parser)
    parser.add_argument(
        "--list",
        action="store_true",
        help="print environments, agents, suites, budgets and energy profiles",
    )
    return parser


def _where_options(parser: argparse.ArgumentParser) -> None:
    """The options of where cells run and where results go."""
    where = parser.add_argument_group("where it runs and writes")
    where.add_argument(
        "--workers", type=int, help="cells at once (default: number of cores over --threads)"
    )
    where.add_argument(
        "--threads",
        type=int,
        default=1,
        help="torch threads per cell (default 1: cells side by side, one per core; more for "
        "one long cell alone)",
    )
    where.add_argument("--backend", choices=BACKENDS, default="local")
    where.add_argument("--address", help="Ray cluster address (with --backend ray), e.g. auto")
    where.add_argument("--out", default="runs", help="folder for run folders (default: runs)")
    where.add_argument("--leaderboard", metavar="PATH", help="also merge the results into PATH")
    where.add_argument(
        "--publish",
        action="store_true",
        help="merge the results into leaderboards/<suite>.json, with the papers' published rows "
        "(which replace the file's)",
    )


def list_everything() -> str:
    """The text ``--list`` prints."""
    import gymnasium as gym

    import snn_bench

    from .agents import AGENTS
    from .harness import suites
    from .harness.released import RELEASED_AGENTS, reference_dir
    from .scoring.energy import load_profiles

    lines = ["Environments:"]
    for env_id in sorted(i for i in gym.registry if i.startswith(f"{snn_bench.NAMESPACE}/")):
        lines.append(f"  {env_id:<36} max_episode_steps={gym.spec(env_id).max_episode_steps}")
    lines += ["", "Agents (snn_bench.agents.AGENTS):"]
    for name in sorted(AGENTS):
        spec = AGENTS[name]
        kind = "spiking" if spec.spiking else "DNN"
        lines.append(f"  {name:<18} {spec.algorithm.__name__:<5} {kind:<8} {spec.description}")
    lines += ["", f"Published networks (scored, not trained; weights from {reference_dir()}):"]
    for name, agent in RELEASED_AGENTS.items():
        kind = "spiking" if agent.spiking else "DNN"
        lines.append(f"  {name:<20} {agent.algorithm:<5} {kind:<8} {agent.description}")
    lines += ["", "Suites (--suite; snn_bench/data/suites/):"]
    for name in suites.available_suites():
        suite = suites.load_suite(name)
        count = len(suites.expand(suite, suites.get_budget(suite.budget)))
        lines.append(f"  {name:<14} {count:>3} cells  {' '.join(suite.description.split())}")
    lines += ["", "Budgets (--budget; snn_bench/data/budgets.yaml):"]
    budgets = suites.load_budgets()
    width = max(map(len, budgets))
    for name, budget in budgets.items():
        lines.append(f"  {name:<{width}} {budget.description}")
    lines += ["", "Energy profiles (per op; snn_bench/data/energy_profiles.yaml):"]
    for name, profile in load_profiles().items():
        lines.append(f"  {name:<12} {profile.describe()}")
    return "\n".join(lines)


def _plan(args: argparse.Namespace) -> tuple[str, str, list]:
    """(suite name, budget name, cells) of the command line."""
    from .harness import suites

    if args.steps is not None and args.steps <= 0:
        raise suites.ConfigError(f"--steps must be a positive number of steps, got {args.steps}")
    negative = [s for s in args.seeds or () if s < 0]
    if negative:
        raise suites.ConfigError(f"--seeds must be non-negative integers, got {negative[0]}")
    chosen = [name for name in ("suite", "config", "env") if getattr(args, name)]
    if len(chosen) > 1:
        raise suites.ConfigError(f"choose one of --suite, --config, --env (got {chosen})")
    if args.agent and not args.env:
        raise suites.ConfigError("--agent needs --env (or use --suite / --config)")
    if args.env:
        if not args.agent:
            raise suites.ConfigError(f"--env {args.env}: name at least one --agent")
        overrides = suites.parse_kwargs(args.agent_kwargs, "--agent-kwargs")
        suite = suites.Suite(
            name="custom",
            description="ad-hoc grid from the command line",
            cells=[
                {
                    "env": args.env,
                    "env_kwargs": suites.parse_kwargs(args.env_kwargs, "--env-kwargs"),
                    "agents": [{"agent": a, "overrides": overrides} for a in args.agent],
                }
            ],
        )
    else:
        if args.env_kwargs or args.agent_kwargs:
            raise suites.ConfigError("--env-kwargs and --agent-kwargs go with --env")
        suite = suites.load_suite(args.config or args.suite or suites.DEFAULT_SUITE)
    budget = suites.get_budget(args.budget or suite.budget)
    cells = suites.expand(suite, budget, args.seeds)
    if args.only:
        cells = _only(cells, args.only)
    if args.steps is not None:
        cells = [_with_steps(c, args.steps) for c in cells]
    return suite.name, budget.name, cells


def _only(cells: list, patterns: list[str]) -> list:
    """The cells whose :meth:`~snn_bench.suites.Cell.name` matches one of ``patterns``
    (``fnmatch``, case-sensitive), in suite order.

    Raises:
        ConfigError: a pattern that matches no cell (with the cells' names).
    """
    from fnmatch import fnmatchcase

    from .harness import suites

    names = [c.name for c in cells]
    for pattern in patterns:
        if not any(fnmatchcase(name, pattern) for name in names):
            raise suites.ConfigError(
                f"--only {pattern!r} matches no cell; the cells: {', '.join(names)}"
            )
    return [c for c in cells if any(fnmatchcase(c.name, p) for p in patterns)]


def _with_steps(cell, steps: int):
    """``cell`` trained for ``steps``; the budget name says so (``short-200000steps``), so that
    the cell's leaderboard key differs from the budget's own step count."""
    from dataclasses import replace

    return replace(cell, steps=steps, budget=f"{cell.budget}-{steps}steps")


def _execute(args: argparse.Namespace) -> int:
    from .boards.publish import Publisher, outcomes
    from .harness import backends
    from .harness.display import Display

    _check_resources(args)
    suite_name, budget_name, cells, run_dir = _start(args)
    folders = [run_dir / c.folder_name(i) for i, c in enumerate(cells)]
    jobs = _pending(cells, folders)
    done_before = len(cells) - len(jobs)
    print(
        f"snn_bench.run: suite {suite_name}, budget {budget_name}, {len(cells)} cells "
        f"({done_before} already done) on {args.backend} -> {run_dir}",
        file=sys.stderr,
        flush=True,
    )
    display = Display(jobs, len(cells), done_before)
    target = _target(args, suite_name) if args.leaderboard or args.publish else None
    publisher = Publisher(target, args.publish, run_dir, suite_name, budget_name, cells, folders)
    completed = False
    try:
        backends.run_jobs(
            [(c.to_dict(), str(f)) for c, f in jobs],
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            on_poll=lambda: (display.poll(), publisher.poll()),
            threads=args.threads,
        )
        display.poll()
        completed = True
    finally:
        display.close()
        if not completed:
            publisher.poll()
            print(
                f"snn_bench.run: interrupted; {len(publisher.published)} of {len(cells)} cells "
                f"finished (their rows are written); continue with --resume {run_dir}",
                file=sys.stderr,
                flush=True,
            )
    publisher.poll()
    return _report(args, run_dir, suite_name, publisher.entries, outcomes(cells, folders))


def _check_resources(args: argparse.Namespace) -> None:
    from .harness.suites import ConfigError

    if args.workers is not None and args.workers <= 0:
        raise ConfigError(f"--workers must be positive, got {args.workers}")
    if args.threads <= 0:
        raise ConfigError(f"--threads must be positive, got {args.threads}")


def _start(args: argparse.Namespace) -> tuple[str, str, list, Path]:
    """(suite, budget, cells, run folder): the resumed run's, or a new one's (``run.json``
    written)."""
    from .harness import run_folder, suites
    from .harness.cells import Cell

    if args.resume:
        if any((args.suite, args.config, args.env, args.agent, args.steps, args.seeds, args.only)):
            raise suites.ConfigError(
                "--resume DIR continues that run as it was planned; drop the other options"
            )
        run_dir = Path(args.resume)
        run = run_folder.load_run(run_dir)
        args.leaderboard = args.leaderboard or run.get("leaderboard")
        args.publish = args.publish or run.get("publish", False)
        cells = [Cell.from_dict(c) for c in run["cells"]]
        return run["suite"], run["budget"], cells, run_dir
    suite_name, budget_name, cells = _plan(args)
    suites.check_cells(cells)
    run_dir = run_folder.new_run_dir(args.out)
    run_folder.write_run(
        run_dir,
        {
            "suite": suite_name,
            "budget": budget_name,
            "argv": sys.argv[1:],
            "leaderboard": args.leaderboard,
            "publish": args.publish,
            "cells": [c.to_dict() for c in cells],
        },
    )
    return suite_name, budget_name, cells, run_dir


def _pending(cells: list, folders: list[Path]) -> list[tuple]:
    """The (cell, folder) jobs still to run; a failed or skipped cell is tried again (the cause
    may be gone)."""
    from .harness.cell_folder import CellFolder

    jobs = []
    for cell, path in zip(cells, folders, strict=True):
        folder = CellFolder(path)
        state = folder.state()
        if state == "done":
            continue
        if state in ("failed", "skipped"):
            folder.forget_outcome()
        jobs.append((cell, path))
    return jobs


def _report(args, run_dir: Path, suite: str, entries: list, ended: tuple) -> int:
    """Print the results table and where things are; 1 when a cell failed, else 0."""
    from rich.console import Console

    from .boards import results
    from .harness.run_folder import LEADERBOARD_FILE

    finished, failed, skipped = ended
    labels = {c.key: c.label for c, _, _ in finished}
    first = {}
    for cell, metrics, _ in finished:
        first.setdefault(cell.key, metrics)
    console = Console(width=None if sys.stdout.isatty() else 200)
    console.print(results.table(entries, labels, first, failed, skipped))
    console.print(
        f"Run folder: {run_dir} (a folder per cell: model, metrics.json, monitor CSV, trace)"
    )
    console.print(f"Results: {run_dir / LEADERBOARD_FILE}")
    if args.leaderboard or args.publish:
        console.print(f"Merged into: {_target(args, suite)}")
    for cell, reason in skipped:
        print(f"snn_bench.run: skipped {cell.label}: {reason}", file=sys.stderr)
    if failed:
        total = len(finished) + len(failed) + len(skipped)
        print(
            f"snn_bench.run: {len(failed)} of {total} cells failed (see their error.json)",
            file=sys.stderr,
        )
        return 1
    return 0


def _target(args: argparse.Namespace, suite: str) -> Path:
    return Path(args.leaderboard) if args.leaderboard else Path("leaderboards") / f"{suite}.json"


def _exit_on_sigterm(signum: int, _frame) -> None:
    """SIGTERM as an exception, so that the backends stop their workers on the way out."""
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None, prog: str = "python -m snn_bench.run") -> int:
    args = build_parser(prog).parse_args(argv)
    if args.list:
        print(list_everything())
        return 0
    from .boards.board_file import LeaderboardError
    from .harness.run_folder import RunError
    from .harness.suites import ConfigError

    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _exit_on_sigterm) if in_main_thread else None
    try:
        return _execute(args)
    except (ConfigError, RunError, LeaderboardError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
