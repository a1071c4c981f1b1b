"""Scalable benchmark families, after Maher, Rock, Antoniou, Billington & Miller, "Efficient defeasible
reasoning systems" (2001), written in DeLP, plus random programs in the style of DeLP-Gen.

* chain(n):   a0.  a_i -< a_{i-1} (i = 1..n).             Query a_n: one argument of n rules.  YES.
* tree(n, k): a k-branching tree of depth n; every inner literal has one rule whose body is its k children;
              leaves are facts.                           Query the root.  YES.
* dag(n, k):  a_i -< a_{i+1}, ..., a_{i+k} for i < n·k; the last k literals are facts: a k-branching DAG of
              depth n in which literals are shared.       Query a_0.  YES.
* levels(n):  for i = 0..n: @p_i a_i -< true. and @q_i ~a_i -< a_{i+1}. with @q_i > @p_i, so each level
              defeats the one below (priority criterion).  The line for a_0 is
              [a_0, ~a_0, ~a_1, ..., ~a_{n-1}] (each proper): a_0 is YES iff n is even.
* teams(n):   every literal a is supported by two rules and opposed by two rules whose bodies are fresh
              literals, each supporting rule beating one opposing rule; recursively to depth n
              (priority criterion).  Query the root.  Defeasible logic's *team defeat* makes the root
              provable; DeLP compares single arguments, and the supporting argument through s1 is
              incomparable with the opposing one through o2, so the answer is UNDECIDED.
* random(...): DeLP-Gen style programs (facts, defeasible rules, heads, body size, argument depth).
"""

from __future__ import annotations

import gc
import math
import random
import statistics
import sys
import time
import tracemalloc
from dataclasses import dataclass

from delp import Budget, Program, Reasoner

BIG = Budget(
    max_arguments=10_000_000,
    max_candidates=100_000_000,
    max_tree_nodes=10_000_000,
    max_activation_sets=10_000_000,
    max_ground_rules=20_000_000,
    seconds=600,
)


def chain(n: int) -> tuple[str, str, str]:
    lines = ["a0."] + [f"a{i} -< a{i - 1}." for i in range(1, n + 1)]
    return "\n".join(lines), f"a{n}", "specificity"


def tree(n: int, k: int) -> tuple[str, str, str]:
    lines = []
    counter = [0]

    def name() -> str:
        counter[0] += 1
        return f"t{counter[0]}"

    root = name()
    frontier = [root]
    for depth in range(n):
        nxt = []
        for lit in frontier:
            kids = [name() for _ in range(k)]
            lines.append(f"{lit} -< {', '.join(kids)}.")
            nxt.extend(kids)
        frontier = nxt
    lines += [f"{lit}." for lit in frontier]
    return "\n".join(lines), root, "specificity"


def dag(n: int, k: int) -> tuple[str, str, str]:
    m = n * k
    lines = [f"a{i} -< {', '.join(f'a{i + j}' for j in range(1, k + 1))}." for i in range(m)]
    lines += [f"a{i}." for i in range(m, m + k + 1)]
    return "\n".join(lines), "a0", "specificity"


def levels(n: int) -> tuple[str, str, str]:
    lines = []
    for i in range(n + 1):
        lines.append(f"@p{i} a{i} -< true.")
        lines.append(f"@q{i} ~a{i} -< a{i + 1}.")
        lines.append(f"@q{i} > @p{i}.")
    return "\n".join(lines), "a0", "priorities"


