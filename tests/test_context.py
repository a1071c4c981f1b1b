"""delp.context: contextual queries (García et al., KSEM 2007; Argument & Computation 2020): the operators
+ (the context prevails), * (the program prevails) and - (leave out), applied in order; the program never
changes."""

from __future__ import annotations

import pickle

import pytest

from delp import Context, ContextOp, ContextSet, InvalidContext, Program, Reasoner, Status
from delp.context import apply
from helpers import PROGRAMS

BIRDS = Program.from_text("bird(tweety). ~flies(tweety). bird(opus). flies(X) -< bird(X).")


def facts(p: Program) -> list[str]:
    return [str(r.head) for r in p.facts]


def test_plus_adds_facts_and_leaves_out_their_complements():
    p, rep = apply(BIRDS, Context.parse(["+ flies(tweety). penguin(opus)."]))
    assert facts(p) == ["bird(tweety)", "bird(opus)", "flies(tweety)", "penguin(opus)"]
    assert [str(r.head) for r in rep.added] == ["flies(tweety)", "penguin(opus)"]
    assert [str(r.head) for r in rep.left_out] == ["~flies(tweety)"]
    assert rep.ignored == ()


def test_star_adds_only_what_the_program_does_not_contradict():
    p, rep = apply(BIRDS, Context.parse(["* flies(tweety). penguin(opus)."]))
    assert facts(p) == ["bird(tweety)", "~flies(tweety)", "bird(opus)", "penguin(opus)"]
    assert [(str(i.clause.head), i.reason) for i in rep.ignored] == [("flies(tweety)", "the program holds ~flies(tweety)")]


def test_minus_leaves_facts_out_and_ignores_what_is_not_there():
    p, rep = apply(BIRDS, Context.parse(["- bird(opus). bird(woody)."]))
    assert facts(p) == ["bird(tweety)", "~flies(tweety)"]
    assert [str(r.head) for r in rep.left_out] == ["bird(opus)"]
    assert [(str(i.clause.head), i.reason) for i in rep.ignored] == [("bird(woody)", "not a fact of the program")]


def test_sets_apply_in_order():
    # the paper's P3.2 is Π3.1 − {self(khep1)} ∪ {self(khep2)}: a '-' set, then a '+' set
    ctx = Context.parse(["- self(khep1).", "+ self(khep2)."])
    base = Program.from_files([PROGRAMS / "paper" / "example3_khep1.delp"])
    p, rep = apply(base, ctx)
    assert "self(khep2)" in facts(p) and "self(khep1)" not in facts(p)
    # a fact added by one set and left out by a later one is neither added nor left out
    p2, rep2 = apply(BIRDS, Context.parse(["+ penguin(opus).", "- penguin(opus)."]))
    assert p2 == BIRDS and rep2.added == () and rep2.left_out == ()


def test_the_program_never_changes():
    before = str(BIRDS)
    r = Reasoner(BIRDS)
    r.under(["+ flies(tweety)."]).query("flies(tweety)")
    assert str(r.program) == before and r.query("flies(tweety)").status is Status.NO


def test_contextual_answers_equal_the_answers_on_the_equivalent_program():
    # khep2's program of Example 3 is khep1's with self(khep1) replaced by self(khep2)
    k1 = Reasoner(Program.from_files([PROGRAMS / "paper" / "example3_khep1.delp"]))
    k2 = Reasoner(Program.from_files([PROGRAMS / "paper" / "example3_khep2.delp"]))
    view = k1.under(["- self(khep1).", "+ self(khep2)."])
    for box in ("box1", "box2", "box3", "box4"):
        q = f"choose({box})"
        assert view.query(q).status == k2.query(q).status
        assert [str(a) for a in view.query(q, explain=True).arguments] == [str(a) for a in k2.query(q, explain=True).arguments]


def test_a_context_may_add_defeasible_rules():
    r = Reasoner(Program.from_text("bird(tweety). penguin(tweety)."))
    view = r.under(["+ flies(X) -< bird(X). ~flies(X) -< penguin(X)."])
    # ~flies(tweety) uses penguin(tweety), which (with no strict rule bird <- penguin) is not more
    # specific than bird(tweety): the two arguments block each other
    assert view.query("flies(tweety)").status is Status.UNDECIDED
    assert r.query("flies(tweety)").status is Status.UNKNOWN  # not in the program's language
    assert [str(x) for x in view.context_report.added] == ["flies(X) -< bird(X).", "~flies(X) -< penguin(X)."]


@pytest.mark.parametrize(
    "spec, message",
    [
        (["+ p. ~p."], "holds both p and ~p"),
        (["* q(a). ~q(a)."], "holds both q(a) and ~q(a)"),
        (["+ p <- q."], "not strict rules"),
        (["- p -< q."], "not rules"),
        (["+ p(X)."], "must be ground"),
        (['+ #include "x.delp".'], "#include is not allowed"),
        (["+ @a p -< q. @b ~p -< q. @a > @b."], "cannot declare priorities"),
        (["? p."], "unknown context operator"),
        (["+ p("], "unexpected end of input"),
    ],
)
def test_an_invalid_context_is_a_clear_error(spec, message):
    with pytest.raises(Exception) as e:
        Context.parse(spec)
    assert message in str(e.value)
    assert e.value.exit_code == 1


def test_complementary_literals_are_named():
    with pytest.raises(InvalidContext) as e:
        Context.parse(["+ near(box1, khep1). ~near(box1, khep1)."])
    assert [str(l) for l in e.value.literals] == ["near(box1, khep1)", "~near(box1, khep1)"]
    assert pickle.loads(pickle.dumps(e.value)).literals == e.value.literals


def test_a_minus_set_may_hold_complementary_facts():
    # leaving out both p and ~p is not contradictory
    assert Context.parse(["- p. ~p."]).sets[0].op is ContextOp.REMOVE


def test_contextual_reasoners_are_reused():
    r = Reasoner(BIRDS)
    a = r.under(["+ penguin(opus)."])
    assert r.under(Context.parse(["+ penguin(opus)."])) is a
    assert r.under([]) is r
    assert isinstance(Context.parse(["+ p."]).sets[0], ContextSet)


def test_an_interrupt_reaches_the_contextual_reasoners():
    from delp import Interrupted

    r = Reasoner(BIRDS)
    view = r.under(["+ penguin(opus)."])
    r.interrupt()
    assert view.meter.interrupted  # its running query would stop at the next budget check
    with pytest.raises(Interrupted):
        view.meter.tick_time()
