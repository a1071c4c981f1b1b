"""`delp serve`: one program answered over HTTP/JSON (Starlette on uvicorn; the ``delp[server]`` extra).

The server loads FILE... once and answers contextual queries about it (`delp.context`): each request
sends its queries and, optionally, a context (its private knowledge: a robot's perceptions), and gets
back the document `delp query --json` prints for the same program, queries and ``--context`` options
(`cli.jsondoc.query_document`: one module builds both).  The program itself never changes.

    GET  /health  ->  200 {"status": "ok", "program": {...}, "limits": {...}}
    POST /query   <-  {"queries": ["choose(box1)"], "context": [{"op": "+", "clauses": "self(khep1)."}],
                       "explain": false, "full": false, "budget": {"max_tree_nodes": 1000}}
                  ->  200 {"schema": 1, "results": [...], "context": {...}, "arguments": [...]}

Errors are JSON objects ``{"error": {"message": ..., "kind": ..., ...}}``: 400 a malformed request, 404 /
405 an unknown path or method, 413 a body over ``max_body_bytes`` or more than ``max_queries`` queries,
422 a query or context the engine refuses (a syntax error with its
position, an invalid context naming the complementary literals, a contradictory Π), 503 a budget
exceeded (``what``, ``limit``, ``hint``).  Anything else is a bug: logged with its traceback, answered
with a JSON 500 that holds none.

Reasoning is CPU-bound and runs in a worker thread, one at a time per process (the engine's memo tables
are not shared between threads), so the event loop keeps answering /health and reading requests; N
processes (``delp serve --workers N``, uvicorn's own worker processes) answer N requests at once.  See
docs/server.md.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import threading
from collections import OrderedDict
from dataclasses import asdict, dataclass, field, replace
from typing import Any, AsyncIterator

from starlette.applications import Starlette  # type: ignore[import-not-found, unused-ignore]  # the server extra
from starlette.exceptions import HTTPException  # type: ignore[import-not-found, unused-ignore]  # the server extra
from starlette.requests import Request  # type: ignore[import-not-found, unused-ignore]  # the server extra
from starlette.responses import JSONResponse, Response  # type: ignore[import-not-found, unused-ignore]  # the server extra
from starlette.routing import Route  # type: ignore[import-not-found, unused-ignore]  # the server extra

from delp import (
    Budget,
    BudgetExceeded,
    ContradictoryStrictPart,
    DelpError,
    DelpSyntaxError,
    Interrupted,
    InvalidContext,
    Program,
    ProgramError,
    Reasoner,
    no_cyclic_gc,
)
import delp.budget as budget_module
from delp.source import DEFAULT_MAX_INPUT_BYTES

from .answering import Unlisted, answer_queries, contextual
from .jsondoc import dumps, query_document

log = logging.getLogger("delp.server")

DEFAULT_MAX_BODY_BYTES = 1024 * 1024
DEFAULT_MAX_QUERIES = 1000
BASE_REASONERS = 4  # reasoners kept per process for request budgets lower than the server's
HELD_BUDGETS = 2  # memory budgets the process may keep between requests over what loading left (`Engine._trim`)
CONFIG_ENV = "DELP_SERVE_CONFIG"  # how `delp serve --workers N` hands the configuration to its processes

# the request's "budget" keys: the command line's option names (without "--"), and the `Budget` fields
BUDGET_KEYS = {
    "max_seconds": "seconds",
    "max_tree_nodes": "max_tree_nodes",
    "max_arguments": "max_arguments",
    "max_candidates": "max_candidates",
    "max_activation_sets": "max_activation_sets",
    "max_ground_rules": "max_ground_rules",
    "max_memory": "max_memory_mb",
}
FLOAT_FIELDS = {"seconds", "max_memory_mb"}


@dataclass(frozen=True)
class ServerConfig:
    """What `delp serve` was told: the program's files and the server-side limits."""

    files: tuple[str, ...]
    criterion: str = "specificity"
    grounding: str = "auto"
    budget: Budget = field(default_factory=Budget)
    max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES
    max_body_bytes: int = DEFAULT_MAX_BODY_BYTES
    max_queries: int = DEFAULT_MAX_QUERIES

    def to_env(self) -> str:
        d = asdict(self)
        d["files"] = list(self.files)
        return json.dumps(d, allow_nan=True)

    @classmethod
    def from_env(cls, text: str) -> "ServerConfig":
        d = json.loads(text)
        d["files"] = tuple(d["files"])
        d["budget"] = Budget(**d["budget"])
        return cls(**d)


