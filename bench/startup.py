"""Start-up: the whole-process time of `delp` commands against a bare `python -c pass` of the same interpreter.

The target (issue 20): ``delp query programs/paper/example1.delp "choose(box1)"``, as a whole process,
within 3x of ``python -c pass``.  Every command of README.md's *Using it* block is measured too, with
``delp --version`` and ``python -m delp``.

Each command runs ``repeat`` times (after one run not counted, which writes the byte-code and the parser's
cache), each run paired with a run of ``python -c pass`` just before it, so that a drift of the machine's
speed touches both; reported: the median wall time, the median CPU time (user + system of the child), and
the median of the pairs' wall-time ratios.  The children run without ``PYTHONDONTWRITEBYTECODE`` (the usual
situation: ``pip install .`` writes the ``.pyc`` files, an editable install writes them on first import);
the target is measured once more with ``PYTHONDONTWRITEBYTECODE=1`` and, for an editable install, the
byte-code of delp's own modules removed first (Python reads byte-code that is there; with the variable
always set, an editable install has none and compiles delp's sources at every start).  Then ``python -X importtime -c "import delp.cli.main"``: the modules that
cost the most (each the least of several runs).

``delp serve`` is timed until it first answers ``GET /health`` (it then runs until stopped); ``delp repl``
reads an empty standard input (it starts, reads the program and ends); ``delp simulate`` writes its files
into the temporary directory the commands run in (with ``programs/`` linked into it).

Run: ``python bench/startup.py [--repeat N]`` (writes its section of docs/benchmarks.md); bench/run.py
includes it.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shlex
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TITLE = "## Start-up (whole process)"
TARGET = 'delp query programs/paper/example1.delp "choose(box1)"'
RATIO_TARGET = 3.0
# what the stack puts under the target, each a whole process: the console script pip writes imports `re`
# before anything of delp's; click is the CLI's library; dataclasses (with the inspect module it imports)
# is the public API's value classes; then delp's engine, and its command line
FLOORS = [
    'python -c "import re"',
    'python -c "import re, click"',
    'python -c "import re, dataclasses"',
    'python -c "import re, delp"',
    'python -c "import re, delp.cli.main"',
]


def readme_commands() -> list[str]:
    """The commands of README.md's *Using it* block, as written there (comments dropped)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(r"^## Using it\n.*?```sh\n(.*?)```", text, flags=re.S | re.M)
    if not m:
        raise SystemExit("README.md has no 'Using it' block of commands")
    out = []
    for line in m.group(1).splitlines():
        words = shlex.split(line, comments=True)
        if not words or words[0] not in ("delp", "python"):
            continue
        if words[:3] == ["python", "-m", "delp"] and words[3:4] == ["..."]:
            continue  # "the same, as a module": measured below with the target's query
        out.append(shlex.join(words))
    return out


def _delp() -> list[str]:
    exe = shutil.which("delp", path=os.path.dirname(sys.executable))
    return [exe] if exe else [sys.executable, "-m", "delp"]


def _argv(command: str) -> list[str]:
    words = shlex.split(command)
    if words[0] == "delp":
        return _delp() + words[1:]
    if words[0] == "python":
        return [sys.executable] + words[1:]
    return words


def _env(dont_write_bytecode: bool) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(NO_COLOR="1", COLUMNS="100")
    if dont_write_bytecode:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _clean(cwd: Path) -> None:
    """Remove what an earlier run wrote (`delp simulate` does not overwrite its files)."""
    for p in cwd.iterdir():
        if p.name == "programs":
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


