"""Suites and budgets: the shipped files validate and expand; bad files name the bad field."""

from __future__ import annotations

from pathlib import Path

import pytest

from snn_bench.boards import paper_rows
from snn_bench.harness import suites

SHIPPED = ("quick", "locomotion", "hexapod-alpha", "navigation", "reach")


def test_every_issue_suite_ships_and_expands_at_every_budget():
    assert set(SHIPPED) <= set(suites.available_suites())
    for name in suites.available_suites():
        suite = suites.load_suite(name)
        for budget in suites.load_budgets().values():
            cells = suites.expand(suite, budget)
            assert cells, name
            assert len({(c.key, c.seed) for c in cells}) == len(cells)
            assert all(c.steps > 0 and c.eval_episodes > 0 for c in cells)


def test_suites_are_the_grids_the_papers_ran():
    budget = suites.get_budget("short")
    hexapod = suites.expand(suites.load_suite("hexapod-alpha"), budget)
    alphas = {c.env_kwargs["alpha"] for c in hexapod}
    assert alphas == {0.0, 0.2, 0.4, 0.6, 0.8, 1.0}
    assert {c.agent for c in hexapod} == {
        "popsan-sac",
        "sac",
        "popsan-td3",
        "td3",
        "popsan-ddpg",
        "ddpg",
        "popsan-ppo",
        "ppo",
    }
    assert len(hexapod) == 48
    loco = suites.expand(suites.load_suite("locomotion"), budget)
    assert {c.env_id for c in loco} == {
        f"SnnBench/{t}-v0" for t in ("HalfCheetah", "Hopper", "Walker2d", "Ant")
    }
    nav = suites.expand(suites.load_suite("navigation"), budget)
    trained = [c for c in nav if c.env_id == "SnnBench/MaplessNav-Curriculum-v0"]
    assert {c.agent for c in trained} == {"sddpg", "ddpg-nav"}
    assert {c.eval_env_id for c in trained} == {"SnnBench/MaplessNav-Test-v0"}
    assert all(c.eval_episodes == 200 and c.eval_pairs for c in nav)
    published = {c.agent for c in [*nav, *loco] if c.agent.startswith("published-")}
    assert published == {"published-sddpg", "published-ddpg-nav", "published-popsan-td3"}
    quick = suites.expand(suites.load_suite("quick"), budget)
    families = {c.env_id.split("/")[1].split("-")[0] for c in quick}
    assert families == {"MaplessNav", "ArmReachDense", "HalfCheetah", "Hexapod"}
    assert sum(AGENT_SPIKING[c.agent] for c in quick) == len(quick) / 2


AGENT_SPIKING = {
    "sddpg": True,
    "ddpg-nav": False,
    "snn-td3-linif": True,
    "td3": False,
    "popsan-td3": True,
    "popsan-ppo": True,
    "ppo": False,
}


def test_budget_steps_first_matching_pattern_and_suite_override():
    short = suites.get_budget("short")
    assert short.steps_for("SnnBench/MaplessNav-Stage1-v0") == short.steps["SnnBench/MaplessNav-*"]
    assert short.steps_for("SnnBench/Ant-v0") == short.steps["*"]
    assert short.steps_for("SnnBench/Ant-v0", {"SnnBench/Ant-*": 7}) == 7
    paper = suites.get_budget("paper")
    assert paper.steps_for("SnnBench/Hexapod-v0") == 500_000
    assert paper.steps_for("SnnBench/HalfCheetah-v0") == 1_000_000
    assert paper.max_episodes_for("SnnBench/MaplessNav-Curriculum-v0") == 1000
    assert paper.max_episodes_for("SnnBench/Hexapod-v0") is None


def test_hexapod_published_rows_name_a_budget_with_their_step_count():
    """The hexapod paper's Tables 1-2 rows (200k and 500k steps) name the harness budgets that
    train that long, so a measured cell at that budget lands beside them."""
    rows = paper_rows.published_entries("hexapod-alpha")
    assert {row["budget"] for row in rows} == {"paper", "paper-200k"}
    for row in rows:
        assert suites.get_budget(row["budget"]).steps_for(row["env_id"]) == row["steps"], row["key"]


