"""`delp serve` (cli/server.py): the HTTP/JSON API in-process (Starlette's TestClient) and on a real server
started as a subprocess.  The answers are compared with `delp query --json` for the same program and
context: one module (cli/jsondoc.py) builds both documents."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
httpx = pytest.importorskip("httpx")

import warnings  # noqa: E402

from click.testing import CliRunner  # noqa: E402

with warnings.catch_warnings():  # newer Starlette prefers httpx2 for its TestClient; httpx still works
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient  # noqa: E402

from delp import Budget  # noqa: E402
from delp.cli.main import cli  # noqa: E402
from delp.cli.server import ServerConfig, clamp, create_app, parse_request  # noqa: E402
from helpers import PROGRAMS  # noqa: E402

RULES = str(PROGRAMS / "paper" / "rules.delp")
K1 = str(PROGRAMS / "paper" / "example3_khep1.delp")
DELP = Path(sys.executable).with_name("delp")
PERCEPTION = "self(khep1). robot(khep1). box(box1). box(box2). small(box1). big(box2). near(box1, khep1). far(box2, khep1)."
CONTEXT = [{"op": "+", "clauses": PERCEPTION}]


@pytest.fixture(scope="module")
def client():
    app = create_app(ServerConfig(files=(RULES,), max_body_bytes=4096, max_queries=5))
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def k1_client():
    with TestClient(create_app(ServerConfig(files=(K1,))), raise_server_exceptions=False) as c:
        yield c


def cli_json(*args: str) -> dict:
    r = CliRunner().invoke(cli, list(args))
    assert r.exit_code == 0, r.output
    return json.loads(r.output)


def cli_context_args(context: list[dict]) -> list[str]:
    return [a for s in context for a in ("--context", f"{s['op']} {s['clauses']}")]


# --- in-process -------------------------------------------------------------------------------------
def test_health(client):
    r = client.get("/health")
    assert r.status_code == 200
    doc = r.json()
    assert doc["status"] == "ok" and doc["program"]["files"] == [RULES]
    assert doc["limits"]["max_body_bytes"] == 4096 and doc["limits"]["max_queries"] == 5


@pytest.mark.parametrize("explain", [False, True])
def test_the_answer_is_the_document_delp_query_json_prints(client, explain):
    queries = ["choose(box1)", "choose(X)", "~pref(box2, box1)"]
    r = client.post("/query", json={"queries": queries, "context": CONTEXT, "explain": explain})
    assert r.status_code == 200, r.text
    want = cli_json("query", RULES, *queries, "--json", *cli_context_args(CONTEXT), *(["--explain"] if explain else []))
    assert r.json() == want
    assert r.json()["context"]["added"][0] == "self(khep1)."


def test_the_papers_p32_under_a_context(k1_client):
    # P3.2 is Π3.1 − {self(khep1)} ∪ {self(khep2)}: the answers of khep2's own program
    ctx = [{"op": "-", "clauses": "self(khep1)."}, {"op": "+", "clauses": "self(khep2)."}]
    got = k1_client.post("/query", json={"queries": ["choose(X)"], "context": ctx}).json()
    k2 = cli_json("query", str(PROGRAMS / "paper" / "example3_khep2.delp"), "choose(X)", "--json")
    assert got["results"] == k2["results"]
    assert got["context"] == {"added": ["self(khep2)."], "left_out": ["@74 self(khep1)."], "ignored": []}


def test_without_a_context_there_is_no_context_object(client):
    got = client.post("/query", json={"queries": ["choose(box1)"]}).json()
    assert got == cli_json("query", RULES, "choose(box1)", "--json") and "context" not in got


@pytest.mark.parametrize(
    "body",
    [
        b"not json",
        b"[1, 2]",
        json.dumps({"context": []}).encode(),
        json.dumps({"queries": "choose(box1)"}).encode(),
        json.dumps({"queries": ["choose(box1)"], "context": [{"op": "+"}]}).encode(),
        json.dumps({"queries": ["choose(box1)"], "context": {"op": "+", "clauses": "a."}}).encode(),
        json.dumps({"queries": ["choose(box1)"], "explain": "yes"}).encode(),
        json.dumps({"queries": ["choose(box1)"], "budget": {"max_tree_nodes": -1}}).encode(),
        json.dumps({"queries": ["choose(box1)"], "budget": {"max_tree_nodes": 1.5}}).encode(),
        json.dumps({"queries": ["choose(box1)"], "budget": {"max_wishes": 3}}).encode(),
        json.dumps({"queries": ["choose(box1)"], "extra": 1}).encode(),
        "{\"queries\": [\"\udcff\"]}".encode("utf-8", "surrogatepass"),  # not UTF-8
        b'{"queries": ["\\udcff"]}',  # valid JSON, but not text
        b"[" * 2_000 + b"]" * 2_000,  # nested deeper than the JSON decoder recurses (within the body limit)
    ],
)
def test_a_malformed_body_is_400(client, body):
    r = client.post("/query", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 400
    err = r.json()["error"]
    assert err["kind"] == "bad_request" and err["message"]


def test_no_queries_only_checks_the_context(client):
    # the arena sends a frame with no box left: the context is still applied (and a contradiction found)
    ok = client.post("/query", json={"queries": [], "context": CONTEXT})
    assert ok.status_code == 200 and ok.json()["results"] == [] and ok.json()["context"]["added"][0] == "self(khep1)."
    bad = client.post("/query", json={"queries": [], "context": [{"op": "+", "clauses": "near(box1, khep1). far(box1, khep1)."}]})
    assert bad.status_code == 422 and bad.json()["error"]["kind"] == "contradictory_strict_part"


def test_a_syntax_error_is_422_with_its_position(client):
    r = client.post("/query", json={"queries": ["choose(box1)", "choose(box1"]})
    assert r.status_code == 422
    err = r.json()["error"]
    assert err["kind"] == "syntax_error" and err["message"] == "unexpected end of input"
    assert err["position"] == {"source": "<query>", "line": 1, "column": 12}
    r = client.post("/query", json={"queries": ["choose(box1)"], "context": [{"op": "+", "clauses": "self(khep1).\n near(box1 khep1)."}]})
    assert r.status_code == 422
    pos = r.json()["error"]["position"]
    assert (pos["source"], pos["line"]) == ("<context 1>", 2)


def test_an_invalid_context_is_422_naming_the_complementary_literals(client):
    ctx = [{"op": "+", "clauses": "self(khep1)."}, {"op": "+", "clauses": "near(box1, khep1). ~near(box1, khep1)."}]
    r = client.post("/query", json={"queries": ["choose(box1)"], "context": ctx})
    assert r.status_code == 422
    err = r.json()["error"]
    assert err["kind"] == "invalid_context" and err["literals"] == ["near(box1, khep1)", "~near(box1, khep1)"]
    assert err["position"]["source"] == "<context 2>"


@pytest.mark.parametrize(
    "ctx, kind",
    [
        ([{"op": "+", "clauses": 'self(khep1). #include "/etc/passwd".'}], "program_error"),
        ([{"op": "+", "clauses": "near(box1, khep1) <- self(khep1)."}], "invalid_context"),
        ([{"op": "?", "clauses": "self(khep1)."}], "invalid_context"),
    ],
)
def test_what_a_context_may_not_hold_is_422(client, ctx, kind):
    r = client.post("/query", json={"queries": ["choose(box1)"], "context": ctx})
    assert r.status_code == 422 and r.json()["error"]["kind"] == kind


def test_a_budget_exceeded_is_503_with_the_budgets_message(client):
    r = client.post("/query", json={"queries": ["choose(box1)"], "context": CONTEXT, "budget": {"max_arguments": 1}})
    assert r.status_code == 503
    err = r.json()["error"]
    assert err["kind"] == "budget_exceeded" and err["what"].startswith("arguments built") and err["limit"] == 1
    assert err["message"] == f"budget exceeded: {err['what']} (limit 1)" and "max-arguments" in err["hint"]
    # the server's own reasoner is unharmed: the same request without the lowered budget is answered
    ok = client.post("/query", json={"queries": ["choose(box1)"], "context": CONTEXT})
    assert ok.status_code == 200 and ok.json()["results"][0]["answer"] == "YES"


def test_the_queries_of_a_request_share_one_memory_budget(client, monkeypatch):
    # the resident memory seems to grow by 40 MiB at each reading: read when the request's batch starts and
    # at the start of each of its queries, it is 120 MiB over the request's start by the third query, over
    # the request's 100 MiB (each query measured from its own start would not be: that is Budget's test)
    import delp.budget as budget_module

    if budget_module.resident_bytes is None:
        pytest.skip("this platform does not tell the resident memory cheaply")
    rss = [0]

    def growing() -> int:
        rss[0] += 40 * 2**20
        return rss[0]

    monkeypatch.setattr(budget_module, "resident_bytes", growing)
    # five queries, each searched (an answer memoized would be read without starting a query)
    queries = ["choose(box1)", "choose(box2)", "~choose(box1)", "~choose(box2)", "pref(box1, box2)"]
    r = client.post("/query", json={"queries": queries, "context": CONTEXT, "budget": {"max_memory": 100}})
    assert r.status_code == 503
    err = r.json()["error"]
    assert err["kind"] == "budget_exceeded" and "one batch of queries" in err["what"] and err["limit"] == 100
    monkeypatch.undo()
    ok = client.post("/query", json={"queries": queries, "context": CONTEXT, "budget": {"max_memory": 100}})
    # unpatched, the same request is answered, as `delp query --json` answers it
    assert ok.status_code == 200
    assert ok.json() == cli_json("query", RULES, *queries, "--json", *cli_context_args(CONTEXT))


def test_the_reasoners_are_dropped_when_the_process_holds_too_much_between_requests(monkeypatch):
    # each request may grow the process by max_memory; what stays (memo tables, contexts' reasoners) may
    # add up over requests: past HELD_BUDGETS budgets over the loaded program, the reasoners are dropped
    # after the request, and the next one starts afresh with the same answers
    import delp.budget as budget_module
    from delp.cli.server import HELD_BUDGETS, Engine

    if budget_module.resident_bytes is None:
        pytest.skip("this platform does not tell the resident memory cheaply")
    rss = [1000 * 2**20]
    monkeypatch.setattr(budget_module, "resident_bytes", lambda: rss[0])
    engine = Engine(ServerConfig(files=(RULES,), budget=Budget(max_memory_mb=100)))  # loaded at 1000 MiB
    req = parse_request({"queries": ["choose(box1)"], "context": CONTEXT})
    first = engine.answer(req)
    base = engine.base
    rss[0] += HELD_BUDGETS * 100 * 2**20  # exactly the allowance: kept
    assert engine.answer(req) == first and engine.base is base and engine.trims == 0
    rss[0] += 2**20  # one MiB more: dropped after this request
    assert engine.answer(req) == first and engine.base is not base and engine.trims == 1


def test_a_request_s_document_counts_against_its_memory_budget(monkeypatch, tmp_path):
    # an explanation's document is many times the size of its trees, and it is built after the answers:
    # it is built inside the request's batch, and its memory is checked as it grows (`query_document`'s
    # ``tick``).  Here the resident memory seems to jump by 200 MiB once the answers are in, as the
    # document of a 1,101-node tree is built, over the request's 100 MiB: the request is refused (503).
    # (levels(1100) under priorities: the one line [a0, ~a0, ~a1, ..., ~a1099].)
    import math

    import delp.budget as budget_module
    import delp.cli.server as server_module
    from delp import BudgetExceeded
    from delp.cli.server import Engine, QueryRequest

    if budget_module.resident_bytes is None:
        pytest.skip("this platform does not tell the resident memory cheaply")
    rss = [1000 * 2**20]
    monkeypatch.setattr(budget_module, "resident_bytes", lambda: rss[0])
    now = [0.0]

    def clock() -> float:  # 10 ms per reading: every check of the budgets reads the memory too
        now[0] += 0.01
        return now[0]

    monkeypatch.setattr(time, "monotonic", clock)
    lines = []
    for i in range(1101):
        lines += [f"@p{i} a{i} -< true.", f"@q{i} ~a{i} -< a{i + 1}.", f"@q{i} > @p{i}."]
    prog = tmp_path / "levels.delp"
    prog.write_text("\n".join(lines) + "\n", encoding="utf-8")
    budget = Budget(max_memory_mb=100, seconds=math.inf)
    engine = Engine(ServerConfig(files=(str(prog),), criterion="priorities", budget=budget))
    req = QueryRequest(("a0",), explain=True)
    # the line has 1,101 arguments and ends in an undefeated leaf: the marks alternate up to a0, U
    assert engine.answer(req)["results"][0]["answer"] == "YES"
    built = server_module.query_document

    def after_answering(*args, **kwargs):
        rss[0] += 200 * 2**20
        return built(*args, **kwargs)

    monkeypatch.setattr(server_module, "query_document", after_answering)
    with pytest.raises(BudgetExceeded) as e:
        engine.answer(req)
    assert "one batch of queries" in str(e.value) and e.value.limit == 100


def test_a_request_may_lower_the_budgets_but_never_raise_them():
    server = Budget(max_tree_nodes=100, seconds=10.0)
    assert clamp(server, {"max_tree_nodes": 5}).max_tree_nodes == 5
    assert clamp(server, {"max_tree_nodes": 10**9}).max_tree_nodes == 100
    assert clamp(server, {"seconds": 1e9}).seconds == 10.0
    assert clamp(server, parse_request({"queries": ["a"], "budget": {"max_seconds": 0.5}}).budget).seconds == 0.5
    assert clamp(server, {}) is server
    app = create_app(ServerConfig(files=(RULES,), budget=Budget(max_arguments=1)))
    with TestClient(app) as c:
        r = c.post("/query", json={"queries": ["choose(box1)"], "context": CONTEXT, "budget": {"max_arguments": 10**6}})
        assert r.status_code == 503 and r.json()["error"]["limit"] == 1


def test_too_many_queries_is_413(client):
    r = client.post("/query", json={"queries": ["choose(box1)"] * 6})
    assert r.status_code == 413 and r.json()["error"]["kind"] == "too_many_queries"


def test_a_body_over_the_limit_is_413_by_length_and_by_the_bytes_sent(client):
    big = json.dumps({"queries": ["choose(box1)"], "context": [{"op": "+", "clauses": "a. " * 2000}]}).encode()
    r = client.post("/query", content=big, headers={"content-type": "application/json"})
    assert r.status_code == 413 and r.json()["error"]["kind"] == "body_too_large"

    def chunks():  # no Content-Length: sent chunked, counted as it arrives
        for i in range(0, len(big), 1000):
            yield big[i : i + 1000]

    r = client.post("/query", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413 and r.json()["error"]["kind"] == "body_too_large"


def test_unknown_paths_and_methods_are_json_errors(client):
    r = client.get("/nowhere")
    assert r.status_code == 404 and "error" in r.json()
    r = client.get("/query")
    assert r.status_code == 405 and "error" in r.json()


def test_an_internal_error_is_a_json_500_without_a_traceback(monkeypatch):
    from delp.cli import server

    app = create_app(ServerConfig(files=(RULES,)))

    def broken(*a, **k):
        raise RuntimeError("secret detail")

    monkeypatch.setattr(server, "answer_queries", broken)
    with TestClient(app, raise_server_exceptions=False) as c:
        r = c.post("/query", json={"queries": ["choose(box1)"]})
    assert r.status_code == 500
    assert r.json() == {"error": {"message": "internal error: RuntimeError (logged by the server; please report it)",
                                  "kind": "internal"}}
    assert "Traceback" not in r.text and "secret" not in r.text


def test_a_bad_program_is_reported_before_serving(tmp_path):
    bad = tmp_path / "bad.delp"
    bad.write_text("a. ~a.\n")
    r = CliRunner().invoke(cli, ["serve", str(bad), "--port", "1"])
    assert r.exit_code == 1
    assert "a" in r.output and "~a" in r.output and "Traceback" not in r.output


def test_serve_without_the_extra_says_how_to_install_it(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_uvicorn(name, *a, **k):
        if name.split(".")[0] in ("uvicorn", "starlette"):
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_uvicorn)
    r = CliRunner().invoke(cli, ["serve", RULES])
    assert r.exit_code == 1 and "pip install 'delp[server]'" in r.output


def test_delp_starts_without_importing_the_server():
    code = "import sys, delp.cli.main; print(sorted(m for m in ('starlette', 'uvicorn', 'delp.cli.server') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


# --- a real server --------------------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Served:
    def __init__(self, *args: str) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = {**os.environ, "NO_COLOR": "1"}
        self.proc = subprocess.Popen(
            [str(DELP), "serve", *args, "--port", str(self.port), "--log-level", "warning"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        )
        deadline = time.monotonic() + 30
        while True:
            try:
                if httpx.get(self.url + "/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                out, err = self.proc.communicate(timeout=5) if self.proc.poll() is not None else ("", "")
                self.stop()
                pytest.fail(f"delp serve did not start: {err}")
            time.sleep(0.1)

    def stop(self, sig: int = signal.SIGTERM) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout=30)
        finally:
            if self.proc.poll() is None:  # pragma: no cover - the test fails on the wait above
                self.proc.kill()


def test_a_real_server_answers_refuses_and_stops_on_sigterm():
    s = Served(RULES, "--max-body-bytes", "2048", "--max-queries", "3")
    try:
        with httpx.Client(base_url=s.url, timeout=30) as h:
            health = h.get("/health")
            assert health.status_code == 200 and health.json()["status"] == "ok"
            ok = h.post("/query", json={"queries": ["choose(X)"], "context": CONTEXT, "explain": True})
            assert ok.status_code == 200
            assert ok.json() == cli_json("query", RULES, "choose(X)", "--json", "--explain", *cli_context_args(CONTEXT))
            assert h.post("/query", content=b"{").status_code == 400
            assert h.post("/query", json={"queries": ["choose("]}).status_code == 422
            bad = h.post("/query", json={"queries": ["choose(box1)"], "context": [{"op": "+", "clauses": "a. ~a."}]})
            assert bad.status_code == 422 and bad.json()["error"]["literals"] == ["a", "~a"]
            budget = h.post("/query", json={"queries": ["choose(box1)"], "context": CONTEXT, "budget": {"max_arguments": 1}})
            assert budget.status_code == 503 and budget.json()["error"]["what"].startswith("arguments built")
            assert h.post("/query", json={"queries": ["a"] * 4}).status_code == 413
            big = json.dumps({"queries": ["a"], "context": [{"op": "+", "clauses": "a. " * 1000}]}).encode()
            assert h.post("/query", content=big).status_code == 413
            assert h.post("/query", content=iter([big[:1000], big[1000:2000], big[2000:]])).status_code == 413
            assert h.post("/query", json={"queries": ["choose(box1)"]}).status_code == 200  # still serving
    finally:
        code = s.stop(signal.SIGTERM)
    out, err = s.proc.communicate()
    assert code == 0, err
    assert "Traceback" not in err


def test_ctrl_c_stops_the_server_with_130_as_every_command():
    s = Served(RULES)
    code = s.stop(signal.SIGINT)
    _out, err = s.proc.communicate()
    assert code == 130 and "Traceback" not in err  # SIGTERM (a service manager's stop) gives 0: above


def test_workers_are_processes_and_ctrl_c_stops_them():
    s = Served(RULES, "--workers", "2")
    try:
        with httpx.Client(base_url=s.url, timeout=30) as h:
            got = h.post("/query", json={"queries": ["choose(box1)"], "context": CONTEXT})
            assert got.status_code == 200 and got.json()["results"][0]["answer"] == "YES"
            pid = h.get("/health").json()["pid"]
            assert pid != s.proc.pid  # answered by a worker process, not by the supervisor
    finally:
        code = s.stop(signal.SIGINT)
    _out, err = s.proc.communicate()
    assert code == 130, err  # as with one process, and every command (it was 0: the supervisor's handlers)
    assert "Traceback" not in err


def test_sigterm_stops_the_workers_with_0():
    s = Served(RULES, "--workers", "2")
    code = s.stop(signal.SIGTERM)
    _out, err = s.proc.communicate()
    assert code == 0, err
    assert "Traceback" not in err


# --- the arena on a server --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def arena_servers():
    plain = Served(RULES)
    try:
        modelling = Served(RULES, str(PROGRAMS / "paper" / "modelling.delp"))
    except BaseException:
        plain.stop()
        raise
    yield plain, modelling
    assert plain.stop() == 0 and modelling.stop() == 0


def test_robots_decide_on_a_server_as_in_process(arena_servers):
    from delp.arena.decide import Decider
    from delp.arena.perception import perceive
    from delp.arena.scenario import load

    plain, modelling = arena_servers
    sc = load("fig1c")
    frame = perceive(sc.world, sc.thresholds)
    local = Decider.from_rules()
    remote = Decider.from_rules(servers=(plain.url, modelling.url))
    for level in (0, 1, 2):
        for robot in sorted(r.name for r in sc.world.robots):
            a, b = local.decide(frame, robot, level), remote.decide(frame, robot, level)
            assert (b.answers, b.chosen, b.reason, b.modelled, b.program) == (a.answers, a.chosen, a.reason, a.modelled, a.program)
    assert remote.engine.requests > 0


def test_simulate_on_a_server_is_the_same_run(arena_servers):
    plain, modelling = arena_servers
    args = ["simulate", "fig1c", "--modelling-level", "1", "--json", "--no-timing"]
    here = CliRunner().invoke(cli, args)
    there = CliRunner().invoke(cli, [*args, "--server", plain.url, "--server", modelling.url])
    assert here.exit_code == 0 and there.exit_code == 0, there.output
    assert json.loads(there.output) == json.loads(here.output)


def test_the_arena_checks_what_the_server_holds(arena_servers, tmp_path):
    plain, modelling = arena_servers
    r = CliRunner().invoke(cli, ["arena", "decide", "fig1c", "--modelling-level", "1", "--server", plain.url])
    assert r.exit_code == 2 and "modelling levels >= 1 need a server started as: delp serve" in r.output
    other = Served(K1)
    try:
        r = CliRunner().invoke(cli, ["arena", "decide", "fig1c", "--server", other.url])
        assert r.exit_code == 2 and "not the arena's rules" in r.output
    finally:
        other.stop()
    r = CliRunner().invoke(cli, ["arena", "decide", "fig1c", "--server", f"127.0.0.1:{free_port()}"])
    assert r.exit_code == 2 and "cannot reach the delp server" in r.output and "Traceback" not in r.output


def test_a_port_already_taken_is_reported_and_exits_1():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = subprocess.run([str(DELP), "serve", RULES, "--port", str(port), "--log-level", "error"],
                           capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert f"error: the server could not start on 127.0.0.1:{port}" in r.stderr and "Traceback" not in r.stderr


def test_a_deep_dialectical_tree_is_answered(tmp_path):
    # levels(1200) under priorities: an argumentation line 1,200 arguments long; its explanation nests
    # deeper than the standard JSON encoder recurses, and the server writes it all the same
    lines = []
    for i in range(1201):
        lines += [f"@p{i} a{i} -< true.", f"@q{i} ~a{i} -< a{i + 1}.", f"@q{i} > @p{i}."]
    prog = tmp_path / "levels.delp"
    prog.write_text("\n".join(lines) + "\n", encoding="utf-8")
    from delp import Budget

    app = create_app(ServerConfig(files=(str(prog),), criterion="priorities", budget=Budget(seconds=120)))
    with TestClient(app, raise_server_exceptions=False) as c:
        r = c.post("/query", json={"queries": ["a0"], "explain": True})
    assert r.status_code == 200, r.text[:300]
    # (the client's own JSON decoder would stop at the recursion limit too: read the text)
    # a1200 stands undefeated at the end (a1201 has no argument), so ~a1199 is defeated ... and a0 is
    # warranted: the line alternates down to it
    first = r.text.index('"answer": ')
    assert r.text[first:].startswith('"answer": "YES"') and '"query": "a0"' in r.text[:first]
    assert r.text.count('"children": [') >= 1_200  # the whole line, one node per level
