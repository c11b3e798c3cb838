"""Leaderboard files: schema, cell keys, merges (atomic, locked, two real processes), refusal
of corrupt files, published rows, and the rendered Markdown and HTML pages."""

from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import jsonschema
import pytest

from snn_bench import leaderboard as leaderboard_cli
from snn_bench import storage
from snn_bench.boards import board_file as leaderboard
from snn_bench.boards import paper_rows
from snn_bench.scoring.metrics import aggregate_seeds

HEXAPOD = "SnnBench/Hexapod-v0"


def _aggregate(center: float, spread: float = 1.0) -> dict:
    return aggregate_seeds([center - spread, center, center + spread], n_resamples=99)


def measured_entry(
    env_id: str,
    agent: str,
    *,
    env_kwargs: dict | None = None,
    overrides: dict | None = None,
    budget: str = "smoke",
    spiking: bool = False,
    reward: float = 100.0,
    **metrics: dict | None,
) -> dict:
    """A measured entry as the harness writes it; ``metrics`` override the null ones, and
    ``energy``, ``trace`` and ``learning_curve`` (False: none) are taken from them too."""
    env_kwargs = env_kwargs or {}
    overrides = overrides or {}
    energy = metrics.pop("energy", {"loihi": 2e-6} if spiking else {"cpu": 5e-5, "gpu": 8e-5})
    trace = metrics.pop("trace", None)
    curve = metrics.pop(
        "learning_curve",
        {"steps": [0, 500, 1000], "mean": [reward / 4, reward / 2, reward], "std": [1.0] * 3},
    )
    entry = {
        "key": leaderboard.cell_key(env_id, env_kwargs, agent, overrides, budget),
        "env_id": env_id,
        "env_kwargs": env_kwargs,
        "agent": agent,
        "agent_overrides": overrides,
        "algorithm": "TD3",
        "spiking": spiking,
        "precision": "fp32",
        "budget": budget,
        "steps": 1000,
        "seeds": [0, 1, 2],
        "source": "measured",
        "metrics": {
            **dict.fromkeys(leaderboard.METRIC_NAMES),
            "reward": _aggregate(reward),
            "per_seed": [{"seed": s, "reward": reward} for s in range(3)],
            **metrics,
        },
        "energy": energy,
        "ops": {"synops": 1200.0, "macs": 300.0, "activation_sparsity": None},
        "hardware": {"cpu": "test cpu"},
        "versions": {"snn-bench": "0.1.0"},
        "git_commit": None,
        "wall_time_s": 12.5,
        "run": "2026-12-15T10-00-00",
    }
    if curve:
        entry["metrics"]["learning_curve"] = curve
    if trace is not None:
        entry["trace"] = trace
    return entry


def _file_bytes(path: Path) -> bytes:
    return path.read_bytes()


# Schema ------------------------------------------------------------------------------------


def test_shipped_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(leaderboard.schema())


def test_schema_accepts_a_merged_file(tmp_path):
    path = tmp_path / "quick.json"
    entries = [
        measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.8}, cot=_aggregate(2.5, 0.1)),
        measured_entry(
            "SnnBench/MaplessNav-Stage1-v0",
            "sddpg",
            spiking=True,
            success_rate=_aggregate(0.9, 0.05),
        ),
    ]
    leaderboard.merge(path, entries + paper_rows.published_entries("quick"), "quick", "smoke")
    data = leaderboard.load(path)
    assert data["schema_version"] == 1 and data["suite"] == "quick"
    assert len(data["entries"]) == 2 + len(paper_rows.published_entries("quick"))
    subprocess_check = leaderboard_cli.main(["validate", str(path)])
    assert subprocess_check == 0


def _valid_document() -> dict:
    document = leaderboard.empty("quick", "smoke")
    document["entries"] = [
        measured_entry(HEXAPOD, "popsan-sac", env_kwargs={"alpha": 0.8}, spiking=True),
        *paper_rows.published_entries("navigation"),
    ]
    return document


def _set(path: str, value):
    def mutate(document: dict) -> None:
        *parents, last = path.split(".")
        target = document
        for part in parents:
            target = target[int(part)] if part.isdigit() else target[part]
        if value is _DELETE:
            del target[last]
        else:
            target[last] = value

    return mutate


_DELETE = object()


