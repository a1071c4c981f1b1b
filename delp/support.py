"""Minimal support families: the shared fixpoint behind arguments and activation sets.

For a literal ``l``, a *support* is a set of tokens (defeasible rule ids for arguments, literal ids for
activation sets) from which ``l`` follows.  With ``leaf(l)`` the supports ``l`` has on its own and, for each
rule ``head <- body`` (tagged with an optional token), the product of the supports of the body literals,

    fam(l) = minimal( leaf(l) ∪ { {tok} ∪ S1 ∪ ... ∪ Sn : rule for l, Si ∈ fam(bi) } ∩ accepted )

is computed as a least fixpoint, strongly connected component by component (iterative Tarjan: no
recursion, so a chain of 100 000 rules does not overflow).  Every minimal support of ``l`` is built from
minimal supports of the literals of some rule body (a shortest derivation from a minimal set uses only
minimal sub-derivations), so the minimal families are complete.
"""

from __future__ import annotations

from itertools import product
from typing import Callable, Iterable, Iterator, Protocol, Sequence


class Union:
    """A support kept as an unflattened union — ``own`` ∪ parts — so that a long chain of rules shares its
    sub-supports instead of copying them (chain(n) would otherwise build sets of sizes 1, 2, ..., n).
    Used only outside cycles, for large unions; `flat` materializes it (iteratively: no recursion), and
    identity is the object's, as for the memo keys it serves."""

    __slots__ = ("own", "parts", "size", "_flat")

    def __init__(self, own: frozenset[int], parts: tuple, size: int) -> None:
        self.own = own
        self.parts = parts
        self.size = size  # an upper bound on the number of members
        self._flat: frozenset[int] | None = None

    def flat(self) -> frozenset[int]:
        got = self._flat
        if got is None:
            out: set[int] = set(self.own)
            seen: set[int] = set()
            stack = list(self.parts)
            while stack:
                p = stack.pop()
                if type(p) is Union:
                    if id(p) in seen:
                        continue
                    seen.add(id(p))
                    if p._flat is not None:
                        out |= p._flat
                        continue
                    out |= p.own
                    stack.extend(p.parts)
                else:
                    out |= p
            got = self._flat = frozenset(out)
        return got

    def __iter__(self) -> Iterator[int]:
        return iter(self.flat())

    def __len__(self) -> int:
        return len(self.flat())


LAZY_OVER = 64  # unions whose parts hold more members than this stay unflattened


def flat(s) -> frozenset[int]:
    return s.flat() if type(s) is Union else s


Support = frozenset[int] | Union
Family = tuple  # of Support
class Memo(Protocol):
    """What `solve` needs of its memo: a dict of families, or a view over one (`delp.criteria`)."""

    def __contains__(self, l: int, /) -> bool: ...
    def __getitem__(self, l: int, /) -> Family: ...
    def __setitem__(self, l: int, f: Family, /) -> None: ...
    def update(self, other: dict[int, Family], /) -> None: ...


RulesFor = Callable[[int], Sequence[tuple[Sequence[int], int | None]]]


Tick = Callable[[int], None]
TICK_SETS = 64  # candidate sets between two calls of a `Tick` in `minimize`


def minimize(sets: Iterable, tick: Tick | None = None) -> Family:
    """The ⊆-minimal sets of ``sets``, deduplicated, in a canonical order (size, then sorted members).
    A single candidate is returned as it is (a `Union` stays unflattened).

    ``tick(kept)`` is called every `TICK_SETS` candidates with the number of minimal sets kept so far,
    so that a budget (sets kept, time, interrupts) stops a long minimization while it runs."""
    sets = list(sets)
    if len(sets) == 1:
        return (sets[0],)
    distinct = {flat(x) for x in sets}
    n = len(distinct)
    if n <= 1:
        return tuple(distinct)
    if n == 2:  # the most frequent case, without the general machinery
        a, b = distinct
        la, lb = len(a), len(b)
        if la > lb or (la == lb and sorted(a) > sorted(b)):
            a, b = b, a
        # a comes first; b, no smaller, is not below a (they differ), so b is minimal unless a ⊆ b
        return (a,) if a <= b else (a, b)
    # sorted by (size, sorted members): no two distinct sets tie, so the sets themselves are never compared
    keyed = sorted([(len(s), sorted(s), s) for s in distinct])
    if not keyed[0][0]:
        return (keyed[0][2],)  # the empty set is below every other
    out: list[frozenset[int]] = []
    # the minimal sets kept so far, by their least member: a kept m ⊆ s has its least member in s
    by_least: dict[int, list[frozenset[int]]] = {}
    for k, (size, members, s) in enumerate(keyed):
        if tick is not None and not k % TICK_SETS:
            tick(len(out))
        below = False  # is some kept set (none is larger) a subset of s?
        if len(out) <= size:  # fewer kept sets than members: test them all
            for m in out:
                if m <= s:
                    below = True
                    break
        else:  # only those whose least member is in s
            for x in members:
                ms = by_least.get(x)
                if ms is not None:
                    for m in ms:
                        if m <= s:
                            below = True
                            break
                    if below:
                        break
        if not below:
            out.append(s)
            by_least.setdefault(members[0], []).append(s)
    return tuple(out)


