"""Symmetry: a query answered once answers every query that a symmetry of the program maps it to.

**The law.**  Let σ be a permutation of the program's *symbol* constants that fixes every constant written
in a rule (facts aside) and maps the set of facts onto itself.  Then σ maps the program onto itself, and
every notion of DeLP — derivation, argument (minimality, consistency with Π), disagreement,
counter-argument, generalized specificity (Π_G and F are mapped onto themselves), rule priorities (ground
rules keep their labels), defeat, acceptable lines, marking, warrant — is defined by the shape of ground
rules, never by the name of a constant.  So σ maps the arguments for q onto those for σ(q), its trees onto
theirs, and the status of σ(q) is the status of q.  Built-ins agree: ``diff``, ``=`` and ``!=`` compare
constants for identity, which a permutation preserves, and ``<``, ``=<``, ``>``, ``>=`` hold between integers
only, which σ never moves.

**Relevant facts only.**  A whole camera frame is rarely symmetric: ``far(box3, khep2)`` tells box3 from
box7 even where robot khep1's reasoning never looks at khep2.  With demand-driven grounding
(`delp.demand`) the answer to q depends only on its relevance cone, and the cone is built from q by a
tabled evaluation whose only contact with the facts is its *calls* — patterns such as ``near(_, store)``,
each matched against the fact table.  If every call c made so far (they include every call of q's cone)
satisfies facts(σ(c)) = σ(facts(c)), then the evaluation from σ(q) is the σ-image of the one from q (the
rules and the Herbrand universe are σ-invariant), so the cone of σ(q) is the σ-image of the cone of q, and
status(σ(q)) = status(q) by the law applied to the cone.  That condition holds as soon as, for every fact f
that σ moves, *if f or σ(f) is matched by a call made so far, σ(f) is a fact*: for a fact g matched by
σ(c), σ(g) is matched by c; each direction of the equality then follows.  Checking it touches only the facts
that mention a moved constant: a few per box in the arena.

`Symmetry.mapping` proposes σ from two queries (the involution that swaps their differing constants) and
`Symmetry.preserves` checks it.  `delp.Reasoner.status` uses them; docs/semantics.md, *Symmetry*, has the
argument at length.
"""

from __future__ import annotations

from itertools import product
from typing import Iterable

from .grounding import Key, _key
from .program import Program
from .terms import Const, Literal, RuleKind

Fact = tuple[Key, tuple]  # (key, raw constant values)
MAX_TOUCH_ARITY = 10  # above this, a fact counts as matched (the check only gets stricter)


class Symmetry:
    """Symmetries of one program's facts, checked against what a reasoner has looked at so far.

    ``calls``: the set of calls ``(key, pattern)`` (a pattern has None where it is open) that demand-driven
    grounding has matched against the facts; None when the program was ground whole, where every fact
    counts as matched (σ must then map all the facts onto themselves).
    """

    def __init__(self, program: Program, calls: set | None) -> None:
        self.calls = calls
        self.facts: set[Fact] = set()
        self.by_constant: dict[object, list[Fact]] = {}
        fixed: set = set()
        for r in program.rules:
            if r.kind is RuleKind.FACT and r.head.is_ground:
                f = (_key(r.head), tuple(a.value for a in r.head.args))
                if f in self.facts:
                    continue
                self.facts.add(f)
                for v in dict.fromkeys(f[1]):
                    self.by_constant.setdefault(v, []).append(f)
                continue
            for lit in (r.head, *r.body):
                terms = lit.args if type(lit) is Literal else (lit.left, lit.right)
                fixed.update(t.value for t in terms if type(t) is Const)
        self.fixed = frozenset(fixed)  # constants written in rules: a symmetry must not move them
        self._masks: dict[int, tuple[tuple[bool, ...], ...]] = {}

    def mapping(self, source: Literal, target: Literal) -> dict | None:
        """The involution σ with σ(source) = target that moves only the constants in which they differ
        (each pair swapped), or None if there is none or it would move a constant that must stay put."""
        if source.predicate != target.predicate or source.negated != target.negated or source.arity != target.arity:
            return None
        s: dict = {}
        for x, y in zip(source.args, target.args):
            x, y = x.value, y.value
            if x == y:
                if s.setdefault(x, x) != x:
                    return None
                continue
            if type(x) is not str or type(y) is not str or x in self.fixed or y in self.fixed:
                return None
            if s.setdefault(x, y) != y or s.setdefault(y, x) != x:
                return None
        moved = {k: v for k, v in s.items() if k != v}
        return moved or None

    def preserves(self, sigma: dict) -> bool:
        """Does σ satisfy the condition of the module docstring (so that it maps answers onto answers)?"""
        seen: set[Fact] = set()
        facts = self.facts
        for c in sigma:
            for f in self.by_constant.get(c, ()):
                if f in seen:
                    continue
                seen.add(f)
                key, args = f
                image = (key, tuple([sigma.get(v, v) for v in args]))
                if image in facts:
                    continue
                if self._matched(f) or self._matched(image):
                    return False
        return True

    def _matched(self, f: Fact) -> bool:
        calls = self.calls
        if calls is None:
            return True
        key, args = f
        n = len(args)
        if n > MAX_TOUCH_ARITY:
            return True
        masks = self._masks.get(n)
        if masks is None:
            masks = self._masks[n] = tuple(product((False, True), repeat=n))
        for m in masks:
            if (key, tuple([None if o else a for a, o in zip(args, m)])) in calls:
                return True
        return False


    def source(self, computed: Iterable[Literal], query: Literal) -> Literal | None:
        """The first of ``computed`` (queries answered by search) that a checked symmetry maps onto
        ``query``, or None."""
        for src in computed:
            sigma = self.mapping(src, query)
            if sigma is not None and self.preserves(sigma):
                return src
        return None