class RequestError(Exception):
    """A request the server refuses before any reasoning: its HTTP status and the error object."""

    def __init__(self, status: int, message: str, kind: str, **extra: Any) -> None:
        super().__init__(message)
        self.status = status
        self.body = {"message": message, "kind": kind, **extra}


@dataclass(frozen=True)
class QueryRequest:
    """A checked ``POST /query`` body."""

    queries: tuple[str, ...]
    context: tuple[tuple[str, str], ...] = ()
    explain: bool = False
    full: bool = False
    budget: dict[str, float] = field(default_factory=dict)  # Budget field -> the (clamped) value asked
    all: bool = False  # every instance of a query with variables (as `delp query --all`)


def parse_request(doc: Any, max_queries: int = DEFAULT_MAX_QUERIES) -> QueryRequest:
    """Check a decoded body: the shape of every field (400), the number of queries (413)."""

    def bad(message: str) -> RequestError:
        return RequestError(400, message, "bad_request")

    if not isinstance(doc, dict):
        raise bad("the body must be a JSON object")
    unknown = sorted(set(doc) - {"queries", "context", "explain", "full", "all", "budget"})
    if unknown:
        raise bad(f"unknown field(s): {', '.join(unknown)} (fields: queries, context, explain, full, all, budget)")
    queries = doc.get("queries")
    if not isinstance(queries, list) or not all(_text(q) for q in queries):
        raise bad('"queries" must be a list of strings, e.g. ["choose(box1)"]')
    if len(queries) > max_queries:
        raise RequestError(413, f"too many queries: {len(queries)} (this server answers at most {max_queries} per request)",
                           "too_many_queries", limit=max_queries)
    ctx = doc.get("context", [])
    if not isinstance(ctx, list):
        raise bad('"context" must be a list of {"op": "+", "clauses": "..."} objects')
    sets: list[tuple[str, str]] = []
    for i, s in enumerate(ctx, 1):
        if not isinstance(s, dict) or set(s) != {"op", "clauses"} or not _text(s["op"]) or not _text(s["clauses"]):
            raise bad(f'context set {i} must be an object {{"op": "+" | "*" | "-", "clauses": "..."}}')
        sets.append((s["op"], s["clauses"]))
    flags = {}
    for name in ("explain", "full", "all"):
        v = doc.get(name, False)
        if not isinstance(v, bool):
            raise bad(f'"{name}" must be true or false')
        flags[name] = v
    budget = doc.get("budget", {})
    if not isinstance(budget, dict):
        raise bad('"budget" must be an object, e.g. {"max_tree_nodes": 1000}')
    asked: dict[str, float] = {}
    for key, value in budget.items():
        if key not in BUDGET_KEYS:
            raise bad(f"unknown budget {key!r} (budgets: {', '.join(BUDGET_KEYS)})")
        fld = BUDGET_KEYS[key]
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0 and not math.isnan(value)
        if ok and fld not in FLOAT_FIELDS and not (isinstance(value, int) or float(value).is_integer()):
            ok = False
        if not ok:
            raise bad(f"budget {key!r} must be a positive {'number' if fld in FLOAT_FIELDS else 'integer'}")
        asked[fld] = value
    return QueryRequest(tuple(queries), tuple(sets), flags["explain"], flags["full"], asked, flags["all"])


def _text(x: Any) -> bool:
    """A string that is text (JSON's ``\\udcff`` escapes can make strings no encoding can write)."""
    if not isinstance(x, str):
        return False
    try:
        x.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def clamp(server: Budget, asked: dict[str, float]) -> Budget:
    """The server's budget, lowered (never raised) by what a request asks."""
    lowered: dict[str, Any] = {}
    for fld, value in asked.items():
        limit = getattr(server, fld)
        v = min(value, limit)
        lowered[fld] = float(v) if fld in FLOAT_FIELDS else int(v)
    return replace(server, **lowered) if lowered else server


def error_body(e: DelpError) -> tuple[int, dict]:
    """The status and error object of an engine error."""
    if isinstance(e, BudgetExceeded):
        limit = e.limit if math.isfinite(e.limit) else None
        return 503, {"message": str(e).partition("\n")[0], "kind": "budget_exceeded", "what": e.what,
                     "limit": limit, "hint": e.hint}
    if isinstance(e, Interrupted):
        return 503, {"message": "interrupted (the server is stopping)", "kind": "interrupted"}
    if isinstance(e, ContradictoryStrictPart):
        return 422, {"message": str(e), "kind": "contradictory_strict_part"}
    body: dict[str, Any] = {"message": getattr(e, "message", str(e)), "kind": "error"}
    if isinstance(e, DelpSyntaxError):
        body["kind"] = "syntax_error"
        body["expected"] = e.expected
    elif isinstance(e, InvalidContext):
        body["kind"] = "invalid_context"
        if e.literals:
            body["literals"] = [str(l) for l in e.literals]
    elif isinstance(e, ProgramError):
        body["kind"] = "program_error"
    pos = getattr(e, "position", None)
    body["position"] = None if pos is None else {"source": pos.source, "line": pos.line, "column": pos.column}
    hint = getattr(e, "hint", None)
    if hint:
        body["hint"] = hint
    body["text"] = str(e)  # as `delp query` prints it (position, the line, a caret, the hint)
    return 422, body