@pytest.mark.parametrize(
    ("mutate", "where", "value"),
    [
        (_set("schema_version", 2), "$.schema_version", "2"),
        (_set("generated_at", "yesterday"), "$.generated_at", '"yesterday"'),
        (_set("entries.0.steps", -5), "$.entries[0].steps", "-5"),
        (_set("entries.0.steps", None), "$.entries[0].steps", "null"),
        (_set("entries.0.spiking", "yes"), "$.entries[0].spiking", '"yes"'),
        (_set("entries.0.source", "guessed"), "$.entries[0].source", '"guessed"'),
        (_set("entries.0.seeds", [0, "one"]), "$.entries[0].seeds[1]", '"one"'),
        (_set("entries.0.energy", {"loihi": -1.0}), "$.entries[0].energy.loihi", "-1.0"),
        (
            _set("entries.0.metrics.reward.mean", "high"),
            "$.entries[0].metrics.reward.mean",
            '"high"',
        ),
        (_set("entries.0.metrics.reward.iqm", None), "$.entries[0].metrics.reward.iqm", "null"),
        (_set("entries.0.wall_time_s", "long"), "$.entries[0].wall_time_s", '"long"'),
        (_set("entries.0.colour", "red"), "$.entries[0].colour", '"red"'),
        (_set("entries.0.metrics.cot", _DELETE), "$.entries[0].metrics.cot", None),
        (_set("entries.1.citation", _DELETE), "$.entries[1].citation", None),
        (_set("entries.0.key", "typed by hand"), "$.entries[0].key", '"typed by hand"'),
        (
            _set("entries.0.metrics.learning_curve.std", [1.0]),
            "$.entries[0].metrics.learning_curve",
            '{"steps": 3, "mean": 3, "std": 1}',
        ),
    ],
)
def test_schema_rejects_a_bad_field_naming_file_path_and_value(mutate, where, value):
    document = _valid_document()
    leaderboard.validate(document, "board.json")
    mutate(document)
    with pytest.raises(leaderboard.LeaderboardError) as caught:
        leaderboard.validate(document, "board.json")
    message = str(caught.value)
    assert message.startswith(f"board.json: {where}:"), message
    if value is not None:
        assert f"(value: {value}" in message, message


def test_duplicate_key_and_source_is_rejected():
    document = _valid_document()
    document["entries"].append(copy.deepcopy(document["entries"][0]))
    with pytest.raises(leaderboard.LeaderboardError, match=r"\$\.entries\[3\]\.key: duplicate"):
        leaderboard.validate(document, "board.json")


# Cell keys ---------------------------------------------------------------------------------


def test_cell_key_is_readable_canonical_and_stable():
    key = leaderboard.cell_key(HEXAPOD, {"alpha": 0.8}, "popsan-sac", {}, "short")
    assert key == 'SnnBench/Hexapod-v0 {"alpha":0.8} | popsan-sac | short'
    one = leaderboard.cell_key(
        "E-v0",
        {"b": 1.0, "a": {"y": [1, 2.5], "x": True}},
        "td3",
        {"policy_kwargs": {"net_arch": (64, 64)}},
        "smoke",
    )
    other = leaderboard.cell_key(
        "E-v0",
        {"a": {"x": True, "y": [1.0, 2.5]}, "b": 1},
        "td3",
        {"policy_kwargs": {"net_arch": [64, 64]}},
        "smoke",
    )
    assert one == other
    assert one == (
        'E-v0 {"a":{"x":true,"y":[1,2.5]},"b":1} | '
        'td3 {"policy_kwargs":{"net_arch":[64,64]}} | smoke'
    )
    assert leaderboard.cell_key(HEXAPOD, {"alpha": 0.6}, "sac", {}, "short") != key


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("", {}, "sac", {}, "smoke"), "env_id"),
        (("E-v0", {}, "s a c", {}, "smoke"), "agent"),
        (("E-v0", {}, "sac", {}, "a|b"), "budget"),
        (("E-v0", [("alpha", 1)], "sac", {}, "smoke"), "env_kwargs must be a mapping"),
        (("E-v0", {"alpha": float("nan")}, "sac", {}, "smoke"), "finite"),
        (("E-v0", {1: 2}, "sac", {}, "smoke"), "keys must be strings"),
        (("E-v0", {}, "sac", {"net": object()}, "smoke"), "agent_overrides.net must be a JSON"),
    ],
)
def test_cell_key_rejects_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        leaderboard.cell_key(*args)


