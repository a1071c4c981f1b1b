"""Hostile input never exhausts the machine (issue 17).

For every class of hostile input (random and non-UTF-8 bytes, token soup, mutated and truncated paper
programs, Unicode look-alikes, deep nesting, huge arities, very long names, contradictory strict parts,
exploding programs, special files) the law is the same: an answer, or a `DelpError` whose ``str()`` is
not empty — a `BudgetExceeded` names its budget and hints at an option that ``delp query --help`` lists —
and never another exception, never a hang.  Through the command line: an exit code in {0, 1, 2, 3}, and no
traceback or internal error on standard error.

Every engine run is under the small `BUDGET`; the command-line runs have a timeout, so that a regression
fails instead of hanging.  Memory is measured (resident growth, /proc/self/statm), never time.
``bench/fuzz.py`` runs the same classes for longer.
"""

from __future__ import annotations

import os
import random
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from delp import Budget, BudgetExceeded, ContradictoryStrictPart, DelpError, Program, Reasoner
from delp.source import InputCap, InputTooLarge, decode, read_stdin
from helpers import PROGRAMS
from strategies import (
    HOSTILE_BUDGET,
    HOSTILE_CLI_BUDGET,
    BAD_UTF8,
    HOSTILE_TOKENS,
    bad_utf8,
    constants,
    contradictory,
    doubling,
    exploding_join,
    huge_arity,
    long_body,
    long_chain,
    long_names,
    lookalike_text,
    many_head_variables,
)

BUDGET = HOSTILE_BUDGET
CLI_BUDGET = HOSTILE_CLI_BUDGET
CLI_TIMEOUT = 60  # seconds: far above any run under CLI_BUDGET; reached only by a regression (a hang)
HOSTILE = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
PAPER_DIR = PROGRAMS / "paper"
PAPER = {p.name: p.read_text(encoding="utf-8") for p in sorted(PAPER_DIR.glob("*.delp"))}
EXPECT = re.compile(r"^%\s*expect:\s*(.+?)\s*=>", re.M)
PAGE = os.sysconf("SC_PAGE_SIZE")


def _help_options() -> set[str]:
    from delp.cli.main import cli  # type: ignore[import-not-found, unused-ignore]

    out = CliRunner().invoke(cli, ["query", "--help"], terminal_width=200).output
    return set(re.findall(r"(--[a-z][a-z-]*)", out))


QUERY_OPTIONS = _help_options()


def resident() -> int:
    with open("/proc/self/statm", "rb") as f:
        return int(f.read().split()[1]) * PAGE


# --- the law -----------------------------------------------------------------------------------------


def check_error(e: DelpError) -> str:
    """A reported error: a message; a budget names itself and hints at an option that exists."""
    text = str(e)
    assert text.strip(), f"{type(e).__name__} with an empty message"
    if isinstance(e, BudgetExceeded):
        assert e.what and e.what in text
        hints = [line for line in text.splitlines() if line.startswith("hint:")]
        assert hints, f"no hint: {text!r}"
        named = set(re.findall(r"(--[a-z][a-z-]*)", " ".join(hints)))
        assert named, f"the hint names no option: {text!r}"
        assert named <= QUERY_OPTIONS, f"the hint names {named - QUERY_OPTIONS}, not in `delp query --help`"
    return text


def outcome(text: str, queries, budget: Budget = BUDGET, grounding: str = "auto", base_dir=None) -> list:
    """Load ``text`` and ask each query: the outcomes (a status, or the error), every error checked."""
    try:
        r = Reasoner(Program.from_text(text, source="hostile.delp", base_dir=base_dir), budget=budget,
                     grounding=grounding)
    except DelpError as e:
        check_error(e)
        return [e]
    out: list = []
    for q in queries:
        try:
            lit = r.parse(q)
            if lit.is_ground:
                out.append(r.query(lit, explain=True).status)
            else:
                out.append([a.status for a in r.query_instances(lit)])
        except DelpError as e:
            check_error(e)
            out.append(e)
    return out


def budget_fired(results) -> list[str]:
    return [e.what for e in results if isinstance(e, BudgetExceeded)]