class Engine:
    """The program and its reasoners in one process.  `answer` is called from worker threads, one at a
    time (the lock): the reasoners memoize, and are not meant to be shared between threads."""

    def __init__(self, config: ServerConfig) -> None:
        self.config = config
        self.program = Program.from_files(list(config.files), config.max_input_bytes)
        self.base = Reasoner(self.program, config.criterion, config.budget, grounding=config.grounding)
        self._lowered: OrderedDict[Budget, Reasoner] = OrderedDict()
        self.lock = threading.Lock()
        self._running: Reasoner | None = None  # the reasoner answering now (for `interrupt`)
        # what the process may keep between requests (the memo tables of its reasoners, their contexts'
        # reasoners) over what loading left: `HELD_BUDGETS` times the memory budget; past it the reasoners
        # are dropped after the request (`_trim`), so that many requests cannot add up what one may not
        self._loaded_bytes = budget_module.resident_bytes() if budget_module.resident_bytes is not None else None
        self.trims = 0  # times the reasoners were dropped for memory (statistics, tests)
        text = str(self.program)
        self.info = {
            "files": list(config.files),
            "criterion": config.criterion,
            "clauses": len(self.program.rules),
            "sha256": hashlib.sha256(text.encode("utf-8")).hexdigest(),
        }

    def _reasoner(self, budget: Budget) -> Reasoner:
        if budget == self.config.budget:
            return self.base
        r = self._lowered.pop(budget, None)
        if r is None:
            r = Reasoner(self.program, self.config.criterion, budget, grounding=self.config.grounding)
            while len(self._lowered) >= BASE_REASONERS:
                self._lowered.popitem(last=False)
        self._lowered[budget] = r
        return r

    def answer(self, req: QueryRequest) -> dict:
        """The `delp query --json` document of the request (raises `DelpError`)."""
        with self.lock, no_cyclic_gc():  # the collector would scan every cached reasoner's memo tables
            try:
                base = self._reasoner(clamp(self.config.budget, req.budget))
                view, report = contextual(base, req.context, self.config.max_input_bytes)
                self._running = view
                unlisted: Unlisted = {}
                # the request's queries share one time and one memory budget (`Reasoner.batch`): a
                # thousand queries of a minute each are not a request of a minute, and the answers a
                # request holds count against its memory until it is answered — its document too, checked
                # as it is built (an explanation of large trees is many times their size)
                with view.batch():
                    results = answer_queries(view, req.queries, full=req.full, trees=req.explain,
                                             all_instances=req.all, unlisted=unlisted)
                    nd = view.non_defeaters_in([a for _, _, ans in results for a in ans]) if req.explain else None
                    return query_document(results, _namer(), req.explain, not_defeaters=nd, context=report,
                                          unlisted=unlisted, tick=view.meter.tick_time)
            except Interrupted:
                self._forget()
                raise
            except DelpError:
                raise
            except BaseException:
                self._forget()  # a bug: the memo tables are not trusted any more
                raise
            finally:
                self._running = None
                self._trim()

    def _trim(self) -> None:
        """After a request: if the process holds more than `HELD_BUDGETS` memory budgets over what loading
        left, drop the reasoners (their memos go; the next request starts afresh)."""
        cap = self.config.budget.max_memory_mb
        read = budget_module.resident_bytes
        if read is None or self._loaded_bytes is None or cap == float("inf"):
            return
        held = read() - self._loaded_bytes
        if held > HELD_BUDGETS * cap * 1024 * 1024:
            self.trims += 1
            log.warning("the reasoners hold %.0f MiB over the loaded program (more than %g x --max-memory): "
                        "dropped, the next request starts afresh", held / 2**20, HELD_BUDGETS)
            self._forget()

    def interrupt(self) -> None:
        """Stop the request under way at its next budget check (`Reasoner.interrupt`; from any thread):
        it is answered 503, and the reasoners are made afresh."""
        r = self._running
        if r is not None:
            r.interrupt()

    def _forget(self) -> None:
        self.base = Reasoner(self.program, self.config.criterion, self.config.budget, grounding=self.config.grounding)
        self._lowered.clear()

    def limits(self) -> dict:
        b = self.config.budget
        out: dict[str, Any] = {k: _finite(getattr(b, f)) for k, f in BUDGET_KEYS.items()}
        out.update(max_body_bytes=self.config.max_body_bytes, max_queries=self.config.max_queries,
                   max_input_bytes=self.config.max_input_bytes)
        return out


