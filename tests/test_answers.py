"""delp/answers.py: statuses, and the public immutable views of arguments and marked dialectical trees.

The expected values follow from the definitions, on small programs whose arguments can be listed by hand:
an argument is equal to another iff it has the same rules and conclusion; its derivation lists each
literal after the premises it was derived from; a tree's argumentation lines are its root-to-leaf paths,
and a node is U iff every child is D (Def. 5.2).
"""

from __future__ import annotations

import pytest

from delp import Program, Reasoner, Status
from delp.answers import Argument, TreeNode
from delp.dialectic import DefeatKind, Mark

from helpers import ROOT

# Nixon's diamond with one more level: ~pacifist(nixon) is attacked by pacifist(nixon) and both block
# each other (neither rule is more specific); hawk(nixon) rests on ~pacifist(nixon).
NIXON = """
quaker(nixon). republican(nixon).
pacifist(X) -< quaker(X).
~pacifist(X) -< republican(X).
hawk(X) -< ~pacifist(X).
"""


def reasoner(text: str) -> Reasoner:
    return Reasoner(Program.from_text(text))


def test_status_is_a_str_enum_printing_its_value():
    assert [str(s) for s in Status] == ["YES", "NO", "UNDECIDED", "UNKNOWN"]
    assert Status("YES") is Status.YES and Status.NO == "NO"


def test_answer_reports_query_complement_and_text():
    a = reasoner(NIXON).query("pacifist(nixon)")
    # two arguments that block each other: neither is warranted (Def. 5.3)
    assert a.status is Status.UNDECIDED
    assert str(a.literal) == "pacifist(nixon)" and str(a.complement) == "~pacifist(nixon)"
    assert str(a) == "pacifist(nixon): UNDECIDED"
    assert a.warranting is None
    assert [str(x.conclusion) for x in a.arguments] == ["pacifist(nixon)"]
    assert [str(x.conclusion) for x in a.complement_arguments] == ["~pacifist(nixon)"]
    assert a.trees == ()  # no trees unless asked for


def test_an_unknown_predicate_is_out_of_the_language():
    a = reasoner(NIXON).query("dove(nixon)")
    assert a.status is Status.UNKNOWN and not a.in_language


def test_arguments_are_immutable_and_equal_by_rules_and_conclusion():
    r = reasoner(NIXON)
    (a,) = r.arguments("hawk(nixon)")
    (again,) = r.arguments("hawk(nixon)")
    assert a == again and hash(a) == hash(again)
    with pytest.raises(AttributeError):
        a.conclusion = a.conclusion  # type: ignore[misc]
    # ⟨{hawk(nixon) -< ~pacifist(nixon); ~pacifist(nixon) -< republican(nixon)}, hawk(nixon)⟩
    assert sorted(str(x) for x in a.rules) == ["hawk(nixon) -< ~pacifist(nixon)", "~pacifist(nixon) -< republican(nixon)"]
    assert not a.is_strict
    (sub,) = r.arguments("~pacifist(nixon)")
    assert sub != a and sub.rule_ids < a.rule_ids  # a proper sub-argument: fewer rules, another conclusion


def test_a_derivation_lists_premises_before_what_they_derive():
    r = reasoner(NIXON)
    (a,) = r.arguments("hawk(nixon)")
    steps = a.derivation
    seen: set = set()
    for st in steps:
        assert all(p in seen for p in st.premises), st
        seen.add(st.literal)
    assert steps[-1].literal == a.conclusion
    facts = [st for st in steps if st.rule is None]
    assert [str(st.literal) for st in facts] == ["republican(nixon)"]  # the only fact the argument uses


def test_an_argument_with_no_defeasible_rule_is_strict():
    r = reasoner("a. b <- a.")
    (x,) = r.arguments("b")
    assert x.is_strict and x.rules == () and r.query("b").status is Status.YES


def test_tree_lines_are_the_root_to_leaf_paths_and_marks_follow_def_5_2():
    a = reasoner(NIXON).query("hawk(nixon)", explain=True, full=True)
    (tree,) = [t for t in a.trees if str(t.argument.conclusion) == "hawk(nixon)"]
    # hawk(nixon) is attacked at its sub-argument ~pacifist(nixon) by pacifist(nixon), a blocking defeater;
    # the only reply, ~pacifist(nixon) itself, is a sub-argument of the root, so the line ends there
    assert [n.argument.conclusion.predicate for n in tree.lines()[0]] == ["hawk", "pacifist"]
    (child,) = tree.children
    assert child.kind is DefeatKind.BLOCKING and str(child.attacked.conclusion) == "~pacifist(nixon)"
    assert child.mark is Mark.UNDEFEATED and child.undefeated
    assert tree.mark is Mark.DEFEATED and not tree.undefeated
    assert tree.size() == 2 and len(tree.lines()) == 1
    assert a.status is Status.UNDECIDED


def _check_marks(node: TreeNode) -> None:
    for c in node.children:
        _check_marks(c)
    if not node.pruned:
        assert node.undefeated == all(not c.undefeated for c in node.children)


@pytest.mark.parametrize("name", ["example1.delp", "example2.delp", "example3_khep1_modelling.delp"])
def test_every_full_tree_of_the_paper_is_marked_by_def_5_2_and_lines_cover_it(name):
    r = Reasoner(Program.from_files([ROOT / "programs" / "paper" / name]))
    a = r.query("choose(box1)", explain=True, full=True)
    assert a.trees and a.full
    for t in a.trees:
        _check_marks(t)
        leaves = sum(1 for _ in t.lines())
        stack, n_leaves = [t], 0
        while stack:
            x = stack.pop()
            n_leaves += not x.children
            stack.extend(x.children)
        assert leaves == n_leaves
        assert all(line[0] is t for line in t.lines())


def test_argument_views_print_rules_and_conclusion():
    (a,) = reasoner(NIXON).arguments("pacifist(nixon)")
    assert str(a) == "<{pacifist(nixon) -< quaker(nixon)}, pacifist(nixon)>"
    assert repr(a).startswith("Argument(key=")
    assert isinstance(a, Argument)


def test_deep_trees_compare_and_hash_without_recursion():
    # levels(1500) under priorities: one argumentation line 1,500 arguments long (a tree as deep as its
    # longest line); two reasoners give equal trees, with equal hashes, and a different query does not
    lines = []
    for i in range(1501):
        lines += [f"@p{i} a{i} -< true.", f"@q{i} ~a{i} -< a{i + 1}.", f"@q{i} > @p{i}."]
    text = "\n".join(lines)
    a = Reasoner(Program.from_text(text), "priorities").query("a0", explain=True)
    b = Reasoner(Program.from_text(text), "priorities").query("a0", explain=True)
    assert a.trees[0].size() > 1_500
    assert a.trees == b.trees and hash(a.trees[0]) == hash(b.trees[0]) and a == b
    c = Reasoner(Program.from_text(text), "priorities").query("a1", explain=True)
    assert c.trees[0] != a.trees[0]