def run_cli(args, cwd=None, stdin=subprocess.DEVNULL) -> subprocess.CompletedProcess:
    p = subprocess.run([sys.executable, "-m", "delp", *args], cwd=cwd, stdin=stdin, capture_output=True,
                       text=True, errors="replace", timeout=CLI_TIMEOUT)
    assert p.returncode in (0, 1, 2, 3), (p.returncode, p.stderr[-2000:])
    assert "Traceback" not in p.stderr and "internal error" not in p.stderr, p.stderr[-2000:]
    if p.returncode:
        assert p.stderr.strip(), "a failure without a message"
    return p


# --- bytes -------------------------------------------------------------------------------------------


@HOSTILE
@given(bad_utf8())
def test_bad_byte_reported_at_its_line_and_column(case):
    data, line, column = case
    with pytest.raises(DelpError) as e:
        decode(data, "bytes.delp")
    assert (e.value.position.line, e.value.position.column) == (line, column)
    assert f"bytes.delp:{line}:{column}:" in check_error(e.value)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "bad.delp"
        path.write_bytes(data)
        with pytest.raises(DelpError) as e:
            Program.from_files([path])
        assert f"{path}:{line}:{column}:" in check_error(e.value)


@HOSTILE
@given(st.binary(max_size=300))
def test_random_bytes_from_a_file(data):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "random.delp"
        path.write_bytes(data)
        try:
            prog = Program.from_files([path])
        except DelpError as e:
            check_error(e)
            return
    outcome(str(prog), ["p", "q(a)"])


# --- text --------------------------------------------------------------------------------------------


@HOSTILE
@given(st.lists(st.sampled_from(HOSTILE_TOKENS), max_size=60))
def test_token_soup(tokens):
    outcome(" ".join(tokens), ["p", "q(a)", "r(X, Y)"])


def _mutate(text: str, ops: list[tuple[int, int, int, str]]) -> str:
    for kind, pos, length, piece in ops:
        pos = pos % (len(text) + 1)
        if kind == 0:  # delete
            text = text[:pos] + text[pos + length:]
        elif kind == 1:  # insert
            text = text[:pos] + piece + text[pos:]
        elif kind == 2:  # duplicate
            text = text[:pos] + text[pos:pos + length] + text[pos:]
        else:  # truncate
            text = text[:pos]
    return text


MUTATIONS = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 10**6), st.integers(0, 40),
                               st.sampled_from(["", ".", "~", "(", ")", ",", "X", "-<", "<-", "%", "\n", "#include"])),
                     min_size=1, max_size=4)


@HOSTILE
@given(st.sampled_from(sorted(PAPER)), MUTATIONS)
def test_mutated_and_truncated_paper_programs(name, ops):
    text = PAPER[name]
    queries = EXPECT.findall(text)[:3] or ["choose(box1)"]
    outcome(_mutate(text, ops), queries, base_dir=PAPER_DIR)


@HOSTILE
@given(st.data())
def test_unicode_lookalikes(data):
    name = data.draw(st.sampled_from(["example1.delp", "example3_facts.delp", "rules.delp"]))
    text = data.draw(lookalike_text(PAPER[name]))
    outcome(text, ["choose(box1)", "pref(box1, box3)"], base_dir=PAPER_DIR)


def test_lookalike_arrows_and_negations_are_the_paper_notation():
    """∼ ¬ –≺ ← are DeLP's own notation (delp/grammar.lark): the same program as ~ -< <-."""
    ascii_ = Program.from_text("b. ~a <- b. c -< b. ~c -< b, d. d -< b.")
    paper = Program.from_text("b. ∼a ← b. c –≺ b. ¬c –≺ b, d. d -< b.")
    assert str(ascii_) == str(paper)


@pytest.mark.parametrize("char", ["\u200b", "\u202e", "\u200f", "ａ", "а", "～", "。"])
def test_a_lookalike_in_a_clause_is_an_error_or_another_name(char):
    """A look-alike is never read as the character it resembles: an error, or a name of its own."""
    try:
        prog = Program.from_text(f"p{char}(k).")
    except DelpError as e:
        check_error(e)
        return
    assert str(prog) != "p(k)."


# --- size --------------------------------------------------------------------------------------------


