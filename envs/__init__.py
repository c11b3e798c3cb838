"""SnnBench environments (installed as ``snn_bench.envs``).

Each module is one domain; its module docstring is the env's spec. Env ids are registered by
``import snn_bench`` with string entry points into these modules, so importing this package
alone never loads a simulator.

Importing this package first chooses MuJoCo's GL backend where the user has not: on a Linux
machine without a display (neither ``DISPLAY`` nor ``WAYLAND_DISPLAY`` set) and with
``MUJOCO_GL`` unset, it sets ``MUJOCO_GL=disable`` (:func:`choose_gl_backend`). Every env module
is imported through this package, so this happens before any of them imports dm_control or
MuJoCo's renderer, which read ``MUJOCO_GL`` once, at their own import. Left to choose,
dm_control tries GLFW first, and GLFW without a display prints an X11 ``GLFWError``; an
explicit ``egl`` or ``osmesa`` makes dm_control's import itself fail where that library or a
GPU device is missing, whereas ``disable`` cannot fail. Training and scoring never render, so
this costs them nothing; MuJoCo rendering on such a machine needs ``MUJOCO_GL=egl`` (or
``osmesa``) set before the import, as the tests do. PyBullet's renderer (the arm reach) does not
use ``MUJOCO_GL`` and works either way.
"""

from __future__ import annotations

import os
import sys
from collections.abc import MutableMapping

HEADLESS_GL_BACKEND = "disable"
"""The ``MUJOCO_GL`` value :func:`choose_gl_backend` sets on a machine without a display."""


def choose_gl_backend(environ: MutableMapping[str, str], platform: str) -> str | None:
    """Set ``environ["MUJOCO_GL"]`` to :data:`HEADLESS_GL_BACKEND` when ``platform`` (a
    ``sys.platform`` value) is Linux, ``MUJOCO_GL`` is absent and neither ``DISPLAY`` nor
    ``WAYLAND_DISPLAY`` holds a value; leave ``environ`` as it is otherwise (a user's choice,
    even an empty one, stands). Returns ``environ``'s ``MUJOCO_GL`` afterwards (None if absent)."""
    headless = not (environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))
    if platform.startswith("linux") and "MUJOCO_GL" not in environ and headless:
        environ["MUJOCO_GL"] = HEADLESS_GL_BACKEND
    return environ.get("MUJOCO_GL")


choose_gl_backend(os.environ, sys.platform)
