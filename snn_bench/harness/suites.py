"""Suites, budgets and cells: what the harness runs, read from YAML and validated.

A *suite* (``snn_bench/data/suites/<name>.yaml``, or a user's ``--config FILE`` of the same
schema, ``snn_bench/data/suite.schema.json``) lists env x agent entries and the seeds; a *budget*
(``snn_bench/data/budgets.yaml``, schema ``budgets.schema.json``) says how many env steps each
cell trains for, by env-id glob pattern, how many episodes score it and how often it is
evaluated and checkpointed. :func:`expand` turns a suite and a budget into
:class:`~snn_bench.harness.cells.Cell`\\ s, one per (env, env kwargs, agent, overrides, seed).

Every file is checked against its JSON Schema; an error names the file, the path of the bad
field inside it and the bad value (:class:`ConfigError`). Env ids, agent names and agent
overrides are checked by :func:`check_cells` against the registries, with close matches.
"""

from __future__ import annotations

import difflib
import fnmatch
import itertools
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .cells import Cell

DATA = Path(__file__).resolve().parents[1] / "data"
SUITES_DIR = DATA / "suites"
BUDGETS_FILE = DATA / "budgets.yaml"
DEFAULT_SUITE = "quick"
DEFAULT_BUDGET = "short"


class ConfigError(ValueError):
    """A suite, budget or cell that cannot run; the message names the bad value."""


@dataclass(frozen=True)
class Budget:
    """How long a cell trains and how it is scored (one entry of ``budgets.yaml``)."""

    name: str
    description: str
    steps: Mapping[str, int]
    eval_episodes: int
    eval_interval: int
    eval_curve_episodes: int
    checkpoint_every: int
    max_episodes: Mapping[str, int] = field(default_factory=dict)

    def steps_for(self, env_id: str, overrides: Mapping[str, int] | None = None) -> int:
        """Steps for ``env_id``: the first matching pattern of ``overrides``, then of the
        budget's own ``steps``."""
        for table in (overrides or {}, self.steps):
            found = _first_match(table, env_id)
            if found is not None:
                return found
        raise ConfigError(f"budget {self.name!r} has no steps for env {env_id!r} (add a '*')")

    def max_episodes_for(self, env_id: str) -> int | None:
        """The training-episode cap for ``env_id``, None when the budget sets none."""
        return _first_match(self.max_episodes, env_id)


@dataclass(frozen=True)
class AgentEntry:
    """One agent of a suite entry: a registered name, optional overrides and a label."""

    agent: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""

    @property
    def name(self) -> str:
        """What tables and leaderboards call it: the label, else the agent name."""
        return self.label or self.agent


@dataclass(frozen=True)
class Suite:
    """A named grid: entries of env x agents, seeds and a default budget."""

    name: str
    description: str
    cells: Sequence[Mapping[str, Any]]
    seeds: Sequence[int] = (0,)
    budget: str = DEFAULT_BUDGET
    steps: Mapping[str, Mapping[str, int]] = field(default_factory=dict)
    source: str = ""


def available_suites() -> list[str]:
    """Names of the suites shipped in ``snn_bench/data/suites/``."""
    return sorted(p.stem for p in SUITES_DIR.glob("*.yaml"))


def load_suite(name_or_path: str | Path) -> Suite:
    """A shipped suite by name, or a user's suite file by path.

    Raises:
        ConfigError: unknown suite name (with close matches), unreadable or malformed file,
            or a schema violation (file, field path and value named).
    """
    path = Path(name_or_path)
    if not path.suffix and len(path.parts) == 1 and not path.is_file():
        path = SUITES_DIR / f"{name_or_path}.yaml"
        if not path.exists():
            raise ConfigError(
                f"unknown suite {str(name_or_path)!r}"
                f"{_close(str(name_or_path), available_suites())}; "
                f"shipped suites: {', '.join(available_suites())}"
            )
    data = _read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(
            f"{path}: not a suite file: expected a YAML mapping with name, description and "
            f"cells, got {type(data).__name__}"
        )
    data = _validated(data, "suite.schema.json", path)
    return Suite(
        name=data["name"],
        description=data["description"],
        cells=data["cells"],
        seeds=tuple(data.get("seeds", (0,))),
        budget=data.get("budget", DEFAULT_BUDGET),
        steps=data.get("steps", {}),
        source=str(path),
    )


def load_budgets() -> dict[str, Budget]:
    """Every budget of ``budgets.yaml`` by name."""
    return dict(_budgets())


@cache
def _budgets() -> tuple[tuple[str, Budget], ...]:
    data = _validated(_read_yaml(BUDGETS_FILE), "budgets.schema.json", BUDGETS_FILE)
    return tuple((name, Budget(name=name, **fields)) for name, fields in data.items())


def get_budget(name: str) -> Budget:
    """The budget called ``name``.

    Raises:
        ConfigError: unknown budget (with close matches).
    """
    budgets = load_budgets()
    if name not in budgets:
        raise ConfigError(
            f"unknown budget {name!r}{_close(name, budgets)}; budgets: {', '.join(budgets)}"
        )
    return budgets[name]


def agent_entries(items: Iterable[str | Mapping[str, Any]]) -> list[AgentEntry]:
    """Suite ``agents`` items (a name, or ``{agent, label, overrides}``) as entries."""
    entries = []
    for item in items:
        if isinstance(item, str):
            entries.append(AgentEntry(agent=item))
        else:
            entries.append(
                AgentEntry(
                    agent=item["agent"],
                    overrides=item.get("overrides", {}),
                    label=item.get("label", ""),
                )
            )
    return entries


