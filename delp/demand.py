"""Demand-driven grounding: only the ground rules a query can reach (its relevance cone).

`delp.grounding.ground` instantiates a program over everything it can derive.  A query needs much less:
the rules that can take part in the arguments for it and its complement, in their counter-arguments, in
the counter-arguments of those, and so on.  `DemandGrounder` grows one `GroundProgram` query by query so
that, after ``demand(q)``, the set R of *demanded* ground literals is closed under

1. **rules, backwards** — for l in R, every ground instance of a rule with head l whose body has a
   defeasible derivation (lies in F) is in the program, and its body literals are in R;
2. **complements** — for l in R ∩ F, and for the query, its complement is in R;
3. **strict rules, forwards** — for l in R ∩ F that Π does not derive, every ground instance of a strict
   rule with l in its body and the rest of its body in F is in the program, and its head and other body
   literals are in R.

(1) gives every argument for a literal of R and every minimal activation set (specificity); (2) and (3)
give every literal that disagrees with a literal of R, and every strict consequence of an argument.  (3)
leaves out the literals Π derives (its strict consequences, `delp.consistency`, computed when loading): such
a literal disagrees with no literal that has an argument (Π ∪ {l, h} is Π ∪ {h}), no minimal argument has
a rule for it, and a strict rule that needs it together with an argument's conclusion m is reached from m.
Without this, one fact such as small(b1) would pull in same_size(X, Y) for every pair of small boxes, and
rule (97) of the paper ~select_ot(X) for every box — the whole program at the first query.  (2) leaves out
the complements of literals outside F: such a literal is in no argument, so no argument is attacked at it,
and an attacker that disagrees with a literal of an argument is reached from that literal's consequences.
In the paper's arena, nearer_than(Y, X, store) for a box Y far from the store would otherwise bring in
rules (31)-(35) for ~nearer_than(Y, X, store), which no argument ever uses.  Every literal the program
holds is in F or is the complement of one, so each has been a call — or no rule and no fact has its
predicate and sign, and it can never be in F: its rules and its membership of F are final when it first
appears.

Two kinds of defeasible instances are not kept, although their heads enter F as usual: those whose head
Π derives (a minimal argument has no rule for a literal Π derives) and those whose head's complement Π
derives (an argument with such a rule would derive a complementary pair with Π).  A call of a literal Π
derives opens no defeasible rule at all.  In the arena these are rules (28)-(30) for boxes of known size.

So each computation of the engine about literals of R — arguments, strict closures, disagreement,
counter-arguments, specificity, concordance — sees exactly the rules the whole ground program would give
it, and computes the same result; and what it has computed stays true when later queries grow the
program, since growth never adds a rule whose head is already in R.  (The agreement with full grounding
is also tested on random programs.)

The evaluation is *tabled*: a demanded literal is a **call** — a pattern with some arguments left open, as
in ``pref(box1, _)`` — and each call seeds every rule whose head unifies with it; bodies are joined left to
right (each body literal becomes a call with the bindings known so far), semi-naively over the growing set
F.  Variables bound by no body literal (rule (31): ``O``) take the value the call gives them, and range
over the Herbrand universe only when the call leaves them open.  A slot bound by ``X is E`` (once E's
slots are bound, `take_ready`) is bound from then on, and never ranges over the universe.  Ground facts
are an indexed table, not rules.  No recursion: a chain of 100 000 rules is an iteration.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Iterator, Sequence

from .budget import no_cyclic_gc
from .builtins import Arith, holds
from .grounding import GroundProgram, GroundRule, Key, _key, _too_many, herbrand_universe, keep_instance, signatures
from .program import Program
from .terms import Builtin, BuiltinOp, Const, Literal, Rule, RuleKind, Var

Pattern = tuple  # of Const | None (None: open)
_IN_F = object()  # the pending "binding" of a head that enters F without a kept instance (`DemandGrounder._emit`)
Call = tuple[Key, Pattern]


_DIFF = (BuiltinOp.DIFF, BuiltinOp.NE)


def _eval(op: BuiltinOp, left, right) -> bool:
    """A built-in on raw constant values (a symbol is a str, an integer an int: never equal)."""
    if op in _DIFF:
        return left != right or type(left) is not type(right)
    if op is BuiltinOp.EQ:
        return left == right and type(left) is type(right)
    return holds(Builtin(op, Const(left), Const(right)))


class _Compiled:
    """A non-fact rule compiled for joining: variables are numbered (slots), terms are (is_constant,
    constant or slot), so that bindings are lists and no variable is hashed in the inner loops."""

    __slots__ = (
        "index", "rule", "kind", "nvars", "vars", "head_key", "head", "keys", "lits", "builtins", "lit_slots", "_shapes",
        "arith", "naf",
    )

    def __init__(self, index: int, rule: Rule) -> None:
        self.index = index
        self.rule = rule
        self.kind = rule.kind
        self.vars = tuple(rule.variables())
        slot = {v: i for i, v in enumerate(self.vars)}
        self.nvars = len(self.vars)

        def term(t):
            return (True, t.value) if type(t) is Const else (False, slot[t])

        self.head_key = _key(rule.head)
        self.head = tuple(term(t) for t in rule.head.args)
        lits = rule.literals()
        self.keys = tuple(_key(l) for l in lits)
        self.lits = tuple(tuple(term(t) for t in l.args) for l in lits)
        self.lit_slots = tuple(frozenset(slot[v] for v in l.variables()) for l in lits)
        # the `not L` of the rule (key, terms): substituted once the positive body is joined (every
        # variable is bound by then: `delp.builtins.check_rule`)
        self.naf = tuple((_key(l), tuple(term(t) for t in l.args)) for l in rule.assumptions())
        # an arithmetic built-in is an `Arith` (slots for keys); the others (op, term, term, slots)
        self.arith = any(b.arithmetic for b in rule.builtins())
        self.builtins: tuple[Any, ...] = tuple(
            Arith(b, rule, slot.__getitem__) if b.arithmetic else
            (b.op, term(b.left), term(b.right), frozenset(slot[v] for v in b.variables()))
            for b in rule.builtins()
        )
        self._shapes: dict[tuple[bool, ...], tuple] = {}

    def shape(self, seeded: tuple[bool, ...]) -> tuple:
        """For a seed binding the slots marked in ``seeded``: per body position, the argument positions
        bound when the join reaches it, their terms, and the slots it binds; the built-ins testable after
        each position; the slots left free (ranging over the Herbrand universe); and per body position the
        argument positions the seed alone binds, with their terms."""
        got = self._shapes.get(seeded)
        if got is not None:
            return got
        bound = {i for i, x in enumerate(seeded) if x}
        pending = list(self.builtins)
        checks = []

        def ready():
            nonlocal pending
            if self.arith:
                now, pending = take_ready(pending, bound)
                return now
            now = [b for b in pending if b[3] <= bound]
            pending = [b for b in pending if not b[3] <= bound]
            return tuple(now)

        checks.append(ready())
        access = []
        for terms, slots in zip(self.lits, self.lit_slots):
            positions, vals, binds = [], [], []
            first: set[int] = set()
            for pos, (is_c, x) in enumerate(terms):
                if is_c or x in bound:
                    positions.append(pos)
                    vals.append((is_c, x))
                else:
                    binds.append((pos, x, x in first))  # (position, slot, already bound by this literal)
                    first.add(x)
            access.append((tuple(positions), tuple(vals), tuple(binds), len(terms)))
            bound |= slots
            checks.append(ready())
        free = tuple(i for i in range(self.nvars) if i not in bound)
        checks[-1] = checks[-1] + tuple(pending)  # built-ins on free slots: after completion
        # per body literal: the positions the seed alone binds, and their terms (`_Consumer.fixed`)
        fixed = []
        for terms in self.lits:
            ps = tuple(p for p, (is_c, x) in enumerate(terms) if is_c or seeded[x])
            fixed.append((ps, tuple(terms[p] for p in ps)))
        got = self._shapes[seeded] = (tuple(access), tuple(checks), free, tuple(fixed))
        return got


class _Consumer:
    """One rule, seeded by a call (its head unified with the call) or, for a forward trigger, by one body
    literal; ``forward`` consumers demand their heads.  For each body position it knows which argument
    positions are bound when the join reaches it, which slots it binds, and which built-ins it can test."""

    __slots__ = ("rule", "seed", "forward", "born", "access", "checks", "free", "fixed")

    def __init__(self, rule: _Compiled, seed: list, forward: bool, born: int) -> None:
        self.rule = rule
        self.seed = seed
        self.forward = forward
        self.born = born  # the round in which it was created
        self.access, self.checks, self.free, seeded = rule.shape(tuple(v is not None for v in seed))
        # per body position: the argument positions the seed alone binds and their values (None if none),
        # which every literal joined there must have
        self.fixed = tuple(
            (ps, tuple([x if is_c else seed[x] for is_c, x in terms])) if ps else None for ps, terms in seeded
        )


def _bind(terms: tuple, values: tuple, nvars: int) -> list | None:
    """Slots bound by matching compiled ``terms`` against ``values`` (a call's pattern, where None is open,
    or a ground literal's arguments); None if they do not match."""
    b: list = [None] * nvars
    for (is_c, x), v in zip(terms, values):
        if is_c:
            if v is not None and v != x:
                return None
        elif v is not None:
            cur = b[x]
            if cur is None:
                b[x] = v
            elif cur != v:
                return None
    return b


def _extend(b: list, args: tuple, binds: tuple) -> list | None:
    """``b`` extended by matching a literal's arguments ``args``: ``binds`` lists (position, slot, whether
    this literal already bound the slot); None if a repeated variable gets two values."""
    nb = b[:]
    for p, slot, again in binds:
        if again:
            if nb[slot] != args[p]:
                return None
        else:
            nb[slot] = args[p]
    return nb


def _indexed(index: dict, key: Key, positions: tuple, args_list: list) -> dict:
    """``args_list`` (one round's new literals of ``key``) by their values at ``positions``, built once
    per round and kept in ``index``."""
    got = index.get((key, positions))
    if got is None:
        got = index[(key, positions)] = {}
        for a in args_list:
            got.setdefault(tuple([a[p] for p in positions]), []).append(a)
    return got


def take_ready(pending: list, bound: set) -> tuple[tuple, list]:
    """The built-ins of ``pending`` testable with the slots of ``bound`` (in an order where each ``is``
    that binds comes before the built-ins that need its slot, which it adds to ``bound``), and the rest."""
    now: list = []
    grew = True
    while grew:
        grew = False
        still = []
        for b in pending:
            if type(b) is Arith:
                if b.needs <= bound:
                    now.append(b)
                    if b.is_ and not b.target[0] and b.target[1] not in bound:
                        bound.add(b.target[1])
                        grew = True
                    continue
            elif b[3] <= bound:
                now.append(b)
                continue
            still.append(b)
        pending = still
    return tuple(now), pending


def apply_checks(checks: tuple, b: list) -> list | None:
    """The binding after the checks of a rule with arithmetic built-ins (a copy, extended by each ``is``
    that binds), or None if one is false.  Raises `delp.errors.EvaluationError` (division by zero, type
    error)."""
    for c in checks:
        if type(c) is Arith:
            if c.is_:
                is_c, x = c.target
                if not is_c and b[x] is None:
                    v = c.value(b.__getitem__)
                    b = b[:]
                    b[x] = v
                    continue
            if not c.test(b.__getitem__):
                return None
            continue
        op, (lc, lx), (rc, rx), _slots = c
        if not _eval(op, lx if lc else b[lx], rx if rc else b[rx]):
            return None
    return b


def _builtins_hold(checks: tuple, b: list) -> bool:
    for op, (lc, lx), (rc, rx), _slots in checks:
        if not _eval(op, lx if lc else b[lx], rx if rc else b[rx]):
            return False
    return True


class DemandGrounder:
    """Grows ``gp`` with the relevance cone of each demanded literal (see the module docstring)."""

    def __init__(self, program: Program, gp: GroundProgram, max_rules: int = 2_000_000,
                 pi: dict | None = None, tick: Callable[[], None] | None = None) -> None:
        """``pi``: the strict consequences of Π (`delp.consistency.consequences`), key -> argument tuples;
        forward triggers (closure condition 3) start only from literals outside it (module docstring).
        ``tick`` is called as the joins go (the time budget and interrupts, `delp.budget.Meter.tick_time`).

        A demand stopped by an exception (a budget, an interrupt) leaves the grounder incomplete: it must
        then be dropped (`delp.reasoner.Reasoner` builds a new one)."""
        self.gp = gp
        self.tick = tick
        self._pi = pi or {}
        self.max_rules = max_rules
        self.universe = herbrand_universe(program)
        gp.universe = self.universe
        # inside, constants are their raw values (str or int): hashed and compared by C code
        self._universe_values = tuple(c.value for c in self.universe)
        self._consts: dict = {}
        gp.signatures = signatures(program)
        gp.naf = any(r.assumptions() for r in program.rules)
        # ground facts: an indexed table (key -> [(args, rule index)], (key, position, const) -> [...])
        self._facts: dict[Key, list[tuple[tuple, int]]] = {}
        self._facts_by_arg: dict[tuple[Key, int, str | int], list[tuple[tuple, int]]] = {}
        self._plans_by_head: dict[Key, list[_Compiled]] = {}
        self._strict_by_body: dict[Key, list[tuple[_Compiled, int]]] = {}
        self._rules: list[Rule] = list(program.rules)
        self._vars: dict[int, tuple[Var, ...]] = {}
        self._body_terms: dict[int, tuple] = {}  # rule index -> (key, compiled terms) per body literal
        self._naf: dict[int, tuple] = {}  # rule index -> (key, compiled terms) per `not L`
        for i, r in enumerate(program.rules):
            if tick is not None and not i & 4095:
                tick()  # indexing a large program is loading: under its budgets
            if r.kind is RuleKind.FACT and r.head.is_ground:
                k = _key(r.head)
                entry = (r.head.values(), i)
                self._facts.setdefault(k, []).append(entry)
                for pos, a in enumerate(entry[0]):
                    self._facts_by_arg.setdefault((k, pos, a), []).append(entry)
                continue
            plan = _Compiled(i, r)
            self._vars[i] = plan.vars
            self._body_terms[i] = tuple(zip(plan.keys, plan.lits))
            if plan.naf:
                self._naf[i] = plan.naf
            self._plans_by_head.setdefault(plan.head_key, []).append(plan)
            if r.kind is RuleKind.STRICT:
                for pos, k in enumerate(plan.keys):
                    self._strict_by_body.setdefault(k, []).append((plan, pos))
        # F so far: key -> [args], membership, and (key, position, const) -> [args]
        self._by_key: dict[Key, list[tuple]] = {}
        self._members: set[tuple[Key, tuple]] = set()
        self._index: dict[tuple[Key, tuple[int, ...]], dict[tuple, list[tuple]]] = {}
        self._index_masks: dict[Key, list[tuple[int, ...]]] = {}
        self._calls: set[Call] = set()
        self._call_masks: dict[Key, set[tuple[bool, ...]]] = {}
        # consumers by body literal, for the delta joins of `_run`: (registration number, consumer, body
        # position), those whose seed fixes no argument there by key, the others by (key, fixed positions)
        # and the values the seed gives them
        self._open_consumers: dict[Key, list[tuple[int, _Consumer, int]]] = {}
        self._fixed_consumers: dict[tuple[Key, tuple[int, ...]], dict[tuple, list[tuple[int, _Consumer, int]]]] = {}
        self._fixed_masks: dict[Key, list[tuple[int, ...]]] = {}
        self._registered = 0
        self._consumer_ids: set = set()
        self._new_consumers: list[_Consumer] = []
        self._delta: dict[Key, list[tuple]] = {}
        self._emitted: set = set()  # (rule index, values of its variables): instances already produced
        self._facts_emitted: set[int] = set()
        # instances to materialize: (rule index, the values of its variables, or None for a fact, or _IN_F;
        # the head's key and values)
        self._pending: list[tuple[int, Any, Key, tuple]] = []
        self._lit_ids: dict[tuple[Key, tuple], int] = {}
        # (kind, head, body ids sorted[, assumptions sorted]) -> rule id (-1: a fact); sorted tuples, not
        # frozensets: a tuple of two ids is a fifth of the memory, and quicker to make, hash and free
        self._seen_rules: dict = {}
        self.instances = 0
        self._round = 0

    # --- public -----------------------------------------------------------------------------------
    @property
    def calls(self) -> set[Call]:
        """Every call made so far (live): ``(key, pattern)``, the pattern None where open."""
        return self._calls

    @property
    def members(self) -> set[tuple[Key, tuple]]:
        """F so far (live): ``(key, argument values)`` of every literal derived."""
        return self._members

    @property
    def pi(self) -> dict[Key, set[tuple]]:
        """The part of Π's strict consequences that the evaluation tests (key -> argument tuples): the
        literals of predicates that some strict rule has in its body."""
        return {k: v for k, v in self._pi.items() if k in self._strict_by_body}

    def demand(self, literals: Iterable[Literal]) -> bool:
        """Make the program complete for ``literals`` (ground); True if it grew."""
        with no_cyclic_gc():
            return self._demand(literals)

    def demand_pattern(self, key: Key, pattern: Pattern) -> bool:
        """Make the program complete for every literal of ``key`` matching ``pattern`` (raw values, None
        where open), and for their complements: a call like any other, so that afterwards `literals_of`
        holds every literal of F that matches it.  True if the program grew."""
        with no_cyclic_gc():
            self._call(key, pattern)
            self._call((key[0], key[1], not key[2]), pattern)
            if not self._new_consumers and not self._delta and not self._pending:
                return False
            self._run()
            return self._materialize()

    def literals_of(self, key: Key) -> list[tuple]:
        """The argument values of the literals of F with ``key`` derived so far (live)."""
        return self._by_key.get(key, [])

    def _demand(self, literals: Iterable[Literal]) -> bool:
        for lit in literals:
            key, args = _key(lit), lit.values()
            self._call(key, args)
            self._call((key[0], key[1], not key[2]), args)  # a query's answer weighs both
        if not self._new_consumers and not self._delta and not self._pending:
            return False
        self._run()
        return self._materialize()

    # --- calls ------------------------------------------------------------------------------------
    def _call(self, key: Key, pattern: Pattern) -> None:
        c = (key, pattern)
        if c in self._calls:
            return
        self._calls.add(c)
        if self._subsumed(key, pattern):
            return
        self._call_masks.setdefault(key, set()).add(tuple(p is None for p in pattern))
        self._open(key, pattern)

    def _subsumed(self, key: Key, pattern: Pattern) -> bool:
        """Is a more general call already open (its consumers produce everything this one would)?"""
        masks = self._call_masks.get(key)
        if not masks:
            return False
        for m in masks:
            if all(o or p is not None for p, o in zip(pattern, m)):
                general = tuple(None if o else p for p, o in zip(pattern, m))
                if general != pattern and (key, general) in self._calls:
                    return True
        return False

    def _open(self, key: Key, pattern: Pattern) -> None:
        # ground facts matching the call
        facts = None
        for pos, p in enumerate(pattern):
            if p is not None:
                facts = self._facts_by_arg.get((key, pos, p), ())
                break
        if facts is None:
            facts = self._facts.get(key, ())
        for args, ri in facts:
            if ri in self._facts_emitted:
                continue
            if all(p is None or p == a for p, a in zip(pattern, args)):
                self._facts_emitted.add(ri)
                self._emit_fact(key, args, ri)
        # a defeasible rule for a literal Π derives is in no argument (module docstring): not opened
        proved = self._pi.get(key) if None not in pattern else None
        proved = proved is not None and pattern in proved
        for plan in self._plans_by_head.get(key, ()):
            if proved and plan.kind is RuleKind.DEFEASIBLE:
                continue
            seed = _bind(plan.head, pattern, plan.nvars)
            if seed is not None:
                self._consumer(plan, seed, False)

    def _consumer(self, plan: _Compiled, seed: list, forward: bool) -> None:
        ident = (plan.index, forward, tuple(seed))
        if ident in self._consumer_ids:
            return
        self._consumer_ids.add(ident)
        c = _Consumer(plan, seed, forward, self._round)
        self._new_consumers.append(c)
        for i, k in enumerate(plan.keys):
            entry = (self._registered, c, i)
            self._registered += 1
            fixed = c.fixed[i]
            if fixed is None:
                self._open_consumers.setdefault(k, []).append(entry)
                continue
            ps, vals = fixed
            table = self._fixed_consumers.get((k, ps))
            if table is None:
                table = self._fixed_consumers[(k, ps)] = {}
                self._fixed_masks.setdefault(k, []).append(ps)
            table.setdefault(vals, []).append(entry)

    # --- F ----------------------------------------------------------------------------------------
    def _add(self, key: Key, args: tuple) -> None:
        m = (key, args)
        if m in self._members:
            return
        self._members.add(m)
        self._by_key.setdefault(key, []).append(args)
        for positions in self._index_masks.get(key, ()):
            self._index[(key, positions)].setdefault(tuple([args[p] for p in positions]), []).append(args)
        self._delta.setdefault(key, []).append(args)
        comp = (key[0], key[1], not key[2])
        if (comp, args) not in self._calls and (comp in self._plans_by_head or comp in self._facts):
            self._call(comp, args)  # condition 2, for a literal of F (one no rule or fact can derive: never in F)
        pi = self._pi.get(key)
        if pi is not None and args in pi:
            return  # a strict consequence of Π: nothing to follow forwards (module docstring)
        for plan, pos in self._strict_by_body.get(key, ()):
            seed = _bind(plan.lits[pos], args, plan.nvars)
            if seed is not None:
                self._consumer(plan, seed, True)

    def _emit_fact(self, key: Key, args: tuple, ri: int) -> None:
        self._count()
        self._pending.append((ri, None, key, args))
        self._add(key, args)

    def _emit(self, c: _Consumer, binding: list) -> None:
        plan = c.rule
        values = tuple(binding)
        ident = (plan.index, values)
        if ident in self._emitted:
            return
        self._emitted.add(ident)
        args = tuple([x if is_c else binding[x] for is_c, x in plan.head])
        key = plan.head_key
        if plan.kind is RuleKind.DEFEASIBLE and self._pi:
            # an instance whose head Π derives, or whose head's complement Π derives, is in no argument
            # (module docstring): not kept; its head is in F all the same (a defeasible derivation)
            pi = self._pi
            got = pi.get(key)
            if got is not None and args in got:
                return  # F has the head through Π
            got = pi.get((key[0], key[1], not key[2]))
            if got is not None and args in got:
                self._pending.append((plan.index, _IN_F, key, args))
                self._add(key, args)
                return
        self._count()
        self._pending.append((plan.index, values, key, args))
        self._add(key, args)
        if c.forward:
            self._call(key, args)
        for nk, terms in plan.naf:  # the arguments for L attack the assumption `not L`: L is demanded
            self._call(nk, tuple([x if is_c else binding[x] for is_c, x in terms]))

    def _count(self) -> None:
        self.instances += 1
        if self.instances > self.max_rules:
            raise _too_many(self.max_rules)

    # --- evaluation -------------------------------------------------------------------------------
    def _run(self) -> None:
        while self._new_consumers or self._delta:
            delta = self._delta
            self._delta = {}
            fresh = self._new_consumers
            self._new_consumers = []
            self._round += 1
            if self.tick is not None and not self._round & 1023:
                self.tick()  # a rule that counts makes one round per literal: the clock between rounds
            old = self._round - 1  # consumers born before this are joined with the delta only
            delta_sets = {k: set(v) for k, v in delta.items()}
            delta_index: dict = {}  # (key, positions) -> values -> the delta's literals
            # consumers seen before: joins that use at least one literal new since the last round — only
            # those whose seed-fixed values some new literal has (the others would find nothing), in the
            # order they were registered
            for k, new_args in delta.items():
                hits = [e for e in self._open_consumers.get(k, ()) if e[1].born < old]
                for ps in self._fixed_masks.get(k, ()):
                    table = self._fixed_consumers[(k, ps)]
                    ix = _indexed(delta_index, k, ps, new_args)
                    if len(ix) < len(table):
                        for vals in ix:
                            got = table.get(vals)
                            if got:
                                hits.extend(e for e in got if e[1].born < old)
                    else:
                        for vals, got in table.items():
                            if vals in ix:
                                hits.extend(e for e in got if e[1].born < old)
                hits.sort()
                for _, c, pos in hits:
                    for b in self._join(c, pos, new_args, delta_sets, delta_index):
                        self._complete(c, b)
            # new consumers: joined against all of F
            for c in fresh:
                for b in self._join(c, -1, (), delta_sets, delta_index):
                    self._complete(c, b)

    def _lookup(self, key: Key, positions: tuple, values: tuple) -> list[tuple]:
        if not positions:
            return self._by_key.get(key, [])
        ix = self._index.get((key, positions))
        if ix is None:
            ix = {}
            for args in self._by_key.get(key, ()):
                ix.setdefault(tuple([args[p] for p in positions]), []).append(args)
            self._index[(key, positions)] = ix
            self._index_masks.setdefault(key, []).append(positions)
        return ix.get(values, [])

    def _join(self, c: _Consumer, dpos: int, new_args, delta_sets: dict, delta_index: dict) -> list[list]:
        """Bindings of ``c``'s body: with ``dpos`` >= 0, literal ``dpos`` from ``new_args``, earlier ones
        from before this round, later ones from all of F; with ``dpos`` = -1, everything from F.  Each body
        literal is demanded (a call) with the bindings known when it is reached.  All bindings are found
        before any is completed, so F does not grow under the join (except by the facts a call opens,
        which the join may then use: they are in F)."""
        plan = c.rule
        keys = plan.keys
        n = len(keys)
        checks = c.checks
        b0: Any = c.seed
        if n == 0:  # its built-ins are tested by `_complete`
            return [b0]
        arith = plan.arith
        if checks[0]:
            if arith:
                b0 = apply_checks(checks[0], b0)
                if b0 is None:
                    return []
            elif not _builtins_hold(checks[0], b0):
                return []
        access = c.access
        calls = self._calls
        lookup = self._lookup

        def cands(i: int, b: list) -> Sequence:  # a list, or the empty tuple
            key = keys[i]
            positions, vals, binds, arity = access[i]
            values = tuple([x if is_c else b[x] for is_c, x in vals])
            if binds:
                pat = [None] * arity
                for p, v in zip(positions, values):
                    pat[p] = v
                call = (key, tuple(pat))
            else:
                call = (key, values)
            if call not in calls:
                self._call(key, call[1])
            if i == dpos:
                if not positions:
                    return new_args
                return _indexed(delta_index, key, positions, new_args).get(values, ())
            found = lookup(key, positions, values)
            if i < dpos:
                ds = delta_sets.get(key)
                if ds:
                    return [a for a in found if a not in ds]
            return found

        out: list[list] = []
        last = n - 1
        # the bindings held at once count against the instance budget as they are found (each becomes an
        # instance, or several with free slots, unless its head is one Π settles)
        room = self.max_rules - self.instances
        tick = self.tick
        steps = 0
        stack: list[list] = [[0, b0, cands(0, b0), 0]]
        while stack:
            frame = stack[-1]
            i, b, cl, k = frame
            if k >= len(cl):
                stack.pop()
                continue
            frame[3] = k + 1
            steps += 1
            if tick is not None and not steps & 4095:
                tick()
            args = cl[k]
            binds = access[i][2]
            if binds:
                nb = _extend(b, args, binds)
                if nb is None:
                    continue
            else:
                nb = b
            if i == last:
                out.append(nb)
                if len(out) > room:
                    raise _too_many(self.max_rules)
                continue
            chk = checks[i + 1]
            if chk:
                if arith:
                    nb = apply_checks(chk, nb)
                    if nb is None:
                        continue
                elif not _builtins_hold(chk, nb):
                    continue
            stack.append([i + 1, nb, cands(i + 1, nb), 0])
        return out

    def _complete(self, c: _Consumer, binding: list) -> None:
        """Bind the slots no body literal binds (over the Herbrand universe) and test the last built-ins
        (with arithmetic: apply them, an ``is`` binding its slot)."""
        last = c.checks[-1]
        free = c.free
        if last and c.rule.arith:
            for b in self._completions(binding, free):
                got = apply_checks(last, b)
                if got is not None:
                    self._emit(c, got)
            return
        if not free:
            if not last or _builtins_hold(last, binding):
                self._emit(c, binding)
            return
        for b in self._completions(binding, free):
            if not last or _builtins_hold(last, b):
                self._emit(c, b)

    def _completions(self, binding: list, free: tuple) -> Iterator[list]:
        """``binding`` with its ``free`` slots bound over the Herbrand universe, every way, in order
        (iterative; the time budget ticks as it goes)."""
        todo: list[tuple[int, list]] = [(0, binding)]
        tick = self.tick
        steps = 0
        while todo:
            k, b = todo.pop()
            steps += 1
            if tick is not None and not steps & 4095:
                tick()
            if k == len(free):
                yield b
                continue
            slot = free[k]
            for const in reversed(self._universe_values):
                nb = b[:]
                nb[slot] = const
                todo.append((k + 1, nb))

    # --- the ground program -----------------------------------------------------------------------
    @staticmethod
    def _shower(rule: Rule, vs: tuple, binding: tuple):
        """A function building the ground rule as written (for display), on first use.  It holds the
        rule and its binding only — nothing that refers back to the ground program, so that a dropped
        `Reasoner` is freed by reference counting, without waiting for the cyclic collector."""

        def show() -> Rule:
            env = {v: Const(x) for v, x in zip(vs, binding)}
            return Rule(rule.head.substitute(env), tuple(b.substitute(env) for b in rule.body), rule.kind, rule.label, rule.position)

        return show

    def _const(self, v) -> Const:
        c = self._consts.get((type(v), v))
        if c is None:
            c = self._consts[(type(v), v)] = Const(v)
        return c

    def _intern(self, key: Key, args: tuple) -> int:
        m = (key, args)
        i = self._lit_ids.get(m)
        if i is None:
            i = self.gp.intern(Literal(key[0], tuple([self._const(v) for v in args]), key[2]))
            self._lit_ids[m] = i
            self._lit_ids[((key[0], key[1], not key[2]), args)] = i + 1
        return i

    def _materialize(self) -> bool:
        gp = self.gp
        pending = self._pending
        self._pending = []
        grew = bool(pending)
        rules_src = self._rules
        first_id = len(gp.rules)  # rules of this batch may still give way to a canonical twin
        tick = self.tick
        for n, (ri, binding, key, args) in enumerate(pending):
            if tick is not None and not n & 4095:
                tick()
            hid = self._intern(key, args)
            gp.derivable.add(hid)
            if binding is _IN_F:  # a literal of F whose instance is not kept (`_emit`)
                continue
            if binding is None:  # a ground fact
                ident: tuple = (RuleKind.FACT, hid, ())
                if ident not in self._seen_rules:
                    self._seen_rules[ident] = -1
                    gp.facts.append(hid)
                continue
            rule = rules_src[ri]
            body_ids: list[int] = []
            vs = self._vars[ri]
            for lk, terms in self._body_terms[ri]:
                lid = self._intern(lk, tuple([x if is_c else binding[x] for is_c, x in terms]))
                if lid not in body_ids:
                    body_ids.append(lid)
            kind = rule.kind
            if kind is RuleKind.STRICT and not body_ids:
                kind = RuleKind.FACT
            ident = (kind, hid, tuple(sorted(body_ids)) if len(body_ids) > 1 else tuple(body_ids))
            assumed: tuple[int, ...] = ()
            naf = self._naf.get(ri)
            if naf:
                assumed = tuple(dict.fromkeys(
                    self._intern(nk, tuple([x if is_c else binding[x] for is_c, x in terms])) for nk, terms in naf
                ))
                ident = (kind, hid, ident[2], tuple(sorted(assumed)))
            if kind is RuleKind.FACT:
                if ident not in self._seen_rules:
                    self._seen_rules[ident] = -1
                    gp.facts.append(hid)
                continue
            gr = GroundRule(
                len(gp.rules), hid, tuple(body_ids), kind, self._shower(rule, vs, binding), ri, rule.label, assumed
            )
            if not keep_instance(gp, self._seen_rules, ident, gr, first_id):
                continue
            gp.add_rule(gr)
        return grew
