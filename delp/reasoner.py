"""The public entry point: a `Reasoner` grounds a program (whole, or query by query on demand) and answers
queries about it.

    >>> from delp import Program, Reasoner
    >>> r = Reasoner(Program.from_text("bird(tweety). flies(X) -< bird(X)."))
    >>> str(r.query("flies(tweety)").status)
    'YES'
"""

from __future__ import annotations

import re
import time
from itertools import product
from typing import Iterable, NamedTuple

from .answers import Answer, Argument, NonDefeat, Status, Step, TreeNode
from .arguments import Arg, ArgumentBase
from .budget import Batch, Budget, Meter, no_cyclic_gc
from .closure import Closure
from .conflict import Conflicts
from .consistency import consequences
from .context import Context, ContextReport
from .context import apply as apply_context
from .criteria import CRITERIA, Criterion, GeneralizedSpecificity, RulePriority, transitive_priorities
from .dialectic import Dialectic, Mark, Node
from .errors import BudgetExceeded, ContradictoryStrictPart, Interrupted, QueryError
from .demand import DemandGrounder
from .grounding import GroundProgram, GroundRule, ground
from .program import Program
from .symmetry import Symmetry, Twins
from .syntax import BUILTIN_PREDICATES, parse_query
from .terms import Builtin, BuiltinOp, Const, Literal, RuleKind, Var


_DIGITS = re.compile(r"(\d+)")


def natural_key(c: Const) -> tuple:
    """Integers first (numerically), then symbols in natural order (box2 before box10)."""
    v = c.value
    if isinstance(v, int):
        return (0, v)
    parts = _DIGITS.split(v)
    return (1, tuple((0, int(p)) if p.isdigit() else (1, p) for p in parts if p != ""))


GROUNDINGS = ("auto", "demand", "full")
CONTEXT_CACHE = 16  # contextual reasoners kept per reasoner (the most recently used)
TWIN_MIN_ROOTS = 8  # roots on one side from which a plain query looks for twins (fewer: checks cost more)
AUTO_FULL_LIMIT = 1_000  # ground rule instances up to which "auto" grounds the whole program at once (docs/benchmarks.md)


