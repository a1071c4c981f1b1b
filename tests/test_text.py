"""The text renderers (cli/text.py, cli/layout.py) through `query --explain` / `args`: wrapping, --why-not,
--lines, --derivation, pruned and full trees, ASCII, NO_COLOR, deep trees."""

from __future__ import annotations

import re

import pytest

from delp import Program, Reasoner
from delp.cli import present
from present_helpers import CLASSIC, PAPER, render, run
from present_helpers import names_defined as _names_defined


# --- wrapping -------------------------------------------------------------------------------------------
def test_long_rules_wrap_with_a_hanging_indent_and_keep_literals_whole():
    r = Reasoner(Program.from_files([PAPER / "example2.delp"]))
    (a,) = [x for x in r.arguments("pref(box2, box4)") if x.rules[0].label == "46"]
    for width in (60, 72, 90):
        text = render(present.argument_renderable(a, present.Namer()), width)
        lines = text.splitlines()
        assert all(len(l) <= width for l in lines)
        rule = [l for l in lines if "(46)" in l][0]
        body_at = rule.index("-< ") + 3
        cont = lines[lines.index(rule) + 1]
        if width >= 72:
            assert cont[:body_at].strip() == "" and cont[body_at] != " "  # hanging indent at the body
        else:  # too narrow to hang at the body: a fixed indent past the label
            start = rule.index("(46)")
            assert cont[: start + 6].strip() == "" and cont.strip()
        for l in lines:
            assert l.count("(") >= l.count(")") - 1  # no literal split across lines
    # the whole rule on one line when it fits
    text = render(present.argument_renderable(a, present.Namer()), 200)
    assert "(46) pref(box2, box4) -< self(khep1), nearer_than(box2, box4, khep1), nearer_than(box2, box4, store), smaller(box2, box4)" in text


def test_hanging_falls_back_on_narrow_widths():
    h = present.Hanging(present.words("a" * 10 + " " + "pref(box1, box3) " * 6), indent=2, hang=40, fallback=6)
    for width in (20, 30, 50, 80):
        lines = h.layout(width).plain.splitlines()
        assert all(len(l) <= width for l in lines), (width, lines)


@pytest.mark.parametrize("width", [40, 60, 80, 120])
def test_explain_output_fits_the_width(width):
    out = run(["query", PAPER / "example3_khep1_modelling.delp", "choose(box1)", "--why-not", "--lines", "--width", width])
    assert max(len(l) for l in out.splitlines()) <= width


def test_words_keep_literals_whole():
    assert [t for t, _ in present.words("at pref(box1, box3) (its sub-argument A9)")] == [
        "at ",
        "pref(box1, box3) ",
        "(its ",
        "sub-argument ",
        "A9)",
    ]


# --- --why-not -------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "program, query, criterion, expected",
    [
        ("concordance.delp", "a", "priorities", "not admitted to the line (concordance: its rules and those of the supporting arguments"),
        ("subargument_repetition.delp", "p", "priorities", "(sub-argument repetition: it is a sub-argument of an argument already in the line)"),
        ("blocking.delp", "p", "specificity", "(blocking after blocking: A3 is itself a blocking defeater, so only a proper defeater may answer it)"),
        ("birds.delp", "~flies(opus)", "specificity", "A2: counter-argument of A1 at ~flies(opus), not a defeater (the attacked sub-argument A1 itself is better by specificity)"),
    ],
)
def test_why_not_names_the_reason(program, query, criterion, expected):
    args = ["query", CLASSIC / program, query, "--why-not", "--criterion", criterion, "--width", "400"]
    out = run(args)
    assert expected in out
    assert "✗ " in out
    assert expected not in run(["query", CLASSIC / program, query, "--explain", "--criterion", criterion, "--width", "400"])


def test_why_not_without_engine_data_shows_the_acceptability_conditions():
    r = Reasoner(Program.from_files([CLASSIC / "blocking.delp"]))
    a = r.query("p", explain=True)
    text = render(present.group(present.explain_renderables(a, present.Namer(), why_not=True)), 300)
    assert "blocking after blocking" in text
    assert "not a defeater" not in text


# --- --lines, --derivation, --full ----------------------------------------------------------------------
def test_lines_one_per_row_like_figure_6():
    r = Reasoner(Program.from_files([PAPER / "example2.delp"]))
    a = r.query("choose(box1)", explain=True)
    out = run(["query", PAPER / "example2.delp", "choose(box1)", "--lines", "--width", "300"])  # --lines implies --explain
    rows = [l.strip() for l in out.splitlines() if re.match(r"^    A\d+ [△▲]", l)]
    assert len(rows) == sum(len(t.lines()) for t in a.trees)
    assert "A1 ▲ ⇠ " in out  # a blocking defeat is drawn dotted, as in the paper's Figure 6
    ascii_out = run(["query", PAPER / "example2.delp", "choose(box1)", "--lines", "--ascii", "--width", "300"])
    assert "A1 (D) <~ " in ascii_out


