"""Test-wide settings and fixtures.

Headless MuJoCo rendering (EGL) unless the user chose a GL backend. Under pytest-xdist
(``-n auto``, the README's test command: one worker process per core) every worker runs torch
on one thread, so that the workers do not oversubscribe the cores.
"""

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])


def pytest_configure(config):
    if os.environ.get("PYTEST_XDIST_WORKER"):
        import torch

        torch.set_num_threads(1)


@pytest.fixture
def one_thread():
    """Run the test on one torch thread: small networks on a shared 2-core machine are faster
    and their timings steadier without torch's thread pool. Restores the thread count after."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