def test_seeds_replace_the_suites_own():
    cells = suites.expand(suites.load_suite("quick"), suites.get_budget("smoke"), [3, 4])
    assert {c.seed for c in cells} == {3, 4}


def test_cell_round_trips_and_names_its_folder():
    cell = suites.expand(suites.load_suite("quick"), suites.get_budget("smoke"))[-1]
    assert suites.Cell.from_dict(cell.to_dict()) == cell
    assert cell.folder_name(7).startswith("007-Hexapod-v0-alpha0.8-")
    assert "|" in cell.key and "s0" not in cell.key.split("|")[-1]


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("name: x\ndescription: d\ncells: [{env: E, agents: [a]}]\nseeds: [-1]\n", "seeds/0"),
        ("name: x\ndescription: d\ncells: [{env: E, agents: []}]\n", "cells/0/agents"),
        ("name: x\ndescription: d\ncells: [{env: E, agents: [a], colour: red}]\n", "colour"),
        (
            "name: x\ndescription: d\ncells: [{env: E, agents: [{agent: a, overides: {}}]}]\n",
            "overides",
        ),
        ("name: x\ndescription: d\n", "cells"),
    ],
)
def test_schema_errors_name_file_field_and_value(tmp_path, text, named):
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(suites.ConfigError) as info:
        suites.load_suite(path)
    message = str(info.value)
    assert str(path) in message and named in message


def test_malformed_yaml_is_named(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(suites.ConfigError, match="malformed YAML"):
        suites.load_suite(path)


def test_unknown_suite_and_budget_suggest_close_matches():
    with pytest.raises(suites.ConfigError, match="did you mean 'quick'"):
        suites.load_suite("quik")
    with pytest.raises(suites.ConfigError, match="did you mean 'short'"):
        suites.get_budget("shrt")


def test_parse_kwargs_reads_yaml_values_and_refuses_bad_items():
    assert suites.parse_kwargs(["alpha=0.8", "pk={a: [1, 2]}"], "x") == {
        "alpha": 0.8,
        "pk": {"a": [1, 2]},
    }
    with pytest.raises(suites.ConfigError, match="NAME=VALUE"):
        suites.parse_kwargs(["alpha"], "--env-kwargs")
    with pytest.raises(suites.ConfigError, match="not valid YAML"):
        suites.parse_kwargs(["a=[1,"], "--env-kwargs")


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"env_id": "SnnBench/MaplessNav-Stage9-v0"}, "unknown env .*did you mean"),
        ({"agent": "sdpg"}, "unknown agent 'sdpg'.*did you mean 'sddpg'"),
        ({"env_kwargs": {"colour": "red"}}, "refuses kwargs"),
        ({"env_id": "SnnBench/Hexapod-v0", "env_kwargs": {"alpha": -3}}, "refuses kwargs.*alpha"),
        ({"agent_overrides": {"learning_rat": 1.0}}, "learning_rat"),
    ],
)
def test_check_cells_names_the_bad_value(changes, match, make_cell):
    """The quick suite's first cell with one bad field."""
    base = suites.expand(suites.load_suite("quick"), suites.get_budget("smoke"))[0]
    with pytest.raises(suites.ConfigError, match=match):
        suites.check_cells([make_cell(**{**base.to_dict(), **changes})])


CONFIGS = sorted((Path(__file__).parents[2] / "leaderboards" / "configs").glob("*.yaml"))


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_leaderboard_configs_run_cells_of_their_suite(path):
    """Each config the committed leaderboards were run from (``leaderboards/configs``) runs cells
    of the shipped suite it is named for, identical to the suite's own (same key, steps and
    evaluation), so that its rows are that suite's rows; the only cells outside the suite are
    the ones whose agent override is ``precision`` (the bf16 learning study)."""
    config = suites.load_suite(path)
    shipped = {
        (c.key, c.seed): c
        for c in suites.expand(
            suites.load_suite(config.name), suites.get_budget(config.budget), range(10)
        )
    }
    cells = suites.expand(config, suites.get_budget(config.budget))
    assert cells
    for cell in cells:
        if "precision" in cell.agent_overrides:
            continue
        twin = shipped.get((cell.key, cell.seed))
        assert twin is not None, f"{path.name}: {cell.key} is not a cell of suite {config.name}"
        assert cell.to_dict() | {"label": twin.label} == twin.to_dict(), cell.key
