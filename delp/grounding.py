"""Ground(P): the relevant ground instances of a program's schematic rules.

Instantiation is bottom-up and semi-naive over the set F of literals that have a *defeasible derivation*
from the whole program (facts, strict and defeasible rules, ignoring consistency).  A rule instance whose
body is not contained in F can take part in no derivation, so it is never built; this is the only pruning,
and it is exact.  Variables bound by no body literal (rule (31) of the paper: ``O``) range over the
Herbrand universe: every constant of the program.  Built-ins are evaluated as soon as their variables are
bound; a true ground built-in is dropped from the body used for reasoning (it is a truth of the language)
but kept in the rule's display form.  ``X is E`` binds X once E's variables are bound (`_Plan._arith_plan`
orders the arithmetic built-ins by their dependencies), so X does not range over the universe.

The result is a `GroundProgram`: literals interned as integers (with their complements), rules as
`GroundRule` with integer heads and bodies, and indexes by head and by body literal.
"""

from __future__ import annotations

from itertools import product
from typing import Any, Callable, Final, Iterator, Union, cast, final

from .budget import no_cyclic_gc
from .builtins import Arith, holds
from .errors import BudgetExceeded
from .program import Program
from .terms import Builtin, Const, Literal, Naf, Rule, RuleKind, Term, Var

Key = tuple[str, int, bool]  # predicate, arity, negated

# A literal or rule id as the grounder stores it: the int object made with the id, stored as it is in every
# container.  `Any` on purpose: compiled by mypyc, an `int` is unboxed where it is read and boxed anew where
# it is stored, so one id stored in five containers became five int objects of 32 bytes; values and
# containers typed `Any` keep the one object, as the interpreter does (docs/performance.md, *Knowledge
# bases at Datalog scale*).  The ground program's fields stay typed `int`: readers are unaffected.
Id = Any


@final
class GroundRule:
    """One ground instance of a program rule (immutable: its attributes are `Final`, see delp.terms).

    ``body`` holds the literal ids the rule needs (true built-ins removed, duplicates removed, source
    order kept); ``display`` is the ground rule as the user wrote it (built-ins included), built on first
    use when the grounder passes a function for it (most ground rules are never printed).  ``assumptions``
    holds the literal ids L of the rule's ``not L`` (default negation, defeasible rules only): conditions,
    not premises — the rule fires from ``body`` alone (docs/semantics.md, *Default negation*).
    """

    __slots__ = ("id", "head", "body", "kind", "source_index", "label", "_display", "assumptions")

    def __init__(
        self,
        id: int,
        head: int,
        body: tuple[int, ...],
        kind: RuleKind,
        display: "Rule | Callable[[], Rule] | _SameBody",
        source_index: int,
        label: str | None = None,
        assumptions: tuple[int, ...] = (),
    ) -> None:
        self.id: Final = id  # its place in the ground program's rules
        self.head: Final = head  # literal ids (`GroundProgram.lit`)
        self.body: Final = body
        self.kind: Final = kind
        self.source_index: Final = source_index  # the program rule it instantiates (its index in `Program.rules`)
        self.label: Final = display.label if isinstance(display, Rule) else label
        self._display: Rule | Callable[[], Rule] | _SameBody = display  # replaced by the rule once built
        self.assumptions: Final = assumptions

    @property
    def display(self) -> Rule:
        d = self._display
        if not isinstance(d, Rule):
            d = d.of(self) if isinstance(d, _SameBody) else d()
            self._display = d
        return d

    def _ident(self) -> tuple:
        return (self.id, self.head, self.body, self.kind, self.source_index, self.assumptions)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GroundRule) and self._ident() == other._ident()

    def __hash__(self) -> int:
        return hash(self._ident())

    def __repr__(self) -> str:
        return f"GroundRule({self.id}, {self.display.text()!r})"

    @property
    def is_defeasible(self) -> bool:
        return self.kind is RuleKind.DEFEASIBLE

    def __str__(self) -> str:
        return self.display.text()


RuleIds = Union[tuple[Id, ...], list[Id]]  # rule ids in an index of `GroundProgram`: see `index_rule`


def index_rule(index: dict[Id, RuleIds], key: Id, rid: Id) -> None:
    """Add rule ``rid`` under ``key``: a 1-tuple for the first, a list from the second on.  (LUBM at 14
    universities has 160,000 index entries of one rule: 5 MB less than as lists.)"""
    got = index.get(key)
    if got is None:
        index[key] = (rid,)
    elif isinstance(got, list):
        got.append(rid)
    else:
        index[key] = [got[0], rid]


