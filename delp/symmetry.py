"""Symmetry: a query answered once answers every query that a symmetry of the program maps it to.

**The law.**  Let σ be a permutation of the program's *symbol* constants that fixes every constant written
in a rule (facts aside) and maps the set of facts onto itself.  Then σ maps the program onto itself, and
every notion of DeLP — derivation, argument (minimality, consistency with Π), disagreement,
counter-argument, generalized specificity (Π_G and F are mapped onto themselves), rule priorities (ground
rules keep their labels), defeat, acceptable lines, marking, warrant — is defined by the shape of ground
rules, never by the name of a constant.  So σ maps the arguments for q onto those for σ(q), its trees onto
theirs, and the status of σ(q) is the status of q.  Built-ins agree: ``diff``, ``=`` and ``!=`` compare
constants for identity, which a permutation preserves, and ``<``, ``=<``, ``>``, ``>=`` hold between integers
only, which σ never moves; arithmetic (``is``, ``=:=``, expressions) reads integers only, and makes them.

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

**Within one tree.**  If σ moreover fixes the constants of every argument of a line, it maps the line
extended by a defeater D onto the line extended by σ(D), and the subtree below D onto the subtree below
σ(D): acceptability, concordance and every comparison are σ-invariant.  Both defeaters have the same
mark, so a node's search looks at one defeater per orbit (`Twins.orbit_key`, `delp.dialectic`).  Orbits
are found through *classes* of constants, any two of which are swapped by a checked σ (a swap with a
class's first member, composed: (c1 c2) = (r c1)(r c2)(r c1)), and an argument's key replaces each
constant σ may move by its class: a lookup instead of a comparison of ground rules.

`Symmetry.mapping` proposes σ from two queries (the involution that swaps their differing constants) and
`Symmetry.preserves` checks it.  `delp.Reasoner.status` and the plain search of `delp.Reasoner.query`
use them; docs/semantics.md, *Symmetry*, has the argument at length.
"""

from __future__ import annotations

