"""Leaderboard files: one JSON file per suite (``leaderboards/<suite>.json``), its schema, cell
keys, safe concurrent merges, and the papers' published rows.

File format
    ``snn_bench/data/leaderboard.schema.json`` (JSON Schema draft 2020-12): ``schema_version``
    (1), ``suite``, ``generated_at`` (ISO time of the last write), ``budget`` (of the last
    merge) and ``entries``, one per cell and source. Every entry carries its ``key``
    (:func:`cell_key` of its env id and kwargs, agent and overrides, budget), its metrics as
    seed aggregates (:func:`snn_bench.metrics.aggregate_seeds`), energy per inference by device
    profile, op counts, hardware, versions, and ``source``: ``"measured"`` (a run of
    ``python -m snn_bench.run``) or ``"published"`` (a paper's number, with ``citation``,
    ``paper_table`` and ``simulator``). :func:`validate` checks a document against the schema
    and the rules the schema cannot state: each ``key`` matches its fields, a learning curve's
    lists have one length, and no two entries share a ``(key, source)``.

Writes
    :func:`merge` is the only writer: under a ``filelock`` lock beside the file it loads the
    current file (refusing a corrupt or invalid one, which it leaves untouched), drops its
    published rows when asked to (``--publish`` brings the current ones), replaces the entries
    with the same ``(key, source)``, appends the others, validates the result and
    replaces the file atomically (temporary file in the same folder, then ``os.replace``), so
    two runs merging at once both land and a reader never sees half a file.

Published rows
    :func:`published_entries` builds schema-valid rows from ``snn_bench/data/published.yaml``,
    the seed papers' published numbers, each with its citation and table.

Command line
    ``python -m snn_bench.leaderboard render [FILES...] [--out DIR]`` writes ``leaderboard.md``
    and a self-contained ``index.html`` (:mod:`snn_bench.render`); ``validate FILES...`` checks
    files. Bad input exits with status 2 and one line naming it.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import numbers
import os
import stat
import sys
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import filelock
import jsonschema
import yaml

SCHEMA_VERSION = 1
SOURCES = ("measured", "published")
METRIC_NAMES = (
    "reward",
    "success_rate",
    "distance_to_goal",
    "cot",
    "reward_without_survival",
    "walked_rate",
    "quantized_reward",
)
"""The metrics every entry states (each a seed aggregate or null)."""
LOCK_TIMEOUT_S = 300.0
"""How long :func:`merge` waits for another writer's lock before giving up."""
DEFAULT_DIR = Path("leaderboards")
"""Where ``render`` looks for ``*.json`` when given no files (relative to the working folder)."""

_DATA = resources.files("snn_bench") / "data"
_VALUE_CHARS = 80


class LeaderboardError(ValueError):
    """A leaderboard file or entry is unreadable, corrupt or invalid; the message names the
    file, the JSON path of the bad field and its value."""


def cell_key(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    agent: str,
    agent_overrides: Mapping[str, Any],
    budget: str,
) -> str:
    """The key of one cell: ``"<env_id>[ <kwargs>] | <agent>[ <overrides>] | <budget>"``.

    Kwargs and overrides are written as compact JSON with sorted keys, left out when empty;
    a float with an integral value is written as an integer (``alpha=1.0`` and ``alpha=1`` are
    one cell). Example: ``'SnnBench/Hexapod-v0 {"alpha":0.8} | popsan-sac | short'``.

    Raises:
        ValueError: a name is empty or contains ``|`` or whitespace; kwargs are not a mapping
            with string keys of JSON values (str, finite number, bool, None, list, mapping).
    """
    parts = []
    for label, name, kwargs_label, kwargs in (
        ("env_id", env_id, "env_kwargs", env_kwargs),
        ("agent", agent, "agent_overrides", agent_overrides),
        ("budget", budget, "", None),
    ):
        if not isinstance(name, str) or not name or "|" in name or name != "".join(name.split()):
            raise ValueError(
                f"cell_key: {label} must be a non-empty name without '|' or spaces, got {name!r}"
            )
        if kwargs is None:
            parts.append(name)
            continue
        if not isinstance(kwargs, Mapping):
            raise ValueError(f"cell_key: {kwargs_label} must be a mapping, got {kwargs!r}")
        canonical = _canonical(kwargs, kwargs_label)
        text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
        parts.append(f"{name} {text}" if canonical else name)
    return " | ".join(parts)