# Merge -------------------------------------------------------------------------------------


def test_merge_replaces_same_key_and_source_and_appends_the_rest(tmp_path):
    path = tmp_path / "board.json"
    first = measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.8}, reward=10.0)
    second = measured_entry(HEXAPOD, "td3", env_kwargs={"alpha": 0.8}, reward=20.0)
    leaderboard.merge(path, [first, second], "hexapod-alpha", "smoke")
    rerun = measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.8}, reward=30.0)
    new = measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.6}, reward=40.0)
    published = paper_rows.published_entries("hexapod-alpha")
    written = leaderboard.merge(path, [rerun, new, *published], "hexapod-alpha", "short")
    data = leaderboard.load(path)
    assert data == written
    assert data["budget"] == "short"
    measured = {e["key"]: e for e in data["entries"] if e["source"] == "measured"}
    assert len(measured) == 3
    assert measured[first["key"]]["metrics"]["reward"]["mean"] == pytest.approx(30.0)
    assert measured[second["key"]]["metrics"]["reward"]["mean"] == pytest.approx(20.0)
    sources = [e["source"] for e in data["entries"]]
    assert sources == ["measured"] * 3 + ["published"] * len(published)
    assert [e["key"] for e in data["entries"][:3]] == sorted(measured)
    again = leaderboard.merge(path, published, "hexapod-alpha", "short")
    assert len(again["entries"]) == 3 + len(published)


def test_merge_replace_published_drops_stale_published_rows_only(tmp_path):
    """With ``replace_published`` (what ``--publish`` does), published rows no longer in
    ``published.yaml`` (here: one whose key changed) are dropped; measured rows stay."""
    path = tmp_path / "board.json"
    published = paper_rows.published_entries("hexapod-alpha")
    row = published[0]
    stale = {**row, "budget": "paper-old"}
    stale["key"] = leaderboard.cell_key(
        row["env_id"], row["env_kwargs"], row["agent"], row["agent_overrides"], "paper-old"
    )
    measured = measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.8})
    leaderboard.merge(path, [measured, stale, *published], "hexapod-alpha", "short")
    assert len(leaderboard.load(path)["entries"]) == 2 + len(published)
    kept = leaderboard.merge(path, published, "hexapod-alpha", "short")
    assert stale["key"] in {e["key"] for e in kept["entries"]}
    data = leaderboard.merge(path, published, "hexapod-alpha", "short", replace_published=True)
    keys = [e["key"] for e in data["entries"]]
    assert stale["key"] not in keys
    assert keys == [measured["key"], *sorted(e["key"] for e in published)]


def test_merge_refuses_bad_entries_and_another_suite_leaving_the_file_alone(tmp_path):
    path = tmp_path / "board.json"
    leaderboard.merge(path, [measured_entry(HEXAPOD, "sac")], "quick", "smoke")
    before = _file_bytes(path)
    bad = measured_entry(HEXAPOD, "td3")
    bad["steps"] = -1
    with pytest.raises(leaderboard.LeaderboardError, match=r"new entry 1: \$\.steps"):
        leaderboard.merge(path, [measured_entry(HEXAPOD, "ddpg"), bad], "quick", "smoke")
    twice = measured_entry(HEXAPOD, "td3")
    with pytest.raises(leaderboard.LeaderboardError, match="same key and source"):
        leaderboard.merge(path, [twice, twice], "quick", "smoke")
    with pytest.raises(leaderboard.LeaderboardError, match="suite 'quick', not 'reach'"):
        leaderboard.merge(path, [measured_entry(HEXAPOD, "td3")], "reach", "smoke")
    nan = measured_entry(HEXAPOD, "td3")
    nan["wall_time_s"] = float("nan")
    with pytest.raises(leaderboard.LeaderboardError, match="not JSON data"):
        leaderboard.merge(path, [nan], "quick", "smoke")
    assert _file_bytes(path) == before


