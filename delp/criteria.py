"""Argument comparison criteria (pluggable).  ``better(a, b)`` means a is strictly preferred to b.

* `GeneralizedSpecificity` (the default; García & Simari 2004 Def. 3.5, after Poole 1985 and Simari & Loui
  1992), computed exactly with activation sets as in Stolzenburg, García, Chesñevar & Simari 2003.
* `RulePriority`: an explicit order on labelled defeasible rules.

Generalized specificity.  Π_G is the set of strict rules (no facts), F the literals with a defeasible
derivation.  H ⊆ F *activates* ⟨A, h⟩ iff h follows from Π_G ∪ H ∪ A; the activation is *non-trivial* iff h
does not already follow from Π_G ∪ H.  ⟨A1, h1⟩ ⪰ ⟨A2, h2⟩ iff every non-trivial activation of A1 activates
A2, and A1 ≻ A2 iff moreover some non-trivial activation of A2 does not activate A1.  By monotonicity it is
enough to test the ⊆-minimal activation sets (a subset of a non-trivial set is non-trivial, and an
activation of a subset is an activation of the set); these are computed as minimal support families over
the rules Π_G ∪ A with every literal of F as a leaf.  True built-ins are truths of the language: they are
not part of rule bodies here, so they never appear in activation sets.
"""

from __future__ import annotations

from typing import Final, Protocol, final

from .arguments import Arg
from .budget import Meter
from .closure import Closure
from .errors import BudgetExceeded
from .grounding import GroundProgram
from .support import Family, flat, solve


def _pair(i: int, j: int) -> int:
    """One int for the ordered pair of argument ids (i, j) >= 0 (Cantor's pairing: one-to-one)."""
    s = i + j
    return (s * (s + 1) >> 1) + j


class Criterion(Protocol):
    name: str

    def better(self, a: Arg, b: Arg) -> bool: ...

    def sync(self) -> None:
        """Take in what the ground program gained (demand-driven grounding)."""


@final
class _View:
    """What the comparisons keep about one argument, in one record found by the argument's id (a list
    index, not a dict lookup): its leaves (the body literals of its rules that none of its rules
    concludes) and heads, the literals relevant to its conclusion (`GeneralizedSpecificity._relevant`),
    its witness (`_witness`) and minimal non-trivial activation sets once computed, and which sets H
    (their relevant part) activate it."""

    __slots__ = ("leaves", "heads", "relevant", "witness", "witnessed", "minimal", "activated")

    def __init__(self, leaves: tuple[int, ...], heads: frozenset[int], relevant: frozenset[int]) -> None:
        self.leaves: Final = leaves
        self.heads: Final = heads
        self.relevant: Final = relevant
        self.witness: frozenset[int] | None = None
        self.witnessed = False
        self.minimal: Family | None = None
        self.activated: dict[frozenset[int], bool] = {}


