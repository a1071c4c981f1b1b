"""Arguments (García & Simari 2004, Def. 3.1) and sub-arguments.

⟨A, h⟩ is an argument iff A ⊆ Δ, h has a derivation from Π ∪ A, Π ∪ A is non-contradictory, and no proper
subset of A has these properties.  The arguments of every literal are built once, memoized, as minimal
support families (`delp.support`): a literal of the strict closure of Π has exactly the empty argument;
otherwise each rule for the literal combines one argument per body literal, the combination is kept if
Π ∪ A is non-contradictory, and non-minimal combinations are discarded.
"""

from __future__ import annotations


from .budget import Meter
from .closure import Closure
from .grounding import GroundProgram
from .support import Family, Support, flat, solve


class Arg:
    """An argument: its defeasible rules (ground rule ids), its conclusion, and — computed on first use —
    ``derived``, the closure of Π ∪ A beyond the closure of Π.  Identity is the engine's: one object per
    (rules, conclusion).  ``rule_set`` numbers the distinct rule sets: arguments for different conclusions
    with the same rules (through a strict rule, ⟨A, h⟩ and ⟨A, q⟩) share it."""

    __slots__ = ("id", "rules", "conclusion", "rule_set", "_derived", "_closure")

    def __init__(self, id: int, rules: frozenset[int], conclusion: int, closure: Closure, rule_set: int = 0) -> None:
        self.id = id
        self.rules = rules
        self.conclusion = conclusion
        self.rule_set = rule_set
        self._derived: frozenset[int] | None = None
        self._closure = closure

    @property
    def derived(self) -> frozenset[int]:
        d = self._derived
        if d is None:
            d = self._derived = self._closure.extend((), self.rules)
        return d

    def __hash__(self) -> int:
        return self.id

    def __eq__(self, other: object) -> bool:
        return self is other

    def __repr__(self) -> str:
        return f"Arg({self.id}, rules={sorted(self.rules)}, conclusion={self.conclusion})"


