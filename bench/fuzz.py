"""A fuzzing campaign with hostile input: `python bench/fuzz.py --minutes 10 [--seed N]`.

The classes of tests/test_hostile.py (random and non-UTF-8 bytes, token soup, mutated and truncated paper
programs, Unicode look-alikes, deep nesting and long bodies, huge arities, very long names, contradictory
strict parts, exploding programs, special files), plus large program files, drawn from one seeded
`random.Random`, for as long as asked.  Every input runs in this process under a small `Budget` (with a
watchdog: a run past `HANG_SECONDS` is stopped and reported as a hang), and every `--cli-every`-th input of
a class also through the command line (``python -m delp query``) in a child process with a timeout.

The law checked, as in the tests: an answer, or a `DelpError` with a message (a `BudgetExceeded` naming
its budget and hinting at an option of ``delp query --help``); never another exception, never a hang;
through the command line an exit code in {0, 1, 2, 3} and no traceback or internal error on standard
error.  Also checked: the budget an exploding program should hit is the one that fires, a bad byte is
reported at its line and column, the process grows by no more than the memory budget (plus a margin), and
a run stays within a few times its time budget (reported, as measured on this machine).

The report (per class: inputs tried, outcomes, error and budget kinds, failures, peak resident memory of
the command-line runs, read from each child's /proc/PID/status VmHWM or from /usr/bin/time) is printed as
Markdown; each failure is written to ``--out`` (default: $TMPDIR/delp-fuzz-failures) as the input and a note of
what went wrong, one reproducer per kind of failure and class (the first few).
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import os
import platform
import random
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from delp import BudgetExceeded, DelpError, Program, Reasoner  # noqa: E402
from delp.source import decode  # noqa: E402
from strategies import (  # noqa: E402  (plain builders; hypothesis is not used here)
    HOSTILE_BUDGET,
    HOSTILE_CLI_BUDGET,
    BAD_UTF8,
    HOSTILE_TOKENS,
    INVISIBLE,
    LOOKALIKES,
    constants,
    contradictory,
    doubling,
    exploding_join,
    huge_arity,
    long_body,
    long_chain,
    long_names,
    many_head_variables,
)

BUDGET = HOSTILE_BUDGET
CLI_BUDGET = HOSTILE_CLI_BUDGET
MEMORY_MARGIN_MB = 64  # what may be allocated between two reads of the memory budget, and the slack of RSS
HANG_SECONDS = 120  # a run this long (in process or through the command line) is a hang
OVERRUN = 3  # a run longer than OVERRUN * seconds + 2 (without BudgetExceeded) overran the time budget
PAPER_DIR = ROOT / "programs" / "paper"
PAPER = {p.name: p.read_text(encoding="utf-8") for p in sorted(PAPER_DIR.glob("*.delp"))}
# the paper's programs with their includes inlined, so that a mutated copy reads no file wherever it is
_INLINE = re.compile(r'^#include "([a-z0-9_]+\.delp)"\.$', re.M)
PAPER = {n: _INLINE.sub(lambda m: PAPER[m.group(1)], t) for n, t in PAPER.items()}
EXPECT = re.compile(r"^%\s*expect:\s*(.+?)\s*=>", re.M)
PAGE = os.sysconf("SC_PAGE_SIZE")
TIME = shutil.which("time") if Path("/usr/bin/time").exists() else None


@dataclass
class Case:
    """One hostile input: a program text (or bytes, or a path to a special file), the queries to ask,
    and what is expected of it."""

    text: str | bytes | None
    queries: list[str]
    path: str | None = None  # read this file instead (a special file, an include tree)
    expect_budget: str | None = None  # the budget that must fire (a prefix of BudgetExceeded.what)
    expect_position: tuple[int, int] | None = None  # a bad byte: its line and column
    expect_code: int | None = None  # through the command line
    cli_args: list[str] = field(default_factory=list)
    note: str = ""


# --- generators, one per class -----------------------------------------------------------------------

def g_bytes(rng: random.Random, tmp: Path) -> Case:
    if rng.random() < 0.5:
        return Case(bytes(rng.randrange(256) for _ in range(rng.randrange(400))), ["p", "q(a)"], note="random bytes")
    alphabet = "pqr(X, a).~-<\n\t é∼≺€𝔭"
    before = "".join(rng.choice(alphabet) for _ in range(rng.randrange(80)))
    bad = rng.choice(BAD_UTF8)
    after = "." + "".join(rng.choice(alphabet) for _ in range(rng.randrange(20)))
    lines = before.split("\n")
    return Case(before.encode() + bad + after.encode(), ["p"], expect_position=(len(lines), len(lines[-1]) + 1),
                expect_code=1, note=f"bad byte {bad.hex()}")


def g_soup(rng: random.Random, tmp: Path) -> Case:
    return Case(" ".join(rng.choice(HOSTILE_TOKENS) for _ in range(rng.randrange(120))), ["p", "q(a)", "r(X, Y)"])


def _mutate(rng: random.Random, text: str) -> str:
    for _ in range(rng.randint(1, 6)):
        pos = rng.randrange(len(text) + 1)
        kind = rng.randrange(4)
        n = rng.randrange(60)
        if kind == 0:
            text = text[:pos] + text[pos + n:]
        elif kind == 1:
            text = text[:pos] + rng.choice(["", ".", "~", "(", ")", ",", "X", "-<", "<-", "%", "\n", "#include", "@r", " not ", "not ~"]) + text[pos:]
        elif kind == 2:
            text = text[:pos] + text[pos:pos + n] + text[pos:]
        else:
            text = text[:pos]
    return text


def g_mutated(rng: random.Random, tmp: Path) -> Case:
    name = rng.choice(sorted(PAPER))
    text = PAPER[name]
    return Case(_mutate(rng, text), EXPECT.findall(text)[:3] or ["choose(box1)"], note=name)


def g_lookalikes(rng: random.Random, tmp: Path) -> Case:
    name = rng.choice(["example1.delp", "example2.delp", "example3_facts.delp", "rules.delp"])
    chars = list(PAPER[name])
    for _ in range(rng.randint(1, 20)):
        i = rng.randrange(len(chars))
        if chars[i] in LOOKALIKES and rng.random() < 0.7:
            chars[i] = rng.choice(LOOKALIKES[chars[i]])
        else:
            chars.insert(i, rng.choice(INVISIBLE))
    return Case("".join(chars), ["choose(box1)", "pref(box1, box3)"], note=name)


def _size(rng: random.Random, top: int) -> int:
    return int(10 ** rng.uniform(0, __import__("math").log10(top)))


def g_size(rng: random.Random, tmp: Path) -> Case:
    kind = rng.choice(["body", "strict body", "chain", "strict chain", "head variables", "arity", "names"])
    if kind == "body":
        n = _size(rng, 5_000)
        text, qs = long_body(n)
    elif kind == "strict body":  # O(n**2) while loading (bounded by the budgets, not linear: docs/hostile.md); kept small
        n = _size(rng, 1_000)
        text, qs = long_body(n, defeasible=False)
    elif kind == "chain":
        n = _size(rng, 5_000)
        text, qs = long_chain(n)
    elif kind == "strict chain":
        n = _size(rng, 5_000)
        text, qs = long_chain(n, defeasible=False)
    elif kind == "head variables":
        n = _size(rng, 2_000)
        text, qs = many_head_variables(n)
    elif kind == "arity":
        n = _size(rng, 5_000)
        text, qs = huge_arity(n)
    else:
        n = _size(rng, 100_000)
        text, qs = long_names(n)
    return Case(text, qs, note=f"{kind} n={n}")


def g_contradictory(rng: random.Random, tmp: Path) -> Case:
    n = rng.randrange(500)
    text, qs = contradictory(n)
    extra = " ".join(rng.choice(["b.", "c <- b.", "~c <- a0.", "d -< c.", "e(X) <- f(X).", "f(k1)."]) for _ in range(rng.randrange(5)))
    if rng.random() < 0.3:  # a contradiction reached only through many instances (demand mode)
        w = rng.randint(2, 4)
        text = constants(rng.randint(5, 30)) + " p <- " + ", ".join(f"c(X{i})" for i in range(w)) + ". ~p."
        return Case(text, ["p"], expect_code=1, note=f"contradiction through a join of width {w}")
    return Case(text + "\n" + extra, qs, expect_code=1, note=f"strict chain n={n}")


def g_exploding(rng: random.Random, tmp: Path) -> Case:
    if rng.random() < 0.5:
        w, n = rng.randint(3, 6), rng.randint(20, 40)
        if n ** w <= 20_000:
            w = 5
        text, qs = exploding_join(w, n, query_bound=False)
        if rng.random() < 0.2:  # a query with every variable free: n**w > 100,000 instances to ask
            w = max(w, 4)
            text, _ = exploding_join(w, n, query_bound=False)
            qs = ["r(" + ", ".join(f"X{i}" for i in range(1, w + 1)) + ")"]
            return Case(text, qs, expect_budget="ground", expect_code=3, note=f"query of {n}**{w} instances")
        return Case(text, qs, expect_budget="ground rule instances", expect_code=3, note=f"join width {w} over {n}")
    k = rng.randint(14, 80)
    text, qs = doubling(k)
    return Case(text, qs, expect_budget="arguments built", expect_code=3, note=f"doubling k={k}")


def g_special(rng: random.Random, tmp: Path) -> Case:
    d = Path(tempfile.mkdtemp(dir=tmp))
    kind = rng.choice(["fifo", "zero", "null", "dir", "include fifo", "include zero", "include dir", "include chain",
                       "diamond", "stdin zero"])
    fifo = d / "fifo"
    os.mkfifo(fifo)
    (d / "dir").mkdir()
    target = {"fifo": str(fifo), "zero": "/dev/zero", "null": "/dev/null", "dir": str(d / "dir")}
    if kind in target:
        return Case(None, ["p"], path=target[kind], expect_code=1, note=kind)
    if kind.startswith("include ") and kind != "include chain":
        (d / "inc.delp").write_text(f'p.\n#include "{target[kind.split()[1]]}".\n')
        return Case(None, ["p"], path=str(d / "inc.delp"), expect_code=1, note=kind)
    if kind == "include chain":
        depth = rng.randint(60, 70)
        for i in range(depth - 1):
            (d / f"i{i}.delp").write_text(f'#include "i{i + 1}.delp".\n')
        (d / f"i{depth - 1}.delp").write_text("p.\n")
        return Case(None, ["p"], path=str(d / "i0.delp"), expect_code=0 if depth <= 64 else 1, note=f"{depth} files")
    if kind == "diamond":  # 2**30 inclusions; the input cap ends it (a small one: see the report)
        for i in range(30):
            (d / f"d{i}.delp").write_text(f'#include "d{i + 1}.delp".\n#include "d{i + 1}.delp".\n')
        (d / "d30.delp").write_text("p.\n")
        cap = rng.choice([10_000, 50_000, 100_000])
        return Case(None, ["p"], path=str(d / "d0.delp"), expect_code=1, cli_args=["--max-input-bytes", str(cap)],
                    note=f"diamond, cap {cap}")
    return Case(None, ["p"], path="-", expect_code=1, cli_args=["--max-input-bytes", "100000"], note="stdin /dev/zero")


def g_large(rng: random.Random, tmp: Path) -> Case:
    """A large program file of facts (legal, under the input cap): the memory budget should bound it."""
    n = rng.choice([10_000, 20_000, 40_000])
    text = "".join(f"f(k{i}, k{i + 1}).\n" for i in range(n))
    return Case(text, ["f(k1, k2)"], cli_args=["--max-memory", "16"], note=f"{n} facts, {len(text) / 2**20:.1f} MiB")


CLASSES = {
    "bytes": g_bytes, "token soup": g_soup, "mutated paper": g_mutated, "look-alikes": g_lookalikes,
    "size": g_size, "contradictory": g_contradictory, "exploding": g_exploding, "special files": g_special,
    "large file": g_large,
}
CLI_ONLY = {"large file"}  # the memory it measures is the child's


# --- running -----------------------------------------------------------------------------------------

class Hang(BaseException):
    pass


def _alarm(signum, frame):
    raise Hang()


def status_kb(pid: str, key: str) -> int | None:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(key):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def reset_peak() -> int:
    """Give freed memory back and reset this process's peak resident size; the resident KiB now."""
    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass
    return status_kb("self", "VmRSS:") or 0