def _canonical(value: Any, where: str) -> Any:
    if isinstance(value, Mapping):
        if not all(isinstance(k, str) for k in value):
            raise ValueError(f"cell_key: {where}: keys must be strings, got {list(value)!r}")
        return {k: _canonical(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v, where) for v in value]
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"cell_key: {where} must be finite, got {value!r}")
        return int(number) if number.is_integer() else number
    raise ValueError(
        f"cell_key: {where} must be a JSON value, got {type(value).__name__} {value!r}"
    )


@cache
def schema() -> dict:
    """The leaderboard JSON Schema (``snn_bench/data/leaderboard.schema.json``)."""
    return json.loads((_DATA / "leaderboard.schema.json").read_text(encoding="utf-8"))


@cache
def _validator(definition: str | None) -> jsonschema.protocols.Validator:
    full = schema()
    if definition is None:
        return jsonschema.Draft202012Validator(full)
    part = {"$schema": full["$schema"], "$defs": full["$defs"], "$ref": f"#/$defs/{definition}"}
    return jsonschema.Draft202012Validator(part)


def validate(data: Any, path: str | os.PathLike) -> None:
    """Check a leaderboard document: the schema, each entry's ``key`` against
    :func:`cell_key` of its fields, its learning curve's lengths, and unique ``(key, source)``
    pairs.

    Args:
        data: the parsed JSON document.
        path: the file it is (or will be) in, named in errors.

    Raises:
        LeaderboardError: ``"<path>: <json path>: <problem>"``, with the bad value.
    """
    _check(_validator(None), data, str(path), "$")
    for i, entry in enumerate(data["entries"]):
        _check_entry_rules(entry, str(path), f"$.entries[{i}]")
    twins = _first_duplicate(data["entries"])
    if twins is not None:
        i, first = twins
        entry = data["entries"][i]
        raise LeaderboardError(
            f"{path}: $.entries[{i}].key: duplicate of $.entries[{first}] "
            f"(key {entry['key']!r}, source {entry['source']!r})"
        )


def _first_duplicate(entries: Sequence[Mapping]) -> tuple[int, int] | None:
    """``(i, j)``: entry ``i`` is the first to repeat the ``(key, source)`` of entry ``j``."""
    seen: dict[tuple[str, str], int] = {}
    for i, entry in enumerate(entries):
        pair = (entry["key"], entry["source"])
        if pair in seen:
            return i, seen[pair]
        seen[pair] = i
    return None


def validate_entry(entry: Any, where: str) -> None:
    """Check one entry (schema and key), naming ``where`` in errors (e.g. ``"new entry 3"``).

    Raises:
        LeaderboardError: as :func:`validate`.
    """
    _check(_validator("entry"), entry, where, "$")
    _check_entry_rules(entry, where, "$")


def _check(validator: jsonschema.protocols.Validator, data: Any, where: str, root: str) -> None:
    error = jsonschema.exceptions.best_match(validator.iter_errors(data))
    if error is None:
        return
    location = root + error.json_path[1:]
    message = error.message
    value = _short(error.instance)
    if error.validator == "required" and isinstance(error.instance, Mapping):
        missing = [k for k in error.validator_value if k not in error.instance]
        location = f"{location}.{missing[0]}" if missing else location
        raise LeaderboardError(f"{where}: {location}: required field is missing")
    if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
        allowed = error.schema.get("properties", {})
        extra = [k for k in error.instance if k not in allowed]
        if extra:
            location = f"{location}.{extra[0]}"
            message = f"unknown field (allowed: {', '.join(sorted(allowed))})"
            value = _short(error.instance[extra[0]])
    raise LeaderboardError(f"{where}: {location}: {message} (value: {value})")