def expand(suite: Suite, budget: Budget, seeds: Sequence[int] | None = None) -> list[Cell]:
    """Every cell of ``suite`` at ``budget``, entry by entry, grid point by grid point, agent by
    agent, seed by seed (``seeds`` replaces the suite's own).

    Raises:
        ConfigError: two cells with the same key and seed (a suite listing one twice).
    """
    cells: list[Cell] = []
    for entry in suite.cells:
        grid = entry.get("grid", {})
        names = sorted(grid)
        for values in itertools.product(*(grid[n] for n in names)):
            env_kwargs = {**entry.get("env_kwargs", {}), **dict(zip(names, values, strict=True))}
            for agent in agent_entries(entry["agents"]):
                for seed in seeds if seeds is not None else suite.seeds:
                    cells.append(
                        Cell(
                            suite=suite.name,
                            env_id=entry["env"],
                            env_kwargs=env_kwargs,
                            agent=agent.agent,
                            label=agent.name,
                            agent_overrides=dict(agent.overrides),
                            seed=int(seed),
                            budget=budget.name,
                            steps=budget.steps_for(entry["env"], suite.steps.get(budget.name)),
                            eval_episodes=entry.get("eval_episodes", budget.eval_episodes),
                            eval_interval=budget.eval_interval,
                            eval_curve_episodes=budget.eval_curve_episodes,
                            checkpoint_every=budget.checkpoint_every,
                            max_episodes=budget.max_episodes_for(entry["env"]),
                            eval_env_id=entry.get("eval_env"),
                            eval_env_kwargs=entry.get("eval_env_kwargs", {}),
                            eval_pairs=entry.get("eval_pairs", False),
                        )
                    )
    seen: set[tuple[str, int]] = set()
    for cell in cells:
        if (cell.key, cell.seed) in seen:
            raise ConfigError(f"suite {suite.name!r} lists cell {cell.key} seed {cell.seed} twice")
        seen.add((cell.key, cell.seed))
    return cells


def check_cells(cells: Sequence[Cell]) -> None:
    """Check every cell against the registries before anything trains: the env ids exist and
    take the env kwargs (each distinct env is built once and closed), the agents exist and take
    the overrides.

    Raises:
        ConfigError: the first bad env id, env kwarg, agent name or override, named.
    """
    import gymnasium as gym
    from snn_bench.agents import AGENTS

    import snn_bench  # noqa: F401  (registers the env ids)

    from .released import RELEASED_AGENTS

    known_envs = sorted(gym.registry)
    checked: set[str] = set()
    for cell in cells:
        for env_id, kwargs in (
            (cell.env_id, cell.env_kwargs),
            (cell.eval_env_id, cell.eval_env_kwargs),
        ):
            if env_id is None:
                continue
            marker = env_id + json.dumps(dict(kwargs), sort_keys=True)
            if marker in checked:
                continue
            checked.add(marker)
            if env_id not in gym.registry:
                raise ConfigError(f"unknown env {env_id!r}{_close(env_id, known_envs)}")
            try:
                gym.make(env_id, **kwargs).close()
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"env {env_id!r} refuses kwargs {dict(kwargs)}: {exc}") from None
        if cell.agent in RELEASED_AGENTS:
            if cell.agent_overrides:
                raise ConfigError(
                    f"{cell.agent} is a published network (scored, not trained): it takes no "
                    f"overrides, got {dict(cell.agent_overrides)}"
                )
            continue
        if cell.agent not in AGENTS:
            known = sorted(AGENTS) + sorted(RELEASED_AGENTS)
            raise ConfigError(f"unknown agent {cell.agent!r}{_close(cell.agent, known)}")
        try:
            AGENTS[cell.agent].resolved_hyperparameters(cell.env_id, cell.agent_overrides)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None


def parse_kwargs(items: Sequence[str], what: str) -> dict[str, Any]:
    """``["alpha=0.8", "policy_kwargs={timesteps: 8}"]`` -> a dict; each value is read as YAML.

    Raises:
        ConfigError: an item without ``=`` or with a value that is not valid YAML.
    """
    out: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ConfigError(f"{what}: expected NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ConfigError(
                f"{what}: value of {name!r} is not valid YAML: {text!r} ({exc})"
            ) from None
    return out


def _first_match(table: Mapping[str, int], env_id: str) -> int | None:
    for pattern, value in table.items():
        if fnmatch.fnmatchcase(env_id, pattern):
            return int(value)
    return None


def _close(name: str, choices: Iterable[str]) -> str:
    matches = difflib.get_close_matches(name, list(choices), n=3, cutoff=0.5)
    return f" (did you mean {', '.join(repr(m) for m in matches)}?)" if matches else ""


def _read_yaml(path: Path) -> Any:
    try:
        return yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a suite file (not UTF-8 text)") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: malformed YAML: {' '.join(str(exc).split())}") from None


@cache
def _schema(name: str) -> dict:
    return json.loads((DATA / name).read_text())


def _validated(data: Any, schema_name: str, path: Path) -> Any:
    validator = jsonschema.Draft202012Validator(_schema(schema_name))
    errors = sorted(
        validator.iter_errors(data), key=lambda e: (len(e.path), list(map(str, e.path)))
    )
    if errors:
        error = jsonschema.exceptions.best_match(errors)
        where = "/".join(str(p) for p in error.absolute_path) or "(top level)"
        raise ConfigError(f"{path}: {where}: {error.message}")
    return data
