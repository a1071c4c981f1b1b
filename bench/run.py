"""Benchmarks: `python bench/run.py` times delp and writes docs/benchmarks.md.

For every program of programs/paper/ with expected answers, it measures in one process: parsing, grounding
(building the Reasoner: grounding, strict closure, consistency check), and every query of the program's
header, cold (a fresh Reasoner: arguments, defeaters and comparisons are built by the query) — the medians
over several repetitions — and the counts the engine reports (arguments built, tree nodes visited,
specificity comparisons), plus peak memory (tracemalloc) of one whole run.  Scalable families are in
bench/families.py.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from delp import Program, Reasoner  # noqa: E402

EXPECT = re.compile(r"^%\s*expect:\s*(?P<query>.+?)\s*=>\s*(?P<answer>[A-Z]+)\s*$")


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    cores = os.cpu_count()
    mem = ""
    try:
        kb = int(Path("/proc/meminfo").read_text().split()[1])
        mem = f", {kb / 1024 / 1024:.0f} GiB RAM"
    except (OSError, ValueError, IndexError):
        pass
    return f"{cpu}, {cores} cores{mem}; {platform.system()} {platform.release()}; Python {platform.python_version()} ({platform.python_implementation()})"


def queries_of(path: Path) -> list[str]:
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        m = EXPECT.match(line.strip())
        if m:
            out.append(m["query"])
    return out


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


totals: dict[str, float] = {}


def paper(repeat: int) -> tuple[list[str], float, float]:
    rows = []
    total_cold = 0.0
    total_warm = 0.0
    totals.update(full_load=0.0, full_queries=0.0, dground=0.0)
    for path in sorted((ROOT / "programs" / "paper").glob("*.delp")):
        qs = queries_of(path)
        if not qs:
            continue
        text_prog = Program.from_files([path])
        t_parse = median_time(lambda: Program.from_files([path]), repeat)
        t_ground = median_time(lambda: Reasoner(text_prog), repeat)

        def cold(mode="demand"):
            r = Reasoner(text_prog, grounding=mode)
            t = time.perf_counter()
            for q in qs:
                r.query(q)
            return time.perf_counter() - t, r.ground_seconds

        runs = [cold() for _ in range(repeat)]
        t_queries = statistics.median(x for x, _ in runs)
        t_dground = statistics.median(g for _, g in runs)
        t_full_load = median_time(lambda: Reasoner(text_prog, grounding="full"), repeat)
        t_full_queries = statistics.median(cold("full")[0] for _ in range(repeat))
        r = Reasoner(text_prog)
        nodes = 0
        for q in qs:
            r.query(q)
            nodes += r.meter.tree_nodes
        t_warm = median_time(lambda: [r.query(q) for q in qs], repeat)
        tracemalloc.start()
        rr = Reasoner(Program.from_files([path]))
        for q in qs:
            rr.query(q)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        s = r.stats()
        total_cold += t_queries
        total_warm += t_warm
        totals["full_load"] += t_full_load
        totals["full_queries"] += t_full_queries
        totals["dground"] += t_dground
        rows.append(
            f"| {path.name} | {len(qs)} | {t_parse * 1e3:.1f} | {t_ground * 1e3:.1f} | {t_queries * 1e3:.1f} | "
            f"{t_dground * 1e3:.1f} | {t_warm * 1e3:.2f} | {t_full_load * 1e3:.1f} | {t_full_queries * 1e3:.1f} | "
            f"{s['ground_rules']} | {s['arguments_built']} | {nodes} | {s['comparisons']} | {peak / 2**20:.1f} |"
        )
    return rows, total_cold, total_warm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="repetitions per measurement (median)")
    ap.add_argument("--quick", action="store_true", help="smaller scalable families")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    ap.add_argument("--no-families", action="store_true", help="only the paper's programs")
    ap.add_argument("--note", default="", help="a remark on the measuring conditions, printed in the report")
    args = ap.parse_args()
    rows, cold, warm = paper(args.repeat)
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    except OSError:
        rev = "?"
    cmd = "python bench/run.py" + (" --quick" if args.quick else "") + (f" --repeat {args.repeat}" if args.repeat != 7 else "")
    lines = [
        "# Benchmarks",
        "",
        "Generated by `" + cmd + "` (do not edit by hand).",
        "",
        f"- machine: {machine()}",
        f"- commit: {rev}; date: {time.strftime('%Y-%m-%d', time.gmtime())}",
        f"- medians of {args.repeat} runs, one process; times in milliseconds",
        *([f"- note: {args.note}"] if args.note else []),
        "",
        "## The paper's programs",
        "",
        "*load* = `Reasoner(program)`: the check that Π is non-contradictory (demand-driven grounding, the "
        "default); *cold* = all the header's queries on a fresh `Reasoner` — they ground what they reach "
        "(*of which grounding*) and build arguments, defeaters and comparisons; *warm* = the same queries "
        "again on the same `Reasoner` (memoized). *full load* / *full cold* = the same with "
        "`grounding=\"full\"` (the whole program grounded when loading). *ground rules* = rules the queries "
        "grounded; *nodes* = dialectical-tree nodes visited by the pruned answering procedure; *cmp* = "
        "specificity comparisons computed; *peak* = peak traced memory of parse + load + queries.",
        "",
        "| program | queries | parse | load | cold queries | of which grounding | warm queries | full load | full cold | ground rules | arguments | nodes | cmp | peak MiB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        f"**All paper queries together, after loading: {cold * 1e3:.1f} ms cold (of which "
        f"{totals['dground'] * 1e3:.1f} ms demand-driven grounding), {warm * 1e3:.2f} ms warm.** With the whole "
        f"program grounded at load time: {totals['full_load'] * 1e3:.1f} ms loading, "
        f"{totals['full_queries'] * 1e3:.1f} ms cold queries.",
        "",
    ]
    if not args.no_families:
        import arena_decision
        import families

        lines += families.report(quick=args.quick, repeat=max(1, min(args.repeat, 3)))
        cases = ((16, 0), (32, 0)) if args.quick else ((16, 0), (32, 0), (64, 0), (8, 1), (16, 1), (32, 1), (64, 1))
        lines += arena_decision.report(cases)
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
