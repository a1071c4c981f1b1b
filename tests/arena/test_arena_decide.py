"""Deciding: policy, the modelled-predicate mechanism (with a stand-in engine), and the paper's examples
with the real engine and programs/paper (tests marked 'engine' in their names need it)."""

from __future__ import annotations

import re

import pytest

from delp.arena.decide import Decider, InconsistentProgram, Policy, find_rules_dir, header
from delp.arena.errors import ArenaError
from delp.arena.perception import perceive
from delp.arena.scenario import load, random_scenario


def frame(name: str):
    sc = load(name)
    return perceive(sc.world, sc.thresholds)


class ScriptedEngine:
    """Statuses from a function of (self robot, modelled boxes); records each program's facts."""

    def __init__(self, fn):
        self.fn = fn
        self.seen: list[str] = []

    def answers(self, facts, modelling, queries):
        self.seen.append(facts)
        me = re.search(r"^self\((\w+)\)\.$", facts, re.M).group(1)
        taken = set(re.findall(r"^choose_other\(\w+, (\w+)\)\.$", facts, re.M))
        return {q: self.fn(me, q[7:-1], taken) for q in queries}, facts


def test_policy_tie_break_by_distance_then_name():
    p = frame("fig1b")  # box1 and box2 both 20 from khep1
    d = Decider(ScriptedEngine(lambda me, b, t: "YES"))
    assert d.decide(p, "khep1").chosen == "box1"  # equal distance: name
    d = Decider(ScriptedEngine(lambda me, b, t: "YES"), Policy(tie_break=("store", "name")))
    assert d.decide(p, "khep1").chosen == "box3"  # 10 from the store
    d = Decider(ScriptedEngine(lambda me, b, t: "YES"), Policy(tie_break=("size", "distance")))
    assert d.decide(p, "khep1").chosen == "box1"


def test_policy_fallback_and_idle():
    p = frame("fig1b")
    und = {"box3": "UNDECIDED", "box4": "UNDECIDED"}
    eng = ScriptedEngine(lambda me, b, t: und.get(b, "NO"))
    dec = Decider(eng).decide(p, "khep1")
    assert (dec.chosen, dec.reason) == ("box4", "fallback UNDECIDED")  # box4 is 41.2 away, box3 50
    dec = Decider(eng, Policy(fallback=())).decide(p, "khep1")
    assert dec.chosen is None and dec.reason.startswith("idle")
    dec = Decider(ScriptedEngine(lambda me, b, t: "NO"), Policy(fallback=("UNDECIDED", "NO"))).decide(p, "khep1")
    assert dec.chosen == "box1" and dec.reason == "fallback NO"
    assert dict(dec.answers) == {"box1": "NO", "box2": "NO", "box3": "NO", "box4": "NO"}


def test_fallback_order_is_by_distance():
    p = frame("fig1b")
    eng = ScriptedEngine(lambda me, b, t: "UNDECIDED" if b in ("box3", "box4") else "NO")
    assert Decider(eng).decide(p, "khep1").chosen == "box4"  # 41.2 < 50


def test_available_restricts_the_choice_not_the_answers():
    p = frame("fig1b")
    dec = Decider(ScriptedEngine(lambda me, b, t: "YES")).decide(p, "khep1", available=frozenset({"box3"}))
    assert dec.chosen == "box3" and len(dec.answers) == 4


def test_bad_policy():
    with pytest.raises(ArenaError, match="tie-break"):
        Policy(tie_break=("colour",))
    with pytest.raises(ArenaError, match="fallback"):
        Policy(fallback=("YES",))


def nearest_not_taken(order):
    """Each robot says YES to its favourite box not modelled as taken; NO otherwise."""

    def fn(me, box, taken):
        for b in order[me]:
            if b not in taken:
                return "YES" if b == box else "NO"
        return "NO"

    return fn


def test_modelling_level_1_uses_the_others_level_0_decision():
    p = frame("fig1c")
    eng = ScriptedEngine(nearest_not_taken({"khep1": ["box2", "box1"], "khep2": ["box2", "box4"]}))
    d = Decider(eng)
    dec = d.decide(p, "khep1", 1)
    assert dec.modelled == (("khep2", ("box2",)),)
    assert "choose_other(khep2, box2)." in dec.facts
    assert dec.chosen == "box1"
    lvl0 = d.decide(p, "khep2", 0)
    assert lvl0.chosen == "box2" and "choose_other" not in lvl0.facts


def test_level_2_models_the_others_at_level_1():
    p = frame("fig1c")
    eng = ScriptedEngine(nearest_not_taken({"khep1": ["box2", "box1"], "khep2": ["box2", "box4"]}))
    d = Decider(eng)
    dec = d.decide(p, "khep1", 2)
    # khep2 at level 1 models khep1 at level 0 (box2) and so takes box4; khep1 then keeps box2
    assert dec.modelled == (("khep2", ("box4",)),)
    assert dec.chosen == "box2"


def test_mutual_modelling_terminates_and_is_cached():
    p = perceive(random_scenario(6, 4, 3).world)
    eng = ScriptedEngine(lambda me, b, t: "NO" if b in t else "YES")
    d = Decider(eng)
    for lv in range(4):
        for r in p.robots:
            d.decide(p, r, lv)
    calls = len(eng.seen)
    assert calls == len(set(eng.seen))  # no program evaluated twice
    for lv in range(4):
        for r in p.robots:
            assert d.decide(p, r, lv).seconds == 0.0  # from the cache
    assert len(eng.seen) == calls


