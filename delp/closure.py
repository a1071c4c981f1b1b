"""Strict closure: what follows from a set of literals by strict rules (and, on request, some defeasible rules).

`Closure` fixes a *base* (the facts for Π, nothing for Π_G in specificity) and computes its closure once;
`extend` then adds literals and rules to the base incrementally, by counter-based forward chaining
(Dowling–Gallier): each rule keeps the number of its body literals not yet derived, so the cost is linear
in the rules touched.  No recursion: long chains cannot overflow the stack.
"""

from __future__ import annotations

from typing import Iterable

from .grounding import GroundProgram, GroundRule, Id, RuleIds
from .terms import RuleKind


class Closure:
    """Forward chaining over the ground strict rules, from a fixed base (Π's facts, or nothing).

    The ground program may grow (demand-driven grounding, `delp.demand`); `sync` takes in the rules and
    facts added since the last call.  Growth never changes what is already derived: it only adds literals
    whose strict derivation was not yet in the program."""

    def __init__(self, gp: GroundProgram, base: Iterable[int] | None = None) -> None:
        """``base``: the given literals; ``None`` means the program's facts (and those added later)."""
        self.gp = gp
        self._follow_facts = base is None
        self.why: dict[int, int | None] = {}  # literal -> strict rule that derived it in the base (None: given)
        self.base: set[int] = set()
        # for each strict rule, how many body literals lie outside the base
        self.missing: list[int] = []  # by rule id; -1: not a strict rule taken in by `sync`
        self._rules_seen = 0
        self._facts_seen = 0
        self._cache: dict[tuple[frozenset[int], frozenset[int]], frozenset[int]] = {}
        self._forward([] if base is None else [(b, None) for b in base])
        self.sync()

    def sync(self) -> None:
        """Take in the facts and strict rules added to the ground program since the last call."""
        gp = self.gp
        base: set[Id] = self.base  # the ids as objects (`Id`): no int boxed per test (compiled)
        agenda: list[tuple[Id, Id]] = []
        if self._follow_facts:
            facts: list[Id] = gp.facts
            agenda.extend((f, None) for f in facts[self._facts_seen :])
            self._facts_seen = len(facts)
        rules = gp.rules
        missing = self.missing
        missing.extend([-1] * (len(rules) - len(missing)))
        strict = RuleKind.STRICT
        for r in rules[self._rules_seen :] if self._rules_seen else rules:
            if r.kind is not strict:
                continue
            m = 0
            body: tuple[Id, ...] = r.body
            for b in body:
                if b not in base:
                    m += 1
            missing[r.id] = m
            if m == 0:
                agenda.append((r.head, r.id))
        self._rules_seen = len(rules)
        self._forward(agenda)

    def _forward(self, agenda: list[tuple[Id, Id]]) -> None:
        gp, missing = self.gp, self.missing
        base: set[Id] = self.base
        why: dict[Id, Id] = self.why
        by_body: dict[Id, RuleIds] = gp.strict_by_body
        rules = gp.rules
        agenda.reverse()
        while agenda:
            lit, rid = agenda.pop()
            if lit in base:
                continue
            base.add(lit)
            why[lit] = rid
            for r in by_body.get(lit, ()):
                left = missing[r] if r < len(missing) else -1
                if left < 0:  # a rule not yet taken in by `sync`: counted there
                    continue
                left -= 1
                missing[r] = left
                if left == 0:
                    agenda.append((rules[r].head, r))

    def contradiction(self) -> tuple[int, int] | None:
        """A complementary pair in the base, if any (the first in canonical order; the atom first)."""
        base = self.base
        clashing = [lit for lit in base if lit ^ 1 in base]  # only these need the canonical order
        if not clashing:
            return None
        lit = min(clashing, key=self.gp.lit_key)
        c = lit ^ 1
        return (lit, c) if not self.gp.lit(lit).negated else (c, lit)

    def _chain(self, agenda: list[int], counts: dict[int, int], d_by_body: dict[int, list[int]], relevant, goal):
        """Counter-based forward chaining from ``agenda`` (see `_index`): the literals derived outside the
        base; only through rules with a head in ``relevant`` (all if None); None as soon as ``goal`` is
        derived."""
        gp, base, missing = self.gp, self.base, self.missing
        rules = gp.rules
        new: set[int] = set()
        while agenda:
            lit = agenda.pop()
            if lit in base or lit in new:
                continue
            if lit == goal:
                return None
            new.add(lit)
            for r in gp.strict_by_body.get(lit, ()):
                head = rules[r].head
                if relevant is not None and head not in relevant:
                    continue
                left = counts.get(r)
                if left is None:
                    left = missing[r]
                left -= 1
                counts[r] = left
                if left == 0:
                    agenda.append(head)
            for r in d_by_body.get(lit, ()):
                left = counts[r] - 1
                counts[r] = left
                if left == 0:
                    agenda.append(rules[r].head)
        return new

    def _index(self, drules: Iterable[int], agenda: list[int], counts: dict[int, int], heads) -> dict[int, list[int]]:
        """Index the extra rules ``drules`` (those with a head in ``heads``; all if None) by their body
        literals outside the base, for counter-based chaining: a rule's count is its number of such
        literals, and the head of a rule with none goes on the agenda."""
        rules, base = self.gp.rules, self.base
        by_body: dict[int, list[int]] = {}
        for rid in drules:
            r = rules[rid]
            if heads is not None and r.head not in heads:
                continue
            m = 0
            for b in r.body:
                if b not in base:
                    m += 1
                    by_body.setdefault(b, []).append(rid)
            if m == 0:
                agenda.append(r.head)
            else:
                counts[rid] = m
        return by_body

    def extend(self, lits: Iterable[int] = (), drules: Iterable[int] = ()) -> frozenset[int]:
        """Literals derived from base ∪ ``lits`` with the strict rules and the rules ``drules``, minus the base."""
        key = (frozenset(lits), frozenset(drules))
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        base = self.base
        agenda: list[int] = [l for l in key[0] if l not in base]
        counts: dict[int, int] = {}
        d_by_body = self._index(key[1], agenda, counts, None)
        result = frozenset(self._chain(agenda, counts, d_by_body, None, None))
        if len(self._cache) > 200_000:
            self._cache.clear()
        self._cache[key] = result
        return result

    def derives(self, goal: int, lits: Iterable[int], drules: Iterable[int], relevant: frozenset[int]) -> bool:
        """Does base ∪ ``lits`` derive ``goal`` with the strict rules and the rules ``drules``?

        ``relevant`` must hold every literal from which these rules may lead to ``goal`` (``goal`` included;
        see `strict_ancestors`): chaining is confined to the rules whose head is relevant, and stops as soon
        as ``goal`` is derived — the same answer as ``goal in extend(lits, drules)``, at the cost of the
        rules that can matter only."""
        base = self.base
        if goal in base:
            return True
        agenda = [l for l in lits if l in relevant and l not in base]
        counts: dict[int, int] = {}
        d_by_body = self._index(drules, agenda, counts, relevant)
        return self._chain(agenda, counts, d_by_body, relevant, goal) is None

    def consistent_union(self, closed: frozenset[int], lits: frozenset[int]) -> bool:
        """Is base ∪ ``closed`` ∪ ``lits``, closed under the strict rules, free of complementary pairs?

        ``closed`` must be consistent and closed with the base (base ∪ closed is its own strict closure,
        as an `extend` result is), and so must ``lits``.  Then only strict rules with body literals on both
        sides can add anything, so the chaining starts from ``lits`` alone and checks each rule's body
        directly: the cost is that of ``lits`` and the rules it touches, not of ``closed``."""
        base = self.base
        gp = self.gp
        rules = gp.rules
        new: set[int] = set()
        agenda = [l for l in lits if l not in closed]
        while agenda:
            lit = agenda.pop()
            if lit in new or lit in closed or lit in base:
                continue
            c = lit ^ 1
            if c in new or c in closed or c in base:
                return False
            new.add(lit)
            for r in gp.strict_by_body.get(lit, ()):
                rule = rules[r]
                head = rule.head
                if head in new or head in closed or head in base:
                    continue
                for b in rule.body:
                    if b not in new and b not in closed and b not in base:
                        break
                else:
                    agenda.append(head)
        return True

    def is_consistent(self, new: frozenset[int]) -> bool:
        """Is base ∪ new free of complementary pairs (the base itself being consistent)?"""
        base = self.base
        for l in new:
            c = l ^ 1
            if c in new or c in base:
                return False
        return True

    def strict_ancestors(self, seeds) -> frozenset[int]:
        """``seeds`` and every literal from which strict rules may lead to one of them: walking strict
        rules backwards through their body literals outside the base.  An over-approximation of
        {x : closure(base ∪ {x}) meets seeds} (a rule with several such body literals needs them all)."""
        gp, base = self.gp, self.base
        seen = set(seeds)
        todo = list(seen)
        while todo:
            l = todo.pop()
            for rid in gp.strict_by_head.get(l, ()):
                for b in gp.rules[rid].body:
                    if b not in base and b not in seen:
                        seen.add(b)
                        todo.append(b)
        return frozenset(seen)

    def holds(self, lit: int, new: frozenset[int]) -> bool:
        return lit in self.base or lit in new

    def derivation(self, lit: int) -> list[tuple[int, GroundRule | None]]:
        """How the base derives ``lit``: (literal, rule) pairs, premises first."""
        out: list[tuple[int, GroundRule | None]] = []
        seen: set[int] = set()
        stack: list[tuple[int, bool]] = [(lit, False)]
        while stack:
            l, done = stack.pop()
            if done:
                rid = self.why.get(l)
                out.append((l, self.gp.rules[rid] if rid is not None else None))
                continue
            if l in seen:
                continue
            seen.add(l)
            stack.append((l, True))
            rid = self.why.get(l)
            if rid is not None:
                for b in reversed(self.gp.rules[rid].body):
                    stack.append((b, False))
        return out
