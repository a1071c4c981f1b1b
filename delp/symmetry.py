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

**Π's consequences.**  Three steps of the evaluation read Π's strict consequences rather than a call
(`delp.demand`): a literal of F is followed forwards through strict rules only if Π does not derive it; a
call of a literal Π derives opens no defeasible rule; a defeasible instance is not kept if Π derives its
head or its head's complement.  Each tests a literal l that matches a call (a literal of F, a called
literal, or the complement of a literal of F, which is called too), and its outcome is σ-invariant all
the same: the call opens every strict rule for l, and the joins call every body literal — so each fact of
each strict derivation of l from Π matches a call, σ maps those facts onto facts, and σ maps the
derivation onto one of σ(l) (and back).  `tests/test_symmetry.py` checks this consequence on random
programs.

**Within one query.**  If σ fixes the constants of q and satisfies the condition once q's cone is
built, σ maps that cone onto itself: an automorphism of everything q's answer depends on.  It maps each
argument A for q (or for its complement) onto an argument σ(A) for the same literal, and A's marked tree
onto σ(A)'s, so both roots have the same mark.  `Twins` uses this in a plain query: a root that is the
σ-image of a root already marked defeated is defeated too, and its tree is not searched.

`Symmetry.mapping` proposes σ from two queries (the involution that swaps their differing constants) and
`Symmetry.preserves` checks it.  `delp.Reasoner.status` and the plain search of `delp.Reasoner.query`
use them; docs/semantics.md, *Symmetry*, has the argument at length.
"""

from __future__ import annotations

from itertools import product
from typing import Iterable

from .arguments import Arg
from .grounding import GroundProgram, Key, _key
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
        self._failed: set[frozenset] = set()  # renamings found not to preserve: they never will (F grows)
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
        """Does σ satisfy the condition of the module docstring (so that it maps answers onto answers)?
        A renaming that fails stays failed: the calls and F only grow."""
        ident = frozenset(sigma.items())
        if ident in self._failed:
            return False
        if not self._preserves(sigma):
            self._failed.add(ident)
            return False
        return True

    def _preserves(self, sigma: dict) -> bool:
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


class Twins:
    """Arguments of one plain query, and the test that an argument is the image of one of them under a
    checked symmetry of the query's cone (module docstring, *Within one query*).

    A candidate σ swaps the one constant of an earlier argument that the new one lacks with the one the
    new one has instead (arguments with the same conclusion and program rules); it must fix the query's
    constants, pass `Symmetry.preserves`, and map the earlier argument's ground rules exactly onto the new
    one's.  Only valid while the ground program does not grow (within one query, after its demand).

    A *group* (`record`, `image_of`) is a dict indexed by shape and by the constants less one, so that
    the earlier arguments that differ from a new one in exactly one constant are found by lookups."""

    def __init__(self, symmetry: Symmetry, gp: GroundProgram, query: Literal, memo: dict | None = None) -> None:
        """``memo``: a dict kept across queries for the arguments' shapes, constants and ground rules
        (they do not change as the ground program grows)."""
        self.symmetry = symmetry
        self.gp = gp
        self.fixed = frozenset(a.value for a in query.args)
        self.defeated: dict = {}  # the roots marked defeated (a group)
        self._checked: dict[tuple, bool] = {}  # (c1, c2) -> does σ = (c1 c2) pass the checks?
        self._memo = {} if memo is None else memo

    def _features(self, a: Arg) -> tuple[tuple, frozenset, frozenset]:
        """``a``'s shape (conclusion predicate and the program rules of its ground rules), its constants,
        and its ground rules as (program rule, head, body) over raw constant values, with its conclusion
        as (None, conclusion, None)."""
        got = self._memo.get(a.id)
        if got is None:
            rules, lit = self.gp.rules, self.gp.lit
            consts: set = set()
            raw = []

            def value(lid: int) -> tuple:
                l = lit(lid)
                vs = tuple([t.value for t in l.args])
                consts.update(vs)
                return (l.predicate, l.negated, vs)

            for r in a.rules:
                g = rules[r]
                raw.append((g.source_index, value(g.head), frozenset(value(b) for b in g.body)))
            c = value(a.conclusion)
            shape = (c[0], c[1], tuple(sorted(rules[r].source_index for r in a.rules)))
            raw.append((None, c, None))  # the conclusion, as a pseudo-rule
            got = self._memo[a.id] = (shape, frozenset(consts), frozenset(raw))
        return got

    def add(self, a: Arg) -> None:
        """Record a root marked defeated."""
        self.record(a, self.defeated)

    def defeated_twin(self, a: Arg) -> bool:
        """Is ``a`` the image of a recorded defeated root under a checked symmetry fixing the query?"""
        return self.image_of(a, self.defeated) is not None

    def record(self, a: Arg, group: dict) -> None:
        """Add ``a`` to ``group``, a set for `image_of`."""
        shape, consts, _ = self._features(a)
        for c in consts:
            group.setdefault((shape, consts - {c}), []).append((a, c))

    def image_of(self, a: Arg, group: dict) -> Arg | None:
        """The first member of ``group`` (see `record`) of which ``a`` is the image under a checked symmetry
        that fixes the query; None if there is none."""
        if not group:
            return None
        shape, mine, raw = self._features(a)
        for c2 in mine:
            for b, c1 in group.get((shape, mine - {c2}), ()):
                if c1 == c2 or not self._swap_ok(c1, c2):
                    continue
                if self._maps(b, raw, {c1: c2, c2: c1}):
                    return b
        return None

    def _swap_ok(self, c1, c2) -> bool:
        key = (c1, c2) if str(c1) <= str(c2) else (c2, c1)
        got = self._checked.get(key)
        if got is None:
            sym = self.symmetry
            got = (
                type(c1) is str and type(c2) is str
                and c1 not in self.fixed and c2 not in self.fixed
                and c1 not in sym.fixed and c2 not in sym.fixed
                and sym.preserves({c1: c2, c2: c1})
            )
            self._checked[key] = got
        return got

    def _maps(self, b: Arg, want: frozenset, sigma: dict) -> bool:
        """Does σ map b's ground rules exactly onto ``want`` (an argument's ground rules, raw)?"""

        def image(l: tuple) -> tuple:
            p, n, vs = l
            return (p, n, tuple([sigma.get(v, v) for v in vs]))

        got = self._features(b)[2]
        if len(got) != len(want):
            return False
        for src, h, body in got:
            if (src, image(h), None if body is None else frozenset(image(x) for x in body)) not in want:
                return False
        return True
