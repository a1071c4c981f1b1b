"""The paper's claim, measured: many seeded random arenas, each run at several modelling levels.

``study(seeds, robots_range, levels, boxes, ...) -> StudyResult`` runs :func:`arena.simulate.run` on the
random arena of every seed once per modelling level (every robot at that level), so that the comparison is
*paired*: the same arenas are seen by every level.  The arena of seed ``s`` has
``robots[s % len(robots)]`` robots (``robots`` = the sorted robot counts of ``robots_range``), so an arena's
robot count depends on its seed only, and consecutive seeds cycle through the counts.

Everything in a :class:`StudyResult` is a deterministic function of the arguments, except the wall-clock
fields ``reasoning_seconds`` and ``wall_seconds`` of each run, which ``to_dict(timing=False)``,
``markdown(timing=False)`` and ``svg()`` leave out (``svg()`` never shows timings).

Counted per run (:class:`RunSummary`), besides the run's own outcome, simulated time, decisions and
conflicts (a decision for a box another robot is already heading for):

* ``first_round_conflicts``: conflicts among the decisions of step 0, when every robot decides on the same
  camera frame - the situation of the paper's Example 3;
* ``queries`` / ``budget_queries``: ``choose(B)`` queries the engine evaluated (each distinct program once)
  and those it gave up on (``BUDGET``, counted as not warranted);
* ``contradictory_programs``: programs the engine rejected because their strict part is contradictory - the
  paper's strict rule (97) with two different modelled boxes (3+ robots); the decider then leaves modelled
  boxes out (``left_out_decisions`` recorded decisions did so, leaving ``left_out_boxes`` boxes out; nested
  decisions made while modelling are included in ``contradictory_programs`` only).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import statistics
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence
from xml.sax.saxutils import escape

from .checkpoint import Checkpoint
from .decide import (FALLBACKS, MODELLING_FILE, RULES_FILE, Decider, DelpEngine, InconsistentProgram, Policy,
                     find_rules_dir)
from .errors import ArenaError, StudyInterrupted
from .scenario import random_scenario
from .simulate import SimConfig, run

PAIRED_METRICS = (
    ("conflicts", "conflicts"),
    ("first_round_conflicts", "first-round conflicts"),
    ("sim_time", "completion time"),
)
LEVEL_COLOURS = ("#8c8c8c", "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#d62728")


class CountingEngine:
    """Wraps an engine (``decide.Engine``): counts queries, ``BUDGET`` answers and contradictory programs."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.queries = 0
        self.budget = 0
        self.contradictory = 0

    def answers(self, facts: str, modelling: bool, queries: list[str]):
        try:
            out, program = self.inner.answers(facts, modelling, queries)
        except InconsistentProgram:
            self.contradictory += 1
            raise
        self.queries += len(queries)
        self.budget += sum(1 for s in out.values() if s == "BUDGET")
        return out, program


@dataclass(frozen=True, slots=True)
class RunSummary:
    seed: int
    robots: int
    level: int
    outcome: str  # complete | stalled | step-bound
    steps: int
    sim_time: float
    delivered: int
    boxes: int
    store_full: bool  # a note says the store had no (reachable) place left
    conflicts: int
    first_round_conflicts: int
    decisions: int
    engine_calls: int
    queries: int
    budget_queries: int
    contradictory_programs: int
    left_out_decisions: int
    left_out_boxes: int
    notes: tuple[str, ...] = ()
    reasoning_seconds: float = 0.0  # wall clock: not deterministic
    wall_seconds: float = 0.0  # wall clock: not deterministic

    @classmethod
    def from_dict(cls, d: dict) -> "RunSummary":
        return cls(**{**d, "notes": tuple(d.get("notes", ()))})

    def to_dict(self, timing: bool = True) -> dict:
        d = asdict(self)
        d["notes"] = list(self.notes)
        if not timing:
            del d["reasoning_seconds"], d["wall_seconds"]
        return d


def _median(xs: Sequence[float]) -> float | None:
    return statistics.median(xs) if xs else None


