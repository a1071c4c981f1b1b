"""Shared helpers for the test suite (importable as `helpers`: pytest puts tests/ on sys.path)."""

from __future__ import annotations

from pathlib import Path

from delp import Program, Reasoner

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = ROOT / "programs"


def reasoner(text: str, criterion: str = "specificity", grounding: str = "demand") -> Reasoner:
    return Reasoner(Program.from_text(text), criterion, grounding=grounding)


def answer(text: str, query: str, criterion: str = "specificity") -> str:
    return reasoner(text, criterion).query(query).status.value


def with_all_arguments(clauses: list[str]) -> Reasoner | None:
    """A reasoner for the clauses (`strategies.clauses`) with the arguments of every literal of their
    language built; None if Π is contradictory."""
    from delp import ContradictoryStrictPart
    from strategies import all_literals

    try:
        r = Reasoner(Program.from_text("\n".join(clauses)))
    except ContradictoryStrictPart:
        return None
    for l in all_literals():
        r.arguments(l)
    return r