def test_derivation_shows_strict_rules_and_labelled_facts():
    out = run(["query", PAPER / "example1.delp", "choose(box1)", "--derivation", "--width", "200"])
    assert "uses, from the strict part:" in out
    assert "(20) smaller(box1, box3) <- small(box1), medium(box3)" in out
    assert "(6) small(box1)" in out and "(7) medium(box3)" in out


def test_full_and_pruned_are_labelled():
    pruned = run(["query", PAPER / "example2.delp", "choose(box1)", "--explain", "--width", "200"])
    full = run(["query", PAPER / "example2.delp", "choose(box1)", "--explain", "--full", "--width", "200"])
    assert "Dialectical trees (pruned:" in pruned and "(pruned)" in pruned
    assert "Dialectical trees (full):" in full and "(pruned)" not in full
    assert full.count("\n") > pruned.count("\n")


# --- terminal behaviour ----------------------------------------------------------------------------------
def test_no_color_is_respected():
    args = ["query", PAPER / "example1.delp", "choose(box1)", "--explain"]
    colour = run(args, env={"FORCE_COLOR": "1", "NO_COLOR": None, "TERM": "xterm-256color"})
    plain = run(args, env={"FORCE_COLOR": "1", "NO_COLOR": "1", "TERM": "xterm-256color"})
    sgr_colour = re.compile(r"\x1b\[[0-9;]*(?:3[0-7]|9[0-7]|38;[0-9;]+)m")
    assert sgr_colour.search(colour)
    assert not sgr_colour.search(plain)
    assert re.sub(r"\x1b\[[0-9;]*m", "", plain) == re.sub(r"\x1b\[[0-9;]*m", "", colour)


def test_ascii_output_when_the_terminal_cannot_encode_symbols():
    out = run(["query", PAPER / "example2.delp", "choose(box1)", "--why-not", "--lines"], charset="ascii")
    assert out.isascii() and "(U)" in out and "`-- " in out


def test_several_queries_share_names_and_are_separated():
    out = run(["query", PAPER / "example1.delp", "choose(box1)", "choose(box3)", "--explain", "--width", "200"])
    assert "\n\nchoose(box3): NO\n" in out
    first, second = out.split("\nchoose(box3): NO\n")
    # an argument explained in both answers keeps its name
    for name, lit in _names_defined(second).items():
        if name in _names_defined(first):
            assert _names_defined(first)[name] == lit


# --- args ------------------------------------------------------------------------------------------------
def test_args_lists_the_arguments_as_in_the_paper():
    out = run(["args", PAPER / "example2.delp", "pref(box2,box1)", "--width", "100"])
    assert out.startswith("Arguments for pref(box2, box1) (3):\n  A1 for pref(box2, box1):\n")
    assert "      (40) pref(box2, box1) -< nearer_than(box2, box1, store), ~smaller(box2, box1)\n" in out


def test_args_without_arguments():
    assert run(["args", CLASSIC / "birds.delp", "~flies(tweety)"]).strip() == "no argument for ~flies(tweety)"


def test_args_with_variables_lists_each_instance_with_arguments():
    out = run(["args", PAPER / "example1.delp", "pref(box1,X)", "--width", "120"])
    r = Reasoner(Program.from_files([PAPER / "example1.delp"]))
    for lit in r.instances("pref(box1, X)"):
        n = len(r.arguments(lit))
        assert (f"Arguments for {lit} ({n}):" in out) == (n > 0)
    assert "Arguments for pref(box1, box3) (3):" in out


def _chain(n: int) -> str:
    """p -< f0. ~p -< f0, f1. p -< f0, f1, f2. ...: each argument properly defeats the one before."""
    facts = [f"f{i}" for i in range(n)]
    rules = [f"{'p' if k % 2 else '~p'} -< {', '.join(facts[:k])}." for k in range(1, n + 1)]
    return " ".join(f + "." for f in facts) + "\n" + "\n".join(rules) + "\n"


@pytest.mark.parametrize("width", [40, 60, 100])
def test_deep_trees_are_continued_in_parts_to_fit_the_width(tmp_path, width):
    prog = tmp_path / "chain.delp"
    prog.write_text(_chain(10))
    out = run(["query", prog, "p", "--explain", "--width", width])
    assert max(len(l) for l in out.splitlines()) <= width
    r = Reasoner(Program.from_text(_chain(10)))
    ans = r.query("p", explain=True)
    nodes = sum(t.size() for t in ans.trees)
    deepest = max(len(l) for t in ans.trees for l in t.lines())
    parts = out.count("continued in part")
    assert (parts > 0) == (deepest - 1 > max(2, (width - 40) // 4))
    assert out.count("'s tree, part ") == parts
    # every node is drawn once, and the node where a part starts once more at the head of that part
    trees = out.split("Dialectical trees")[1]
    drawn = len(re.findall(r"A\d+ [△▲] ", trees))
    assert drawn == nodes + parts