# A strict body of n literals costs O(n**2) time and memory in the consistency check of loading in demand
# mode (delp/consistency.py plans a join per body position, outside any budget check: 4 s and 120 MiB at
# n = 1,000, 37 s at 5,000 on the test machine, under seconds=5); kept at 500 here (grounded in full), and
# tested by test_consistency_check_of_a_long_strict_body_within_the_memory_budget.
@pytest.mark.parametrize("build, n, defeasible", [
    (long_body, 5_000, True), (long_body, 500, False), (long_chain, 5_000, True), (long_chain, 5_000, False),
    (many_head_variables, 2_000, True), (huge_arity, 5_000, True), (long_names, 100_000, True)])
def test_deep_wide_and_long_programs(build, n, defeasible):
    text, queries = build(n, defeasible) if build in (long_body, long_chain) else build(n)
    results = outcome(text, queries)
    for r in results:
        if isinstance(r, BudgetExceeded):  # a body or a chain of n literals: n arguments on the way
            assert r.what.startswith("arguments built"), r
    if not defeasible:  # strict: no argument needed, the answer is YES
        assert str(results[0]) == "YES"
    if build in (huge_arity, long_names):
        assert [str(s) for s in results] == ["YES", "YES"]


@pytest.mark.parametrize("depth", [64, 65])
def test_include_depth(tmp_path, depth):
    """A chain of ``depth`` files (``depth - 1`` nested includes): at most 64 files in one chain."""
    for i in range(depth - 1):
        (tmp_path / f"i{i}.delp").write_text(f'#include "i{i + 1}.delp".\n')
    (tmp_path / f"i{depth - 1}.delp").write_text("p.\n")
    if depth <= 64:
        assert str(Program.from_files([tmp_path / "i0.delp"])).strip() == "p."
    else:
        with pytest.raises(DelpError, match="nested more than 64"):
            Program.from_files([tmp_path / "i0.delp"])


def test_input_cap_over_a_diamond_of_includes(tmp_path):
    """Each file includes the next twice: 2**30 inclusions, but the cap counts every byte read."""
    for i in range(30):
        (tmp_path / f"d{i}.delp").write_text(f'#include "d{i + 1}.delp".\n#include "d{i + 1}.delp".\n')
    (tmp_path / "d30.delp").write_text("p.\n")
    with pytest.raises(InputTooLarge) as e:
        Program.from_files([tmp_path / "d0.delp"], max_input_bytes=20_000)
    assert "--max-input-bytes" in check_error(e.value)


# --- contradictions ----------------------------------------------------------------------------------


@HOSTILE
@given(st.integers(0, 300), st.lists(st.sampled_from(["b.", "c <- b.", "~c <- a0.", "d -< c."]), max_size=4))
def test_contradictory_strict_parts(n, extra):
    text, queries = contradictory(n)
    results = outcome(text + "\n" + " ".join(extra), queries)
    e = results[0]
    assert isinstance(e, ContradictoryStrictPart), e
    text = str(e)
    assert "contradictory" in text and f"a{n}" in text and f"~a{n}" in text


def test_contradiction_found_in_demand_mode_explains_itself():
    text = constants(30) + "\np <- c(X1), c(X2), c(X3).\n~p."  # 27,000 strict instances > 20,000
    results = outcome(text, ["p"])
    assert isinstance(results[0], ContradictoryStrictPart)


MEASURE = """
import ctypes, gc, json, sys
from delp import Budget, BudgetExceeded, ContradictoryStrictPart, DelpError, Program, Reasoner

def status(key):
    with open("/proc/self/status") as f:
        return next(int(l.split()[1]) * 1024 for l in f if l.startswith(key))

def start():
    \"\"\"The resident bytes now, with the peak reset to them and freed memory given back.\"\"\"
    gc.collect()
    ctypes.CDLL("libc.so.6").malloc_trim(0)
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    return status("VmRSS:")

def report(base, **kw):
    print(json.dumps(dict(kw, grown_mb=(status("VmHWM:") - base) / 2**20)))
"""


def measured(code: str) -> dict:
    """Run ``code`` after `MEASURE` in a fresh interpreter (memory freed before is not reused, so the peak
    it reports is the growth of what ``code`` does); its report, a dict with ``grown_mb`` (MiB)."""
    import json

    p = subprocess.run([sys.executable, "-c", MEASURE + code], capture_output=True, text=True, timeout=CLI_TIMEOUT)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


needs_proc = pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="needs Linux /proc")


