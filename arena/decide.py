"""Deciding which box to take: the only module that talks to the delp engine.

A robot's program is the paper's rules (``rules.delp``: Figure 2(b) strict rules and Figure 3 defeasible
rules) plus its perceived facts; from level 1 on also ``modelling.delp`` (Figure 5, rules (95)-(99)) and the
facts of the *modelled predicate* ``choose_other/2``.  The robot queries ``choose(B)`` for every perceived box
and a :class:`Policy` turns the answers into one decision.

Modelled predicates (generic mechanism).  A modelled predicate ``p(R, X)`` is not perceived: its extension is
computed by simulating robot ``R``'s own reasoning.  Before robot ``S`` decides at level ``k >= 1`` it decides,
for every other robot ``R``, what ``R`` would do at level ``k - 1`` on ``R``'s view (the same camera frame with
``self(R)`` instead of ``self(S)``) and adds ``p(R, X).`` for the box(es) ``X`` of that decision.  Level 0 uses
no modelling rules and no modelled facts.  Levels strictly decrease along the recursion, so mutual modelling
terminates; decisions are cached per (frame, robot, level) and answers per exact program text.
"""

from __future__ import annotations

import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from .errors import ArenaError
from .perception import Perception
from .world import SIZE_RANK

STATUSES = ("YES", "NO", "UNDECIDED", "UNKNOWN", "BUDGET")  # BUDGET: the engine gave up (explicit budget)
TIE_BREAK_KEYS = ("distance", "store", "size", "name")
RULES_FILE = "rules.delp"
MODELLING_FILE = "modelling.delp"


# --- policy ----------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Policy:
    """How answers become a decision.

    * ``tie_break``: order among equally acceptable boxes, keys applied in turn: ``distance`` (to the deciding
      robot, nearest first), ``store`` (to the store, nearest first), ``size`` (smaller first), ``name``
      (natural order, box2 < box10).  ``name`` is always appended last so the order is total.
    * ``fallback``: when no available box is warranted (YES), the statuses to fall back on, in order;
      ``()`` means stay idle.  Default: UNDECIDED boxes, then NO ones (``any``): with the paper's rules
      the last boxes are often all NO (two alike boxes defeat each other through (37)/(53)), and a robot
      that must clean the arena still takes one; ``("UNDECIDED",)`` (``undecided``) stalls such arenas.
    * ``modelled_predicate``/``modelled_source``: the fact written for modelled robots, and whether it holds
      the single box of the other robot's decision (``decision``) or every box it gets YES for (``warranted``).
    """

    tie_break: tuple[str, ...] = ("distance", "name")
    fallback: tuple[str, ...] = ("UNDECIDED", "NO")
    modelled_predicate: str = "choose_other"
    modelled_source: str = "decision"

    def __post_init__(self) -> None:
        for k in self.tie_break:
            if k not in TIE_BREAK_KEYS:
                raise ArenaError(f"unknown tie-break key {k!r} (keys: {', '.join(TIE_BREAK_KEYS)})", "policy.tie_break")
        for s in self.fallback:
            if s not in ("UNDECIDED", "NO"):
                raise ArenaError(f"fallback status must be UNDECIDED or NO, got {s!r}", "policy.fallback")
        if self.modelled_source not in ("decision", "warranted"):
            raise ArenaError(f"must be 'decision' or 'warranted', got {self.modelled_source!r}", "policy.modelled_source")

    def describe(self) -> str:
        fb = " then ".join(self.fallback) if self.fallback else "idle"
        return f"YES boxes by {', '.join(self.tie_break)}; none warranted: {fb}"


FALLBACKS = {"undecided": ("UNDECIDED",), "any": ("UNDECIDED", "NO"), "idle": ()}


def natural_key(name: str) -> tuple:
    """The natural order of names: box2 before box10."""
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name))


def order_boxes(boxes: list[str], perception: Perception, robot: str, policy: Policy) -> list[str]:
    keys = tuple(policy.tie_break) + (() if "name" in policy.tie_break else ("name",))
    sizes = {b: s for b, s in _sizes(perception).items()}

    def key(b: str) -> tuple:
        out: list = []
        for k in keys:
            if k == "distance":
                out.append(round(perception.distance(b, robot), 9))
            elif k == "store":
                out.append(round(perception.distance(b, "store"), 9))
            elif k == "size":
                out.append(SIZE_RANK.get(sizes.get(b, ""), 3))
            else:
                out.append(natural_key(b))
        return tuple(out)

    return sorted(boxes, key=key)


