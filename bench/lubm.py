"""A LUBM-style knowledge base (the Lehigh University Benchmark: Guo, Pan & Heflin 2005) in DeLP, against
clingo on the same program in the same run.

The univ-bench ontology is written as 53 strict DeLP rules (`RULES`: subclasses, subproperties, inverses, the
transitive subOrganizationOf, domains and ranges, and the defined classes such as Chair ≡ Person ⊓
∃headOf.Department), over facts generated as LUBM's UBA does, scaled down: universities → departments →
faculty (full, associate and assistant professors, lecturers), students (undergraduate and graduate),
courses, publications and research groups, in LUBM's proportions but fewer of each (`generate`; about
7,000 facts per university, seeded).  Every literal of the query predicates (`QUERY_PREDICATES`: the classes and
properties LUBM's 14 queries ask about) that the program derives is a query, answered YES.

Measured, each in a fresh interpreter (CPU seconds of the process; peak resident memory from VmHWM):

* delp: parse; load and ground (`Reasoner(program, grounding="full")`: the whole ground program and the
  check that Π is non-contradictory); answer every literal of the query predicates (`Reasoner.status`);
* clingo: ground and solve the same rules and facts (`clingo.Control`), and read the model's atoms of
  the query predicates.

The literals delp answers YES must be exactly clingo's atoms of the query predicates (checked in every
run; tests/test_bench.py checks it on the smallest size).  Targets (issue 20): delp's load + ground within
3x clingo's grounding, answering within 5x clingo's whole run, peak memory within 3x.

Run: ``python bench/lubm.py [--universities 1,5,14] [--seed 0] [--repeat 3]`` (needs clingo: ``pip install clingo`` or
the ``delp[bench]`` extra); it prints the table and writes it into docs/benchmarks.md (its own section).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

RULES = """\
% univ-bench as strict rules (LUBM).  Classes are unary predicates, properties binary.
% subclasses
professor(X) <- fullProfessor(X).
professor(X) <- associateProfessor(X).
professor(X) <- assistantProfessor(X).
professor(X) <- chair(X).
faculty(X) <- professor(X).
faculty(X) <- lecturer(X).
employee(X) <- faculty(X).
employee(X) <- administrativeStaff(X).
person(X) <- employee(X).
person(X) <- student(X).
student(X) <- undergraduateStudent(X).
graduateStudent(X) <- researchAssistant(X).
person(X) <- graduateStudent(X).
person(X) <- teachingAssistant(X).
organization(X) <- university(X).
organization(X) <- department(X).
organization(X) <- researchGroup(X).
work(X) <- course(X).
work(X) <- research(X).
course(X) <- graduateCourse(X).
publication(X) <- article(X).
article(X) <- journalArticle(X).
article(X) <- conferencePaper(X).
% defined classes (the existential part as a rule body)
chair(X) <- headOf(X, Y), department(Y).
student(X) <- takesCourse(X, Y), course(Y).
teachingAssistant(X) <- teachingAssistantOf(X, Y), course(Y).
employee(X) <- worksFor(X, Y), organization(Y).
director(X) <- headOf(X, Y), program(Y).
% subproperties
worksFor(X, Y) <- headOf(X, Y).
memberOf(X, Y) <- worksFor(X, Y).
degreeFrom(X, Y) <- undergraduateDegreeFrom(X, Y).
degreeFrom(X, Y) <- mastersDegreeFrom(X, Y).
degreeFrom(X, Y) <- doctoralDegreeFrom(X, Y).
% inverses
member(Y, X) <- memberOf(X, Y).
memberOf(X, Y) <- member(Y, X).
hasAlumnus(Y, X) <- degreeFrom(X, Y).
degreeFrom(X, Y) <- hasAlumnus(Y, X).
% transitivity
subOrganizationOf(X, Z) <- subOrganizationOf(X, Y), subOrganizationOf(Y, Z).
% domains and ranges
person(X) <- advisor(X, Y).
professor(Y) <- advisor(X, Y).
faculty(X) <- teacherOf(X, Y).
course(Y) <- teacherOf(X, Y).
person(X) <- degreeFrom(X, Y).
university(Y) <- degreeFrom(X, Y).
organization(X) <- subOrganizationOf(X, Y).
organization(Y) <- subOrganizationOf(X, Y).
publication(X) <- publicationAuthor(X, Y).
person(Y) <- publicationAuthor(X, Y).
organization(Y) <- memberOf(X, Y).
person(X) <- memberOf(X, Y).
researchGroup(X) <- researchProject(Y, X).
person(X) <- emailAddress(X, Y).
person(X) <- telephone(X, Y).
"""

RULE_COUNT = sum(1 for line in RULES.splitlines() if "<-" in line)

QUERY_PREDICATES = (
    ("person", 1), ("student", 1), ("graduateStudent", 1), ("undergraduateStudent", 1), ("professor", 1),
    ("fullProfessor", 1), ("associateProfessor", 1), ("assistantProfessor", 1), ("faculty", 1),
    ("employee", 1), ("chair", 1), ("course", 1), ("publication", 1), ("organization", 1),
    ("researchGroup", 1), ("worksFor", 2), ("memberOf", 2), ("degreeFrom", 2), ("subOrganizationOf", 2),
    ("takesCourse", 2),
)


def generate(universities: int, seed: int = 0, departments: int | None = None) -> list[tuple[str, tuple[str, ...]]]:
    """LUBM-like facts for ``universities`` universities (UBA's structure, fewer of each), seeded;
    ``departments`` per university overrides the seeded 7-9 (a small case for the tests)."""
    rnd = random.Random(seed)
    facts: list[tuple[str, tuple[str, ...]]] = []
    add = facts.append
    n_univ_pool = max(universities, 20)  # degrees come from a pool of universities, as in UBA
    for u in range(n_univ_pool):
        add(("university", (f"u{u}",)))
    for u in range(universities):
        univ = f"u{u}"
        for d in range(departments if departments is not None else rnd.randint(7, 9)):
            dept = f"d{d}_{univ}"
            add(("department", (dept,)))
            add(("subOrganizationOf", (dept, univ)))
            faculty = []
            for kind, count in (("fullProfessor", rnd.randint(3, 4)), ("associateProfessor", rnd.randint(4, 5)),
                                ("assistantProfessor", rnd.randint(3, 4)), ("lecturer", rnd.randint(2, 3))):
                for i in range(count):
                    f = f"{kind[:2]}{i}_{dept}"
                    faculty.append(f)
                    add((kind, (f,)))
                    add(("worksFor", (f, dept)))
                    add(("emailAddress", (f, f"mail_{f}")))
                    for deg in ("undergraduateDegreeFrom", "mastersDegreeFrom", "doctoralDegreeFrom"):
                        add((deg, (f, f"u{rnd.randrange(n_univ_pool)}")))
            add(("headOf", (faculty[0], dept)))
            courses = []
            for i, f in enumerate(faculty):
                for k in range(rnd.randint(1, 2)):
                    c = f"c{i}_{k}_{dept}"
                    courses.append(c)
                    add(("course", (c,)) if k == 0 else ("graduateCourse", (c,)))
                    add(("teacherOf", (f, c)))
            professors = [f for f in faculty if not f.startswith("le")]
            for i in range(len(faculty) * 10):
                s = f"us{i}_{dept}"
                add(("undergraduateStudent", (s,)))
                add(("memberOf", (s, dept)))
                for c in rnd.sample(courses, 2):
                    add(("takesCourse", (s, c)))
                if rnd.random() < 0.2:
                    add(("advisor", (s, rnd.choice(professors))))
            for i in range(len(faculty)):
                s = f"gs{i}_{dept}"
                add(("graduateStudent", (s,)))
                add(("memberOf", (s, dept)))
                add(("undergraduateDegreeFrom", (s, f"u{rnd.randrange(n_univ_pool)}")))
                add(("advisor", (s, rnd.choice(professors))))
                add(("takesCourse", (s, rnd.choice(courses))))
                if rnd.random() < 0.25:
                    add(("teachingAssistantOf", (s, rnd.choice(courses))))
                if rnd.random() < 0.25:
                    add(("researchAssistant", (s,)))
            for g in range(rnd.randint(2, 3)):
                grp = f"rg{g}_{dept}"
                add(("researchGroup", (grp,)))
                add(("subOrganizationOf", (grp, dept)))
            for i, f in enumerate(professors):
                for k in range(rnd.randint(2, 4)):
                    p = f"pub{k}_{f}"
                    add(("publication", (p,)))
                    add(("publicationAuthor", (p, f)))
    return facts


def delp_text(universities: int, seed: int = 0, departments: int | None = None) -> str:
    lines = [RULES]
    lines += [f"{p}({', '.join(a)})." for p, a in generate(universities, seed, departments)]
    return "\n".join(lines) + "\n"


def clingo_text(universities: int, seed: int = 0, departments: int | None = None) -> str:
    """The same program for clingo: `<-` becomes `:-` (no negation occurs)."""
    rules = [l.replace(" <- ", " :- ") for l in RULES.splitlines() if l and not l.startswith("%")]
    facts = [f"{p}({','.join(a)})." for p, a in generate(universities, seed, departments)]
    return "\n".join(rules + facts) + "\n"


def _peak_mib() -> float:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float("nan")


def run_delp(universities: int, seed: int = 0, departments: int | None = None) -> dict:
    """In this process: parse, load + ground, answer every literal of the query predicates."""
    from delp import Budget, Program, Reasoner, no_cyclic_gc
    from delp.build import describe_build

    text = delp_text(universities, seed, departments)
    budget = Budget(max_ground_rules=50_000_000, seconds=float("inf"), max_memory_mb=float("inf"))
    t0 = time.process_time()
    prog = Program.from_text(text, budget=budget)
    t1 = time.process_time()
    parsed_mib = _peak_mib()
    r = Reasoner(prog, budget=budget, grounding="full")
    t2 = time.process_time()
    loaded_mib = _peak_mib()
    wanted = set(QUERY_PREDICATES)
    gp = r.gp
    lits = [gp.lit(i) for i in sorted(gp.derivable) if (gp.lit(i).predicate, gp.lit(i).arity) in wanted]
    with no_cyclic_gc():
        yes = sorted(str(l) for l in lits if r.status(l).value == "YES")
    t3 = time.process_time()
    return {"build": describe_build(), "facts": len(prog.facts), "ground_rules": len(gp.rules), "parse": t1 - t0, "load": t2 - t1,
            "answer": t3 - t2, "answers": len(lits), "yes": yes, "peak_mib": _peak_mib(),
            # what loading adds to the peak (the ground program: rules, literals, indexes, the closure of Π)
            "load_bytes_per_rule": (loaded_mib - parsed_mib) * 2**20 / max(1, len(gp.rules))}


def run_clingo(universities: int, seed: int = 0, departments: int | None = None) -> dict:
    import clingo

    text = clingo_text(universities, seed, departments)
    t0 = time.process_time()
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], text)
    ctl.ground([("base", [])])
    t1 = time.process_time()
    wanted = set(QUERY_PREDICATES)
    atoms: list[str] = []

    def on_model(m) -> None:
        for s in m.symbols(atoms=True):
            if (s.name, len(s.arguments)) in wanted:
                atoms.append(f"{s.name}({', '.join(str(a) for a in s.arguments)})")

    ctl.solve(on_model=on_model)
    t2 = time.process_time()
    return {"ground": t1 - t0, "whole": t2 - t0, "yes": sorted(atoms), "peak_mib": _peak_mib()}


def _in_child(which: str, universities: int, seed: int) -> dict:
    code = (f"import json, sys; sys.path.insert(0, {str(ROOT / 'bench')!r}); import lubm; "
            f"print(json.dumps(lubm.run_{which}({universities}, {seed})))")
    # -P: the child imports the installed delp, the parent's build — never the source tree in its working
    # directory (with ``-c``, sys.path[0] is the working directory: the pure sources, whatever is installed)
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout)


def _best(runs: list[dict]) -> dict:
    """The fastest of several runs of one side: each time and memory figure's minimum (the machine is
    shared; the minimum is the run least disturbed), the rest from the first run."""
    out = dict(runs[0])
    for k, v in runs[0].items():
        if isinstance(v, float):
            out[k] = min(r[k] for r in runs)
    return out


def measure(sizes: tuple[int, ...], seed: int = 0, repeat: int = 1) -> list[dict]:
    rows = []
    for n in sizes:
        ds, cs = [], []
        for _ in range(repeat):  # the two sides in turn, so that a slow spell of the machine hits both
            ds.append(_in_child("delp", n, seed))
            cs.append(_in_child("clingo", n, seed))
        d, c = _best(ds), _best(cs)
        if any(x["yes"] != d["yes"] for x in ds) or any(x["yes"] != c["yes"] for x in cs):
            raise SystemExit(f"a side gave different answers in two runs at {n} universities")
        if d["yes"] != c["yes"]:
            missing = sorted(set(c["yes"]) - set(d["yes"]))[:5]
            extra = sorted(set(d["yes"]) - set(c["yes"]))[:5]
            raise SystemExit(f"delp and clingo disagree at {n} universities: missing {missing}, extra {extra}")
        rows.append({"universities": n, "delp": d, "clingo": c})
    return rows


SECTION = "## LUBM-style knowledge base (delp against clingo)"


def report(rows: list[dict], seed: int, command: str = "", repeat: int = 1) -> list[str]:
    out = [
        SECTION,
        "",
        f"The univ-bench ontology as {RULE_COUNT} strict rules over generated facts (bench/lubm.py, seed "
        f"{seed}); every literal of 20 query predicates that the program derives is asked (`Reasoner.status`), "
        "and must equal clingo's model (it does, in every row). Each side in a fresh interpreter; CPU seconds of "
        "the process (`time.process_time`: on a shared machine, time spent waiting for a CPU is not counted); peak "
        "resident memory (VmHWM, the interpreter included). *load + ground*: `Reasoner(program, "
        "grounding=\"full\")`; clingo's *ground* is `Control.ground`, its *whole* run ground + solve. Targets "
        "(issue 20): load + ground ≤ 3x clingo's ground, answering ≤ 5x clingo's whole run, memory ≤ 3x. "
        "*bytes / ground rule*: what loading adds to delp's peak (the ground rules, the interned literals and "
        "their complements, the indexes, the closure of Π), per ground rule.",
        "",
        "| universities | facts | ground rules | delp parse | delp load + ground | clingo ground | ratio | "
        "delp answer all | literals | clingo whole | ratio | delp MiB | clingo MiB | ratio | bytes / ground rule |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        d, c = r["delp"], r["clingo"]
        out.append(
            f"| {r['universities']} | {d['facts']:,} | {d['ground_rules']:,} | {d['parse']:.2f} | {d['load']:.2f} | "
            f"{c['ground']:.2f} | {d['load'] / c['ground']:.1f}x | {d['answer']:.2f} | {d['answers']:,} | "
            f"{c['whole']:.2f} | {d['answer'] / c['whole']:.1f}x | {d['peak_mib']:.0f} | {c['peak_mib']:.0f} | "
            f"{d['peak_mib'] / c['peak_mib']:.1f}x | {d['load_bytes_per_rule']:,.0f} |"
        )
    out.append("")
    if command:
        builds = sorted({r["delp"]["build"] for r in rows})  # as the measuring interpreters reported it
        out.append(f"Command: `{command}` (each figure the minimum of {repeat} runs of each side, taken in turn; "
                   f"commit {_commit()}, {', '.join(builds)}, "
                   f"{platform.python_implementation()} {platform.python_version()}, "
                   f"{os.cpu_count()} CPUs, a VM shared with other work: the ratios come from the two engines "
                   "side by side).")
        out.append("")
    return out


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT,
                              check=True).stdout.strip() or "unknown"
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--universities", default="1,5,14", help="sizes, comma-separated")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    ap.add_argument("--repeat", type=int, default=3, help="runs of each side per size (each figure's minimum)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args()
    sizes = tuple(int(x) for x in args.universities.split(","))
    command = "python bench/lubm.py" + (f" --universities {args.universities}" if args.universities != "1,5,14" else "")
    command += f" --repeat {args.repeat}" if args.repeat != 3 else ""
    command += f" --seed {args.seed}" if args.seed else ""
    lines = report(measure(sizes, args.seed, args.repeat), args.seed, command, args.repeat)
    print("\n".join(lines))
    if not args.no_write:
        from server_load import write_section  # the one section writer of bench/

        write_section(Path(args.out), lines, SECTION)


if __name__ == "__main__":
    main()
