"""Where a cell ran: package versions, the git commit of the source tree, the machine."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

PACKAGES = (
    "snn-bench",
    "gymnasium",
    "mujoco",
    "dm-control",
    "pybullet",
    "torch",
    "stable-baselines3",
    "numpy",
    "numba",
    "nir",
)
"""Packages whose versions every cell records."""


def versions() -> dict[str, str | None]:
    """Installed versions of :data:`PACKAGES` and Python (None: not installed)."""
    found: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def git_commit(folder: Path | None = None) -> str | None:
    """The git commit of the source tree (``HEAD``, ``+dirty`` when it has local changes), None
    when it is not a git checkout."""
    where = folder or Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=where,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def machine() -> dict[str, Any]:
    """CPU model, core count, OS, GPU name (None without CUDA), this process's torch threads
    (None without torch) and the library of its larger float32 CPU products
    (``fp32_products``: ``"onednn"`` or ``"default"``, PyTorch's own: MKL on x86; see
    :mod:`snn_bench.agents.cpu_gemm`)."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    gpu = threads = products = None
    try:
        import torch

        from ..agents import cpu_gemm

        threads = torch.get_num_threads()
        products = "onednn" if cpu_gemm.onednn_chosen() else "default"
        if torch.cuda.is_available():
            gpu = torch.cuda.get_device_name(0)
    except ImportError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "os": platform.platform(),
        "hostname": platform.node(),
        "gpu": gpu,
        "torch_threads": threads,
        "fp32_products": products,
    }


def provenance() -> dict[str, Any]:
    """What every cell records about where it ran: versions, git commit, machine."""
    return {"versions": versions(), "git_commit": git_commit(), "hardware": machine()}