class GroundProgram:
    """The ground program, indexed.  Built once per `Reasoner`; never mutated afterwards.  (A plain
    slotted class: a dataclass costs about 1 ms to create at import, at every start.)"""

    __slots__ = (
        "literals", "index", "facts", "rules", "strict_by_head", "defeasible_by_head", "strict_by_body",
        "derivable", "universe", "signatures", "sort_keys", "_rule_keys", "naf",
    )

    def __init__(self) -> None:
        # by id; None: a complement not made yet (`lit`).  A literal and its complement have ids i and i ^ 1
        # (an even id and the next one): `complement_id`, with no table
        self.literals: list[Literal | None] = []
        self.index: dict[Literal, int] = {}
        self.facts: list[int] = []
        self.rules: list[GroundRule] = []
        # rule ids by head / body literal: a tuple for one rule (most literals: 48 bytes, not a list's 80),
        # a list from the second on (`index_rule`); read them as sequences
        self.strict_by_head: dict[int, RuleIds] = {}
        self.defeasible_by_head: dict[int, RuleIds] = {}
        self.strict_by_body: dict[int, RuleIds] = {}
        self.derivable: set[int] = set()  # F: literals with a defeasible derivation
        self.universe: tuple[Const, ...] = ()
        self.signatures: frozenset[tuple[str, int]] = frozenset()
        # canonical order keys, independent of the order of grounding (so of the queries asked before)
        self.sort_keys: dict[int, tuple] = {}  # by literal id, made when first asked (`lit_key`)
        self._rule_keys: dict[int, tuple] = {}
        self.naf = False  # the program has default negation (`not L`): some rule may have assumptions

    def __repr__(self) -> str:
        return f"GroundProgram({len(self.rules)} rules, {len(self.facts)} facts, {len(self.literals)} literal ids)"

    def intern(self, lit: Literal) -> int:
        return self.intern_id(lit)

    def intern_id(self, lit: Literal) -> Id:
        """`intern`, giving the id as the object stored (`Id`).  A literal and its complement get ids i and
        i + 1 together (i even: `complement_id`), but the complement's `Literal` is made only when it is
        first needed (`lit`, or interned itself): most complements are never asked about (LUBM: 170,000
        literals and as many complements, 17 MB)."""
        got: Id = self.find(lit)
        if got is not None:
            if self.literals[got] is None:  # found through its complement: made now, as ``lit`` itself
                self._make(got, lit)
            return got
        i: Id = len(self.literals)
        self.literals.append(lit)
        self.literals.append(None)
        self.index[lit] = i
        return i

    def find(self, lit: Literal) -> int | None:
        """The id of ``lit`` if it or its complement is interned (a complement not made yet included),
        else None.  Never interns."""
        got = self.index.get(lit)
        if got is not None:
            return got
        k = self.index.get(lit.complement())
        return k ^ 1 if k is not None else None

    def lit(self, i: int) -> Literal:
        got = self.literals[i]
        if got is None:  # a complement not made yet
            partner = self.literals[i ^ 1]
            assert partner is not None
            got = partner.complement()
            self._make(i, got)
        return got

    @staticmethod
    def complement_id(i: int) -> int:
        """The id of the complement of the literal of id ``i`` (made or not: `lit`)."""
        return i ^ 1

    def _make(self, i: Id, lit: Literal) -> None:
        """Record the `Literal` of id ``i``, a complement not made until now."""
        self.literals[i] = lit
        self.index[lit] = i

    def add_rule(self, gr: GroundRule) -> None:
        """Append a (non-fact) ground rule, ``gr.id == len(self.rules)``, and index it."""
        self.rules.append(gr)
        if gr.kind is RuleKind.STRICT:
            index_rule(self.strict_by_head, gr.head, gr.id)
            for b in gr.body:
                index_rule(self.strict_by_body, b, gr.id)
        else:
            index_rule(self.defeasible_by_head, gr.head, gr.id)

    def lit_key(self, i: int) -> tuple:
        """A literal's place in the canonical order (predicate, arity, arguments, sign)."""
        k = self.sort_keys.get(i)
        if k is None:  # made on first use: most literals are never sorted
            k = self.sort_keys[i] = self.lit(i).sort_key()
        return k

    def rule_key(self, rid: int) -> tuple:
        """A ground rule's place in the canonical order: the program rule it instantiates, then its head
        and body literals in canonical order."""
        r = self.rules[rid]
        got = self._rule_keys.get(rid)
        if got is None or got[0] is not r:
            keys, k = self.sort_keys, self.lit_key
            got = self._rule_keys[rid] = (
                r, (r.source_index, keys.get(r.head) or k(r.head), tuple([keys.get(b) or k(b) for b in r.body]))
            )
        return got[1]

    def sorted_literals(self, ids) -> list[int]:
        keys = self.sort_keys
        if type(ids) is not list and type(ids) is not tuple and type(ids) is not set and type(ids) is not frozenset:
            ids = list(ids)
        try:  # a key not made yet is missing
            return sorted(ids, key=keys.__getitem__)
        except KeyError:
            for i in ids:
                if i not in keys:
                    self.lit_key(i)
            return sorted(ids, key=keys.__getitem__)

    @property
    def strict_rules(self) -> list[GroundRule]:
        return [r for r in self.rules if r.kind is RuleKind.STRICT]

    @property
    def defeasible_rules(self) -> list[GroundRule]:
        return [r for r in self.rules if r.kind is RuleKind.DEFEASIBLE]