def test_merge_writes_atomically_through_a_temp_file_in_the_same_folder(tmp_path, monkeypatch):
    path = tmp_path / "board.json"
    leaderboard.merge(path, [measured_entry(HEXAPOD, "sac")], "quick", "smoke")
    os.chmod(path, 0o640)
    before = _file_bytes(path)
    replaced = []
    real_replace = os.replace

    def recording_replace(src, dst):
        replaced.append((Path(src), Path(dst)))
        real_replace(src, dst)

    monkeypatch.setattr(storage.os, "replace", recording_replace)
    leaderboard.merge(path, [measured_entry(HEXAPOD, "td3")], "quick", "smoke")
    ((src, dst),) = replaced
    assert src.parent == dst.parent == tmp_path and dst == path and src != path
    assert not src.exists()
    assert os.stat(path).st_mode & 0o777 == 0o640

    def failing_replace(src, dst):
        raise OSError(28, "No space left on device")

    current = _file_bytes(path)
    assert current != before
    monkeypatch.setattr(storage.os, "replace", failing_replace)
    with pytest.raises(OSError, match="No space"):
        leaderboard.merge(path, [measured_entry(HEXAPOD, "ddpg")], "quick", "smoke")
    assert _file_bytes(path) == current
    assert sorted(p.name for p in tmp_path.iterdir()) == ["board.json", "board.json.lock"]


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b'{"schema_version": 1, "suite": "quick", "entr', "not valid JSON: .* line 1"),
        (b"", "not valid JSON"),
        (b"\xff\xfe garbage", "not UTF-8"),
        (b'{"schema_version": 1, "suite": "quick"}', r"\$\.generated_at: required"),
        (b"[]", r"\$: \[\] is not of type 'object'"),
    ],
)
def test_corrupt_or_invalid_file_is_refused_and_left_byte_identical(tmp_path, content, match):
    path = tmp_path / "quick.json"
    path.write_bytes(content)
    with pytest.raises(leaderboard.LeaderboardError, match=match) as caught:
        leaderboard.load(path)
    assert str(caught.value).startswith(str(path))
    with pytest.raises(leaderboard.LeaderboardError, match=match):
        leaderboard.merge(path, [measured_entry(HEXAPOD, "sac")], "quick", "smoke")
    assert path.read_bytes() == content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["quick.json", "quick.json.lock"]


def test_load_of_a_missing_file_names_it(tmp_path):
    with pytest.raises(leaderboard.LeaderboardError, match="no such leaderboard file"):
        leaderboard.load(tmp_path / "absent.json")


