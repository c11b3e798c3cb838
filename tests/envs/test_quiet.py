"""Building the envs is quiet: no GLFW/X11 error on a headless machine (``snn_bench.envs``
chooses the GL backend first), no MuJoCo ``settotalmass`` deprecation warning from
Gymnasium's HalfCheetah model (compiled without it, to the same model), no PyBullet banner."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from snn_bench.envs import HEADLESS_GL_BACKEND, choose_gl_backend
from snn_bench.envs.arm_reach import _import_without_banner
from snn_bench.envs.locomotion import TASKS

_HEADLESS_CHILD = """
import os
import gymnasium as gym
import snn_bench
for spec in snn_bench.ENV_SPECS:
    env = gym.make(spec["id"])
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()
import dm_control.mujoco, mujoco
print("MUJOCO_GL=" + os.environ["MUJOCO_GL"])
"""
"""Build, reset and step every registered env, then import dm_control's and MuJoCo's
renderers, in a fresh interpreter; print the GL backend chosen."""


def headless_environment() -> dict[str, str]:
    """This process's environment as a user's on a headless machine: no display, no GL backend
    chosen, Python's default warning filters."""
    unset = {"DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM", "PYTHONWARNINGS"}
    return {key: value for key, value in os.environ.items() if key not in unset}


def run_python(code: str, cwd: Path | None = None, **environ: str) -> subprocess.CompletedProcess:
    """``python -c code`` in a fresh interpreter with :func:`headless_environment` plus
    ``environ``, its output captured as text."""
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**headless_environment(), **environ},
        cwd=cwd,
        timeout=120,
    )


@pytest.mark.parametrize(
    ("environ", "platform", "chosen"),
    [
        ({}, "linux", HEADLESS_GL_BACKEND),
        ({"DISPLAY": ""}, "linux", HEADLESS_GL_BACKEND),
        ({"DISPLAY": ":0"}, "linux", None),
        ({"WAYLAND_DISPLAY": "wayland-0"}, "linux", None),
        ({"MUJOCO_GL": "egl"}, "linux", "egl"),
        ({"MUJOCO_GL": ""}, "linux", ""),
        ({}, "darwin", None),
        ({}, "win32", None),
    ],
)
def test_gl_backend_is_chosen_only_on_a_headless_linux_machine_left_to_choose(
    environ, platform, chosen
):
    given = dict(environ)
    assert choose_gl_backend(environ, platform) == chosen
    expected = given if chosen is None or "MUJOCO_GL" in given else {**given, "MUJOCO_GL": chosen}
    assert environ == expected


def test_every_env_builds_quietly_on_a_headless_machine(tmp_path):
    """A fresh interpreter with no display and no MUJOCO_GL builds and steps every registered
    env and imports dm_control without one line on stdout or stderr besides its own, the GL
    backend disabled, and without MuJoCo writing a warning to MUJOCO_LOG.TXT."""
    result = run_python(_HEADLESS_CHILD, cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stderr == ""
    assert result.stdout.splitlines() == [f"MUJOCO_GL={HEADLESS_GL_BACKEND}"]
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_chosen_gl_backend_is_kept():
    """MUJOCO_GL set by the user (here ``egl``, as tests/conftest.py sets it) is left alone."""
    result = run_python(
        "import os, snn_bench.envs; print(os.environ['MUJOCO_GL'])", MUJOCO_GL="egl"
    )
    assert result.stdout.strip() == "egl", result.stderr


def test_envs_package_stays_light():
    """Choosing the backend imports no simulator: ``snn_bench.envs`` alone loads none."""
    code = (
        "import sys, snn_bench.envs; heavy = {'mujoco', 'pybullet', 'dm_control', 'glfw',"
        " 'OpenGL', 'gymnasium.envs.mujoco'}; print(sorted(heavy & set(sys.modules)))"
    )
    result = run_python(code)
    assert result.stdout.strip() == "[]", result.stderr


def _model_fields(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    return {
        name: getattr(model, name)
        for name in dir(model)
        if not name.startswith("_") and isinstance(getattr(model, name), np.ndarray)
    }


@pytest.mark.parametrize("task", TASKS)
def test_model_is_gymnasiums_array_for_array(task):
    """Ours and Gymnasium's ``<task>-v5`` compile to the same model: every array, the options,
    the visual settings and the statistics (the solver scales its tolerance by
    ``stat.meaninertia``)."""
    ours = gym.make(f"SnnBench/{task}-v0").unwrapped.model
    reference = gym.make(f"{task}-v5").unwrapped.model
    fields, reference_fields = _model_fields(ours), _model_fields(reference)
    assert fields.keys() == reference_fields.keys()
    for name, values in reference_fields.items():
        np.testing.assert_array_equal(fields[name], values, err_msg=name)
    assert ours.opt == reference.opt
    assert ours.vis == reference.vis
    assert ours.stat == reference.stat


@pytest.mark.parametrize("task", TASKS)
def test_env_is_an_instance_of_gymnasiums_class(task):
    """The loader is swapped for ``__init__`` only: the env is Gymnasium's class, unchanged."""
    ours = gym.make(f"SnnBench/{task}-v0").unwrapped
    assert type(ours) is type(gym.make(f"{task}-v5").unwrapped)
    assert "_initialize_simulation" not in vars(ours)


def test_half_cheetah_builds_without_the_settotalmass_warning(capfd):
    """Gymnasium's own HalfCheetah-v5 prints MuJoCo's deprecation warning on each build (the
    capture sees it: else this MuJoCo no longer warns, and there is nothing to test); ours
    prints nothing."""
    gym.make("HalfCheetah-v5").close()
    reference = "".join(capfd.readouterr())
    if "settotalmass" not in reference:
        pytest.skip("this MuJoCo compiles settotalmass without a warning")
    gym.make("SnnBench/HalfCheetah-v0").close()
    assert "".join(capfd.readouterr()) == ""


def test_import_without_banner_restores_stderr_after_a_failed_import(capfd):
    with pytest.raises(ModuleNotFoundError):
        _import_without_banner("snn_bench_no_such_module")
    os.write(2, b"still here\n")
    assert capfd.readouterr().err == "still here\n"


def test_import_without_banner_returns_an_imported_module_as_it_is():
    assert _import_without_banner("os") is os
