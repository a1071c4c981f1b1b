"""Contextual queries (García, Rotstein, Tucat & Simari, KSEM 2007; García et al., Argument & Computation
2020): a query sent together with private knowledge, answered against the program as the context changes
it, while the program itself never changes.

A context is a sequence of sets, applied in order, each with an operator:

``+`` the context prevails
    its facts are added, and the facts of the program complementary to them are left out (for this query);
``*`` the program prevails
    its facts are added, except those whose complement is a fact of the program (those are ignored);
``-`` removal
    the listed facts are left out of the program (a listed fact the program does not have is ignored).

A ``+`` or ``*`` set may also hold defeasible rules, which are added.  It may hold no strict rule (Π is
the server's: a context changes what is perceived, not what is necessary), no priority and no
``#include`` (no file access from a request).  A ``+`` or ``*`` set holding two complementary facts is
invalid.  Each set applies to the result of the sets before it; `ContextReport` says what was added, left
out and ignored, and why.  The result must still be a DeLP program: a Π made contradictory by the
context's facts is reported as for any program (`ContradictoryStrictPart`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Iterable

from .errors import ProgramError
from .program import Program
from .source import DEFAULT_MAX_INPUT_BYTES
from .terms import Literal, Position, Rule, RuleKind

MAX_CONTEXT_SETS = 64


class ContextOp(str, Enum):
    PREVAIL = "+"  # the context prevails
    PROGRAM = "*"  # the program prevails
    REMOVE = "-"  # leave out


class InvalidContext(ProgramError):
    """A context that cannot be applied: a bad operator, a clause a context may not hold, complementary
    facts in one set.  ``literals`` names the complementary pair, when that is the fault."""

    def __init__(self, message: str, position: Position | None = None, hint: str | None = None,
                 literals: tuple[Literal, ...] = ()) -> None:
        self.literals = literals
        super().__init__(message, position, hint)

    def __reduce__(self):
        return (type(self), (self.message, self.position, self.hint, self.literals))


@dataclass(frozen=True, slots=True)
class ContextSet:
    """One set of a context: its operator, its ground facts and (for ``+`` and ``*``) defeasible rules."""

    op: ContextOp
    facts: tuple[Rule, ...] = ()
    rules: tuple[Rule, ...] = ()

    @classmethod
    def parse(cls, op: str | ContextOp, clauses: str, source: str = "<context>",
              max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> "ContextSet":
        """Read a set from its operator and clauses (``"self(khep1). near(box1, khep1)."``)."""
        try:
            kind = ContextOp(op)
        except ValueError:
            raise InvalidContext(
                f"unknown context operator {op!r}", None,
                hint="'+' (the context prevails), '*' (the program prevails) or '-' (leave facts out)",
            ) from None
        prog = Program.from_text(clauses, source=source, max_input_bytes=max_input_bytes, includes=False)
        if prog.priorities:
            raise InvalidContext("a context cannot declare priorities", prog.priorities[0].position,
                                 hint="priorities belong to the program")
        facts: list[Rule] = []
        rules: list[Rule] = []
        for r in prog.rules:
            if r.kind is RuleKind.FACT and r.head.is_ground and not r.body:
                facts.append(r)
            elif r.kind is RuleKind.FACT:
                raise InvalidContext(f"a context fact must be ground: {r.head}", r.position,
                                     hint="write the fact with constants only")
            elif r.kind is RuleKind.DEFEASIBLE and kind is not ContextOp.REMOVE:
                rules.append(r)
            elif r.kind is RuleKind.DEFEASIBLE:
                raise InvalidContext("a '-' context set lists facts to leave out, not rules", r.position,
                                     hint="add rules with a '+' or '*' set")
            else:
                raise InvalidContext(
                    "a context holds facts and defeasible rules, not strict rules", r.position,
                    hint="strict rules are the program's; write the rule with '-<' to add it defeasibly",
                )
        if kind is not ContextOp.REMOVE:
            heads: dict[Literal, Rule] = {}
            for f in facts:
                other = heads.get(f.head.complement())
                if other is not None:
                    raise InvalidContext(
                        f"the '{kind.value}' context set holds both {other.head} and {f.head}",
                        f.position,
                        hint="a set adds facts together: it cannot hold a literal and its complement",
                        literals=(other.head, f.head),
                    )
                heads.setdefault(f.head, f)
        return cls(kind, tuple(facts), tuple(rules))

    def __str__(self) -> str:
        return " ".join([self.op.value] + [str(r) for r in self.facts + self.rules])


@dataclass(frozen=True, slots=True)
class Context:
    """A sequence of `ContextSet`, applied in order.  Hashable: the key of a contextual engine."""

    sets: tuple[ContextSet, ...] = ()

    @classmethod
    def parse(cls, specs: Iterable[str | tuple[str, str]], max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> "Context":
        """From ``"+ self(khep1). near(box1, khep1)."`` strings (the operator first) or ``(op, clauses)``
        pairs, in order."""
        sets = []
        for i, spec in enumerate(specs, 1):
            if i > MAX_CONTEXT_SETS:
                raise InvalidContext(f"a context has at most {MAX_CONTEXT_SETS} sets")
            if isinstance(spec, tuple):
                op, clauses = spec
            else:
                text = spec.lstrip()
                op, clauses = text[:1], text[1:]
            sets.append(ContextSet.parse(op, clauses, f"<context {i}>", max_input_bytes))
        return cls(tuple(sets))

    def __bool__(self) -> bool:
        return bool(self.sets)


@dataclass(frozen=True, slots=True)
class Ignored:
    """A clause of the context that changed nothing, and why."""

    clause: Rule
    reason: str


@dataclass(frozen=True, slots=True)
class ContextReport:
    """What a context did to the program: the clauses it added, the program facts it left out, and the
    context clauses it ignored (with the reason)."""

    added: tuple[Rule, ...] = ()
    left_out: tuple[Rule, ...] = ()
    ignored: tuple[Ignored, ...] = ()


def apply(program: Program, context: Context) -> tuple[Program, ContextReport]:
    """The program as ``context`` changes it (a new `Program`; ``program`` is not changed), and the
    report.  The program's clauses keep their order; added facts and rules follow them, in the context's
    order."""
    facts: dict[Literal, Rule] = {}  # the current facts, by head (a fact written twice is kept once here)
    dropped: set[Literal] = set()  # program facts left out
    order: list[Rule] = []
    for r in program.rules:
        if r.kind is RuleKind.FACT and r.head.is_ground and not r.body:
            facts.setdefault(r.head, r)
    added: dict[Literal, Rule] = {}
    added_rules: list[Rule] = []
    left_out: list[Rule] = []
    ignored: list[Ignored] = []
    have_rules = {r for r in program.rules if r.kind is RuleKind.DEFEASIBLE}

    def leave_out(head: Literal) -> None:
        f = facts.pop(head)
        if head in added:
            del added[head]  # added by an earlier set, left out by a later one
        else:
            dropped.add(head)
            left_out.append(f)

    for s in context.sets:
        for f in s.facts:
            h = f.head
            if s.op is ContextOp.REMOVE:
                if h in facts:
                    leave_out(h)
                else:
                    ignored.append(Ignored(f, "not a fact of the program"))
                continue
            comp = h.complement()
            if s.op is ContextOp.PROGRAM and comp in facts:
                ignored.append(Ignored(f, f"the program holds {comp}"))
                continue
            if comp in facts:  # '+': the context prevails
                leave_out(comp)
            if h in facts:
                ignored.append(Ignored(f, "already a fact"))
                continue
            facts[h] = f
            if h in dropped:  # left out by an earlier set, given back
                dropped.discard(h)
                left_out = [x for x in left_out if x.head != h]
            else:
                added[h] = f
        for r in s.rules:
            if r in have_rules:
                ignored.append(Ignored(r, "already a rule"))
                continue
            have_rules.add(r)
            added_rules.append(r)
    for r in program.rules:
        if r.kind is RuleKind.FACT and r.head.is_ground and not r.body and r.head in dropped:
            continue
        order.append(r)
    new = Program(tuple(order) + tuple(added.values()) + tuple(added_rules), program.priorities)
    return new, ContextReport(tuple(added.values()) + tuple(added_rules), tuple(left_out), tuple(ignored))


def describe(report: ContextReport) -> dict[str, list]:
    """The report as plain data (the JSON of `delp query --json` and of the server)."""
    return {
        "added": [str(r) for r in report.added],
        "left_out": [str(r) for r in report.left_out],
        "ignored": [{"clause": str(i.clause), "reason": i.reason} for i in report.ignored],
    }


__all__ = ["Context", "ContextOp", "ContextReport", "ContextSet", "Ignored", "InvalidContext", "apply", "describe"]
