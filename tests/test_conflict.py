"""delp.conflict: disagreement through strict rules (Def. 3.3), counter-arguments at sub-arguments (Def. 3.4)."""

from hypothesis import HealthCheck, assume, given, settings

from delp import BudgetExceeded, ContradictoryStrictPart, Program, Reasoner
from delp.terms import Literal
from helpers import reasoner, with_all_arguments
from strategies import clauses, unary_programs


def lid(r, text):
    return r.gp.find(r.parse(text))


def test_disagreement_beyond_complementary_pairs():
    r = reasoner("a. ~s <- p. p -< a. s -< a. q -< a.", grounding="full")  # the whole program, indexed
    c = r.conflicts
    assert c.disagree(lid(r, "s"), lid(r, "p"))  # Π ∪ {s, p} derives ~s
    assert not c.disagree(lid(r, "s"), lid(r, "q"))
    assert set(map(r.gp.lit, c.disagreeing(lid(r, "s")))) >= {Literal("p"), Literal("s", (), True)}


def test_disagreement_needing_both_literals():
    # Π ∪ {p, q} derives ~z by a rule that needs both: p and q disagree with z only together... and
    # p disagrees with q in the presence of z?  No: disagreement is between two literals and Π.
    r = reasoner("a. ~z <- p, q. z. p -< a. q -< a.", grounding="full")
    c = r.conflicts
    # z is a fact, so Π ∪ {p, q} is contradictory: p and q disagree with each other
    assert c.disagree(lid(r, "p"), lid(r, "q"))
    assert lid(r, "q") in c.disagreeing(lid(r, "p"))


def test_counter_argument_at_a_strictly_derived_sub_conclusion():
    # ⟨{p -< a}, p⟩ derives t strictly; ⟨{~t -< a}, ~t⟩ counter-argues it at t, and also at p itself,
    # since Π ∪ {p, ~t} derives t: p and ~t disagree (Def. 3.3).
    r = reasoner("a. t <- p. p -< a. ~t -< a.")
    (arg,) = r.arguments("p")
    attacks = r.conflicts.counter_arguments(r.args.all[arg.key])
    assert [(str(r.gp.lit(x.conclusion)), str(r.gp.lit(s.conclusion))) for x, s in attacks] == [("~t", "p"), ("~t", "t")]



def _attackers_agree(r) -> None:
    for t in list(r.args.all):
        pairs = r.conflicts.counter_arguments(t)
        assert r.conflicts.attackers(t) == {x.id for x, _ in pairs}
        # `grouped` (what the search classifies) is the pairs grouped by attacker, in first-pair order
        by_attacker: dict = {}
        for x, sub in pairs:
            by_attacker.setdefault(x, []).append(sub)
        assert r.conflicts.grouped(t) == tuple((x, tuple(subs)) for x, subs in by_attacker.items())


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(clauses())
def test_the_attackers_are_those_of_the_counter_arguments(cls):
    # `attackers` (the search's ordering key) skips the sub-arguments: every literal of an argument's
    # closure is the conclusion of one of its sub-arguments, so no attacker is lost or added
    r = with_all_arguments(cls)
    assume(r is not None)
    _attackers_agree(r)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(unary_programs())
def test_the_attackers_are_those_of_the_counter_arguments_on_demand(case):
    text, queries = case
    try:
        r = Reasoner(Program.from_text(text), grounding="demand")
        for q in queries:
            r.arguments(q)
    except (ContradictoryStrictPart, BudgetExceeded):
        assume(False)
    _attackers_agree(r)
