"""The README's commands are the ones CI runs."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INSTALL = 'pip install torch==2.13.0 -e ".[dev,ray]"'
SETUP = f"python3.11 -m venv .venv && . .venv/bin/activate && {INSTALL}"
TEST = "pytest --benchmark-disable -n auto --dist worksteal"


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert f"{SETUP} && {TEST}" in readme
    assert SETUP in ci and TEST in ci


def test_readme_states_the_main_command():
    readme = (ROOT / "README.md").read_text()
    main = "pip install torch==2.13.0 -e . && python -m snn_bench.run\n"
    assert main in readme
