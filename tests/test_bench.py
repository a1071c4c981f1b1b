"""bench/: the arena benchmark's report runs and its counts add up (no timing is asserted)."""

import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parent.parent / "bench"
sys.path.insert(0, str(BENCH))

import arena_decision  # noqa: E402


def test_the_arena_report_has_a_row_per_case_whose_statuses_add_up():
    lines = arena_decision.report(cases=((6, 0), (6, 1)), repeat=1)
    header = next(l for l in lines if l.startswith("| boxes |"))
    cols = [c.strip() for c in header.strip("|").split("|")]
    rows = [dict(zip(cols, (c.strip() for c in l.strip("|").split("|")))) for l in lines if l.startswith("| 6 |")]
    assert [r["level"] for r in rows] == ["0", "1"]
    for r in rows:
        programs = int(r["programs"].split()[0])
        # level 0: khep1's own program; level 1: its own and the three modelled robots' level-0 programs
        assert programs == (1 if r["level"] == "0" else 4)
        # every choose query of every program is either searched or read off by symmetry
        assert int(r["searched"]) + int(r["read off"]) == 6 * programs
        assert r["over budget"] == "0" and r["chosen"].startswith("box")
    growth = [l for l in lines if l.startswith("| 0 | 6 |") or l.startswith("| 1 | 6 |")]
    assert len(growth) == 2  # the per-query table has both levels
