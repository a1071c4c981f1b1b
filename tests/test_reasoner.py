"""delp.reasoner: answers (Def. 5.3), the language, instances, determinism."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from delp import ContradictoryStrictPart, Program, QueryError, Reasoner, Status
from helpers import PROGRAMS, answer, reasoner

BIRDS = "bird(X) <- penguin(X). bird(tweety). penguin(opus). flies(X) -< bird(X). ~flies(X) -< penguin(X)."


@pytest.mark.parametrize(
    "query,expected",
    [
        ("flies(tweety)", "YES"),  # undefeated argument, no counter-argument
        ("~flies(tweety)", "NO"),  # the complement is warranted
        ("flies(opus)", "NO"),  # ~flies(opus) is more specific and undefeated
        ("bird(opus)", "YES"),  # strict: the empty argument has no defeater
        ("~bird(opus)", "NO"),
        ("swims(opus)", "UNKNOWN"),  # unknown predicate
        ("flies(opus, tweety)", "UNKNOWN"),  # unknown arity
        ("flies(nemo)", "UNKNOWN"),  # unknown constant
        ("penguin(tweety)", "UNDECIDED"),  # in the language, but no argument either way
        ("diff(opus, tweety)", "YES"),  # a built-in is evaluated
        ("diff(opus, opus)", "NO"),
    ],
)
def test_answers(query, expected):
    assert answer(BIRDS, query) == expected


def test_variables_in_a_ground_query_are_refused():
    with pytest.raises(QueryError, match="has variables"):
        reasoner(BIRDS).query("flies(X)")


def test_instances_in_natural_order():
    r = reasoner("b(box10). b(box2). b(box1). p(X) -< b(X).")
    assert [str(a.query) for a in r.query_instances("p(X)")] == ["p(box1)", "p(box2)", "p(box10)"]
    assert [a.status for a in r.query_instances("p(X)")] == [Status.YES] * 3


def test_same_input_same_output():
    path = PROGRAMS / "paper" / "example2.delp"
    outs = []
    for _ in range(2):
        r = Reasoner(Program.from_files([path]))
        ans = r.query("choose(box1)", explain=True, full=True)
        outs.append(repr([(str(a), [str(x) for x in a.rules]) for a in ans.arguments + ans.complement_arguments])
                    + repr([t.size() for t in ans.trees]))
    assert outs[0] == outs[1]


def test_unknown_criterion():
    with pytest.raises(QueryError, match="unknown comparison criterion"):
        Reasoner(Program.from_text("p."), "nope")


@pytest.mark.parametrize("grounding", ["demand", "full", "auto"])
def test_a_dropped_reasoner_is_freed_by_reference_counting(grounding):
    # The engine leaves no cyclic garbage (delp.no_cyclic_gc's docstring relies on it): after a Reasoner
    # has answered plain, explained and status-only queries and is dropped, the cyclic collector finds
    # nothing to free.  A cycle through the reasoner (a memo holding a bound method, a recursive closure)
    # would leave all of it — ground program, arguments, trees — to the collector.
    import gc

    from delp import Program, Reasoner

    program = Program.from_files([str(PROGRAMS / "paper" / "example2.delp")])
    was = gc.isenabled()
    gc.disable()
    try:
        gc.collect()
        r = Reasoner(program, grounding=grounding)
        for q in ("choose(box1)", "choose(box2)", "~choose(box3)"):
            r.query(q)
            r.query(q, explain=True, full=True)
            r.status(q)
        r.stats()
        del r
        assert gc.collect() == 0
    finally:
        if was:
            gc.enable()


def test_statistics_count_tree_nodes_over_all_queries_and_how_statuses_were_found():
    # example2 (four boxes): each query's nodes are in meter.tree_nodes while it runs; stats() sums them
    # over the queries.  A memoized plain answer visits no node.
    r = Reasoner(Program.from_files([str(PROGRAMS / "paper" / "example2.delp")]))
    per_query = []
    for q in ("choose(box1)", "choose(box2)", "choose(box3)"):
        r.query(q)
        per_query.append(r.meter.tree_nodes)
    assert all(n > 0 for n in per_query)
    assert r.stats()["tree_nodes"] == sum(per_query)
    r.query("choose(box1)")  # answered from the memo
    assert r.meter.tree_nodes == 0 and r.stats()["tree_nodes"] == sum(per_query)
    # status(): a status is searched, read off the complement's, or read off through a symmetry.  q(a) is
    # searched and ~q(a) read off it; q(b) is searched (r(a) holds, r(b) does not: swapping a and b moves
    # a fact the reasoning read); q(c) is read off q(b) through the swap of b and c.
    s = Reasoner(Program.from_text("p(a). p(b). p(c). r(a). q(X) -< p(X). ~q(X) -< p(X), r(X).\n"))
    assert [s.status(q).value for q in ("q(a)", "~q(a)", "q(b)", "q(c)")] == ["NO", "YES", "YES", "YES"]
    st = s.stats()
    assert (st["queries_searched"], st["statuses_by_symmetry"]) == (2, 1)


def test_non_defeaters_in_the_trees_of_answers():
    # A = {~flies(tweety) -< penguin(tweety)} and B = {flies(tweety) -< bird(tweety)}, with bird(tweety)
    # following strictly from penguin(tweety): A is more specific.  B counter-argues A but is no defeater
    # of it; A defeats B.  Explaining ~flies(tweety) builds the trees of A and of B (both sides), so the
    # map covers both arguments: A's only counter-argument is a non-defeater, B has none.
    r = Reasoner(Program.from_text("penguin(tweety). bird(X) <- penguin(X). flies(X) -< bird(X). ~flies(X) -< penguin(X)."))
    ans = r.query("~flies(tweety)", explain=True)
    assert ans.status is Status.YES
    (a,) = ans.arguments
    (b,) = ans.complement_arguments
    got = r.non_defeaters_in([ans])
    assert set(got) == {a, b}
    assert [(n.attacker, n.attacked) for n in got[a]] == [(b, a)]
    assert got[b] == ()
    assert got[a] == r.non_defeaters(a)


# --- a query cut short during demand-driven grounding ------------------------------------------------
CONE = "\n".join(
    [" ".join(f"c(k{i})." for i in range(10)),
     "r(X, Y, Z) -< c(X), c(Y), c(Z).",  # 1,000 instances
     "t -< r(X, Y, Z).",  # t's cone holds all of them
     "s(X) -< c(X).", "~s(k1) -< c(k1), c(k2)."]
)


def test_a_demand_cut_short_leaves_no_part_of_a_cone_behind():
    from delp import Budget, BudgetExceeded

    r = Reasoner(Program.from_text(CONE), budget=Budget(max_ground_rules=500), grounding="demand")
    with pytest.raises(BudgetExceeded, match="ground rule instances"):
        r.query("t")
    assert r.resets == 1
    # the next queries see a whole program: the same answers, explanations and ground program as a
    # reasoner that never met the exceeded budget (~s(k1) is more specific: it uses c(k2) too)
    fresh = Reasoner(Program.from_text(CONE), budget=Budget(max_ground_rules=500), grounding="demand")
    for q in ("s(k1)", "s(k3)", "~s(k1)"):
        got, want = r.query(q, explain=True), fresh.query(q, explain=True)
        assert got.status == want.status
        assert [str(a) for a in got.arguments] == [str(a) for a in want.arguments]
    assert r.query("s(k1)").status is Status.NO and r.query("s(k3)").status is Status.YES
    assert r.stats()["ground_rules"] == fresh.stats()["ground_rules"]


def test_arguments_from_before_a_reset_are_refused():
    from delp import Budget, BudgetExceeded

    r = Reasoner(Program.from_text(CONE), budget=Budget(max_ground_rules=500), grounding="demand")
    (old,) = r.arguments("s(k3)")
    with pytest.raises(BudgetExceeded):
        r.query("t")
    with pytest.raises(QueryError, match="started afresh"):
        r.defeaters(old)
    (new,) = r.arguments("s(k3)")
    assert r.defeaters(new) == ()


def test_status_tries_a_bounded_number_of_symmetry_sources(monkeypatch):
    # 300 queries of one shape, none the image of another (each constant has a fact of its own): each
    # status looks among the earlier queries of its shape only, and at most 2 x SYMMETRY_SOURCES of them,
    # so a batch is linear, not quadratic
    from delp import reasoner as reasoner_module
    from delp.symmetry import Symmetry

    n = 300
    text = " ".join(f"p(c{i}). w(c{i}, {i})." for i in range(n)) + " r(X) -< p(X). s(X, Y) -< p(X), p(Y)."
    r = Reasoner(Program.from_text(text))
    tried = []
    original = Symmetry.mapping
    monkeypatch.setattr(Symmetry, "mapping", lambda self, a, b: tried.append(1) or original(self, a, b))
    statuses = [r.status(f"r(c{i})") for i in range(n)]
    assert statuses == [Status.YES] * n  # p(ci) gives each an undefeated argument
    assert len(tried) <= n * 2 * reasoner_module.SYMMETRY_SOURCES
    # a query of another shape (two equal arguments) is never compared with these
    before = len(tried)
    assert r.status("s(c1, c1)") is Status.YES and len(tried) == before


@pytest.mark.parametrize("grounding", ["full", "demand"])
def test_what_pi_derives_is_answered_from_its_consequences(grounding):
    # Π derives bird(opus) (penguin(opus) and the strict rule): YES, ~bird(opus) NO, read off Π's
    # consequences in O(1) — the same statuses a search gives (the empty argument has no counter-argument)
    r = Reasoner(Program.from_text(BIRDS), grounding=grounding)
    searched = Reasoner(Program.from_text(BIRDS), grounding=grounding)
    for q in ("bird(opus)", "~bird(opus)", "penguin(opus)", "bird(tweety)"):
        assert r.status(q) == searched.query(q).status
    # all four are read off Π's consequences (Π derives each or its complement)
    assert r.strict_statuses == 4
    assert r.status("flies(tweety)") is Status.YES and r.strict_statuses == 4  # defeasible: searched
    assert r.status("~bird(opus)") is Status.NO and r.strict_statuses == 5  # again from Π, in O(1): no memo


# --- variable queries that scale with their answers --------------------------------------------------
def _law_of_listed_instances(r: Reasoner, query: str) -> None:
    """Every ground instance not listed has no argument on either side and the status the result gives
    the others (UNDECIDED; UNKNOWN outside the language); every listed one has an argument on some side;
    the listed ones keep the order of `instances`."""
    listed, others, others_status = r.instances_with_arguments(query)
    everything = r.instances(query)
    assert len(listed) + others == len(everything)
    assert listed == [l for l in everything if l in set(listed)]
    for l in everything:
        a = r.query(l)
        has = bool(a.arguments or a.complement_arguments)
        assert has == (l in listed), l
        if not has:
            assert a.status is others_status


@pytest.mark.parametrize("grounding", ["full", "demand"])
@pytest.mark.parametrize("query", ["choose(X)", "~choose(X)", "pref(X, Y)", "nearer_than(X, Y, store)",
                                   "nearer_than(X, X, O)", "same_size(box1, Y)"])
def test_a_variable_query_lists_the_instances_with_arguments(grounding, query):
    r = Reasoner(Program.from_files([PROGRAMS / "paper" / "example2.delp"]), grounding=grounding)
    _law_of_listed_instances(r, query)


def test_the_other_instances_are_counted_not_built():
    # 2,000 constants and p(X, Y): 4 million instances, 2 with an argument (the facts' two pairs)
    text = " ".join(f"c(k{i})." for i in range(2_000)) + " e(k1, k2). e(k2, k3). p(X, Y) -< e(X, Y)."
    for grounding in ("auto", "demand"):
        r = Reasoner(Program.from_text(text), grounding=grounding)
        listed, others, _ = r.instances_with_arguments("p(X, Y)")
        assert [str(l) for l in listed] == ["p(k1, k2)", "p(k2, k3)"] and others == 2_000 ** 2 - 2


@pytest.mark.parametrize("grounding", ["full", "demand"])
def test_a_literal_of_f_with_no_consistent_argument_is_not_listed(grounding):
    # q(a) -< p(a) is a derivation (q(a) is in F), but Π ∪ {q(a) -< p(a)} derives ~p(a) against the fact
    # p(a): not an argument (Def. 3.1, consistency), and nothing derives ~q(a).  {q(b) -< r(b)} is one:
    # the ~p(b) it leads to contradicts nothing (p(b) is no fact).  The universe {a, b}: one other.
    text = "p(a). r(b). ~p(X) <- q(X). q(X) -< p(X). q(X) -< r(X)."
    r = Reasoner(Program.from_text(text), grounding=grounding)
    listed, others, status = r.instances_with_arguments("q(X)")
    assert [str(l) for l in listed] == ["q(b)"] and others == 1 and status is Status.UNDECIDED
    a = r.query("q(a)")
    assert not a.arguments and not a.complement_arguments and a.status is Status.UNDECIDED
    _law_of_listed_instances(r, "q(X)")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_listed_instances_law_on_random_programs(data):
    from strategies import unary_programs

    text, _queries = data.draw(unary_programs())
    grounding = data.draw(st.sampled_from(["full", "demand"]))
    try:
        r = Reasoner(Program.from_text(text), grounding=grounding)
    except ContradictoryStrictPart:
        return
    for q in ("q0(X)", "~q1(X)", "q2(X)", "q3(X)"):
        _law_of_listed_instances(r, q)