def help_options() -> set[str]:
    out = subprocess.run([sys.executable, "-P", "-m", "delp", "query", "--help"], capture_output=True, text=True,
                         env=dict(os.environ, COLUMNS="200")).stdout
    return set(re.findall(r"(--[a-z][a-z-]*)", out))


OPTIONS: set[str] = set()


def law(e: DelpError) -> str | None:
    """What is wrong with a reported error, or None."""
    try:
        text = str(e)
    except BaseException as x:  # noqa: BLE001 - str() of a DelpError must not fail
        return f"str() of {type(e).__name__} raised {type(x).__name__}: {str(x).splitlines()[0]}"
    if not text.strip():
        return f"{type(e).__name__} with an empty message"
    if isinstance(e, BudgetExceeded):
        hints = " ".join(l for l in text.splitlines() if l.startswith("hint:"))
        named = set(re.findall(r"(--[a-z][a-z-]*)", hints))
        if not named:
            return f"budget '{e.what}': the hint names no option"
        if not named <= OPTIONS:
            return f"budget '{e.what}': the hint names {sorted(named - OPTIONS)}, not in delp query --help"
    return None


def kind_of(e: DelpError) -> str:
    return f"budget: {e.what.split(' (')[0]}" if isinstance(e, BudgetExceeded) else type(e).__name__