def _sizes(perception: Perception) -> dict[str, str]:
    out: dict[str, str] = {}
    for f in perception.facts:
        m = re.fullmatch(r"(small|medium|big)\((\w+)\)", f)
        if m:
            out[m.group(2)] = m.group(1)
    return out


# --- decisions ---------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Decision:
    robot: str
    level: int
    answers: tuple[tuple[str, str], ...]  # (box, status) for every perceived box, in name order
    chosen: str | None
    reason: str  # "warranted", "fallback UNDECIDED", "fallback NO", "idle: ..."
    modelled: tuple[tuple[str, tuple[str, ...]], ...]  # (other robot, boxes it is modelled to choose)
    facts: str  # the program's fact part (perception + modelled facts)
    program: str  # the whole program, canonical text (replayable)
    seconds: float  # wall-clock time in the engine (0 when answered from the cache); not deterministic
    policy: str = ""
    dropped: tuple[str, ...] = ()  # modelled boxes left out because Π was contradictory with them

    def status(self, box: str) -> str:
        return dict(self.answers)[box]

    def warranted(self) -> tuple[str, ...]:
        return tuple(b for b, s in self.answers if s == "YES")

    def as_dict(self) -> dict:
        return {
            "robot": self.robot,
            "level": self.level,
            "chosen": self.chosen,
            "reason": self.reason,
            "answers": {b: s for b, s in self.answers},
            "modelled": {r: list(bs) for r, bs in self.modelled},
            "modelled_left_out": list(self.dropped),
            "reasoning_seconds": self.seconds,
        }


class InconsistentProgram(ArenaError):
    """The engine rejected a program because its strict part is contradictory (``delp.ContradictoryStrictPart``,
    the ``cause``).  Its explanation is worked out only if the message is read: the decider catches this
    error to drop a modelled box, and a user sees it only when no box is left to drop."""

    def __init__(self, cause: Exception) -> None:
        self.cause = cause
        self.field = None
        self.source = None
        Exception.__init__(self)

    @property
    def message(self) -> str:  # type: ignore[override]  # read-only here: worked out from the cause when read
        return str(self.cause)

    def __str__(self) -> str:
        return self.message


class Engine(Protocol):
    """What the decider needs from a reasoner (``DelpEngine`` below; tests may pass a fake)."""

    def answers(self, facts: str, modelling: bool, queries: list[str]) -> tuple[dict[str, str], str]:
        """Statuses (``YES``/``NO``/``UNDECIDED``/``UNKNOWN``) of ``queries`` and the whole program text."""
        ...


def find_rules_dir(explicit: str | os.PathLike | None = None, need_modelling: bool = False) -> Path:
    """The directory holding ``rules.delp`` (and ``modelling.delp``).

    Looked up in order: ``explicit`` (``--rules DIR``), ``$DELP_RULES``, ``programs/paper`` next to the
    installed package's repository (``<repo>/arena/../programs/paper``), ``./programs/paper``.
    """
    wanted = [RULES_FILE] + ([MODELLING_FILE] if need_modelling else [])
    if explicit is not None:
        d = Path(explicit)
        # only what is not there at all is "missing": a rules.delp that is a directory, FIFO or device is
        # reported by delp.source when it is read ("cannot read DIR/rules.delp: it is a FIFO"), never read
        missing = [w for w in wanted if not (d / w).exists()]
        if missing:
            raise ArenaError(f"{d} has no {' and no '.join(missing)}", "--rules")
        return d
    candidates: list[Path] = []
    if os.environ.get("DELP_RULES"):
        candidates.append(Path(os.environ["DELP_RULES"]))
    # a regular install ships the programs as package data (delp/programs/paper); a repository
    # checkout (editable install) has them at <repo>/programs/paper, next to arena/
    candidates.append(Path(__file__).resolve().parent.parent / "programs" / "paper")
    candidates.append(Path.cwd() / "programs" / "paper")
    for d in candidates:
        if all((d / w).is_file() for w in wanted):
            return d
    raise ArenaError(
        f"cannot find the paper's rules ({', '.join(wanted)}); looked in: "
        + ", ".join(str(c) for c in candidates)
        + "; pass --rules DIR (a directory with rules.delp and modelling.delp)",
        "--rules",
    )