def instance_key(source_index: int, body: tuple) -> tuple:
    """The canonical choice among ground instances of rules that coincide (same kind, head and set of body
    literals, e.g. ``r(b) -< s(a, b), s(b, b)`` from Y, Z = a, b or b, a): the first program rule, then
    the body in canonical literal order.  Both groundings keep the same one, whatever order they find
    them in."""
    return (source_index, tuple(b.sort_key() if type(b) is Literal else (chr(0x10FFFF), str(b)) for b in body))


def keep_instance(gp: "GroundProgram", seen: dict, ident, gr: "GroundRule", first_id: int = 0) -> bool:
    """Record ``gr`` unless an instance with the same ``ident`` is kept already; of two, keep the
    canonical one (`instance_key`), in place.  Returns True if ``gr`` is new (to be appended)."""
    rid = seen.get(ident)
    if rid is None:
        seen[ident] = gr.id
        return True
    if rid >= first_id and rid >= 0:
        old = gp.rules[rid]
        # the program rules' order decides first: the bodies' display forms (each a `Rule` made for the
        # purpose, and its literals' sort keys) only between two instances of one program rule
        if gr.source_index < old.source_index or (
            gr.source_index == old.source_index
            and instance_key(gr.source_index, gr.display.body) < instance_key(old.source_index, old.display.body)
        ):
            gp.rules[rid] = GroundRule(
                rid, gr.head, gr.body, gr.kind, gr.display, gr.source_index, gr.label, gr.assumptions
            )
    return False


def herbrand_universe(program: Program) -> tuple[Const, ...]:
    """Every constant of the program, in order of first appearance."""
    seen: dict[Const, None] = {}
    for r in program.rules:
        for t in r.head.args:
            if type(t) is Const:
                seen.setdefault(t, None)
        for b in r.body:
            terms = b.args if type(b) is Literal else b.terms()
            for t in terms:
                if type(t) is Const:
                    seen.setdefault(t, None)
    return tuple(seen)


def signatures(program: Program) -> frozenset[tuple[str, int]]:
    out = set()
    for r in program.rules:
        out.add(r.head.signature)
        for b in r.body:
            if type(b) is Literal:
                out.add(b.signature)
            elif type(b) is Naf:
                out.add(b.literal.signature)
    return frozenset(out)


class _Store:
    """The growing set F, as literal ids (`GroundProgram.lit`), indexed by key and, for the argument
    positions the joins look up, by (key, position, constant); ``members`` is the set of F's ids,
    ``order`` each one's place in F (kept only when a rule with arithmetic needs it)."""

    __slots__ = ("lits", "members", "order", "by_key", "by_arg", "_indexed")

    def __init__(self, lits: list[Literal], members: set[int], keep_order: bool) -> None:
        self.lits = lits
        self.members: set[Id] = members
        self.order: dict[int, int] | None = {} if keep_order else None
        self.by_key: dict[Key, list[Id]] = {}
        # (key, position) -> constant -> the ids in F with that constant there, in F's order; made when a
        # join first looks one up (from `by_key`), then kept up to date
        self.by_arg: dict[tuple[Key, int], dict[Term, list[Id]]] = {}
        self._indexed: dict[Key, list[tuple[int, dict[Term, list[Id]]]]] = {}

    def add(self, key: Key, hid: Id) -> bool:
        members = self.members
        if hid in members:
            return False
        if self.order is not None:
            self.order[hid] = len(members)
        members.add(hid)
        got = self.by_key.get(key)
        if got is None:
            self.by_key[key] = [hid]
        else:
            got.append(hid)
        indexed = self._indexed.get(key)
        if indexed is not None:
            args = self.lits[hid].args
            for j, index in indexed:
                at = index.get(args[j])
                if at is None:
                    index[args[j]] = [hid]
                else:
                    at.append(hid)
        return True

    def _index(self, key: Key, j: int) -> dict[Term, list[Id]]:
        index: dict[Term, list[Id]] = {}
        lits = self.lits
        for hid in self.by_key.get(key, ()):
            a = lits[hid].args[j]
            at = index.get(a)
            if at is None:
                index[a] = [hid]
            else:
                at.append(hid)
        self.by_arg[(key, j)] = index
        self._indexed.setdefault(key, []).append((j, index))
        return index

    def candidates(self, key: Key, pattern: tuple, binding: dict) -> list[Id]:
        for i, t in enumerate(pattern):
            c = t if type(t) is Const else binding.get(t)
            if c is not None:
                index = self.by_arg.get((key, i))
                if index is None:
                    index = self._index(key, i)
                return index.get(c, [])
        return self.by_key.get(key, [])


