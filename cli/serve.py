"""`delp serve FILE...`: the command (click).  The server itself is `cli.server` (Starlette and uvicorn,
the ``delp[server]`` extra), imported only when the command runs, so that neither `delp` nor `delp
--help` needs them."""

from __future__ import annotations

import os
import signal
import sys
from typing import Any

import click

from delp import DelpError

from .main import CRITERIA, fail
from .options import Limits, limit_options

INSTALL_HINT = "delp serve needs the server extra: pip install 'delp[server]' (Starlette and uvicorn)"


@click.command("serve", context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("files", nargs=-1, required=True)
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on (the default answers this machine only; 0.0.0.0 answers every network).")
@click.option("--port", type=click.IntRange(0, 65535), default=8765, show_default=True, help="TCP port.")
@click.option("--workers", type=click.IntRange(1, 64), default=1, show_default=True,
              help="Worker processes, each with its own copy of the program (N requests answered at once).")
@click.option("--criterion", type=click.Choice(CRITERIA), default="specificity", show_default=True,
              help="Argument comparison criterion.")
@click.option("--grounding", type=click.Choice(["auto", "demand", "full"]), default="auto", show_default=True,
              help="As for delp query.")
@click.option("--max-body-bytes", type=click.IntRange(min=1), default=1024 * 1024, show_default=True,
              help="Largest request body (413 above it).")
@click.option("--max-queries", type=click.IntRange(min=1), default=1000, show_default=True,
              help="Most queries in one request (413 above it).")
@click.option("--log-level", type=click.Choice(["critical", "error", "warning", "info", "debug"]), default="info",
              show_default=True, help="uvicorn's log level (info logs each request).")
@limit_options
def serve(files, host, port, workers, criterion, grounding, max_body_bytes, max_queries, log_level, limits: Limits):
    """Answer queries about the program of FILE... over HTTP/JSON (docs/server.md).

    \b
    GET  /health   the server is up, and what it serves
    POST /query    {"queries": ["choose(box1)"], "context": [{"op": "+", "clauses": "self(khep1)."}]}
                   -> the document `delp query --json` prints (with --context)

    The budget options are the server's limits for every request; a request may lower them
    ({"budget": {"max_tree_nodes": 1000}}), never raise them.  Ctrl-C or SIGTERM stops the server.

    \b
      delp serve programs/paper/rules.delp --port 8765
      curl -s localhost:8765/query -d '{"queries": ["choose(box1)"], "context": [{"op": "+", "clauses": "self(khep1)."}]}'
    """
    try:
        import starlette  # type: ignore[import-not-found, unused-ignore]  # noqa: F401
        import uvicorn  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        click.echo(f"error: {INSTALL_HINT}", err=True)
        sys.exit(1)
    from . import server

    config = server.ServerConfig(
        files=tuple(files),
        criterion=criterion,
        grounding=grounding,
        budget=limits.budget,
        max_input_bytes=limits.max_input_bytes,
        max_body_bytes=max_body_bytes,
        max_queries=max_queries,
    )
    try:
        engine = server.Engine(config)  # load once here: a bad program is reported before anything is bound
    except DelpError as e:
        fail(e)
        return
    # SIGTERM stops the server as Ctrl-C does: uvicorn finishes the requests under way, then gives the
    # signal back to these handlers; the command ends with exit 0 after SIGTERM (a service manager's
    # stop) and 130 after Ctrl-C (SIGINT), as every delp command does
    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    try:
        if workers == 1:
            app = server.create_app(engine=engine)
            server.settle()
            uvicorn.run(app, host=host, port=port, log_level=log_level,
                        timeout_graceful_shutdown=5)
        else:
            del engine  # each worker process loads its own copy
            os.environ[server.CONFIG_ENV] = config.to_env()
            _supervise(uvicorn.Config("delp.cli.server:app_from_env", factory=True, host=host, port=port,
                                      workers=workers, log_level=log_level, timeout_graceful_shutdown=5))
    except SystemExit as e:
        if e.code not in (0, None):  # uvicorn could not start (the port is taken, ...): it logged why
            click.echo(f"error: the server could not start on {host}:{port} (see the message above)", err=True)
            sys.exit(1)
    if _stopped_by == [signal.SIGINT]:
        sys.exit(130)


_stopped_by: list[int] = []


def _supervise(config) -> None:
    """Run the worker processes as `uvicorn.run` does for ``workers > 1`` (bind, then uvicorn's
    `Multiprocess` supervisor), noting a Ctrl-C: the supervisor puts its own signal handlers in place of
    `_stop`, so without this the command ended with exit 0 after Ctrl-C."""
    import uvicorn
    from uvicorn.supervisors import Multiprocess

    class Supervisor(Multiprocess):
        def handle_int(self) -> None:  # uvicorn >= 0.30: each signal has its handler method
            _stopped_by[:] = [signal.SIGINT]
            super().handle_int()

    import inspect

    sock = config.bind_socket()
    options: dict[str, Any] = {"sockets": [sock]}
    if "target" in inspect.signature(Multiprocess.__init__).parameters:  # older uvicorn: the workers' function
        options["target"] = uvicorn.Server(config).run
    supervisor = Supervisor(config, **options)
    try:
        supervisor.run()
    except KeyboardInterrupt:
        pass


def _stop(signum, frame) -> None:
    _stopped_by[:] = [signum]
    raise KeyboardInterrupt
