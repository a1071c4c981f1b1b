"""delp.demand: demand-driven grounding gives the answers — and the very same explanations — as grounding
the whole program (`delp.grounding`), whatever was asked before.

Why the answers must agree: the module docstring of delp/demand.py argues that every computation about a
demanded literal sees exactly the rules the full ground program gives it.  Why the explanations must
agree too: arguments, disagreeing literals and derivations are listed in a canonical order (by rule and
literal, not by the order of grounding), so nothing visible depends on how the program was grounded.
"""

from __future__ import annotations

import math

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from delp import Budget, BudgetExceeded, Program, Reasoner
from delp.answers import Answer, TreeNode
from helpers import PROGRAMS

CONSTS = ["a", "b", "c"]
PREDS = {"p": 1, "q": 2, "r": 1, "s": 2}
VARS = ["X", "Y", "Z"]


@st.composite
def fo_literal(draw, ground: bool = False):
    pred = draw(st.sampled_from(sorted(PREDS)))
    terms = [draw(st.sampled_from(CONSTS if ground else VARS + CONSTS[:1])) for _ in range(PREDS[pred])]
    neg = "~" if draw(st.booleans()) else ""
    return f"{neg}{pred}({', '.join(terms)})"


@st.composite
def fo_program(draw):
    """First-order programs over p/1, q/2, r/1, s/2: ground facts, strict and defeasible rules whose
    variables may occur only in the head (they then range over every constant), and diff/2."""
    out = set()
    for _ in range(draw(st.integers(1, 4))):
        out.add(f"{draw(fo_literal(ground=True))}.")
    for _ in range(draw(st.integers(0, 3))):
        body = draw(st.lists(fo_literal(), min_size=1, max_size=2, unique=True))
        out.add(f"{draw(fo_literal())} <- {', '.join(body)}.")
    for _ in range(draw(st.integers(1, 6))):
        body = draw(st.lists(fo_literal(), min_size=0, max_size=2, unique=True))
        if body and draw(st.booleans()):
            body.append("diff(X, Y)")
        out.add(f"{draw(fo_literal())} -< {', '.join(body) if body else 'true'}.")
    return "\n".join(sorted(out))


def queries() -> list[str]:
    out = []
    for pred, n in sorted(PREDS.items()):
        if n == 1:
            out += [f"{pred}({c})" for c in CONSTS]
        else:
            out += [f"{pred}({c}, {d})" for c in CONSTS for d in CONSTS]
    return out + ["~" + q for q in out]


def canonical(ans: Answer) -> tuple:
    """An answer as plain data: status, arguments (rule texts in order) and trees, without engine ids."""

    def arg(a):
        return None if a is None else (str(a.conclusion), tuple(str(r) for r in a.rules))

    def tree(n: TreeNode):
        return (
            arg(n.argument),
            n.mark.value,
            n.kind.value if n.kind else None,
            arg(n.attacked),
            tuple(tree(c) for c in n.children),
            tuple((arg(x), k.value, arg(s), why.value) for x, k, s, why in n.rejected),
            n.pruned,
        )

    return (
        ans.status.value,
        tuple(arg(a) for a in ans.arguments),
        tuple(arg(a) for a in ans.complement_arguments),
        arg(ans.warranting),
        tuple(tree(t) for t in ans.trees),
    )


# count budgets only (a wall-clock limit would make examples flaky): a random program whose arguments
# explode is left out (`assume`), as a budget may trip after some queries and not after others
BUDGET = Budget(max_candidates=100_000, max_tree_nodes=100_000, max_arguments=20_000, seconds=math.inf)


def answers(text: str, grounding: str, qs: list[str]) -> list[tuple]:
    try:
        r = Reasoner(Program.from_text(text), grounding=grounding, budget=BUDGET)
    except BudgetExceeded:
        assume(False)
    except Exception as e:  # both modes must refuse the same programs (contradictory Π)
        return [("error", type(e).__name__, str(e))]
    try:
        return [canonical(r.query(q, explain=True)) for q in qs]
    except BudgetExceeded:
        assume(False)
        raise  # not reached


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(fo_program())
def test_demand_and_full_grounding_explain_alike(text):
    qs = queries()
    assert answers(text, "demand", qs) == answers(text, "full", qs)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(fo_program(), st.randoms(use_true_random=False))
def test_an_answer_does_not_depend_on_the_queries_before_it(text, rnd):
    # each query alone, on a fresh reasoner, against the same queries asked in a random order
    qs = queries()
    alone = {q: answers(text, "demand", [q])[0] for q in qs}
    shuffled = qs[:]
    rnd.shuffle(shuffled)
    asked = answers(text, "demand", shuffled)
    if asked[0][0] == "error":  # Π is contradictory: every fresh reasoner refuses the program alike
        assert all(alone[q] == asked[0] for q in qs)
        return
    assert dict(zip(shuffled, asked)) == alone


