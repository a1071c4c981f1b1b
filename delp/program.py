"""A DeLP program as written: its clauses and priority declarations, read from text or files.

`Program` is immutable.  Includes are expanded when a program is read, so a `Program` is a flat sequence
of rules; ``str(program)`` prints it in canonical syntax and parses back to an equal program.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator, Sequence

from .budget import Budget, Meter, no_cyclic_gc
from .builtins import check_rule
from .errors import DelpError, ProgramError
from .source import DEFAULT_MAX_INPUT_BYTES, InputCap, check_text, read_file, read_stdin
from .syntax import Include, parse_statements
from .terms import Literal, Priority, Rule, RuleKind


@dataclass(frozen=True, slots=True)
class Program:
    """Clauses (facts, strict and defeasible rules) and priority declarations, in source order."""

    rules: tuple[Rule, ...] = ()
    priorities: tuple[Priority, ...] = ()

    def __post_init__(self) -> None:
        _validate(self)

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def from_text(
        cls,
        text: str,
        source: str = "<string>",
        base_dir: str | os.PathLike | None = None,
        max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES,
        includes: bool = True,
        budget: Budget | None = None,
    ) -> "Program":
        """Parse a program; ``#include`` paths are resolved against ``base_dir`` (default: cwd).

        ``max_input_bytes`` caps the text and every file it includes, together (`delp.source`);
        ``includes=False`` refuses ``#include`` (no file access: a text from a request); ``budget``: its
        time and memory limits bound the parsing too."""
        rules: list[Rule] = []
        prios: list[Priority] = []
        base = os.fsdecode(base_dir) if base_dir is not None else os.getcwd()
        cap = InputCap(max_input_bytes)
        check_text(text, cap, source)
        with no_cyclic_gc(), _parsing(budget) as tick:
            _expand(text, source, base, rules, prios, (), cap if includes else None, tick)
            return cls(tuple(rules), tuple(prios))

    @classmethod
    def from_file(cls, path: str | os.PathLike, max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES,
                  budget: Budget | None = None) -> "Program":
        return cls.from_files([path], max_input_bytes, budget)

    @classmethod
    def from_files(
        cls, paths: Iterable[str | os.PathLike], max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES,
        budget: Budget | None = None,
    ) -> "Program":
        """Read and combine several files in order (``-`` reads standard input).  Only regular files and
        standard input are read, ``max_input_bytes`` in all (`delp.source`); ``budget``: its time and
        memory limits bound the reading and parsing too."""
        rules: list[Rule] = []
        prios: list[Priority] = []
        cap = InputCap(max_input_bytes)
        with no_cyclic_gc(), _parsing(budget) as tick:
            for p in paths:
                if str(p) == "-":
                    _expand(read_stdin(cap), "<stdin>", os.getcwd(), rules, prios, (), cap, tick)
                    continue
                path = os.fsdecode(p)
                text = read_file(path, cap, None, str(p))
                _expand(text, str(p), os.path.dirname(path), rules, prios, (os.path.realpath(path),), cap, tick)
            return cls(tuple(rules), tuple(prios))

    def __add__(self, other: "Program") -> "Program":
        if not isinstance(other, Program):
            return NotImplemented
        return Program(self.rules + other.rules, self.priorities + other.priorities)

    # --- views ----------------------------------------------------------------------------------
    @property
    def facts(self) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if r.kind is RuleKind.FACT)

    @property
    def strict_rules(self) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if r.kind is RuleKind.STRICT)

    @property
    def defeasible_rules(self) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if r.kind is RuleKind.DEFEASIBLE)

    def fact_labels(self) -> dict[Literal, str]:
        """Each labelled ground fact's literal -> its label (the first, if it is written twice): the paper's
        numbers in programs/paper/, which explanations show beside the facts of a derivation."""
        out: dict[Literal, str] = {}
        for rule in self.rules:
            if rule.kind is RuleKind.FACT and rule.label is not None and rule.head.is_ground:
                out.setdefault(rule.head, rule.label)
        return out

    def __str__(self) -> str:
        lines = [str(r) for r in self.rules] + [str(p) for p in self.priorities]
        return "\n".join(lines) + ("\n" if lines else "")


MAX_INCLUDE_DEPTH = 64  # files open in one chain of #include


@contextmanager
def _parsing(budget: Budget | None) -> Iterator[Callable[[], None] | None]:
    """The budget check of a parse (its clock and memory baseline start now), or None without a budget."""
    if budget is None:
        yield None
        return
    meter = Meter(budget)
    meter.start_query()
    try:
        yield meter.tick_time
    finally:
        meter.stop_query()


def _expand(text: str, source: str, base: str, rules: list, prios: list, stack: tuple, cap: InputCap | None,
            tick: Callable[[], None] | None = None) -> None:
    """Parse ``text`` and expand its includes, depth first (``cap``: the bytes still allowed; None: no
    ``#include`` allowed).  ``base``: the directory the includes are relative to ("" the current one);
    os.path rather than pathlib, which costs 6 ms to import (with urllib.parse) at every start."""
    for st in parse_statements(text, source, tick):
        if isinstance(st, Include):
            if tick is not None:
                tick()  # a diamond of includes reads the same files again and again: each read is work
            if cap is None:
                raise ProgramError(
                    "#include is not allowed here", st.position, hint="a text from a request may not read files"
                )
            target = os.path.join(base, st.path)  # st.path itself if it is absolute
            resolved = os.path.realpath(target)
            if len(stack) >= MAX_INCLUDE_DEPTH:
                raise ProgramError(
                    f"#include nested more than {MAX_INCLUDE_DEPTH} files deep", st.position,
                    hint="is a chain of includes generated without end?",
                )
            if resolved in stack:
                raise ProgramError(f"circular #include of {st.path}", st.position)
            if os.path.isabs(st.path):
                shown = st.path
            elif source.startswith("<"):
                shown = os.path.normpath(target)
            else:  # relative to the including file, as the user named it
                shown = os.path.normpath(os.path.join(os.path.dirname(source), st.path))
            sub = read_file(target, cap, st.position, shown)
            _expand(sub, shown, os.path.dirname(target), rules, prios, stack + (resolved,), cap, tick)
        elif isinstance(st, Priority):
            prios.append(st)
        else:
            rules.append(st)


def _validate(p: Program) -> None:
    labelled: dict[str, Rule] = {}
    for r in p.rules:
        if r.body:
            check_rule(r)
        if r.label is None:
            continue
        prev = labelled.get(r.label)
        if prev is not None:
            raise ProgramError(
                f"the label @{r.label} is used twice (first at {prev.position})",
                r.position,
                hint="labels name one rule each; was a file included twice?",
            )
        labelled[r.label] = r
    edges: dict[str, set[str]] = {}
    declared: dict[tuple[str, str], Priority] = {}
    for pr in p.priorities:
        for name in (pr.higher, pr.lower):
            rule = labelled.get(name)
            if rule is None:
                raise ProgramError(f"the priority names @{name}, but no rule has that label", pr.position)
            if rule.kind is not RuleKind.DEFEASIBLE:
                raise ProgramError(
                    f"the priority names @{name}, which is not a defeasible rule",
                    pr.position,
                    hint="priorities compare defeasible rules only",
                )
        if pr.higher == pr.lower:
            raise ProgramError(f"a rule cannot have priority over itself: @{pr.higher}", pr.position)
        edges.setdefault(pr.higher, set()).add(pr.lower)
        declared.setdefault((pr.higher, pr.lower), pr)
    cycle = _find_cycle(edges)
    if cycle:
        links = [declared[(a, b)] for a, b in zip(cycle, cycle[1:])]
        last = max(links, key=lambda d: (d.position.source, d.position.line, d.position.column) if d.position else ("", 0, 0))
        where = "; ".join(f"@{d.higher} > @{d.lower} at {d.position}" for d in links if d.position)
        raise ProgramError(
            "the priorities form a cycle: " + " > ".join(f"@{c}" for c in cycle) + (f" ({where})" if where else ""),
            last.position,
            hint="rule priorities must be a strict partial order: remove one of these declarations",
        )


def _find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    color: dict[str, int] = {}
    for root in sorted(edges):
        if color.get(root):
            continue
        stack = [(root, iter(sorted(edges.get(root, ()))))]
        path = [root]
        color[root] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                color[node] = 2
                stack.pop()
                path.pop()
                continue
            c = color.get(nxt, 0)
            if c == 1:
                return path[path.index(nxt):] + [nxt]
            if c == 0:
                color[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(sorted(edges.get(nxt, ())))))
    return None


def combine(programs: Sequence[Program]) -> Program:
    out = Program()
    for p in programs:
        out = out + p
    return out


__all__ = ["Program", "combine", "DelpError"]
