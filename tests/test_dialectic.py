"""delp.dialectic: defeaters (Defs. 4.1, 4.2), acceptable lines (Def. 4.7), trees and marking (5.1, 5.2)."""

from delp import DefeatKind, Mark, Rejection
from helpers import reasoner

NIXON = "quaker(n). republican(n). pacifist(X) -< quaker(X). ~pacifist(X) -< republican(X)."

# q -< a is blocked by ~q -< c (neither is more specific); ~q's sub-argument c -< d is properly defeated
# by ~c -< d, f (more premises).  So the line [A, B, C] is acceptable (blocking, then proper) and C has no
# acceptable defeater: C is U, B is D, A is U: q is warranted.
REINSTATE = "a. d. f. q -< a. ~q -< c. c -< d. ~c -< d, f."


def tree(text, lit, full=True):
    r = reasoner(text)
    ans = r.query(lit, full=full, explain=True)
    return r, ans


def test_blocking_defeaters_and_no_blocking_after_blocking():
    r, ans = tree(NIXON, "pacifist(n)")
    t = ans.trees[0]
    (child,) = t.children
    assert child.kind is DefeatKind.BLOCKING and child.mark is Mark.UNDEFEATED and t.mark is Mark.DEFEATED
    # the root argument cannot come back: it would be a sub-argument of itself, and blocking after blocking
    assert [why for _, _, _, why in child.rejected] == [Rejection.BLOCKING_AFTER_BLOCKING]
    assert ans.status.value == "UNDECIDED"


def test_proper_defeater_after_blocking_reinstates():
    r, ans = tree(REINSTATE, "q")
    t = ans.trees[0]
    (b,) = t.children
    (c,) = b.children
    assert (b.kind, c.kind) == (DefeatKind.BLOCKING, DefeatKind.PROPER)
    assert str(c.attacked.conclusion) == "c"
    assert [n.mark for n in (t, b, c)] == [Mark.UNDEFEATED, Mark.DEFEATED, Mark.UNDEFEATED]
    assert ans.status.value == "YES"


def test_a_more_specific_defeater_wins():
    # {~p -< b, a} properly defeats {p -< a} (its activation set {a, b} activates p -< a, not conversely);
    # {p -< a} is then not a defeater of it at all, and {~p -< b} is blocked by {p -< a} (incomparable).
    text = "a. b. p -< a. ~p -< b. ~p -< b, a."
    r, ans = tree(text, "p")
    assert ans.status.value == "NO"
    (root,) = [t for t in ans.trees if str(t.argument.conclusion) == "p"]
    assert [c.kind for c in root.children] == [DefeatKind.BLOCKING, DefeatKind.PROPER]


def test_concordance_of_the_interfering_set():
    # A1 = {h -< a} is attacked by B1 = {~h -< x; x -< a} (more premises? no: incomparable -> blocking)
    # and by B2 = {~h -< y; y -< a}; the interfering side may not hold both x and ~x.
    text = "a. b. h -< a, b. ~h -< x. x -< a. ~h -< y. y -< a. ~x <- y."
    r, ans = tree(text, "h")
    # every line keeps its interfering set concordant: check the marking law and concordance on all lines
    for t in ans.trees:
        for line in t.lines():
            inter = frozenset().union(*(frozenset(x.id for x in n.argument.rules) for n in line[1::2]))
            closure = r.closure
            assert closure.is_consistent(closure.extend((), inter))


def test_pruned_and_full_trees_agree_on_the_root():
    for text, q in ((NIXON, "pacifist(n)"), (REINSTATE, "q"), (REINSTATE, "~q")):
        r = reasoner(text)
        a = r.query(q, full=False, explain=True)
        b = r.query(q, full=True, explain=True)
        assert [t.mark for t in a.trees] == [t.mark for t in b.trees]
        assert a.status == b.status
        assert sum(t.size() for t in a.trees) <= sum(t.size() for t in b.trees)


def test_marking_law_holds_in_full_trees():
    r, ans = tree(REINSTATE, "~q")
    for t in ans.trees:
        stack = [t]
        while stack:
            n = stack.pop()
            expect = Mark.DEFEATED if any(c.mark is Mark.UNDEFEATED for c in n.children) else Mark.UNDEFEATED
            assert n.mark is expect
            stack.extend(n.children)


