"""Disagreement (Def. 3.3) and counter-arguments (Def. 3.4).

Two literals h1, h2 disagree iff Π ∪ {h1, h2} is contradictory; with strict rules this holds for more than
complementary pairs.  ⟨A1, h1⟩ counter-argues ⟨A2, h2⟩ at h iff some sub-argument ⟨A, h⟩ of ⟨A2, h2⟩ has a
conclusion h that disagrees with h1.  Sub-arguments range over *every* literal of the closure of Π ∪ A2,
including literals derived by strict rules from its defeasible conclusions.

To find the literals disagreeing with h without testing every literal of the program, candidates are the
strict *ancestors* of the complements of h's consequences, and of the other body literals of strict rules
that h's consequences take part in; each candidate is then checked exactly.
"""

from __future__ import annotations

from typing import Union

from .arguments import Arg, ArgumentBase
from .closure import Closure
from .grounding import GroundProgram


class AssumptionAttack:
    """The point where an argument for L attacks ``target``: its assumption ``not L`` (``literal`` is L's
    id).  It stands among the sub-arguments of a counter-argument pair; such an attack is a proper defeat,
    with no comparison (docs/semantics.md, *Default negation*)."""

    __slots__ = ("literal", "target")

    def __init__(self, literal: int, target: Arg) -> None:
        self.literal = literal
        self.target = target

    def __repr__(self) -> str:
        return f"AssumptionAttack(not {self.literal}, {self.target.id})"


Point = Union[Arg, AssumptionAttack]  # what a counter-argument attacks: a sub-argument or an assumption


class Conflicts:
    def __init__(self, gp: GroundProgram, closure: Closure, args: ArgumentBase) -> None:
        self.gp = gp
        self.closure = closure
        self.args = args
        self._pair: dict[tuple[int, int], bool] = {}
        self._ancestors: dict[int, frozenset[int]] = {}
        self._disagreeing: dict[int, tuple[int, ...]] = {}
        self._attackers: dict[int, tuple[tuple[Arg, Point], ...]] = {}
        self._grouped: dict[int, tuple[tuple[Arg, tuple[Point, ...]], ...]] = {}

    def disagree(self, h1: int, h2: int) -> bool:
        key = (h1, h2) if h1 <= h2 else (h2, h1)
        got = self._pair.get(key)
        if got is None:
            new = self.closure.extend((h1, h2))
            got = not self.closure.is_consistent(new)
            self._pair[key] = got
        return got

    def ancestors(self, z: int) -> frozenset[int]:
        """Literals x whose strict closure (with Π) may contain z (an over-approximation, z included)."""
        got = self._ancestors.get(z)
        if got is not None:
            return got
        got = self.closure.strict_ancestors((z,))
        self._ancestors[z] = got
        return got

    def disagreeing(self, h: int) -> tuple[int, ...]:
        """Every literal that disagrees with ``h`` (and is consistent with Π on its own), in canonical order."""
        got = self._disagreeing.get(h)
        if got is not None:
            return got
        gp, base = self.gp, self.closure.base
        cons = self.closure.extend((h,)) | {h}
        cands: set[int] = set()
        for y in cons:
            cands |= self.ancestors(y ^ 1)
            for rid in gp.strict_by_body.get(y, ()):
                for z in gp.rules[rid].body:
                    if z not in base and z not in cons:
                        cands |= self.ancestors(z)
        out = []
        for x in gp.sorted_literals(cands):
            if x in base or x ^ 1 in base:
                continue
            if not self.closure.is_consistent(self.closure.extend((x,))):
                continue
            if x == h ^ 1 or self.disagree(h, x):  # a complementary pair disagrees with no closure to compute
                out.append(x)
        got = tuple(out)
        self._disagreeing[h] = got
        return got

    def attackers(self, target: Arg) -> set[int]:
        """The ids of the arguments that counter-argue ``target``: those of `counter_arguments`, found
        without its sub-arguments (every literal of ``target``'s closure is the conclusion of one of its
        sub-arguments: a least subset of its rules that derives it)."""
        ids: set[int] = set()
        if self.gp.naf:
            for l in self.args.assumptions(target):
                for attacker in self.args.arguments(l):
                    ids.add(attacker.id)
        for h in target.derived:
            for x in self.disagreeing(h):
                for attacker in self.args.arguments(x):
                    ids.add(attacker.id)
        return ids

    def counter_arguments(self, target: Arg) -> tuple[tuple[Arg, Point], ...]:
        """(attacker, disagreement sub-argument) pairs against ``target``, in a stable order: first the
        attacks on its assumptions (an argument for L against ``not L``, the point an `AssumptionAttack`),
        by assumption in canonical order, then the counter-arguments at its literals."""
        got = self._attackers.get(target.id)
        if got is not None:
            return got
        got = self._attackers[target.id] = tuple(
            (attacker, sub) for attackers, subs in self._at_each(target) for attacker in attackers for sub in subs
        )
        return got

    def grouped(self, target: Arg) -> tuple[tuple[Arg, tuple[Point, ...]], ...]:
        """`counter_arguments` by attacker: (attacker, its sub-arguments of ``target`` in the pairs' order),
        the attackers in the order of their first pair — without building the pairs."""
        got = self._grouped.get(target.id)
        if got is not None:
            return got
        groups: dict[int, tuple[Arg, list[Point]]] = {}
        for attackers, subs in self._at_each(target):
            for attacker in attackers:
                g = groups.get(attacker.id)
                if g is None:
                    groups[attacker.id] = (attacker, list(subs))
                else:
                    g[1].extend(subs)
        got = self._grouped[target.id] = tuple((a, tuple(subs)) for a, subs in groups.values())
        return got

    def _at_each(self, target: Arg):
        """For each literal h of ``target``'s closure in canonical order and each literal x that disagrees
        with h and has arguments: (the arguments for x, the sub-arguments of ``target`` at h).  Before
        them, for each assumption ``not L`` of ``target``: (the arguments for L, the attack point)."""
        if self.gp.naf:
            for l in self.args.assumptions(target):
                attackers = self.args.arguments(l)
                if attackers:
                    yield attackers, (AssumptionAttack(l, target),)
        for h in self.gp.sorted_literals(target.derived):
            against = self.disagreeing(h)
            if not against:
                continue
            subs = None  # the sub-arguments at h, built only if some literal against h has arguments
            for x in against:
                attackers = self.args.arguments(x)
                if not attackers:
                    continue
                if subs is None:
                    subs = self.args.sub_arguments(target, h)
                yield attackers, subs
