"""`delp query --context`: contextual queries on the command line (delp.context; docs/cli.md)."""

from __future__ import annotations

import json

from click.testing import CliRunner

from delp import Program, Reasoner
from delp.cli.main import cli
from helpers import PROGRAMS

K1 = str(PROGRAMS / "paper" / "example3_khep1.delp")
K2 = str(PROGRAMS / "paper" / "example3_khep2.delp")
SWAP = ["--context", "- self(khep1).", "--context", "+ self(khep2)."]


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


def test_the_papers_p32_as_a_context_gives_khep2s_answers():
    # P3.2 is Π3.1 − {self(khep1)} ∪ {self(khep2)}: the same answers as khep2's own program
    got = run("query", K1, "choose(X)", *SWAP)
    want = run("query", K2, "choose(X)")
    assert got.exit_code == 0 and want.exit_code == 0
    assert got.output == want.output
    assert got.output != run("query", K1, "choose(X)").output  # the context changed something


def test_sets_apply_in_order():
    # adding then leaving out self(khep2) is no change; leaving out then adding self(khep1) neither
    plain = run("query", K1, "choose(X)").output
    there_and_back = run("query", K1, "choose(X)", "--context", "+ self(khep2).", "--context", "- self(khep2).")
    assert there_and_back.exit_code == 0 and there_and_back.output == plain
    back = run("query", K1, "choose(X)", "--context", "- self(khep1).", "--context", "+ self(khep1).")
    assert back.exit_code == 0 and back.output == plain


def test_json_has_a_context_object_only_with_context():
    plain = json.loads(run("query", K1, "choose(box1)", "--json").output)
    assert "context" not in plain
    doc = json.loads(run("query", K1, "choose(box1)", "--json", "--context", "- self(khep1). self(khep9).",
                         "--context", "+ self(khep2).").output)
    assert doc["context"] == {
        "added": ["self(khep2)."],
        "left_out": ["@74 self(khep1)."],
        "ignored": [{"clause": "self(khep9).", "reason": "not a fact of the program"}],
    }
    assert list(doc) == ["schema", "results", "context", "arguments"]
    r = Reasoner(Program.from_files([K2]))
    assert doc["results"][0]["answer"] == r.query("choose(box1)").status.value


def test_the_json_without_context_is_unchanged_by_an_empty_context_list():
    a = run("query", K1, "choose(X)", "--json", "--explain")
    b = run("query", K1, "choose(X)", "--json", "--explain", "--context", "* self(khep1).")
    # a '*' set whose only fact is already there adds nothing; the answers are the same
    assert json.loads(a.output)["results"] == json.loads(b.output)["results"]
    assert json.loads(b.output)["context"]["ignored"] == [{"clause": "self(khep1).", "reason": "already a fact"}]


def test_explain_shows_the_context_and_stats_print_its_summary_to_stderr():
    r = run("query", K1, "choose(box1)", "--explain", *SWAP)
    assert r.exit_code == 0
    lines = r.output.splitlines()
    assert lines[:3] == ["context: added 1, left out 1, ignored 0", "  added: self(khep2).", "  left out: @74 self(khep1)."]
    plain = CliRunner().invoke(cli, ["query", K1, "choose(box1)", "--stats", *SWAP])
    assert plain.stdout == run("query", K2, "choose(box1)").output  # nothing more on standard output
    assert "context: added 1, left out 1, ignored 0" in plain.stderr.splitlines()


def test_dot_works_under_a_context():
    got = run("query", K1, "choose(box1)", "--format", "dot", *SWAP)
    want = run("query", K2, "choose(box1)", "--format", "dot")
    assert got.exit_code == 0 and got.output == want.output


def test_errors_exit_1_with_their_position_and_no_traceback():
    cases = [
        ("+ self(khep2). ~self(khep2).", "<context 1>:1:16: ", "both self(khep2) and ~self(khep2)"),
        ("+ self(khep2", "<context 1>:1:13: ", "unexpected end of input"),
        ("+ a <- b.", "<context 1>:1:3: ", "not strict rules"),
        ("+ #include \"x.delp\".", "<context 1>:", "include"),
        ("? a.", "", "unknown context operator"),
    ]
    for spec, where, what in cases:
        r = CliRunner().invoke(cli, ["query", K1, "choose(box1)", "--context", "+ self(khep3).", "--context", spec])
        assert r.exit_code == 1, (spec, r.output)
        msg = r.stderr
        assert "Traceback" not in msg
        assert (where.replace("1>", "2>") if where else "") in msg and what in msg, (spec, msg)
