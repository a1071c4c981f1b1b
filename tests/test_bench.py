"""bench/: the arena benchmark's report runs and its counts add up (no timing is asserted)."""

import sys
from pathlib import Path

import pytest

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


def test_the_quotient_bound_keeps_k_boxes_per_class_and_every_rule():
    import quotient_bound

    text = """@52 choose(X) -< diff(X, Y), pref(X, Y).
self(khep1). robot(khep1).
box(box1). small(box1). near(box1, store).
box(box2). small(box2). near(box2, store).
box(box3). small(box3). near(box3, store). far(box3, khep2).
box(box4). big(box4).
"""
    text = text.replace(". ", ".\n")
    # box1-box3 are alike (small, near the store; far from khep2, who is not self, does not count); box4
    # is alone in its class
    small, kept, classes = quotient_bound.truncate(text, 2)
    assert (kept, classes) == (["box1", "box2", "box4"], 2)
    assert "@52 choose(X) -< diff(X, Y), pref(X, Y)." in small and "self(khep1)." in small
    assert "box3" not in small and "big(box4)." in small


def test_lubm_answers_equal_clingos_model():
    # bench/lubm.py's yardstick: every literal of the query predicates that delp answers YES is an atom
    # of clingo's (unique) model of the same definite program, and conversely — on one small department
    # (the benchmark checks the same at every size it measures)
    pytest.importorskip("clingo")
    import lubm

    d = lubm.run_delp(1, seed=3, departments=1)
    c = lubm.run_clingo(1, seed=3, departments=1)
    assert d["yes"] == c["yes"] and len(d["yes"]) == d["answers"] > 500
    # the ontology's rules did their work: a full professor is a professor, a faculty member, an employee
    # and a person; the head of the department is its chair
    assert {"professor(fu0_d0_u0)", "faculty(fu0_d0_u0)", "employee(fu0_d0_u0)", "person(fu0_d0_u0)",
            "chair(fu0_d0_u0)"} <= set(d["yes"])


def test_the_server_load_section_replaces_only_itself(tmp_path):
    import run
    import server_load

    doc = tmp_path / "benchmarks.md"
    doc.write_text("# Benchmarks\n\n## A\n\nfirst\n\n## B\n\nsecond\n", encoding="utf-8")
    server_load.write_section(doc, [server_load.SECTION, "", "| old |"])
    server_load.write_section(doc, [server_load.SECTION, "", "| new |"])
    text = doc.read_text(encoding="utf-8")
    assert text == f"# Benchmarks\n\n## A\n\nfirst\n\n## B\n\nsecond\n\n{server_load.SECTION}\n\n| new |\n"
    # bench/run.py rewrites the file but keeps the section
    assert run._kept_sections(doc) == f"{server_load.SECTION}\n\n| new |\n"
    doc.write_text(f"# B\n\n{server_load.SECTION}\n\n| x |\n\n## After\n\nkept\n", encoding="utf-8")
    server_load.write_section(doc, [server_load.SECTION, "", "| y |"])
    assert doc.read_text(encoding="utf-8") == f"# B\n\n{server_load.SECTION}\n\n| y |\n\n## After\n\nkept\n"
