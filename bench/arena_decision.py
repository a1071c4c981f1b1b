"""The arena's decision for one robot, timed: all choose(X) queries of khep1 with 4 robots, at modelling
levels 0 and 1 (level 1 includes the level-0 decisions of the three robots it models).

64 boxes do not fit physically in the 100 x 100 arena with a robot's clearance between them, so the
perception is synthetic: seeded random sizes (small/medium/big), and for every box against every robot
and the store a distance drawn uniformly in [0, 100] cm, read through the arena's default near/far
thresholds (near < 25, far > 35, nothing in between) — the same facts a camera would give.
"""

from __future__ import annotations

import json
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

from delp.arena.decide import Decider, DelpEngine, find_rules_dir
from delp.arena.perception import Perception, Thresholds


def synthetic_perception(boxes: int, robots: int = 4, seed: int = 1) -> Perception:
    rnd = random.Random(seed)
    th = Thresholds()
    rs = tuple(f"khep{i + 1}" for i in range(robots))
    bs = tuple(f"box{i + 1}" for i in range(boxes))
    facts = [f"robot({r})" for r in rs]
    dist = []
    for b in bs:
        facts.append(f"box({b})")
        facts.append(f"{rnd.choice(['small', 'medium', 'big'])}({b})")
        for o in rs + ("store",):
            d = rnd.uniform(0, 100)
            dist.append((b, o, d))
            band = th.band(d) if hasattr(th, "band") else ("near" if d < 25 else "far" if d > 35 else None)
            if band:
                facts.append(f"{band}({b}, {o})")
    return Perception(rs, bs, tuple(sorted(facts)), tuple(dist))


def decision_time(boxes: int, robots: int = 4, level: int = 1, seed: int = 1, max_tree_nodes: int = 10_000_000,
                  stats: bool = False):
    """Seconds for khep1's decision, the decision, and (with ``stats``) the engine's statistics summed over
    the programs of the decision (`DelpEngine.stats`; collecting them costs a little time)."""
    per = synthetic_perception(boxes, robots, seed)
    engine = DelpEngine(find_rules_dir(None, need_modelling=True), max_tree_nodes=max_tree_nodes, collect_stats=stats)
    decider = Decider(engine)
    t = time.perf_counter()
    d = decider.decide(per, per.robots[0], level)
    return time.perf_counter() - t, d, engine.stats


def peak_rss_mib() -> float:
    """This process's peak resident memory in MiB: VmHWM where /proc has it (Linux), else ru_maxrss —
    which Linux carries over from the parent across fork and exec, so that a child of a large benchmark
    process would report the parent's peak."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    import resource

    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / (1024 * 1024) if sys.platform == "darwin" else rss / 1024  # bytes on macOS, KiB elsewhere


def _in_fresh_process(n: int, level: int, budget: int, stats: bool = False) -> tuple[float, int, str | None, float, dict]:
    """One decision in a new interpreter, so that no earlier benchmark's heap or caches weigh on it: its
    seconds, queries over budget, chosen box, the interpreter's peak resident memory (MiB) and the
    engine's statistics (with ``stats``)."""
    code = (
        "import json, sys; sys.path.insert(0, %r); import arena_decision as a; "
        "s, d, st = a.decision_time(%d, level=%d, max_tree_nodes=%d, stats=%r); "
        "rss = a.peak_rss_mib(); "
        "print(json.dumps([s, sum(1 for _, x in d.answers if x == 'BUDGET'), d.chosen, rss, st]))"
    ) % (str(Path(__file__).resolve().parent), n, level, budget, stats)
    # -P: the installed delp (the parent's build), never a source tree in the working directory
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, check=True).stdout
    s, over, chosen, rss, st = json.loads(out.strip().splitlines()[-1])
    return s, over, chosen, rss, st