def _namer():
    from .present_common import Namer

    return Namer()


def _finite(v: float) -> float | None:
    return v if math.isfinite(v) else None


def _error(status: int, body: dict) -> JSONResponse:
    return JSONResponse({"error": body}, status_code=status)


async def read_body(request: Request, limit: int) -> bytes:
    """The body, refused with 413 if its Content-Length or the bytes actually sent go over ``limit``."""
    declared = request.headers.get("content-length")
    if declared is not None:
        try:
            n = int(declared)
        except ValueError:
            raise RequestError(400, "Content-Length is not a number", "bad_request") from None
        if n > limit:
            raise RequestError(413, f"the body is {n} bytes; this server takes at most {limit}", "body_too_large",
                               limit=limit)
    chunks: list[bytes] = []
    got = 0
    async for chunk in request.stream():
        got += len(chunk)
        if got > limit:
            raise RequestError(413, f"the body is over {limit} bytes, the most this server takes", "body_too_large",
                               limit=limit)
        chunks.append(chunk)
    return b"".join(chunks)


def create_app(config: ServerConfig | None = None, engine: Engine | None = None) -> Starlette:
    """The ASGI application for ``config`` (or an `Engine` already loaded).  Loading errors (a bad file,
    a contradictory Π) are raised here, before anything is served."""
    import anyio
    import anyio.to_thread

    if engine is None:
        if config is None:
            raise ValueError("create_app needs a config or an engine")
        engine = Engine(config)
    config = engine.config
    limiter: list[anyio.CapacityLimiter] = []  # made in the event loop, on first use

    async def health(request: Request) -> Response:
        return JSONResponse({"status": "ok", "program": engine.info, "limits": engine.limits(), "pid": os.getpid()})

    async def query(request: Request) -> Response:
        try:
            raw = await read_body(request, config.max_body_bytes)
            try:
                doc = json.loads(raw.decode("utf-8"))
            except (UnicodeDecodeError, ValueError) as e:
                raise RequestError(400, f"the body is not valid JSON: {e}", "bad_request") from None
            except RecursionError:  # json's decoder recurses on nesting: a body of "[[[[..." is refused
                raise RequestError(400, "the body is not valid JSON: nested too deeply", "bad_request") from None
            req = parse_request(doc, config.max_queries)
        except RequestError as e:
            return _error(e.status, e.body)
        if not limiter:
            limiter.append(anyio.CapacityLimiter(1))
        try:
            result = await anyio.to_thread.run_sync(engine.answer, req, limiter=limiter[0])
        except DelpError as e:
            status, body = error_body(e)
            return _error(status, body)
        # written by the iterative encoder of `delp query --json` (a dialectical tree of any depth: the
        # standard encoder behind JSONResponse stops at the recursion limit)
        return Response(dumps(result), media_type="application/json")

    async def not_found(request: Request, exc: Exception) -> Response:
        status = exc.status_code if isinstance(exc, HTTPException) else 400
        detail = exc.detail if isinstance(exc, HTTPException) else str(exc)
        msg = {404: f"no such path: {request.url.path} (paths: GET /health, POST /query)",
               405: f"{request.method} is not allowed on {request.url.path}"}.get(status, detail)
        return _error(status, {"message": msg, "kind": "http"})

    async def internal(request: Request, exc: Exception) -> Response:
        log.exception("internal error while answering %s %s", request.method, request.url.path)
        return _error(500, {"message": f"internal error: {type(exc).__name__} (logged by the server; please report it)",
                            "kind": "internal"})

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        engine.interrupt()  # stopping: a long query under way ends now rather than at its time budget

    return Starlette(
        routes=[Route("/health", health, methods=["GET"]), Route("/query", query, methods=["POST"])],
        exception_handlers={HTTPException: not_found, Exception: internal},
        lifespan=lifespan,
    )


def app_from_env() -> Starlette:
    """The application factory of each worker process of ``delp serve --workers N`` (uvicorn's import
    string ``delp.cli.server:app_from_env``): the configuration comes in `CONFIG_ENV`."""
    app = create_app(ServerConfig.from_env(os.environ[CONFIG_ENV]))
    settle()
    return app


def settle() -> None:
    """After loading, in a server process: move what is loaded out of the cyclic collector's reach
    (`gc.freeze`), so that its collections do not scan the program and the base reasoner again and again."""
    import gc

    gc.collect()
    gc.freeze()
