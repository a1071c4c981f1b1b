"""The study (arena/study.py, `delp arena study`): paired runs over seeded arenas, tables, SVG, no overwriting."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from click.testing import CliRunner

from delp.arena.errors import ArenaError
from delp.arena.study import StudyResult, robot_counts, sign_test, study
from delp.cli.main import cli

TINY = dict(boxes=2, max_steps=300)


@pytest.fixture(scope="module")
def tiny():
    return study((0, 1, 2), "2-3", (0, 1), **TINY)


def test_study_is_well_formed(tiny):
    res = tiny
    assert res.robot_counts == (2, 3) and res.levels == (0, 1) and res.seeds == (0, 1, 2)
    assert len(res.runs) == 6
    assert res.arenas() == [0, 1, 2]
    # the arena of seed s has robot_counts[s % 2] robots, and every level sees the same arena
    for r in res.runs:
        assert r.robots == (2, 3)[r.seed % 2]
        assert r.boxes == 2 and 0 <= r.delivered <= r.boxes
        assert r.outcome in ("complete", "stalled", "step-bound")
        assert 0 <= r.first_round_conflicts <= r.conflicts <= r.decisions
        assert r.steps <= 300 and r.sim_time == pytest.approx(r.steps * 0.1)
        assert r.budget_queries <= r.queries
    assert all(r.contradictory_programs == 0 and r.left_out_boxes == 0 for r in res.runs if r.level == 0)
    for lv in res.levels:
        s = res.level_stats(lv)
        assert s["runs"] == 3
        assert s["complete"] + s["stalled"] + s["step_bound"] == 3
        assert s["conflicts"] == sum(r.conflicts for r in res.runs if r.level == lv)
        assert res.level_stats(lv, 2)["runs"] + res.level_stats(lv, 3)["runs"] == 3
    c = res.paired(0, 1, "conflicts")
    assert c["fewer"] + c["same"] + c["more"] == c["arenas"] == 3 and 0 < c["p"] <= 1
    assert res.identical(0, 0) == 3 and 0 <= res.identical(0, 1) <= 3
    md = res.markdown(command="delp arena study ...", svg_link="study.svg")
    assert "| level |" in md and "![study.svg](study.svg)" in md and "sign test" in md
    assert md.count("\n| 0 |") == 1 and "| 3 | 1 |" in md


def test_same_seeds_same_result(tiny):
    again = study((0, 1, 2), "2-3", (0, 1), **TINY)
    a, b = tiny.to_dict(timing=False), again.to_dict(timing=False)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert "wall_seconds" not in json.dumps(a) and "reasoning_seconds" not in json.dumps(a)
    assert "wall_seconds" in json.dumps(tiny.to_dict())
    assert tiny.markdown(timing=False) == again.markdown(timing=False)
    assert tiny.svg() == again.svg()
    # the JSON form reads back
    back = StudyResult.from_dict(json.loads(json.dumps(tiny.to_dict())))
    assert back.to_dict() == tiny.to_dict()


def test_svg_is_well_formed_xml(tiny):
    root = ET.fromstring(tiny.svg())
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    texts = " ".join(t.text or "" for t in root.iter("{http://www.w3.org/2000/svg}text"))
    assert "Conflicts per run" in texts and "level 1" in texts
    assert len(list(root.iter("{http://www.w3.org/2000/svg}rect"))) > 10


def test_sign_test_by_hand():
    assert sign_test(0, 0) == 1.0
    assert sign_test(0, 5) == pytest.approx(2 / 32)
    assert sign_test(9, 1) == pytest.approx(2 * (1 + 10) / 1024)  # C(10,0) + C(10,1)
    assert sign_test(3, 3) == 1.0


def test_robot_counts_and_bad_arguments():
    assert robot_counts("2-4") == (2, 3, 4)
    assert robot_counts("4,2") == (2, 4)
    assert robot_counts(range(2, 4)) == (2, 3)
    with pytest.raises(ArenaError):
        robot_counts("two")
    with pytest.raises(ArenaError):
        robot_counts("0-2")
    with pytest.raises(ArenaError):
        study((0,), 2, (0, 0), boxes=1)


def test_command_writes_and_refuses_to_overwrite(tmp_path):
    svg, md = tmp_path / "s.svg", tmp_path / "s.md"
    args = ["arena", "study", "--arenas", "2", "--robots", "2", "--levels", "0,1", "--boxes", "1", "--max-steps", "200",
            "--svg", str(svg), "--markdown", str(md), "-q"]
    r = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert r.exit_code == 0, r.output
    ET.parse(svg)
    text = md.read_text()
    assert "delp arena study --arenas 2 --robots 2 --levels 0,1 --boxes 1 --seed0 0 --max-steps 200" in text
    assert "![s.svg](s.svg)" in text and "wall clock" in text
    svg.write_text("mine\n")
    r = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert r.exit_code == 2 and "--force" in r.output
    assert svg.read_text() == "mine\n" and md.read_text() == text
    r = CliRunner().invoke(cli, args + ["--force", "--json", "--no-timing"], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["arenas"] == 2 and len(d["runs"]) == 4 and "wall_seconds" not in r.stdout
    assert svg.read_text().startswith("<svg")


def test_worker_processes_give_the_same_result(tiny):
    # the runs are independent and deterministic: spread over two processes, the study is the same one
    # (the wall-clock fields aside), and progress still comes in the order of the runs
    seen = []
    res = study((0, 1, 2), "2-3", (0, 1), **TINY, jobs=2, on_run=lambda s, done, total: seen.append((s.seed, s.level, done)))
    assert json.dumps(res.to_dict(timing=False), sort_keys=True) == json.dumps(tiny.to_dict(timing=False), sort_keys=True)
    assert seen == [(s, lv, i + 1) for i, (s, lv) in enumerate((s, lv) for s in (0, 1, 2) for lv in (0, 1))]


def test_jobs_must_be_positive_and_use_the_default_engine():
    with pytest.raises(ArenaError, match="at least one job"):
        study((0,), 2, (0,), boxes=1, jobs=0)
    with pytest.raises(ArenaError, match="default engine"):
        study((0,), 2, (0,), boxes=1, jobs=2, engine_factory=lambda: None)