_WRITER = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    sys.path.insert(0, {tests!r})
    from test_leaderboard import measured_entry
    from snn_bench.boards import board_file as leaderboard

    name, count, path, go = sys.argv[1], int(sys.argv[2]), sys.argv[3], Path(sys.argv[4])
    while not go.exists():
        time.sleep(0.01)
    for i in range(count):
        entry = measured_entry("SnnBench/Hexapod-v0", "sac", overrides={{"writer": name, "i": i}})
        leaderboard.merge(path, [entry], "quick", "smoke")
    """
)


def test_two_processes_merging_into_one_file_at_once_both_land(tmp_path):
    path, go = tmp_path / "quick.json", tmp_path / "go"
    script = _WRITER.format(tests=str(Path(__file__).parent))
    count = 15
    writers = [
        subprocess.Popen([sys.executable, "-c", script, name, str(count), str(path), str(go)])
        for name in ("a", "b")
    ]
    go.touch()
    assert [w.wait(timeout=120) for w in writers] == [0, 0]
    data = leaderboard.load(path)
    landed = sorted(
        (e["agent_overrides"]["writer"], e["agent_overrides"]["i"]) for e in data["entries"]
    )
    assert landed == sorted((name, i) for name in ("a", "b") for i in range(count))


# Published rows ----------------------------------------------------------------------------


@pytest.mark.parametrize("suite", ["quick", "hexapod-alpha", "navigation", "locomotion", "reach"])
def test_published_rows_are_schema_valid_and_name_their_paper(suite, tmp_path):
    entries = paper_rows.published_entries(suite)
    assert entries
    for entry in entries:
        leaderboard.validate_entry(entry, "published")
        assert entry["source"] == "published"
        assert entry["citation"] and entry["paper_table"] and entry["simulator"]
    leaderboard.merge(tmp_path / f"{suite}.json", entries, suite, "paper")
    assert paper_rows.published_entries("no-such-suite") == []


def test_published_agents_match_the_registry():
    from snn_bench.agents import AGENTS

    every = {
        e["agent"]: e
        for s in ("hexapod-alpha", "navigation", "locomotion", "reach")
        for e in paper_rows.published_entries(s)
    }
    for name, entry in every.items():
        assert entry["algorithm"] == AGENTS[name].algorithm.__name__, name
        assert entry["spiking"] == AGENTS[name].spiking, name


def _published(suite: str, agent: str, budget: str = "paper", **env_kwargs) -> dict:
    matches = [
        e
        for e in paper_rows.published_entries(suite)
        if e["agent"] == agent
        and e["budget"] == budget
        and e["env_kwargs"] == env_kwargs
        and not e["agent_overrides"]
    ]
    assert len(matches) == 1, matches
    return matches[0]


def test_published_numbers_are_those_of_the_papers():
    best = _published("hexapod-alpha", "popsan-sac", alpha=0.8)
    assert best["steps"] == 500_000
    # Table 2 is the authors' own CoT formula: the rows' paper_cot, not the physical cot
    assert best["metrics"]["paper_cot"]["mean"] == pytest.approx(1.640)
    assert best["metrics"]["cot"] is None
    assert best["metrics"]["reward_without_survival"] == {
        "n": 10,
        "mean": 1465,
        "std": 22.49,
        "iqm": None,
        "iqm_ci": None,
    }
    td3 = _published("hexapod-alpha", "td3", budget="paper-200k", alpha=0.8)
    assert td3["steps"] == 200_000 and td3["metrics"]["paper_cot"] is None
    assert td3["metrics"]["walked_rate"]["mean"] == 0.0
    assert td3["metrics"]["reward_without_survival"]["mean"] == pytest.approx(-153.6)
    assert len(paper_rows.published_entries("hexapod-alpha")) == 12 * 6
    assert [
        e["env_kwargs"]["alpha"]
        for e in paper_rows.published_entries("quick")
        if e["env_id"] == HEXAPOD
    ] == [0.8] * 12
    sddpg = _published("navigation", "sddpg")
    assert sddpg["metrics"]["success_rate"]["mean"] == pytest.approx(198 / 200)
    assert sddpg["metrics"]["outcomes"] == {
        "episodes": 200,
        "successes": 198,
        "collisions": 2,
        "timeouts": 0,
    }
    assert _published("navigation", "ddpg-nav")["metrics"]["success_rate"]["mean"] == 0.92
    popsan = _published("locomotion", "popsan-td3")
    dnn = _published("locomotion", "td3")
    assert dnn["energy"]["loihi"] / popsan["energy"]["loihi"] == pytest.approx(138.6, abs=0.1)
    assert dnn["energy"]["cpu"] == pytest.approx(58.93 / 7450, rel=1e-3)
    reach = paper_rows.published_entries("reach")
    assert len(reach) == 17
    assert max(e["metrics"]["success_rate"]["mean"] for e in reach) == pytest.approx(0.7)
    assert sum(e["metrics"]["distance_to_goal"] is None for e in reach) == 5


# Render ------------------------------------------------------------------------------------


def _write_trace(folder: Path, name: str, **fields) -> str:
    (folder / name).write_text(json.dumps(fields))
    return name


def _render_fixture(folder: Path) -> Path:
    """A quick-suite leaderboard with hexapod, navigation and locomotion rows, traces and the
    published rows."""
    import numpy as np

    rng = np.random.default_rng(0)
    t = np.linspace(0, 20, 300)
    com = {
        "com": {
            "height_m": (0.5 + 0.02 * np.sin(t)).tolist(),
            "vertical_velocity_m_s": (0.02 * np.cos(t)).tolist(),
        }
    }

    def components() -> dict:
        return {
            "components": rng.normal(size=(50, 2)).tolist(),
            "explained_variance_ratio": [0.5, 0.2],
        }

    pca = {"pca": {"raw": components(), "encoded": components(), "untrained": components()}}
    entries = []
    for alpha in (0.0, 0.8):
        for agent, spiking in (("sac", False), ("popsan-sac", True)):
            trace = _write_trace(folder, f"{agent}-{alpha}.json", **com, **(pca if spiking else {}))
            entries.append(
                measured_entry(
                    HEXAPOD,
                    agent,
                    env_kwargs={"alpha": alpha},
                    spiking=spiking,
                    cot=_aggregate(2.0 + alpha, 0.1),
                    trace=trace,
                    reward_without_survival=_aggregate(500 - 400 * alpha, 20),
                    walked_rate=_aggregate(1.0, 0.0),
                )
            )
    entries.append(
        measured_entry(
            HEXAPOD,
            "td3",
            env_kwargs={"alpha": 0.8},
            cot=None,
            trace="missing-trace.json",
            reward_without_survival=_aggregate(-50, 5),
        )
    )
    for agent, spiking, rate in (("sddpg", True, 0.95), ("ddpg-nav", False, 0.9)):
        entries.append(
            measured_entry(
                "SnnBench/MaplessNav-Stage1-v0",
                agent,
                spiking=spiking,
                success_rate=_aggregate(rate, 0.02),
            )
        )
    for agent, spiking in (("popsan-td3", True), ("td3", False)):
        entries.append(
            measured_entry(
                "SnnBench/HalfCheetah-v0", agent, spiking=spiking, quantized_reward=_aggregate(90.0)
            )
        )
    path = folder / "quick.json"
    leaderboard.merge(path, entries + paper_rows.published_entries("quick"), "quick", "smoke")
    return path


_PLOTS = (
    "learning-curves",
    "reward-vs-energy",
    "cot-vs-alpha",
    "reward-without-survival-vs-alpha",
    "success-rates",
    "com-phase-portraits",
    "observation-pca",
)


def _figures(page: str) -> dict[str, str]:
    return dict(re.findall(r'<figure class="plot[^"]*" id="([^"]+)">(.*?)</figure>', page, re.S))


def test_render_writes_markdown_and_a_self_contained_page_with_every_plot(tmp_path, capsys):
    path = _render_fixture(tmp_path)
    out = tmp_path / "site"
    assert leaderboard_cli.main(["render", str(path), "--out", str(out)]) == 0
    assert "index.html" in capsys.readouterr().out
    markdown = (out / "leaderboard.md").read_text()
    assert "## Suite `quick` (quick.json)" in markdown
    assert "### Published (from the papers)" in markdown
    assert '| Hexapod-v0 {"alpha":0.8} | popsan-sac | yes | smoke | 1,000 | 0 1 2 |' in markdown
    assert "| success | CoT | paper CoT | walked | reward w/o survival |" in markdown
    row = (
        r'\| Hexapod-v0 \{"alpha":0.8\} \| popsan-sac \|.*\| 2.8 ± 0.1 \|  \| 1 ± 0 \| 180 ± 20 \|'
    )
    assert re.search(row, markdown)  # CoT, paper CoT (none here), walked, w/o survival
    assert "walked: in measured rows, the share of evaluation episodes" in markdown
    assert "Naya, K., Kutsuzawa" in markdown and "| MaplessNav-Test-v0 | sddpg |" in markdown
    page = (out / "index.html").read_text()
    figures = _figures(page)
    for name in _PLOTS:
        body = figures[f"quick-{name}"]
        assert "<svg" in body or "<img" in body, name
    assert "missing-trace.json unreadable" in figures["quick-com-phase-portraits"]
    assert "(c) trained encoder" in figures["quick-observation-pca"]
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", page)
    assert not re.search(r"<script[^>]*\bsrc", page) and "@import" not in page
    ids = re.findall(r'\bid="([^"]+)"', page)
    assert len(ids) == len(set(ids))
    assert set(re.findall(r'(?:href="|url\()#([^")]+)', page)) <= set(ids)
    assert not re.search(r"url\((?!#)", page)


def test_render_notes_the_plots_it_cannot_draw(tmp_path):
    path = tmp_path / "bare.json"
    bare = measured_entry("SnnBench/Hopper-v0", "td3", learning_curve=False, energy={})
    leaderboard.merge(path, [bare], "locomotion", "smoke")
    assert leaderboard_cli.main(["render", str(path)]) == 0
    figures = _figures((tmp_path / "index.html").read_text())
    assert set(figures) == {f"bare-{name}" for name in _PLOTS}
    for name, body in figures.items():
        assert "<svg" not in body and "Not drawn" in body, name


def test_learning_curves_of_one_env_at_two_step_counts_get_a_panel_each(tmp_path):
    short = measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.8})
    long = measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.8}, budget="paper-200k")
    long["steps"] = 200_000
    path = tmp_path / "hexapod-alpha.json"
    leaderboard.merge(path, [short, long], "hexapod-alpha", "smoke")
    assert leaderboard_cli.main(["render", str(path)]) == 0
    curves = _figures((tmp_path / "index.html").read_text())["hexapod-alpha-learning-curves"]
    titles = re.findall(r"Hexapod-v0 alpha=0.8, ([\d,]+) steps", curves)
    assert sorted(titles) == ["1,000", "200,000"]


def test_render_defaults_to_every_leaderboard_beside_them(tmp_path, monkeypatch):
    folder = tmp_path / "leaderboards"
    for suite in ("reach", "navigation"):
        leaderboard.merge(
            folder / f"{suite}.json", paper_rows.published_entries(suite), suite, "paper"
        )
    monkeypatch.chdir(tmp_path)
    assert leaderboard_cli.main(["render"]) == 0
    markdown = (folder / "leaderboard.md").read_text()
    assert "Suite `navigation`" in markdown and "Suite `reach`" in markdown
    assert (folder / "index.html").exists()


def test_render_bad_input_exits_2_with_one_line_naming_it(tmp_path, capsys, monkeypatch):
    missing = tmp_path / "missing.json"
    assert leaderboard_cli.main(["render", str(missing)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(missing) in err
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    assert leaderboard_cli.main(["render", str(broken)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(broken) in err and "not valid JSON" in err
    good = tmp_path / "good.json"
    leaderboard.merge(good, paper_rows.published_entries("navigation"), "navigation", "paper")
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert leaderboard_cli.main(["render", str(good), "--out", str(blocker / "site")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(blocker / "site") in err
    (tmp_path / "empty").mkdir()
    monkeypatch.chdir(tmp_path / "empty")
    assert leaderboard_cli.main(["render"]) == 2
    assert "no leaderboard files" in capsys.readouterr().err
    result = subprocess.run(
        [sys.executable, "-m", "snn_bench.leaderboard", "render", str(missing)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "Traceback" not in result.stderr
    assert str(missing) in result.stderr


def test_importing_leaderboard_loads_neither_torch_nor_matplotlib():
    code = (
        "import sys, snn_bench.leaderboard; "
        "print(sorted(m for m in ('torch', 'matplotlib') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert result.stdout.strip() == "[]"


def test_malformed_or_missing_traces_are_noted_and_skipped(tmp_path):
    ragged = _write_trace(
        tmp_path, "ragged.json", com={"height_m": [0.5, 0.6, 0.5], "vertical_velocity_m_s": [0.1]}
    )
    (tmp_path / "broken.json").write_text("{com")
    text = _write_trace(
        tmp_path, "text.json", pca={"raw": {"components": "abc"}, "encoded": {"components": []}}
    )
    entries = [
        measured_entry(HEXAPOD, "sac", env_kwargs={"alpha": 0.6}, trace=ragged),
        measured_entry(HEXAPOD, "td3", env_kwargs={"alpha": 0.6}, trace="broken.json"),
        measured_entry(HEXAPOD, "popsan-td3", spiking=True, trace=text),
    ]
    path = tmp_path / "hexapod-alpha.json"
    leaderboard.merge(path, entries, "hexapod-alpha", "smoke")
    assert leaderboard_cli.main(["render", str(path)]) == 0
    figures = _figures((tmp_path / "index.html").read_text())
    portraits = figures["hexapod-alpha-com-phase-portraits"]
    assert "<svg" not in portraits and "equal-length" in portraits
    assert "broken.json unreadable" in portraits
    pca = figures["hexapod-alpha-observation-pca"]
    assert "<svg" not in pca and "text.json malformed" in pca


def test_merge_gives_up_when_another_writer_keeps_the_lock(tmp_path):
    import filelock

    path = tmp_path / "quick.json"
    held = filelock.FileLock(f"{path}.lock")
    with held, pytest.raises(leaderboard.LeaderboardError, match="another writer holds"):
        leaderboard.merge(
            path, [measured_entry(HEXAPOD, "sac")], "quick", "smoke", lock_timeout_s=0.2
        )
    assert not path.exists()
