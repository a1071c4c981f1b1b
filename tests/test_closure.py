"""delp.closure: strict closure from the facts, incremental extension, consistency."""

import pytest

from delp import ContradictoryStrictPart, Program, Reasoner
from delp.closure import Closure
from delp.grounding import ground
from delp.terms import Literal, Const


def setup(text):
    gp = ground(Program.from_text(text))
    return gp, Closure(gp, gp.facts)


def lit(gp, s, *args, neg=False):
    return gp.find(Literal(s, tuple(Const(a) for a in args), neg))


def test_base_is_the_strict_closure_of_the_facts():
    gp, c = setup("far(b, k). ~near(X, O) <- far(X, O). p <- ~near(b, k).")
    assert {str(gp.lit(x)) for x in c.base} == {"far(b, k)", "~near(b, k)", "p"}


def test_extend_with_literals_and_defeasible_rules():
    gp, c = setup("a. c <- b, a. b -< a. d <- c.")
    (rb,) = [r.id for r in gp.rules if r.is_defeasible]
    assert c.extend(()) == frozenset()
    new = c.extend((), (rb,))
    assert {str(gp.lit(x)) for x in new} == {"b", "c", "d"}
    assert {str(gp.lit(x)) for x in c.extend((lit(gp, "b"),))} == {"b", "c", "d"}


def test_consistency():
    gp, c = setup("a. ~c <- b. b -< a. c -< a.")
    rb, rc = sorted(r.id for r in gp.rules if r.is_defeasible)
    assert c.is_consistent(c.extend((), (rb,)))
    assert not c.is_consistent(c.extend((), (rb, rc)))


def test_long_chains_do_not_recurse():
    n = 20_000
    text = "p0.\n" + "\n".join(f"p{i + 1} <- p{i}." for i in range(n))
    gp, c = setup(text)
    assert len(c.base) == n + 1


def test_contradictory_strict_part_is_reported_with_derivations():
    with pytest.raises(ContradictoryStrictPart) as e:
        Reasoner(Program.from_text("near(b, k).\nfar(b, k).\n~near(X, O) <- far(X, O).\n"))
    msg = str(e.value)
    assert "derives both near(b, k) and ~near(b, k)" in msg
    assert "~near(b, k) <- far(b, k)" in msg and "<string>:3:1" in msg
    assert "far(b, k)  (fact, <string>:2:1)" in msg


# --- goal-directed derivation (Closure.derives) -------------------------------------------------------
from hypothesis import HealthCheck, assume, given, settings, strategies as st

ATOMS = "abcd"


@st.composite
def strict_programs(draw):
    """Random propositional programs: facts, strict rules and defeasible rules over a few atoms (either
    sign); extra literals drawn from the rule bodies and a goal drawn from the rule heads."""
    def literal():
        return draw(st.sampled_from(["", "~"])) + draw(st.sampled_from(ATOMS))

    lines = [f"{literal()}." for _ in range(draw(st.integers(0, 2)))]
    heads, bodies = [], []
    for _ in range(draw(st.integers(1, 10))):
        head, body = literal(), [literal() for _ in range(draw(st.integers(1, 3)))]
        heads.append(head)
        bodies.extend(body)
        arrow = draw(st.sampled_from(["<-", "<-", "-<"]))
        lines.append(f"{head} {arrow} {', '.join(body)}.")
    extra = draw(st.lists(st.sampled_from(bodies), max_size=6))
    return " ".join(lines), extra, draw(st.sampled_from(heads))


