"""A speed guard CI can afford: the work the engine does on the paper's programs, counted (not timed).

The counts are deterministic; the bounds are the counts measured when the guard was set (after the
defeater ordering and shared subtrees of delp/dialectic.py).  An algorithmic slowdown — more arguments
built, more tree nodes visited, more comparisons — fails here; an improvement passes (then lower the bound).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from delp import Program, Reasoner
from helpers import PROGRAMS

EXPECT = re.compile(r"^%\s*expect:\s*(?P<query>.+?)\s*=>")

# program: (arguments built, tree nodes visited over all header queries, specificity comparisons,
#           candidate argument sets examined).  The pruned search's one-move look-ahead (delp/dialectic.py,
#           `_look`) trades comparisons for tree nodes: before it, (37, 27, 34, 45), (87, 96, 87, 109),
#           (87, 96, 87, 109), (85, 100, 101, 132) and (99, 96, 111, 109).  Below a blocking defeater the
#           plain queries look for proper defeaters only (`_sequence` with proper_only): before that the
#           comparisons were 34, 144, 144, 157 and 129.
BOUNDS = {
    "example1.delp": (37, 23, 33, 45),
    "example2.delp": (87, 80, 124, 109),
    "example3_khep1.delp": (87, 80, 124, 109),
    "example3_khep1_modelling.delp": (85, 92, 148, 132),
    "example3_khep2.delp": (99, 72, 116, 109),
}
# (ground rules the queries demanded, arguments, tree nodes, comparisons) for every choose(boxN) query of
# a 16-box arena decision: before lazy classification of counter-arguments it took 2,932 comparisons;
# before the look-ahead (3_106, 460, 678, 728); before proper-only sequences below blocking defeaters 1,398
# comparisons; before the smaller demand cone (complements of literals of F only, no defeasible instance
# for what Π decides) and lazy replies in certificates (3_106, 460, 524, 1_211); before orbits of defeaters
# within trees, and attacker counts read off an orbit (1_332, 460, 298, 593)
ARENA_BOUND = (1_332, 440, 298, 591)
# the same for the 16-box decision with modelling (level 1): before the look-ahead the depth-first search
# visited 164,884 tree nodes (with 2,135 comparisons); before line states were keyed by rule sets (so that
# ⟨A, pref(X, Y)⟩ and ⟨A, choose(X)⟩, one argument's rules through strict rule (98), share the subtrees
# below them) 1,016 nodes; 3,176 comparisons before proper-only sequences; (3_257, 520, 750, 3_132) before
# the smaller demand cone and lazy replies in certificates; (1_478, 520, 412, 2_223) before orbits
ARENA_LEVEL1_BOUND = (1_478, 514, 412, 2_185)


@pytest.mark.parametrize("name", sorted(BOUNDS))
def test_work_is_bounded(name):
    path = PROGRAMS / "paper" / name
    queries = [m["query"] for l in path.read_text(encoding="utf-8").splitlines() if (m := EXPECT.match(l.strip()))]
    r = Reasoner(Program.from_files([path]))
    nodes = 0
    for q in queries:
        r.query(q)
        nodes += r.meter.tree_nodes
    s = r.stats()
    got = (s["arguments_built"], nodes, s["comparisons"], s["candidate_sets"])
    bound = BOUNDS[name]
    assert all(g <= b for g, b in zip(got, bound)), f"{name}: {got} exceeds {bound}"


@pytest.mark.parametrize("name, bound", [("arena16_level0.delp", ARENA_BOUND), ("arena16_level1.delp", ARENA_LEVEL1_BOUND)])
def test_arena_sized_work_is_bounded(name, bound):
    path = Path(__file__).parent / "data" / name
    r = Reasoner(Program.from_files([path]), grounding="demand")
    nodes = 0
    for i in range(1, 17):
        r.query(f"choose(box{i})")
        nodes += r.meter.tree_nodes
    s = r.stats()
    got = (s["ground_rules"], s["arguments_built"], nodes, s["comparisons"])
    assert all(g <= b for g, b in zip(got, bound)), f"{got} exceeds {bound}"
