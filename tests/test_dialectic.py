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
