"""delp.criteria: generalized specificity (Def. 3.5) and rule priorities."""

from hypothesis import HealthCheck, assume, given, settings

from helpers import reasoner, with_all_arguments
from strategies import clauses


def compare(text, l1, l2, criterion="specificity"):
    r = reasoner(text, criterion)
    (a,) = r.arguments(l1)
    (b,) = r.arguments(l2)
    return r.better(a, b), r.better(b, a)


def test_penguins_are_more_specific_than_birds():
    # {~flies -< penguin} is activated by {penguin}, which (with bird <- penguin) activates flies too;
    # {bird} activates flies only.  So ~flies is strictly more specific.
    assert compare("penguin(t). bird(X) <- penguin(X). flies(X) -< bird(X). ~flies(X) -< penguin(X).",
                   "~flies(t)", "flies(t)") == (True, False)


def test_nixon_arguments_are_incomparable():
    assert compare("q(n). r(n). p(X) -< q(X). ~p(X) -< r(X).", "p(n)", "~p(n)") == (False, False)


def test_more_premises_is_more_specific():
    assert compare("b. c. a -< b. ~a -< b, c.", "~a", "a") == (True, False)


def test_strict_rules_take_part_in_specificity():
    # {c} activates both arguments (b <- c); {b} activates only `a -< b`: ~a -< c is more specific.
    assert compare("c. b <- c. a -< b. ~a -< c.", "~a", "a") == (True, False)


def test_equal_activation_is_not_strict():
    # both arguments are activated by exactly the same sets: neither is strictly more specific
    assert compare("b. a -< b. ~a -< b.", "a", "~a") == (False, False)


def test_presumptions_are_least_specific():
    # ∅ activates the presumption but not ~p -< q; {q} activates both.
    assert compare("q. p -< true. ~p -< q.", "~p", "p") == (True, False)


def test_builtins_do_not_add_specificity():
    # diff(x, y) is a truth of the language, not evidence: {b(x)} activates both rules, so they are
    # equally specific (were diff(x, y) a fact-like premise, ~a(x) would be strictly more specific).
    assert compare("c(y). b(x). a(x) -< b(x). ~a(X) -< b(X), diff(X, y).", "a(x)", "~a(x)") == (False, False)


def test_rule_priorities():
    text = "a. @r1 f -< a. @r2 ~f -< a. @r2 > @r1."
    assert compare(text, "~f", "f", "priorities") == (True, False)
    # without a declaration, neither is better
    assert compare("a. @r1 f -< a. @r2 ~f -< a.", "~f", "f", "priorities") == (False, False)


def test_priority_needs_no_counter_beating_rule():
    # ~f's argument has r2 (beats r1) but also r4, beaten by r3 of f's argument: neither is better
    text = "a. @r1 f -< g. @r3 g -< a. @r2 ~f -< h. @r4 h -< a. @r2 > @r1. @r3 > @r4."
    assert compare(text, "~f", "f", "priorities") == (False, False)


def test_an_activation_set_may_hold_an_intermediate_conclusion():
    # B = {p -< n, t; n -< b}, A = {~p -< n; n -< b}.  B's activation set {n, t} activates A although A's
    # rule n -< b cannot fire there (n is given); {b, t} activates A through it.  A's {n} misses t.  So B
    # is strictly more specific (programs/classic/intermediate_activation.delp).
    assert compare("b. t. n -< b. p -< n, t. ~p -< n.", "p", "~p") == (True, False)
    # and the same with the intermediate literal one strict step away
    assert compare("b. t. m -< b. n <- m. p -< n, t. ~p -< n.", "p", "~p") == (True, False)


