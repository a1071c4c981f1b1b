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

import math
import statistics
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Iterable, Sequence
from xml.sax.saxutils import escape

from .decide import Decider, DelpEngine, InconsistentProgram, Policy, find_rules_dir
from .errors import ArenaError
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
        runs = [RunSummary(**{**r, "notes": tuple(r.get("notes", ()))}) for r in d["runs"]]
        return cls(tuple(d["seeds"]), tuple(d["robot_counts"]), tuple(d["levels"]), d["boxes"], d["max_steps"],
                   d["max_tree_nodes"], d["policy"], runs)

    def markdown(self, timing: bool = True, command: str | None = None, svg_link: str | None = None) -> str:
        return _markdown(self, timing, command, svg_link)

    def svg(self, title: str | None = None) -> str:
        return _svg(self, title)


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


def study(
    seeds: Iterable[int],
    robots_range=(2, 3, 4),
    levels: Sequence[int] = (0, 1, 2),
    boxes: int = 10,
    *,
    max_steps: int = 20000,
    max_tree_nodes: int = 50_000,
    policy: Policy = Policy(),
    criterion: str = "specificity",
    rules_dir: str | None = None,
    engine_factory: Callable[[], object] | None = None,
    on_run: Callable[[RunSummary, int, int], None] | None = None,
    jobs: int = 1,
) -> StudyResult:
    """Run the random arena of every seed at every level; see the module docstring.

    ``robots_range`` is anything :func:`robot_counts` accepts (e.g. ``"2-4"``, ``(2, 3, 4)``, ``range(2, 5)``).
    ``engine_factory`` builds a fresh engine per run (default: the DeLP engine on the paper's rules);
    ``on_run(summary, done, total)`` is called after each run (progress), in the order of the runs.
    ``jobs`` > 1 spreads the runs over that many worker processes (the default engine only); each run is
    independent and deterministic, so the result is the same but for its wall-clock fields.
    """
    seeds = tuple(seeds)
    counts = robot_counts(robots_range)
    levels = tuple(levels)
    if not levels or any(lv < 0 for lv in levels) or len(set(levels)) != len(levels):
        raise ArenaError(f"need distinct levels >= 0, got {levels!r}", "--levels")
    if len(set(seeds)) != len(seeds):
        raise ArenaError("seeds must be distinct", "--seed0")
    if jobs < 1:
        raise ArenaError(f"need at least one job, got {jobs}", "--jobs")
    if jobs > 1 and engine_factory is not None:
        raise ArenaError("worker processes use the default engine: leave engine_factory out with jobs > 1", "--jobs")
    rdir = find_rules_dir(rules_dir, need_modelling=any(lv > 0 for lv in levels)) if engine_factory is None else None
    result = StudyResult(seeds, counts, levels, boxes, max_steps, max_tree_nodes, policy.describe())
    tasks = [(seed, result.robots_of(seed), level, boxes, max_steps, max_tree_nodes, policy, criterion, rules_dir,
              None if rdir is None else str(rdir)) for seed in seeds for level in levels]
    if jobs == 1:
        summaries: Iterable[RunSummary] = (_run_one(*t, engine_factory=engine_factory) for t in tasks)
        return _collect(result, summaries, on_run, len(tasks))
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if rdir is not None:  # read the rules once here: a bad rules file is reported as it is, before any worker starts
        from .decide import DelpEngine

        DelpEngine(rdir, criterion=criterion, max_tree_nodes=max_tree_nodes)

    # "spawn": workers start from a fresh interpreter (no state of the caller's is forked into them)
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)) or 1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return _collect(result, pool.map(_run_task, tasks), on_run, len(tasks))


def _collect(result: StudyResult, summaries: Iterable[RunSummary], on_run, total: int) -> StudyResult:
    for summary in summaries:
        result.runs.append(summary)
        if on_run is not None:
            on_run(summary, len(result.runs), total)
    return result


def _run_task(task: tuple) -> RunSummary:
    """`_run_one` in a worker process."""
    return _run_one(*task)


def _run_one(seed: int, robots: int, level: int, boxes: int, max_steps: int, max_tree_nodes: int, policy: Policy,
             criterion: str, rules_dir: str | None, rdir: str | None, engine_factory=None) -> RunSummary:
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
