"""Arithmetic built-ins (issue 18): ``X is Expr``, ``=:=``, ``=\\=`` and the order comparisons on integer
expressions.  Expected answers are derived by hand from the definitions (docs/syntax.md, Arithmetic;
docs/semantics.md, Arithmetic), with the reasoning next to each."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings

from delp.cli.main import cli
from delp import BudgetExceeded, ContradictoryStrictPart, EvaluationError, Program, ProgramError, Reasoner
from delp.budget import Budget
from reference import ref_eval
from strategies import expressions

MODES = ("full", "demand", "auto")


def answers(text, queries, grounding="full", budget=None):
    r = Reasoner(Program.from_text(text), budget=budget, grounding=grounding)
    return {q: r.query(q).status.value for q in queries}


# --- evaluation -------------------------------------------------------------------------------------
@pytest.mark.parametrize("grounding", MODES)
@pytest.mark.parametrize(
    "expr, value",
    [
        ("2 + 3 * 4", 14),  # * (400) binds tighter than + (500)
        ("(2 + 3) * 4", 20),
        ("10 - 3 - 2", 5),  # left associative: (10 - 3) - 2
        ("7 // 2", 3),
        ("-7 // 2", -3),  # truncation towards zero (SWI-Prolog's toward_zero), not floor (-4)
        ("7 // -2", -3),
        ("-7 mod 2", 1),  # mod has the sign of the divisor: -7 = 2 * (-4) + 1
        ("7 mod -2", -1),  # 7 = (-2) * (-4) + (-1)
        ("abs(3 - 10)", 7),
        ("min(4, 9) + max(4, 9)", 13),
        ("-(2 + 3) * 2", -10),  # unary minus on the parenthesised sum, then * 2
        ("- 2 * 3", -6),
    ],
)
def test_is_evaluates_integer_expressions(expr, value, grounding):
    # v(Y) -< Y is E has one instance, v(value): Y occurs only in the head and is bound by is, so it does
    # not range over the Herbrand universe; v(value) has an argument and no counter-argument: YES.
    # v(value + 1) is not derived (UNKNOWN unless value + 1 is written somewhere; UNDECIDED then).
    text = f"v(Y) -< Y is {expr}."
    r = Reasoner(Program.from_text(text), grounding=grounding)
    assert r.query(f"v({value})").status.value == "YES"
    assert r.query(f"v({value + 1})").status.value in ("UNKNOWN", "UNDECIDED")
    assert [str(g.display.head) for g in r.full_ground().rules] == [f"v({value})"]


@pytest.mark.parametrize("grounding", MODES)
def test_comparisons_of_expressions(grounding):
    # n(1..4).  big(X) needs X * 2 > 5: X = 3, 4.  even(X) needs X mod 2 =:= 0: X = 2, 4.  odd(X) needs
    # X mod 2 =\= 0: X = 1, 3.  near(X) needs abs(X - 3) =< 1: X = 2, 3, 4.  small(X) is the plain
    # comparison of terms X < 2: X = 1.
    text = """n(1). n(2). n(3). n(4).
    big(X) -< n(X), X * 2 > 5.
    even(X) -< n(X), X mod 2 =:= 0.
    odd(X) -< n(X), X mod 2 =\\= 0.
    near(X) -< n(X), abs(X - 3) =< 1.
    small(X) -< n(X), X < 2."""
    want = {
        "big": {3, 4}, "even": {2, 4}, "odd": {1, 3}, "near": {2, 3, 4}, "small": {1},
    }
    got = answers(text, [f"{p}({i})" for p in want for i in range(1, 5)], grounding)
    for p, yes in want.items():
        for i in range(1, 5):
            assert got[f"{p}({i})"] == ("YES" if i in yes else "UNDECIDED"), (p, i)


@pytest.mark.parametrize("grounding", MODES)
def test_is_with_a_bound_variable_is_a_test(grounding):
    # Y is bound by q(X, Y) first: Y is X + 1 then tests it.  Only q(1, 2) passes (2 = 1 + 1; 3 != 2):
    # one ground rule, p(1) -< q(1, 2).  is on a symbol's left side fails (a is 1 is false, no error).
    text = "q(1, 2). q(1, 3). p(X) -< q(X, Y), Y is X + 1. s -< q(1, 2), a is 1."
    r = Reasoner(Program.from_text(text), grounding=grounding)
    assert r.query("p(1)").status.value == "YES"
    assert r.query("s").status.value == "UNDECIDED"
    assert sorted(str(g) for g in r.full_ground().rules) == ["p(1) -< q(1, 2), 2 is 1 + 1"]


@pytest.mark.parametrize("grounding", MODES)
def test_an_is_may_depend_on_a_later_is(grounding):
    # Written out of order: Z is Y * 2 needs Y, which Y is X + 1 binds; the grounders evaluate the is in
    # the order of their dependencies.  n(3): Y = 4, Z = 8: r(8).
    text = "n(3). r(Z) -< Z is Y * 2, n(X), Y is X + 1."
    assert answers(text, ["r(8)"], grounding) == {"r(8)": "YES"}


def test_plain_comparisons_keep_their_meaning_on_symbols():
    # X < 3 between plain terms is false on a symbol (as before arithmetic): p(a) has no rule instance.
    # With an operator the comparison reads integers: X + 0 < 3 on a is a type error.
    r = Reasoner(Program.from_text("q(a). q(1). p(X) -< q(X), X < 3."))
    assert r.query("p(1)").status.value == "YES"
    assert r.query("p(a)").status.value == "UNDECIDED"
    with pytest.raises(EvaluationError, match=r"`integer' expected, found `a'"):
        Reasoner(Program.from_text("q(a). p(X) -< q(X), X + 0 < 3."))


# --- errors -----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "text, variable",
    [
        ("p(X) -< X is Y + 1.", "Y"),
        ("p(X) -< q(X), Z is X + 1, Z < W * 2.", "W"),
        ("p(X) -< q(X), A is B + 1, B is A - 1.", "B"),  # a cycle: neither can be evaluated first
        ("p(X) -< X < Y + 1, q(Y).", "X"),
    ],
)
def test_a_variable_no_literal_binds_is_an_error_at_load_time(text, variable):
    with pytest.raises(ProgramError) as e:
        Program.from_text(text, source="t.delp")
    msg = str(e.value)
    assert msg.startswith("t.delp:1:1: error: the variable " + variable + " ")
    assert "p(X) -<" in msg  # the rule is named


def test_division_by_zero_names_the_rule_and_the_binding():
    text = "d(4, 0). d(6, 3).\nr(Q) -< d(N, D), Q is N // D."
    for grounding in MODES:
        with pytest.raises(EvaluationError) as e:
            Reasoner(Program.from_text(text, source="t.delp"), grounding=grounding).query("r(2)")
        msg = str(e.value)
        assert msg.startswith("t.delp:2:1: error: arithmetic: evaluation error: zero_divisor in Q is N // D")
        assert "with N = 4, D = 0" in msg and "r(Q) -< d(N, D), Q is N // D" in msg
        assert isinstance(e.value, ProgramError)


def test_type_error_names_the_binding():
    text = 'w("x y"). r(V) -< w(W), V is W * 2.'
    with pytest.raises(EvaluationError, match=r"type error: `integer' expected, found `\"x y\"' \(a string\)"):
        Reasoner(Program.from_text(text), grounding="full")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("p(X) -< q(X), X = Y + 1.", "compares terms"),
        ("p(X) -< q(X), r(X + 1).", "cannot be an arithmetic expression"),
        ("p(X) -< q(X), Y is foo(X).", "unknown arithmetic function foo/1"),
        ("p(X) -< q(X), X + 1 is 2.", "left side of is"),
        ("p(X) -< q(X), X + 1.", "is not a literal"),
    ],
)
def test_misplaced_expressions_are_program_errors(text, fragment):
    with pytest.raises(ProgramError, match=fragment):
        Program.from_text(text)


def test_cli_reports_arithmetic_errors_with_exit_1_and_no_traceback(tmp_path):
    f = tmp_path / "div.delp"
    f.write_text("d(1, 0). r(Q) -< d(N, D), Q is N mod D.\n")
    res = CliRunner().invoke(cli, ["query", str(f), "r(0)"])
    assert res.exit_code == 1
    assert "zero_divisor" in res.output and "Traceback" not in res.output
    g = tmp_path / "free.delp"
    g.write_text("p(X) -< X is Y + 1.\n")
    res = CliRunner().invoke(cli, ["check", str(g)])
    assert res.exit_code == 1 and "the variable Y" in res.output and "Traceback" not in res.output


# --- budgets: derived integers never make grounding loop --------------------------------------------
COUNT = "count(0). count(N1) -< count(N), N1 is N + 1."


@pytest.mark.parametrize("grounding", MODES)
def test_counting_without_bound_stops_at_the_rule_budget(grounding):
    # count(0), count(1), ... has no end: the instance budget stops it (auto grounding tries in full, then
    # grounds on demand, where the query count(3) calls count(_) and reaches every count(N) as well).
    with pytest.raises(BudgetExceeded) as e:
        Reasoner(Program.from_text(COUNT), budget=Budget(max_ground_rules=500), grounding=grounding).query("count(3)")
    assert e.value.what == "ground rule instances"


def test_counting_without_bound_stops_at_the_time_budget_too():
    with pytest.raises(BudgetExceeded) as e:
        Reasoner(Program.from_text(COUNT), budget=Budget(seconds=0.5), grounding="demand").query("count(3)")
    assert e.value.what == "seconds per query"


@pytest.mark.parametrize("grounding", MODES)
def test_cli_exit_3_on_counting_without_bound(tmp_path, grounding):
    f = tmp_path / "count.delp"
    f.write_text(COUNT + "\n")
    res = CliRunner().invoke(cli, ["query", str(f), "count(3)", "--grounding", grounding, "--max-ground-rules", "300"])
    assert res.exit_code == 3 and "budget exceeded: ground rule instances" in res.output


def test_products_that_grow_without_bound_stop_at_a_budget():
    # N * N squares the number of bits each round: the integer size budget stops it long before memory
    with pytest.raises(BudgetExceeded, match="bits in an integer"):
        Reasoner(Program.from_text("sq(2). sq(M) -< sq(N), M is N * N."), grounding="full")


# --- the language includes derived integers ---------------------------------------------------------
BOUNDED = "count(0). count(N1) -< count(N), N < 10, N1 is N + 1. far(N) -< count(N), N >= 7."


@pytest.mark.parametrize("grounding", MODES)
def test_derived_integers_are_in_the_language(grounding):
    # count(0..10) are derived (N < 10 stops at N = 9, N1 = 10); 7, 8, 9 are written nowhere in the
    # program (its integers are 0, 10, 1, 7), yet count(8) and far(8) are in the ground program: YES.
    # count(11) and far(5) have no derivation... count(11): 11 is not derived: UNKNOWN; far(5): 5 is derived
    # (count(5)) but far(5) and ~far(5) are in no derivation: UNKNOWN, as for any literal with an integer
    # the program does not write and F does not hold (docs/semantics.md, Arithmetic).  far(1): 1 is written
    # and far/1 is a predicate of the program: in the language, no argument: UNDECIDED.
    got = answers(BOUNDED, ["count(8)", "count(10)", "far(8)", "count(11)", "far(5)", "far(1)", "~far(9)"], grounding)
    assert got == {
        "count(8)": "YES", "count(10)": "YES", "far(8)": "YES", "count(11)": "UNKNOWN", "far(5)": "UNKNOWN",
        "far(1)": "UNDECIDED", "~far(9)": "NO",
    }


def test_derived_integers_print_as_written_and_with_their_values():
    r = Reasoner(Program.from_text(BOUNDED), grounding="full")
    shown = sorted(str(g) for g in r.full_ground().rules if str(g.display.head) == "count(3)")
    # the ground rule keeps every built-in as written, with the values substituted
    assert shown == ["count(3) -< count(2), 2 < 10, 3 is 2 + 1"]
    ans = r.query("count(3)", explain=True)
    assert ans.status.value == "YES"


# --- symmetry never moves an integer ---------------------------------------------------------------
def test_a_swap_of_integers_is_never_a_symmetry():
    # level(a, 1), level(b, 2): the renaming a <-> b, 1 <-> 2 maps the facts onto themselves, but it is
    # not a symmetry of the rules: M is N * 2, M > 3 holds for N = 2 only.  So p(b) is YES (4 > 3) and p(a)
    # UNDECIDED (2 > 3 is false: no argument).  A reasoner that read p(a)'s status off p(b)'s would say YES.
    text = "level(a, 1). level(b, 2). p(X) -< level(X, N), M is N * 2, M > 3."
    for grounding in MODES:
        r = Reasoner(Program.from_text(text), grounding=grounding)
        assert r.status("p(b)").value == "YES"
        assert r.status("p(a)").value == "UNDECIDED"
        assert r.symmetry.mapping(r.parse("level(a, 1)"), r.parse("level(b, 2)")) is None


# --- printing ---------------------------------------------------------------------------------------
def test_expressions_print_and_parse_back_equal():
    text = (
        "r(Z) -< n(X), Y is X - (1 - 2), Z is -(X * (Y + 1)) // 2 mod 3, abs(Z - X) =< max(1, min(X, -Y)),"
        " X =\\= Y, - X < 1, W is -(-1), W =:= 1."
    )
    p = Program.from_text(text)
    assert Program.from_text(str(p)) == p
    assert str(p.rules[0].body[1]) == "Y is X - (1 - 2)"
    assert str(p.rules[0].body[2]) == "Z is -(X * (Y + 1)) // 2 mod 3"


SOME = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SOME
@given(expressions(("X",)))
def test_expressions_print_and_parse_back_equal_at_random(expr):
    p = Program.from_text(f"v(Y) -< n(X), Y is {expr}.")
    assert Program.from_text(str(p)) == p


# --- agreement with the reference -------------------------------------------------------------------
@SOME
@given(expressions(("X",)))
def test_is_agrees_with_the_reference_evaluator(expr):
    # the engine's value of each expression at X = -3..3 is the reference's (tests/reference.py)
    text = "n(-3). n(-2). n(-1). n(0). n(1). n(2). n(3).\n" f"v(X, Y) -< n(X), Y is {expr}."
    r = Reasoner(Program.from_text(text), grounding="full")
    got = {(g.display.head.args[0].value, g.display.head.args[1].value) for g in r.gp.rules}
    assert got == {(x, ref_eval(expr, {"X": x})) for x in range(-3, 4)}


@pytest.mark.parametrize("grounding", MODES)
def test_the_consistency_check_follows_derived_integers(grounding):
    # Π: q(0), q(N1) <- q(N), N < 3, N1 is N + 1 derives q(1), q(2), q(3) (N = 2 is the last with N < 3).
    # With the fact ~q(3), Π derives q(3) and ~q(3): contradictory, refused.  With ~q(4) it is not
    # (q(4) would need N = 3, and 3 < 3 is false): ~q(4) is then a fact, YES, and q(3) YES.
    rules = "q(0). q(N1) <- q(N), N < 3, N1 is N + 1."
    with pytest.raises(ContradictoryStrictPart):
        Reasoner(Program.from_text(rules + " ~q(3)."), grounding=grounding)
    assert answers(rules + " ~q(4).", ["~q(4)", "q(3)"], grounding) == {"~q(4)": "YES", "q(3)": "YES"}


def test_after_an_evaluation_error_on_demand_the_reasoner_answers_other_queries():
    # on demand, r(0)'s cone reaches Q is 1 mod 0: an error for that query; ok's cone does not: YES
    r = Reasoner(Program.from_text("d(1, 0). r(Q) -< d(N, D), Q is N mod D. ok."), grounding="demand")
    with pytest.raises(EvaluationError):
        r.query("r(0)")
    assert r.query("ok").status.value == "YES"
    with pytest.raises(EvaluationError):  # and the same error again, not a half-built cone
        r.query("r(0)")


def test_full_and_demand_grounding_explain_arithmetic_alike():
    # the golden program's explanations (ground rules with their built-ins as written, values put in)
    # are the same text whichever grounding built them
    f = str(Path(__file__).resolve().parent.parent / "programs" / "classic" / "robots_battery.delp")
    queries = ["choose(r2)", "~choose(r3)", "need(r3, 60)", "low(r3)"]
    out = {
        g: CliRunner().invoke(cli, ["query", f, *queries, "--explain", "--grounding", g]).output for g in ("full", "demand")
    }
    assert out["full"] == out["demand"]
    assert "~choose(r3) -< battery(r3, 35), dist(r3, box1, 300), 60 is 2 * 300 // 10," in out["full"]


def test_a_query_with_variables_lists_the_derived_integers():
    # count(0) and count(N + 1) while N < 5: count(0..5) have arguments (YES), 2, 3 and 4 made by `is`
    # (derived integers are in the language as derived); of the instances over the written constants
    # 0, 5, 1 and a, only count(a) has no argument on either side
    from delp import Program, Reasoner

    for grounding in ("full", "demand"):
        r = Reasoner(Program.from_text("count(0). count(N1) -< count(N), N < 5, N1 is N + 1. k(a)."), grounding=grounding)
        listed, others, status = r.instances_with_arguments("count(X)")
        assert [str(l) for l in listed] == [f"count({i})" for i in range(6)]
        assert (others, status.value) == (1, "UNDECIDED")
        assert all(r.status(l).value == "YES" for l in listed)