class Reasoner:
    """Answers DeLP queries about one program.  Grounds each part once; memoizes arguments, defeaters,
    comparisons."""

    use_twins = True  # plain queries skip the roots a symmetry maps from defeated ones (`delp.symmetry.Twins`)

    def __init__(
        self,
        program: Program,
        criterion: str = "specificity",
        budget: Budget | None = None,
        grounding: str = "auto",
    ) -> None:
        """``grounding``: ``"full"`` grounds the whole program when loading (`delp.grounding`);
        ``"demand"`` grounds, query by query, only what each query can reach (`delp.demand`); ``"auto"``
        (the default) grounds in full if the whole program has at most `AUTO_FULL_LIMIT` ground rule
        instances, and on demand otherwise.  All give the same answers and explanations; after loading,
        `grounding` says which was used.  With ``"full"``, `gp` is the whole ground program."""
        with no_cyclic_gc():
            self._load(program, criterion, budget, grounding)

    def _load(self, program: Program, criterion: str, budget: Budget | None, grounding: str) -> None:
        if criterion not in CRITERIA:
            raise QueryError(f"unknown comparison criterion {criterion!r}; choose one of: {', '.join(CRITERIA)}")
        if grounding not in GROUNDINGS:
            raise QueryError(f"unknown grounding {grounding!r}; choose one of: {', '.join(GROUNDINGS)}")
        self.program = program
        self.budget = budget or Budget()
        self.meter = Meter(self.budget)
        self.criterion_name = criterion
        self.grounding_asked = grounding
        self.context_report: ContextReport | None = None  # set on a reasoner made by `under`
        self._contexts: dict[Context, Reasoner] = {}
        self._grounder: DemandGrounder | None = None
        self._pi: dict | None = None
        self._full: GroundProgram | None = None
        full: GroundProgram | None = None
        tick = self.meter.tick_time
        self.meter.start_query()  # loading has the time budget of one query, and can be interrupted
        try:
            if grounding == "full":
                full = ground(program, self.budget.max_ground_rules, tick=tick)
            elif grounding == "auto":
                try:
                    full = ground(program, min(AUTO_FULL_LIMIT, self.budget.max_ground_rules), tick=tick)
                except BudgetExceeded as e:
                    if e.what != "ground rule instances":
                        raise
                    full = None  # too large to ground whole: on demand
            self.grounding = "full" if full is not None else "demand"
            if full is not None:
                self.gp: GroundProgram = full
                self.closure = Closure(self.gp)
                self._check_pi(self.closure)
            else:
                # Π must be non-contradictory as a whole, whatever the queries reach; checked without a
                # ground program (delp.consistency), which is built only to explain a contradiction
                pi, clash = consequences(program, self.budget.max_ground_rules, tick=tick)
                if clash:
                    budget = self.budget
                    raise ContradictoryStrictPart(lambda: _pi_contradiction(program, budget))
                self._pi = pi
            self.ground_seconds = 0.0  # time spent in demand-driven grounding (statistics)
            self.resets = 0  # times a cut-short demand made the engine start afresh (statistics)
            self.symmetric_answers = 0  # `status` calls answered through a symmetry (statistics)
            self.strict_statuses = 0  # `status` calls answered from Π's consequences (statistics)
            self.twin_roots = 0  # roots of plain queries marked defeated through a symmetry (statistics)
            self.orbit_skips = 0  # defeaters of plain queries settled as images of earlier ones (statistics)
            self._start_engine()  # (indexing the facts is loading too: under its budgets)
        finally:
            self.meter.stop_query()

    def _start_engine(self) -> None:
        """The query side of the engine, empty: arguments, conflicts, the criterion, the dialectic and
        their memos (with demand grounding, a new grounder and an empty ground program).  Called when
        loading, and again when a demand was cut short (a budget, an interrupt) and left the ground program
        incomplete, so that no later query can see a part of a cone."""
        program, criterion = self.program, self.criterion_name
        if self.grounding == "demand":
            self.gp = GroundProgram()
            self._grounder = DemandGrounder(
                program, self.gp, self.budget.max_ground_rules, self._pi, tick=self.meter.tick_time
            )
            self.closure = Closure(self.gp)
        self.args = ArgumentBase(self.gp, self.closure, self.meter)
        self.conflicts = Conflicts(self.gp, self.closure, self.args)
        self.criterion: Criterion
        if criterion == "specificity":
            self.criterion = GeneralizedSpecificity(self.gp, self.meter, self.closure.base)
        else:
            pairs = [(p.higher, p.lower) for p in program.priorities]
            self.criterion = RulePriority(self.gp, transitive_priorities(pairs), self.meter)
        self.dialectic = Dialectic(self.args, self.conflicts, self.criterion, self.closure, self.meter)
        self._public: dict[int, Argument] = {}
        self._statuses: dict[Literal, Status] = {}  # every status known: searched, or read off by symmetry
        # queries searched, by `_shape`: the only ones a symmetry can map onto a query of that shape
        self._searched: dict[tuple, list[Literal]] = {}
        self._searched_count = 0
        self._symmetry: Symmetry | None = None
        self._twin_memo: dict = {}  # per argument: its shape and constants (`Twins`), shared by queries
        self._plain: dict[tuple[Literal, bool], Answer] = {}  # answers of plain queries (no trees), memoized
        self._universe: tuple[Const, ...] | None = None  # `universe`, sorted when first asked
        self._constants = frozenset(self.gp.universe)  # the language test, O(arity) per query
        self._f_index: dict[tuple, list[tuple]] | None = None  # F by predicate (full grounding)
        # integers `is` can make: the language test asks the ground program about them (`_derived`)
        self._arith = any(type(b) is Builtin and b.op is BuiltinOp.IS for r in program.rules for b in r.body)

    @property
    def universe(self) -> tuple[Const, ...]:
        """Every constant of the program, in natural order (`natural_key`): what a query's variables range
        over.  Sorted on first use (a program of 26,000 constants spent 4% of its loading on it)."""
        got = self._universe
        if got is None:
            got = self._universe = tuple(sorted(self.gp.universe, key=natural_key))
        return got

    # --- contexts -----------------------------------------------------------------------------------
    def under(self, context: Context | Iterable[str | tuple[str, str]]) -> "Reasoner":
        """The reasoner of the program as ``context`` changes it (`delp.context`): its queries are this
        program's contextual queries; `context_report` says what the context added, left out and ignored.
        This reasoner and its program are unchanged.  Made with the same criterion, budget and grounding,
        and kept for reuse (the `CONTEXT_CACHE` most recently used contexts)."""
        ctx = context if isinstance(context, Context) else Context.parse(context)
        if not ctx:
            return self
        got = self._contexts.pop(ctx, None)
        if got is None:
            program, report = apply_context(self.program, ctx)
            got = Reasoner(program, self.criterion_name, self.budget, self.grounding_asked)
            got.context_report = report
            while len(self._contexts) >= CONTEXT_CACHE:
                self._contexts.pop(next(iter(self._contexts)))
        self._contexts[ctx] = got  # most recent last
        return got

    def _demand(self, lit: Literal) -> None:
        """Ground what ``lit`` can reach (demand mode) and let every memo take it in."""
        if self._grounder is None:
            return
        t = time.perf_counter()
        try:
            if self._grounder.demand((lit,)):
                self.closure.sync()
                self.args.sync()
                self.criterion.sync()
        except BaseException:
            # a budget, an interrupt, Ctrl-C: the ground program holds part of a cone; start afresh
            self.resets += 1
            self._start_engine()
            raise
        finally:
            self.ground_seconds += time.perf_counter() - t

    def full_ground(self) -> GroundProgram:
        """The whole ground program (as `delp ground` lists it), whatever the grounding mode."""
        if self._grounder is None:
            return self.gp
        if self._full is None:
            self._full = ground(self.program, self.budget.max_ground_rules)
        return self._full

    # --- language -------------------------------------------------------------------------------
    def in_language(self, lit: Literal) -> bool:
        if lit.signature not in self.gp.signatures and not self._is_builtin(lit):
            return False
        known = self._constants
        if all(a in known for a in lit.args if type(a) is Const):
            return True
        return self._arith and self._derived(lit)

    def _derived(self, lit: Literal) -> bool:
        """Is a ground literal whose integers are not all written in the program in the language all the
        same?  Such integers are made by ``is``: they belong to the language as derived, so the literal is
        in it iff it or its complement has a defeasible derivation (lies in F) — a fact about the ground
        program that full and demand grounding share (on demand, after grounding the literal's cone).  A
        literal with a symbol the program does not have is never in the language."""
        known = self._constants
        if not lit.is_ground:
            return False
        if any(a not in known and type(a.value) is not int for a in lit.args):  # type: ignore[union-attr]
            return False
        if self._grounder is not None:
            self.meter.start_query()
            try:
                with no_cyclic_gc():
                    self._demand(lit)
            finally:
                self.meter.stop_query()
        gp = self.gp
        lid = gp.find(lit)
        return lid is not None and (lid in gp.derivable or lid ^ 1 in gp.derivable)

    @staticmethod
    def _is_builtin(lit: Literal) -> bool:
        return BUILTIN_PREDICATES.get(lit.predicate) == lit.arity

    def parse(self, query: str | Literal) -> Literal:
        if isinstance(query, Literal):
            return query
        lit, _pos = parse_query(query)
        return lit

    # --- queries --------------------------------------------------------------------------------
    def interrupt(self) -> None:
        """Stop the query running in this reasoner: it raises `Interrupted` at its next budget check (the
        checks that enforce the time budget, made throughout argument construction, the tree search and long
        specificity comparisons).
        Safe to call from a signal handler or another thread; the reasoner stays usable, as after an
        exceeded budget.  A query started afterwards is not affected.  It reaches the contextual reasoners
        made by `under` too."""
        self.meter.interrupted = True
        for sub in list(self._contexts.values()):
            sub.interrupt()

    def query(self, query: str | Literal, full: bool = False, explain: bool = False, trees: bool | None = None) -> Answer:
        """Answer a ground query.

        ``explain`` builds the trees of every argument on both sides (not only up to the first warranted
        one).  ``trees`` (default: ``explain``) says whether the answer carries the public marked trees;
        without them a query costs only the search itself.
        """
        lit = self.parse(query)
        early = self._outside(lit, full)
        if early is not None:
            return early
        keep_trees = explain if trees is None else trees
        if not explain and not keep_trees:
            got = self._plain.get((lit, full))
            if got is not None:
                self.meter.tree_nodes = 0  # this query visited no node
                return got
        self.meter.start_query()
        try:
            with no_cyclic_gc():
                got = self._answer(lit, full, explain, keep_trees)
        finally:
            self.meter.stop_query()
        if not explain and not keep_trees:
            self._plain[(lit, full)] = got
        return got

    def batch(self) -> Batch:
        """A context manager: the queries asked inside it share one time budget and one memory budget —
        ``Budget.seconds`` and ``max_memory_mb`` bound them together, from the batch's start, instead of
        each query on its own (as `delp serve` bounds one request).  A batch already out of time or memory
        stops the next query before it starts; an interrupt between two of its queries stops the next.
        The count budgets (tree nodes, arguments, ...) stay per query::

            with reasoner.batch():
                answers = [reasoner.query(q) for q in queries]
        """
        return self.meter.batch()

    def status(self, query: str | Literal) -> Status:
        """The status of a ground query, alone: the same as ``query(query).status``, without the
        arguments and trees of an `Answer`.

        It may be read off without a search: from the complement's status (Def. 5.3), or from an earlier
        query of this reasoner that a symmetry of the program maps onto this one — a renaming of
        constants under which the facts the reasoning has looked at are mapped onto facts
        (`delp.symmetry`; docs/semantics.md, *Symmetry*).  `symmetric_answers` counts those.  A literal
        that Π derives is YES, and one whose complement Π derives is NO, in O(1): the empty argument has
        no counter-argument (`strict_statuses` counts those)."""
        lit = self.parse(query)
        early = self._outside(lit, False)
        if early is not None:
            return early.status
        # first what Π settles, in O(1) and never memoized (a knowledge base's statuses are mostly these:
        # LUBM's 123,456 would be 6 MB of memo)
        strict = self._strict_status(lit)
        if strict is not None:
            self.strict_statuses += 1
            return strict
        got = self._statuses.get(lit)
        if got is not None:
            return got
        comp = self._statuses.get(lit.complement())
        if comp is not None:
            return self._flip(comp)
        for target, flip in ((lit, False), (lit.complement(), True)):
            src = self.symmetry.source(_candidates(self._searched.get(_shape(target), [])), target)
            if src is not None:
                self.symmetric_answers += 1
                got = self._statuses[lit] = self._flip(self._statuses[src]) if flip else self._statuses[src]
                return got
        return self.query(lit, trees=False).status

    def _strict_status(self, lit: Literal) -> Status | None:
        """YES if Π derives ``lit``, NO if Π derives its complement, else None — read off the strict
        closure (ground whole) or Π's consequences (computed when loading, for demand grounding), without
        grounding or building anything.  (The empty argument for a literal Π derives has no
        counter-argument: one for the complement would be contradictory with Π.)"""
        if self._grounder is None:
            lid = self.gp.find(lit)
            if lid is None:
                return None
            base = self.closure.base
            if lid in base:
                return Status.YES
            return Status.NO if lid ^ 1 in base else None
        pi = self._pi or {}
        values = lit.values()
        if values in pi.get((lit.predicate, lit.arity, lit.negated), ()):
            return Status.YES
        if values in pi.get((lit.predicate, lit.arity, not lit.negated), ()):
            return Status.NO
        return None

    @property
    def symmetry(self) -> Symmetry:
        """The program's symmetries, checked against what the reasoning has looked at (`delp.symmetry`)."""
        if self._symmetry is None:
            self._symmetry = Symmetry(self.program, self._grounder.calls if self._grounder is not None else None)
        return self._symmetry

    @staticmethod
    def _flip(s: Status) -> Status:
        return Status.NO if s is Status.YES else Status.YES if s is Status.NO else s

    def _outside(self, lit: Literal, full: bool) -> Answer | None:
        """The answer to a query that needs no argument (unknown language, a built-in); raises on a
        query with variables."""
        if not lit.is_ground:
            names = ", ".join(str(v) for v in lit.variables())
            raise QueryError(
                f"the query {lit} has variables ({names}); use query_instances() to answer every instance"
            )
        if not self.in_language(lit):
            return Answer(lit, Status.UNKNOWN, (), (), None, (), full, in_language=False)
        if self._is_builtin(lit):
            a, b = lit.args
            true = (a != b) != lit.negated
            return Answer(lit, Status.YES if true else Status.NO, (), (), None, (), full, builtin=True)
        return None

    def _answer(self, lit: Literal, full: bool, explain: bool, keep_trees: bool) -> Answer:
        self._demand(lit)
        self.dialectic.begin_query()
        lid = self.gp.find(lit)
        if lid is None:
            self._searched_as(lit, Status.UNDECIDED)
            return Answer(lit, Status.UNDECIDED, (), (), None, (), full)
        pro = self.args.arguments(lid)
        con = self.args.arguments(lid ^ 1)
        trees: list[TreeNode] = []
        status = Status.UNDECIDED
        warranting: Argument | None = None
        # a plain search skips roots that a symmetry fixing the query maps from a defeated root (their
        # trees are the images of its tree: delp.symmetry, *Within one query*)
        # (and, within trees, the defeaters a symmetry fixing the query and the line maps from earlier
        # ones: `Dialectic._orbit`)
        use_twins = not keep_trees and self.use_twins
        twins = Twins(lambda: self.symmetry, self.gp, lit, self._twin_memo) if use_twins else None
        roots_twins = False  # whether a defeated root was recorded
        self.dialectic.twins = twins
        try:
            for side, args in ((Status.YES, pro), (Status.NO, con)):
                for i, a in enumerate(args):
                    if roots_twins and twins is not None and twins.defeated_twin(a):
                        self.twin_roots += 1
                        continue
                    node = self.dialectic.tree(a, full=full, certify=not keep_trees)
                    if keep_trees:
                        trees.append(self._tree(node))
                    if twins is not None and node.mark is Mark.DEFEATED and i + 1 < len(args) >= TWIN_MIN_ROOTS:
                        roots_twins = True
                        twins.add(a)
                    if node.mark is Mark.UNDEFEATED and warranting is None and status is Status.UNDECIDED:
                        status = side
                        warranting = self.public(a)
                        if not explain:
                            break
                if status is not Status.UNDECIDED and not explain:
                    break
        finally:
            self.dialectic.twins = None
            if twins is not None:
                self.orbit_skips += twins.orbit_skips
        self._searched_as(lit, status)
        return Answer(
            lit,
            status,
            tuple(self.public(a) for a in pro),
            tuple(self.public(a) for a in con),
            warranting,
            tuple(trees),
            full,
        )

    def _searched_as(self, lit: Literal, status: Status) -> None:
        """Record the status of a query answered by search (after its cone was demanded): a source for
        `status`."""
        if lit not in self._statuses:
            self._statuses[lit] = status
            self._searched.setdefault(_shape(lit), []).append(lit)
            self._searched_count += 1

    def instances_with_arguments(self, query: str | Literal) -> "Instances":
        """The ground instances of ``query`` that have an argument for them or for their complement, in
        the order of `instances`, and how many other ground instances there are — each UNDECIDED (no
        argument on either side), or UNKNOWN when the query is not in the program's language.

        Found from F, the literals with a defeasible derivation (an instance with an argument on either
        side has it, or its complement has), through an index by predicate — with demand grounding, after
        demanding the query's pattern as one call — so the time grows with those instances, not with
        |constants|^variables; each is then kept if it or its complement has an argument (F ignores
        consistency with Π).  A built-in query is enumerated (`instances`)."""
        lit = self.parse(query)
        vars_ = lit.variables()
        if not vars_:
            return Instances([lit], 0, Status.UNDECIDED)
        total = len(self.universe) ** len(vars_)
        if self._is_builtin(lit):
            return Instances(self.instances(lit), 0, Status.UNDECIDED)
        if not self.in_language(lit):
            return Instances([], total, Status.UNKNOWN)
        pattern = tuple(None if type(a) is Var else a.value for a in lit.args)  # type: ignore[union-attr]
        slots: dict[Var, list[int]] = {}
        for i, a in enumerate(lit.args):
            if type(a) is Var:
                slots.setdefault(a, []).append(i)
        found: dict[tuple, tuple[Literal, bool]] = {}  # order key -> (instance, over written constants)
        for negated in (lit.negated, not lit.negated):
            key = (lit.predicate, lit.arity, negated)
            for values in self._f_literals(key, pattern):
                if any(p is not None and p != v for p, v in zip(pattern, values)):
                    continue
                if any(len({values[i] for i in where}) > 1 for where in slots.values()):
                    continue  # p(X, X) and p(a, b)
                binding = {v: Const(values[where[0]]) for v, where in slots.items()}
                inst = lit.substitute(binding)
                written = all(c in self._constants for c in binding.values())
                # an integer made by `is` belongs to the language as derived (`in_language`): listed too,
                # though it is not one of the |constants|^variables instances counted
                if written or (self._arith and all(c in self._constants or type(c.value) is int
                                                   for c in binding.values())):
                    found.setdefault(tuple(natural_key(binding[v]) for v in vars_), (inst, written))
        # F ignores consistency: a member may have no argument on either side (q(a) -< p(a) with
        # ~p(X) <- q(X) and the fact p(a)); such an instance is one of the others
        argued = self._argued([inst for inst, _ in found.values()])
        found = {k: v for k, v in found.items() if v[0] in argued}
        listed = [found[k][0] for k in sorted(found)]
        return Instances(listed, total - sum(1 for _, w in found.values() if w), Status.UNDECIDED)

    def _argued(self, lits: list[Literal]) -> set[Literal]:
        """Those of ``lits`` that have an argument for them or for their complement (counted against the
        budget as a query is: `arguments`)."""
        out: set[Literal] = set()
        gp = self.gp
        self.meter.start_query()
        try:
            with no_cyclic_gc():
                for l in lits:
                    self._demand(l)
                    lid = gp.find(l)
                    if lid is not None and (self.args.arguments(lid) or self.args.arguments(lid ^ 1)):
                        out.add(l)
        finally:
            self.meter.stop_query()
        return out

    def _f_literals(self, key: tuple, pattern: tuple) -> list[tuple]:
        """The argument values of the literals of F with ``key`` (raw values): with demand grounding,
        after the pattern's cone is ground."""
        if self._grounder is None:
            index = self._f_index
            if index is None:
                index = self._f_index = {}
                gp = self.gp
                for i in gp.derivable:
                    l = gp.lit(i)
                    index.setdefault((l.predicate, l.arity, l.negated), []).append(l.values())
            return index.get(key, [])
        t = time.perf_counter()
        self.meter.start_query()
        try:
            if self._grounder.demand_pattern(key, pattern):
                self.closure.sync()
                self.args.sync()
                self.criterion.sync()
        except BaseException:
            self.resets += 1
            self._start_engine()
            raise
        finally:
            self.meter.stop_query()
            self.ground_seconds += time.perf_counter() - t
        return list(self._grounder.literals_of(key))

    def instances(self, query: str | Literal) -> list[Literal]:
        """The ground instances of a query over the program's constants, in the documented order.

        Variables are taken in order of first occurrence; each ranges over the Herbrand universe sorted by
        `natural_key`; instances are listed in lexicographic order of those choices.
        """
        lit = self.parse(query)
        vars_ = lit.variables()
        if not vars_:
            return [lit]
        n = len(self.universe) ** len(vars_)
        limit = self.budget.max_instances
        if n > limit:
            raise BudgetExceeded(
                "ground instances of one query", limit, "bind some variables of the query, or raise --max-instances"
            )
        out = []
        for combo in product(self.universe, repeat=len(vars_)):
            out.append(lit.substitute(dict(zip(vars_, combo))))
        return out

    def query_instances(
        self, query: str | Literal, full: bool = False, explain: bool = False, trees: bool | None = None
    ) -> list[Answer]:
        with no_cyclic_gc():  # no collection between the instances' queries
            return [self.query(l, full=full, explain=explain, trees=trees) for l in self.instances(query)]

    def arguments(self, query: str | Literal) -> tuple[Argument, ...]:
        lit = self.parse(query)
        if not lit.is_ground:
            raise QueryError(f"{lit} has variables: name a ground literal")
        if not self.in_language(lit):
            return ()
        with no_cyclic_gc():
            self._demand(lit)
        lid = self.gp.find(lit)
        if lid is None:
            return ()
        return tuple(self.public(a) for a in self.args.arguments(lid))

    def _own(self, argument: Argument) -> Arg:
        """The engine's argument behind a public one this reasoner gave out."""
        if self._public.get(argument.key) is not argument:
            raise QueryError(
                f"argument A{argument.key} was not given out by this reasoner, or was given out before it "
                "started afresh (after a query cut short by a budget or an interrupt): ask the query again"
            )
        return self.args.all[argument.key]

    def defeaters(self, argument: Argument) -> tuple[tuple[Argument, str, Argument], ...]:
        """(defeater, kind, attacked sub-argument) for an argument of this reasoner."""
        a = self._own(argument)
        return tuple((self.public(d.attacker), d.kind.value, self.public(d.sub)) for d in self.dialectic.defeaters(a))

    def non_defeaters(self, argument: Argument) -> tuple[NonDefeat, ...]:
        """Counter-arguments of ``argument`` that are not defeaters (the attacked sub-argument is better)."""
        a = self._own(argument)
        return tuple(NonDefeat(self.public(n.attacker), self.public(n.sub)) for n in self.dialectic.non_defeaters(a))

    def non_defeaters_in(self, answers: Iterable[Answer]) -> dict[Argument, tuple[NonDefeat, ...]]:
        """`non_defeaters` of every argument in the answers' trees: plain data for explanations (which
        show why a counter-argument is no child) without calling back into the reasoner."""
        out: dict[Argument, tuple[NonDefeat, ...]] = {}
        for ans in answers:
            stack = list(ans.trees)
            while stack:
                n = stack.pop()
                if n.argument not in out:
                    out[n.argument] = self.non_defeaters(n.argument)
                stack.extend(n.children)
        return out

    def better(self, a: Argument, b: Argument) -> bool:
        return self.criterion.better(self._own(a), self._own(b))

    # --- public views ---------------------------------------------------------------------------
    def public(self, a: Arg) -> Argument:
        got = self._public.get(a.id)
        if got is None:
            gp, closure = self.gp, self.closure  # not self: a cached view must not make the Reasoner cyclic
            got = Argument(a.id, gp.lit(a.conclusion), a.rules, lambda: _view(gp, closure, a))
            self._public[a.id] = got
        return got


    def _tree(self, root: Node) -> TreeNode:
        """Public, immutable view of a marked tree (post-order, no recursion).  Subtrees the dialectic
        shares between lines in the same state are converted once and stay shared."""
        out: dict[int, TreeNode] = {}
        seen: set[int] = set()
        stack: list[tuple[Node, bool]] = [(root, False)]
        while stack:
            n, post = stack.pop()
            if not post:
                if id(n) in seen:
                    continue
                seen.add(id(n))
                stack.append((n, True))
                for c in n.children:
                    if id(c) not in seen:
                        stack.append((c, False))
                continue
            out[id(n)] = TreeNode(
                self.public(n.argument),
                n.mark,
                n.defeat.kind if n.defeat else None,
                self.public(n.defeat.sub) if n.defeat else None,
                tuple(out[id(c)] for c in n.children),
                tuple((self.public(d.attacker), d.kind, self.public(d.sub), why) for d, why in n.rejected),
                n.pruned,
                self.gp.lit(n.defeat.assumption) if n.defeat is not None and n.defeat.assumption is not None else None,
            )
        return out[id(root)]

    # --- diagnostics ----------------------------------------------------------------------------
    def _check_pi(self, closure: Closure) -> None:
        clash = closure.contradiction()
        if clash is not None:
            raise ContradictoryStrictPart(self._explain_contradiction(closure, *clash))

    def _explain_contradiction(self, closure: Closure, a: int, b: int) -> str:
        return _explain_contradiction(self.program, closure, a, b)


    # --- statistics -----------------------------------------------------------------------------
    def stats(self) -> dict[str, int]:
        """Counts so far: the ground program (``ground_rules`` and its parts, ``facts``,
        ``literals_derivable``, ``strict_closure``, ``constants``), the work done (``arguments_built``,
        ``candidate_sets``, ``comparisons``, ``tree_nodes`` visited over all queries), and how statuses were
        found (``queries_searched`` by a search; ``statuses_by_symmetry`` read off through a symmetry by
        `status`; ``twin_roots`` marked defeated through one; ``orbit_skips``, defeaters within trees
        passed over as images of defeaters already looked at)."""
        gp = self.gp
        return {
            "ground_rules": len(gp.rules),
            "ground_strict_rules": sum(1 for r in gp.rules if r.kind is RuleKind.STRICT),
            "ground_defeasible_rules": sum(1 for r in gp.rules if r.kind is RuleKind.DEFEASIBLE),
            "facts": len(gp.facts),
            "literals_derivable": len(gp.derivable),
            "strict_closure": len(self.closure.base),
            "constants": len(gp.universe),
            "arguments_built": len(self.args.all),
            "candidate_sets": self.meter.candidates,
            "comparisons": self.meter.comparisons,
            "tree_nodes": self.meter.tree_nodes_total,
            "queries_searched": self._searched_count,
            "statuses_by_symmetry": self.symmetric_answers,
            "twin_roots": self.twin_roots,
            "orbit_skips": self.orbit_skips,
        }


