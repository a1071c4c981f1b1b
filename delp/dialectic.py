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
everything.  Both give the same marks on the nodes they share, and the same root mark.  The pruned search
classifies counter-arguments into defeaters lazily, one attacker at a time (`_sequence`), so that the
comparisons behind the attackers it never reaches are not made; below a blocking defeater it examines only
proper defeaters; before descending below a node it looks one move ahead for a defeater with no acceptable
reply (`_look`).  Subtrees are shared between lines in the same state (see `tree`).  For answers that keep
no trees, a node may also be marked U by a certificate — a reply strategy checked in polynomial time
(`_certificate`) — where its tree would hold one subtree per subset of alike defeaters; and a node passes
over the defeaters that a symmetry fixing the query and the line maps from one it took before (`_orbit`,
`delp.symmetry`, *Within one tree*): their subtrees are images of that one's, with its mark.
"""

from __future__ import annotations

from bisect import bisect_left
from enum import Enum
from typing import TYPE_CHECKING, Final, Sequence, final

from .arguments import Arg, ArgumentBase
from .budget import Meter
from .closure import Closure
from .conflict import AssumptionAttack, Conflicts
from .criteria import Criterion

if TYPE_CHECKING:
    from .symmetry import Twins


CERTIFY_ATTEMPTS = 2  # certificates tried per argument before giving up on it (`Dialectic._certify`)
CERTIFY_LIMIT = 512  # replies a certificate may hold
CERTIFY_AFTER = 128  # tree nodes a query visits before certificates are tried (`Dialectic._certifying`)
CERTIFY_WIDE = 24  # or attackers of a node from which they are tried at once
ORBIT_WIDE = 16  # attackers of a node from which its defeaters are grouped into orbits (`Dialectic._orbit`)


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


@final
class Defeat:
    """A defeat of the argument of a tree node: ``attacker`` defeats it at its sub-argument ``sub``
    (immutable: the attributes are `Final`, see delp.terms)."""

    __slots__ = ("attacker", "kind", "sub", "assumption")

    def __init__(self, attacker: Arg, kind: DefeatKind, sub: Arg, assumption: int | None = None) -> None:
        self.attacker: Final = attacker
        self.kind: Final = kind
        self.sub: Final = sub  # the disagreement sub-argument of the attacked argument (the argument itself for an assumption)
        # an attack on an assumption: the literal L (id) of the attacked ``not L``, the attacker's conclusion;
        # always a proper defeat, with no comparison (docs/semantics.md, *Default negation*)
        self.assumption: Final = assumption

    def _ident(self) -> tuple:
        return (self.attacker, self.kind, self.sub, self.assumption)

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Defeat:
            return NotImplemented
        return self._ident() == other._ident()

    def __hash__(self) -> int:
        return hash(self._ident())

    def __repr__(self) -> str:
        return f"Defeat(attacker={self.attacker!r}, kind={self.kind!r}, sub={self.sub!r}, assumption={self.assumption!r})"


@final
class NotADefeater:
    """A counter-argument that does not defeat: the attacked sub-argument is better."""

    __slots__ = ("attacker", "sub")

    def __init__(self, attacker: Arg, sub: Arg) -> None:
        self.attacker: Final = attacker
        self.sub: Final = sub

    def __eq__(self, other: object) -> bool:
        if type(other) is not NotADefeater:
            return NotImplemented
        return self.attacker == other.attacker and self.sub == other.sub

    def __hash__(self) -> int:
        return hash((self.attacker, self.sub))

    def __repr__(self) -> str:
        return f"NotADefeater(attacker={self.attacker!r}, sub={self.sub!r})"


@final
class Node:
    """A node of a dialectical tree: its argument, the defeat by which it attacks its parent, its
    children and mark (mutable while the tree is built and marked)."""

    __slots__ = ("argument", "defeat", "children", "mark", "refused", "pruned", "defeats", "examined", "certified")

    def __init__(
        self,
        argument: Arg,
        defeat: Defeat | None,
        children: "list[Node] | None" = None,
        mark: Mark = Mark.UNDEFEATED,
        refused: list[tuple[int, Defeat, Rejection]] | None = None,
        pruned: bool = False,
        defeats: "Sequence[Defeat]" = (),
        examined: int = 0,
        certified: bool = False,
    ) -> None:
        self.argument = argument
        self.defeat = defeat  # how this node's argument defeats its parent (None at the root)
        self.children: list[Node] = [] if children is None else children
        self.mark = mark
        # defeaters examined and not admitted: (position in the examined order, defeat, why); see `rejected`
        self.refused: list[tuple[int, Defeat, Rejection]] = [] if refused is None else refused
        self.pruned = pruned  # True if defeaters were left unexplored
        # below a blocking defeater, the blocking defeaters among the first `examined` ones of `defeats` are
        # refused too (blocking after blocking) without being looked at one by one
        self.defeats = defeats  # a tuple, or a `_Lazy`'s list of the defeaters classified so far
        self.examined = examined
        # marked U by a certificate (`Dialectic._certificate`) instead of by exploring its defeaters
        self.certified = certified

    def __repr__(self) -> str:
        return f"Node(argument={self.argument!r}, mark={self.mark!r}, children={len(self.children)})"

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


class _Lazy:
    """Counter-arguments grouped by attacker, classified into defeaters on demand (``done``) by
    ``classify(better, attacker, subs)`` (`_classify` or `_classify_proper`) with the criterion's
    ``better``.  It holds no reference to the `Dialectic` that keeps it (a cycle would leave every dropped
    `Reasoner` to the cyclic collector)."""

    __slots__ = ("groups", "classify", "better", "next", "done", "group_of", "proper")

    def __init__(self, groups: list, classify, better) -> None:
        self.groups = groups
        self.classify = classify
        self.better = better
        self.next = 0
        self.done: list[Defeat] = []
        self.group_of: list[int] = []  # for each defeater in ``done``, the index of its group
        self.proper: list[int] = []  # the positions in ``done`` of the proper defeaters

    def grow(self) -> bool:
        """Classify the next attacker group; False when none is left."""
        if self.next >= len(self.groups):
            return False
        attacker, subs = self.groups[self.next]
        self.next += 1
        d = self.classify(self.better, attacker, subs)
        if d is not None:
            if d.kind is DefeatKind.PROPER:
                self.proper.append(len(self.done))
            self.done.append(d)
            self.group_of.append(self.next - 1)
        return True


def _classify(better, attacker: Arg, subs: Sequence[Arg]) -> Defeat | None:
    """As `Dialectic.defeaters` does for one attacker: proper at its first sub-argument it beats, else
    blocking at the first one it is incomparable with, else no defeater."""
    blocking = None
    for sub in subs:
        if better(attacker, sub):
            return Defeat(attacker, DefeatKind.PROPER, sub)
        if blocking is None and not better(sub, attacker):
            blocking = sub
    return Defeat(attacker, DefeatKind.BLOCKING, blocking) if blocking is not None else None


def _classify_naf(better, attacker: Arg, subs: Sequence) -> Defeat | None:
    """`_classify` for programs with default negation: an attack on an assumption (first among an
    attacker's points, `Conflicts.counter_arguments`) is a proper defeat, with no comparison."""
    p = subs[0]
    if type(p) is AssumptionAttack:
        return Defeat(attacker, DefeatKind.PROPER, p.target, p.literal)
    return _classify(better, attacker, subs)


def _classify_proper_naf(better, attacker: Arg, subs: Sequence) -> Defeat | None:
    p = subs[0]
    if type(p) is AssumptionAttack:
        return Defeat(attacker, DefeatKind.PROPER, p.target, p.literal)
    return _classify_proper(better, attacker, subs)


def _classify_proper(better, attacker: Arg, subs: Sequence[Arg]) -> Defeat | None:
    """``attacker`` as a proper defeater (at its first sub-argument it beats), or None."""
    for sub in subs:
        if better(attacker, sub):
            return Defeat(attacker, DefeatKind.PROPER, sub)
    return None


def _done(seq):
    return seq.done if type(seq) is _Lazy else seq


def _more(seq, cursor: int) -> bool:
    """Do counter-arguments remain after the defeater at position ``cursor - 1``?  (For a lazy sequence:
    attackers after its own, classified or not — so the answer does not depend on earlier searches.)"""
    if type(seq) is _Lazy:
        return seq.group_of[cursor - 1] + 1 < len(seq.groups)
    return cursor < len(seq)


def _extend(d: Defeat, line: list, supp: frozenset[int], interf: frozenset[int], key: tuple):
    """The state of the line ``line`` extended by defeater ``d``: its supporting and interfering rules and
    the memo key of the new node (see `Dialectic.tree`)."""
    full, _, _, ksupp, kinterf = key
    a = d.attacker
    if len(line) % 2 == 0:
        return supp | a.rules, interf, (full, a.id, d.kind, ksupp | {a.rule_set}, kinterf)
    return supp, interf | a.rules, (full, a.id, d.kind, ksupp, kinterf | {a.rule_set})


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
        # Marked subtrees by line state (see `tree`): (mode, argument id, defeat kind, rule sets of the
        # supporting arguments, rule sets of the interfering arguments) -> Node.  Full trees and trees for
        # answers that keep none are shared across queries; pruned trees that are shown only within one
        # query (`begin_query`): which subtrees a pruned search explores depends on what it finds settled,
        # and a shown tree must not depend on the queries asked before it.
        self._subtrees: dict[tuple, Node] = {}
        self._shown: dict[tuple, Node] = {}
        self._ordered: dict[int, tuple[Defeat, ...]] = {}
        self._lazy: dict[int, _Lazy] = {}
        self._lazy_proper: dict[int, _Lazy] = {}  # `_sequence` with proper_only
        self._attackers: dict[int, int] = {}
        self._supers: dict[int, list] = {}
        self._proper_count: dict[int, int] = {}
        self._concordant_with: dict[tuple[frozenset[int], int], bool] = {}  # (rule sets of a side, argument)
        self._side_closure: dict[frozenset[int], frozenset[int]] = {}  # rule sets of a side -> its closure
        self._cert_fails: dict[int, int] = {}  # argument -> certificates that failed for it
        # after a certificate outgrew CERTIFY_LIMIT, none is tried before the query has visited
        # ``_cert_wait`` tree nodes, a wait that doubles at each such failure (`_outgrown`)
        self._cert_wait = 0
        self._cert_step = 1
        self.outgrown = 0  # certificates that outgrew CERTIFY_LIMIT, over all queries
        # the `Twins` of the plain query being answered (set by the reasoner; None otherwise): orbits of
        # defeaters under the symmetries that fix the query and the line (`_orbit`), and attacker counts
        # read off an orbit (`_n_attackers`)
        self.twins: Twins | None = None

    # --- defeat ---------------------------------------------------------------------------------
    def defeaters(self, target: Arg) -> tuple[Defeat, ...]:
        got = self._defeaters.get(target.id)
        if got is not None:
            return got
        better = self.criterion.better
        chosen: dict[int, Defeat] = {}
        order: list[int] = []
        refused: dict[int, NotADefeater] = {}
        naf = self.args.gp.naf
        for attacker, sub in self.conflicts.counter_arguments(target):
            prev = chosen.get(attacker.id)
            if prev is not None and prev.kind is DefeatKind.PROPER:
                continue
            if naf and type(sub) is AssumptionAttack:  # first among the attacker's points: a proper defeat
                order.append(attacker.id)
                chosen[attacker.id] = Defeat(attacker, DefeatKind.PROPER, sub.target, sub.literal)
                continue
            assert type(sub) is Arg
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
        """The defeaters of ``target`` in the order a full tree lists them: fewest possible replies first
        (a blocking defeater can only be answered by proper defeaters, Def. 4.7).  Ties keep the canonical
        order.  (The pruned search uses `_sequence` instead.)  The order changes no mark."""
        got = self._ordered.get(target.id)
        if got is None:

            def replies(d: Defeat) -> int:
                if d.kind is DefeatKind.BLOCKING:
                    return self._n_proper(d.attacker)
                return len(self.defeaters(d.attacker))

            got = tuple(sorted(self.defeaters(target), key=replies))
            self._ordered[target.id] = got
        return got

    def _n_proper(self, target: Arg) -> int:
        got = self._proper_count.get(target.id)
        if got is None:
            got = self._proper_count[target.id] = sum(
                1 for x in self.defeaters(target) if x.kind is DefeatKind.PROPER
            )
        return got

    def non_defeaters(self, target: Arg) -> tuple[NotADefeater, ...]:
        self.defeaters(target)
        return self._non_defeaters[target.id]

    def concordant(self, rules: frozenset[int]) -> bool:
        got = self._concordant.get(rules)
        if got is None:
            got = self.closure.is_consistent(self.closure.extend((), rules))
            if got and self.args.gp.naf:  # and no assumption of a rule is derived by the side
                got = self.args.coherent(rules)
            self._concordant[rules] = got
        return got

    # --- trees ----------------------------------------------------------------------------------
    def begin_query(self) -> None:
        """A new query starts: forget the pruned subtrees shown so far (see ``_shown``), and the wait
        before the next certificate (`_outgrown`)."""
        self._shown.clear()
        self._cert_wait = 0
        self._cert_step = 1

    def tree(self, root: Arg, full: bool = False, certify: bool = False) -> Node:
        """The dialectical tree of ``root``, marked; pruned unless ``full``.  With ``certify`` (pruned trees
        only) a node may be marked U by a certificate instead of by its subtree (`_certificate`), and below
        a blocking defeater only the proper defeaters are classified: the marks are the same, but such
        trees are not fit to show — for answers that keep no trees.

        The subtree below a node depends on the line above it only through the line's *state*: the rule
        sets of the arguments on the supporting side and of those on the interfering side (these decide
        concordance and sub-argument repetition for every later argument: both look at an argument's rules
        only, not at its conclusion) and whether the node is a blocking defeater (Def. 4.7).  Lines that
        reach the same argument in the same state therefore have the same subtree, which is built once and
        shared: permutations of the same arguments, and lines that differ only in arguments with the same
        rules and another conclusion (⟨A, pref(a, b)⟩ and, through a strict rule, ⟨A, choose(a)⟩).
        """
        meter = self.meter
        certify = certify and not full
        mode = "certify" if certify else full  # memo keys: trees of different modes are not shared
        memo = self._shown if mode is False else self._subtrees
        if len(memo) > 500_000:
            memo.clear()
            self._side_closure.clear()
        root_key: tuple = (mode, root.id, None, frozenset((root.rule_set,)), frozenset())
        hit = memo.get(root_key)
        if hit is not None:
            meter.add_tree_node()
            return hit
        meter.add_tree_node()
        top = Node(root, None)
        twins = self.twins if certify else None  # orbits of defeaters (`_orbit`): plain queries only
        # frame: node, line (args), kinds, supporting rules, interfering rules, defeat sequence, cursor, key,
        # whether the node has looked ahead (`_look`), the orbit keys of the defeaters taken at this node
        # (None where orbits are not looked for: `_orbits`) and the constants of the query and the line
        # (computed for such a node when first needed)
        seq = self._sequence(root, full)
        stack: list[list] = [[top, [root], [None], root.rules, frozenset(), seq, 0, root_key, False, self._orbits(twins, seq), None]]
        top.defeats = _done(stack[0][5])
        while stack:
            frame = stack[-1]
            node, line, kinds, supp, interf, seq, cursor, key, looked, taken, fixed = frame
            if not full and not looked:
                frame[8] = True
                if self._look(frame):
                    memo[key] = node
                    stack.pop()
                    continue
                if certify and self._certify(frame):
                    node.mark = Mark.UNDEFEATED
                    node.certified = node.pruned = True
                    memo[key] = node
                    stack.pop()
                    continue
            if not full and node.children and node.children[-1].mark is Mark.UNDEFEATED:
                # pruned: one undefeated defeater decides this node
                node.mark = Mark.DEFEATED
                node.examined = cursor
                node.pruned = _more(seq, cursor)
                memo[key] = node
                stack.pop()
                continue
            at, d = self._next(seq, cursor, kinds[-1] is DefeatKind.BLOCKING)
            if d is None:
                node.mark = (
                    Mark.DEFEATED if any(c.mark is Mark.UNDEFEATED for c in node.children) else Mark.UNDEFEATED
                )
                node.examined = at
                memo[key] = node
                stack.pop()
                continue
            frame[6] = at + 1
            if taken is not None:
                if fixed is None:
                    fixed = frame[10] = self._fixed(twins, line)
                if self._orbit(twins, d, fixed, taken):
                    continue
            why = self._acceptable(d, line, kinds, supp, interf, key)
            if why is not None:
                node.refused.append((at, d, why))
                continue
            meter.add_tree_node()
            nsupp, ninterf, ckey = _extend(d, line, supp, interf, key)
            shared = memo.get(ckey)
            if shared is not None:
                node.children.append(
                    Node(d.attacker, d, shared.children, shared.mark, shared.refused, shared.pruned, shared.defeats, shared.examined, shared.certified)
                )
                continue
            cseq = self._sequence(d.attacker, full, certify and d.kind is DefeatKind.BLOCKING)
            child = Node(d.attacker, d, defeats=_done(cseq))
            node.children.append(child)
            stack.append([child, line + [d.attacker], kinds + [d.kind], nsupp, ninterf, cseq, 0, ckey, False, self._orbits(twins, cseq), None])
        return top

    @staticmethod
    def _orbits(twins, seq) -> set | None:
        """A new record of the orbits taken at a node (`_orbit`), or None where orbits are not looked for:
        outside plain queries (no ``twins``), and at nodes with fewer than `ORBIT_WIDE` attackers, where
        the keys would cost more than they save."""
        return set() if twins is not None and type(seq) is _Lazy and len(seq.groups) >= ORBIT_WIDE else None

    @staticmethod
    def _fixed(twins, line: list[Arg]) -> frozenset:
        """The constants a symmetry must fix at the end of ``line``: the query's and those of its arguments."""
        fixed = twins.fixed
        for a in line:
            fixed = fixed | twins.constants(a)
        return fixed

    @staticmethod
    def _orbit(twins, d: Defeat, fixed: frozenset, taken: set) -> bool:
        """Is defeater ``d`` of a node the image of one taken before at that node, under a checked symmetry
        that fixes the query and every argument of the line (the constants ``fixed``)?  Such a σ maps the
        subtree below the earlier one onto the subtree below ``d`` — the line is fixed, so acceptability,
        concordance and every later comparison are mapped too — and both have the same mark: if the
        earlier one was refused or marked D, so is ``d``, and if it was U the node is settled already.
        Otherwise ``d``'s orbit is recorded in ``taken`` and False is returned."""
        k = twins.orbit_key(d.attacker, fixed)
        if type(k) is int:  # d alone in its orbit
            return False
        if k in taken:
            twins.orbit_skips += 1
            return True
        taken.add(k)
        return False

    def _look(self, frame: list) -> bool:
        """Look one move ahead before searching below a node (pruned trees only): a defeater that may
        extend the line and has no acceptable reply itself — or whose subtree in that state is already
        known to be undefeated — is an undefeated child, and settles the node as defeated at once.  If
        there is such a defeater, the first one in the search order becomes the node's only child (the
        defeaters refused before it are recorded) and True is returned; otherwise nothing changes and the
        depth-first search goes on as usual.  The defeaters looked at and passed over are not children:
        the node is marked ``pruned``.

        Searching depth-first alone, a node with many defeaters that can all be answered (the paper's
        mutually blocking (52)/(53) and (98)/(99) arguments) is refuted only after whole subtrees below
        its first defeaters have been explored, although a later defeater may have no reply at all; the
        look-ahead finds that one first.  Marks do not depend on the order of exploration."""
        node, line, kinds, supp, interf, seq, cursor, key, _, orbits, fixed = frame
        after_blocking = kinds[-1] is DefeatKind.BLOCKING
        memo = self._shown if key[0] is False else self._subtrees
        twins = self.twins
        # orbits looked at (`_orbit`): each settles its other members as it did itself
        taken: set | None = set() if orbits is not None else None
        refused: list[tuple[int, Defeat, Rejection]] = []
        skipped = False
        certify = key[0] == "certify"
        collect = None  # whether to keep candidates for certificates (decided at the first one)
        candidates: list[tuple[int, Defeat, frozenset[int], tuple, int]] = []  # for certificates
        while True:
            at, d = self._next(seq, cursor, after_blocking)
            if d is None:
                break
            cursor = at + 1
            if taken is not None:
                if fixed is None:
                    fixed = frame[10] = self._fixed(twins, line)
                if self._orbit(twins, d, fixed, taken):
                    skipped = True
                    continue
            why = self._acceptable(d, line, kinds, supp, interf, key)
            if why is not None:
                refused.append((at, d, why))
                continue
            nsupp, ninterf, ckey = _extend(d, line, supp, interf, key)
            shared = memo.get(ckey)
            if shared is not None:
                if shared.mark is Mark.DEFEATED:
                    skipped = True
                    continue
                child = Node(d.attacker, d, shared.children, shared.mark, shared.refused, shared.pruned, shared.defeats, shared.examined, shared.certified)
            else:
                leaf = self._leaf(d, line + [d.attacker], kinds + [d.kind], nsupp, ninterf, ckey)
                if leaf is None:
                    skipped = True
                    if certify:
                        if collect is None:
                            collect = self._certifying(seq)
                        if collect:
                            candidates.append((at, d, nsupp if len(line) % 2 == 0 else ninterf, ckey, len(refused)))
                    continue
                child = memo[ckey] = leaf
            return self._settled_by(node, child, refused, seq, cursor, skipped)
        # with certificates: a defeater shown undefeated by one (`_certificate`) settles the node too —
        # tried where the depth-first search would branch widely, not where it is cheap anyway
        for at, d, side, ckey, nref in candidates:
            if self.meter.tree_nodes < self._cert_wait:
                break  # a certificate outgrew its limit just now (`_outgrown`)
            a = d.attacker
            if self._cert_fails.get(a.id, 0) >= CERTIFY_ATTEMPTS:
                continue
            if not self._certificate(a, line + [a], d.kind is DefeatKind.BLOCKING, side):
                self._cert_fails[a.id] = self._cert_fails.get(a.id, 0) + 1
                continue
            child = Node(a, d, defeats=_done(self._sequence(a, False)), pruned=True, certified=True)
            memo[ckey] = child
            return self._settled_by(node, child, refused[:nref], seq, at + 1, True)
        return False

    def _settled_by(self, node: Node, child: Node, refused: list, seq, cursor: int, skipped: bool) -> bool:
        """Make the undefeated ``child`` the only child of ``node`` (found by `_look`): ``node`` is D."""
        self.meter.add_tree_node()
        node.children.append(child)
        node.refused.extend(refused)
        node.mark = Mark.DEFEATED
        node.examined = cursor
        node.pruned = skipped or _more(seq, cursor)
        return True

    # --- certificates ---------------------------------------------------------------------------
    def _certify(self, frame: list) -> bool:
        """Try `_certificate` for the node of ``frame``; an argument whose certificates failed twice is not
        tried again (the attempts cost full classifications)."""
        node, line, kinds, supp, interf = frame[:5]
        top = node.argument
        fails = self._cert_fails.get(top.id, 0)
        if fails >= CERTIFY_ATTEMPTS or not self._certifying(frame[5]):
            return False
        ours = supp if (len(line) - 1) % 2 == 0 else interf
        if self._certificate(top, line, kinds[-1] is DefeatKind.BLOCKING, ours):
            return True
        self._cert_fails[top.id] = fails + 1
        return False

    def _certifying(self, seq) -> bool:
        """Are certificates worth trying at a node with defeat sequence ``seq``?  Where the node has
        `CERTIFY_WIDE` attackers or more, or once the query's search has visited `CERTIFY_AFTER` nodes: a
        small tree is cheaper to explore than to certify (a certificate classifies every defeater of its
        members)."""
        if self.meter.tree_nodes < self._cert_wait:
            return False
        return self.meter.tree_nodes >= CERTIFY_AFTER or (type(seq) is _Lazy and len(seq.groups) >= CERTIFY_WIDE)

    def _outgrown(self) -> None:
        """A certificate outgrew `CERTIFY_LIMIT`.  One tried at the next node would most likely outgrow it
        too — on a long line each node's certificate holds the whole rest of the line, so that trying one
        at every node cost |line| × CERTIFY_LIMIT classifications: levels(1600) took 14 s plain against
        1.7 s with its tree shown.  So the search visits 1, 2, 4, ... more nodes before the next attempt:
        O(log |line|) attempts that fail so.  (Certificates only shortcut the search: no mark changes.)"""
        self.outgrown += 1
        self._cert_wait = self.meter.tree_nodes + self._cert_step
        self._cert_step *= 2

    def _certificate(self, top: Arg, line: list[Arg], top_blocking: bool, ours: frozenset[int]) -> bool:
        """Is the node of ``top``, last in ``line``, undefeated — shown by a reply strategy instead of by
        its subtree?

        A certificate is a set 𝒮 of our arguments (``top`` and replies) and a set ℐ of opponent arguments
        with, for each I in ℐ, a proper defeater S(I) in 𝒮, such that every defeater of every member of 𝒮
        either is in ℐ, or could never follow in a line (blocking after the blocking ``top``; a sub-argument
        of an argument of ``line``), or is *refuted*: it has a proper defeater L that has no defeater at
        all.  And every reply may always follow: S is one-to-one; no S(I) and no L is a sub-argument of an
        argument of ``line``, 𝒮 or ℐ (nor L of the argument it refutes); Π with the rules of our side of
        ``line``, of 𝒮 and of any one L is non-contradictory.  Then, in every line that continues ``line``
        by opponent arguments each answered at once by its reply, each member of 𝒮 is undefeated (by
        induction on the members of ℐ not yet in the line: each acceptable defeater of it is in ℐ, answered
        by an acceptable S(I), undefeated with one member fewer left, or is refuted by an acceptable leaf
        L), so ``top`` is (Def. 5.2: a node is U iff every child is D; a child is D if one of its own
        children is U).  A certificate is a sufficient condition, found greedily (the first reply that
        fits); when there is none the search goes on as usual.  It settles in |𝒮| classifications
        what the tree would explore in one subtree per subset of ℐ — the arena's alike blocking
        defeaters (docs/semantics.md, *Alike defeaters, and certificates*)."""
        meter = self.meter
        ours_rules = set(ours)
        members = [top]
        ids = {top.id}
        rule_sets = {top.rule_set}
        opponents: dict[int, Arg] = {}
        refuted: dict[int, tuple[Arg, Arg]] = {}
        i = 0
        while i < len(members):
            s = members[i]
            i += 1
            meter.tick_time()
            # below the blocking ``top`` only its proper defeaters may follow (Def. 4.7): those alone are
            # classified, with one comparison each
            attackers = self._proper_attackers(s) if s is top and top_blocking else (d.attacker for d in self.defeaters(s))
            for a in attackers:
                if a.id in opponents or a.id in refuted:
                    continue
                if any(a.rules <= x.rules for x in line):
                    continue
                # the first proper defeater of ``a`` that refutes it (a leaf) or may answer it (a reply),
                # found lazily: a certificate needs one, not every defeater of an opponent
                reply = None
                for r in self._proper_attackers(a):
                    if not self.defeaters(r):
                        refuted[a.id] = (a, r)
                        break
                    if r.id not in ids and r.rule_set not in rule_sets:
                        if not any(r.rules <= x.rules for x in line) and self._answerable(r, line):
                            reply = r
                            break
                else:
                    return False  # no proper defeater of ``a`` fits
                if reply is None:
                    continue  # refuted by a leaf
                opponents[a.id] = a
                members.append(reply)
                ids.add(reply.id)
                rule_sets.add(reply.rule_set)
                ours_rules |= reply.rules
                if len(members) > CERTIFY_LIMIT:
                    self._outgrown()
                    return False
        every = [*line, *members[1:], *opponents.values()]
        for r in members[1:]:
            if any(r.rules <= x.rules for x in every if x is not r):
                return False
        ours_all = frozenset(ours_rules)
        if not self.concordant(ours_all):
            return False
        for a, leaf in refuted.values():
            if leaf.rules <= a.rules or any(leaf.rules <= x.rules for x in every):
                return False
            if not leaf.rules <= ours_all and not self.concordant(ours_all | leaf.rules):
                return False
        return True

    def _answerable(self, r: Arg, line: list[Arg]) -> bool:
        """Can a certificate hold the reply ``r`` — has each of its defeaters that may follow a proper
        defeater?  (One without could never be answered: the first reply that fails this is passed over.)"""
        for d in self.defeaters(r):
            a = d.attacker
            if any(a.rules <= x.rules for x in line):
                continue
            if next(self._proper_attackers(a), None) is None:
                return False
        return True

    def _proper_attackers(self, a: Arg):
        """The proper defeaters of ``a`` (their attackers), in the pruned search's order, classified only
        as far as they are taken (`_sequence` with ``proper_only``: one comparison per attacker)."""
        seq = self._sequence(a, False, True)
        done = seq.done
        i = 0
        while True:
            while i >= len(done):
                if not seq.grow():
                    return
            yield done[i].attacker
            i += 1

    def _leaf(self, d: Defeat, line: list[Arg], kinds: list, supp: frozenset[int], interf: frozenset[int], key) -> Node | None:
        """The node of defeater ``d`` in the line ``line`` (which ends with it) if no defeater of it may
        extend that line — an undefeated leaf, as the search would build it; None if one may."""
        after_blocking = d.kind is DefeatKind.BLOCKING
        seq = self._sequence(d.attacker, False, after_blocking and key[0] == "certify")
        refused: list[tuple[int, Defeat, Rejection]] = []
        cursor = 0
        while True:
            at, e = self._next(seq, cursor, after_blocking)
            if e is None:
                leaf = Node(d.attacker, d, refused=refused, defeats=_done(seq))
                leaf.examined = at
                return leaf
            why = self._acceptable(e, line, kinds, supp, interf, key)
            if why is None:
                return None
            refused.append((at, e, why))
            cursor = at + 1

    # --- the order of exploration -----------------------------------------------------------------
    def _sequence(self, target: Arg, full: bool, proper_only: bool = False):
        """The defeaters of ``target`` as the tree search meets them.  A full tree takes them all, in
        `ordered_defeaters` order.  The pruned search classifies counter-arguments one attacker at a time,
        as it needs them (`_Lazy`): a node settled by its first undefeated defeater costs no comparison
        with the attackers after it.  ``proper_only``: the proper defeaters alone, in the same order —
        all that may follow a blocking defeater (Def. 4.7) — found without the reverse comparisons that
        tell blocking defeaters from non-defeaters.  Their positions are not those of the whole sequence,
        so they serve only trees that are not shown (`tree` with ``certify``)."""
        if full:
            return self.ordered_defeaters(target)
        if proper_only:
            got = self._lazy_proper.get(target.id)
            if got is None:
                classify = _classify_proper_naf if self.args.gp.naf else _classify_proper
                got = self._lazy_proper[target.id] = _Lazy(self._sequence(target, False).groups, classify, self.criterion.better)
            return got
        got = self._lazy.get(target.id)
        if got is None:
            groups = self.conflicts.grouped(target)
            twins = self.twins if len(groups) >= ORBIT_WIDE else None
            order = sorted(groups, key=lambda g: self._n_attackers(g[0], twins))  # stable: ties canonical
            got = self._lazy[target.id] = _Lazy(order, _classify_naf if self.args.gp.naf else _classify, self.criterion.better)
        return got

    def _n_attackers(self, a: Arg, twins=None) -> int:
        """How many arguments counter-argue ``a``: a cheap bound on its possible replies.  With the `Twins`
        of a plain query, the count of an argument in the orbit of one counted before (under the
        symmetries fixing the query, automorphisms of its cone) is that one's, and ``a``'s attackers are
        not built.  (The count only orders the search: it never changes a mark.)"""
        got = self._attackers.get(a.id)
        if got is None:
            if twins is not None:
                k = twins.orbit_key(a, twins.fixed)
                if type(k) is not int:
                    got = twins.counts.get(k)
                    if got is None:
                        got = twins.counts[k] = len(self.conflicts.attackers(a))
                    self._attackers[a.id] = got
                    return got
            got = self._attackers[a.id] = len(self.conflicts.attackers(a))
        return got

    def _next(self, seq, cursor: int, after_blocking: bool) -> tuple[int, Defeat | None]:
        """The first defeater at or after ``cursor`` that may follow the node (below a blocking defeater,
        proper ones only: Def. 4.7), with its position; (position reached, None) when there is none."""
        if type(seq) is _Lazy:
            done = seq.done
            if after_blocking:  # the next proper defeater, by its recorded position
                proper = seq.proper
                i = bisect_left(proper, cursor)
                while i >= len(proper):
                    if not seq.grow():
                        return max(cursor, len(done)), None
                at = proper[i]
                return at, done[at]
            while cursor >= len(done):
                if not seq.grow():
                    return cursor, None
            return cursor, done[cursor]
        n = len(seq)
        while cursor < n:
            d = seq[cursor]
            if not after_blocking or d.kind is DefeatKind.PROPER:
                return cursor, d
            cursor += 1
        return cursor, None

    def _containing(self, a: Arg) -> set[int]:
        """The rule sets (`Arg.rule_set`) of the arguments built so far of which ``a`` is a sub-argument
        (its own included); kept up to date as arguments are built, so a sub-argument test against a line
        is one set intersection."""
        got = self._supers.get(a.id)
        every = self.args.all
        if got is None:
            got = self._supers[a.id] = [set(), 0]
        ids, seen = got
        if seen < len(every):
            rules = a.rules
            for x in every[seen:]:
                if rules <= x.rules:
                    ids.add(x.rule_set)
            got[1] = len(every)
        return ids

    def _acceptable(self, d: Defeat, line: list[Arg], kinds: list, supp: frozenset[int], interf: frozenset[int], key):
        if kinds[-1] is DefeatKind.BLOCKING and d.kind is DefeatKind.BLOCKING:
            return Rejection.BLOCKING_AFTER_BLOCKING
        a = d.attacker
        _, _, _, ksupp, kinterf = key  # the rule sets of the line's arguments, by side
        if len(line) < 12:
            rules = a.rules
            for earlier in line:
                if rules <= earlier.rules:
                    return Rejection.SUB_ARGUMENT
        else:  # long lines: one set intersection with the arguments that contain ``a``
            got = self._supers.get(a.id)
            within = got[0] if got is not None and got[1] == len(self.args.all) else self._containing(a)
            if not within.isdisjoint(ksupp) or not within.isdisjoint(kinterf):
                return Rejection.SUB_ARGUMENT
        side, kside = (supp, ksupp) if len(line) % 2 == 0 else (interf, kinterf)
        ck = (kside, a.id)
        ok = self._concordant_with.get(ck)
        if ok is None:
            # Π ∪ side ∪ A: every rule of the side and of A fires (each argument is a derivation from Π),
            # so its closure is the strict closure of the side's closure and A's, checked incrementally
            closed = self._side_closure.get(kside)
            if closed is None:
                closed = self._side_closure[kside] = self.closure.extend((), side)
            ok = self.closure.consistent_union(closed, a.derived)
            if ok and self.args.gp.naf:
                # with default negation a side is concordant iff it is also coherent: no assumption
                # `not L` of its rules with L derived from Π and the side (docs/semantics.md)
                ok = self.args.coherent(side | a.rules)
            self._concordant_with[ck] = ok
        if not ok:
            return Rejection.NOT_CONCORDANT
        return None