@dataclass
class Stats:
    tried: int = 0
    cli: int = 0
    outcomes: Counter = field(default_factory=Counter)
    cli_codes: Counter = field(default_factory=Counter)
    failures: Counter = field(default_factory=Counter)
    peaks_kb: list = field(default_factory=list)  # the command-line runs' peak resident size
    cli_too_long: int = 0  # inputs not run through the command line: a query longer than one argument may be
    grown_mb: float = 0.0  # the largest in-process growth


def in_process(case: Case, st: Stats) -> list[str]:
    """Run ``case`` here; the failures (law broken) found."""
    bad: list[str] = []
    base = reset_peak()
    t = time.monotonic()
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_SECONDS)
    fired: list[str] = []
    try:
        try:
            if case.path is not None:
                if case.path == "-":
                    with open("/dev/zero", "rb") as zero:
                        from delp.source import InputCap, read_stdin

                        read_stdin(InputCap(100_000), zero)
                    raise AssertionError("read /dev/zero to the end")
                prog = Program.from_files([case.path], max_input_bytes=int(dict(zip(case.cli_args[::2], case.cli_args[1::2])).get("--max-input-bytes", 64 << 20)))
            elif isinstance(case.text, bytes):
                prog = Program.from_text(decode(case.text, "fuzz.delp"), source="fuzz.delp")
            else:
                prog = Program.from_text(case.text, source="fuzz.delp", base_dir=PAPER_DIR)
            r = Reasoner(prog, budget=BUDGET)
            for q in case.queries:
                try:
                    lit = r.parse(q)
                    if lit.is_ground:
                        st.outcomes[f"answer {r.query(lit, explain=True).status.value}"] += 1
                    else:
                        r.query_instances(lit)
                        st.outcomes["answers (instances)"] += 1
                except DelpError as e:
                    st.outcomes[kind_of(e)] += 1
                    if isinstance(e, BudgetExceeded):
                        fired.append(e.what)
                    if (w := law(e)) is not None:
                        bad.append(w)
        except DelpError as e:
            st.outcomes[kind_of(e)] += 1
            if isinstance(e, BudgetExceeded):
                fired.append(e.what)
            if (w := law(e)) is not None:
                bad.append(w)
            if case.expect_position is not None:
                pos = getattr(e, "position", None)
                if pos is None or (pos.line, pos.column) != case.expect_position:
                    bad.append(f"bad byte reported at {pos}, put at {case.expect_position}")
        else:
            if case.expect_position is not None:
                bad.append("a bad byte was accepted")
    except Hang:
        bad.append(f"hang: still running after {HANG_SECONDS} s")
    except Exception as e:  # noqa: BLE001 - the point: no other exception may escape
        bad.append(f"{type(e).__name__} escaped: {str(e).splitlines()[0] if str(e) else ''}")
    finally:
        signal.alarm(0)
    elapsed = time.monotonic() - t
    grown = ((status_kb("self", "VmHWM:") or 0) - base) / 1024
    st.grown_mb = max(st.grown_mb, grown)
    if grown > BUDGET.max_memory_mb + MEMORY_MARGIN_MB:
        bad.append(f"memory: grew by {grown:.0f} MiB, budget {BUDGET.max_memory_mb:g}")
    if elapsed > OVERRUN * BUDGET.seconds + 2 and not any(w.startswith("seconds") for w in fired):
        bad.append(f"time: {elapsed:.0f} s under a budget of {BUDGET.seconds:g} s per load or query")
    if case.expect_budget and not any(w.startswith(case.expect_budget) for w in fired):
        bad.append(f"expected the budget '{case.expect_budget}', got {fired or 'none'}")
    return bad