class Instances(NamedTuple):
    """`Reasoner.instances_with_arguments`: the instances listed, and how many others there are, all with
    the status ``others_status``."""

    listed: list[Literal]
    others: int
    others_status: Status


SYMMETRY_SOURCES = 32  # earlier queries of a shape tried as a symmetry's source: the first and the last so many


def _shape(lit: Literal) -> tuple:
    """What a symmetry σ with σ(source) = lit preserves: the predicate, sign and arity, the integers (σ
    moves symbols only) and which positions hold equal constants (σ is a bijection).  Queries of different
    shapes are never images of each other, so `Reasoner.status` looks only among those of its shape."""
    first: dict = {}
    pattern = tuple(v if type(v) is int else first.setdefault(v, len(first)) for v in lit.values())
    return (lit.predicate, lit.negated, pattern)


def _candidates(searched: list[Literal]) -> list[Literal]:
    """The earlier queries of one shape that `Reasoner.status` tries as a symmetry's source: all of them
    up to 2 x `SYMMETRY_SOURCES`, else the first and the last `SYMMETRY_SOURCES` (the first searched are
    the representatives of the classes of alike constants met first, the last those met most recently), so
    that a batch of n queries costs O(n), not O(n^2).  Trying fewer can only make a status be searched
    instead of read off: never a different status."""
    n = SYMMETRY_SOURCES
    return searched if len(searched) <= 2 * n else searched[:n] + searched[-n:]