def run_once(command: str, cwd: Path, env: dict[str, str]) -> tuple[float, float, int]:
    """One whole run: wall seconds, CPU seconds of the child, exit code."""
    _clean(cwd)
    argv = _argv(command)
    serve = argv[len(_delp()):][:1] == ["serve"]
    port = _free_port() if serve else 0
    if serve:
        argv += ["--port", str(port), "--log-level", "warning"]
    cpu = _children_cpu()
    t = time.perf_counter()
    p = subprocess.Popen(argv, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    if serve:  # until it answers: then stop it (its CPU is counted up to the end of the process)
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/health", timeout=1) as r:
                    json.load(r)
                break
            except OSError:
                if p.poll() is not None or time.monotonic() > deadline:
                    break
                time.sleep(0.002)
        wall = time.perf_counter() - t
        p.send_signal(signal.SIGINT)
        p.wait(timeout=60)
        return wall, _children_cpu() - cpu, 0 if p.returncode in (0, -signal.SIGINT, 130) else p.returncode
    p.wait(timeout=600)
    return time.perf_counter() - t, _children_cpu() - cpu, p.returncode


def _drop_bytecode() -> bool:
    """With an editable install (delp's modules are this checkout's), remove the byte-code of delp's own
    modules, so that the runs under PYTHONDONTWRITEBYTECODE=1 compile them as they would if it had always
    been set (Python still reads byte-code that is there).  The runs after it write it again."""
    import delp

    if Path(delp.__file__).resolve().parent != ROOT / "delp":
        return False  # an installed delp: its byte-code is the install's
    for folder in ("delp", "cli", "arena"):
        shutil.rmtree(ROOT / folder / "__pycache__", ignore_errors=True)
    return True


def measure(command: str, cwd: Path, repeat: int, dont_write_bytecode: bool = False) -> dict:
    env = _env(dont_write_bytecode)
    base = "python -c pass"
    run_once(command, cwd, env)  # not counted: byte-code written, parser cache filled
    run_once(base, cwd, env)
    walls, cpus, ratios, cpu_ratios, base_walls, base_cpus, codes = [], [], [], [], [], [], set()
    for _ in range(repeat):
        bw, bc, _ = run_once(base, cwd, env)
        w, c, code = run_once(command, cwd, env)
        walls.append(w)
        cpus.append(c)
        base_walls.append(bw)
        base_cpus.append(bc)
        ratios.append(w / bw)
        cpu_ratios.append(c / bc if bc > 0 else float("inf"))
        codes.add(code)
    return {"command": command, "wall": statistics.median(walls), "cpu": statistics.median(cpus),
            "ratio": statistics.median(ratios), "cpu_ratio": statistics.median(cpu_ratios),
            "base": statistics.median(base_walls), "base_cpu": statistics.median(base_cpus), "codes": sorted(codes)}


def importtime(runs: int = 5, top: int = 12) -> tuple[float, list[tuple[str, float, int]]]:
    """``python -X importtime -c "import delp.cli.main"``: the total, and the self times summed per top-level
    package (delp's modules together, lark's, click's, ...; the standard library's one module at a time),
    the ``top`` largest (name, ms, modules), each module's time the least of ``runs`` runs."""
    best: dict[str, int] = {}
    for _ in range(runs):
        # -P: the working directory is not put on sys.path (a checkout's delp/ would shadow an install)
        err = subprocess.run([sys.executable, "-P", "-X", "importtime", "-c", "import delp.cli.main"], env=_env(False),
                             capture_output=True, text=True, check=True).stderr
        for line in err.splitlines():
            if not line.startswith("import time:") or "[us]" in line:
                continue
            self_us, _cum_us, name = line[len("import time:"):].split("|")
            key = name.strip()
            best[key] = min(int(self_us), best.get(key, 1 << 60))
    groups: dict[str, list[int]] = {}
    for name, us in best.items():
        head = name.split(".")[0]
        group = f"{head} (all its modules)" if head in ("delp", "lark", "click", "rich", "platformdirs") else name
        groups.setdefault(group, []).append(us)
    rows = sorted(((g, sum(v) / 1e3, len(v)) for g, v in groups.items()), key=lambda r: -r[1])
    return sum(best.values()) / 1e3, rows[:top]


def _install() -> str:
    """Which delp the commands run: an editable install (a checkout's sources, found through the install's
    path hook: its start-up includes that hook) or a regular one, and which engine build."""
    import delp
    from delp.build import describe_build

    where = Path(delp.__file__).resolve().parent.parent.name
    kind = "a regular install" if where in ("site-packages", "dist-packages") else "an editable install"
    return f"{kind}, {describe_build()}"


def report(repeat: int = 10) -> list[str]:
    commands = [TARGET, "delp --version", *readme_commands(),
                'python -m delp query programs/paper/example1.delp "choose(box1)"']
    seen: set[str] = set()
    commands = [c for c in commands if not (c in seen or seen.add(c))]
    with tempfile.TemporaryDirectory(prefix="delp-startup-") as tmp:
        cwd = Path(tmp)
        (cwd / "programs").symlink_to(ROOT / "programs")
        results = [measure(c, cwd, repeat) for c in commands]
        floors = [measure(c, cwd, repeat) for c in FLOORS]
        dropped = _drop_bytecode()
        nobc = measure(TARGET, cwd, repeat, dont_write_bytecode=True)
    base = statistics.median(r["base"] for r in results)
    base_cpu = statistics.median(r["base_cpu"] for r in results)
    target = results[0]

    def row(r: dict, name: str) -> str:
        code = ",".join(str(c) for c in r["codes"])
        return (f"| {name} | {r['wall'] * 1e3:.0f} | {r['cpu'] * 1e3:.0f} | {r['cpu_ratio']:.1f} | "
                f"{r['ratio']:.1f} | {code} |")

    rows = [row(r, f"`{r['command']}`") for r in results]
    rows.append(row(nobc, f"`{TARGET}`, with PYTHONDONTWRITEBYTECODE=1"
                    + (" and no byte-code of delp's own modules (an editable install where it was always set: "
                       "each start compiles them)" if dropped else "")))
    floor_rows = [row(r, f"`{r['command']}`") for r in floors]
    click_floor = next(r for r in floors if r["command"] == 'python -c "import re, click"')
    total, imports = importtime()
    met = "met" if target["cpu_ratio"] <= RATIO_TARGET else "not met"
    lines = [
        TITLE,
        "",
        f"Generated by `python bench/startup.py` (also part of `python bench/run.py`): each command {repeat} times, "
        "each run paired with a `python -c pass` of the same interpreter just before it; medians of the wall "
        "time, of the child's CPU time (user + system), and of the pairs' ratios. Run from a temporary "
        "directory with `programs/` linked into it, without PYTHONDONTWRITEBYTECODE (the byte-code written, as "
        "an install does), standard input empty; `delp serve` until it first answers `GET /health`.",
        "",
        f"- interpreter: {sys.executable} (Python {sys.version.split()[0]}), {_install()}; `python -c pass`: "
        f"{base * 1e3:.0f} ms wall, {base_cpu * 1e3:.0f} ms CPU (medians)",
        f"- **target: `{TARGET}` within {RATIO_TARGET:.0f}x of `python -c pass`: {target['cpu_ratio']:.1f}x in CPU "
        f"time, {met}** ({target['ratio']:.1f}x in wall time; on a shared machine the wall time of a 40 ms process "
        "is mostly waiting for a processor, so the CPU ratio is the one that holds from run to run)",
        "",
        "| command | wall ms | CPU ms | CPU ratio to `python -c pass` | wall ratio | exit |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "What the stack puts under the target, each a whole process measured the same way: the console "
        "script that pip writes for `delp` imports `re` before anything of delp's; the command line is "
        "click's; the public API's value classes are dataclasses (the dataclasses module imports inspect). "
        f"With click imported at all, a process is already {click_floor['cpu_ratio']:.1f}x `python -c pass` "
        f"in CPU time: the {RATIO_TARGET:.0f}x target would need a `delp query` that does not import click.",
        "",
        "| process | wall ms | CPU ms | CPU ratio to `python -c pass` | wall ratio | exit |",
        "|---|---|---|---|---|---|",
        *floor_rows,
        "",
        "Where the imports' time goes: `python -X importtime -c \"import delp.cli.main\"`, the modules' own "
        "(self) times summed per package — delp's, lark's, click's modules together, the standard library's "
        "one by one —, each the least of 5 runs (importtime's own overhead included), the largest; all "
        f"modules together: {total:.0f} ms (the interpreter's own start, `site`, included).",
        "",
        "| modules | self ms | modules |",
        "|---|---|---|",
        *[f"| {name} | {ms:.1f} | {n} |" for name, ms, n in imports],
        "",
    ]
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="counted runs per command")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT / "bench"))
    from run import machine

    lines = report(args.repeat)
    lines.insert(2, f"- machine: {machine()}; date: {time.strftime('%Y-%m-%d', time.gmtime())}")
    lines.insert(3, "")
    from server_load import write_section  # the one section writer of bench/

    write_section(Path(args.out), lines, TITLE)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