def solve(
    target: int,
    rules_for: RulesFor,
    leaf: Callable[[int], Family],
    known: Memo,
    accept: Callable[[int, Support, int | None, tuple], bool] | None = None,
    on_candidates: Callable[[int], None] | None = None,
    settled: Callable[[int], bool] | None = None,
    tick: Tick | None = None,
    on_settled: Callable[[int], None] | None = None,
) -> Family:
    """Compute ``fam(target)``, storing every family it settles in ``known`` (the memo).

    ``accept(l, s, tok, parts)`` may refuse a candidate ``s`` for ``l`` built from the rule token ``tok``
    and the body supports ``parts``.

    ``settled(l)`` may declare a literal's family final without exploring its rules (e.g. a literal of the
    base, whose only minimal support is the empty set).

    Budgets: ``on_candidates(n)`` is told of the candidates of each rule before they are built;
    ``tick(kept)`` is called as long minimizations go (`minimize`); ``on_settled(n)`` is told of the
    members of the families of each component as it is settled.
    """
    if target in known:
        return known[target]
    # iterative Tarjan over the literals reachable through rule bodies
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    counter = 0
    work: list[tuple[int, list[int], int]] = []

    def succ(l: int) -> list[int]:
        if settled is not None and settled(l):
            return []
        out: list[int] = []
        seen: set[int] = set()
        for body, _tok in rules_for(l):
            for b in body:
                if b not in seen and b not in known:
                    seen.add(b)
                    out.append(b)
        return out

    index[target] = low[target] = counter
    counter += 1
    stack.append(target)
    on_stack.add(target)
    work.append((target, succ(target), 0))
    while work:
        node, children, i = work[-1]
        if i < len(children):
            work[-1] = (node, children, i + 1)
            c = children[i]
            if c in known:
                continue
            if c not in index:
                index[c] = low[c] = counter
                counter += 1
                stack.append(c)
                on_stack.add(c)
                work.append((c, succ(c), 0))
            elif c in on_stack:
                low[node] = min(low[node], index[c])
            continue
        work.pop()
        if work:
            parent = work[-1][0]
            low[parent] = min(low[parent], low[node])
        if low[node] == index[node]:
            comp: list[int] = []
            while True:
                x = stack.pop()
                on_stack.discard(x)
                comp.append(x)
                if x == node:
                    break
            _settle(comp, rules_for, leaf, known, accept, on_candidates, settled, tick, on_settled)
    return known[target]


_EMPTY: frozenset[int] = frozenset()


def _size(x) -> int:
    return x.size if type(x) is Union else len(x)


def _settle(comp, rules_for, leaf, known, accept, on_candidates, settled, tick=None, on_settled=None) -> None:
    members = set(comp)
    current: dict[int, Family] = {l: () for l in comp}
    cyclic = len(comp) > 1 or any(
        comp[0] in body for body, _ in (rules_for(comp[0]) if not (settled and settled(comp[0])) else ())
    )
    while True:
        changed = False
        for l in sorted(comp):
            cands: list[Support] = list(leaf(l))
            s: Support
            if not (settled is not None and settled(l)):
                for body, tok in rules_for(l):
                    fams = []
                    ok = True
                    for b in body:
                        f = current[b] if b in members else known[b]
                        if not f:
                            ok = False
                            break
                        fams.append(f)
                    if not ok:
                        continue
                    extra = frozenset((tok,)) if tok is not None else _EMPTY
                    n = 1
                    for f in fams:
                        n *= len(f)
                    if on_candidates is not None:
                        on_candidates(n)
                    # one support for each body literal (the usual case): one combination, no product
                    combos = (tuple([f[0] for f in fams]),) if n == 1 else product(*fams)
                    for k, combo in enumerate(combos):
                        if on_candidates is not None and k and not k & 255:
                            on_candidates(0)  # lets a time budget interrupt a long product
                        if not combo:
                            s = extra
                        elif len(combo) == 1:
                            x = combo[0]
                            if not extra:
                                s = x
                            elif type(x) is Union:
                                s = extra | x.flat() if cyclic else Union(extra, combo, x.size + 1)
                            elif not cyclic and len(x) > LAZY_OVER:
                                s = Union(extra, combo, len(x) + 1)
                            else:
                                s = extra | x
                        elif any(type(x) is Union for x in combo):
                            if cyclic:
                                s = extra.union(*(flat(x) for x in combo))
                            else:
                                s = Union(extra, combo, len(extra) + sum(_size(x) for x in combo))
                        else:
                            s = extra.union(*combo)
                            if not cyclic and len(s) > LAZY_OVER:
                                s = Union(s, (), len(s))
                        if accept is None or accept(l, s, tok, combo):
                            cands.append(s)
            fam = minimize(cands, tick)
            if fam != current[l]:
                current[l] = fam
                changed = True
        if not changed or not cyclic:
            break
    if on_settled is not None:
        on_settled(sum(len(f) for f in current.values()))
    known.update(current)