def load(paths: Iterable[str], criterion: str = "specificity", budget: Budget | None = None) -> Reasoner:
    return Reasoner(Program.from_files(list(paths)), criterion, budget)


def _view(gp: GroundProgram, closure: Closure, a: Arg) -> tuple[tuple[GroundRule, ...], tuple[Step, ...]]:
    """An argument's rules, top-down along its derivation, and the derivation's steps."""
    steps = _derivation(gp, closure, a)
    seen: set[int] = set()
    ordered: list[GroundRule] = []
    # top-down: walk the steps from the conclusion back to the premises
    for st in reversed(steps):
        r = st.rule
        if r is not None and r.kind is RuleKind.DEFEASIBLE and r.id not in seen:
            seen.add(r.id)
            ordered.append(r)
    for rid in sorted(a.rules, key=gp.rule_key):  # safety: every rule of A appears (minimality guarantees it)
        if rid not in seen:
            ordered.append(gp.rules[rid])
    return tuple(ordered), tuple(steps)

def _derivation(gp: GroundProgram, closure: Closure, a: Arg) -> list[Step]:
    base = closure.base
    # forward chaining from the base with the strict rules and A's rules, recording for each literal
    # the first rule that derived it (a well-founded choice); linear in the rules touched
    why: dict[int, GroundRule] = {}
    derived = a.derived
    d_by_body: dict[int, list[GroundRule]] = {}
    agenda: list[tuple[int, GroundRule]] = []
    counts: dict[int, int] = {}
    candidates: list[GroundRule] = [gp.rules[rid] for rid in sorted(a.rules, key=gp.rule_key)]
    for l in gp.sorted_literals(derived):
        candidates.extend(gp.rules[rid] for rid in sorted(gp.strict_by_head.get(l, ()), key=gp.rule_key))
    for r in candidates:
        missing = [b for b in r.body if b not in base]
        if not missing:
            agenda.append((r.head, r))
        else:
            counts[r.id] = len(missing)
            for b in missing:
                d_by_body.setdefault(b, []).append(r)
    agenda.reverse()
    while agenda:
        l, r = agenda.pop()
        if l in why or l in base or l not in derived:
            continue
        why[l] = r
        for nxt in d_by_body.get(l, ()):
            counts[nxt.id] -= 1
            if counts[nxt.id] == 0:
                agenda.append((nxt.head, nxt))
    steps: list[Step] = []
    emitted: set[int] = set()
    stack: list[tuple[int, bool]] = [(a.conclusion, False)]
    while stack:
        l, post = stack.pop()
        if l in emitted and not post:
            continue
        if l in base:
            for bl, br in closure.derivation(l):
                if bl not in emitted:
                    emitted.add(bl)
                    steps.append(Step(gp.lit(bl), br, tuple(gp.lit(b) for b in (br.body if br else ()))))
            continue
        got = why.get(l)
        if got is None:
            continue
        r = got
        if post:
            if l not in emitted:
                emitted.add(l)
                steps.append(Step(gp.lit(l), r, tuple(gp.lit(b) for b in r.body)))
            continue
        stack.append((l, True))
        for b in reversed(r.body):
            if b not in emitted:
                stack.append((b, False))
    return steps


