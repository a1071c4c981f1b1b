"""`delp serve` under load: requests per second and p50/p99 latency at 1, 4 and 16 concurrent clients.

    python bench/server_load.py            # writes its section of docs/benchmarks.md

The server holds programs/paper/rules.delp (started as a subprocess on 127.0.0.1, a free port); each
request is one robot's decision as the arena sends it with ``--server``: the robot's perception as a
``+`` context and one ``choose(B)`` query per box.  Two workloads: *fig1c*, khep1's and khep2's views of
the paper's Figure 1(c) in turn (the server's reasoners for these two contexts are reused: the engine
keeps the most recent contexts), and *fresh*, a new synthetic 8-box, 4-robot perception per request
(bench/arena_decision.py's, one seed per request: every request applies its context and reasons from
scratch).  Clients are threads with one keep-alive connection each, over loopback only.  Each
measurement is bounded by a request count and a time limit.
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import re
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
RULES = ROOT / "programs" / "paper" / "rules.delp"
SECTION = "## The server under load (`delp serve`)"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(workers: int) -> tuple[subprocess.Popen, int]:
    port = free_port()
    delp = Path(sys.executable).with_name("delp")
    proc = subprocess.Popen([str(delp), "serve", str(RULES), "--port", str(port), "--workers", str(workers),
                             "--log-level", "warning"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=2)
            c.request("GET", "/health")
            if c.getresponse().status == 200:
                c.close()
                return proc, port
        except OSError:
            time.sleep(0.1)
        if proc.poll() is not None:
            break
    proc.kill()
    raise SystemExit(f"delp serve did not start: {proc.stderr.read().decode() if proc.stderr else ''}")


def bodies(workload: str, n: int) -> list[bytes]:
    from delp.arena.perception import perceive
    from delp.arena.scenario import load

    out = []
    if workload == "fig1c":
        sc = load("fig1c")
        frame = perceive(sc.world, sc.thresholds)
        robots = sorted(r.name for r in sc.world.robots)
        views = [(frame.text_for(r), [f"choose({b})" for b in frame.boxes]) for r in robots]
        for i in range(n):
            facts, queries = views[i % len(views)]
            out.append(json.dumps({"queries": queries, "context": [{"op": "+", "clauses": facts}]}).encode())
    else:
        from arena_decision import synthetic_perception

        for i in range(n):
            p = synthetic_perception(8, 4, seed=1000 + i)
            facts = p.text_for(p.robots[0])
            out.append(json.dumps({"queries": [f"choose({b})" for b in p.boxes],
                                   "context": [{"op": "+", "clauses": facts}]}).encode())
    return out


def load_run(port: int, payloads: list[bytes], clients: int, max_seconds: float) -> dict:
    """Send ``payloads`` from ``clients`` threads (each request once) until done or ``max_seconds``."""
    lock = threading.Lock()
    todo = list(reversed(payloads))
    latencies: list[float] = []
    errors = [0]
    stop_at = time.monotonic() + max_seconds

    def client() -> None:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
        while True:
            with lock:
                if not todo or time.monotonic() > stop_at:
                    break
                body = todo.pop()
            t0 = time.perf_counter()
            conn.request("POST", "/query", body=body, headers={"Content-Type": "application/json"})
            resp = conn.getresponse()
            resp.read()
            dt = time.perf_counter() - t0
            with lock:
                latencies.append(dt)
                if resp.status != 200:
                    errors[0] += 1
        conn.close()

    threads = [threading.Thread(target=client) for _ in range(clients)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.perf_counter() - t0
    lat = sorted(latencies)

    def pct(p: float) -> float:
        return lat[min(len(lat) - 1, max(0, round(p / 100 * len(lat)) - 1))] if lat else float("nan")

    return {"requests": len(lat), "errors": errors[0], "seconds": wall, "rps": len(lat) / wall if wall else 0.0,
            "p50": pct(50), "p99": pct(99), "mean": statistics.fmean(lat) if lat else float("nan")}


def report(requests: int, max_seconds: float, workers_list: list[int], concurrency: list[int]) -> list[str]:
    from run import machine  # bench/run.py

    rows = []
    load_before = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    for workers in workers_list:
        proc, port = start(workers)
        try:
            for workload in ("fig1c", "fresh"):
                payloads = bodies(workload, requests)
                load_run(port, payloads[: max(4, workers * 2)], 1, max_seconds)  # warm up each worker a little
                for c in concurrency:
                    r = load_run(port, payloads, c, max_seconds)
                    rows.append(f"| {workers} | {workload} | {c} | {r['requests']} | {r['errors']} | {r['rps']:.1f} | "
                                f"{r['p50'] * 1e3:.1f} | {r['p99'] * 1e3:.1f} |")
                    print(rows[-1], file=sys.stderr)
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    except OSError:
        rev = "?"
    cmd = "python bench/server_load.py" + (f" --requests {requests}" if requests != 100 else "") + \
        (f" --workers {','.join(map(str, workers_list))}" if workers_list != [1, 2] else "")
    return [
        SECTION,
        "",
        f"Generated by `{cmd}` (bench/server_load.py; do not edit by hand). Machine: {machine()}; "
        f"commit {rev}, {time.strftime('%Y-%m-%d', time.gmtime())}. The clients run on the same machine as the server "
        f"(loopback), and share its cores; the 1-minute load average was {load_before:.1f} when the run started "
        f"(other work on the machine shares the cores too: more workers than idle cores cannot help).",
        "",
        "`delp serve programs/paper/rules.delp --workers W`; each request is one robot's decision as `--server` "
        "sends it: the perception as a `+` context and a `choose(B)` query per box. *fig1c*: khep1's and "
        "khep2's views of Figure 1(c) in turn (4 boxes; the server reuses the reasoners of these two "
        "contexts). *fresh*: a new synthetic 8-box, 4-robot perception per request (every request applies "
        f"its context and reasons from scratch). At most {requests} requests and {max_seconds:g} s per row; "
        "*clients* concurrent keep-alive connections; latency in milliseconds, from sending the request to "
        "reading the whole answer.",
        "",
        "| workers | workload | clients | requests | errors | requests/s | p50 ms | p99 ms |",
        "|---|---|---|---|---|---|---|---|",
        *rows,
    ]


def write_section(path: Path, lines: list[str], title: str = SECTION) -> None:
    """Replace the section ``title`` of ``path`` (or append it), leaving every other section as it is
    (bench/lubm.py writes its own section with it too)."""
    text = path.read_text(encoding="utf-8") if path.exists() else "# Benchmarks\n"
    block = "\n".join(lines) + "\n"
    m = re.search(rf"^{re.escape(title)}\n.*?(?=^## |\Z)", text, flags=re.S | re.M)
    if m:
        text = text[: m.start()] + block + ("\n" if text[m.end():] else "") + text[m.end():]
    else:
        text = text.rstrip("\n") + "\n\n" + block
    path.write_text(text, encoding="utf-8")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=100, help="requests per row (at most)")
    ap.add_argument("--max-seconds", type=float, default=60.0, help="time limit per row")
    ap.add_argument("--workers", default="1,2", help="server worker processes to measure, comma-separated")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    args = ap.parse_args()
    lines = report(args.requests, args.max_seconds, [int(w) for w in args.workers.split(",")], [1, 4, 16])
    write_section(Path(args.out), lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
