"""Laws that hold for every program (hypothesis)."""

from __future__ import annotations


import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from delp import ContradictoryStrictPart, Program, Reasoner, Status
from strategies import all_literals, arith_programs, clauses

SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# every law below holds with default negation too: run over programs without `not` and with it
NAF = pytest.mark.parametrize("naf", [False, True], ids=["plain", "naf"])


def build(cls):
    try:
        return Reasoner(Program.from_text("\n".join(cls)))
    except ContradictoryStrictPart:
        assume(False)


def answers(r: Reasoner, full=False):
    return {l: r.query(l, full=full).status for l in all_literals()}


@NAF
@SETTINGS
@given(data=st.data())
def test_a_literal_and_its_complement_are_never_both_warranted(naf, data):
    cls = data.draw(clauses(naf=naf))
    r = build(cls)
    ans = answers(r)
    for l in all_literals():
        if ans[l] is Status.YES:
            comp = l[1:] if l.startswith("~") else "~" + l
            assert ans[comp] is Status.NO


@NAF
@SETTINGS
@given(data=st.data())
def test_each_warranted_literal_is_consistent_with_pi(naf, data):
    cls = data.draw(clauses(naf=naf))
    # A warranted literal has an argument A with Π ∪ A non-contradictory (Def. 3.1), so Π ∪ {h} is
    # non-contradictory.  (Jointly, the warranted literals need not be: programs/classic/
    # indirect_consistency.delp is a counterexample the definitions allow.)
    r = build(cls)
    for l, a in answers(r).items():
        if a is Status.YES:
            lid = r.gp.find(r.parse(l))
            assert r.closure.is_consistent(r.closure.extend([lid]))


@NAF
@SETTINGS
@given(data=st.data())
def test_pruned_answers_equal_full_tree_answers(naf, data):
    cls = data.draw(clauses(naf=naf))
    r = build(cls)
    assert answers(r) == answers(r, full=True)
    for l in all_literals():
        a = r.query(l, explain=True)
        b = r.query(l, explain=True, full=True)
        assert [t.mark for t in a.trees] == [t.mark for t in b.trees]


@NAF
@SETTINGS
@given(data=st.data(), rnd=st.randoms(use_true_random=False))
def test_answers_do_not_depend_on_the_order_of_rules_or_body_literals(naf, data, rnd):
    cls = data.draw(clauses(naf=naf))
    r1 = build(cls)
    shuffled = list(cls)
    rnd.shuffle(shuffled)
    permuted = []
    for c in shuffled:
        for arrow in (" <- ", " -< "):
            if arrow in c:
                head, body = c[:-1].split(arrow)
                parts = body.split(", ")
                rnd.shuffle(parts)
                c = head + arrow + ", ".join(parts) + "."
                break
        permuted.append(c)
    r2 = build(permuted)
    assert answers(r1) == answers(r2)


@NAF
@SETTINGS
@given(data=st.data())
def test_print_then_parse_is_the_identity(naf, data):
    cls = data.draw(clauses(naf=naf))
    p = Program.from_text("\n".join(cls))
    assert Program.from_text(str(p)) == p


@SETTINGS
@given(arith_programs())
def test_print_then_parse_is_the_identity_with_arithmetic(prog):
    p = Program.from_text(prog[0])
    assert Program.from_text(str(p)) == p