def test_paper_programs_explain_alike_in_both_modes():
    for path in sorted((PROGRAMS / "paper").glob("example*.delp")):
        prog = Program.from_files([path])
        qs = [f"choose(box{i})" for i in range(1, 6)]
        got = [canonical(Reasoner(prog, grounding="demand").query(q, explain=True, full=True)) for q in qs]
        want = [canonical(Reasoner(prog, grounding="full").query(q, explain=True, full=True)) for q in qs]
        assert got == want, path.name


def test_head_only_variables_take_the_value_the_query_gives():
    # rule (31)'s shape: O occurs only in the head.  Full grounding ranges O over every constant (5 here);
    # a query about one O grounds the rule for that O alone (its complement's rule likewise).
    text = "box(b1). box(b2). robot(k1). robot(k2). store(s). ~near(X, Y, O) -< box(X), box(Y)."
    r = Reasoner(Program.from_text(text), grounding="demand")
    assert r.query("~near(b1, b2, k1)").status.value == "YES"
    heads = {str(g.display.head) for g in r.gp.rules}
    assert heads == {"~near(b1, b2, k1)"}
    full = Reasoner(Program.from_text(text), grounding="full")
    assert len(full.gp.rules) == 2 * 2 * 5


def test_a_contradictory_strict_part_is_reported_even_if_no_query_reaches_it():
    # Π derives t and ~t; the query is about something else entirely, but Π must be non-contradictory
    import pytest

    from delp.errors import ContradictoryStrictPart

    with pytest.raises(ContradictoryStrictPart, match="~t"):
        Reasoner(Program.from_text("a. t <- a. ~t <- a. p -< true."))


def test_growth_keeps_earlier_answers():
    # a later query grows the ground program; asking the first query again gives the same answer object
    r = Reasoner(Program.from_files([PROGRAMS / "paper" / "example2.delp"]), grounding="demand")
    first = canonical(r.query("choose(box1)", explain=True))
    n = len(r.gp.rules)
    r.query("choose(box2)")
    assert len(r.gp.rules) > n
    assert canonical(r.query("choose(box1)", explain=True)) == first


def test_argument_rules_are_listed_in_the_same_order_in_both_groundings():
    # Found by the property test above: an argument's rules are listed top-down along its derivation, and
    # the derivation took the strict rules for a literal in the order they were grounded — which differs
    # between demand-driven and whole grounding — so ~s(a, c) -< q(a, a) and ~r(c) -< true swapped places.
    text = (
        "p(a) -< ~s(X, Z), r(Y).\nq(X, X) -< q(Z, Y), diff(X, Y).\nq(X, X) <- ~s(a, Z), ~s(a, X).\n"
        "r(a) -< ~r(Z), q(Z, Z).\ns(Z, Y) -< true.\n~q(b, c).\n~r(Z) -< true.\n~r(b).\n~s(Y, X) -< q(Z, Y).\n"
        "~s(a, a) <- s(X, Z)."
    )
    assert answers(text, "demand", ["p(a)"]) == answers(text, "full", ["p(a)"])


def test_consequences_of_pi_are_not_followed_forwards():
    # small(b1) is a fact: following it forwards through same_size(X, Y) <- small(X), small(Y) would put
    # same_size(b1, Y) for every small Y into the cone, and then the small(Y) with them, and every pair.  A
    # literal that Π derives cannot disagree with a consistent argument, and what follows from it and an
    # argument's conclusions is reached from those conclusions; so the cone of p(b1) holds only its own
    # rules and same_size(b1, b2), which ~p(b1) needs.  p(b1) -< small(b1) and ~p(b1) -< same_size(b1, b2)
    # are incomparable (neither's activation set {small(b1)} / {same_size(b1, b2)} activates the other),
    # so p(b1) is UNDECIDED — with whole grounding too (and on random programs: the property tests above).
    facts = " ".join(f"small(b{i})." for i in range(1, 30))
    text = facts + " same_size(X, Y) <- small(X), small(Y). p(X) -< small(X). ~p(X) -< same_size(X, b2)."
    r = Reasoner(Program.from_text(text), grounding="demand")
    assert str(r.query("p(b1)").status) == "UNDECIDED"
    heads = {r.gp.lit(g.head).predicate for g in r.gp.rules}
    n_same = sum(1 for g in r.gp.rules if r.gp.lit(g.head).predicate == "same_size")
    assert heads == {"p", "same_size"} and n_same == 1  # same_size(b1, b2) only, not 29 x 29 pairs
    assert str(Reasoner(Program.from_text(text), grounding="full").query("p(b1)").status) == "UNDECIDED"


def _rules(r) -> set[str]:
    return {str(g) for g in r.gp.rules}


def test_complements_of_literals_outside_f_are_not_demanded():
    # t -< q needs q, which nothing derives: q is in no argument, so nothing is ever attacked at q, and the
    # rule for its complement, ~q -< s, is not ground for the query t (whole grounding has it).  t has no
    # argument either way: UNDECIDED in both.
    text = "s. t -< q. ~q -< s."
    demand, full = (Reasoner(Program.from_text(text), grounding=g) for g in ("demand", "full"))
    assert str(demand.query("t").status) == str(full.query("t").status) == "UNDECIDED"
    assert "~q -< s" not in _rules(demand) and "~q -< s" in _rules(full)
    # asked for itself, ~q is demanded with its rule, and answered alike
    assert answers(text, "demand", ["t", "~q", "q"]) == answers(text, "full", ["t", "~q", "q"])


