"""The harness end to end, in real subprocesses: the default suite, a SIGKILL and its resume,
a failing cell, the Ray backend, merging into a leaderboard."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from snn_bench.agents import cpu_gemm

from snn_bench.boards import board_file as leaderboard
from snn_bench.harness import suites
from snn_bench.storage import read_json

ENV = {**os.environ, "PYTHONWARNINGS": "ignore", "MUJOCO_GL": "egl"}
CELL_FILES = {"cell.json", "config.json", "metrics.json", "learning_curve.json", "model.zip"}


def _run(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snn_bench.run", *args],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=timeout,
    )


def _start(*args: str, **popen: object) -> subprocess.Popen:
    """``python -m snn_bench.run ARGS`` started in the background, its output discarded."""
    return subprocess.Popen(
        [sys.executable, "-m", "snn_bench.run", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=ENV,
        **popen,
    )


def _only_run(out: Path) -> Path:
    (run,) = [p for p in out.iterdir() if p.is_dir()]
    return run


@pytest.mark.slow
def test_default_suite_at_smoke_budget_end_to_end(tmp_path):
    """No suite named: the default (quick) runs every cell, writes each cell's files and a
    schema-valid leaderboard.json, prints the table and says where the files are."""
    out = tmp_path / "runs"
    result = _run("--budget", "smoke", "--workers", "2", "--out", str(out))
    assert result.returncode == 0, result.stderr[-3000:]
    run = _only_run(out)
    quick = suites.expand(suites.load_suite("quick"), suites.get_budget("smoke"))
    for index, cell in enumerate(quick):
        folder = run / cell.folder_name(index)
        assert {p.name for p in folder.iterdir()} >= CELL_FILES, folder
        if cell.agent in ("sddpg", "popsan-td3", "popsan-ppo"):
            assert (folder / "actor.nir").exists()
    board = leaderboard.load(run / "leaderboard.json")
    assert len(board["entries"]) == len(quick)
    assert {e["spiking"] for e in board["entries"]} == {True, False}
    for word in ("snn-bench results", "reward", "CoT", "synops/inf", "loihi", "jetson_arm"):
        assert word in result.stdout, word
    for cell in quick:
        assert cell.label in result.stdout
    assert str(run) in result.stdout
    # not a terminal: the progress display is plain log lines, one per cell at least
    progress = [line for line in result.stderr.splitlines() if line.startswith("[")]
    for index, cell in enumerate(quick):
        name = f"[{index + 1}/{len(quick)}] {cell.folder_name(index)}: finished"
        assert any(line.startswith(name) for line in progress), name
    assert not Path("leaderboards/quick.json").exists() or "quick.json" not in result.stdout


def _wait_for(predicate, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.slow
def test_sigkill_loses_at_most_one_checkpoint_interval_and_resume_finishes(tmp_path):
    """Two cells; SIGKILL the whole run while the second trains; the finished first cell is
    kept untouched, the second resumes from its checkpoint, each is reported once."""
    out = tmp_path / "runs"
    config = tmp_path / "two.yaml"
    config.write_text(
        "name: two\ndescription: kill test\nbudget: smoke\n"
        "steps: {smoke: {'*': 1500}}\n"
        "cells:\n"
        "  - env: SnnBench/MaplessNav-Stage1-v0\n"
        "    agents:\n"
        "      - {agent: ddpg-nav, label: first, overrides: {learning_starts: 50}}\n"
        "      - {agent: ddpg-nav, label: second, overrides: {learning_starts: 60}}\n"
    )
    process = _start(
        "--config", str(config), "--workers", "1", "--out", str(out), start_new_session=True
    )
    try:
        # the run folder appears before its run.json is written (atomically) into it
        _wait_for(lambda: out.exists() and any(out.glob("*/run.json")), 60, "the run's run.json")
        run = _only_run(out)
        cells = [suites.Cell.from_dict(c) for c in read_json(run / "run.json")["cells"]]
        first, second = (run / c.folder_name(i) for i, c in enumerate(cells))
        state = second / "checkpoint" / "state.json"
        _wait_for(lambda: state.exists() and read_json(state)["steps"] >= 450, 300, "checkpoints")
        progress = read_json(second / "progress.json")["steps"]
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(30)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    checkpoint_steps = read_json(state)["steps"]
    every = cells[1].checkpoint_every
    # what the kill loses: the steps since the last checkpoint (progress.json lags by <= 2 s)
    assert progress - checkpoint_steps <= every + 200
    assert (first / "metrics.json").exists() and not (second / "metrics.json").exists()
    first_written = (first / "metrics.json").stat().st_mtime_ns
    resumed = _run("--resume", str(run))
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert "1 already done" in resumed.stderr
    assert (first / "metrics.json").stat().st_mtime_ns == first_written
    metrics = read_json(second / "metrics.json")
    assert metrics["steps"] == 1500
    board = leaderboard.load(run / "leaderboard.json")
    assert sorted(e["agent_overrides"]["learning_starts"] for e in board["entries"]) == [50, 60]
    again = _run("--resume", str(run))
    assert again.returncode == 0 and "2 already done" in again.stderr
    assert read_json(second / "metrics.json") == metrics


@pytest.mark.slow
def test_failing_cell_is_recorded_and_the_others_finish(tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_text(
        "name: bad\ndescription: one cell crashes\nbudget: smoke\n"
        "steps: {smoke: {'*': 100}}\n"
        "cells:\n"
        "  - env: SnnBench/MaplessNav-Stage1-v0\n"
        "    agents:\n"
        "      - agent: ddpg-nav\n"
        "        label: broken\n"
        "        overrides: {policy_kwargs: {net_arch: {pi: [-4], qf: [8]}}}\n"
        "      - {agent: ddpg-nav, label: fine}\n"
    )
    out = tmp_path / "runs"
    result = _run("--config", str(config), "--workers", "2", "--out", str(out))
    assert result.returncode == 1
    assert "1 of 2 cells failed" in result.stderr
    assert "FAILED" in result.stdout and "fine" in result.stdout
    run = _only_run(out)
    errors = list(run.glob("*/error.json"))
    assert len(errors) == 1 and "broken" in errors[0].parent.name
    assert read_json(errors[0])["traceback"]
    assert len(leaderboard.load(run / "leaderboard.json")["entries"]) == 1


@pytest.mark.slow
def test_ray_backend_writes_the_same_run_folder(tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "runs"
    result = _run(
        "--env",
        "SnnBench/MaplessNav-Stage1-v0",
        "--agent",
        "sddpg",
        "--agent",
        "ddpg-nav",
        "--budget",
        "smoke",
        "--backend",
        "ray",
        "--workers",
        "2",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stderr[-3000:]
    run = _only_run(out)
    folders = sorted(p for p in run.iterdir() if p.is_dir())
    assert len(folders) == 2
    for folder in folders:
        assert {p.name for p in folder.iterdir()} >= CELL_FILES
    assert len(leaderboard.load(run / "leaderboard.json")["entries"]) == 2


@pytest.mark.slow
def test_leaderboard_merge_and_publish_copy_traces_and_threads_reach_the_cell(tmp_path):
    out = tmp_path / "runs"
    target = tmp_path / "boards" / "custom.json"
    args = (
        "--env",
        "SnnBench/MaplessNav-Stage1-v0",
        "--agent",
        "ddpg-nav",
        "--steps",
        "100",
        "--budget",
        "smoke",
        "--out",
        str(out),
        "--leaderboard",
        str(target),
        "--threads",
        "2",
    )
    assert _run(*args).returncode == 0
    assert _run(*args).returncode == 0
    board = leaderboard.load(target)
    assert len(board["entries"]) == 1  # merged by key: the second run replaced the first
    assert board["entries"][0]["hardware"]["torch_threads"] == 2
    products = "onednn" if cpu_gemm.onednn_chosen() else "default"
    assert board["entries"][0]["hardware"]["fp32_products"] == products
    trace = board["entries"][0]["trace"]
    assert trace and (target.parent / trace).exists()
    assert json.loads((target.parent / trace).read_text())["steps"] > 0


def _children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


@pytest.mark.slow
def test_sigterm_stops_the_workers_and_keeps_the_checkpoint(tmp_path):
    """SIGTERM to the run (as a scheduler or a user's kill sends): the worker processes end
    with it instead of training on as orphans, and the cell resumes from its checkpoint."""
    out = tmp_path / "runs"
    process = _start(
        "--env",
        "SnnBench/MaplessNav-Stage1-v0",
        "--agent",
        "ddpg-nav",
        "--budget",
        "smoke",
        "--steps",
        "20000",
        "--workers",
        "1",
        "--out",
        str(out),
    )
    try:
        _wait_for(
            lambda: out.exists() and any(out.glob("*/*/checkpoint/state.json")), 300, "a checkpoint"
        )
        workers = [
            p
            for p in _children(process.pid)
            if "spawn_main" in Path(f"/proc/{p}/cmdline").read_text()
        ]
        assert workers
        process.terminate()
        process.wait(60)
        _wait_for(
            lambda: not any(Path(f"/proc/{p}").exists() for p in workers), 30, "the workers to end"
        )
    finally:
        if process.poll() is None:
            process.kill()
    (state,) = out.glob("*/*/checkpoint/state.json")
    assert read_json(state)["steps"] > 0
    assert not list(out.glob("*/*/metrics.json"))


@pytest.mark.slow
def test_rows_are_written_as_cells_finish_and_kept_when_the_run_is_cut_off(tmp_path):
    """A short cell, then a long one (one worker): the target leaderboard has the short cell's
    row while the long one still trains, and keeps it when the run is stopped (SIGTERM), which
    says how to continue."""
    config = tmp_path / "two.yaml"
    config.write_text(
        "name: two\ndescription: a short cell and a long one\nbudget: smoke\n"
        'steps: {smoke: {"SnnBench/MaplessNav-Stage1-v0": 100, "*": 20000}}\n'
        "cells:\n"
        "  - {env: SnnBench/MaplessNav-Stage1-v0, agents: [ddpg-nav]}\n"
        "  - {env: SnnBench/MaplessNav-Stage2-v0, agents: [ddpg-nav]}\n"
    )
    out, target, log = tmp_path / "runs", tmp_path / "board.json", tmp_path / "stderr.txt"
    argv = ["--config", str(config), "--workers", "1", "--out", str(out)]
    with log.open("w") as stderr:
        process = subprocess.Popen(
            [sys.executable, "-m", "snn_bench.run", *argv, "--leaderboard", str(target)],
            stdout=subprocess.DEVNULL,
            stderr=stderr,
            env=ENV,
        )
        try:
            _wait_for(target.exists, 300, "the first cell's row")
            assert process.poll() is None, "the run ended before its long cell"
            process.terminate()
            assert process.wait(60) != 0
        finally:
            if process.poll() is None:
                process.kill()
    (row,) = leaderboard.load(target)["entries"]
    assert row["env_id"] == "SnnBench/MaplessNav-Stage1-v0" and row["steps"] == 100
    run = _only_run(out)
    assert (
        f"interrupted; 1 of 2 cells finished (their rows are written); continue with --resume {run}"
        in log.read_text()
    )
    assert [e["env_id"] for e in leaderboard.load(run / "leaderboard.json")["entries"]] == [
        "SnnBench/MaplessNav-Stage1-v0"
    ]
