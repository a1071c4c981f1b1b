"""delp.consistency: the check that Π is non-contradictory, without a ground program.

Its strict consequences must be exactly those of the ground strict part (`delp.grounding.ground` with
``strict_only``, closed by `delp.closure.Closure`), on the paper's programs and on random ones; and it must
report a contradiction exactly when that closure holds a complementary pair.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from delp import BudgetExceeded, Program
from delp.closure import Closure
from delp.consistency import consequences, contradictory
from delp.grounding import _key, ground
from helpers import PROGRAMS
from strategies import clauses, renamable_programs, unary_programs


def by_grounding(program: Program) -> tuple[set, bool]:
    gp = ground(program, strict_only=True)
    closure = Closure(gp)
    lits = {(_key(gp.lit(i)), tuple(a.value for a in gp.lit(i).args)) for i in closure.base}
    return lits, closure.contradiction() is not None


def flat(known: dict) -> set:
    return {(k, a) for k, args in known.items() for a in args}


ALL = sorted(PROGRAMS.glob("*/*.delp")) + [Path(__file__).parent / "data" / "arena16_level1.delp"]


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.name)
def test_the_strict_consequences_are_those_of_the_ground_strict_part(path):
    program = Program.from_files([path])
    want, clash = by_grounding(program)
    known, got_clash = consequences(program, stop=False)
    assert flat(known) == want
    assert got_clash is clash is contradictory(program)


def test_a_contradiction_through_strict_rules_over_the_universe():
    # ~p(X) <- q holds for every constant X (X is bound by no body literal), so with p(b) Π derives p(b)
    # and ~p(b); built-ins are tested on the bound values: r(X) <- s(X), X != a derives r(b) only
    assert contradictory(Program.from_text("q. p(b). s(a). s(b). ~p(X) <- q."))
    assert not contradictory(Program.from_text("q. p(b). s(a). ~p(X) <- q, X != b."))
    known, _ = consequences(Program.from_text("s(a). s(b). r(X) <- s(X), X != a."))
    assert known[("r", 1, False)] == {("b",)}


def test_the_budget_fails_loudly():
    facts = " ".join(f"n({i})." for i in range(30))
    with pytest.raises(BudgetExceeded, match="ground rule instances"):
        contradictory(Program.from_text(facts + " pair(X, Y) <- n(X), n(Y)."), max_rules=100)


RANDOM_PROGRAMS = st.one_of(
    clauses().map(" ".join),  # propositional
    unary_programs().map(lambda case: case[0]),  # over integer constants
    renamable_programs().map(lambda case: case[0]),  # two variables, built-ins, symbols
)


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(RANDOM_PROGRAMS)
def test_agrees_with_grounding_on_random_programs(text):
    program = Program.from_text(text)
    want, clash = by_grounding(program)
    known, got = consequences(program, stop=False)
    assert (flat(known), got) == (want, clash)
