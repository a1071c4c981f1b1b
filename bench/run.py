"""Benchmarks: `python bench/run.py` times delp and writes docs/benchmarks.md.

For every program of programs/paper/ with expected answers, it measures in one process: parsing, grounding
(building the Reasoner: grounding, strict closure, consistency check), and every query of the program's
header, cold (a fresh Reasoner: arguments, defeaters and comparisons are built by the query) — the medians
over several repetitions — and the counts the engine reports (arguments built, tree nodes visited,
specificity comparisons), plus peak memory (tracemalloc) of one whole run.  Scalable families are in
bench/families.py; the whole-process start-up of the commands in bench/startup.py.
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


# written by bench/server_load.py and bench/lubm.py (they take minutes: run on their own)
KEPT_SECTIONS = ("## The server under load (`delp serve`)", "## LUBM-style knowledge base (delp against clingo)",
                 "## Compiled and pure builds")


def _kept_sections(path: Path) -> str:
    """The sections of ``path`` other benchmarks write (`KEPT_SECTIONS`), kept as they are."""
    import re

    if not path.exists():
        return ""
    text = path.read_text(encoding="utf-8")
    found = []
    for title in KEPT_SECTIONS:
        m = re.search(rf"^{re.escape(title)}\n.*?(?=^## |\Z)", text, flags=re.S | re.M)
        if m:
            found.append(m.group(0).rstrip("\n") + "\n")
    return "\n".join(found)


def _build() -> str:
    """Which build of the engine ran, in ``delp --version``'s words."""
    try:
        from delp.build import describe_build
    except ImportError:  # a commit from before the compiled build
        return "engine in pure Python"
    return describe_build()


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
    totals.update(load=0.0, dload=0.0, dqueries=0.0, dground=0.0)
    for path in sorted((ROOT / "programs" / "paper").glob("*.delp")):
        qs = queries_of(path)
        if not qs:
            continue
        text_prog = Program.from_files([path])
        t_parse = median_time(lambda: Program.from_files([path]), repeat)

        def cold(mode: str):
            t = time.perf_counter()
            r = Reasoner(text_prog, grounding=mode)
            t_load = time.perf_counter() - t
            t = time.perf_counter()
            for q in qs:
                r.query(q)
            return t_load, time.perf_counter() - t, r.ground_seconds

        auto = [cold("auto") for _ in range(repeat)]
        dem = [cold("demand") for _ in range(repeat)]
        t_load = statistics.median(x[0] for x in auto)
        t_queries = statistics.median(x[1] for x in auto)
        t_dload = statistics.median(x[0] for x in dem)
        t_dqueries = statistics.median(x[1] for x in dem)
        t_dground = statistics.median(x[2] for x in dem)
        r = Reasoner(text_prog)
        mode = r.grounding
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
        totals["load"] += t_load
        totals["dload"] += t_dload
        totals["dqueries"] += t_dqueries
        totals["dground"] += t_dground
        rows.append(
            f"| {path.name} | {len(qs)} | {t_parse * 1e3:.1f} | {mode} | {t_load * 1e3:.1f} | {t_queries * 1e3:.1f} | "
            f"{t_warm * 1e3:.2f} | {t_dload * 1e3:.1f} | {t_dqueries * 1e3:.1f} | {t_dground * 1e3:.1f} | "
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
        f"- build: {_build()}",
        f"- commit: {rev}; date: {time.strftime('%Y-%m-%d', time.gmtime())}",
        f"- medians of {args.repeat} runs, one process; times in milliseconds",
        *([f"- note: {args.note}"] if args.note else []),
        "",
        "## The paper's programs",
        "",
        "*load* = `Reasoner(program)`: grounding and the check that Π is non-contradictory — with the default "
        "`grounding=\"auto\"` these small programs are ground whole (*mode* full); *cold* = all the header's "
        "queries on that fresh `Reasoner` (arguments, defeaters and comparisons are built by the queries); "
        "*warm* = the same queries again (memoized). *demand* columns: the same with `grounding=\"demand\"`, "
        "where loading only checks Π and the queries ground what they reach (*of which grounding*). "
        "*ground rules* = rules of the ground program; *nodes* = dialectical-tree nodes visited by the pruned "
        "answering procedure; *cmp* = specificity comparisons computed; *peak* = peak traced memory of parse + "
        "load + queries.",
        "",
        "| program | queries | parse | mode | load | cold queries | warm queries | demand: load | demand: cold queries | of which grounding | ground rules | arguments | nodes | cmp | peak MiB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        f"**All paper queries together, after loading: {cold * 1e3:.1f} ms cold, {warm * 1e3:.2f} ms warm** "
        f"(loading {totals['load'] * 1e3:.1f} ms). With demand-driven grounding: {totals['dload'] * 1e3:.1f} ms "
        f"loading, {totals['dqueries'] * 1e3:.1f} ms cold queries, of which {totals['dground'] * 1e3:.1f} ms "
        "grounding.",
        "",
    ]
    import context_query

    lines += context_query.report(repeat=max(5, args.repeat))
    import startup

    lines += startup.report(repeat=max(5, args.repeat))
    if not args.no_families:
        import arena_decision
        import families

        lines += families.report(quick=args.quick, repeat=max(1, min(args.repeat, 3)))
        if args.quick:
            lines += arena_decision.report(((16, 0), (32, 0)), repeat=max(1, min(args.repeat, 3)))
        else:
            lines += arena_decision.report(repeat=max(1, min(args.repeat, 3)))  # its default cases
    out = Path(args.out)
    kept = _kept_sections(out)
    out.write_text("\n".join(lines) + "\n" + ("\n" + kept if kept else ""), encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