def test_activation_shortcuts_agree_with_the_closure():
    # GeneralizedSpecificity decides "does H activate A" with shortcuts before the exact closure; on
    # every pair met while answering the paper's programs they must give the closure's answer.
    from pathlib import Path

    import delp.criteria as C
    from delp import Program, Reasoner
    from helpers import PROGRAMS

    mismatches = []
    orig = C.GeneralizedSpecificity._activates_now

    def checked(self, h, a, view):
        got = orig(self, h, a, view)
        exact = a.conclusion in h or a.conclusion in self.strict_only.extend(h, a.rules)
        if got != exact:
            mismatches.append((sorted(h), a.id))
        return got

    C.GeneralizedSpecificity._activates_now = checked
    data = Path(__file__).parent / "data"
    try:
        for path in sorted((PROGRAMS / "paper").glob("example*.delp")) + [data / "arena_seed14_khep2.delp"]:
            r = Reasoner(Program.from_files([path]))
            for i in range(1, 11):
                r.query(f"choose(box{i})", explain=True, full=path.parent.name == "paper")
    finally:
        C.GeneralizedSpecificity._activates_now = orig
    assert mismatches == []


def test_leaving_out_trivial_strict_rules_changes_no_activation_set():
    # activation_sets leaves out the strict rules for the conclusion whose premises the argument's rules
    # cannot reach (their sets derive the conclusion from Π_G alone).  On a 16-box arena decision with
    # modelling — rule (98) gives choose(X) one such rule per box — every argument's minimal non-trivial
    # activation sets are the same with and without them.
    from pathlib import Path

    from delp import Program, Reasoner

    path = Path(__file__).parent / "data" / "arena16_level1.delp"
    r = Reasoner(Program.from_files([path]), grounding="demand")
    for i in range(1, 17):
        r.query(f"choose(box{i})")
    pruned, plain = r.criterion, type(r.criterion)(r.gp, r.meter)
    plain.prune_trivial = False
    args = r.args.all
    assert len(args) > 400
    for a in args:
        got, want = pruned.activation_sets(a), plain.activation_sets(a)
        assert sorted(map(sorted, got)) == sorted(map(sorted, want)), a
    # and the pruning does apply there: some conclusions have strict rules left out
    fewer = 0
    for a in args:
        rules = plain._strict_rules(a.conclusion)
        affected = plain._affected(a)
        fewer += any(not any(b in affected for b in body) for body, _ in rules)
    assert fewer > 0


def _witness_agrees(r) -> int:
    """Every witness is a non-trivial activation set (it activates its argument, and Π_G alone does not
    derive the conclusion from it), and a ⪰ b with witnesses is a ⪰ b from the minimal sets alone, for
    every ordered pair of arguments built; returns how many witnesses were checked."""
    crit = r.criterion
    plain = type(crit)(r.gp, r.meter)  # no base: no witnesses
    args = r.args.all
    n = 0
    for a in args:
        w = crit._witness(a)
        if w is not None:
            n += 1
            assert w <= r.gp.derivable
            assert a.conclusion in crit.strict_only.extend(w, a.rules) or a.conclusion in w
            assert a.conclusion not in w and a.conclusion not in crit.strict_only.extend(w)
        for b in args:
            assert crit.at_least(a, b) == plain.at_least(a, b), (a, b)
    return n


def test_the_witness_of_an_argument_changes_no_comparison_on_the_paper_and_the_arena():
    # at_least tries one activation set of a (its witness: Π's relevant closure with a's leaves) before
    # the minimal ones; it may only refute a ⪰ b, never change it.  Checked for every pair of arguments of
    # the paper's Example 3 and of a 16-box arena decision with modelling.
    from pathlib import Path

    from delp import Program, Reasoner
    from helpers import PROGRAMS

    total = 0
    for path in [PROGRAMS / "paper" / "example3_khep1_modelling.delp", Path(__file__).parent / "data" / "arena16_level1.delp"]:
        r = Reasoner(Program.from_files([path]), grounding="demand")
        for i in range(1, 5):
            r.query(f"choose(box{i})")
        total += _witness_agrees(r)
    assert total > 100


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(clauses())
def test_the_witness_changes_no_comparison(cls):
    r = with_all_arguments(cls)
    assume(r is not None)
    _witness_agrees(r)
