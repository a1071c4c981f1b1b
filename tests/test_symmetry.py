"""delp.symmetry and Reasoner.status: a query answered once answers the queries a symmetry maps it to.

The law (module docstring of delp.symmetry): a renaming σ of symbol constants that fixes the constants of
the rules and maps the facts the reasoning looked at onto facts maps the cone of q onto that of σ(q), hence
status(σ(q)) = status(q).  The tests check the mapping proposed from two queries, the condition on the
facts (which must fail where a looked-at fact tells the constants apart), and, for random programs with
shared profiles, that every status read off by symmetry is the status a search gives.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import delp.dialectic
import delp.reasoner
import delp.symmetry as symmetry
from delp import Budget, BudgetExceeded, ContradictoryStrictPart, Program, Reasoner, Status, parse_query
from delp.build import engine_build
from delp.symmetry import Symmetry

# These tests break a check of the engine by replacing one of its methods, to show that the properties
# would catch the bug.  Compiled code calls a native class's methods directly, past such a replacement, so
# they run on the pure Python build only (CI runs the suite on both builds: .ci/run).
patches_the_engine = pytest.mark.skipif(
    engine_build() == "compiled", reason="replaces an engine method, which compiled code calls directly"
)
from strategies import alike_programs, renamable_programs

DEFAULT_TWIN_MIN_ROOTS = delp.reasoner.TWIN_MIN_ROOTS
DEFAULT_ORBIT_WIDE = delp.dialectic.ORBIT_WIDE


def setup_module():
    # a plain query looks for twins only from TWIN_MIN_ROOTS roots on a side, and for orbits of defeaters
    # only at nodes with ORBIT_WIDE attackers (below, the checks cost more than they save); these tests'
    # programs are small, so both are looked for everywhere
    delp.reasoner.TWIN_MIN_ROOTS = 0
    delp.dialectic.ORBIT_WIDE = 0


def teardown_module():
    delp.reasoner.TWIN_MIN_ROOTS = DEFAULT_TWIN_MIN_ROOTS
    delp.dialectic.ORBIT_WIDE = DEFAULT_ORBIT_WIDE


def lit(text: str):
    return parse_query(text)[0]


# --- the mapping proposed from two queries -------------------------------------------------------
def test_the_mapping_swaps_the_constants_in_which_two_queries_differ():
    s = Symmetry(Program.from_text("p(a, b). p(b, a). q(X) -< p(X, Y)."), calls=None)
    assert s.mapping(lit("t(a, c)"), lit("t(b, c)")) == {"a": "b", "b": "a"}
    assert s.mapping(lit("t(a, b)"), lit("t(b, a)")) == {"a": "b", "b": "a"}
    assert s.mapping(lit("t(a, c)"), lit("t(b, d)")) == {"a": "b", "b": "a", "c": "d", "d": "c"}


def test_no_mapping_where_it_would_not_be_a_swap_or_would_move_what_must_stay():
    s = Symmetry(Program.from_text("p(a). q(X) -< p(X), r(X, store). n(1). n(2)."), calls=None)
    assert s.mapping(lit("t(a, a)"), lit("t(b, c)")) is None  # a cannot go to b and to c
    assert s.mapping(lit("t(a, b)"), lit("t(b, b)")) is None  # b is moved and fixed at once
    assert s.mapping(lit("t(a, store)"), lit("t(store, a)")) is None  # store is written in a rule
    assert s.mapping(lit("t(1)"), lit("t(2)")) is None  # integers are ordered by <: never moved
    assert s.mapping(lit("t(a)"), lit("~t(b)")) is None
    assert s.mapping(lit("t(a)"), lit("u(b)")) is None
    assert s.mapping(lit("t(a)"), lit("t(a)")) is None  # nothing to read off


# --- the condition on the facts ---------------------------------------------------------------------
def test_whole_grounding_needs_every_fact_mapped_onto_a_fact():
    p = Program.from_text("a(k1). a(k2). b(k2). p(X) -< a(X).")
    s = Symmetry(p, calls=None)
    assert not s.preserves({"k1": "k2", "k2": "k1"})  # b(k2) becomes b(k1), not a fact
    s = Symmetry(Program.from_text("a(k1). a(k2). b(k1). b(k2). p(X) -< a(X)."), calls=None)
    assert s.preserves({"k1": "k2", "k2": "k1"})


def test_only_facts_matched_by_a_call_need_an_image():
    p = Program.from_text("a(k1). a(k2). b(k2). p(X) -< a(X).")
    key_b = ("b", 1, False)
    assert Symmetry(p, calls=set()).preserves({"k1": "k2", "k2": "k1"})
    # b(k2) itself looked at, or its image b(k1) (a call with k1, or an open one): σ must fail
    for call in ((key_b, ("k2",)), (key_b, ("k1",)), (key_b, (None,))):
        assert not Symmetry(p, calls={call}).preserves({"k1": "k2", "k2": "k1"})


# --- Reasoner.status ---------------------------------------------------------------------------------
def test_a_fact_the_reasoning_reads_tells_the_constants_apart():
    # p(k1): only p -< a(k1); ~p(k1) would need b(k1).  p(k2): ~p(k2) -< a(k2), b(k2) is more specific,
    # so p(k2) is NO.  Swapping k1 and k2 maps a(k1) to a(k2) but b(k2) to b(k1), which answering p(k1)
    # looked for: no symmetry, and the status is searched.
    r = Reasoner(Program.from_text("a(k1). a(k2). b(k2). p(X) -< a(X). ~p(X) -< a(X), b(X)."), grounding="demand")
    assert r.status("p(k1)") is Status.YES
    assert r.status("p(k2)") is Status.NO
    assert r.symmetric_answers == 0


def test_a_fact_the_reasoning_never_reads_does_not():
    # z(k1) tells k1 from k2, but no rule that p's cone reaches reads z: with demand-driven grounding p(k2)
    # is read off p(k1) (both YES: p -< a(X), nothing against it); ground whole, z(k1) is in the program
    # and no symmetry is found, with the same answer.
    text = "a(k1). a(k2). z(k1). p(X) -< a(X). w(X) -< z(X)."
    r = Reasoner(Program.from_text(text), grounding="demand")
    assert [r.status(q) for q in ("p(k1)", "p(k2)")] == [Status.YES, Status.YES]
    assert r.symmetric_answers == 1
    r = Reasoner(Program.from_text(text), grounding="full")
    assert [r.status(q) for q in ("p(k1)", "p(k2)")] == [Status.YES, Status.YES]
    assert r.symmetric_answers == 0


def test_the_complement_status_and_its_symmetric_images():
    # ~p(k1) is NO because p(k1) is warranted (Def. 5.3); ~p(k2) is then read off p(k1) by symmetry
    r = Reasoner(Program.from_text("a(k1). a(k2). p(X) -< a(X)."), grounding="demand")
    assert r.status("p(k1)") is Status.YES
    assert r.status("~p(k1)") is Status.NO
    assert r.status("~p(k2)") is Status.NO and r.symmetric_answers == 1
    assert r.query("~p(k2)").status is Status.NO  # the search agrees


def test_the_paper_robot_reads_boxes_alike_in_size_and_distance_off_each_other():
    # The arena's rules with four boxes.  box1/box2 and box3/box4 agree on everything khep1's reasoning
    # looks at (size; near or far from the store and from khep1), while near/far from khep2 differ, which
    # no rule reached from choose(X) reads (khep2 is not self).  So choose(box2) is read off choose(box1)
    # and choose(box4) off choose(box3), and the statuses are those of the searches.
    facts = """robot(khep1). robot(khep2). self(khep1).
    box(box1). box(box2). box(box3). box(box4). small(box1). small(box2). big(box3). big(box4).
    near(box1, store). near(box2, store). far(box3, store). far(box4, store).
    far(box1, khep1). far(box2, khep1). near(box3, khep1). near(box4, khep1).
    near(box1, khep2). far(box2, khep2). far(box3, khep2). near(box4, khep2)."""
    program = Program.from_files(["programs/paper/rules.delp"]) + Program.from_text(facts)
    queries = [f"choose(box{i})" for i in range(1, 5)]
    r = Reasoner(program, grounding="demand")
    got = [r.status(q) for q in queries]
    assert r.symmetric_answers == 2
    fresh = Reasoner(program, grounding="demand")
    assert got == [fresh.query(q).status for q in queries]


def test_roots_that_a_symmetry_maps_from_a_defeated_root_are_defeated():
    # The roots for c are A_i = {c -< p(ki); p(ki) -< a(ki)}, i = 1..4.  Each has one defeater,
    # ~p(ki) -< a(ki), b(ki), proper at the sub-argument for p(ki) (more specific), which nothing defeats
    # (the only counter-argument, p(ki) -< a(ki), is less specific): every A_i is D, and with no argument
    # for ~c, c is UNDECIDED.  Swapping ki and kj fixes c and maps the facts onto facts, so after A_1 is
    # marked D the other three roots are read off it; the answer is the one the full trees give.
    facts = " ".join(f"a(k{i}). b(k{i})." for i in range(1, 5))
    program = Program.from_text(facts + " c -< p(X). p(X) -< a(X). ~p(X) -< a(X), b(X).")
    r = Reasoner(program, grounding="demand")
    assert r.query("c").status is Status.UNDECIDED
    assert r.twin_roots == 3
    assert r.query("c", explain=True).status is Status.UNDECIDED
    assert r.twin_roots == 3  # explain searches every tree


def test_a_root_is_not_read_off_a_root_that_a_fact_tells_apart():
    # As above with b(k1) only: A_1 = {c -< p(k1); p(k1) -< a(k1)} is defeated by ~p(k1) -< a(k1), b(k1),
    # but A_2 has no defeater (there is no b(k2)), so A_2 is undefeated and c is YES.  Swapping k1 and k2
    # maps A_1's rules onto A_2's, but b(k1), which the search looked at, onto b(k2), no fact: A_2's tree
    # is searched.
    program = Program.from_text("a(k1). a(k2). b(k1). c -< p(X). p(X) -< a(X). ~p(X) -< a(X), b(X).")
    r = Reasoner(program, grounding="demand")
    assert r.query("c").status is Status.YES
    assert r.twin_roots == 0


def test_status_outside_the_language_and_built_ins():
    r = Reasoner(Program.from_text("a(k1). p(X) -< a(X)."))
    assert r.status("p(k9)") is Status.UNKNOWN
    assert r.status("diff(k1, k1)") is Status.NO
    with pytest.raises(Exception, match="variables"):
        r.status("p(X)")


# --- the law, on random programs -----------------------------------------------------------------
def _statuses(text: str, queries, grounding: str):
    budget = Budget(max_tree_nodes=20_000, max_arguments=5_000)
    try:
        searched = Reasoner(Program.from_text(text), budget=budget, grounding=grounding)
        want = [searched.query(q, explain=True).status for q in queries]  # every tree, no shortcut
        r = Reasoner(Program.from_text(text), budget=budget, grounding=grounding)
        got = [r.status(q) for q in queries]
    except (ContradictoryStrictPart, BudgetExceeded):
        assume(False)
    return got, want, r.symmetric_answers + r.twin_roots


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@pytest.mark.parametrize("naf", [False, True], ids=["plain", "naf"])
@given(data=st.data())
def test_statuses_read_off_by_symmetry_are_the_searched_ones(naf, data):
    # with `naf`, rules assume `not L` over their own variables: renamings map assumptions as they map
    # literals, so the law is the same (docs/semantics.md, *Default negation*)
    text, queries = data.draw(renamable_programs(naf=naf))
    for grounding in ("demand", "full"):
        got, want, _ = _statuses(text, queries, grounding)
        assert got == want, (grounding, text)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(alike_programs())
def test_statuses_with_orbits_within_trees_are_the_searched_ones(case):
    # the same law where a node has many defeaters mapped onto each other (delp.symmetry, *Within one
    # tree*): a plain query's status, with orbits, is the status of the unpruned search
    text, queries = case
    got, want, _ = _statuses(text, queries, "demand")
    assert got == want, text


def test_the_random_programs_do_exercise_orbits():
    # ... and that property would hold vacuously if no defeater were ever passed over
    from hypothesis import find

    def skips(case) -> int:
        r = Reasoner(Program.from_text(case[0]), budget=Budget(max_tree_nodes=20_000, max_arguments=5_000))
        try:
            for q in case[1]:
                r.status(q)
        except BudgetExceeded:
            return 0
        return r.orbit_skips

    assert skips(find(alike_programs(), lambda c: skips(c) >= 5)) >= 5


def test_the_random_programs_do_exercise_symmetry():
    # the property above would hold vacuously if no status were ever read off by symmetry: on a fixed
    # sample of the strategy, a good share of the queries is
    from hypothesis import find

    text, queries = find(renamable_programs(), lambda c: _statuses(c[0], c[1], "demand")[2] >= 5)
    assert _statuses(text, queries, "demand")[2] >= 5


@patches_the_engine
def test_without_the_check_on_the_facts_the_property_finds_wrong_statuses(monkeypatch):
    # the property's power: accept every renaming, and the strategy yields a program whose statuses read
    # off by "symmetry" differ from the searched ones (as in the first test of Reasoner.status above)
    from hypothesis import find

    monkeypatch.setattr(symmetry.Symmetry, "preserves", lambda self, sigma: True)
    monkeypatch.setattr(Reasoner, "use_twins", False)  # the check under test here is the one of `status`
    text, queries = find(renamable_programs(), lambda c: (lambda g, w, _: g != w)(*_statuses(c[0], c[1], "demand")))
    got, want, _ = _statuses(text, queries, "demand")
    assert got != want


def test_a_root_is_a_twin_only_of_the_root_whose_rules_the_swap_maps_onto_its_own():
    # Roots c -< t(x, y), t(x, y) -< r(x, y) for the r facts below; swapping k1 and k3 maps the facts onto
    # facts.  It maps the root through t(k1, k2) onto the one through t(k3, k2) — a twin — but not onto
    # the one through t(k2, k3), although that one too differs from it by k1 -> k3 alone.
    program = Program.from_text("r(k1, k2). r(k2, k3). r(k3, k2). r(k2, k1). c -< t(X, Y). t(X, Y) -< r(X, Y).")
    r = Reasoner(program, grounding="demand")
    r.query("c")
    roots = {str(r.public(a).rules[-1].display.head): a for a in r.args.arguments(r.gp.find(lit("c")))}
    twins = symmetry.Twins(r.symmetry, r.gp, lit("c"))
    twins.add(roots["t(k1, k2)"])
    assert twins.defeated_twin(roots["t(k3, k2)"])
    assert not twins.defeated_twin(roots["t(k2, k3)"])
    assert not twins.defeated_twin(roots["t(k2, k1)"])  # the same constants: no swap is proposed


def test_with_few_roots_no_twin_is_looked_for():
    # the default threshold: four roots for c (the first test of twins above) are searched one by one
    delp.reasoner.TWIN_MIN_ROOTS = DEFAULT_TWIN_MIN_ROOTS
    try:
        facts = " ".join(f"a(k{i}). b(k{i})." for i in range(1, 5))
        r = Reasoner(Program.from_text(facts + " c -< p(X). p(X) -< a(X). ~p(X) -< a(X), b(X)."), grounding="demand")
        assert r.query("c").status is Status.UNDECIDED and r.twin_roots == 0
        facts = " ".join(f"a(k{i}). b(k{i})." for i in range(1, 11))  # ten roots: the last nine are twins
        r = Reasoner(Program.from_text(facts + " c -< p(X). p(X) -< a(X). ~p(X) -< a(X), b(X)."), grounding="demand")
        assert r.query("c").status is Status.UNDECIDED and r.twin_roots == 9
    finally:
        delp.reasoner.TWIN_MIN_ROOTS = 0


# --- orbits within a tree ------------------------------------------------------------------------
ALIKE = " ".join(f"a(k{i}). b(k{i})." for i in range(1, 6)) + " t. c -< t. ~c -< t, a(X). c -< t, a(X), b(X)."


def test_alike_defeaters_of_a_node_are_looked_at_once_per_orbit():
    # R = {c -< t}; D_i = {~c -< t, a(ki)} and E_i = {c -< t, a(ki), b(ki)}, i = 1..5.  By specificity
    # D_i ≻ R and E_i ≻ D_i, while E_i and D_j (i ≠ j) block each other.  In R's tree each D_i (proper) is
    # answered by E_i; below E_i the line may go on only through D_j, E_j with j not used yet (a D_j already
    # in the line may not come back), and a blocking E_j below a D_i is a leaf.  By induction on the indices
    # left, every such E is U, so every D_i is D and R is U: c is YES.  The five D_i are alike at R (the
    # swap of ki and kj fixes the line {R}), so the plain search looks at one of them, and at one D_j below
    # E_i: fewer nodes than the search without symmetries, the same answer as the unpruned search.
    r = Reasoner(Program.from_text(ALIKE))
    assert r.query("c").status is Status.YES
    assert r.orbit_skips > 0 and r.stats()["orbit_skips"] == r.orbit_skips
    plain = Reasoner(Program.from_text(ALIKE))
    plain.use_twins = False
    assert plain.query("c").status is Status.YES
    assert r.meter.tree_nodes < plain.meter.tree_nodes
    assert Reasoner(Program.from_text(ALIKE)).query("c", explain=True).status is Status.YES


TOLD_APART = "a(k1). a(k2). a(k3). a(k4). a(k5). b(k5). t. c -< t. ~c -< t, a(X). c -< t, a(X), b(X)."


def test_a_fact_that_tells_a_constant_apart_keeps_it_out_of_the_orbit():
    # As above with b(k5) only: E_5 is the only argument for c besides R.  D_5 is U: its only defeater E_5
    # is answered by any D_j (j ≠ 5, blocking), which nothing may answer (E_5 is in the line, and D_j has no
    # other proper defeater).  So ~c is warranted and c is NO.  At R, D_1..D_4 are alike and D_2..D_4 are
    # passed over once D_1 is marked D (its reply E_5 is an undefeated blocking leaf); D_5, told apart by
    # b(k5), must still be looked at, and it is U.
    r = Reasoner(Program.from_text(TOLD_APART))
    assert r.query("c").status is Status.NO
    assert r.orbit_skips > 0
    assert Reasoner(Program.from_text(TOLD_APART)).query("c", explain=True).status is Status.NO


@patches_the_engine
def test_without_the_check_orbits_give_wrong_statuses(monkeypatch):
    # the power of the test above: put every constant that may move in one class, without the check on
    # the facts, and D_5 is passed over as an image of D_1 — R is taken for U, and c for YES
    def one_class(self, c):
        return None if type(c) is not str or c in self.fixed or c in self.symmetry.fixed else 0

    monkeypatch.setattr(symmetry.Twins, "klass", one_class)
    assert Reasoner(Program.from_text(TOLD_APART)).query("c").status is Status.YES


def test_classes_and_orbit_keys():
    text = "a(k1). a(k2). a(k3). a(k4). a(k5). b(k1). t. c -< t. ~c -< t, a(X). c -< t, a(X), b(X)."
    r = Reasoner(Program.from_text(text))
    r.query("c")
    twins = symmetry.Twins(r.symmetry, r.gp, lit("c"))
    assert len({twins.klass(f"k{i}") for i in range(2, 6)}) == 1  # alike: swapped pairwise
    assert twins.klass("k1") != twins.klass("k2")  # b(k1), which the search read, tells k1 apart
    d = {str(r.public(a).rules[0].display.body[1]): a for a in r.args.arguments(r.gp.find(lit("~c")))}
    keys = {k: twins.orbit_key(a, twins.fixed) for k, a in d.items()}
    assert keys["a(k2)"] == keys["a(k3)"] == keys["a(k5)"] != keys["a(k1)"]
    # with k2 fixed (in the line), the argument through k2 is alone in its orbit; k3..k5 still share one
    fixed = twins.fixed | {"k2"}
    assert twins.orbit_key(d["a(k2)"], fixed) == d["a(k2)"].id
    assert twins.orbit_key(d["a(k3)"], fixed) == twins.orbit_key(d["a(k4)"], fixed)


def test_at_narrow_nodes_no_orbit_is_looked_for():
    # the default threshold: R's five defeaters (the first test of orbits above) are looked at one by one;
    # with twenty constants R has twenty, and all but the first are passed over
    delp.dialectic.ORBIT_WIDE = DEFAULT_ORBIT_WIDE
    try:
        r = Reasoner(Program.from_text(ALIKE))
        assert r.query("c").status is Status.YES and r.orbit_skips == 0
        facts = " ".join(f"a(k{i}). b(k{i})." for i in range(1, 21))
        r = Reasoner(Program.from_text(facts + " t. c -< t. ~c -< t, a(X). c -< t, a(X), b(X)."))
        assert r.query("c").status is Status.YES and r.orbit_skips >= 19
    finally:
        delp.dialectic.ORBIT_WIDE = 0


def _consequence_tests_agree(r: Reasoner, sigma: dict) -> bool:
    """For every literal of F that σ moves: is it a strict consequence of Π exactly when its image is?
    (The test `delp.demand` makes before following a literal forwards.)"""
    g = r._grounder
    pi, members = g.pi, g.members
    for key, args in members:
        if key not in pi or not any(v in sigma for v in args):
            continue
        image = tuple(sigma.get(v, v) for v in args)
        if (args in pi[key]) != (image in pi[key]):
            return False
    return True


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(renamable_programs())
def test_a_renaming_that_passes_the_check_on_facts_preserves_the_tests_on_consequences(case):
    # delp.symmetry, "Π's consequences": the check reads only facts that calls matched, yet it implies
    # that the evaluation's other test — is this literal of F a strict consequence of Π? — has the same
    # outcome on a literal and on its image.  Checked after every query, for every renaming `status` may use.
    text, queries = case
    try:
        r = Reasoner(Program.from_text(text), budget=Budget(max_tree_nodes=20_000, max_arguments=5_000), grounding="demand")
        for q in queries:
            r.status(q)
            target = lit(q)
            for src in r._searched.get((target.predicate, target.arity, target.negated), ()):
                sigma = r.symmetry.mapping(src, target)
                if sigma is not None and r.symmetry.preserves(sigma):
                    assert _consequence_tests_agree(r, sigma), (text, src, target)
    except (ContradictoryStrictPart, BudgetExceeded):
        assume(False)