@settings(max_examples=150, deadline=None)
@given(strict_programs(), st.booleans(), st.booleans(), st.data())
def test_derives_agrees_with_the_closure(case, with_facts, with_drules, data):
    """`derives(goal, lits, drules, relevant)` is `goal in base ∪ extend(lits, drules)`, whenever
    ``relevant`` holds every literal from which the rules may lead to the goal (here: every literal, and
    the backward closure over the strict and the given rules)."""
    text, extra, goal = case
    gp = ground(Program.from_text(text))
    c = Closure(gp, None if with_facts else ())
    ids = {str(gp.lit(i)): i for i in range(len(gp.literals))}
    assume(ids)
    if goal not in ids:  # a head whose rules never fire is not in the ground program: take one that is
        goal = data.draw(st.sampled_from(sorted(ids)))
    g = ids[goal]
    lits = [ids[x] for x in extra if x in ids]
    drules = [r.id for r in gp.rules if r.is_defeasible] if with_drules else []
    expected = g in c.base or g in c.extend(lits, drules)
    assert c.derives(g, lits, drules, frozenset(range(len(gp.literals)))) == expected
    # the backward closure from the goal, through strict rules and the given defeasible rules
    by_head: dict[int, list] = {}
    for r in gp.rules:
        if not r.is_defeasible or r.id in drules:
            by_head.setdefault(r.head, []).append(r)
    seen, todo = {g}, [g]
    while todo:
        for r in by_head.get(todo.pop(), ()):
            for b in r.body:
                if b not in seen:
                    seen.add(b)
                    todo.append(b)
    assert c.derives(g, lits, drules, frozenset(seen)) == expected


def test_derives_chains_through_rules_with_several_premises_and_stops_at_the_goal():
    gp = ground(Program.from_text("a. b. e. c <- a, b. d <- c, e. f <- d. x -< d."))
    c = Closure(gp, ())  # Π_G: an empty base, as in specificity
    a, b, d, e, x = (lit(gp, n) for n in "abdex")
    everything = frozenset(range(len(gp.literals)))
    (rx,) = [r.id for r in gp.rules if r.is_defeasible]
    assert c.derives(d, (a, b, e), (), everything)
    assert not c.derives(d, (a, b), (), everything)  # e is missing
    assert c.derives(x, (a, b, e), (rx,), everything)
    assert not c.derives(x, (a, b, e), (), everything)  # only through the defeasible rule
    # confined to the relevant literals: without e among them, d is out of reach
    assert not c.derives(d, (a, b, e), (), everything - {e})


# --- incremental concordance (Closure.consistent_union) ----------------------------------------------
# the assumptions below keep the programs and rule sets the law is about; most draws meet them, but some
# seeds start with a run of rejected ones
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(strict_programs(), st.data())
def test_consistent_union_agrees_with_the_closure_of_the_union(case, data):
    """For two sets of defeasible rules S and A that each fire from Π (as the rules of a line's side and
    of an argument do), base ∪ closure(S) ∪ closure(A), closed again under the strict rules, is
    contradictory exactly when the closure of S ∪ A is: `consistent_union` checks it from A's side only."""
    text, _extra, _goal = case
    gp = ground(Program.from_text(text))
    c = Closure(gp, None)
    assume(c.contradiction() is None)
    drules = [r.id for r in gp.rules if r.is_defeasible]

    def fires(rs):  # every rule of rs fires from the base with rs (so each is a derivation)
        got = c.base | c.extend((), rs)
        return all(all(b in got for b in gp.rules[r].body) for r in rs)

    s = data.draw(st.lists(st.sampled_from(drules), unique=True) if drules else st.just([]))
    a = data.draw(st.lists(st.sampled_from(drules), unique=True) if drules else st.just([]))
    assume(fires(s) and fires(a))
    closed_s, closed_a = c.extend((), s), c.extend((), a)
    assume(c.is_consistent(closed_s) and c.is_consistent(closed_a))
    assert c.consistent_union(closed_s, closed_a) == c.is_consistent(c.extend((), set(s) | set(a)))


def test_consistent_union_finds_a_contradiction_through_a_rule_with_premises_on_both_sides():
    gp = ground(Program.from_text("a. p -< a. q -< a. ~r <- a. r <- p, q."))
    c = Closure(gp, None)
    rp, rq = sorted(r.id for r in gp.rules if r.is_defeasible)
    # neither side alone derives r; together p and q fire r <- p, q, against the strict ~r
    assert c.consistent_union(c.extend((), (rp,)), frozenset()) and c.consistent_union(frozenset(), c.extend((), (rq,)))
    assert not c.consistent_union(c.extend((), (rp,)), c.extend((), (rq,)))
