"""Repository layout, the one-way import rules and no import cycles.

envs/ and agents/ never import the harness (``snn_bench`` modules other than
``snn_bench.envs``/``snn_bench.agents``), and envs/ never imports agents/. Inside the harness
the layers import only downward: ``snn_bench.scoring`` imports nothing of ``harness`` or
``boards``; ``families`` nothing of ``harness``; ``harness`` nothing of ``boards``. No module of
``snn_bench/``, ``envs/`` or ``agents/`` is part of an import cycle, counting every import
statement, those inside functions too.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {"snn_bench": "snn_bench", "envs": "snn_bench.envs", "agents": "snn_bench.agents"}
"""Source folder -> the package it installs as (``pyproject.toml``'s ``package-dir``)."""
ALLOWED_TOP_LEVEL = {
    "pyproject.toml",
    "README.md",
    "snn_bench",
    "envs",
    "agents",
    "tests",
    "leaderboards",
}


def _imported_modules(path: Path, package: str) -> list[str]:
    """Absolute names of every module ``path`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    # the module's own dotted name: a package's __init__ is the package itself, and a
    # relative import of level n drops n - 1 parts from the package containing the module
    parts = [*package.split("."), "__init__" if path.name == "__init__.py" else path.stem]
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = parts[: len(parts) - node.level]
                module = ".".join([*base, node.module] if node.module else base)
            else:
                module = node.module
            names.append(module)
            names.extend(f"{module}.{alias.name}" for alias in node.names)
    return names


def _module_name(path: Path, root: Path, package: str) -> str:
    parts = [*package.split("."), *path.relative_to(root).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _module_level_imports(path: Path, name: str, is_package: bool) -> list[tuple[str, str]]:
    """``(module, imported name)`` of each import statement of module ``name``: at module
    level (inside ``if``/``try`` blocks too) and inside functions and classes (an import a
    function runs closes a cycle as surely as one at the top); relative imports resolved."""
    own = name.split(".") if is_package else name.split(".")[:-1]  # the containing package
    found: list[tuple[str, str]] = []

    def visit(statements: list[ast.stmt]) -> None:
        for node in statements:
            if isinstance(node, ast.Import):
                found.extend((alias.name, "") for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = own[: len(own) - node.level + 1] if node.level else []
                module = ".".join([*base, *([node.module] if node.module else [])])
                found.extend((module, alias.name) for alias in node.names)
            else:
                for field in ("body", "orelse", "finalbody", "handlers"):
                    visit(getattr(node, field, []))

    visit(ast.parse(path.read_text(), filename=str(path)).body)
    return found


def import_graph(folders: dict[Path, str]) -> dict[str, set[str]]:
    """Module -> the modules of ``folders`` (source folder -> package) it imports (anywhere in
    it). ``from M import x`` imports the module ``M.x`` if there is one, else ``M``; a
    module's own ancestor packages (already being imported) are left out."""
    files = {
        _module_name(path, root, package): path
        for root, package in folders.items()
        for path in sorted(root.rglob("*.py"))
    }
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        edges = set()
        for module, attribute in _module_level_imports(path, name, path.name == "__init__.py"):
            target = f"{module}.{attribute}" if f"{module}.{attribute}" in files else module
            ancestor = name == target or name.startswith(f"{target}.")
            if target in files and not ancestor:
                edges.add(target)
        graph[name] = edges
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of ``graph`` with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def connect(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for succ in sorted(graph[node]):
            if succ not in index:
                connect(succ)
                low[node] = min(low[node], low[succ])
            elif succ in stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while not component or component[-1] != node:
                component.append(stack.pop())
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            connect(node)
    return cycles


def test_no_import_cycles():
    graph = import_graph({ROOT / folder: package for folder, package in PACKAGES.items()})
    assert "snn_bench.agents.nir_export" in graph and "snn_bench.envs" in graph
    assert "snn_bench.agents.popsan" in graph["snn_bench.agents.nir_export"]
    assert import_cycles(graph) == []


def test_the_cycle_check_catches_a_cycle(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import A\n")
    (pkg / "a.py").write_text("from .sub.b import B\nA = 1\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text(
        "try:\n    from .. import c\nexcept ImportError:\n    pass\n"
        "def f():\n    from ..a import A\n"
    )
    (pkg / "c.py").write_text("from pkg import a\n")
    graph = import_graph({pkg: "pkg"})
    assert graph["pkg.sub.b"] == {"pkg.c", "pkg.a"}  # the function-level import counts
    assert import_cycles(graph) == [["pkg.a", "pkg.c", "pkg.sub.b"]]
    (pkg / "c.py").write_text("import os\n")
    assert import_cycles(import_graph({pkg: "pkg"})) == [["pkg.a", "pkg.sub.b"]]
    (pkg / "sub" / "b.py").write_text("def f():\n    import os\n")
    assert import_cycles(import_graph({pkg: "pkg"})) == []


def _violations(folder: str, forbidden) -> list[str]:
    package = f"snn_bench.{folder}"
    found = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        relative = path.parent.relative_to(ROOT / folder).parts
        for name in _imported_modules(path, ".".join([package, *relative])):
            if forbidden(name):
                found.append(f"{path.relative_to(ROOT)} imports {name}")
    return found


def _is_harness(name: str) -> bool:
    if name != "snn_bench" and not name.startswith("snn_bench."):
        return False
    return not name.startswith(("snn_bench.envs", "snn_bench.agents"))


@pytest.mark.parametrize("folder", ["envs", "agents"])
def test_envs_and_agents_never_import_the_harness(folder):
    assert not _violations(folder, _is_harness)


def test_envs_never_import_agents():
    assert not _violations("envs", lambda n: n.startswith("snn_bench.agents"))


def test_the_import_rule_catches_a_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from .. import run\nimport snn_bench.metrics\nfrom ..agents import x\n")
    names = _imported_modules(bad, "snn_bench.envs")
    assert "snn_bench.run" in names and "snn_bench.metrics" in names
    assert "snn_bench.agents.x" in names
    init = tmp_path / "__init__.py"
    init.write_text("from .checkpoints import load\nfrom .. import run\n")
    names = _imported_modules(init, "snn_bench.agents")
    assert "snn_bench.agents.checkpoints" in names and "snn_bench.run" in names


def test_top_level_layout():
    tracked = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    top = {name.split("/")[0] for name in tracked if not name.startswith(".")}
    assert top <= ALLOWED_TOP_LEVEL, sorted(top - ALLOWED_TOP_LEVEL)


def test_import_snn_bench_is_light():
    code = (
        "import sys, snn_bench; heavy = {'torch', 'mujoco', 'pybullet', 'stable_baselines3',"
        " 'dm_control', 'ray'}; print(sorted(heavy & set(sys.modules)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_make_without_prior_import():
    code = (
        "import gymnasium as gym; env = gym.make('snn_bench:SnnBench/HalfCheetah-v0');"
        " print(env.spec.id)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().endswith("SnnBench/HalfCheetah-v0")


LAYERS = {
    "scoring": ("snn_bench.harness", "snn_bench.boards", "snn_bench.families"),
    "families": ("snn_bench.harness",),
    "harness": ("snn_bench.boards",),
}
"""Sub-package of ``snn_bench`` -> the packages it must never import (the layers above it)."""


@pytest.mark.parametrize("layer", sorted(LAYERS))
def test_harness_layers_import_only_downward(layer):
    graph = import_graph({ROOT / folder: package for folder, package in PACKAGES.items()})
    own = f"snn_bench.{layer}"
    bad = [
        f"{module} imports {target}"
        for module, targets in graph.items()
        if module == own or module.startswith(f"{own}.")
        for target in targets
        if target.startswith(LAYERS[layer])
    ]
    assert not bad, bad


def test_the_old_render_leaderboard_circle_would_fail():
    """render imported leaderboard at module level, leaderboard imported render in a function."""
    graph = {"a.render": {"a.leaderboard"}, "a.leaderboard": {"a.render"}}
    assert import_cycles(graph) == [["a.leaderboard", "a.render"]]
