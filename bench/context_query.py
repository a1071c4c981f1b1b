"""Contextual queries against plain ones: a robot's perception sent as a ``+`` context to a reasoner that
holds only the paper's rules (programs/paper/rules.delp), against the same query on the equivalent plain
file (rules and perception in one program).

The target (issue 19): after warm-up, a contextual query costs at most twice the same query on the
equivalent plain file.  Measured here, each a median over ``repeat`` runs in one process (the parser and
the caches of the interpreter warm):

* *plain file*: read and parse the equivalent file's text, build the `Reasoner`, answer the query;
* *plain, parsed*: the same with the program already parsed;
* *contextual*: ``r.under(context).query(q)`` on a reasoner of the rules loaded once, with a context not
  seen before (so nothing of an earlier context is reused): parse the context's facts, apply them, build
  the contextual reasoner, answer;
* *contextual, cached*: the same context again (the contextual reasoner is reused).

Run: ``python bench/context_query.py [--repeat N]`` (prints the table); bench/run.py includes it in
docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from delp import Context, Program, Reasoner  # noqa: E402

PAPER = ROOT / "programs" / "paper"
QUERIES = ("choose(box1)", "choose(box2)", "choose(box3)", "choose(box4)")


def perception() -> str:
    """khep1's perception of Figure 1(c) (the facts of example3_facts.delp and self(khep1)), as text."""
    facts = (PAPER / "example3_facts.delp").read_text(encoding="utf-8")
    return facts + "\nself(khep1).\n"


def _median(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def measure(repeat: int = 15) -> list[tuple[str, float, float, float, float]]:
    rules_text = (PAPER / "rules.delp").read_text(encoding="utf-8")
    facts_text = perception()
    plain_text = rules_text + "\n" + facts_text
    rules = Reasoner(Program.from_text(rules_text, source="rules.delp"))
    parsed = Program.from_text(plain_text)
    rows = []
    counter = [0]

    def fresh_context() -> Context:
        # a context never seen before: a fact of its own makes it new (and changes no answer: the
        # predicate occurs in no rule)
        counter[0] += 1
        return Context.parse([("+", facts_text + f"\nrun(n{counter[0]}).")])

    for q in QUERIES:
        plain_file = _median(lambda: Reasoner(Program.from_text(plain_text)).query(q), repeat)
        plain_parsed = _median(lambda: Reasoner(parsed).query(q), repeat)
        contextual = _median(lambda: rules.under(fresh_context()).query(q), repeat)
        same = Context.parse([("+", facts_text)])
        rules.under(same).query(q)
        cached = _median(lambda: rules.under(same).query(q, trees=False), repeat)
        # the answers agree (the check the timing relies on)
        assert rules.under(same).query(q).status == Reasoner(parsed).query(q).status
        rows.append((q, plain_file, plain_parsed, contextual, cached))
    return rows


def report(repeat: int = 15) -> list[str]:
    rows = measure(repeat)
    out = [
        "## Contextual queries",
        "",
        "A robot's perception (khep1's facts of Figure 1(c)) sent as a `+` context to a reasoner holding only "
        "programs/paper/rules.delp, against the same query on the equivalent plain file (bench/context_query.py; "
        "each a median of "
        f"{repeat} runs in one warm process, ms). *plain file*: parse the file, build the reasoner, answer; "
        "*plain, parsed*: the same from the parsed program; *contextual*: `r.under(context).query(q)` with a context "
        "not seen before (parse its facts, apply them, build the contextual reasoner, answer); *cached*: the same "
        "context again. Target: contextual at most 2x plain file.",
        "",
        "| query | plain file | plain, parsed | contextual | contextual / plain file | cached |",
        "|---|---|---|---|---|---|",
    ]
    for q, pf, pp, c, cc in rows:
        out.append(f"| {q} | {pf * 1e3:.1f} | {pp * 1e3:.1f} | {c * 1e3:.1f} | {c / pf:.2f} | {cc * 1e3:.3f} |")
    out.append("")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    print("\n".join(report(args.repeat)))


if __name__ == "__main__":
    main()
