"""A client of delp's public API, as a user would write it, checked by mypy (tests/test_typing.py).

It is type-checked, never run: every attribute and call here must be known to a type checker from the
types delp ships (py.typed), so that a user's own checker accepts such code.
"""

from __future__ import annotations

from pathlib import Path

from delp import (
    Answer,
    Argument,
    Budget,
    BudgetExceeded,
    DelpError,
    GroundRule,
    Literal,
    Mark,
    Program,
    Reasoner,
    Status,
    Step,
    TreeNode,
    parse_query,
)


def labels(a: Argument) -> list[str | None]:
    rules: tuple[GroundRule, ...] = a.rules
    return [r.label for r in rules]


def heads(a: Argument) -> list[int]:
    return [r.head for r in a.rules] + [b for r in a.rules for b in r.body]


def shown(a: Argument) -> str:
    steps: tuple[Step, ...] = a.derivation
    first: Literal = steps[0].literal
    return f"{a.conclusion} {sorted(a.rule_ids)} {a.key} {first} {a.rules[0].display.text()} {a.is_strict}"


def marks(t: TreeNode) -> list[Mark]:
    deepest = max(len(line) for line in t.lines())
    return [t.mark] * (deepest > 0) + [m for c in t.children for m in marks(c)]


def answer(path: Path, query: str) -> Status:
    program = Program.from_files([path]) + Program.from_text("near(box1, store).", source="extra.delp")
    r = Reasoner(program, criterion="specificity", budget=Budget(seconds=10.0, max_tree_nodes=1000))
    try:
        a: Answer = r.query(query, explain=True)
    except BudgetExceeded as e:
        raise SystemExit(str(e)) from e
    except DelpError as e:
        raise SystemExit(str(e)) from e
    if a.warranting is not None:
        labels(a.warranting)
    for t in a.trees:
        marks(t)
    for arg in a.arguments + a.complement_arguments:
        for d, kind, sub in r.defeaters(arg):
            r.better(d, sub)
        for n in r.non_defeaters(arg):
            shown(n.attacker)
    counts: dict[str, int] = r.stats()
    lit: Literal = parse_query(query)[0]
    statuses: list[Status] = [r.status(lit)] + [x.status for x in r.query_instances("choose(X)")]
    return statuses[0] if counts["comparisons"] >= 0 else a.status