class GeneralizedSpecificity:
    name = "specificity"
    prune_trivial = True  # leave out strict rules that give trivial activations only (`activation_sets`)

    def __init__(self, gp: GroundProgram, meter: Meter, base: set[int] | None = None) -> None:
        """``base``: the strict closure of Π (facts included), kept up to date by its `Closure`; with it, a
        comparison that fails is usually settled by one activation set (`_witness`)."""
        self.gp = gp
        self.meter = meter
        self.base = base
        self._views: list[_View | None] = []  # by argument id: `_view`
        self._leaves: dict[int, Family] = {}  # `_leaf` of the literals of F, made once each
        self._strict_only: Closure | None = None  # made on first use: `strict_only`
        self._strict_rules_for: dict[int, list[tuple[tuple[int, ...], None]]] = {}
        self._global: dict[int, Family] = {}  # families using Π_G only (valid where A plays no part)
        # memos by pair of argument ids, as one int (`_pair`): no tuple and no boxed id per entry
        self._cache: dict[int, bool] = {}
        self._at_least: dict[int, bool] = {}
        self._ancestors: dict[int, frozenset[int]] = {}  # strict ancestors over Π_G (no facts)
        self._trivial: dict[tuple[int, frozenset[int]], bool] = {}  # (literal, relevant part of H)
        self.comparisons = 0

    @property
    def strict_only(self) -> Closure:
        """The closure of Π_G (strict rules, empty base), made when a comparison first needs it (a program
        whose queries compare no arguments never pays for it).  A property, not a ``__getattr__``
        fallback: the compiled build's classes have none."""
        got = self._strict_only
        if got is None:
            got = self._strict_only = Closure(self.gp, ())
        return got

    def sync(self) -> None:
        """Take in what the ground program gained (demand-driven grounding)."""
        if self._strict_only is not None:
            self._strict_only.sync()

    def _strict_rules(self, l: int) -> list[tuple[tuple[int, ...], None]]:
        got = self._strict_rules_for.get(l)
        if got is None:
            gp = self.gp
            got = self._strict_rules_for[l] = [(gp.rules[r].body, None) for r in gp.strict_by_head.get(l, ())]
        return got

    # --- activation sets --------------------------------------------------------------------------
    def _leaf(self, l: int) -> Family:
        got = self._leaves.get(l)
        if got is None:
            if l not in self.gp.derivable:  # not kept: F grows with demand-driven grounding
                return ()
            got = self._leaves[l] = (frozenset((l,)),)
        return got

    def _affected(self, a: Arg) -> set[int]:
        """Literals whose activation families may depend on A's rules: forward-reachable from A's heads."""
        gp = self.gp
        by_body: dict[int, list[int]] = {}
        for rid in a.rules:
            for b in gp.rules[rid].body:
                by_body.setdefault(b, []).append(rid)
        seen: set[int] = set()
        todo = [gp.rules[r].head for r in a.rules]
        while todo:
            l = todo.pop()
            if l in seen:
                continue
            seen.add(l)
            for rid in gp.strict_by_body.get(l, ()):
                todo.append(gp.rules[rid].head)
            for rid in by_body.get(l, ()):
                todo.append(gp.rules[rid].head)
        return seen

    def activation_sets(self, a: Arg) -> Family:
        """The ⊆-minimal non-trivial activation sets of ``a``."""
        view = self._view(a)
        got = view.minimal
        if got is not None:
            return got
        gp = self.gp
        affected = self._affected(a)
        d_for: dict[int, list[tuple[tuple[int, ...], None]]] = {}
        for rid in a.rules:
            r = gp.rules[rid]
            d_for.setdefault(r.head, []).append((r.body, None))

        # A strict rule for the conclusion whose premises A's rules cannot reach builds only sets from which
        # Π_G alone derives the conclusion: trivial activations, dropped below in any case.  Leaving such
        # rules out changes no minimal non-trivial set (a superset of a trivial set is trivial, so no
        # non-trivial set lies above one), and saves their products: rule (98) has one per box.
        target = a.conclusion
        top = self._strict_rules(target)
        if self.prune_trivial:
            top = [rb for rb in top if any(b in affected for b in rb[0])]

        def rules_for(l: int):
            base = top if l == target else self._strict_rules(l)
            extra = d_for.get(l)
            return base + extra if extra else base

        # memo: global (Π_G-only) families for unaffected literals, fresh ones for affected literals
        known = _Overlay(self._global, affected)
        count = [0]

        def on_candidates(n: int) -> None:
            count[0] += n
            if count[0] > self.meter.budget.max_activation_sets:
                raise BudgetExceeded(
                    "activation sets in one specificity comparison",
                    self.meter.budget.max_activation_sets,
                    "raise --max-activation-sets, or use --criterion priorities",
                )
            if n == 0 or count[0] > 4096:  # inside a long product, or a large computation: the clock
                self.meter.tick_time()  # (time budget, interrupts) is read here too

        fam = solve(a.conclusion, rules_for, self._leaf, known, None, on_candidates)
        for l, f in known.local.items():
            if l not in affected:
                self._global[l] = f
        out = tuple(h for h in map(flat, fam) if not self._trivially(h, a.conclusion))
        view.minimal = out
        return out

    def _trivially(self, h: frozenset[int], lit: int) -> bool:
        """Does Π_G ∪ H derive ``lit``?  Not if no member of H is a strict ancestor of it."""
        if lit in h:
            return True
        anc = self._strict_ancestors(lit)
        if anc.isdisjoint(h):
            return False
        key = (lit, h & anc)  # only the members of H that may lead to ``lit`` matter
        got = self._trivial.get(key)
        if got is None:
            got = self._trivial[key] = self.strict_only.derives(lit, key[1], (), anc)
        return got

    def _activated(self, h: frozenset[int], a: Arg) -> bool:
        view = self._view(a)
        # only the members of H from which Π_G ∪ A may lead to A's conclusion matter
        h = h & view.relevant
        got = view.activated.get(h)
        if got is None:
            got = view.activated[h] = self._activates_now(h, a, view)
        return got

    def _view(self, a: Arg) -> _View:
        """The record of ``a`` (`_View`), made on first use."""
        views = self._views
        i = a.id
        if i < len(views):
            got = views[i]
            if got is not None:
                return got
        else:
            views.extend([None] * (i + 1 - len(views)))
        rules = self.gp.rules
        heads = frozenset(rules[r].head for r in a.rules)
        leaves = tuple(dict.fromkeys(b for r in a.rules for b in rules[r].body if b not in heads))
        got = views[i] = _View(leaves, heads, self._relevant(a))
        return got

    def _relevant(self, a: Arg) -> frozenset[int]:
        """The literals from which Π_G ∪ A may derive A's conclusion (the conclusion included): strict
        ancestors, walking also through A's own rules."""
        rules = self.gp.rules
        heads: dict[int, list[int]] = {}
        for rid in a.rules:
            heads.setdefault(rules[rid].head, []).append(rid)
        seen = set(self._strict_ancestors(a.conclusion))
        todo = [l for l in heads if l in seen]
        done: set[int] = set()
        while todo:
            l = todo.pop()
            if l in done:
                continue
            done.add(l)
            for rid in heads.get(l, ()):
                for b in rules[rid].body:
                    if b not in seen:
                        new = self._strict_ancestors(b)
                        seen |= new
                        todo.extend(x for x in new if x in heads)
                    elif b in heads:
                        todo.append(b)
        return frozenset(seen)

    def _activates_now(self, h: frozenset[int], a: Arg, view: _View) -> bool:
        """Does Π_G ∪ H ∪ A derive A's conclusion?  A shortcut before the exact closure: if A's rules
        conclude it and every body literal A takes from outside (its *leaves*) follows from Π_G ∪ H, every
        rule of A fires: yes.  (There is no cheap "no": H may hold an intermediate conclusion of A, so a
        leaf that nothing derives need not be needed.)"""
        c = a.conclusion
        if c in h:
            return True
        if c in view.heads:
            closed = None
            for b in view.leaves:
                if b in h:
                    continue
                if closed is None:
                    closed = self.strict_only.extend(h)
                if b not in closed:
                    break
            else:
                return True
        return self.strict_only.derives(c, h, a.rules, view.relevant)

    def _strict_ancestors(self, l: int) -> frozenset[int]:
        got = self._ancestors.get(l)
        if got is None:
            got = self._ancestors[l] = self.strict_only.strict_ancestors((l,))
        return got

    def at_least(self, a: Arg, b: Arg) -> bool:
        """a ⪰ b: every non-trivial activation set of a activates b.  Memoized: ``better(a, b)`` and
        ``better(b, a)`` — a defeater is compared both ways — share both directions."""
        key = _pair(a.id, b.id)
        got = self._at_least.get(key)
        if got is None:
            w = self._witness(a)
            if w is not None and not self._activated(w, b):
                got = False  # a non-trivial activation set of a that does not activate b
            else:
                got = all(self._activated(h, b) for h in self.activation_sets(a))
            self._at_least[key] = got
        return got

    def _witness(self, a: Arg) -> frozenset[int] | None:
        """One non-trivial activation set of ``a``, found without the minimal ones: the literals of Π's
        closure from which ``a``'s conclusion may be derived (`_relevant`), with ``a``'s leaves (the body
        literals its rules do not conclude).  They activate ``a``: each literal of a derivation of the
        conclusion from Π ∪ A is relevant to it, and each one of Π's closure is in the set, so Π_G ∪ A
        derives the rest from them.  They lie in F (each has a derivation from Π ∪ A).  Non-triviality is
        checked: None where Π_G derives the conclusion from them alone.  If the witness does not activate
        b, a ⪰ b is false at once — the usual outcome — and ``a``'s minimal activation sets are not
        computed for it."""
        view = self._view(a)
        if view.witnessed:
            return view.witness
        got = None
        if self.base is not None and a.rules:
            h = frozenset(view.leaves).union(view.relevant.intersection(self.base))
            if not self._trivially(h, a.conclusion):
                got = h
        view.witness = got
        view.witnessed = True
        return got

    def better(self, a: Arg, b: Arg) -> bool:
        key = _pair(a.id, b.id)
        got = self._cache.get(key)
        if got is None:
            self.comparisons += 1
            self.meter.comparisons += 1
            # a ≻ b iff a ⪰ b and not b ⪰ a (the witness of b, when it does not activate a, settles the
            # second without b's minimal activation sets)
            got = self.at_least(a, b) and not self.at_least(b, a)
            self._cache[key] = got
        return got


