"""Defeaters, acceptable argumentation lines, dialectical trees and their marking.

* Proper defeater (Def. 4.1): ⟨A1, h1⟩ counter-argues ⟨A2, h2⟩ at a sub-argument ⟨A, h⟩ and A1 ≻ A.
* Blocking defeater (Def. 4.2): it counter-argues at ⟨A, h⟩ and neither A1 ≻ A nor A ≻ A1.
  An attacker that is proper at some sub-argument is proper; otherwise blocking if blocking at one.
* Acceptable argumentation line (Def. 4.7): the supporting (even positions) and interfering (odd positions)
  sets are each concordant (Π ∪ their rules non-contradictory); no argument is a sub-argument of an
  argument earlier in the line; a blocking defeater is followed by a proper one.  Lines are finite because
  no argument may repeat (it would be a sub-argument of itself).
* Dialectical tree (Def. 5.1): the children of a node are all its defeaters that extend the line from the
  root acceptably.  Marking (Def. 5.2): a leaf is U; an inner node is U iff every child is D.

Trees are built with an explicit stack (no recursion).  In *pruned* mode a node stops exploring its
defeaters as soon as one of them is marked U — the node is D whatever the rest are; a *full* tree explores
everything.  Both give the same marks on the nodes they share, and the same root mark.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from .arguments import Arg, ArgumentBase
from .budget import Meter
from .closure import Closure
from .conflict import Conflicts
from .criteria import Criterion


class DefeatKind(str, Enum):
    PROPER = "proper"
    BLOCKING = "blocking"


class Mark(str, Enum):
    UNDEFEATED = "U"
    DEFEATED = "D"


class Rejection(str, Enum):
    """Why a defeater is not a child in a tree (for explanations)."""

    NOT_CONCORDANT = "concordance"             # its side of the line would become contradictory
    SUB_ARGUMENT = "sub-argument repetition"   # it is a sub-argument of an argument earlier in the line
    BLOCKING_AFTER_BLOCKING = "blocking after blocking"


@dataclass(frozen=True, slots=True)
class Defeat:
    attacker: Arg
    kind: DefeatKind
    sub: Arg  # the disagreement sub-argument of the attacked argument


@dataclass(frozen=True, slots=True)
class NotADefeater:
    """A counter-argument that does not defeat: the attacked sub-argument is better."""

    attacker: Arg
    sub: Arg


@dataclass(slots=True)
class Node:
    argument: Arg
    defeat: Defeat | None  # how this node's argument defeats its parent (None at the root)
    children: list["Node"] = field(default_factory=list)
    mark: Mark = Mark.UNDEFEATED
    # defeaters examined and not admitted: (position in the examined order, defeat, why); see `rejected`
    refused: list[tuple[int, Defeat, Rejection]] = field(default_factory=list)
    pruned: bool = False  # True if defeaters were left unexplored
    # below a blocking defeater, the blocking defeaters among the first `examined` ones of `defeats` are
    # refused too (blocking after blocking) without being looked at one by one
    defeats: tuple = ()
    examined: int = 0

    @property
    def rejected(self) -> list[tuple[Defeat, Rejection]]:
        """The defeaters examined and not admitted to the line, in the order they were examined."""
        out = list(self.refused)
        if self.defeat is not None and self.defeat.kind is DefeatKind.BLOCKING:
            out += [
                (i, d, Rejection.BLOCKING_AFTER_BLOCKING)
                for i, d in enumerate(self.defeats[: self.examined])
                if d.kind is DefeatKind.BLOCKING
            ]
            out.sort(key=lambda t: t[0])
        return [(d, why) for _, d, why in out]


class Dialectic:
    def __init__(
        self,
        args: ArgumentBase,
        conflicts: Conflicts,
        criterion: Criterion,
        closure: Closure,
        meter: Meter,
    ) -> None:
        self.args = args
        self.conflicts = conflicts
        self.criterion = criterion
        self.closure = closure
        self.meter = meter
        self._defeaters: dict[int, tuple[Defeat, ...]] = {}
        self._non_defeaters: dict[int, tuple[NotADefeater, ...]] = {}
        self._concordant: dict[frozenset[int], bool] = {}
        # Marked subtrees by line state (see `tree`): (full, argument, defeat kind, supporting argument ids,
        # interfering argument ids) -> Node.
        self._subtrees: dict[tuple, Node] = {}
        self._ordered: dict[int, tuple[Defeat, ...]] = {}
        self._proper_at: dict[tuple[int, bool], tuple[int, ...]] = {}
        self._supers: dict[int, list] = {}
        self._concordant_with: dict[tuple[frozenset[int], int], bool] = {}  # (side's argument ids, argument)

    # --- defeat ---------------------------------------------------------------------------------
    def defeaters(self, target: Arg) -> tuple[Defeat, ...]:
        got = self._defeaters.get(target.id)
        if got is not None:
            return got
        better = self.criterion.better
        chosen: dict[int, Defeat] = {}
        order: list[int] = []
        refused: dict[int, NotADefeater] = {}
        for attacker, sub in self.conflicts.counter_arguments(target):
            prev = chosen.get(attacker.id)
            if prev is not None and prev.kind is DefeatKind.PROPER:
                continue
            if better(attacker, sub):
                kind = DefeatKind.PROPER
            elif better(sub, attacker):
                refused.setdefault(attacker.id, NotADefeater(attacker, sub))
                continue
            else:
                kind = DefeatKind.BLOCKING
            if prev is None:
                order.append(attacker.id)
            if prev is None or kind is DefeatKind.PROPER:
                chosen[attacker.id] = Defeat(attacker, kind, sub)
        got = tuple(chosen[i] for i in order)
        self._defeaters[target.id] = got
        self._non_defeaters[target.id] = tuple(v for k, v in refused.items() if k not in chosen)
        return got

    def ordered_defeaters(self, target: Arg) -> tuple[Defeat, ...]:
        """The defeaters of ``target`` in the order the pruned search explores them: fewest possible
        replies first (a blocking defeater can only be answered by proper defeaters, Def. 4.7), so that an
        undefeated defeater — which settles ``target`` — tends to be met early.  Ties keep the canonical
        order.  The order changes which nodes are visited, never a mark."""
        got = self._ordered.get(target.id)
        if got is None:

            def replies(d: Defeat) -> int:
                ds = self.defeaters(d.attacker)
                if d.kind is DefeatKind.BLOCKING:
                    return sum(1 for x in ds if x.kind is DefeatKind.PROPER)
                return len(ds)

            got = tuple(sorted(self.defeaters(target), key=replies))
            self._ordered[target.id] = got
        return got

    def _positions(self, target: Arg, after_blocking: bool) -> tuple[int, ...]:
        """Positions in `ordered_defeaters` worth examining: all, or — below a blocking defeater — the
        proper ones only (a blocking one may not follow a blocking one, Def. 4.7)."""
        k = (target.id, after_blocking)
        got = self._proper_at.get(k)
        if got is None:
            ordered = self.ordered_defeaters(target)
            got = tuple(i for i, d in enumerate(ordered) if not after_blocking or d.kind is DefeatKind.PROPER)
            self._proper_at[k] = got
        return got

    def non_defeaters(self, target: Arg) -> tuple[NotADefeater, ...]:
        self.defeaters(target)
        return self._non_defeaters[target.id]

    def concordant(self, rules: frozenset[int]) -> bool:
        got = self._concordant.get(rules)
        if got is None:
            got = self.closure.is_consistent(self.closure.extend((), rules))
            self._concordant[rules] = got
        return got

    # --- trees ----------------------------------------------------------------------------------
    def tree(self, root: Arg, full: bool = False) -> Node:
        """The dialectical tree of ``root``, marked; pruned unless ``full``.

        The subtree below a node depends on the line above it only through the line's *state*: which
        arguments are on the supporting side and which on the interfering side (these decide concordance
        and sub-argument repetition for every later argument) and whether the node is a blocking defeater
        (Def. 4.7).  Lines that reach the same argument in the same state — permutations of the same
        arguments — therefore have the same subtree, which is built once and shared.
        """
        meter = self.meter
        memo = self._subtrees
        if len(memo) > 500_000:
            memo.clear()
        root_key = (full, root.id, None, frozenset((root.id,)), frozenset())
        hit = memo.get(root_key)
        if hit is not None:
            meter.add_tree_node()
            return hit
        meter.add_tree_node()
        top = Node(root, None, defeats=self.ordered_defeaters(root))
        # frame: node, line (args), kinds, supporting rules, interfering rules, positions to examine,
        # next of them, key
        stack: list[list] = [[top, [root], [None], root.rules, frozenset(), self._positions(root, False), 0, root_key]]
        while stack:
            frame = stack[-1]
            node, line, kinds, supp, interf, positions, i, key = frame
            defeats = node.defeats
            if not full and node.children and node.children[-1].mark is Mark.UNDEFEATED:
                # pruned: one undefeated defeater decides this node
                node.mark = Mark.DEFEATED
                node.examined = positions[i - 1] + 1
                node.pruned = node.examined < len(defeats)
                memo[key] = node
                stack.pop()
                continue
            if i >= len(positions):
                node.mark = (
                    Mark.DEFEATED if any(c.mark is Mark.UNDEFEATED for c in node.children) else Mark.UNDEFEATED
                )
                node.examined = len(defeats)
                memo[key] = node
                stack.pop()
                continue
            frame[6] = i + 1
            at = positions[i]
            d = defeats[at]
            why = self._acceptable(d, line, kinds, supp, interf, key)
            if why is not None:
                node.refused.append((at, d, why))
                continue
            meter.add_tree_node()
            pos = len(line)
            _, _, _, ksupp, kinterf = key
            if pos % 2 == 0:
                nsupp, ninterf = supp | d.attacker.rules, interf
                ckey = (full, d.attacker.id, d.kind, ksupp | {d.attacker.id}, kinterf)
            else:
                nsupp, ninterf = supp, interf | d.attacker.rules
                ckey = (full, d.attacker.id, d.kind, ksupp, kinterf | {d.attacker.id})
            shared = memo.get(ckey)
            if shared is not None:
                node.children.append(
                    Node(d.attacker, d, shared.children, shared.mark, shared.refused, shared.pruned, shared.defeats, shared.examined)
                )
                continue
            blocking = d.kind is DefeatKind.BLOCKING
            child = Node(d.attacker, d, defeats=self.ordered_defeaters(d.attacker))
            node.children.append(child)
            stack.append(
                [child, line + [d.attacker], kinds + [d.kind], nsupp, ninterf, self._positions(d.attacker, blocking), 0, ckey]
            )
        return top

    def _containing(self, a: Arg) -> set[int]:
        """Ids of the arguments built so far of which ``a`` is a sub-argument (itself included); kept up
        to date as arguments are built, so a sub-argument test against a line is one set intersection."""
        got = self._supers.get(a.id)
        every = self.args.all
        if got is None:
            got = self._supers[a.id] = [set(), 0]
        ids, seen = got
        if seen < len(every):
            rules = a.rules
            for x in every[seen:]:
                if rules <= x.rules:
                    ids.add(x.id)
            got[1] = len(every)
        return ids

    def _acceptable(self, d: Defeat, line: list[Arg], kinds: list, supp: frozenset[int], interf: frozenset[int], key):
        if kinds[-1] is DefeatKind.BLOCKING and d.kind is DefeatKind.BLOCKING:
            return Rejection.BLOCKING_AFTER_BLOCKING
        a = d.attacker
        got = self._supers.get(a.id)
        within = got[0] if got is not None and got[1] == len(self.args.all) else self._containing(a)
        _, _, _, ksupp, kinterf = key  # the ids of the line's arguments, by side
        if not within.isdisjoint(ksupp) or not within.isdisjoint(kinterf):
            return Rejection.SUB_ARGUMENT
        side, kside = (supp, ksupp) if len(line) % 2 == 0 else (interf, kinterf)
        ck = (kside, a.id)
        ok = self._concordant_with.get(ck)
        if ok is None:
            ok = self._concordant_with[ck] = self.concordant(side | a.rules)
        if not ok:
            return Rejection.NOT_CONCORDANT
        return None