def test_the_pruned_search_looks_one_move_ahead():
    # q -< a has two blocking defeaters: B1 = {~q -< c; c -< d}, which the search meets first, and
    # B2 = {~q -< g; g -< h}.  B1 has a reply (~c -< d, f properly defeats its sub-argument c -< d); B2 has
    # none (its only attacker below it, ~g -< h, is blocking: no blocking after blocking).  Looking one
    # move ahead, the search takes B2 at once as an undefeated leaf and never explores below B1.
    text = "a. d. f. h. q -< a. ~q -< c. c -< d. ~c -< d, f. ~q -< g. g -< h. ~g -< h."
    r = reasoner(text)
    full = r.query("q", full=True, explain=True).trees[0]
    heads = lambda node: {str(x.display.head) for x in node.argument.rules}  # noqa: E731
    marks = {frozenset(heads(c)): c.mark for c in full.children}
    assert marks == {frozenset({"~q", "c"}): Mark.DEFEATED, frozenset({"~q", "g"}): Mark.UNDEFEATED}
    pruned = r.query("q", explain=True).trees[0]
    (only,) = pruned.children
    assert heads(only) == {"~q", "g"}
    assert only.mark is Mark.UNDEFEATED and not only.children and pruned.mark is Mark.DEFEATED
    assert pruned.pruned  # B1 was looked at and passed over


# --- certificates (Dialectic._certificate) -------------------------------------------------------------
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import delp.dialectic as dialectic
from delp import Budget, BudgetExceeded, ContradictoryStrictPart, Program, Reasoner
from strategies import all_literals, clauses, unary_programs


def alike_defeaters(k: int) -> str:
    """The shape of the arena's alike blocking defeaters (docs/semantics.md): the root c -< g is blocked
    by each of the k arguments ~c -< b(i); the only proper defeater of ~c -< b(i) is c -< b(i), e(i)
    (more specific), and that one is blocked by every ~c -< b(j) with j ≠ i."""
    facts = "g. " + " ".join(f"b({i}). e({i})." for i in range(1, k + 1))
    return facts + " c -< g. c -< b(X), e(X). ~c -< b(X)."


def test_alike_defeaters_agree_with_the_full_tree():
    # small enough for full trees: the answer without certificates (explain) is the one with them
    for k in range(1, 6):
        r = Reasoner(Program.from_text(alike_defeaters(k)))
        assert r.query("c").status is r.query("c", explain=True, full=True).status


def test_a_certificate_settles_alike_defeaters_without_the_exponential_tree():
    # c is warranted: whichever ~c -< b(i) the line takes next, c -< b(i), e(i) answers it properly and is
    # blocked only by the ~c -< b(j) not yet in the line, so every line ends with our argument.  The tree
    # proves it once per subset of the 40 defeaters; the reply strategy "b(i) is answered by c -< b(i),
    # e(i)" proves it at once.
    r = Reasoner(Program.from_text(alike_defeaters(40)), budget=Budget(max_tree_nodes=100))
    assert str(r.query("c").status) == "YES"
    assert r.meter.tree_nodes == 1
    # explain keeps the trees, which certificates do not build: the same query exceeds the budget
    with pytest.raises(BudgetExceeded):
        r.query("c", explain=True)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@pytest.mark.parametrize("naf", [False, True], ids=["plain", "naf"])
@given(data=st.data())
def test_answers_with_certificates_everywhere_equal_full_tree_answers(naf, data):
    # with the thresholds at 0, every node where the search would branch tries a certificate first;
    # with `naf`, attacks on assumptions are among the defeaters the certificates must account for
    cls = data.draw(clauses(naf=naf))
    try:
        r = Reasoner(Program.from_text("\n".join(cls)))
    except ContradictoryStrictPart:
        assume(False)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(dialectic, "CERTIFY_AFTER", 0)
        mp.setattr(dialectic, "CERTIFY_WIDE", 0)
        certified = {l: r.query(l).status for l in all_literals()}
    assert certified == {l: r.query(l, full=True, explain=True).status for l in all_literals()}


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(unary_programs())
def test_certified_answers_equal_tree_answers_on_programs_with_alike_arguments(case):
    text, queries = case
    budget = Budget(max_tree_nodes=20_000, max_arguments=5_000)
    try:
        r = Reasoner(Program.from_text(text), budget=budget)
        trees = {q: r.query(q, explain=True).status for q in queries}  # explain: no certificates
    except (ContradictoryStrictPart, BudgetExceeded):
        assume(False)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(dialectic, "CERTIFY_AFTER", 0)
        mp.setattr(dialectic, "CERTIFY_WIDE", 0)
        r = Reasoner(Program.from_text(text), budget=budget)
        assert {q: r.query(q).status for q in queries} == trees


