"""``python -m snn_bench.run``: listing, fast help, and one clear line (exit 2) for bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest
from snn_bench.agents import AGENTS

import snn_bench
from snn_bench.harness import suites
from snn_bench.run import _plan, build_parser, main
from snn_bench.scoring.energy import load_profiles


def test_list_names_every_env_agent_suite_budget_and_profile():
    out = subprocess.run(
        [sys.executable, "-m", "snn_bench.run", "--list"], capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    env_ids = [i for i in gym.registry if i.startswith(f"{snn_bench.NAMESPACE}/")]
    names = [*env_ids, *AGENTS, *load_profiles(), *suites.available_suites()]
    for name in [*names, *suites.load_budgets()]:
        assert name in out.stdout, name


def test_help_is_fast_and_imports_no_torch():
    code = (
        "import sys\n"
        "from snn_bench.run import build_parser\n"
        "try:\n    build_parser().parse_args(['--help'])\n"
        "except SystemExit:\n    pass\n"
        "print('torch' in sys.modules, 'stable_baselines3' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "--suite" in out.stdout and "--resume" in out.stdout and "--publish" in out.stdout
    assert out.stdout.strip().splitlines()[-1] == "False False"


def _not_a_run(tmp_path: Path) -> list[str]:
    folder = tmp_path / "empty"
    folder.mkdir()
    return ["--resume", str(folder)]


def _malformed_config(tmp_path: Path) -> list[str]:
    path = tmp_path / "sweep.yaml"
    path.write_text("name: sweep\ncells: [{env: SnnBench/Hexapod-v0, agents: [ppo\n")
    return ["--config", str(path)]


def _invalid_config(tmp_path: Path) -> list[str]:
    path = tmp_path / "sweep.yaml"
    path.write_text("name: sweep\ndescription: d\ncells: [{env: SnnBench/Hexapod-v0, agents: 3}]\n")
    return ["--config", str(path)]


def _unwritable_out(tmp_path: Path) -> list[str]:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    return ["--env", "SnnBench/MaplessNav-Stage1-v0", "--agent", "ddpg-nav", "--out", str(blocker)]


NAV = ["--env", "SnnBench/MaplessNav-Stage1-v0"]
BAD_INPUTS = {
    "unknown env": (
        lambda _: ["--env", "SnnBench/Hexapd-v0", "--agent", "ppo"],
        "unknown env 'SnnBench/Hexapd-v0' (did you mean 'SnnBench/Hexapod-v0'",
    ),
    "unknown agent": (lambda _: [*NAV, "--agent", "popsan-sax"], "unknown agent 'popsan-sax'"),
    "bad env kwarg": (
        lambda _: ["--env", "SnnBench/Hexapod-v0", "--env-kwargs", "alpha=7", "--agent", "ppo"],
        "alpha",
    ),
    "unknown env kwarg": (
        lambda _: [*NAV, "--env-kwargs", "colour=red", "--agent", "sddpg"],
        "colour",
    ),
    "bad agent kwarg": (
        lambda _: [*NAV, "--agent", "sddpg", "--agent-kwargs", "learning_rat=1"],
        "learning_rat",
    ),
    "kwarg without =": (lambda _: [*NAV, "--agent", "sddpg", "--env-kwargs", "alpha"], "'alpha'"),
    "malformed YAML": (_malformed_config, "malformed YAML"),
    "schema violation": (_invalid_config, "cells/0/agents"),
    "zero steps": (lambda _: [*NAV, "--agent", "sddpg", "--steps", "0"], "--steps"),
    "negative steps": (lambda _: [*NAV, "--agent", "sddpg", "--steps", "-5"], "-5"),
    "zero threads": (lambda _: [*NAV, "--agent", "sddpg", "--threads", "0"], "--threads"),
    "unknown budget": (lambda _: ["--budget", "long"], "unknown budget 'long'"),
    "unknown suite": (lambda _: ["--suite", "quikc"], "did you mean 'quick'"),
    "unwritable output": (_unwritable_out, "cannot write the output folder"),
    "not a run folder": (_not_a_run, "not a run folder"),
    "env without agent": (lambda _: NAV, "--agent"),
    "bad backend": (lambda _: ["--backend", "slurm"], "slurm"),
    "--only matching no cell": (
        lambda _: ["--suite", "hexapod-alpha", "--only", "*alpha0.6-td4-s0"],
        "--only '*alpha0.6-td4-s0' matches no cell; the cells: Hexapod-v0-alpha0.0-popsan-sac-s0",
    ),
    "--only with --resume": (
        lambda tmp: [*_not_a_run(tmp), "--only", "*"],
        "--resume DIR continues that run as it was planned",
    ),
}


def _exit_code(argv: list[str]) -> int:
    """``main(argv)``'s status, also when argparse exits (e.g. a bad ``--backend`` choice)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_exits_2_with_one_line_naming_it(case, tmp_path, capsys):
    make_args, named = BAD_INPUTS[case]
    argv = make_args(tmp_path)
    if "--out" not in argv:
        argv = [*argv, "--out", str(tmp_path / "runs")]
    code = _exit_code(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert named in lines[0]
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


def test_only_keeps_the_matching_cells_of_the_suite_in_order():
    args = build_parser().parse_args(
        ["--suite", "hexapod-alpha", "--only", "*alpha1.0-*td3-s0", "*alpha0.6-*ddpg-s0"]
    )
    suite, budget, cells = _plan(args)
    assert (suite, budget) == ("hexapod-alpha", "short")
    assert [c.name for c in cells] == [
        "Hexapod-v0-alpha0.6-popsan-ddpg-s0",
        "Hexapod-v0-alpha0.6-ddpg-s0",
        "Hexapod-v0-alpha1.0-popsan-td3-s0",
        "Hexapod-v0-alpha1.0-td3-s0",
    ]
    whole = {c.key: c for c in _plan(build_parser().parse_args(["--suite", "hexapod-alpha"]))[2]}
    assert all(whole[c.key] == c for c in cells)


def test_bad_input_from_the_command_line_is_one_line_without_traceback():
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    out = subprocess.run(
        [sys.executable, "-m", "snn_bench.run", "--suite", "nope"],
        capture_output=True,
        text=True,
        env=env,
    )
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown suite 'nope'" in lines[0], out.stderr
    assert "Traceback" not in out.stderr


def test_run_folder_files_are_group_readable_under_umask_022(tmp_path):
    """Every file the harness writes (the one atomic writer, :mod:`snn_bench.storage`) gets the
    umask's mode, 0644 under umask 022, not mkstemp's 0600; a replaced file keeps its mode."""
    import os
    import stat

    from snn_bench.harness.cell_folder import CellFolder
    from snn_bench.storage import write_json

    previous = os.umask(0o022)
    try:
        folder = CellFolder(tmp_path / "cell").create()
        folder.write(folder.METRICS, {"a": 1})
        folder.write_error("boom", None)
        write_json(tmp_path / "run.json", {"cells": []})
    finally:
        os.umask(previous)
    for path in (folder.file(folder.METRICS), folder.file(folder.ERROR), tmp_path / "run.json"):
        assert stat.S_IMODE(path.stat().st_mode) == 0o644, path
    os.chmod(tmp_path / "run.json", 0o640)
    write_json(tmp_path / "run.json", {"cells": [1]})
    assert stat.S_IMODE((tmp_path / "run.json").stat().st_mode) == 0o640
    assert not list(tmp_path.glob(".*.tmp"))


def test_negative_seeds_and_a_file_that_is_no_suite_exit_2_with_one_line(tmp_path, capsys):
    assert main(["--seeds", "-1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seeds" in err and "-1" in err
    assert main(["--config", "/etc/passwd", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "/etc/passwd" in err and "not a suite file" in err
    assert not list(tmp_path.iterdir())


def test_console_script_offers_the_same_verbs(capsys):
    from snn_bench.cli import main as cli_main

    assert cli_main(["--help"]) == 0
    assert "leaderboard" in capsys.readouterr().out
    assert cli_main(["nope"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert cli_main(["leaderboard", "validate", "/nonexistent.json"]) == 2