@needs_proc
def test_contradiction_explanation_within_the_memory_budget():
    got = measured("""
text = " ".join(f"c(k{i})." for i in range(30)) + " p <- c(X1), c(X2), c(X3), c(X4). ~p."  # 810,000 instances
try:
    Reasoner(Program.from_text(text), budget=Budget(max_ground_rules=400_000, max_memory_mb=16))
except ContradictoryStrictPart as e:
    base = start()
    try:
        str(e)
        what = ""
    except BudgetExceeded as b:
        what = b.what
    report(base, what=what)
""")
    assert got["grown_mb"] < 16 + 32, got


@needs_proc
def test_loading_many_facts_within_the_memory_budget():
    got = measured("""
prog = Program.from_text("".join(f"f(k{i}, k{i + 1}).\\n" for i in range(15_000)))
base = start()
try:
    Reasoner(prog, budget=Budget(max_memory_mb=1))
    what = ""
except BudgetExceeded as e:
    what = e.what
report(base, what=what)
""")
    # the memory is read every 5 ms at the budget checks (every 4,096 facts while they are indexed): the
    # growth stops within a few MiB of the budget, not at the ~33 MiB that loading these facts takes
    assert got["what"].startswith("memory") and got["grown_mb"] < 1 + 16, got


@needs_proc
def test_consistency_check_of_a_long_strict_body_within_the_memory_budget():
    got = measured("""
body = ", ".join(f"a{i}" for i in range(600))
prog = Program.from_text(f"p <- {body}. " + " ".join(f"a{i}." for i in range(600)))
base = start()
try:
    Reasoner(prog, budget=Budget(max_memory_mb=8), grounding="demand")  # Π checked by delp.consistency
    what = ""
except BudgetExceeded as e:
    what = e.what
report(base, what=what)
""")
    assert got["grown_mb"] < 8 + 16, got


# --- exploding programs ------------------------------------------------------------------------------


def test_grounding_blowup_is_stopped_by_the_ground_rule_budget():
    text, queries = exploding_join(5, 30, query_bound=True)  # 24,300,000 instances reached by p
    before = resident()
    results = outcome(text, queries)
    assert str(results[0]) == "YES"  # bound: one instance
    assert budget_fired(results[1:]) == ["ground rule instances"]
    assert resident() - before < (BUDGET.max_memory_mb + 64) * 2**20


def test_grounding_blowup_in_full_grounding_is_stopped_when_loading():
    text, _ = exploding_join(5, 30, query_bound=False)
    results = outcome(text, ["p"], grounding="full")
    assert budget_fired(results) == ["ground rule instances"]


def test_strict_blowup_is_stopped_when_loading():
    text = constants(30) + "\nr(X1, X2, X3, X4, X5) <- c(X1), c(X2), c(X3), c(X4), c(X5)."
    assert budget_fired(outcome(text, ["r(k1, k2, k3, k4, k5)"])) == ["ground rule instances"]


def test_query_with_many_instances_hints_at_an_option():
    text, _ = exploding_join(5, 30, query_bound=False)
    outcome(text, ["r(X1, X2, X3, X4, X5)"])


@pytest.mark.parametrize("k", [20, 30, 60])
def test_doubling_arguments_are_stopped_by_the_argument_budget(k):
    text, queries = doubling(k)  # 2**k arguments for q_k
    before = resident()
    results = outcome(text, queries)
    assert [w.split(" (")[0] for w in budget_fired(results)] == ["arguments built"]
    assert resident() - before < (BUDGET.max_memory_mb + 64) * 2**20


def test_memory_budget_stops_a_blowup_the_other_budgets_allow():
    """With every count budget out of reach, the memory budget is the one that fires, and the process
    grows by no more than it allows (plus what can be allocated between two reads of it)."""
    limit = 48
    budget = Budget(max_ground_rules=10**9, max_arguments=10**9, max_candidates=10**9, max_tree_nodes=10**9,
                    max_activation_sets=10**9, seconds=300, max_memory_mb=limit)
    text, _ = exploding_join(5, 30, query_bound=False)
    before = resident()
    results = outcome(text, ["p"], budget=budget, grounding="demand")
    grown = resident() - before
    assert [w.split(" (")[0] for w in budget_fired(results)] == ["memory"]
    assert grown < (limit + 64) * 2**20, grown / 2**20


# --- special files -----------------------------------------------------------------------------------