class ArgumentBase:
    """All arguments of a ground program, built on demand and memoized per literal."""

    def __init__(self, gp: GroundProgram, closure: Closure, meter: Meter) -> None:
        self.gp = gp
        self.closure = closure
        self.meter = meter
        self._families: dict[int, Family] = {}
        self._args: dict[int, tuple[Arg, ...]] = {}
        self._by_key: dict[tuple[frozenset[int], int], Arg] = {}
        self._rule_sets: dict[frozenset[int], int] = {}  # distinct rule sets, numbered (Arg.rule_set)
        self.all: list[Arg] = []
        self._rules_for: dict[int, list[tuple[tuple[int, ...], int | None]]] = {}
        # literals from which strict rules may lead to a literal whose complement is derivable too
        self._reaches_conflict: set[int] = set()
        self._lits_seen = 0
        self._rules_seen = 0
        self._touches: dict[Support, bool] = {frozenset(): False}
        self._assumed: dict[int, tuple[int, ...]] = {}  # argument id -> its assumptions (`assumptions`)
        self._coherent: dict[frozenset[int], bool] = {}
        self._naf = gp.naf  # default negation in the program (set by the grounder, before this)
        self._empty: Family = (frozenset(),)
        base, empty = closure.base, self._empty
        # no reference to self in these: the memo must not be cyclic (it is freed when its Reasoner is)
        self._leaf = lambda l: empty if l in base else ()
        self._settled = lambda l: l in base
        self.sync()

    def sync(self) -> None:
        """Take in what the ground program gained since the last call (after `Closure.sync`).  Literals
        already in the program keep their rules: growth adds rules only for new literals."""
        gp, base = self.gp, self.closure.base
        der = gp.derivable
        reach = self._reaches_conflict
        todo: list[int] = []
        for l in range(self._lits_seen, len(gp.literals)):
            if l in der and l ^ 1 in der and l not in reach:
                reach.add(l)
                todo.append(l)
        self._lits_seen = len(gp.literals)
        rules = gp.rules
        for r in rules[self._rules_seen :]:
            if r.kind.value == "strict" and r.head in reach:
                for b in r.body:
                    if b not in base and b not in reach:
                        reach.add(b)
                        todo.append(b)
        self._rules_seen = len(rules)
        while todo:
            l = todo.pop()
            for rid in gp.strict_by_head.get(l, ()):
                for b in rules[rid].body:
                    if b not in base and b not in reach:
                        reach.add(b)
                        todo.append(b)

    def _rules(self, l: int) -> list[tuple[tuple[int, ...], int | None]]:
        got = self._rules_for.get(l)
        if got is None:
            gp = self.gp
            rules = gp.rules
            got = [(rules[r].body, None) for r in gp.strict_by_head.get(l, ())]
            got.extend((rules[r].body, r) for r in gp.defeasible_by_head.get(l, ()))
            self._rules_for[l] = got
        return got

    def assumptions(self, arg: Arg) -> tuple[int, ...]:
        """The assumptions of ``arg``: the literals L of the ``not L`` of its rules, in canonical order."""
        got = self._assumed.get(arg.id)
        if got is None:
            rules = self.gp.rules
            got = self._assumed[arg.id] = tuple(
                self.gp.sorted_literals({l for r in arg.rules for l in rules[r].assumptions})
            ) if self.gp.naf else ()
        return got

    def coherent(self, rules: frozenset[int]) -> bool:
        """Does no literal L derived from Π ∪ ``rules`` have ``not L`` among the rules' assumptions?  (An
        argument may not assume what it derives: docs/semantics.md, *Default negation*.)"""
        got = self._coherent.get(rules)
        if got is None:
            gr = self.gp.rules
            assumed = {l for r in rules for l in gr[r].assumptions}
            if not assumed:
                got = True
            else:
                base = self.closure.base
                derived = self.closure.extend((), rules)
                got = not any(l in base or l in derived for l in assumed)
            self._coherent[rules] = got
        return got

    def _accept(self, lit: int, rules: Support, tok: int | None = None, parts: tuple = ()) -> bool:
        """Is Π ∪ rules non-contradictory?  A contradiction needs a literal whose complement is derivable
        too, reached by strict rules from the head of one of the rules: without such a head the set is
        consistent, with no closure to compute.  Whether a set has such a head is remembered per accepted
        set, so a candidate built from accepted parts costs O(parts), not O(rules)."""
        if self._naf and not self.coherent(flat(rules)):
            return False
        touch = self._touches
        if tok is None and not parts:
            t = any(self.gp.rules[r].head in self._reaches_conflict for r in rules)
        else:
            t = (tok is not None and self.gp.rules[tok].head in self._reaches_conflict) or any(
                touch.get(p, True) for p in parts
            )
        if t and not self.closure.is_consistent(self.closure.extend((), rules)):
            return False
        touch[rules] = t
        return True

    def arguments(self, lit: int) -> tuple[Arg, ...]:
        """Every argument for ``lit``, smallest first, in a stable order."""
        got = self._args.get(lit)
        if got is not None:
            return got
        if lit not in self.gp.derivable:  # no rule has it as head and it is no fact: no argument
            self._args[lit] = ()
            return ()
        fam = solve(
            lit,
            self._rules,
            self._leaf,
            self._families,
            self._accept,
            self.meter.add_candidates,
            self._settled,
            self.meter.check_supports,
            self.meter.add_supports,
        )
        # canonical order (smallest first, then by the rules' canonical keys): independent of the order
        # in which the program was grounded
        rk = self.gp.rule_key
        sets = [flat(s) for s in fam]
        ordered = sets if len(sets) == 1 else sorted(sets, key=lambda s: (len(s), sorted(rk(r) for r in s)))
        out = tuple(self._make(s, lit) for s in ordered)
        self._args[lit] = out
        return out

    def _make(self, rules: frozenset[int], lit: int) -> Arg:
        key = (rules, lit)
        a = self._by_key.get(key)
        if a is None:
            rs = self._rule_sets.setdefault(rules, len(self._rule_sets))
            a = Arg(len(self.all), rules, lit, self.closure, rs)
            self._by_key[key] = a
            self.all.append(a)
            self.meter.add_arguments(1)
        return a

    def sub_arguments(self, arg: Arg, at: int) -> tuple[Arg, ...]:
        """The sub-arguments of ``arg`` concluding ``at`` (arguments ⟨B, at⟩ with B ⊆ A)."""
        if at == arg.conclusion:
            return (arg,)
        return tuple(b for b in self.arguments(at) if b.rules <= arg.rules)

    def is_sub_argument(self, b: Arg, a: Arg) -> bool:
        return b.rules <= a.rules

