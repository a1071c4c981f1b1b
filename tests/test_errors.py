"""delp/errors.py: what a user reads when something is wrong, and the exit code that goes with it.

The contract (DEVELOPERS.md, README): file:line:column, what was expected, a hint, a non-zero exit code —
1 for a bad program, query or file, 3 when a budget is exceeded — and never a partial answer.
"""

from __future__ import annotations

import pytest

from delp import BudgetExceeded, ContradictoryStrictPart, DelpError, Program, Reasoner
from delp.errors import DelpSyntaxError, ProgramError, QueryError
from delp.terms import Position


def test_every_error_is_a_delp_error_with_its_exit_code():
    for cls in (DelpSyntaxError, ProgramError, ContradictoryStrictPart, QueryError, BudgetExceeded):
        assert issubclass(cls, DelpError)
    assert DelpError.exit_code == 1 and DelpSyntaxError.exit_code == 1 and BudgetExceeded.exit_code == 3


def test_a_syntax_error_shows_where_the_line_a_caret_what_was_expected_and_a_hint():
    e = DelpSyntaxError("unexpected '.'", Position("f.delp", 3, 7), "p(a) -.", ["'<-'", "'-<'"], "a rule is 'head -< body.'")
    assert str(e).splitlines() == [
        "f.delp:3:7: error: unexpected '.'",
        "    p(a) -.",
        "          ^",  # under column 7
        "expected: '<-', '-<'",
        "hint: a rule is 'head -< body.'",
    ]


def test_the_caret_stays_under_its_column_when_the_line_has_tabs():
    # a tab is shown as one space, so that column n (counted in characters, as lark does) is n - 1
    # characters in: in "\tp q." column 4 is the 'q'
    e = DelpSyntaxError("unexpected name 'q'", Position("f.delp", 1, 4), "\tp q.")
    shown, caret = str(e).splitlines()[1:3]
    assert shown[caret.index("^")] == "q"


def test_a_syntax_error_from_the_parser_has_position_expected_and_hint():
    with pytest.raises(DelpSyntaxError) as e:
        Program.from_text("p(a) -< q(b)\nr(c).", source="f.delp")
    err = e.value
    # the '.' ending line 1 is missing: the parser stops at r on line 2
    assert (err.position.source, err.position.line, err.position.column) == ("f.delp", 2, 1)
    assert "'.'" in err.expected
    assert err.hint == "is the '.' missing at the end of the previous clause?"


def test_a_program_error_has_position_and_hint():
    e = ProgramError("unknown built-in", Position("f.delp", 2, 5), "the built-ins are diff, =, !=, <, =<, >, >=")
    assert str(e) == "f.delp:2:5: error: unknown built-in\nhint: the built-ins are diff, =, !=, <, =<, >, >="
    assert str(ProgramError("no position")) == "error: no position"


def test_a_contradictory_strict_part_explains_itself_only_when_read():
    calls = []

    def explain() -> str:
        calls.append(1)
        return "Π derives both p and ~p"

    e = ContradictoryStrictPart(explain)
    assert calls == []  # catching the error costs no explanation (the arena drops a box this way)
    assert str(e) == "Π derives both p and ~p" and str(e) == "Π derives both p and ~p"
    assert calls == [1]  # worked out once


def test_loading_a_contradictory_program_raises_with_both_derivations():
    with pytest.raises(ContradictoryStrictPart) as e:
        Reasoner(Program.from_text("a. p <- a. ~p <- a."))
    lines = str(e.value).splitlines()
    assert lines[0].endswith("it derives both p and ~p")
    # each side's strict derivation, step by step, with where each fact and rule was written
    assert "    p <- a  (strict rule, <string>:1:4)" in lines
    assert "    ~p <- a  (strict rule, <string>:1:12)" in lines
    assert lines[-1].startswith("hint: ")


def test_a_budget_error_names_the_budget_its_limit_and_what_to_do():
    e = BudgetExceeded("tree nodes in one query", 1000, "raise --max-tree-nodes")
    assert (e.what, e.limit, e.exit_code) == ("tree nodes in one query", 1000, 3)
    assert str(e) == "budget exceeded: tree nodes in one query (limit 1,000)\nhint: raise --max-tree-nodes"