CLI_BASE_KB: list[int] = []
MAX_ARG_BYTES = 128 * 1024  # Linux's MAX_ARG_STRLEN: the longest single argument exec accepts


def through_cli(case: Case, file: Path | None, st: Stats) -> list[str]:
    bad: list[str] = []
    target = case.path if case.path is not None else str(file)
    args = [sys.executable, "-P", "-m", "delp", "query", target, *case.queries[:1], *CLI_BUDGET, *case.cli_args]
    if any(len(os.fsencode(a)) >= MAX_ARG_BYTES for a in args):
        st.cli_too_long += 1  # Linux refuses a single argument this long (E2BIG): no command line can say it
        return bad
    out = tempfile.NamedTemporaryFile(prefix="fuzz-time", delete=False)
    out.close()
    cmd = [TIME, "-f", "%M", "-o", out.name, *args] if TIME else args
    stdin = open("/dev/zero", "rb") if case.path == "-" else subprocess.DEVNULL
    try:
        p = subprocess.Popen(cmd, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=PAPER_DIR)
        peak = 0
        deadline = time.monotonic() + HANG_SECONDS
        while p.poll() is None and time.monotonic() < deadline and not TIME:
            peak = max(peak, status_kb(str(p.pid), "VmHWM:") or 0)  # read while it runs
            time.sleep(0.01)
        try:
            stdout, stderr = p.communicate(timeout=max(deadline - time.monotonic(), 1))
        except subprocess.TimeoutExpired:
            p.kill()
            stdout, stderr = p.communicate()
            bad.append(f"cli hang: still running after {HANG_SECONDS} s")
    finally:
        if stdin is not subprocess.DEVNULL:
            stdin.close()
    if TIME:
        try:
            peak = int(Path(out.name).read_text().split()[-1])
        except (ValueError, IndexError):
            peak = 0
    os.unlink(out.name)
    err = stderr.decode("utf-8", "replace")
    code = p.returncode
    st.cli += 1
    st.cli_codes[code] += 1
    if peak:
        st.peaks_kb.append(peak)
    if code not in (0, 1, 2, 3) and not bad:
        bad.append(f"cli exit {code}: {err.strip().splitlines()[-1] if err.strip() else ''}")
    if "Traceback" in err or "internal error" in err:
        bad.append(f"cli traceback or internal error: {err.strip().splitlines()[-1]}")
    if code and not err.strip():
        bad.append(f"cli exit {code} without a message")
    if case.expect_code is not None and code != case.expect_code and code in (0, 1, 2, 3):
        bad.append(f"cli exit {code}, expected {case.expect_code}: {err.strip().splitlines()[0] if err.strip() else ''}")
    limit = float(dict(zip(case.cli_args[::2], case.cli_args[1::2])).get("--max-memory", 512))
    # the memory budget bounds each phase (parsing, loading, each query) by its own growth, and what a
    # phase builds stays: a whole run may grow by (2 + queries) budgets (docs/cli.md)
    phases = 2 + len(case.queries[:1])  # the command line asks the first query only
    if peak and CLI_BASE_KB and (peak - CLI_BASE_KB[0]) / 1024 > phases * limit + MEMORY_MARGIN_MB / 4:
        bad.append(f"cli memory: peak {peak / 1024:.0f} MiB, {(peak - CLI_BASE_KB[0]) / 1024:.0f} MiB over a "
                   f"startup of {CLI_BASE_KB[0] / 1024:.0f} MiB, under --max-memory {limit:g}")
    return bad