def test_defeasible_rules_for_what_pi_decides_are_not_kept():
    # Π derives ~p (from the fact a): an argument with p -< a would derive p and ~p, so none has it; and Π
    # derives r, so a minimal argument for r is the empty one and r -< a is in none.  Neither is ground on
    # demand; both are with whole grounding; the answers and explanations are the same (p: NO, r: YES).
    text = "a. ~p <- a. p -< a. r <- a. r -< a. t -< p, r."
    demand = Reasoner(Program.from_text(text), grounding="demand")
    assert [str(demand.query(q).status) for q in ("p", "r", "t")] == ["NO", "YES", "UNDECIDED"]
    assert not {"p -< a", "r -< a"} & _rules(demand)
    qs = ["p", "~p", "r", "~r", "t", "~t"]
    assert answers(text, "demand", qs) == answers(text, "full", qs)


def test_a_literal_first_met_as_the_complement_of_a_fact_is_demanded_in_full():
    # Found by the property test above (with 4,000 examples).  The fact ~r(b) is a strict consequence of
    # Π; had its complement r(b) not been demanded with it, r(b) would have entered the ground program
    # (paired with ~r(b)) without its rules, and its membership of F would have changed later — when p(b)
    # -< true made r(b) derivable through r(X) <- p(X) — behind the back of the memos built on the first
    # query.  {p(b) -< true} derives r(b), contradicting ~r(b): no argument, p(b) is UNDECIDED.
    text = "p(X) -< true.\np(X) <- p(X).\np(Y) <- ~r(X), ~p(X).\nr(X) <- p(X).\n~p(a).\n~r(b)."
    assert answers(text, "demand", ["p(a)", "p(b)"]) == answers(text, "full", ["p(a)", "p(b)"])
    assert [a[0] for a in answers(text, "demand", ["p(a)", "p(b)"])] == ["NO", "UNDECIDED"]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(fo_program(), st.randoms(use_true_random=False))
def test_every_literal_of_the_ground_program_has_been_a_call(text, rnd):
    # The memos of the engine (strict closure, arguments, conflicts, specificity) take in what a literal's
    # rules and F-membership are when the literal first appears, and never look again (delp/demand.py).
    # That is sound only if every literal the ground program holds — including the complement that
    # interning pairs with each literal — has been called, so that its rules are all there, or can never
    # be in F (no rule and no fact has its predicate and sign): checked here after a random sequence of
    # queries, against the calls recorded (a call with open arguments covers every literal that matches it).
    from itertools import product

    from delp.errors import ContradictoryStrictPart

    try:
        r = Reasoner(Program.from_text(text), grounding="demand")
    except ContradictoryStrictPart:
        return
    qs = queries()
    rnd.shuffle(qs)
    for q in qs[: rnd.randint(1, len(qs))]:
        r.query(q)
    calls = r._grounder.calls
    heads = {(x.head.predicate, x.head.arity, x.head.negated) for x in r.program.rules}
    for lit in (r.gp.lit(i) for i in range(len(r.gp.literals))):  # complements too (made as asked)
        key, args = (lit.predicate, lit.arity, lit.negated), tuple(a.value for a in lit.args)
        assert key not in heads or any(
            (key, tuple(None if o else a for a, o in zip(args, mask))) in calls
            for mask in product((False, True), repeat=len(args))
        ), lit


def test_a_shown_pruned_tree_does_not_depend_on_an_earlier_query():
    # Found by the property above.  The pruned search settles a node as soon as it meets an undefeated
    # defeater, and its look-ahead takes one whose subtree is already known: explaining q(c, b) first
    # marked U the subtree of <{~p(c) -< p(a); p(a) -< ~p(b), ~r(b); ~r(b) -< true}, ~p(c)> below
    # <{q(c, b) -< true}, p(c)>, so the tree of p(c) shown next stopped at it, where on a fresh reasoner
    # the search first explores <{~p(c) -< p(a); q(a, b) -< true}, ~p(c)> (marked D).  Both trees are
    # correctly marked; the one shown must not depend on the queries asked before (shown pruned trees now
    # share subtrees within one query only).
    text = ("p(X) -< p(X). p(X) -< ~p(Y), ~r(Y). p(X) <- p(X). p(Z) <- ~q(X, X), q(Z, X). q(X, X) -< p(X). "
            "q(X, Y) -< true. q(c, a). r(a). ~p(X) -< p(a). ~p(b). ~q(b, b). ~r(X) -< true.")
    alone = answers(text, "demand", ["p(c)"])[0]
    assert answers(text, "demand", ["q(c, b)", "p(c)"])[1] == alone
    assert alone[0] == "UNDECIDED"