def test_a_certificate_answers_a_blocking_defeater_only_properly():
    # a -< x, a -< z and ~a -< y block each other.  The only proper defeater of ~a -< y is P = {a -< y, m;
    # m -< w} (more specific), and P is defeated by the undefeated leaf ~m -< w, v.  Below the blocking
    # ~a -< y only a proper defeater may follow (Def. 4.7), so under a -< x the defeater ~a -< y has one
    # child, P, which is D: ~a -< y is U and a -< x is D; so is a -< z, and so is P.  a is not warranted,
    # and neither is ~a (a -< x answers ~a -< y with nothing after it).  A certificate that took the
    # blocking a -< z as the reply to ~a -< y would wrongly make a -< x undefeated.
    r = Reasoner(Program.from_text("x. y. z. w. v. a -< x. ~a -< y. a -< z. a -< y, m. m -< w. ~m -< w, v."))
    tree = r.query("a", explain=True, full=True)
    assert str(tree.status) == "UNDECIDED" and all(t.mark is Mark.DEFEATED for t in tree.trees)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(dialectic, "CERTIFY_AFTER", 0)
        mp.setattr(dialectic, "CERTIFY_WIDE", 0)
        assert str(r.query("a").status) == "UNDECIDED"
        assert str(r.query("~a").status) == "UNDECIDED"
    # the certificates themselves (the search above settles a -< x by one for ~a -< y first)
    def argument(lit, *rules):
        (got,) = [x for x in r.args.arguments(r.gp.find(r.parse(lit))) if {str(r.gp.rules[i]) for i in x.rules} == set(rules)]
        return got

    ax, ay = argument("a", "a -< x"), argument("~a", "~a -< y")
    d = r.dialectic
    assert not d._certificate(ax, [ax], False, ax.rules)  # a -< x is D: no certificate may say U
    assert d._certificate(ay, [ax, ay], True, ay.rules)  # ~a -< y under a -< x is U: P is refuted by a leaf


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(unary_programs())
def test_the_lazy_proper_defeaters_are_exactly_the_proper_defeaters(case):
    # certificates find the replies to an opponent, and the defeaters below a blocking top, through
    # `_proper_attackers` (one comparison per attacker, in the pruned search's order); as a set it must be
    # the proper defeaters of the full classification (Defs. 4.1, 4.2), no more and no fewer
    text, queries = case
    try:
        r = Reasoner(Program.from_text(text), budget=Budget(max_arguments=5_000))
        for q in queries:
            r.arguments(q)
    except (ContradictoryStrictPart, BudgetExceeded):
        assume(False)
    d = r.dialectic
    for a in list(r.args.all):
        proper = [x.attacker.id for x in d.defeaters(a) if x.kind is DefeatKind.PROPER]
        lazy = [x.id for x in d._proper_attackers(a)]
        assert sorted(lazy) == sorted(proper) and len(set(lazy)) == len(lazy)


def test_certificates_that_outgrow_their_limit_are_tried_ever_more_rarely():
    # levels(1400) under priorities: ~a(i) -< a(i+1) beats a(i) -< true (q(i) > p(i)), and a(n+1) has no
    # rule, so the only line for a0 is [a0, ~a0, ~a1, ..., ~a(n-1)]: n + 1 arguments, its last one
    # undefeated, so that a0 is warranted for even n (the marks alternate up the line; the explained search,
    # which uses no certificate, agrees).  A certificate tried at a node of that line holds the whole rest
    # of it, more than CERTIFY_LIMIT replies until the search is deep enough; trying one at every node cost
    # |line| x CERTIFY_LIMIT classifications (5.8 s plain against 1.4 s explained, compiled).  After each
    # such failure the search now visits 1, 2, 4, ... nodes before the next attempt: O(log |line|) of them.
    from delp import Program, Reasoner, Status
    from delp.dialectic import CERTIFY_LIMIT

    n = 1400
    lines = []
    for i in range(n + 1):
        lines += [f"@p{i} a{i} -< true.", f"@q{i} ~a{i} -< a{i + 1}.", f"@q{i} > @p{i}."]
    text = "\n".join(lines)
    assert n > CERTIFY_LIMIT + 128  # longer than a certificate may be where certificates start (128 nodes)
    plain = Reasoner(Program.from_text(text), "priorities")
    got = plain.query("a0")
    shown = Reasoner(Program.from_text(text), "priorities").query("a0", explain=True)
    assert got.status == shown.status == Status.YES
    assert 1 <= plain.dialectic.outgrown <= (n + 1).bit_length()
    assert plain.stats()["tree_nodes"] < n  # and the search did not walk the whole line instead