def report(cases=((16, 0), (32, 0), (64, 0), (128, 0), (8, 1), (16, 1), (32, 1), (64, 1), (128, 1)), budget: int = 2_000_000,
           repeat: int = 3) -> list[str]:
    out = [
        "## The arena's decision for one robot",
        "",
        "One robot's whole decision (every choose(X) query; at level 1 also the level-0 decisions of the "
        "three robots it models), 4 robots, synthetic perception (seed 1; bench/arena_decision.py). "
        f"Tree-node budget {budget:,} per query; *over budget* counts the queries that exceeded it "
        "(recorded as BUDGET by the arena, never answered; docs/semantics.md, *Alike defeaters, and certificates*, "
        "shows the trees that exceeded it before certificates). Each decision runs in a fresh interpreter, "
        f"{repeat} times: *seconds* is the median, *peak RSS* the largest resident memory of those interpreters "
        "(the interpreter and its imports included). The other columns come from one more run that collects "
        "the engine's statistics (`DelpEngine(collect_stats=True)`), summed over the decision's programs: "
        "*programs* answered (and rejected as contradictory: the arena then drops a modelled box, "
        "arena/decide.py); the seconds spent parsing their facts, loading (the check that Π is "
        "non-contradictory), grounding on demand, in the rest of the queries, and freeing the reasoner (by "
        "reference counting); the `choose` statuses "
        "*searched* and *read off* by symmetry (`Reasoner.status`); ground rules, arguments built, tree nodes "
        "visited and specificity comparisons.",
        "",
        "| boxes | level | seconds | programs | parse | load | ground | queries | free | searched | read off | ground rules "
        "| arguments | nodes | cmp | peak RSS MiB | over budget | chosen |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    times: dict[int, list[tuple[int, float]]] = {}
    counts: dict[int, list[tuple[int, dict]]] = {}
    for n, lv in cases:
        runs = [_in_fresh_process(n, lv, budget) for _ in range(repeat)]
        *_, st = stats_run = _in_fresh_process(n, lv, budget, stats=True)
        # the decision itself is deterministic
        assert len({(r[1], r[2]) for r in runs + [stats_run]}) == 1, runs + [stats_run]
        _, over, chosen, _, _ = runs[0]
        s = statistics.median(r[0] for r in runs)
        rss = max(r[3] for r in runs)
        progs = f"{st['programs']}" + (f" (+{st['contradictory_programs']})" if st.get("contradictory_programs") else "")
        out.append(
            f"| {n} | {lv} | {s:.2f} | {progs} | {st['parse_seconds']:.2f} | {st['load_seconds']:.2f} "
            f"| {st['ground_seconds']:.2f} | {st['query_seconds']:.2f} | {st['free_seconds']:.2f} | {st['queries_searched']} "
            f"| {st['statuses_by_symmetry']} | {st['ground_rules']:,} | {st['arguments_built']:,} "
            f"| {st['tree_nodes']:,} | {st['comparisons']:,} | {rss:.0f} | {over} | {chosen} |"
        )
        if not over:
            times.setdefault(lv, []).append((n, s))
            counts.setdefault(lv, []).append((n, st))
    import families

    out.append("")
    for lv, pts in sorted(times.items()):
        if len(pts) >= 2:
            k = families.exponent([n for n, _ in pts], [s for _, s in pts])
            out.append(f"- level {lv}: time ≈ c·boxes^{k:.2f} over {', '.join(str(n) for n, _ in pts)} boxes")
    out += [
        "",
        "How the work grows (from the statistics above). In each program a `choose` query is searched only "
        "for a box that no symmetry maps onto a box searched before (docs/semantics.md, *Symmetry*): boxes "
        "alike in size, in being near, far or neither from the store and from the deciding robot, and at "
        "level 1 in being another robot's modelled choice, are searched once. Each searched query's cone, "
        "and the arguments built for it, range over every other box; within its trees a node looks at one "
        "defeater per class of alike boxes (orbits: docs/semantics.md, *Symmetry*). *per program* divides by the programs answered, *per "
        "searched query* by the statuses searched; *k* is the exponent fitted against the number of boxes.",
        "",
        "| level | boxes | searched per program | ground rules per searched query | arguments per searched query "
        "| comparisons per searched query |",
        "|---|---|---|---|---|---|",
    ]
    for lv, pts in sorted(counts.items()):
        for n, st in pts:
            q = max(st["queries_searched"], 1)
            out.append(
                f"| {lv} | {n} | {st['queries_searched'] / st['programs']:.1f} | {st['ground_rules'] / q:.0f} "
                f"| {st['arguments_built'] / q:.0f} | {st['comparisons'] / q:.0f} |"
            )
        if len(pts) >= 2:
            ns = [n for n, _ in pts]

            def k(key: str) -> str:
                return f"{families.exponent(ns, [st[key] / max(st['queries_searched'], 1) for _, st in pts]):.2f}"

            ks = families.exponent(ns, [st["queries_searched"] / st["programs"] for _, st in pts])
            out.append(f"| {lv} | *k* | {ks:.2f} | {k('ground_rules')} | {k('arguments_built')} | {k('comparisons')} |")
    return out + [""]


if __name__ == "__main__":
    print("\n".join(report()))
