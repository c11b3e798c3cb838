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
    replaces the file atomically (:func:`snn_bench.storage.write_bytes`), so
    two runs merging at once both land and a reader never sees half a file.

The papers' published rows are built by :mod:`snn_bench.boards.paper_rows`; the command line
is :mod:`snn_bench.leaderboard`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import filelock
import jsonschema

from ..harness.cells import cell_key
from ..storage import write_json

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

DATA = resources.files("snn_bench") / "data"
_VALUE_CHARS = 80


class LeaderboardError(ValueError):
    """A leaderboard file or entry is unreadable, corrupt or invalid; the message names the
    file, the JSON path of the bad field and its value."""


@cache
def schema() -> dict:
    """The leaderboard JSON Schema (``snn_bench/data/leaderboard.schema.json``)."""
    return json.loads((DATA / "leaderboard.schema.json").read_text(encoding="utf-8"))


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
            write_json(path, data, indent=2)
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


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z")
