"""A study grid: several box counts and fallbacks in one study, each cell the study of its own values."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from click.testing import CliRunner

from delp.arena.decide import FALLBACKS, Policy
from delp.arena.errors import ArenaError
from delp.arena.study import StudyGrid, study, study_grid
from delp.cli.main import cli

SEEDS, ROBOTS, LEVELS, STEPS = (0, 1), "2-3", (0, 1), 250
SVG = "{http://www.w3.org/2000/svg}"


def canon(d) -> str:
    return json.dumps(d, sort_keys=True)


@pytest.fixture(scope="module")
def grid():
    return study_grid(SEEDS, ROBOTS, LEVELS, (1, 2), (Policy(fallback=FALLBACKS["any"]), Policy(fallback=())),
                      max_steps=STEPS)


def test_each_cell_is_the_study_of_its_values(grid):
    assert grid.boxes == (1, 2) and grid.fallbacks == ("any", "idle") and len(grid.cells) == 4
    assert [(b, fb) for b, fb, _ in grid.labelled()] == [(1, "any"), (1, "idle"), (2, "any"), (2, "idle")]
    alone = study(SEEDS, ROBOTS, LEVELS, 2, policy=Policy(fallback=()), max_steps=STEPS)
    assert canon(grid.cell(2, "idle").to_dict(timing=False)) == canon(alone.to_dict(timing=False))
    assert grid.cell(2, "idle").markdown(timing=False) == alone.markdown(timing=False)
    for b, fb, c in grid.labelled():
        assert len(c.runs) == 4 and all(r.boxes == b for r in c.runs)
        assert c.policy == Policy(fallback=FALLBACKS[fb]).describe()
    d = grid.to_dict(timing=False)
    assert d["grid"] == {"boxes": [1, 2], "fallback": ["any", "idle"]}
    assert [(s["boxes"], s["fallback"], len(s["runs"])) for s in d["studies"]] == [(1, "any", 4), (1, "idle", 4),
                                                                                  (2, "any", 4), (2, "idle", 4)]
    back = StudyGrid.from_dict(json.loads(json.dumps(grid.to_dict())))
    assert canon(back.to_dict()) == canon(grid.to_dict())


def test_grid_tables_and_picture_are_grouped_by_box_count_and_fallback(grid):
    md = grid.markdown(timing=False, command="delp arena study ...", svg_link="g.svg")
    assert md.startswith("A study grid: 2 box counts (1, 2) × 2 fallbacks (any, idle), 4 studies of the same 2 seeds")
    assert "![g.svg](g.svg)" in md and "wall clock" not in md
    for b in (1, 2):
        for fb in ("any", "idle"):
            assert f"### {b} boxes, fallback {fb}" in md
            for lv in LEVELS:  # one summary row per study and level
                assert md.count(f"\n| {b} | {fb} | {lv} | ") == 1
    assert md.index("### 1 boxes, fallback idle") < md.index("### 2 boxes, fallback any")
    root = ET.fromstring(grid.svg())
    nested = [e for e in root if e.tag == SVG + "svg"]
    assert [(e.get("x"), e.get("y")) for e in nested] == [("0", "40"), ("950", "40"), ("0", "760"), ("950", "760")]
    titles = [e.find(SVG + "title").text for e in nested]
    assert titles[1].startswith("1 boxes, fallback idle") and titles[2].startswith("2 boxes, fallback any")


def test_a_one_value_grid_is_todays_study(grid):
    one = study_grid(SEEDS, ROBOTS, LEVELS, (2,), (Policy(),), max_steps=STEPS)
    alone = study(SEEDS, ROBOTS, LEVELS, 2, max_steps=STEPS)
    assert canon(one.to_dict()) != canon(grid.to_dict())
    assert canon(one.to_dict(timing=False)) == canon(alone.to_dict(timing=False))
    assert one.markdown(timing=False, command="c", svg_link="s.svg") == alone.markdown(timing=False, command="c",
                                                                                        svg_link="s.svg")
    assert one.svg() == alone.svg()
    assert "grid" not in one.to_dict() and StudyGrid.from_dict(one.to_dict()).fallbacks == ("any",)


def test_command_runs_a_grid(tmp_path, grid):
    md = tmp_path / "g.md"
    args = ["arena", "study", "--arenas", "2", "--robots", ROBOTS, "--levels", "0,1", "--boxes", "2,1",
            "--fallback", "any,idle", "--max-steps", str(STEPS), "--json", "--no-timing", "--markdown", str(md)]
    r = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert r.exit_code == 0, r.output
    assert canon(json.loads(r.stdout)) == canon(grid.to_dict(timing=False))  # box counts in ascending order
    text = md.read_text()
    assert ("delp arena study --arenas 2 --robots 2-3 --levels 0,1 --boxes 1,2 --seed0 0 --max-steps 250 "
            "--fallback any,idle") in text
    table = CliRunner().invoke(cli, ["arena", "study", "--arenas", "1", "--robots", "2", "--levels", "0", "--boxes", "2,1",
                                     "--fallback", "any,idle", "--max-steps", "100"], catch_exceptions=False)
    assert table.exit_code == 0 and "1 boxes, fallback idle" in table.stdout and "2 boxes, fallback any" in table.stdout


@pytest.mark.parametrize("option, value, message", [
    ("--boxes", "1,x", "expected box counts like 10 or 6,10"),
    ("--boxes", "1,1", "need distinct box counts"),
    ("--fallback", "any,never", "unknown fallback 'never'"),
    ("--fallback", "idle,idle", "distinct fallbacks"),
])
def test_bad_grid_values_are_usage_errors(option, value, message):
    r = CliRunner().invoke(cli, ["arena", "study", "--arenas", "1", "--levels", "0", option, value], catch_exceptions=False)
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.stderr


def test_grid_arguments_are_checked():
    with pytest.raises(ArenaError, match="distinct box counts"):
        study_grid((0,), 2, (0,), (1, -1), Policy())
    with pytest.raises(ArenaError, match="distinct fallbacks"):
        study_grid((0,), 2, (0,), 1, (Policy(), Policy()))