def _key(lit: Literal) -> Key:
    return (lit.predicate, len(lit.args), lit.negated)


def _match(pattern: tuple, args: tuple[Const, ...], binding: dict) -> dict | None:
    new = None
    for t, a in zip(pattern, args):
        if type(t) is Const:
            if t != a:
                return None
        else:
            cur = binding.get(t) if new is None else new.get(t)
            if cur is None:
                if new is None:
                    new = dict(binding)
                new[t] = a
            elif cur != a:
                return None
    return binding if new is None else new


class _Plan:
    """A schematic rule prepared for joining: body literals, built-ins, and which built-in to test when.

    ``arith``: the rule has an arithmetic built-in; its checks are then `Arith` objects (an ``is``
    binds its variable there, if no literal bound it before) and plain `Builtin`, applied by `_apply_all`."""

    def __init__(self, index: int, rule: Rule) -> None:
        self.index = index
        self.rule = rule
        self.lits = rule.literals()
        self.naf = rule.assumptions()  # substituted once the positive body is joined (safe: check_rule)
        self.keys = [_key(l) for l in self.lits]
        self.head_key = _key(rule.head)
        self.builtins = rule.builtins()
        self.arith = any(b.arithmetic for b in self.builtins)
        self.fast = False  # see `_compile`
        self.same_body: _SameBody | None = None  # the display form of its ground rules (`_ground`)
        if self.arith:
            self._arith_plan()
            return
        bound: set[Var] = set()
        # built-ins checkable after literal i (i = -1: before any literal)
        self.checks: list[list[Builtin]] = [[] for _ in range(len(self.lits) + 1)]
        pending = list(self.builtins)
        for i in range(-1, len(self.lits)):
            if i >= 0:
                bound.update(self.lits[i].variables())
            still: list[Builtin] = []
            for b in pending:
                (self.checks[i + 1] if set(b.variables()) <= bound else still).append(b)
            pending = still
        self.free_builtins = pending  # need variables from the Herbrand universe
        self.free_vars = [v for v in rule.variables() if v not in bound]
        # a rule with `not L` keeps the binding (its assumptions are substituted from it)
        self.fast = bool(self.lits) and not self.builtins and not self.free_vars and not self.naf
        if self.fast:
            self._compile()

    def _compile(self) -> None:
        """The plan of a rule with neither built-ins nor free variables as slot operations (`_join_fast`):
        each variable gets a slot; per body literal, ``probe`` is the first argument position bound before
        it (a constant, or a variable of an earlier literal: the argument index to look up) and ``ops``
        test or fill the slots; ``head_ops`` make the head's arguments."""
        slot: dict[Var, int] = {}
        self.probes: list[tuple[int, bool, Any] | None] = []
        self.ops: list[tuple[tuple[int, int, Any], ...]] = []
        for lit in self.lits:
            probe: tuple[int, bool, Any] | None = None
            for j, t in enumerate(lit.args):
                if type(t) is Const:
                    probe = (j, True, t)
                    break
                if t in slot:
                    probe = (j, False, slot[t])
                    break
            self.probes.append(probe)
            ops: list[tuple[int, int, Any]] = []
            for j, t in enumerate(lit.args):
                if type(t) is Const:
                    ops.append((j, 0, t))  # the argument must be this constant
                elif t in slot:
                    ops.append((j, 1, slot[t]))  # must equal the slot's value
                else:
                    slot[t] = len(slot)
                    ops.append((j, 2, slot[t]))  # fills the slot
            self.ops.append(tuple(ops))
        self.slots = len(slot)
        self.head_ops: tuple[tuple[bool, Any], ...] = tuple(
            (True, t) if type(t) is Const else (False, slot[t]) for t in self.rule.head.args
        )
        # a head with exactly the arguments of a body literal (``p(X, Y) <- q(X, Y)``) shares its tuple
        hargs = self.rule.head.args
        self.head_from = next((i for i, l in enumerate(self.lits) if l.args == hargs and all(type(t) is Var for t in hargs)), -1)

    def _arith_plan(self) -> None:
        """The checks of a rule with arithmetic: each built-in as soon as the variables it needs are bound
        (for ``is``: its expression's), an ``is`` binding its variable if it is not bound yet."""
        bound: set[Var] = set()
        self.checks = [[] for _ in range(len(self.lits) + 1)]
        pending: list = [Arith(b, self.rule) if b.arithmetic else b for b in self.builtins]
        for i in range(-1, len(self.lits)):
            if i >= 0:
                bound.update(self.lits[i].variables())
            grew = True
            while grew:  # an `is` that binds may make others ready
                grew = False
                still = []
                for b in pending:
                    needs = b.needs if type(b) is Arith else set(b.variables())
                    if needs <= bound:
                        self.checks[i + 1].append(b)
                        if type(b) is Arith and b.is_ and not b.target[0] and b.target[1] not in bound:
                            bound.add(b.target[1])
                            grew = True
                    else:
                        still.append(b)
                pending = still
        self.free_builtins = pending  # plain built-ins on variables from the Herbrand universe
        self.free_vars = [v for v in self.rule.variables() if v not in bound]