class DelpEngine:
    """Adapter over ``delp.Program``/``delp.Reasoner`` (docs/api.md)."""

    def __init__(self, rules_dir: str | os.PathLike, criterion: str = "specificity",
                 max_tree_nodes: int = 50_000, max_arguments: int = 200_000, collect_stats: bool = False) -> None:
        """``collect_stats``: sum the engine's statistics over the calls in `stats` (for benchmarks; it
        costs a pass over each ground program)."""
        from delp import Budget, Program  # the engine, imported only when deciding

        self.collect_stats = collect_stats
        # with collect_stats: "programs" answered and "contradictory_programs" rejected, the seconds spent
        # parsing the facts, loading, grounding, in the rest of the queries and freeing the reasoner, and
        # `Reasoner.stats` summed over the programs answered
        self.stats: dict[str, float] = {}
        self.rules_dir = Path(rules_dir)
        self.criterion = criterion
        # count budgets only (no wall-clock limit), so that runs stay deterministic
        self.budget = Budget(max_tree_nodes=max_tree_nodes, max_arguments=max_arguments, seconds=math.inf)
        self._rules = Program.from_files([self.rules_dir / RULES_FILE])
        mod = self.rules_dir / MODELLING_FILE
        self._modelling = Program.from_files([mod]) if mod.exists() else None

    def answers(self, facts: str, modelling: bool, queries: list[str]) -> tuple[dict[str, str], str]:
        from delp import Program, Reasoner

        prog = self._rules
        if modelling:
            if self._modelling is None:
                raise ArenaError(f"{self.rules_dir / MODELLING_FILE} is missing (needed for modelling levels >= 1)", "--rules")
            prog = prog + self._modelling
        t0 = time.perf_counter()
        prog = prog + Program.from_text(facts, source="<perception>")
        from delp import BudgetExceeded, ContradictoryStrictPart, no_cyclic_gc

        out: dict[str, str] = {}
        with no_cyclic_gc():  # one decision's queries in one batch: no collection between them
            t1 = time.perf_counter()
            try:
                reasoner = Reasoner(prog, criterion=self.criterion, budget=self.budget)
            except ContradictoryStrictPart as e:
                self._count(contradictory_programs=1, parse_seconds=t1 - t0, load_seconds=time.perf_counter() - t1)
                raise InconsistentProgram(e) from None
            t2 = time.perf_counter()
            for q in queries:
                try:
                    out[q] = reasoner.status(q).value
                except BudgetExceeded:
                    out[q] = "BUDGET"
            if self.collect_stats:
                self._count(programs=1, parse_seconds=t1 - t0, load_seconds=t2 - t1,
                            ground_seconds=reasoner.ground_seconds,
                            query_seconds=time.perf_counter() - t2 - reasoner.ground_seconds, **reasoner.stats())
            t3 = time.perf_counter()
            del reasoner  # freed here, by reference counting
            self._count(free_seconds=time.perf_counter() - t3)
        return out, str(prog)

    def _count(self, **amounts: float) -> None:
        """Add to `stats` (with ``collect_stats`` only)."""
        if self.collect_stats:
            for k, v in amounts.items():
                self.stats[k] = self.stats.get(k, 0) + v