def _pi_contradiction(program: Program, budget: Budget) -> str:
    """The explanation of a contradiction `delp.consistency` found, from the ground strict part — worked
    out when the error is first shown, under the same budgets (a fresh clock and memory baseline).  If the
    explanation itself is over a budget, the error says so instead of raising from ``str()``."""
    meter = Meter(budget)
    meter.start_query()
    try:
        closure = Closure(ground(program, budget.max_ground_rules, strict_only=True, tick=meter.tick_time))
    except (BudgetExceeded, Interrupted) as e:
        first = str(e).splitlines()[0]
        return (
            "the strict part Π (facts and strict rules) is contradictory: it derives a literal and its complement\n"
            f"  (the derivations are not shown: explaining them went over a budget — {first})\n"
            "hint: Π must be non-contradictory; look for a strict rule (<-) whose head contradicts a fact or "
            "another strict rule, or check the program with a larger --max-ground-rules"
        )
    finally:
        meter.stop_query()
    clash = closure.contradiction()
    if clash is None:  # pragma: no cover - the two computations of Π's consequences disagree
        raise AssertionError("delp.consistency found a contradiction that the ground strict part lacks")
    return _explain_contradiction(program, closure, *clash)


def _explain_contradiction(program: Program, closure: Closure, a: int, b: int) -> str:
    gp = closure.gp
    lines = [
        f"the strict part Π (facts and strict rules) is contradictory: it derives both {gp.lit(a)} and {gp.lit(b)}"
    ]
    for lit in (a, b):
        lines.append(f"  {gp.lit(lit)}:")
        for l, r in closure.derivation(lit):
            if r is None:
                src = _fact_position(program, gp.lit(l))
                lines.append(f"    {gp.lit(l)}  (fact{', ' + src if src else ''})")
            else:
                where = f", {r.display.position}" if r.display.position else ""
                lines.append(f"    {r.display.text()}  (strict rule{where})")
    lines.append("hint: Π must be non-contradictory; make one of these rules defeasible (-<) or remove a fact")
    return "\n".join(lines)


def _fact_position(program: Program, lit: Literal) -> str:
    for r in program.rules:
        if r.kind is RuleKind.FACT and r.head == lit and r.position:
            return str(r.position)
    for r in program.rules:
        if r.kind is RuleKind.FACT and r.head.signature == lit.signature and r.position:
            return str(r.position)
    return ""