def _check_entry_rules(entry: Mapping, where: str, location: str) -> None:
    """The rules the schema cannot state: the key matches the fields; the learning curve's
    lists have one length."""
    try:
        expected = cell_key(
            entry["env_id"],
            entry["env_kwargs"],
            entry["agent"],
            entry["agent_overrides"],
            entry["budget"],
        )
    except ValueError as error:
        raise LeaderboardError(f"{where}: {location}: {error}") from None
    if entry["key"] != expected:
        raise LeaderboardError(
            f"{where}: {location}.key: does not match the entry's fields, expected "
            f"{expected!r} (value: {_short(entry['key'])})"
        )
    curve = entry["metrics"].get("learning_curve")
    if curve is not None and not len(curve["steps"]) == len(curve["mean"]) == len(curve["std"]):
        lengths = {k: len(curve[k]) for k in ("steps", "mean", "std")}
        raise LeaderboardError(
            f"{where}: {location}.metrics.learning_curve: steps, mean and std differ in "
            f"length (value: {_short(lengths)})"
        )


def _short(value: Any) -> str:
    text = json.dumps(value, ensure_ascii=False, default=repr)
    return text if len(text) <= _VALUE_CHARS else text[: _VALUE_CHARS - 3] + "..."


def load(path: str | os.PathLike) -> dict:
    """Read and validate a leaderboard file; never modifies it.

    Raises:
        LeaderboardError: the file is missing or unreadable, not UTF-8 JSON, or invalid.
    """
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise LeaderboardError(f"{path}: no such leaderboard file") from None
    except OSError as error:
        raise LeaderboardError(f"{path}: cannot read: {error.strerror}") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise LeaderboardError(f"{path}: not UTF-8 text (byte {error.start})") from None
    except json.JSONDecodeError as error:
        raise LeaderboardError(
            f"{path}: not valid JSON: {error.msg} at line {error.lineno} column {error.colno}"
        ) from None
    validate(data, path)
    return data


def empty(suite: str, budget: str) -> dict:
    """A leaderboard document without entries."""
    return {
        "schema_version": SCHEMA_VERSION,
        "suite": suite,
        "generated_at": _now(),
        "budget": budget,
        "entries": [],
    }