def save(out: Path, cls: str, i: int, case: Case, file: Path | None, problems: list[str], saved: Counter) -> None:
    for w in problems:
        sig = (cls, re.sub(r"\d+", "N", w)[:80])
        saved[sig] += 1
        if saved[sig] > 3:
            continue
        stem = out / f"{cls.replace(' ', '_')}-{i:05d}"
        if case.text is not None:
            data = case.text if isinstance(case.text, bytes) else case.text.encode("utf-8", "surrogatepass")
            stem.with_suffix(".delp").write_bytes(data)
        stem.with_suffix(".txt").write_text(
            f"class: {cls}\nnote: {case.note}\nqueries: {case.queries}\npath: {case.path}\ncli args: {case.cli_args}\n"
            f"problems:\n" + "".join(f"  {p}\n" for p in problems)
            + f"reproduce: python -m delp query {case.path or stem.with_suffix('.delp')} {' '.join(repr(q) for q in case.queries[:1])} "
            + " ".join(CLI_BUDGET + case.cli_args) + "\n"
        )
        break


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=17)
    ap.add_argument("--cli-every", type=int, default=4, help="run every Nth input of a class through the CLI too")
    ap.add_argument("--out", type=Path, default=Path(tempfile.gettempdir()) / "delp-fuzz-failures",
                    help="where reproducers go (default: %(default)s)")
    a = ap.parse_args()
    OPTIONS.update(help_options())
    a.out.mkdir(parents=True, exist_ok=True)
    rng = random.Random(a.seed)
    stats = {c: Stats() for c in CLASSES}
    saved: Counter = Counter()
    problems_total: dict[str, Counter] = defaultdict(Counter)
    end = time.monotonic() + a.minutes * 60
    start = time.monotonic()
    base = Stats()
    with tempfile.TemporaryDirectory(prefix="delp-fuzz-") as tmpd:
        tmp = Path(tmpd)
        (tmp / "base.delp").write_text("p.\n")
        through_cli(Case(None, ["p"], path=str(tmp / "base.delp")), None, base)
        CLI_BASE_KB.extend(base.peaks_kb[:1])
        i = 0
        while time.monotonic() < end:
            for cls, gen in CLASSES.items():
                if time.monotonic() >= end:
                    break
                i += 1
                st = stats[cls]
                case = gen(rng, tmp)
                st.tried += 1
                file = None
                if case.text is not None:
                    file = tmp / f"case{i}.delp"
                    file.write_bytes(case.text if isinstance(case.text, bytes) else case.text.encode("utf-8", "surrogatepass"))
                problems = [] if cls in CLI_ONLY else in_process(case, st)
                if cls in CLI_ONLY or st.tried % a.cli_every == 1 or a.cli_every == 1:
                    problems += through_cli(case, file, st)
                for w in problems:
                    st.failures[re.sub(r"\d+(\.\d+)?", "N", w)[:100]] += 1
                    problems_total[cls][w] += 1
                if problems:
                    save(a.out, cls, i, case, file, problems, saved)
                if file is not None:
                    file.unlink()
    report(stats, a, time.monotonic() - start, base)