class _Overlay:
    """The memo of one activation-set computation: its own entries, over the shared Π_G-only families
    of the literals the argument's rules cannot reach (no copy of the shared table)."""

    __slots__ = ("local", "shared", "hidden")

    def __init__(self, shared: dict[int, Family], hidden: set[int]) -> None:
        self.local: dict[int, Family] = {}
        self.shared = shared
        self.hidden = hidden

    def __contains__(self, l: int) -> bool:
        return l in self.local or (l not in self.hidden and l in self.shared)

    def __getitem__(self, l: int) -> Family:
        got = self.local.get(l)
        if got is not None:
            return got
        if l in self.hidden:
            raise KeyError(l)
        return self.shared[l]

    def __setitem__(self, l: int, f: Family) -> None:
        self.local[l] = f

    def update(self, other: dict[int, Family]) -> None:
        self.local.update(other)


class RulePriority:
    """a ≻ b iff some rule of a beats some rule of b and no rule of b beats a rule of a.

    ``higher`` maps a label to the set of labels it beats (the transitive closure of the declarations);
    a ground rule inherits the label of the program rule it instantiates.
    """

    name = "priorities"

    def __init__(self, gp: GroundProgram, higher: dict[str, frozenset[str]], meter: Meter) -> None:
        self.gp = gp
        self.higher = higher
        self.meter = meter
        self._cache: dict[int, bool] = {}

    def sync(self) -> None:
        pass

    def _beats(self, xs: frozenset[int], ys: frozenset[int]) -> bool:
        rules = self.gp.rules
        for x in xs:
            lx = rules[x].label
            if lx is None:
                continue
            beaten = self.higher.get(lx)
            if not beaten:
                continue
            for y in ys:
                ly = rules[y].label
                if ly is not None and ly in beaten:
                    return True
        return False

    def better(self, a: Arg, b: Arg) -> bool:
        key = _pair(a.id, b.id)
        got = self._cache.get(key)
        if got is None:
            self.meter.comparisons += 1
            got = self._beats(a.rules, b.rules) and not self._beats(b.rules, a.rules)
            self._cache[key] = got
        return got


def transitive_priorities(pairs: list[tuple[str, str]]) -> dict[str, frozenset[str]]:
    succ: dict[str, set[str]] = {}
    for hi, lo in pairs:
        succ.setdefault(hi, set()).add(lo)
    out: dict[str, frozenset[str]] = {}
    for start in succ:
        seen: set[str] = set()
        todo = list(succ[start])
        while todo:
            x = todo.pop()
            if x in seen:
                continue
            seen.add(x)
            todo.extend(succ.get(x, ()))
        out[start] = frozenset(seen)
    return out


CRITERIA = ("specificity", "priorities")