def test_contradictory_modelled_facts_are_reduced():
    """Figure 5's rule (97) admits one selected box: with two, Π is contradictory; the farthest is left out."""

    class Strict(ScriptedEngine):
        def answers(self, facts, modelling, queries):
            if len(set(re.findall(r"^choose_other\(\w+, (\w+)\)\.$", facts, re.M))) > 1:
                self.seen.append(facts)
                raise InconsistentProgram("select_ot both ways")
            return super().answers(facts, modelling, queries)

    sc = random_scenario(6, 3, 2)
    p = perceive(sc.world, sc.thresholds)
    order = {r: sorted(p.boxes, key=lambda b: p.distance(b, r)) for r in p.robots}
    dec = Decider(Strict(nearest_not_taken(order))).decide(p, "khep1", 1)
    modelled = {b for _, bs in dec.modelled for b in bs}
    if len(modelled) > 1:
        assert dec.dropped and "left out" in dec.reason
        assert len(set(re.findall(r"choose_other\(\w+, (\w+)\)", dec.facts))) == 1


def test_negative_level():
    with pytest.raises(ArenaError):
        Decider(ScriptedEngine(lambda *a: "YES")).decide(frame("fig1a"), "khep1", -1)


def test_header_has_expect_lines():
    dec = Decider(ScriptedEngine(lambda me, b, t: "YES")).decide(frame("fig1a"), "khep1")
    h = header(dec, 3, 1.5)
    assert "% expect: choose(box1) => YES" in h and "% criterion: specificity" in h


def test_missing_rules_dir(tmp_path):
    with pytest.raises(ArenaError, match="rules.delp"):
        find_rules_dir(tmp_path)


# --- with the real engine and programs/paper ------------------------------------------------------
@pytest.fixture(scope="module")
def paper():
    return Decider.from_rules()


def test_engine_example1_khep1_chooses_box1(paper):
    dec = paper.decide(frame("fig1a"), "khep1")
    assert dict(dec.answers) == {"box1": "YES", "box3": "NO", "box4": "NO"}  # as the paper
    assert dec.chosen == "box1"


def test_engine_example2_khep1_chooses_box2(paper):
    dec = paper.decide(frame("fig1b"), "khep1")
    assert dict(dec.answers)["box2"] == "YES" and dict(dec.answers)["box4"] == "NO"
    assert dec.chosen == "box2" and dec.reason == "warranted"


def test_engine_example3_without_modelling_both_choose_box2(paper):
    p = frame("fig1c")
    assert paper.decide(p, "khep1", 0).chosen == "box2"
    assert paper.decide(p, "khep2", 0).chosen == "box2"


def test_engine_example3_khep1_models_khep2(paper):
    """Section 4: khep1 (level 1) models khep2 (level 0), which chooses box2; khep1 then takes box1."""
    p = frame("fig1c")
    dec = paper.decide(p, "khep1", 1)
    assert dec.modelled == (("khep2", ("box2",)),)
    assert dict(dec.answers)["box2"] == "NO"  # as the paper (A12-A18)
    assert dec.chosen == "box1"
    assert dict(dec.answers)["box1"] in ("YES", "UNDECIDED")  # the paper says YES; see programs/paper
    khep2 = paper.decide(p, "khep2", 0)
    assert khep2.chosen == "box2"


def test_engine_answers_agree_with_the_reference_programs(paper):
    """The arena's program for khep1 at level 1 answers like programs/paper/example3_khep1_modelling.delp."""
    from delp import Program, Reasoner

    root = find_rules_dir()
    ref = Reasoner(Program.from_files([root / "example3_khep1_modelling.delp"]))
    dec = paper.decide(frame("fig1c"), "khep1", 1)
    for b, s in dec.answers:
        assert ref.query(f"choose({b})").status.value == s


def test_engine_a_contradictory_program_is_an_arena_error_that_explains_it(tmp_path):
    # rules whose strict part contradicts itself on every box: no modelled box to drop, so the decider
    # passes the engine's refusal on — an ArenaError (the CLI reports it without a traceback) whose
    # message is the engine's explanation, worked out when read
    (tmp_path / "rules.delp").write_text("heavy(X) <- box(X). ~heavy(X) <- box(X). choose(X) -< box(X).\n")
    (tmp_path / "modelling.delp").write_text("")
    with pytest.raises(InconsistentProgram) as e:
        Decider.from_rules(tmp_path).decide(frame("fig1a"), "khep1", 0)
    assert isinstance(e.value, ArenaError)
    assert "contradictory" in str(e.value) and "~heavy(" in str(e.value)


def test_engine_statistics_are_summed_over_the_programs_of_a_decision():
    # example 3 at level 1: khep1's decision runs khep2's level-0 program and its own level-1 program,
    # so the statistics count two programs, and every choose query of each program is either searched
    # or read off by symmetry (3 boxes per program)
    from delp.arena.decide import DelpEngine

    plain = Decider.from_rules()
    engine = DelpEngine(find_rules_dir(need_modelling=True), collect_stats=True)
    counted = Decider(engine)
    p = frame("fig1c")
    assert counted.decide(p, "khep1", 1).answers == plain.decide(p, "khep1", 1).answers  # stats change nothing
    st = engine.stats
    assert st["programs"] == counted.engine_calls == 2
    assert st["queries_searched"] + st["statuses_by_symmetry"] == 2 * len(p.boxes)
    assert st["ground_rules"] > 0 and st["arguments_built"] > 0 and st["tree_nodes"] > 0
    assert min(st[k] for k in ("parse_seconds", "load_seconds", "ground_seconds", "query_seconds", "free_seconds")) >= 0
    assert plain.engine.stats == {}  # collected only when asked for