@pytest.fixture
def specials(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    (tmp_path / "dir").mkdir()
    return {"fifo": fifo, "zero": Path("/dev/zero"), "dir": tmp_path / "dir", "null": Path("/dev/null")}


KINDS = {"fifo": "a FIFO", "zero": "a character device", "dir": "a directory", "null": "a character device"}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_special_files_are_refused(specials, tmp_path, kind):
    path = specials[kind]
    with pytest.raises(DelpError) as e:
        Program.from_files([path])
    assert KINDS[kind] in check_error(e.value)
    (tmp_path / "inc.delp").write_text(f'p.\n#include "{path}".\n')
    with pytest.raises(DelpError) as e:
        Program.from_files([tmp_path / "inc.delp"])
    assert "inc.delp:2:1:" in check_error(e.value) and KINDS[kind] in str(e.value)


def test_standard_input_from_an_endless_device_stops_at_the_cap():
    with open("/dev/zero", "rb") as zero:
        with pytest.raises(InputTooLarge) as e:
            read_stdin(InputCap(100_000), zero)
    assert "--max-input-bytes" in check_error(e.value)


def test_special_files_through_the_command_line(specials, tmp_path):
    (tmp_path / "inc.delp").write_text(f'#include "{specials["fifo"]}".\np.\n')
    for path in [*specials.values(), tmp_path / "inc.delp"]:
        p = run_cli(["query", str(path), "p", *CLI_BUDGET])
        assert p.returncode == 1 and "cannot read" in p.stderr
    with open("/dev/zero", "rb") as zero:
        p = run_cli(["query", "-", "p", "--max-input-bytes", "100000"], stdin=zero)
    assert p.returncode == 1 and "input cap" in p.stderr


# --- through the command line ------------------------------------------------------------------------


def _cli_cases() -> list[tuple[str, str, list[str], int | None]]:
    """(name, text, queries, expected exit code or None): one or two of each class, fixed."""
    rng = random.Random(17)
    soup = " ".join(rng.choice(HOSTILE_TOKENS) for _ in range(50))
    paper = PAPER["example1.delp"]
    cut = paper[: rng.randrange(len(paper))]
    looks = "".join(c if rng.random() > 0.02 else "\u200b" + c for c in paper)
    cases = [
        ("soup", soup, ["p"], None),
        ("truncated", cut, ["choose(box1)"], None),
        ("lookalikes", looks, ["choose(box1)"], None),
        ("long_body", *long_body(5_000), 3),
        ("chain", *long_chain(5_000, defeasible=False), 0),
        ("arity", *huge_arity(5_000), 0),
        ("names", *long_names(60_000), 0),  # an argument of argv: at most 128 KiB
        ("contradictory", *contradictory(200), 1),
        ("exploding", *exploding_join(5, 30, query_bound=False), 3),
        ("doubling", *doubling(40), 3),
    ]
    return cases


@pytest.mark.parametrize("name, text, queries, code", _cli_cases(), ids=lambda v: v if isinstance(v, str) and len(v) < 20 else "")
def test_hostile_programs_through_the_command_line(tmp_path, name, text, queries, code):
    path = tmp_path / f"{name}.delp"
    path.write_text(text, encoding="utf-8")
    p = run_cli(["query", str(path), *queries[:1], *CLI_BUDGET], cwd=PAPER_DIR)
    if code is not None:
        assert p.returncode == code, p.stderr[-1000:]


def test_bad_bytes_through_the_command_line(tmp_path):
    path = tmp_path / "bad.delp"
    path.write_bytes(b"p.\nq -< p.\n  r" + BAD_UTF8[0] + b".\n")
    p = run_cli(["query", str(path), "q"])
    assert p.returncode == 1 and f"{path}:3:4:" in p.stderr


@needs_proc
def test_parsing_a_large_file_within_the_memory_budget(tmp_path):
    path = tmp_path / "facts.delp"
    path.write_text("".join(f"f(k{i}, k{i + 1}).\n" for i in range(15_000)))  # 0.25 MiB
    got = measured(f"""
from delp.cli.main import main
base = start()
try:
    main(["query", {str(path)!r}, "f(k1, k2)", "--max-memory", "4"])
except SystemExit as e:
    report(base, code=e.code)
""")
    assert got["code"] in (0, 3)
    assert got["grown_mb"] < 4 + 16, got
