"""delp.grounding: relevant, semi-naive instantiation over the Herbrand universe."""

import pytest

from delp import BudgetExceeded, Program, parse_query
from delp.grounding import ground, herbrand_universe
from delp.terms import Const, Literal, RuleKind


def g(text):
    return ground(Program.from_text(text))


def texts(gp, kind):
    return sorted(r.display.text() for r in gp.rules if r.kind is kind)


def test_only_rules_with_derivable_bodies_are_instantiated():
    gp = g("bird(tweety). penguin(opus). bird(X) <- penguin(X). flies(X) -< bird(X). swims(X) -< fish(X).")
    # fish/1 has no fact and no rule: swims(X) -< fish(X) can never be used, so it has no instance.
    assert texts(gp, RuleKind.DEFEASIBLE) == ["flies(opus) -< bird(opus)", "flies(tweety) -< bird(tweety)"]
    assert texts(gp, RuleKind.STRICT) == ["bird(opus) <- penguin(opus)"]


def test_head_only_variables_range_over_the_herbrand_universe():
    # rule (31) of the paper: O occurs only in the head
    gp = g("box(b1). near(b1, store). ~nearer(X, Y, O) -< box(X), box(Y).")
    assert texts(gp, RuleKind.DEFEASIBLE) == [
        "~nearer(b1, b1, b1) -< box(b1), box(b1)",
        "~nearer(b1, b1, store) -< box(b1), box(b1)",
    ]
    assert herbrand_universe(Program.from_text("p(a). q(b) -< p(c).")) == (Const("a"), Const("b"), Const("c"))


def test_builtins_filter_and_are_dropped_from_the_reasoning_body():
    gp = g("box(a). box(b). other(X) -< box(X), box(Y), diff(X, Y).")
    ds = [r for r in gp.rules if r.kind is RuleKind.DEFEASIBLE]
    assert sorted(r.display.text() for r in ds) == [
        "other(a) -< box(a), box(b), diff(a, b)",
        "other(b) -< box(b), box(a), diff(b, a)",
    ]
    for r in ds:  # the true built-in is kept for display, not in the body used for derivations
        assert len(r.body) == 2


def test_integer_comparisons():
    gp = g("n(1). n(2). n(3). small(X) -< n(X), X < 3.")
    assert texts(gp, RuleKind.DEFEASIBLE) == ["small(1) -< n(1), 1 < 3", "small(2) -< n(2), 2 < 3"]


def test_recursive_rules_reach_a_fixpoint():
    gp = g("edge(a, b). edge(b, c). edge(c, d). path(X, Y) <- edge(X, Y). path(X, Z) <- edge(X, Y), path(Y, Z).")
    paths = sorted(str(gp.lit(r.head)) for r in gp.rules if r.kind is RuleKind.STRICT)
    assert sorted(set(paths)) == sorted(
        f"path({x}, {y})" for x, y in [("a", "b"), ("b", "c"), ("c", "d"), ("a", "c"), ("b", "d"), ("a", "d")]
    )


def test_identical_ground_instances_are_one_rule():
    # Δ is a set of ground rules: two schematic rules with the same instance give one ground rule
    gp = g("b(a). @r1 f(X) -< b(X). @r2 f(a) -< b(a).")
    assert texts(gp, RuleKind.DEFEASIBLE) == ["f(a) -< b(a)"]


def test_schematic_facts_and_presumptions():
    gp = g("c(a). c(b). p(X). q(X) -< true.")
    assert sorted(str(gp.lit(f)) for f in gp.facts) == ["c(a)", "c(b)", "p(a)", "p(b)"]
    assert texts(gp, RuleKind.DEFEASIBLE) == ["q(a) -< true", "q(b) -< true"]


def test_complements_are_interned_in_pairs_and_made_when_first_asked():
    gp = g("p(a). ~q(a) -< p(a).")
    n = len(gp.literals)
    assert n % 2 == 0  # ids come in pairs: i and i ^ 1 (its complement, found without interning)
    made = [i for i in range(n) if gp.literals[i] is not None]
    assert made and all(gp.find(gp.literals[i].complement()) == gp.complement_id(i) for i in made)
    pa = Literal("p", (Const("a"),))
    i = gp.find(pa)
    assert gp.literals[gp.complement_id(i)] is None  # ~p(a): an id, no literal yet (nothing asked about it)
    assert gp.find(pa.complement()) == gp.complement_id(i) and len(gp.literals) == n  # found, not interned anew
    assert gp.intern(pa.complement()) == gp.complement_id(i) and gp.literals[gp.complement_id(i)] == pa.complement()
    for i in range(n):
        assert gp.lit(gp.complement_id(i)) == gp.lit(i).complement()
    assert len(gp.literals) == n and all(l is not None for l in gp.literals)
    assert gp.find(Literal("r", (Const("a"),))) is None and len(gp.literals) == n


# --- hostile input: budgets inside the joins, no recursion on input size ------------------------------
def _exploding(constants: int = 30, arity: int = 5) -> Program:
    facts = " ".join(f"c(k{i})." for i in range(1, constants + 1))
    head = ", ".join(f"X{i}" for i in range(arity))
    body = ", ".join(f"c(X{i})" for i in range(arity))
    return Program.from_text(f"{facts}\nr({head}) -< {body}.")


def test_a_join_stops_at_the_budget_as_it_goes():
    # 30^5 = 24.3 million instances: the join is stopped once it holds more than the budget (before, it
    # held all of them, gigabytes, before the budget was looked at)
    import tracemalloc

    tracemalloc.start()
    try:
        with pytest.raises(BudgetExceeded, match="ground rule instances") as e:
            ground(_exploding(), max_rules=10_000)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert e.value.limit == 10_000 and "--max-ground-rules" in str(e.value)
    assert peak < 64 * 1024 * 1024  # 10,000 bindings, not 24 million


def test_the_budget_is_exact_for_a_program_that_fits():
    # 6^4 = 1296 instances of r, plus the 6 facts: fits a budget of 1302 exactly, not 1301
    p = _exploding(6, 4)
    assert len(ground(p, max_rules=1302).rules) == 1296
    with pytest.raises(BudgetExceeded):
        ground(p, max_rules=1301)


def test_a_join_reads_the_clock_as_it_goes():
    calls = []

    def tick():
        calls.append(1)
        if len(calls) == 3:
            raise BudgetExceeded("seconds per query", 1, "raise --max-seconds")

    with pytest.raises(BudgetExceeded, match="seconds"):
        ground(_exploding(), max_rules=10**9, tick=tick)
    assert len(calls) == 3


@pytest.mark.parametrize("n", [1_000, 5_000])
def test_a_long_body_is_joined_without_recursion(n):
    # a body of n literals: the join is iterative (an explicit stack), whatever n is
    p = Program.from_text("q(a).\np -< " + ", ".join(["q(X)"] * n) + ".")
    gp = ground(p)
    (rule,) = gp.defeasible_rules
    assert [gp.lit(b) for b in rule.body] == [parse_query("q(a)")[0]]  # duplicates removed


def test_many_free_variables_are_completed_without_recursion():
    # 2,000 variables that no body literal binds, over a universe of one constant: one instance
    head = ", ".join(f"X{i}" for i in range(2_000))
    gp = ground(Program.from_text(f"c(a).\np({head}) -< c(a)."))
    (rule,) = gp.defeasible_rules
    assert gp.lit(rule.head).args == tuple([parse_query("c(a)")[0].args[0]] * 2_000)