def _mean(xs: Sequence[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def sign_test(fewer: int, more: int) -> float:
    """Two-sided exact sign test (ties left out): P(a split at least this uneven | p = 1/2)."""
    n = fewer + more
    if n == 0:
        return 1.0
    k = min(fewer, more)
    tail = sum(math.comb(n, i) for i in range(k + 1))
    return min(1.0, 2 * tail / 2 ** n)


@dataclass
class StudyResult:
    seeds: tuple[int, ...]
    robot_counts: tuple[int, ...]
    levels: tuple[int, ...]
    boxes: int
    max_steps: int
    max_tree_nodes: int
    policy: str
    runs: list[RunSummary] = field(default_factory=list)

    # --- access -----------------------------------------------------------------------------------------
    def robots_of(self, seed: int) -> int:
        return self.robot_counts[seed % len(self.robot_counts)]

    def get(self, seed: int, level: int) -> RunSummary | None:
        for r in self.runs:
            if r.seed == seed and r.level == level:
                return r
        return None

    def run(self, seed: int, level: int) -> RunSummary:
        """The run of arena ``seed`` at ``level`` (one that was run: KeyError otherwise)."""
        r = self.get(seed, level)
        if r is None:
            raise KeyError((seed, level))
        return r

    def arenas(self, robots: int | None = None) -> list[int]:
        """Seeds run at every level (optionally: with that many robots)."""
        done = {(r.seed, r.level) for r in self.runs}
        return [s for s in self.seeds if (robots is None or self.robots_of(s) == robots)
                and all((s, lv) in done for lv in self.levels)]

    def common_complete(self, robots: int | None = None) -> list[int]:
        """Arenas completed at every level: the paired set for completion times."""
        return [s for s in self.arenas(robots) if all(self.run(s, lv).outcome == "complete" for lv in self.levels)]

    # --- statistics -----------------------------------------------------------------------------------
    def level_stats(self, level: int, robots: int | None = None, timing: bool = True) -> dict:
        seeds = self.arenas(robots)
        rs = [self.run(s, level) for s in seeds]
        common = self.common_complete(robots)
        times = [self.run(s, level).sim_time for s in common]
        decisions = sum(r.decisions for r in rs)
        conflicts = sum(r.conflicts for r in rs)
        d = {
            "level": level,
            "robots": robots,
            "runs": len(rs),
            "complete": sum(r.outcome == "complete" for r in rs),
            "stalled": sum(r.outcome == "stalled" for r in rs),
            "stalled_store_full": sum(r.outcome == "stalled" and r.store_full for r in rs),
            "step_bound": sum(r.outcome == "step-bound" for r in rs),
            "boxes_left": sum(r.boxes - r.delivered for r in rs),
            "common_complete": len(common),
            "median_time": _round(_median(times)),
            "mean_time": _round(_mean(times)),
            "conflicts": conflicts,
            "mean_conflicts": _round(_mean([r.conflicts for r in rs])),
            "first_round_conflicts": sum(r.first_round_conflicts for r in rs),
            "runs_with_first_round_conflict": sum(r.first_round_conflicts > 0 for r in rs),
            "conflicts_per_decision": _round(conflicts / decisions if decisions else None),
            "decisions": decisions,
            "mean_decisions": _round(_mean([r.decisions for r in rs])),
            "engine_calls": sum(r.engine_calls for r in rs),
            "queries": sum(r.queries for r in rs),
            "budget_queries": sum(r.budget_queries for r in rs),
            "runs_with_budget": sum(r.budget_queries > 0 for r in rs),
            "contradictory_programs": sum(r.contradictory_programs for r in rs),
            "runs_with_contradictory": sum(r.contradictory_programs > 0 for r in rs),
            "left_out_decisions": sum(r.left_out_decisions for r in rs),
            "left_out_boxes": sum(r.left_out_boxes for r in rs),
        }
        if timing:
            d["mean_reasoning_seconds"] = _round(_mean([r.reasoning_seconds for r in rs]), 3)
            d["wall_seconds"] = _round(sum(r.wall_seconds for r in rs), 1)
        return d

    def paired(self, a: int, b: int, metric: str, robots: int | None = None) -> dict:
        """Arenas where level ``b`` has fewer / the same / more ``metric`` than level ``a``, and the sign test.

        Completion time (``sim_time``) is compared on the arenas completed at both levels only."""
        seeds = self.arenas(robots)
        if metric == "sim_time":
            seeds = [s for s in seeds if self.run(s, a).outcome == "complete" and self.run(s, b).outcome == "complete"]
        fewer = same = more = 0
        for s in seeds:
            x, y = getattr(self.run(s, a), metric), getattr(self.run(s, b), metric)
            if y < x:
                fewer += 1
            elif y > x:
                more += 1
            else:
                same += 1
        return {"a": a, "b": b, "metric": metric, "robots": robots, "arenas": len(seeds),
                "fewer": fewer, "same": same, "more": more, "p": float(f"{sign_test(fewer, more):.4g}")}

    def identical(self, a: int, b: int, robots: int | None = None) -> int:
        """Arenas whose runs at levels ``a`` and ``b`` look the same: outcome, steps, decisions, conflicts,
        deliveries (in practice: the same decisions - modelling changed nothing)."""
        def key(r: RunSummary) -> tuple:
            return (r.outcome, r.steps, r.decisions, r.conflicts, r.first_round_conflicts, r.delivered)
        return sum(key(self.run(s, a)) == key(self.run(s, b)) for s in self.arenas(robots))

    def comparisons(self) -> list[tuple[int, int]]:
        return [(a, b) for i, a in enumerate(self.levels) for b in self.levels[i + 1:]]

    def paired_rows(self, groups: Sequence[int | None]) -> list[tuple[int, int, list[tuple[str, list[dict]]]]]:
        """For each pair of levels (a, b): the paired counts (`paired`) of every compared metric, labelled,
        for each robot-count group in ``groups`` (None: all arenas) — what the tables show."""
        return [
            (a, b, [(label, [self.paired(a, b, m, g) for g in groups]) for m, label in PAIRED_METRICS])
            for a, b in self.comparisons()
        ]

    # --- output -----------------------------------------------------------------------------------------
    def to_dict(self, timing: bool = True) -> dict:
        groups = [None] + list(self.robot_counts)
        return {
            "seeds": list(self.seeds),
            "arenas": len(self.arenas()),
            "robot_counts": list(self.robot_counts),
            "levels": list(self.levels),
            "boxes": self.boxes,
            "max_steps": self.max_steps,
            "max_tree_nodes": self.max_tree_nodes,
            "policy": self.policy,
            "by_level": [self.level_stats(lv, g, timing) for g in groups for lv in self.levels],
            "paired": [self.paired(a, b, m, g) for g in groups for a, b in self.comparisons()
                       for m in ("conflicts", "first_round_conflicts", "sim_time")],
            "identical": [{"a": a, "b": b, "robots": g, "arenas": len(self.arenas(g)), "identical": self.identical(a, b, g)}
                          for g in groups for a, b in self.comparisons()],
            "runs": [r.to_dict(timing) for r in self.runs],
        }

    @classmethod
    def from_dict(cls, d: dict) -> "StudyResult":
        """The inverse of :meth:`to_dict` (statistics are recomputed from the runs)."""
        runs = [RunSummary.from_dict(r) for r in d["runs"]]
        return cls(tuple(d["seeds"]), tuple(d["robot_counts"]), tuple(d["levels"]), d["boxes"], d["max_steps"],
                   d["max_tree_nodes"], d["policy"], runs)

    def markdown(self, timing: bool = True, command: str | None = None, svg_link: str | None = None) -> str:
        return _markdown(self, timing, command, svg_link)

    def svg(self, title: str | None = None) -> str:
        return _svg(self, title)


@dataclass
class StudyGrid:
    """Studies of the same seeds, robot counts and levels for every box count × fallback (a study grid).

    ``cells`` holds one :class:`StudyResult` per (box count, fallback), box counts first.  With a single
    cell, `to_dict`, `markdown` and `svg` are that study's own (the output of a one-value study is the
    same as before grids existed)."""

    cells: list[StudyResult]
    boxes: tuple[int, ...]
    fallbacks: tuple[str, ...]  # fallback_name() of each cell's policy, in the order of the cells

    def cell(self, boxes: int, fallback: str) -> StudyResult:
        return self.cells[self.boxes.index(boxes) * len(self.fallbacks) + self.fallbacks.index(fallback)]

    def labelled(self) -> list[tuple[int, str, StudyResult]]:
        return [(b, fb, self.cell(b, fb)) for b in self.boxes for fb in self.fallbacks]

    @property
    def runs(self) -> list[RunSummary]:
        return [r for c in self.cells for r in c.runs]

    def to_dict(self, timing: bool = True) -> dict:
        if len(self.cells) == 1:
            return self.cells[0].to_dict(timing)
        return {"grid": {"boxes": list(self.boxes), "fallback": list(self.fallbacks)},
                "studies": [{"boxes": b, "fallback": fb, **c.to_dict(timing)} for b, fb, c in self.labelled()]}

    @classmethod
    def from_dict(cls, d: dict) -> "StudyGrid":
        if "grid" not in d:
            res = StudyResult.from_dict(d)
            names = [n for n, fb in FALLBACKS.items() if Policy(fallback=fb).describe() == res.policy]
            return cls([res], (res.boxes,), (names[0] if names else res.policy,))
        cells = [StudyResult.from_dict(c) for c in d["studies"]]
        return cls(cells, tuple(d["grid"]["boxes"]), tuple(d["grid"]["fallback"]))

    def markdown(self, timing: bool = True, command: str | None = None, svg_link: str | None = None) -> str:
        if len(self.cells) == 1:
            return self.cells[0].markdown(timing, command, svg_link)
        return _grid_markdown(self, timing, command, svg_link)

    def svg(self, title: str | None = None) -> str:
        if len(self.cells) == 1:
            return self.cells[0].svg(title)
        return _grid_svg(self, title)


def _round(v: float | None, nd: int = 6) -> float | None:
    return None if v is None else round(v, nd)


def robot_counts(spec) -> tuple[int, ...]:
    """``"2-4"``, ``"2,4"``, ``"3"``, an int, a range or a sequence -> sorted distinct robot counts."""
    if isinstance(spec, int):
        out = [spec]
    elif isinstance(spec, str):
        out = []
        for part in spec.split(","):
            part = part.strip()
            lo, sep, hi = part.partition("-")
            try:
                out += list(range(int(lo), int(hi) + 1)) if sep else [int(lo)]
            except ValueError:
                raise ArenaError(f"expected robot counts like 2-4 or 2,3, got {spec!r}", "--robots") from None
    else:
        out = list(spec)
    out = sorted(set(out))
    if not out or out[0] < 1:
        raise ArenaError(f"need at least one robot count >= 1, got {spec!r}", "--robots")
    return tuple(out)


def fallback_name(policy: Policy) -> str:
    """``any``, ``undecided`` or ``idle`` for a policy that differs from the default in its fallback only
    (what ``--fallback`` sets); its description otherwise."""
    for name, fb in FALLBACKS.items():
        if policy == Policy(fallback=fb):
            return name
    return policy.describe()


RunKey = tuple[int, str, int, int]  # (boxes, policy description, seed, level): a run of a study grid


class _Interrupts:
    """Ctrl-C held back while a finished run is recorded, then raised: recorded and counted go together."""

    def __init__(self) -> None:
        self.depth = 0
        self.pending = False

    def handler(self, signum, frame) -> None:
        if self.depth:
            self.pending = True
        else:
            raise KeyboardInterrupt

    def __enter__(self) -> None:
        self.depth += 1

    def __exit__(self, *exc) -> None:
        self.depth -= 1
        if not self.depth and self.pending:
            self.pending = False
            raise KeyboardInterrupt


_INTERRUPTS = _Interrupts()


@contextlib.contextmanager
def _interrupts_held_while_recording():
    """For the study: SIGINT goes through `_INTERRUPTS` (in the main thread; elsewhere no signal comes)."""
    import signal
    import threading

    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield  # another thread, or a caller with its own Ctrl-C handling: left alone
        return
    signal.signal(signal.SIGINT, _INTERRUPTS.handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


class _Collector:
    """Gathers the finished runs of a study, by key, whatever the order they finish in.

    A run reported twice (a task Dask ran again after its worker died) counts once; each new run is
    recorded in the checkpoint as it comes, then counted (``on_progress(done, total)``); ``on_run`` sees
    the runs in the study's own order (held back until the runs before them are in)."""

    def __init__(self, order: list[RunKey], on_run, on_progress, checkpoint: Checkpoint | None) -> None:
        self.order = order
        self.wanted = set(order)
        self.results: dict[RunKey, RunSummary] = {}
        self.on_run = on_run
        self.on_progress = on_progress
        self.checkpoint = checkpoint
        self._next = 0

    def resume(self, key: RunKey, summary: RunSummary) -> None:
        """A run read back from the checkpoint (not recorded again)."""
        if key in self.wanted and key not in self.results:
            self.results[key] = summary

    def start(self) -> None:
        if self.on_progress is not None:
            self.on_progress(len(self.results), len(self.order))
        self._emit()

    def add(self, key: RunKey, summary: RunSummary) -> None:
        if key not in self.wanted:
            raise AssertionError(f"not a run of this study: {key!r}")
        if key in self.results:
            return
        with _INTERRUPTS:  # a run in the checkpoint is a run counted, and the other way round
            if self.checkpoint is not None:
                self.checkpoint.append(key, summary.to_dict())
            self.results[key] = summary
        if self.on_progress is not None:
            self.on_progress(len(self.results), len(self.order))
        self._emit()

    def _emit(self) -> None:
        while self._next < len(self.order) and self.order[self._next] in self.results:
            summary = self.results[self.order[self._next]]
            self._next += 1
            if self.on_run is not None:
                self.on_run(summary, self._next, len(self.order))


def study(
    seeds: Iterable[int],
    robots_range=(2, 3, 4),
    levels: Sequence[int] = (0, 1, 2),
    boxes: int = 10,
    *,
    policy: Policy = Policy(),
    **kw,
) -> StudyResult:
    """Run the random arena of every seed at every level; see the module docstring.

    ``robots_range`` is anything :func:`robot_counts` accepts (e.g. ``"2-4"``, ``(2, 3, 4)``, ``range(2, 5)``).
    The other keywords are those of :func:`study_grid`.
    """
    return study_grid(seeds, robots_range, levels, (boxes,), (policy,), **kw).cells[0]


def study_grid(
    seeds: Iterable[int],
    robots_range=(2, 3, 4),
    levels: Sequence[int] = (0, 1, 2),
    boxes: Sequence[int] | int = (10,),
    policies: Sequence[Policy] | Policy = (Policy(),),
    *,
    max_steps: int = 20000,
    max_tree_nodes: int = 50_000,
    criterion: str = "specificity",
    rules_dir: str | None = None,
    engine_factory: Callable[[], object] | None = None,
    on_run: Callable[[RunSummary, int, int], None] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    checkpoint: str | os.PathLike | None = None,
    on_checkpoint: Callable[[Checkpoint], None] | None = None,
) -> "StudyGrid":
    """A study for every box count in ``boxes`` and every policy in ``policies`` (the same seeds, robot
    counts and levels in each): a :class:`StudyGrid`, whose cells are :class:`StudyResult`\\ s.

    ``engine_factory`` builds a fresh engine per run (default: the DeLP engine on the paper's rules).
    ``on_run(summary, done, total)`` is called after each run, in the order of the runs (boxes, policy,
    seed, level); ``on_progress(done, total)`` as each run finishes, in whatever order they finish (and
    once before the first, with the runs read back from the checkpoint).
    ``jobs`` > 1 spreads the runs over that many local worker processes; ``scheduler`` (``tcp://HOST:PORT``)
    submits each run as a task to that Dask cluster (`delp.arena.cluster`; needs ``distributed``).  Both
    need the default engine.  Each run is independent and deterministic, so the result is the same however
    the runs are spread, but for its wall-clock fields.
    ``checkpoint``: a file every finished run is appended to as it finishes (`delp.arena.checkpoint`); the
    runs it holds already are not run again (``on_checkpoint(checkpoint)`` is called once it is read).
    Ctrl-C raises :class:`StudyInterrupted`.
    """
    seeds = tuple(seeds)
    counts = robot_counts(robots_range)
    levels = tuple(levels)
    box_counts = (boxes,) if isinstance(boxes, int) else tuple(boxes)
    pols = (policies,) if isinstance(policies, Policy) else tuple(policies)
    if not levels or any(lv < 0 for lv in levels) or len(set(levels)) != len(levels):
        raise ArenaError(f"need distinct levels >= 0, got {levels!r}", "--levels")
    if not box_counts or any(b < 0 for b in box_counts) or len(set(box_counts)) != len(box_counts):
        raise ArenaError(f"need distinct box counts >= 0, got {box_counts!r}", "--boxes")
    if not pols or len({p.describe() for p in pols}) != len(pols):
        raise ArenaError("need distinct fallbacks (policies)", "--fallback")
    if len(set(seeds)) != len(seeds):
        raise ArenaError("seeds must be distinct", "--seed0")
    if jobs < 1:
        raise ArenaError(f"need at least one job, got {jobs}", "--jobs")
    if jobs > 1 and scheduler is not None:
        raise ArenaError("give either --jobs (local worker processes) or --scheduler (a Dask cluster), not both",
                         "--jobs")
    if (jobs > 1 or scheduler is not None) and engine_factory is not None:
        what = "--scheduler" if scheduler is not None else "--jobs"
        raise ArenaError(f"worker processes use the default engine: leave engine_factory out with {what}", what)
    rdir = find_rules_dir(rules_dir, need_modelling=any(lv > 0 for lv in levels)) if engine_factory is None else None
    cells = [StudyResult(seeds, counts, levels, b, max_steps, max_tree_nodes, p.describe()) for b in box_counts for p in pols]
    grid = StudyGrid(cells, box_counts, tuple(fallback_name(p) for p in pols))
    tasks: list[tuple[RunKey, tuple]] = [
        ((b, p.describe(), seed, level),
         (seed, cells[0].robots_of(seed), level, b, max_steps, max_tree_nodes, p, criterion, rules_dir,
          None if rdir is None else str(rdir)))
        for b in box_counts for p in pols for seed in seeds for level in levels
    ]
    rules: dict[str, str] | None = None
    if rdir is not None and (jobs > 1 or scheduler is not None or checkpoint is not None):
        # read the rules once here: a bad rules file is reported as it is, before any worker starts
        DelpEngine(rdir, criterion=criterion, max_tree_nodes=max_tree_nodes)
        rules = _rules_texts(rdir)
    params = {
        "seeds": list(seeds), "robot_counts": list(counts), "levels": list(levels), "boxes": list(box_counts),
        "policies": [p.describe() for p in pols], "max_steps": max_steps, "max_tree_nodes": max_tree_nodes,
        "criterion": criterion, "rules": "custom engine" if rules is None else _rules_digest(rules),
    }
    on_cluster: Callable[..., None] | None = None
    if scheduler is not None:
        try:
            from .cluster import run_on_cluster as on_cluster  # imports distributed: only when asked for
        except ImportError as e:
            raise ArenaError(f"a Dask cluster needs the 'distributed' package ({e}); install delp[dask] "
                             "(pip install 'delp[dask]')", "--scheduler") from None
    ckpt = Checkpoint(checkpoint, params) if checkpoint is not None else None
    if ckpt is not None and on_checkpoint is not None:
        on_checkpoint(ckpt)
    try:
        collector = _Collector([k for k, _ in tasks], on_run, on_progress, ckpt)
        if ckpt is not None:
            for key, d in ckpt.done.items():
                collector.resume(key, RunSummary.from_dict(d))
        todo = [(k, a) for k, a in tasks if k not in collector.results]
        try:
            with _interrupts_held_while_recording():
                collector.start()
                if not todo:
                    pass
                elif on_cluster is not None:
                    digest = hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()[:16]
                    on_cluster(scheduler, todo, rules, collector.add, prefix=f"delp-arena-run-{digest}")
                elif jobs == 1:
                    for key, args in todo:
                        collector.add(key, _run_one(*args, engine_factory=engine_factory))
                else:
                    _run_pool(todo, jobs, collector.add)
        except KeyboardInterrupt:
            raise StudyInterrupted(len(collector.results), len(tasks), checkpoint) from None
    finally:
        if ckpt is not None:
            ckpt.close()
    by_cell = {(c.boxes, c.policy): c for c in cells}
    for key, _ in tasks:
        by_cell[(key[0], key[1])].runs.append(collector.results[key])
    return grid


def _rules_texts(rdir: str | os.PathLike) -> dict[str, str]:
    """The rules files of ``rdir`` (already read by the engine once, so they are readable UTF-8 text)."""
    out = {}
    for name in (RULES_FILE, MODELLING_FILE):
        p = Path(rdir) / name
        if p.is_file():
            out[name] = p.read_text(encoding="utf-8")
    return out


def _rules_digest(rules: dict[str, str]) -> str:
    h = hashlib.sha256()
    for name in sorted(rules):
        h.update(name.encode() + b"\0" + rules[name].encode("utf-8") + b"\0")
    return "sha256:" + h.hexdigest()


_SHIPPED_RULES: dict[str, str] = {}


def _rules_dir_for(rules: dict[str, str]) -> str:
    """On a worker: a directory holding ``rules`` (written once per worker process, removed at its exit)."""
    digest = _rules_digest(rules)
    d = _SHIPPED_RULES.get(digest)
    if d is None or not os.path.isdir(d):
        import atexit
        import shutil
        import tempfile

        d = tempfile.mkdtemp(prefix="delp-rules-")
        for name, text in rules.items():
            Path(d, name).write_text(text, encoding="utf-8")
        atexit.register(shutil.rmtree, d, True)
        _SHIPPED_RULES[digest] = d
    return d


def _run_shipped(args: tuple, rules: dict[str, str] | None) -> RunSummary:
    """`_run_one` on a worker of a cluster, with the rules sent along (the worker may be another machine)."""
    if rules is not None:
        args = args[:-1] + (_rules_dir_for(rules),)
    return _run_one(*args)


def _ignore_sigint() -> None:
    """In a local worker process: Ctrl-C is the study's to handle (it stops the workers itself)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_pool(todo: list[tuple[RunKey, tuple]], jobs: int, add: Callable[[RunKey, RunSummary], None]) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # "spawn": workers start from a fresh interpreter (no state of the caller's is forked into them)
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(todo)), mp_context=multiprocessing.get_context("spawn"),
                               initializer=_ignore_sigint)
    try:
        futures = {pool.submit(_run_task, args): key for key, args in todo}
        for fut in as_completed(futures):
            add(futures[fut], fut.result())
    except BaseException:
        # Ctrl-C, or a run that failed: stop the other runs now rather than when they finish
        for p in list(getattr(pool, "_processes", {}).values()):
            p.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_task(task: tuple) -> RunSummary:
    """`_run_one` in a worker process."""
    return _run_one(*task)


def _run_one(seed: int, robots: int, level: int, boxes: int, max_steps: int, max_tree_nodes: int, policy: Policy,
             criterion: str, rules_dir: str | None, rdir: str | None, *, engine_factory=None) -> RunSummary:
    """One run of the study: the random arena of ``seed`` with ``robots`` robots, every robot at ``level``."""
    sc = random_scenario(boxes, robots, seed)
    if engine_factory is not None:
        inner = engine_factory()
    else:
        assert rdir is not None  # the caller found the rules directory (`run_study`)
        inner = DelpEngine(rdir, criterion, max_tree_nodes=max_tree_nodes)
    engine = CountingEngine(inner)
    decider = Decider(engine, policy)
    config = SimConfig(modelling_level=level, seed=seed, max_steps=max_steps, policy=policy,
                       criterion=criterion, rules_dir=rules_dir, max_tree_nodes=max_tree_nodes)
    t0 = time.perf_counter()
    r = run(sc, config, decider=decider)
    wall = time.perf_counter() - t0
    left = [d for d in r.decisions if d.decision.dropped]
    return RunSummary(
        seed=seed, robots=len(r.initial.robots), level=level, outcome=r.outcome, steps=r.steps,
        sim_time=round(r.sim_time, 6), delivered=sum(r.delivered_by_size().values()),
        boxes=len(r.initial.boxes), store_full=any("store" in n for n in r.notes),
        conflicts=r.conflicts,
        first_round_conflicts=sum(1 for d in r.decisions if d.step == 0 and d.conflict_with is not None),
        decisions=len(r.decisions), engine_calls=r.engine_calls, queries=engine.queries,
        budget_queries=engine.budget, contradictory_programs=engine.contradictory,
        left_out_decisions=len(left), left_out_boxes=sum(len(d.decision.dropped) for d in left),
        notes=tuple(r.notes), reasoning_seconds=r.reasoning_seconds, wall_seconds=wall,
    )


# --- markdown ---------------------------------------------------------------------------------------
def _fmt(v, nd: int = 1) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def _p(p: float) -> str:
    return f"{p:.2g}" if p < 0.001 else f"{p:.3f}"


def _markdown(res: StudyResult, timing: bool, command: str | None, svg_link: str | None) -> str:
    n = len(res.arenas())
    counts = res.robot_counts
    per = ", ".join(f"{len(res.arenas(k))} with {k}" for k in counts)
    lines = [
        f"{n} random arenas ({res.boxes} boxes; {per} robots; seeds {res.seeds[0]}–{res.seeds[-1]}), each run at "
        f"level{'s' if len(res.levels) > 1 else ''} {', '.join(map(str, res.levels))} (every robot at that level); "
        f"step bound {res.max_steps}, engine budget {res.max_tree_nodes} tree nodes per query, policy: {res.policy}.",
        "",
    ]
    if command:
        lines += ["```", command, "```", ""]
    if svg_link:
        lines += [f"![{escape(svg_link)}]({svg_link})", ""]
    common = len(res.common_complete())
    lines += [
        f"Times are simulated seconds over the {common} arenas completed at every level (paired).  Conflicts: "
        "decisions for a box another robot is already heading for; *first round*: among the decisions of step 0, "
        "when all robots decide on the same frame (the paper's Example 3).",
        "",
    ]
    head = ["level", "complete", "stalled (store full)", "step bound", "median time", "mean time", "conflicts",
            "per run", "first round (runs)", "conflicts / decision", "decisions", "budget-exceeded queries (runs)",
            "Π contradictory (runs)", "modelled boxes left out"]
    if timing:
        head += ["mean reasoning s *(wall clock)*"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for lv in res.levels:
        s = res.level_stats(lv, None, timing)
        row = [str(lv), f"{s['complete']}/{s['runs']}", f"{s['stalled']} ({s['stalled_store_full']})", str(s["step_bound"]),
               _fmt(s["median_time"]), _fmt(s["mean_time"]), str(s["conflicts"]), _fmt(s["mean_conflicts"], 2),
               f"{s['first_round_conflicts']} ({s['runs_with_first_round_conflict']})", _fmt(s["conflicts_per_decision"], 3),
               str(s["decisions"]), f"{s['budget_queries']} ({s['runs_with_budget']})",
               f"{s['contradictory_programs']} ({s['runs_with_contradictory']})", str(s["left_out_boxes"])]
        if timing:
            row.append(_fmt(s["mean_reasoning_seconds"], 2))
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "By number of robots:", ""]
    head = ["robots", "level", "complete", "stalled", "median time", "mean time", "conflicts / run",
            "first-round / run", "decisions / run", "budget-exceeded queries", "Π contradictory"]
    if timing:
        head += ["mean reasoning s *(wall clock)*"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for k in counts:
        for lv in res.levels:
            s = res.level_stats(lv, k, timing)
            runs = s["runs"] or 1
            row = [str(k), str(lv), f"{s['complete']}/{s['runs']}", str(s["stalled"]),
                   _fmt(s["median_time"]) + f" (n={s['common_complete']})", _fmt(s["mean_time"]),
                   _fmt(s["mean_conflicts"], 2), _fmt(s["first_round_conflicts"] / runs, 2),
                   _fmt(s["mean_decisions"], 1), str(s["budget_queries"]), str(s["contradictory_programs"])]
            if timing:
                row.append(_fmt(s["mean_reasoning_seconds"], 2))
            lines.append("| " + " | ".join(row) + " |")
    lines += ["", "Paired comparisons, level a → level b on the same arenas: arenas where b has fewer / the same / "
              "more (conflicts) or is faster / the same / slower (completion time, arenas completed at both levels "
              "only), and the two-sided sign test p (ties left out):", ""]
    groups = [None] + list(counts)
    head = ["a → b", "metric"] + ["all arenas" if g is None else f"{g} robots" for g in groups]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for a, b, metrics in res.paired_rows(groups):
        for label, per_group in metrics:
            cells = [f"{c['fewer']} / {c['same']} / {c['more']} (p {_p(c['p'])})" for c in per_group]
            lines.append(f"| {a} → {b} | {label} | " + " | ".join(cells) + " |")
        lines.append(f"| {a} → {b} | identical runs (same outcome, steps, decisions, conflicts) | "
                     + " | ".join(f"{res.identical(a, b, g)} of {len(res.arenas(g))}" for g in groups) + " |")
    return "\n".join(lines) + "\n"


# --- SVG --------------------------------------------------------------------------------------------
def _f(v: float) -> str:
    s = f"{v:.2f}"
    return s.rstrip("0").rstrip(".") if "." in s else s


def _nice(v: float) -> tuple[float, float]:
    """A round axis maximum >= v and its tick step (at most 5 ticks above 0)."""
    if v <= 0:
        return 1.0, 0.2
    e = 10 ** math.floor(math.log10(v))
    for m in (0.1, 0.2, 0.25, 0.5, 1, 2, 2.5, 5, 10):
        step = m * e
        k = math.ceil(v / step - 1e-9)
        if k <= 5:
            return k * step, step
    return 10 * e, 2 * e  # pragma: no cover


def _text(x: float, y: float, s: str, size: int = 11, anchor: str = "start", weight: str = "normal",
          fill: str = "black") -> str:
    return (f'<text x="{_f(x)}" y="{_f(y)}" font-family="sans-serif" font-size="{size}" text-anchor="{anchor}" '
            f'font-weight="{weight}" fill="{fill}">{escape(s)}</text>')


def _bars(out: list[str], x0: float, y0: float, w: float, h: float, title: str, groups: list[str],
          values: list[list[float | None]], levels: Sequence[int], nd: int = 1) -> None:
    """A grouped bar chart: one group per label, one bar per level."""
    out.append(_text(x0, y0 - 12, title, 13, weight="bold"))
    vmax = max([v for g in values for v in g if v is not None] + [0.0])
    top, step = _nice(vmax * 1.08 if vmax else 1.0)
    left, bottom = x0 + 36, y0 + h - 22
    ph = h - 30
    pw = w - 44

    def Y(v: float) -> float:
        return bottom - v / top * ph

    for i in range(round(top / step) + 1):
        k = i * step
        out.append(f'<line x1="{_f(left)}" y1="{_f(Y(k))}" x2="{_f(left + pw)}" y2="{_f(Y(k))}" stroke="#e0e0e0" stroke-width="0.7"/>')
        out.append(_text(left - 4, Y(k) + 4, f"{k:g}", 10, "end", fill="#444"))
    out.append(f'<line x1="{_f(left)}" y1="{_f(bottom)}" x2="{_f(left + pw)}" y2="{_f(bottom)}" stroke="black" stroke-width="1"/>')
    out.append(f'<line x1="{_f(left)}" y1="{_f(bottom)}" x2="{_f(left)}" y2="{_f(bottom - ph)}" stroke="black" stroke-width="1"/>')
    gw = pw / max(1, len(groups))
    bw = gw * 0.8 / max(1, len(levels))
    for gi, (label, vals) in enumerate(zip(groups, values)):
        gx = left + gi * gw + gw * 0.1
        for li, v in enumerate(vals):
            bx = gx + li * bw
            colour = LEVEL_COLOURS[li % len(LEVEL_COLOURS)]
            if v is None:
                out.append(_text(bx + bw / 2, bottom - 3, "–", 10, "middle"))
                continue
            out.append(f'<rect x="{_f(bx + 1)}" y="{_f(Y(v))}" width="{_f(bw - 2)}" height="{_f(bottom - Y(v))}" '
                       f'fill="{colour}"><title>level {levels[li]}, {escape(label)}: {v:.{nd}f}</title></rect>')
            out.append(_text(bx + bw / 2, Y(v) - 3, f"{v:.{nd}f}", 9, "middle", fill="#333"))
        out.append(_text(left + gi * gw + gw / 2, bottom + 15, label, 11, "middle"))


def _svg(res: StudyResult, title: str | None) -> str:
    W, H = 950.0, 720.0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(W)}" height="{_f(H)}" viewBox="0 0 {_f(W)} {_f(H)}">']
    n = len(res.arenas())
    title = title or (f"Modelling the other robots: {n} random arenas, {res.boxes} boxes, "
                      f"{'–'.join(map(str, (res.robot_counts[0], res.robot_counts[-1])))} robots, "
                      f"levels {', '.join(map(str, res.levels))} (paired)")
    out.append(f"<title>{escape(title)}</title>")
    out.append(f'<rect x="0" y="0" width="{_f(W)}" height="{_f(H)}" fill="white"/>')
    out.append(_text(20, 26, title, 15, weight="bold"))
    # legend
    lx = 20.0
    for li, lv in enumerate(res.levels):
        out.append(f'<rect x="{_f(lx)}" y="38" width="14" height="14" fill="{LEVEL_COLOURS[li % len(LEVEL_COLOURS)]}"/>')
        label = f"level {lv}" + (" (no modelling)" if lv == 0 else "")
        out.append(_text(lx + 19, 50, label, 12))
        lx += 30 + 7 * len(label)
    groups = [None] + list(res.robot_counts)
    labels = ["all"] + [f"{k} robots" for k in res.robot_counts]
    stats = {(lv, g): res.level_stats(lv, g, timing=False) for lv in res.levels for g in groups}
    _bars(out, 20, 90, 430, 250, "Conflicts per run (mean)", labels,
          [[stats[(lv, g)]["mean_conflicts"] for lv in res.levels] for g in groups], res.levels, 2)

    def first(lv, g):
        s = stats[(lv, g)]
        return s["first_round_conflicts"] / s["runs"] if s["runs"] else None

    _bars(out, 500, 90, 430, 250, "First-round conflicts per run (mean, decisions of step 0)", labels,
          [[first(lv, g) for lv in res.levels] for g in groups], res.levels, 2)
    _bars(out, 20, 390, 430, 250, "Completion time, s (median; arenas complete at all levels)",
          [f"{lab} (n={stats[(res.levels[0], g)]['common_complete']})" for lab, g in zip(labels, groups)],
          [[stats[(lv, g)]["median_time"] for lv in res.levels] for g in groups], res.levels, 1)
    # paired panel: against the first level, stacked horizontal bars fewer / same / more
    x0, y0, w = 500.0, 390.0, 430.0
    base = res.levels[0]
    out.append(_text(x0, y0 - 12, f"Paired, against level {base}: arenas with fewer / same / more", 13, weight="bold"))
    rows = [(b, m) for b in res.levels[1:] for m in ("conflicts", "first_round_conflicts", "sim_time")]
    names = {"conflicts": "conflicts", "first_round_conflicts": "first round", "sim_time": "time"}
    colours = (("fewer", "#2ca02c"), ("same", "#cfcfcf"), ("more", "#d62728"))
    bar_left, bar_w, rh = x0 + 120, w - 130, 24.0
    for i, (b, m) in enumerate(rows):
        c = res.paired(base, b, m)
        y = y0 + 4 + i * (rh + 8) + (i // 3) * 8
        out.append(_text(x0, y + 10, f"level {b}, {names[m]}", 11))
        out.append(_text(x0, y + 22, f"p = {_p(c['p'])} (n={c['arenas']})", 10, fill="#444"))
        total = c["arenas"] or 1
        x = bar_left
        for key, col in colours:
            v = c[key]
            ww = bar_w * v / total
            if ww > 0:
                out.append(f'<rect x="{_f(x)}" y="{_f(y)}" width="{_f(ww)}" height="{_f(rh)}" fill="{col}" stroke="white" '
                           f'stroke-width="0.5"><title>{key}: {v}</title></rect>')
                if ww >= 18:
                    out.append(_text(x + ww / 2, y + rh / 2 + 4, str(v), 10, "middle", fill="black" if key == "same" else "white"))
            x += ww
    ly = y0 + 4 + len(rows) * (rh + 8) + (len(rows) // 3) * 8
    lx = bar_left
    for key, col in colours:
        out.append(f'<rect x="{_f(lx)}" y="{_f(ly)}" width="12" height="12" fill="{col}"/>')
        out.append(_text(lx + 16, ly + 10, {"fewer": "fewer / faster", "same": "same", "more": "more / slower"}[key], 10))
        lx += 110
    done = "; ".join(f"level {lv}: {stats[(lv, None)]['complete']}/{stats[(lv, None)]['runs']} complete, "
                     f"{stats[(lv, None)]['stalled']} stalled, {stats[(lv, None)]['step_bound']} step bound" for lv in res.levels)
    out.append(_text(20, H - 30, done, 10, fill="#444"))
    out.append(_text(20, H - 14, f"seeds {res.seeds[0]}–{res.seeds[-1]}; step bound {res.max_steps}; engine budget "
                     f"{res.max_tree_nodes} nodes/query; conflict = a decision for a box another robot is already heading for",
                     10, fill="#444"))
    out.append("</svg>")
    return "\n".join(out) + "\n"


# --- a study grid: the summary table, then every study's own tables; the pictures side by side -------
def _grid_markdown(grid: StudyGrid, timing: bool, command: str | None, svg_link: str | None) -> str:
    first = grid.cells[0]
    n = len(first.seeds)
    per = ", ".join(map(str, first.robot_counts))
    lines = [
        f"A study grid: {len(grid.boxes)} box count{'s' if len(grid.boxes) > 1 else ''} "
        f"({', '.join(map(str, grid.boxes))}) × {len(grid.fallbacks)} fallback{'s' if len(grid.fallbacks) > 1 else ''} "
        f"({', '.join(grid.fallbacks)}), {len(grid.cells)} studies of the same {n} seeds "
        f"({first.seeds[0]}–{first.seeds[-1]}; {per} robots), each arena run at "
        f"level{'s' if len(first.levels) > 1 else ''} {', '.join(map(str, first.levels))} (every robot at that level); "
        f"step bound {first.max_steps}, engine budget {first.max_tree_nodes} tree nodes per query.",
        "",
    ]
    if command:
        lines += ["```", command, "```", ""]
    if svg_link:
        lines += [f"![{escape(svg_link)}]({svg_link})", ""]
    lines += ["Every study, by level (times: simulated seconds over the arenas of that study completed at every "
              "level, n):", ""]
    head = ["boxes", "fallback", "level", "complete", "stalled (store full)", "step bound", "median time (n)",
            "mean time", "conflicts / run", "first-round / run", "decisions / run", "budget-exceeded queries (runs)",
            "Π contradictory (runs)"]
    if timing:
        head += ["mean reasoning s *(wall clock)*"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for b, fb, c in grid.labelled():
        for lv in c.levels:
            s = c.level_stats(lv, None, timing)
            runs = s["runs"] or 1
            row = [str(b), fb, str(lv), f"{s['complete']}/{s['runs']}", f"{s['stalled']} ({s['stalled_store_full']})",
                   str(s["step_bound"]), _fmt(s["median_time"]) + f" (n={s['common_complete']})", _fmt(s["mean_time"]),
                   _fmt(s["mean_conflicts"], 2), _fmt(s["first_round_conflicts"] / runs, 2),
                   _fmt(s["mean_decisions"], 1), f"{s['budget_queries']} ({s['runs_with_budget']})",
                   f"{s['contradictory_programs']} ({s['runs_with_contradictory']})"]
            if timing:
                row.append(_fmt(s["mean_reasoning_seconds"], 2))
            lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    for b, fb, c in grid.labelled():
        lines += [f"### {b} boxes, fallback {fb}", "", c.markdown(timing)]
    return "\n".join(lines)


def _grid_svg(grid: StudyGrid, title: str | None) -> str:
    """Every study's picture (`_svg`), one row per box count, one column per fallback."""
    W, H, top = 950.0, 720.0, 40.0
    cols, rows = len(grid.fallbacks), len(grid.boxes)
    tw, th = W * cols, top + H * rows
    first = grid.cells[0]
    title = title or (f"Modelling the other robots: a study grid of {len(first.seeds)} random arenas, boxes "
                      f"{', '.join(map(str, grid.boxes))} × fallback {', '.join(grid.fallbacks)}, "
                      f"levels {', '.join(map(str, first.levels))} (paired)")
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(tw)}" height="{_f(th)}" viewBox="0 0 {_f(tw)} {_f(th)}">',
           f"<title>{escape(title)}</title>",
           f'<rect x="0" y="0" width="{_f(tw)}" height="{_f(th)}" fill="white"/>',
           _text(20, 26, title, 16, weight="bold")]
    for i, b in enumerate(grid.boxes):
        for j, fb in enumerate(grid.fallbacks):
            c = grid.cell(b, fb)
            n = len(c.arenas())
            sub = c.svg(f"{b} boxes, fallback {fb}: {n} arenas, "
                        f"{'–'.join(map(str, (c.robot_counts[0], c.robot_counts[-1])))} robots, "
                        f"levels {', '.join(map(str, c.levels))}").splitlines()
            # the study's own picture, nested: its outer <svg> placed at its cell of the grid
            sub[0] = f'<svg x="{_f(j * W)}" y="{_f(top + i * H)}" width="{_f(W)}" height="{_f(H)}" viewBox="0 0 {_f(W)} {_f(H)}">'
            out += sub
    out.append("</svg>")
    return "\n".join(out) + "\n"
