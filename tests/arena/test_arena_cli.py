"""The commands: delp arena show|dump|decide|random, delp simulate (through the main CLI)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from click.testing import CliRunner

from delp.cli.main import cli


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_show_draws_the_arena():
    r = invoke("arena", "show", "fig1c")
    assert r.exit_code == 0, r.output
    assert "fig1c" in r.output and "khep2" in r.output
    assert "+" + "-" * 50 + "+" in r.output


def test_dump_writes_the_perception_and_refuses_to_overwrite(tmp_path):
    out = tmp_path / "k1.delp"
    r = invoke("arena", "dump", "fig1a", "--robot", "khep1", "-o", str(out))
    assert r.exit_code == 0, r.output
    text = out.read_text()
    facts = [l for l in text.splitlines() if not l.startswith("%")]
    assert "on(box1, box4)." in facts and len(facts) == 15
    out.write_text("mine\n")
    r = invoke("arena", "dump", "fig1a", "-o", str(out))
    assert r.exit_code == 2 and "--force" in r.output
    assert out.read_text() == "mine\n"
    r = invoke("arena", "dump", "fig1a", "-o", str(out), "--force")
    assert r.exit_code == 0 and out.read_text() == text


def test_dump_parses_as_delp(tmp_path):
    from delp import Program

    r = invoke("arena", "dump", "fig1c", "--robot", "khep2")
    prog = Program.from_text(r.output)
    assert "self(khep2)" in str(prog)


def test_dump_unknown_robot():
    r = invoke("arena", "dump", "fig1a", "--robot", "khep7")
    assert r.exit_code == 2 and "khep7" in r.output


def test_bad_scenario_file_is_reported_and_nothing_written(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[robots]]\nname = "khep1"\nx = 40\ny = 60\n[[boxes]]\nname = "b"\nsize = "huge"\nx = 1\ny = 1\n')
    out = tmp_path / "out.delp"
    r = invoke("arena", "dump", str(bad), "-o", str(out))
    assert r.exit_code == 2
    assert "boxes[0].size" in r.output and "huge" in r.output
    assert not out.exists()
    svg = tmp_path / "run.svg"
    r = invoke("simulate", str(bad), "--svg", str(svg))
    assert r.exit_code == 2 and not svg.exists()


def test_random_scenario_command(tmp_path):
    out = tmp_path / "r.toml"
    assert invoke("arena", "random", "--boxes", "5", "--robots", "2", "--seed", "4", "-o", str(out)).exit_code == 0
    r = invoke("arena", "show", str(out))
    assert r.exit_code == 0 and "box5" in r.output


def test_simulate_fig1c_json_is_deterministic():
    a = invoke("simulate", "fig1c", "--json", "--no-timing")
    b = invoke("simulate", "fig1c", "--json", "--no-timing")
    assert a.exit_code == 0, a.output
    assert a.output == b.output
    d = json.loads(a.output)
    assert d["outcome"] == "complete"
    assert d["delivered"] == {"small": 2, "medium": 1, "big": 1}
    first = [x for x in d["decisions"] if x["step"] == 0]
    assert {x["robot"]: x["chosen"] for x in first} == {"khep1": "box2", "khep2": "box2"}  # level 0: same box
    assert d["conflicts"] >= 1


def test_simulate_fig1c_with_modelling_avoids_the_conflict():
    d = json.loads(invoke("simulate", "fig1c", "--json", "--modelling-level", "1", "--robot-level", "khep2=0").output)
    first = {x["robot"]: x for x in d["decisions"] if x["step"] == 0}
    assert first["khep1"]["chosen"] == "box1" and first["khep1"]["modelled"] == {"khep2": ["box2"]}
    assert first["khep2"]["chosen"] == "box2"
    assert "reasoning_seconds" in d


def test_simulate_writes_svg_and_replayable_dumps(tmp_path):
    from delp import Program, Reasoner

    svg, ddir = tmp_path / "run.svg", tmp_path / "run"
    r = invoke("simulate", "fig1c", "--modelling-level", "1", "--svg", str(svg), "--dump-dir", str(ddir))
    assert r.exit_code == 0, r.output
    assert "complete" in r.output and "delivered small" in r.output
    assert svg.read_text().startswith("<svg") and "</svg>" in svg.read_text()
    files = sorted(ddir.glob("*.delp"))
    assert files and re.fullmatch(r"\d{4}-khep\d\.delp", files[0].name)
    for f in files[:3]:
        text = f.read_text()
        expected = dict(re.findall(r"^% expect: (choose\(\w+\)) => (\w+)$", text, re.M))
        reasoner = Reasoner(Program.from_files([f]))
        assert expected and {q: reasoner.query(q).status.value for q in expected} == expected
    again = invoke("simulate", "fig1c", "--svg", str(svg))
    assert again.exit_code == 2 and "--force" in again.output
    again = invoke("simulate", "fig1c", "--dump-dir", str(ddir))
    assert again.exit_code == 2 and "--force" in again.output
    assert invoke("simulate", "fig1c", "--dump-dir", str(ddir), "--svg", str(svg), "--force").exit_code == 0


def test_simulate_random_arena_json():
    d = json.loads(invoke("simulate", "--boxes", "5", "--robots", "2", "--seed", "3", "--json").output)
    assert d["scenario"] == "random-b5-r2-s3"
    assert sum(d["boxes"].values()) == 5
    assert set(d["robots"]) == {"khep1", "khep2"}


def test_simulate_step_bound_is_reported():
    r = invoke("simulate", "fig1b", "--max-steps", "20")
    assert r.exit_code == 0 and "step bound hit" in r.output and "boxes left" in r.output


def test_simulate_bad_rules_dir(tmp_path):
    r = invoke("simulate", "fig1a", "--rules", str(tmp_path))
    assert r.exit_code == 2 and "rules.delp" in r.output


def test_simulate_needs_a_scenario():
    r = invoke("simulate")
    assert r.exit_code == 2 and "SCENARIO" in r.output


def _expected(name: str) -> dict[str, str]:
    """The answers a paper program states in its header (programs/paper/, from the paper's Example 3)."""
    return _expected_in(Path(__file__).resolve().parents[2] / "programs" / "paper" / name)


def test_decide_gives_the_papers_example3_answers_with_and_without_modelling(tmp_path):
    # fig1c is the paper's Figure 1(c): khep1's answers are those of Example 3, alone (level 0) and
    # modelling khep2 (level 1), where khep2's choice of box2 makes choose(box2) NO for khep1
    r0 = invoke("arena", "decide", "fig1c", "--robot", "khep1", "--json", "--no-timing")
    assert r0.exit_code == 0, r0.output
    d0 = json.loads(r0.stdout)
    assert d0["answers"] == _expected("example3_khep1.delp")
    assert (d0["chosen"], d0["reason"], d0["modelled"]) == ("box2", "warranted", {})
    out = tmp_path / "khep1.delp"
    r1 = invoke("arena", "decide", "fig1c", "-r", "khep1", "--modelling-level", "1", "--json", "--no-timing", "--program", str(out))
    d1 = json.loads(r1.stdout)
    assert d1["answers"] == _expected("example3_khep1_modelling.delp")
    assert d1["modelled"] == {"khep2": ["box2"]}
    assert d1["chosen"] != "box2"
    # the program written answers the same when queried, and states those answers in its header
    from delp import Program, Reasoner

    r = Reasoner(Program.from_files([out]))
    assert {b: r.status(f"choose({b})").value for b in d1["answers"]} == d1["answers"]
    assert _expected_in(out) == d1["answers"]
    # and it is not overwritten
    again = invoke("arena", "decide", "fig1c", "-r", "khep1", "--program", str(out))
    assert again.exit_code == 2 and "not overwriting" in again.stderr


def _expected_in(path: Path) -> dict[str, str]:
    return {m[1]: m[2] for m in re.finditer(r"% expect: choose\((\w+)\) => (\w+)", path.read_text(encoding="utf-8"))}


def test_decide_text_shows_the_table_and_the_choice():
    r = invoke("arena", "decide", "fig1c", "--robot", "khep2", "--no-timing")
    assert r.exit_code == 0
    assert "khep2 decides at modelling level 0" in r.stdout
    assert "chosen: box2 (warranted)" in r.stdout and "reasoning time" not in r.stdout
    bad = invoke("arena", "decide", "fig1c", "--robot", "khep9")
    assert bad.exit_code == 2 and "no robot named 'khep9'" in bad.stderr