def teams(n: int) -> tuple[str, str, str]:
    lines = []
    counter = [0]

    def fresh() -> str:
        counter[0] += 1
        return f"t{counter[0]}"

    frontier = ["t0"]
    rule = [0]

    def label() -> str:
        rule[0] += 1
        return f"r{rule[0]}"

    for depth in range(n):
        nxt = []
        for lit in frontier:
            bodies = [fresh() for _ in range(4)]
            s1, s2, o1, o2 = (label() for _ in range(4))
            lines += [
                f"@{s1} {lit} -< {bodies[0]}.",
                f"@{s2} {lit} -< {bodies[1]}.",
                f"@{o1} ~{lit} -< {bodies[2]}.",
                f"@{o2} ~{lit} -< {bodies[3]}.",
                f"@{s1} > @{o1}.",
                f"@{s2} > @{o2}.",
            ]
            nxt.extend(bodies)
        frontier = nxt
    lines += [f"{lit}." for lit in frontier]
    return "\n".join(lines), "t0", "priorities"


def delp_gen(facts: int, rules: int, heads: int, body: int, depth: int, seed: int) -> tuple[str, str, str]:
    """Random program: `heads` atoms per level over `depth` levels; rules draw bodies from lower levels."""
    rnd = random.Random(seed)
    levels_ = [[f"l{d}_{h}" for h in range(heads)] for d in range(depth + 1)]
    lines = [f"{rnd.choice(levels_[0])}." for _ in range(facts)]
    lines = sorted(set(lines))
    for _ in range(rules):
        d = rnd.randrange(1, depth + 1)
        head = ("~" if rnd.random() < 0.5 else "") + rnd.choice(levels_[d])
        b = [rnd.choice(levels_[rnd.randrange(0, d)]) for _ in range(rnd.randint(1, body))]
        b = [("~" if rnd.random() < 0.2 else "") + x for x in dict.fromkeys(b)]
        lines.append(f"{head} -< {', '.join(b)}.")
    return "\n".join(lines), levels_[depth][0], "specificity"


def pairs(n: int) -> tuple[str, str, str]:
    """First-order grounding: n constants, ``link(X, Y) -< node(X), node(Y).`` grounds to n² rules."""
    lines = [f"node(c{i})." for i in range(n)] + ["link(X, Y) -< node(X), node(Y).", "~link(X, X) <- node(X)."]
    return "\n".join(lines), f"link(c0, c{n - 1})", "specificity"


@dataclass
class Measure:
    name: str
    size: int
    parse: float
    ground: float  # loading (Π checked, the grounder set up) and the demand-driven grounding of the query
    query: float  # the rest of the query
    answer: str
    ground_rules: int
    arguments: int
    nodes: int
    comparisons: int
    peak_mib: float


def measure(name: str, size: int, gen, repeat: int = 1, memory: bool = True) -> Measure:
    text, q, crit = gen
    best = None
    r = None
    for _ in range(repeat):
        r = a = None  # the previous repetition's reasoner is freed here, outside the timing
        gc.collect()
        t0 = time.perf_counter()
        p = Program.from_text(text)
        t1 = time.perf_counter()
        r = Reasoner(p, crit, BIG)
        t2 = time.perf_counter()
        a = r.query(q)
        t3 = time.perf_counter()
        g = r.ground_seconds
        row = (t1 - t0, t2 - t1 + g, t3 - t2 - g)
        best = row if best is None or sum(row) < sum(best) else best
    peak = 0.0
    if memory:
        tracemalloc.start()
        rr = Reasoner(Program.from_text(text), crit, BIG)
        rr.query(q)
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
    s = r.stats()
    return Measure(name, size, *best, a.status.value, s["ground_rules"], s["arguments_built"], r.meter.tree_nodes, s["comparisons"], peak)