def report(stats: dict[str, Stats], a, seconds: float, base: Stats) -> None:
    startup = f"  Command-line startup peak RSS: {base.peaks_kb[0] / 1024:.0f} MiB." if base.peaks_kb else ""
    print(f"# delp fuzz campaign\n\n`python bench/fuzz.py --minutes {a.minutes:g} --seed {a.seed} --cli-every {a.cli_every}`: "
          f"{seconds / 60:.1f} minutes ({platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, {platform.platform()}).{startup}")
    print(f"\nIn-process budget: {BUDGET}.  Peak RSS measured with {'/usr/bin/time -f %M' if TIME else '/proc/PID/status VmHWM'}.\n")
    print("| class | inputs | CLI runs | CLI exit codes | CLI peak RSS MiB (median / max) | largest in-process growth MiB | failures |")
    print("|---|---:|---:|---|---|---:|---:|")
    for cls, st in stats.items():
        codes = ", ".join(f"{k}: {v}" for k, v in sorted(st.cli_codes.items()))
        peaks = f"{statistics.median(st.peaks_kb) / 1024:.0f} / {max(st.peaks_kb) / 1024:.0f}" if st.peaks_kb else "-"
        cli = f"{st.cli} ({st.cli_too_long} too long for a command line)" if st.cli_too_long else f"{st.cli}"
        print(f"| {cls} | {st.tried} | {cli} | {codes} | {peaks} | {st.grown_mb:.0f} | {sum(st.failures.values())} |")
    print("\n## Outcomes per class (in process: one per query, or one for an error when loading)\n")
    for cls, st in stats.items():
        shown = "; ".join(f"{k} {v}" for k, v in st.outcomes.most_common())
        print(f"- **{cls}**: {shown or '(command line only)'}")
    print("\n## Failures (kinds; reproducers in " + str(a.out.relative_to(ROOT) if a.out.is_relative_to(ROOT) else a.out) + ")\n")
    any_ = False
    for cls, st in stats.items():
        for w, n in st.failures.most_common():
            any_ = True
            print(f"- {cls}: {w} — {n}×")
    if not any_:
        print("none")


if __name__ == "__main__":
    main()
