"""Robots that decide through `delp serve`: a `ServerEngine` has the interface of `DelpEngine` (the
decider cannot tell them apart) but sends each robot's perceptions, as a ``+`` context, to a server that
holds the rules (docs/server.md).

The paper's rules are the server's program; a robot's camera frame (and, from modelling level 1, the
``choose_other/2`` facts of the robots it models) is private knowledge sent with the query, so one
server answers every robot and the rules are loaded once.  Modelling another robot is a contextual
query as well: robot khep1 models khep2 on khep2's view of the same frame, the program of the paper's
P3.2 (Π3.1 − {self(khep1)} ∪ {self(khep2)}).

The modelling rules (Figure 5) are strict rules, which a context may not add, so levels >= 1 need a
server holding ``rules.delp modelling.delp``, and level 0 one holding ``rules.delp`` alone: give
``--server`` once or twice.  Each server's ``/health`` names the digest of its program, checked against
the rules the arena would load itself, so that the decisions are those of the in-process engine.
"""

from __future__ import annotations

import hashlib
import http.client
import json
import os
import time
import urllib.parse
from pathlib import Path
from typing import Any

from .decide import MODELLING_FILE, RULES_FILE, InconsistentProgram
from .errors import ArenaError


class _Connection:
    """One keep-alive HTTP connection to a server (opened again when the server closed it)."""

    def __init__(self, url: str, timeout: float) -> None:
        u = urllib.parse.urlsplit(url if "://" in url else f"http://{url}")
        if u.scheme != "http" or not u.hostname:
            raise ArenaError(f"not an http://HOST:PORT address: {url!r}", "--server")
        self.url = f"http://{u.hostname}:{u.port or 80}"
        self.host, self.port, self.timeout = u.hostname, u.port or 80, timeout
        self._conn: http.client.HTTPConnection | None = None

    def request(self, method: str, path: str, body: Any = None) -> tuple[int, Any]:
        data = None if body is None else json.dumps(body).encode("utf-8")
        headers = {"Content-Type": "application/json"} if data is not None else {}
        for attempt in (1, 2):
            if self._conn is None:
                self._conn = http.client.HTTPConnection(self.host, self.port, timeout=self.timeout)
            try:
                self._conn.request(method, path, body=data, headers=headers)
                resp = self._conn.getresponse()
                raw = resp.read()
                break
            except (ConnectionError, http.client.HTTPException, OSError) as e:
                self._conn.close()
                self._conn = None
                if attempt == 2 or isinstance(e, TimeoutError):
                    raise ArenaError(f"cannot reach the delp server at {self.url}: {e}", "--server") from None
        try:
            return resp.status, json.loads(raw)
        except ValueError:
            raise ArenaError(f"{self.url}{path} did not answer with JSON (status {resp.status})", "--server") from None


class ServerEngine:
    """`DelpEngine`'s interface, answered by one or two `delp serve` servers (see the module docstring)."""

    def __init__(self, servers: list[str] | tuple[str, ...], rules_dir: str | os.PathLike, criterion: str = "specificity",
                 max_tree_nodes: int = 50_000, max_arguments: int = 200_000, timeout: float = 600.0) -> None:
        from delp import Program

        self.rules_dir = Path(rules_dir)
        self.criterion = criterion
        self.budget = {"max_tree_nodes": max_tree_nodes, "max_arguments": max_arguments}
        self.stats: dict[str, float] = {}
        self.requests = 0
        self._rules = Program.from_files([self.rules_dir / RULES_FILE])
        mod = self.rules_dir / MODELLING_FILE
        self._modelling = Program.from_files([mod]) if mod.exists() else None
        want = {False: _digest(self._rules)}
        if self._modelling is not None:
            want[True] = _digest(self._rules + self._modelling)
        self._by_kind: dict[bool, _Connection] = {}
        for url in servers:
            conn = _Connection(url, timeout)
            status, health = conn.request("GET", "/health")
            if status != 200 or not isinstance(health, dict) or health.get("status") != "ok":
                raise ArenaError(f"{conn.url}/health answered {status}: not a delp server", "--server")
            prog = health.get("program", {})
            kind = next((k for k, d in want.items() if d == prog.get("sha256")), None)
            if kind is None:
                raise ArenaError(
                    f"{conn.url} serves {', '.join(prog.get('files', [])) or 'another program'}, not the arena's rules; "
                    f"start it as: delp serve {self._files(False)}  (modelling levels >= 1: delp serve {self._files(True)})",
                    "--server",
                )
            if prog.get("criterion") != criterion:
                raise ArenaError(f"{conn.url} compares arguments by {prog.get('criterion')}, not {criterion}", "--server")
            self._by_kind[kind] = conn

    def _files(self, modelling: bool) -> str:
        names = [RULES_FILE] + ([MODELLING_FILE] if modelling else [])
        return " ".join(str(self.rules_dir / n) for n in names)

    def answers(self, facts: str, modelling: bool, queries: list[str]) -> tuple[dict[str, str], str]:
        """As `DelpEngine.answers`: the statuses of ``queries`` and the whole program's text."""
        from delp import ContradictoryStrictPart, Program

        conn = self._by_kind.get(modelling)
        if conn is None:
            level = "modelling levels >= 1 need" if modelling else "modelling level 0 needs"
            raise ArenaError(f"{level} a server started as: delp serve {self._files(modelling)}", "--server")
        prog = self._rules + self._modelling if modelling and self._modelling is not None else self._rules
        prog = prog + Program.from_text(facts, source="<perception>")  # the program text, as DelpEngine gives it
        t0 = time.perf_counter()
        status, doc = self._post(conn, facts, queries)
        out: dict[str, str] = {}
        if status == 200:
            out = _statuses(doc, queries)
        elif status == 503 and _kind(doc) == "budget_exceeded":
            for q in queries:  # as DelpEngine: a query over its budget is BUDGET, the others are answered
                s1, d1 = self._post(conn, facts, [q])
                if s1 == 200:
                    out.update(_statuses(d1, [q]))
                elif s1 == 503 and _kind(d1) == "budget_exceeded":
                    out[q] = "BUDGET"
                else:
                    self._fail(conn, s1, d1)
        elif status == 422 and _kind(doc) == "contradictory_strict_part":
            raise InconsistentProgram(ContradictoryStrictPart(doc["error"]["message"]))
        else:
            self._fail(conn, status, doc)
        self.stats["server_seconds"] = self.stats.get("server_seconds", 0.0) + time.perf_counter() - t0
        return out, str(prog)

    def _post(self, conn: _Connection, facts: str, queries: list[str]) -> tuple[int, Any]:
        self.requests += 1
        body = {"queries": queries, "context": [{"op": "+", "clauses": facts}], "budget": self.budget}
        return conn.request("POST", "/query", body)

    @staticmethod
    def _fail(conn: _Connection, status: int, doc: Any) -> None:
        msg = doc.get("error", {}).get("message") if isinstance(doc, dict) and isinstance(doc.get("error"), dict) else None
        raise ArenaError(f"the delp server at {conn.url} answered {status}: {msg or doc}", "--server")


def _kind(doc: Any) -> str | None:
    err = doc.get("error") if isinstance(doc, dict) else None
    return err.get("kind") if isinstance(err, dict) else None


def _statuses(doc: dict, queries: list[str]) -> dict[str, str]:
    return {q: r["answer"] for q, r in zip(queries, doc["results"])}


def _digest(program) -> str:
    return hashlib.sha256(str(program).encode("utf-8")).hexdigest()