def exponent(xs: list[int], ys: list[float]) -> float:
    """Least-squares slope of log(time) against log(size): time ~ size^k."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if y > 0 and x > 0]
    if len(pts) < 2:
        return float("nan")
    mx = statistics.mean(p[0] for p in pts)
    my = statistics.mean(p[1] for p in pts)
    num = sum((x - mx) * (y - my) for x, y in pts)
    den = sum((x - mx) ** 2 for x, _ in pts)
    return num / den if den else float("nan")


def report(quick: bool = False, repeat: int = 1) -> list[str]:
    sys.setrecursionlimit(10_000)  # delp itself never recurses deeply; this guards the benchmark only
    fams = {
        "chain(n)": ([100, 1_000, 10_000, 100_000] if not quick else [100, 1_000], chain),
        "tree(n, 3)": ([4, 6, 8] if not quick else [4, 6], lambda n: tree(n, 3)),
        "dag(n, 3)": ([10, 100, 1_000] if not quick else [10, 100], lambda n: dag(n, 3)),
        "levels(n)": ([10, 100, 1_000] if not quick else [10, 100], levels),
        "teams(n)": ([2, 3, 4] if not quick else [2, 3], teams),
        "delp-gen(rules)": ([100, 300, 1_000] if not quick else [100, 300], lambda n: delp_gen(n // 5, n, max(5, n // 20), 3, 5, 7)),
    }
    out = [
        "## Scalable families",
        "",
        "After Maher et al. (2001), written in DeLP (bench/families.py documents each); one query each. Times in "
        "ms; *ground* = loading (the check that Π is non-contradictory) plus the demand-driven grounding the query "
        "triggers; *query* = the rest of the query; *k* is the exponent fitted to total time ≈ c·size^k over the "
        "sizes shown. Peak memory (tracemalloc) is measured below 10 000 rules only (—: not measured).",
        "",
        "| family | size | parse | ground | query | answer | ground rules | arguments | nodes | cmp | peak MiB |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    exps = []
    for fam, (sizes, gen) in fams.items():
        ms = []
        for n in sizes:
            m = measure(fam, n, gen(n), repeat if n < 10_000 else 1, memory=n < 10_000)
            ms.append(m)
            out.append(
                f"| {fam} | {n} | {m.parse * 1e3:.1f} | {m.ground * 1e3:.1f} | {m.query * 1e3:.1f} | {m.answer} | "
                f"{m.ground_rules} | {m.arguments} | {m.nodes} | {m.comparisons} | "
                f"{f'{m.peak_mib:.1f}' if m.peak_mib else '—'} |"
            )
        k = exponent([m.ground_rules for m in ms], [m.parse + m.ground + m.query for m in ms])
        exps.append(f"- {fam}: k = {k:.2f} (against the number of ground rules)")
    out += ["", "Fitted scaling exponents:", "", *exps, ""]
    out += grounding_report(quick)
    return out


def grounding_report(quick: bool = False) -> list[str]:
    """Grounding alone, at about 100 000 ground rules: the whole program (`delp ground`, `grounding="full"`)
    against what one query demands."""
    from delp.grounding import ground

    cases = [("chain(n)", 100_000 if not quick else 10_000, chain), ("pairs(n)", 316 if not quick else 100, pairs)]
    out = [
        "## Grounding",
        "",
        "Seconds to ground the whole program (`ground()`, as `delp ground` and `grounding=\"full\"` do) and "
        "to load and answer one query with demand-driven grounding (the default). pairs(n): "
        "`link(X, Y) -< node(X), node(Y).` over n constants, queried for one pair.",
        "",
        "| program | size | ground rules (whole) | whole program s | one query (demand) s | ground rules (demand) |",
        "|---|---|---|---|---|---|",
    ]
    for name, n, gen in cases:
        text, q, crit = gen(n)
        p = Program.from_text(text)
        gc.collect()
        t = time.perf_counter()
        gp = ground(p, BIG.max_ground_rules)
        t_full = time.perf_counter() - t
        gc.collect()
        t = time.perf_counter()
        r = Reasoner(p, crit, BIG)
        r.query(q)
        t_demand = time.perf_counter() - t
        out.append(f"| {name} | {n} | {len(gp.rules)} | {t_full:.2f} | {t_demand:.2f} | {len(r.gp.rules)} |")
        del gp, r  # freed here, not inside the next case's timing
    return out + [""]