def _holds_all(checks: list[Builtin], binding: dict) -> bool:
    for b in checks:
        if not holds(b.substitute(binding)):
            return False
    return True


def _apply_all(checks: list, binding: dict) -> dict | None:
    """The binding after the checks of a rule with arithmetic (extended by each ``is`` that binds), or
    None if one is false.  Raises `delp.errors.EvaluationError` on a division by zero or a type error."""
    get = None
    for b in checks:
        if type(b) is Builtin:
            if not holds(b.substitute(binding)):
                return None
            continue
        if get is None:
            get = _getter(binding)
        is_c, x = b.target if b.is_ else (True, None)
        if b.is_ and not is_c and x not in binding:
            binding = dict(binding)
            binding[x] = Const(b.value(get))
            get = _getter(binding)
        elif not b.test(get):
            return None
    return binding


def _getter(binding: dict):
    return lambda v: binding[v].value


TICK_EVERY = 4096  # join steps between two checks of the clock and of interrupts


def _join(
    store: _Store, plan: _Plan, delta_pos: int, delta: dict[Key, set[Id]], tick: Callable[[], None] | None = None
) -> Iterator[tuple[dict, tuple[Id, ...]]]:
    """Bindings of the body with literal ``delta_pos`` from the delta, earlier ones from the old part,
    later ones from all of F; depth first, left to right; each with the ids of the literals it matched,
    in body order.  Iterative (an explicit stack: a body of any length), and ``tick`` is called every
    `TICK_EVERY` steps (the time budget, interrupts).  The built-ins are tested as soon as their variables
    are bound (`_apply_all`: with arithmetic, an ``is`` binds its variable there)."""
    lits, keys, checks = plan.lits, plan.keys, plan.checks
    n = len(lits)
    b0 = _apply_all(checks[0], {})
    if b0 is None:
        return
    if n == 0:
        yield b0, ()
        return
    order = store.order if plan.arith else None
    assert order is not None or not plan.arith  # kept when a rule has arithmetic
    lit_args = store.lits

    def cands(i: int, binding: dict) -> list[Id]:
        key = keys[i]
        pattern = lits[i].args
        if i == delta_pos:
            new = delta.get(key)
            if not new:
                return []
            if order is not None:
                # the delta's literals in the order of F (as the candidates are), without scanning F: a
                # rule that counts is joined with one new literal per round (`_match` tests the pattern)
                return sorted(new, key=order.__getitem__)
            return [h for h in store.candidates(key, pattern, binding) if h in new]
        if i < delta_pos:
            old = delta.get(key)
            if not old:
                return store.candidates(key, pattern, binding)  # not changed under a join: F does not grow
            return [h for h in store.candidates(key, pattern, binding) if h not in old]
        return store.candidates(key, pattern, binding)

    stack: list[list] = [[0, b0, cands(0, b0), 0]]
    chosen: list[Id] = [0] * n
    steps = 0
    while stack:
        frame = stack[-1]
        i, binding, cl, k = frame
        if k >= len(cl):
            stack.pop()
            continue
        frame[3] = k + 1
        steps += 1
        if tick is not None and steps % TICK_EVERY == 0:
            tick()
        h = cl[k]  # an `Id` (the frames are untyped lists)
        nb = _match(lits[i].args, lit_args[h].args, binding)
        if nb is None:
            continue
        if checks[i + 1]:
            nb = _apply_all(checks[i + 1], nb)
            if nb is None:
                continue
        chosen[i] = h
        if i + 1 == n:
            yield nb, tuple(chosen)
        else:
            stack.append([i + 1, nb, cands(i + 1, nb), 0])