def merge(
    path: str | os.PathLike,
    entries: Iterable[Mapping[str, Any]],
    suite: str,
    budget: str,
    *,
    replace_published: bool = False,
    lock_timeout_s: float = LOCK_TIMEOUT_S,
) -> dict:
    """Merge ``entries`` into the leaderboard file at ``path`` (created with its folder if
    missing) and return the document written.

    Under ``filelock.FileLock(path + ".lock")``: load the file (or start an empty one for
    ``suite``), drop its published rows if ``replace_published`` (``entries`` then carry the
    current ones, :func:`published_entries`: a row whose key changed in ``published.yaml``
    leaves no stale copy), replace the entries with the same ``(key, source)``, append the
    others, sort
    (measured rows first, then published; each by key), set ``generated_at`` to now and
    ``budget`` to ``budget``, validate, and replace the file atomically.

    Raises:
        LeaderboardError: an entry is invalid (named by its position, ``new entry i``) or two
            of them share a ``(key, source)``; the file exists but is corrupt, invalid or of
            another suite (it is left untouched); the lock is not free within
            ``lock_timeout_s``.
    """
    path = Path(path)
    new = _checked_new_entries(entries, path)
    for label, name in (("suite", suite), ("budget", budget)):
        if not isinstance(name, str) or not name:
            raise LeaderboardError(f"{path}: {label} must be a non-empty string, got {name!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with filelock.FileLock(f"{path}.lock", timeout=lock_timeout_s):
            data = load(path) if path.exists() else empty(suite, budget)
            if data["suite"] != suite:
                raise LeaderboardError(
                    f"{path}: $.suite: the file is suite {data['suite']!r}, not {suite!r}"
                )
            replaced = {(e["key"], e["source"]) for e in new}
            kept = [
                e
                for e in data["entries"]
                if (e["key"], e["source"]) not in replaced
                and not (replace_published and e["source"] == "published")
            ]
            data["entries"] = sorted(
                kept + new, key=lambda e: (SOURCES.index(e["source"]), e["key"])
            )
            data["generated_at"] = _now()
            data["budget"] = budget
            validate(data, path)
            write_atomic(path, json.dumps(data, indent=2, ensure_ascii=False) + "\n")
    except filelock.Timeout:
        raise LeaderboardError(
            f"{path}: another writer holds {path}.lock for over {lock_timeout_s} s"
        ) from None
    return data


def _checked_new_entries(entries: Iterable[Mapping[str, Any]], path: Path) -> list[dict]:
    new: list[dict] = []
    for i, entry in enumerate(entries):
        where = f"{path}: new entry {i}"
        try:
            plain = json.loads(json.dumps(entry, allow_nan=False))
        except (TypeError, ValueError) as error:
            raise LeaderboardError(f"{where}: not JSON data: {error}") from None
        validate_entry(plain, where)
        new.append(plain)
    twins = _first_duplicate(new)
    if twins is not None:
        i, first = twins
        raise LeaderboardError(
            f"{path}: new entry {i}: same key and source as new entry {first} "
            f"({new[i]['key']!r}, {new[i]['source']!r})"
        )
    return new


def write_atomic(path: str | os.PathLike, text: str) -> None:
    """Replace ``path`` with ``text`` atomically: write a temporary file in the same folder,
    flush it to disk, then ``os.replace``. A reader sees the old file or the new one, never a
    part; the file keeps its permissions (new files: 0644)."""
    path = Path(path)
    mode = stat.S_IMODE(path.stat().st_mode) if path.exists() else 0o644
    handle, temp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as file:
            file.write(text)
            file.flush()
            os.fsync(file.fileno())
        os.chmod(temp, mode)
        os.replace(temp, path)
    except BaseException:
        Path(temp).unlink(missing_ok=True)
        raise


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


@cache
def _published_data() -> dict:
    return yaml.safe_load((_DATA / "published.yaml").read_text(encoding="utf-8"))


def published_entries(suite: str) -> list[dict]:
    """The papers' published rows for ``suite`` (``snn_bench/data/published.yaml``), as
    schema-valid leaderboard entries with ``source: "published"``; empty for a suite the
    papers have no rows for. Each call returns fresh copies."""
    data = _published_data()
    entries = []
    for group in data["hexapod_sweeps"]:
        entries += _filtered(group, _sweep_rows(group), suite)
    for group in data["groups"]:
        entries += _filtered(group, group["rows"], suite)
    built = [_published_entry(data["agents"], group, row) for group, row in entries]
    for i, entry in enumerate(built):
        validate_entry(entry, f"published.yaml row {i} for suite {suite!r}")
    return built


def _filtered(group: Mapping, rows: Iterable[Mapping], suite: str) -> list[tuple[Mapping, Mapping]]:
    if suite not in group["suites"]:
        return []
    wanted = group["suites"][suite] or {}
    return [
        (group, row)
        for row in rows
        if all(row.get("env_kwargs", {}).get(k) == v for k, v in wanted.items())
    ]


def _sweep_rows(group: Mapping) -> list[dict]:
    rows = []
    for row in group["rows"]:
        for alpha, (mean, sd), cot in zip(
            group["alphas"], row["reward_without_survival"], row["cot"], strict=True
        ):
            walked = cot != "X"
            rows.append(
                {
                    "agent": row["agent"],
                    "label": row["label"],
                    "paper_table": group["paper_table"],
                    "steps": row["steps"],
                    "budget": row["budget"],
                    "env_kwargs": {"alpha": alpha},
                    "metrics": {
                        "reward_without_survival": {
                            "n": group["reward_evaluations"],
                            "mean": mean,
                            "std": sd,
                        },
                        # Table 2 uses the authors' own formula: the measured paper_cot
                        "paper_cot": {"n": 1, "mean": cot, "std": None} if walked else None,
                        "walked_rate": {"n": 1, "mean": 1.0 if walked else 0.0, "std": None},
                    },
                }
            )
    return rows


def _published_entry(agents: Mapping, group: Mapping, row: Mapping) -> dict:
    env_kwargs = copy.deepcopy(row.get("env_kwargs", {}))
    overrides = copy.deepcopy(row.get("agent_overrides", {}))
    budget = row.get("budget", group.get("budget"))
    metrics: dict[str, Any] = dict.fromkeys(METRIC_NAMES)
    for name, value in row.get("metrics", {}).items():
        is_aggregate = isinstance(value, Mapping) and "mean" in value
        metrics[name] = (
            {
                "n": value["n"],
                "mean": value["mean"],
                "std": value["std"],
                "iqm": None,
                "iqm_ci": None,
            }
            if is_aggregate
            else copy.deepcopy(value)
        )
    notes = " ".join(n for n in (group.get("notes"), row.get("notes")) if n)
    entry = {
        "key": cell_key(group["env_id"], env_kwargs, row["agent"], overrides, budget),
        "env_id": group["env_id"],
        "env_kwargs": env_kwargs,
        "agent": row["agent"],
        "agent_overrides": overrides,
        "algorithm": agents[row["agent"]]["algorithm"],
        "spiking": agents[row["agent"]]["spiking"],
        "precision": "unreported",
        "budget": budget,
        "steps": row["steps"],
        "seeds": [],
        "source": "published",
        "citation": " ".join(group["citation"].split()),
        "paper_table": f"{row['paper_table']}; the paper's agent: {row['label']}",
        "simulator": group["simulator"],
        "metrics": metrics,
        "energy": dict(row.get("energy", {})),
        "ops": None,
        "hardware": {},
        "versions": {},
        "git_commit": None,
        "wall_time_s": None,
        "run": None,
    }
    if notes:
        entry["notes"] = " ".join(notes.split())
    return entry


def _render_command(args: argparse.Namespace) -> int:
    from .render import render

    files = [Path(f) for f in args.files] or sorted(DEFAULT_DIR.glob("*.json"))
    if not files:
        raise LeaderboardError(f"{DEFAULT_DIR}/: no leaderboard files (*.json) to render")
    out = Path(args.out) if args.out else files[0].parent
    markdown, page = render(files, out)
    print(f"wrote {markdown} and {page}")
    if args.readme:
        from .render import update_readme

        print(f"updated the results section of {update_readme(args.readme, files)}")
    return 0


def _validate_command(args: argparse.Namespace) -> int:
    for file in args.files:
        data = load(file)
        print(f"{file}: valid ({len(data['entries'])} entries, suite {data['suite']!r})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``python -m snn_bench.leaderboard`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="python -m snn_bench.leaderboard",
        description="Render or check snn-bench leaderboard files.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    render = commands.add_parser(
        "render", help="write leaderboard.md and a self-contained index.html with the plots"
    )
    render.add_argument(
        "files", nargs="*", help=f"leaderboard JSON files (default: {DEFAULT_DIR}/*.json)"
    )
    render.add_argument("--out", help="output folder (default: the first file's folder)")
    render.add_argument(
        "--readme",
        metavar="PATH",
        help="also write the tables between the results markers of PATH (e.g. README.md)",
    )
    render.set_defaults(run=_render_command)
    check = commands.add_parser("validate", help="check leaderboard files against the schema")
    check.add_argument("files", nargs="+", help="leaderboard JSON files")
    check.set_defaults(run=_validate_command)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; bad input prints one line naming it and returns 2."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except LeaderboardError as error:
        print(f"snn_bench.leaderboard: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        where = f"{error.filename}: " if error.filename else ""
        print(f"snn_bench.leaderboard: {where}{error.strerror or error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    # Run the package's module, not this ``__main__`` copy, so that the LeaderboardError that
    # snn_bench.render raises is the class main() catches.
    from snn_bench.leaderboard import main as package_main

    sys.exit(package_main())