from itertools import product
from typing import Callable, Iterable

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
                f = (_key(r.head), r.head.values())
                if f in self.facts:
                    continue
                self.facts.add(f)
                for v in dict.fromkeys(f[1]):
                    self.by_constant.setdefault(v, []).append(f)
                continue
            for lit in (r.head, *r.body):
                terms = lit.args if type(lit) is Literal else lit.terms()
                fixed.update(t.value for t in terms if type(t) is Const)
        self.fixed = frozenset(fixed)  # constants written in rules: a symmetry must not move them
        self._masks: dict[int, tuple[tuple[bool, ...], ...]] = {}

    def mapping(self, source: Literal, target: Literal) -> dict | None:
        """The involution σ with σ(source) = target that moves only the constants in which they differ
        (each pair swapped), or None if there is none or it would move a constant that must stay put."""
        if source.predicate != target.predicate or source.negated != target.negated or source.arity != target.arity:
            return None
        s: dict = {}
        for x, y in zip(source.values(), target.values()):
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

    def _matched(self, f: Fact, open_for: object = None) -> bool:
        """Is fact ``f`` matched by a call made so far?  With ``open_for`` (a constant): by a call that leaves
        open every position where ``f`` has that constant — such a call reads the facts of every constant
        alike, where one that names the constant reads its facts alone (`Twins.klass`)."""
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
        named = () if open_for is None else tuple(i for i, a in enumerate(args) if a == open_for)
        for m in masks:
            if named and not all(m[i] for i in named):
                continue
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
    """The symmetries of one plain query's cone, as orbits of its arguments (module docstring, *Within
    one query* and *Within one tree*).

    The constants that checked symmetries fixing the query may move fall into *classes* (`klass`): any
    two of one class are swapped by one.  An argument's *orbit key* under the symmetries that also fix
    a set of constants (`orbit_key`) is its shape with each constant outside the set replaced by its
    class, so that arguments mapped onto each other have one key, found by a lookup.  The reasoner marks
    defeated the roots in the orbit of a root marked defeated (`add`, `defeated_twin`); the tree search
    (`delp.dialectic`) passes over the defeaters of a node in the orbit of one it took before, under the
    symmetries that fix the line.  Only valid while the ground program does not grow (within one query,
    after its demand)."""

    def __init__(self, symmetry: "Symmetry | Callable[[], Symmetry]", gp: GroundProgram, query: Literal,
                 memo: dict | None = None) -> None:
        """``symmetry``: the program's `Symmetry`, or a function giving it (called when first needed);
        ``memo``: a dict kept across queries for the arguments' shapes, constants and flat forms (they do
        not change as the ground program grows)."""
        self._symmetry = symmetry
        self.gp = gp
        self.fixed = frozenset(query.values())
        self._defeated: set = set()  # the orbit keys of the roots marked defeated
        self._checked: dict[tuple, bool] = {}  # (c1, c2) -> does σ = (c1 c2) pass the checks?
        self._memo = {} if memo is None else memo
        # constant -> its class (None: it may not move), and per profile of the facts that calls read
        # alike (`Symmetry._matched`), the (representative, class) pairs of the classes with it
        self._class: dict = {}
        self._buckets: dict[frozenset, list[tuple[object, int]]] = {}
        self.orbit_skips = 0  # defeaters passed over as images of earlier ones (statistics, `delp.dialectic`)
        self.counts: dict = {}  # orbit key -> a count that symmetries preserve (`delp.dialectic`)
        # argument id -> (its orbit key under the symmetries fixing the query, its constants outside the
        # query's): see `orbit_key`
        self._key0: dict[int, tuple[object, frozenset]] = {}

    @property
    def symmetry(self) -> Symmetry:
        s = self._symmetry
        if not isinstance(s, Symmetry):
            s = self._symmetry = s()
        return s

    def _features(self, a: Arg) -> tuple[tuple, frozenset, tuple | None]:
        """``a``'s shape, its constants and its *flat* form.  The shape is its conclusion's predicate and
        sign with, per ground rule in the order of their program rules, the program rule and the
        predicates and signs of its body literals (two body literals that coincide are one); the flat
        form is the constant values of its ground rules (head, then body), in that order, then its
        conclusion's.  So two arguments of one shape whose flat forms agree are equal, and a renaming
        maps one onto the other if it maps flat form onto flat form.  The flat form is None where two
        ground rules of ``a`` come from one program rule (their order would depend on the constants)."""
        got = self._memo.get(a.id)
        if got is None:
            rules, lit = self.gp.rules, self.gp.lit
            consts: set = set()
            by_source = sorted(((rules[r].source_index, rules[r]) for r in a.rules), key=lambda t: t[0])
            sources = [src for src, _ in by_source]
            structure = []
            out: list = []
            for src, g in by_source:
                keys = []
                for lid in (g.head, *g.body):
                    l = lit(lid)
                    keys.append((l.predicate, l.negated))
                    out.extend(l.values())
                structure.append((src, tuple(keys)))
            c = lit(a.conclusion)
            out.extend(c.values())
            consts.update(out)
            flat = tuple(out) if len(set(sources)) == len(sources) else None
            got = self._memo[a.id] = ((c.predicate, c.negated, tuple(structure)), frozenset(consts), flat)
        return got

    def constants(self, a: Arg) -> frozenset:
        """The constants of ``a``'s ground rules and conclusion."""
        return self._features(a)[1]

    def add(self, a: Arg) -> None:
        """Record a root marked defeated."""
        k = self.orbit_key(a, self.fixed)
        if type(k) is not int:
            self._defeated.add(k)

    def defeated_twin(self, a: Arg) -> bool:
        """Is ``a`` the image of a recorded defeated root under a checked symmetry fixing the query?"""
        k = self.orbit_key(a, self.fixed)
        return type(k) is not int and k in self._defeated

    def _swap_ok(self, c1, c2) -> bool:
        """Does the swap of ``c1`` and ``c2`` fix the query and the rules and pass `Symmetry.preserves`?"""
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

    def klass(self, c) -> int | None:
        """The class of constant ``c`` in this query: the members of a class are each swapped with its
        first member by a checked symmetry fixing the query (`_swap_ok`), hence with each other:
        (c1 c2) = (r c1)(r c2)(r c1).  None for a constant no such symmetry moves (the query's, the
        rules', integers).  Only constants whose facts read alike look the same are tried together, so a
        class may come out split in two — sharing lost, never soundness."""
        got = self._class.get(c, -1)
        if got != -1:
            return got
        sym = self.symmetry
        if type(c) is not str or c in self.fixed or c in sym.fixed:
            got = None
        else:
            profile = frozenset(
                (key, tuple(["*" if v == c else v for v in args]))
                for key, args in sym.by_constant.get(c, ())
                if sym._matched((key, args), c)
            )
            bucket = self._buckets.setdefault(profile, [])
            for rep, k in bucket:
                if self._swap_ok(rep, c):
                    got = k
                    break
            else:
                got = len(self._class)
                bucket.append((c, got))
        self._class[c] = got
        return got

    def orbit_key(self, a: Arg, fixed: frozenset) -> object:
        """A key shared by ``a`` and its images under the checked symmetries that fix the constants
        ``fixed`` (which hold the query's): ``a``'s shape and flat form (`_features`) with each constant
        outside ``fixed`` replaced by its class.  Where two such constants have the same class, where no
        constant of ``a`` may move, or where ``a`` has no flat form, the key is ``a.id`` (an int: ``a``
        alone).

        Equal keys mean the same orbit: if A and A' have the key, with c_1..c_n (of distinct classes)
        in A where A' has c'_1..c'_n, the product of the swaps (c_i c'_i) — disjoint, each a checked
        symmetry fixing ``fixed`` — maps A onto A': position by position, each ground rule of A onto the
        one of A' from the same program rule (no c'_i is in A: A's constants outside ``fixed`` are the
        c_i, one per class).

        ``fixed`` holds the query's constants, so where ``a`` has none of the others, its constants
        outside ``fixed`` are those outside the query's, and its key is its key for the query alone
        (computed once)."""
        got = self._key0.get(a.id)
        if got is None:
            free0 = self._features(a)[1] - self.fixed
            got = self._key0[a.id] = (self._key(a, free0), free0)
        if fixed is self.fixed or got[1].isdisjoint(fixed):
            return got[0]
        return self._key(a, self._features(a)[1] - fixed)

    def _key(self, a: Arg, free: frozenset) -> object:
        """`orbit_key` of ``a`` with the constants ``free`` outside the fixed ones."""
        shape, consts, flat = self._features(a)
        if not free or flat is None:
            return a.id
        sub: dict = {}
        seen: set[int] = set()
        for c in free:
            k = self.klass(c)
            if k is None:
                continue
            if k in seen:
                return a.id
            seen.add(k)
            sub[c] = ("*", k)  # a placeholder no constant value equals
        if not sub:
            return a.id
        return (shape, tuple([sub.get(v, v) for v in flat]))