def _join_fast(
    store: _Store,
    plan: _Plan,
    delta_pos: int,
    delta: dict[Key, list[Id]],
    sets: dict[Key, set[Id]],
    room: int,
    max_rules: int,
    tick: Callable[[], None] | None,
) -> list[tuple[tuple[Term, ...], tuple[Id, ...]]]:
    """`_join` for a plan with neither built-ins nor free variables (`_Plan._compile`), on slots instead of
    binding dicts: the same instances in the same order (depth first, left to right, each literal's
    candidates in F's order), as (head arguments, matched ids); at most ``room`` of them."""
    lits = store.lits
    keys, probes, all_ops, head_ops, head_from = plan.keys, plan.probes, plan.ops, plan.head_ops, plan.head_from
    n = len(keys)
    vals: list[Any] = [None] * plan.slots
    found: list[tuple[tuple[Term, ...], tuple[Id, ...]]] = []
    by_key, by_arg = store.by_key, store.by_arg

    def cands(i: int) -> list[Id]:
        key = keys[i]
        probe = probes[i]
        if i == delta_pos:
            new = delta.get(key)
            if not new:
                return []
            if probe is None:
                return new  # in F's order: the filter of F by the delta
            # the smaller of the delta and the argument index (both in F's order; `ops` test the rest)
            j, is_c, x = probe
            c = x if is_c else vals[x]
            index = by_arg.get((key, j))
            if index is None:
                index = store._index(key, j)
            got = index.get(c, ())
            if len(got) <= len(new):
                s = sets[key]
                return [h for h in got if h in s]
            return new
        if probe is None:
            got = by_key.get(key, [])
        else:
            j, is_c, x = probe
            c = x if is_c else vals[x]
            index = by_arg.get((key, j))
            if index is None:
                index = store._index(key, j)
            got = index.get(c, [])
        if i < delta_pos:
            old = sets.get(key)
            if old:
                return [h for h in got if h not in old]
        return got

    cl_stack: list[list[Id]] = [cands(0)]
    k_stack = [0]
    chosen: list[Id] = [0] * n
    steps = 0
    i = 0
    while True:
        cl = cl_stack[i]
        k = k_stack[i]
        if k >= len(cl):
            if i == 0:
                break
            cl_stack.pop()
            k_stack.pop()
            i -= 1
            continue
        k_stack[i] = k + 1
        steps += 1
        if tick is not None and steps % TICK_EVERY == 0:
            tick()
        h: Id = cl[k]
        args = lits[h].args
        ok = True
        for j, kind, x in all_ops[i]:
            if kind == 2:
                vals[x] = args[j]
            elif kind == 1:
                if args[j] != vals[x]:
                    ok = False
                    break
            elif args[j] != x:
                ok = False
                break
        if not ok:
            continue
        chosen[i] = h
        if i + 1 == n:
            if head_from >= 0:
                found.append((lits[chosen[head_from]].args, tuple(chosen)))
            else:
                found.append((tuple([x if is_c else vals[x] for is_c, x in head_ops]), tuple(chosen)))
            if len(found) > room:
                raise _too_many(max_rules)
        else:
            i += 1
            cl_stack.append(cands(i))
            k_stack.append(0)
    return found


def _complete(plan: _Plan, binding: dict, universe: tuple[Const, ...]) -> Iterator[dict]:
    """Extend a binding over the variables no body literal binds (Herbrand universe), in lexicographic
    order of the universe."""
    free = plan.free_vars
    if not free:
        if _holds_all(plan.free_builtins, binding):
            yield binding
        return
    for combo in product(universe, repeat=len(free)):
        nb = dict(binding)
        nb.update(zip(free, combo))
        if _holds_all(plan.free_builtins, nb):
            yield nb


def _too_many(max_rules: int) -> BudgetExceeded:
    return BudgetExceeded(
        "ground rule instances", max_rules, "the program grounds to too many rules; raise --max-ground-rules"
    )


def ground(
    program: Program, max_rules: int = 2_000_000, strict_only: bool = False, tick: Callable[[], None] | None = None
) -> GroundProgram:
    """Instantiate ``program`` (see the module docstring).  Raises `BudgetExceeded` past ``max_rules``
    instances — counted as the joins find them, so that no join holds more than the budget allows — and
    ``tick`` (the time budget, interrupts: `delp.budget.Meter.tick_time`) is called as the joins go.

    ``strict_only``: ground Π alone (facts and strict rules, over the whole program's constants), for
    the check that Π is non-contradictory."""
    with no_cyclic_gc():
        return _ground(program, max_rules, strict_only, tick)


