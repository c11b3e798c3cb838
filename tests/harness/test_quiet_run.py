"""``python -m snn_bench.run`` on a headless machine prints only its own lines: no GLFW/X11
error, no MuJoCo deprecation warning, no PyBullet banner, from any of its three simulators."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

SUITE = """\
name: quiet
description: one cell per simulator (Gymnasium MuJoCo, PyBullet, dm_control), a few steps each
seeds: [0]
cells:
  - env: SnnBench/HalfCheetah-v0
    agents: [td3]
    eval_episodes: 1
  - env: SnnBench/ArmReachDense-v0
    agents: [td3]
    eval_episodes: 1
  - env: SnnBench/Hexapod-v0
    agents: [sac]
    eval_episodes: 1
"""

OWN_STDERR = re.compile(r"snn_bench\.run: |\[\d+/\d+\] ")
"""The harness's own stderr lines: its header and its progress lines (not a terminal)."""

NOISE = re.compile(r"warn|error|glfw|x11|settotalmass|deprecat|pybullet|build time", re.I)
"""What none of stdout's lines (the results table, the folder it wrote) may contain."""


@pytest.mark.slow
def test_run_prints_only_its_own_lines_on_a_headless_machine(tmp_path):
    """No display, no MUJOCO_GL, Python's default warning filters, as a user runs it: every
    stderr line is the harness's own, no stdout line is noise, MuJoCo logged no warning."""
    unset = {"DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM", "PYTHONWARNINGS"}
    env = {key: value for key, value in os.environ.items() if key not in unset}
    config = tmp_path / "quiet.yaml"
    config.write_text(SUITE)
    result = subprocess.run(
        [sys.executable, "-m", "snn_bench.run", "--config", str(config), "--budget", "smoke"]
        + ["--steps", "50", "--out", str(tmp_path / "runs")],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    lines = result.stderr.splitlines()
    assert sum("finished" in line for line in lines) == 3, result.stderr
    assert [line for line in lines if not OWN_STDERR.match(line)] == []
    assert [line for line in result.stdout.splitlines() if NOISE.search(line)] == []
    assert "snn-bench results" in result.stdout
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