@dataclass
class Decider:
    """Decides for a robot at a modelling level, with caches (see the module docstring)."""

    engine: Engine
    policy: Policy = Policy()
    _answers: dict = field(default_factory=dict)
    _decisions: dict = field(default_factory=dict)
    engine_calls: int = 0

    @classmethod
    def from_rules(cls, rules_dir: str | os.PathLike | None = None, *, policy: Policy = Policy(),
                   criterion: str = "specificity", need_modelling: bool = True,
                   max_tree_nodes: int = 50_000, servers: tuple[str, ...] = ()) -> "Decider":
        """With ``servers`` (``--server URL``), the robots decide through `delp serve` (`arena.remote`)."""
        d = find_rules_dir(rules_dir, need_modelling=need_modelling)
        if servers:
            from .remote import ServerEngine

            return cls(ServerEngine(servers, d, criterion, max_tree_nodes=max_tree_nodes), policy)
        return cls(DelpEngine(d, criterion, max_tree_nodes=max_tree_nodes), policy)

    def decide(self, perception: Perception, robot: str, level: int = 0,
               available: frozenset[str] | None = None) -> Decision:
        """Robot ``robot``'s decision on ``perception`` at modelling ``level`` (0 = plain rules.delp).

        ``available`` restricts the choice to the boxes that can physically be taken now (default: all
        perceived boxes); the answers are reported for every perceived box regardless.
        """
        if level < 0:
            raise ArenaError(f"modelling level must be >= 0, got {level}", "--modelling-level")
        key = (perception, robot, level, available)
        hit = self._decisions.get(key)
        if hit is not None:
            return _replace_seconds(hit, 0.0)
        modelled: list[tuple[str, tuple[str, ...]]] = []
        boxes: tuple[str, ...] | list[str]
        spent = 0.0
        if level >= 1:
            for other in perception.robots:
                if other == robot:
                    continue
                d = self.decide(perception, other, level - 1, available)
                spent += d.seconds
                if self.policy.modelled_source == "decision":
                    boxes = (d.chosen,) if d.chosen is not None else ()
                else:
                    boxes = d.warranted()
                modelled.append((other, boxes))
        queries = [f"choose({b})" for b in perception.boxes]
        # Modelled boxes, nearest to the deciding robot first.  If the program with all of them is rejected
        # as contradictory (the paper's rule (97) admits one selected box only), the farthest are dropped.
        boxes = sorted({b for _, bs in modelled for b in bs}, key=lambda b: (round(perception.distance(b, robot), 9), natural_key(b)))
        dropped: list[str] = []
        while True:
            keep = set(boxes[: len(boxes) - len(dropped)])
            facts = self._facts(perception, robot, modelled, keep)
            akey = (facts, level >= 1)
            cached = self._answers.get(akey)
            if cached is not None:
                break
            t0 = time.perf_counter()
            try:
                statuses, program = self.engine.answers(facts, level >= 1, queries)
            except InconsistentProgram:
                spent += time.perf_counter() - t0
                self.engine_calls += 1
                if len(dropped) >= len(boxes):
                    raise
                dropped.insert(0, boxes[len(boxes) - len(dropped) - 1])
                continue
            spent += time.perf_counter() - t0
            self.engine_calls += 1
            cached = (statuses, program)
            self._answers[akey] = cached
            break
        statuses, program = cached
        answers = tuple((b, statuses[f"choose({b})"]) for b in perception.boxes)
        chosen, reason = self._choose(answers, perception, robot, available)
        if dropped:
            reason += f" (modelled choice of {', '.join(dropped)} left out: Π contradictory with it)"
        dec = Decision(robot, level, answers, chosen, reason, tuple(modelled), facts, program, spent,
                       self.policy.describe(), tuple(dropped))
        if len(self._decisions) > 4096:
            self._decisions.clear()
        if len(self._answers) > 4096:
            self._answers.clear()
        self._decisions[key] = dec
        return dec

    def _facts(self, perception: Perception, robot: str, modelled, keep: set[str]) -> str:
        pred = self.policy.modelled_predicate
        extra = sorted(f"{pred}({r}, {b})." for r, bs in modelled for b in bs if b in keep)
        return perception.text_for(robot) + "".join(f"{e}\n" for e in extra)

    def _choose(self, answers, perception: Perception, robot: str, available) -> tuple[str | None, str]:
        if not answers:
            return None, "idle: no box left"
        ok = [b for b, _ in answers if available is None or b in available]
        by_status = {s: [b for b, st in answers if st == s and b in ok] for s in STATUSES}
        if by_status["YES"]:
            return order_boxes(by_status["YES"], perception, robot, self.policy)[0], "warranted"
        for s in self.policy.fallback:
            if by_status[s]:
                return order_boxes(by_status[s], perception, robot, self.policy)[0], f"fallback {s}"
        if not ok:
            return None, "idle: no box can be taken now"
        return None, "idle: no box warranted"


def _replace_seconds(d: Decision, s: float) -> Decision:
    from dataclasses import replace

    return replace(d, seconds=s)


def header(decision: Decision, step: int, time_s: float, criterion: str = "specificity") -> str:
    """Comment header for a dumped decision program: golden-test ``expect`` lines for every answer."""
    lines = [
        f"% delp arena decision {step:04d}: robot {decision.robot}, modelling level {decision.level}, t = {time_s:.1f} s",
        f"% chosen: {decision.chosen or '-'} ({decision.reason}); policy: {decision.policy}",
    ]
    for r, bs in decision.modelled:
        lines.append(f"% modelled: {r} chooses {', '.join(bs) or 'nothing'}")
    lines.append(f"% criterion: {criterion}")
    for b, s in decision.answers:
        lines.append(f"% expect: choose({b}) => {s}")
    return "\n".join(lines) + "\n"