class _SameBody:
    """The display form of the ground rules of one program rule with no built-in whose body literals are
    all different: built on first use from the ground rule's own head and body ids (one object per
    program rule, so a ground rule holds no display of its own until it is shown)."""

    __slots__ = ("literals", "rule")

    def __init__(self, literals: list[Literal], rule: Rule) -> None:
        self.literals = literals
        self.rule = rule

    def of(self, gr: GroundRule) -> Rule:
        lits, rule = self.literals, self.rule
        return Rule(lits[gr.head], tuple([lits[i] for i in gr.body]), rule.kind, rule.label, rule.position)


class _Display:
    """A ground rule's display form, built on first use from the interned literals (for a rule with no
    built-in: its head and body positions are literal ids, so no binding is kept)."""

    __slots__ = ("literals", "rule", "positions", "head")

    def __init__(self, literals: list[Literal], rule: Rule, positions: tuple[int, ...], head: int) -> None:
        self.literals = literals
        self.rule = rule
        self.positions = positions  # the literal id at each body position (a duplicate repeated)
        self.head = head

    def __call__(self) -> Rule:
        lits, rule = self.literals, self.rule
        return Rule(lits[self.head], tuple([lits[i] for i in self.positions]), rule.kind, rule.label, rule.position)


def _ground(program: Program, max_rules: int, strict_only: bool, tick: Callable[[], None] | None) -> GroundProgram:
    gp = GroundProgram()
    universe = herbrand_universe(program)
    gp.universe = universe
    gp.signatures = signatures(program)
    gp.naf = any(r.assumptions() for r in program.rules)
    derivable = gp.derivable
    rules = [(i, r) for i, r in enumerate(program.rules) if not (strict_only and r.kind is RuleKind.DEFEASIBLE)]
    arith = any(type(b) is Builtin and b.arithmetic for _i, r in rules for b in r.body)
    # the grounder reads the literals of ids it was given by `intern_id` (heads, F's members, bodies): all
    # made; a complement not made yet (None) is never read through ``lits``
    lits_made = cast("list[Literal]", gp.literals)
    store = _Store(lits_made, derivable, arith)
    seen_rules: dict = {}
    delta: dict[Key, list[Id]] = {}  # the literals new in F this round, in F's order
    index: dict[Literal, Id] = gp.index
    intern = gp.intern_id
    count = 0  # instances found (the budget)
    gp_rules = gp.rules
    # the ids stored as the objects they were made as (`Id`)
    strict_by_head: dict[Id, RuleIds] = gp.strict_by_head
    strict_by_body: dict[Id, RuleIds] = gp.strict_by_body
    defeasible_by_head: dict[Id, RuleIds] = gp.defeasible_by_head
    facts: list[Id] = gp.facts
    strict = RuleKind.STRICT

    def fact(head: Literal, key: Key) -> Id:
        """An instance's head: interned, into F (and the delta) if new; counted against the budget."""
        nonlocal count
        hid: Id = index.get(head)
        if hid is None:
            hid = intern(head)
        if store.add(key, hid):
            got = delta.get(key)
            if got is None:
                delta[key] = [hid]
            else:
                got.append(hid)
        count += 1
        if count > max_rules:
            raise _too_many(max_rules)
        if tick is not None and not count % TICK_EVERY:
            tick()
        return hid

    # No nested function here calls another through this function's scope: `join` is handed `fact` and
    # `emit`.  Compiled (mypyc), nested functions that name each other share an environment object that
    # holds them and that they hold, a cycle that would leave the whole ground program to the cyclic
    # collector (test_reasoner checks that a dropped reasoner is freed by reference counting).
    def emit(plan: _Plan, binding: dict | None, chosen: tuple[Id, ...], head: Literal, hid: Id) -> None:
        """Record one instance (``chosen``: its body literals' ids, in body order; ``hid``: its head, in
        F already): its ground rule is built at once (``binding``: needed for the display form of a rule
        with built-ins or default negation only)."""
        rule = plan.rule
        body: tuple[Id, ...]
        ident_body: tuple[Id, ...]
        if len(chosen) < 2:
            body = chosen
            ident_body = chosen
        else:
            body = tuple(dict.fromkeys(chosen))
            ident_body = tuple(sorted(body))
        kind = rule.kind
        if kind is RuleKind.STRICT and not body:
            kind = RuleKind.FACT  # `p <- X = a.` once ground: a fact
        ident: tuple = (kind, hid, ident_body)
        assumed: tuple[int, ...] = ()
        if plan.naf:  # its `not L`, as literal ids (a defeasible rule: never a fact)
            assert binding is not None
            assumed = tuple(dict.fromkeys(intern(n.substitute(binding)) for n in plan.naf))
            ident = (kind, hid, ident_body, tuple(sorted(assumed)))
        if kind is RuleKind.FACT:
            if ident not in seen_rules:
                seen_rules[ident] = -1
                facts.append(hid)
            return
        display: Rule | Callable[[], Rule] | _SameBody
        if plan.builtins or plan.naf:
            lits = lits_made
            ground_lits = dict(zip(map(id, plan.lits), chosen))
            assert binding is not None
            display = Rule(
                head,
                tuple(lits[ground_lits[id(b)]] if id(b) in ground_lits else b.substitute(binding) for b in rule.body),
                rule.kind,
                rule.label,
                rule.position,
            )
        elif len(body) == len(chosen):
            same = plan.same_body
            if same is None:
                same = plan.same_body = _SameBody(lits_made, rule)
            display = same
        else:
            display = _Display(lits_made, rule, chosen, hid)
        if ident in seen_rules:  # a second instance with the same head and body: keep the canonical one
            keep_instance(
                gp, seen_rules, ident, GroundRule(-1, hid, body, kind, display, plan.index, rule.label, assumed)
            )
            return
        gid: Id = len(gp_rules)
        seen_rules[ident] = gid
        gp_rules.append(GroundRule(gid, hid, body, kind, display, plan.index, rule.label, assumed))
        if kind is strict:  # `GroundProgram.add_rule`
            index_rule(strict_by_head, hid, gid)
            for b in body:
                index_rule(strict_by_body, b, gid)
        else:
            index_rule(defeasible_by_head, hid, gid)

    def join(
        plan: _Plan,
        delta_pos: int,
        current: dict[Key, list[Id]],
        sets: dict[Key, set[Id]],
        fact: Callable[[Literal, Key], Id],
        emit: Callable[[_Plan, dict | None, tuple[Id, ...], Literal, Id], None],
    ) -> None:
        """Every instance of ``plan`` the join finds, completed, found before any is emitted (F does not
        grow under a join); counted against the budget as they are found."""
        head_key = plan.head_key
        room = max_rules - count
        rule = plan.rule
        h = rule.head
        if plan.fast:
            pred, neg = h.predicate, h.negated
            for args, chosen in _join_fast(store, plan, delta_pos, current, sets, room, max_rules, tick):
                head = Literal(pred, args, neg)
                emit(plan, None, chosen, head, fact(head, head_key))
            return
        found: list[tuple[dict, tuple[int, ...]]] = []
        free = plan.free_vars or plan.free_builtins
        for binding, chosen in _join(store, plan, delta_pos, sets, tick):
            if not free:
                found.append((binding, chosen))
            else:
                for full in _complete(plan, binding, universe):
                    found.append((full, chosen))
            if len(found) > room:
                raise _too_many(max_rules)
        for binding, chosen in found:
            head = h.substitute(binding)
            emit(plan, binding, chosen, head, fact(head, head_key))

    # Rules with no body literal (facts, presumptions, rules with only built-ins) fire once, in order; a
    # ground fact needs no plan.
    plans = []
    for i, r in rules:
        if r.kind is RuleKind.FACT and not r.body and r.head.is_ground:
            hid = fact(r.head, _key(r.head))
            ident = (RuleKind.FACT, hid, ())
            if ident not in seen_rules:
                seen_rules[ident] = -1
                facts.append(hid)
            continue
        plan = _Plan(i, r)
        plans.append(plan)
        if not plan.lits:
            join(plan, -1, {}, {}, fact, emit)
    by_key: dict[Key, list[tuple[_Plan, int]]] = {}
    for plan in plans:
        for i, k in enumerate(plan.keys):
            by_key.setdefault(k, []).append((plan, i))
    while delta:
        current = delta
        sets = {k: set(v) for k, v in current.items()}
        delta = {}
        touched: list[tuple[_Plan, int]] = []
        seen_pairs = set()
        for k in current:
            for plan, i in by_key.get(k, ()):
                if (plan.index, i) not in seen_pairs:
                    seen_pairs.add((plan.index, i))
                    touched.append((plan, i))
        touched.sort(key=lambda t: (t[0].index, t[1]))
        for plan, i in touched:
            join(plan, i, current, sets, fact, emit)
    return gp
