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
#           candidate argument sets examined)
BOUNDS = {
    "example1.delp": (37, 27, 34, 45),
    "example2.delp": (87, 96, 87, 109),
    "example3_khep1.delp": (87, 96, 87, 109),
    "example3_khep1_modelling.delp": (85, 100, 101, 132),
    "example3_khep2.delp": (99, 96, 111, 109),
}
# (ground rules the queries demanded, arguments, tree nodes, comparisons) for every choose(boxN) query of
# a 16-box arena decision: before lazy classification of counter-arguments it took 2,932 comparisons
ARENA_BOUND = (3_106, 460, 678, 728)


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


def test_arena_sized_work_is_bounded():
    path = Path(__file__).parent / "data" / "arena16_level0.delp"
    r = Reasoner(Program.from_files([path]), grounding="demand")
    nodes = 0
    for i in range(1, 17):
        r.query(f"choose(box{i})")
        nodes += r.meter.tree_nodes
    s = r.stats()
    got = (s["ground_rules"], s["arguments_built"], nodes, s["comparisons"])
    assert all(g <= b for g, b in zip(got, ARENA_BOUND)), f"{got} exceeds {ARENA_BOUND}"
