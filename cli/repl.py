"""`delp repl`: an interactive session over a DeLP program, for people used to a Prolog top level.

    $ delp repl programs/paper/example2.delp
    ?- choose(box2).
    choose(box2): YES
    ?- :explain choose(box1)

Queries (with or without ``?-``) end with a ``.``; input continues over several lines until it does.  A
line that starts with ``:`` is a command (``:help`` lists them).  This module is the entry point and the
runner without a terminal: it reads standard input line by line with no prompt, prints plain answers,
and exits with status 1 if any input failed — so ``printf 'choose(box2).\\n' | delp repl prog.delp``
works in scripts.  The rest is in

- `cli.reading`: input as text (statements, comments, strings, positions);
- `cli.session`: the session's program and reasoner, and running one complete input;
- `cli.commands`: the ``:`` commands;
- `cli.terminal`: the prompt_toolkit prompt, completion, highlighting and history (imported only at a
  terminal).

See docs/repl.md.
"""

from __future__ import annotations

import sys
from typing import TextIO

import click

from delp import DelpError, Interrupted

from .commands import Quit
from .main import CRITERIA
from .options import budget_options
from .reading import Input, is_blank
from .session import Session, interruptible, is_complete


def run_plain(session: Session, stream: TextIO) -> int:
    """Read ``stream`` line by line; run each input once it is complete; the rest at the end.  The exit
    status: 1 if an input failed, 130 if Ctrl-C (SIGINT) stopped the run, else 0."""
    pending: list[str] = []
    first = 1
    running = False
    try:
        for n, line in enumerate(iter(stream.readline, ""), 1):
            if not pending:
                first = n
            pending.append(line)
            text = "".join(pending)
            if is_complete(text):
                pending = []
                running = True
                with interruptible(session):
                    session.execute(Input(text, "<stdin>", first))
                running = False
                _flush()
        if pending and not is_blank("".join(pending)):
            running = True
            with interruptible(session):
                session.execute(Input("".join(pending), "<stdin>", first))
    except Quit:
        pass
    except (KeyboardInterrupt, Interrupted):
        _flush()
        session.err.print(f"<stdin>:{first}: interrupted" if running else "interrupted", markup=False, highlight=False)
        return 130
    _flush()
    return 1 if session.failures else 0


def _flush() -> None:
    for f in (sys.stdout, sys.stderr):
        try:
            f.flush()
        except (OSError, ValueError):  # pragma: no cover - closed pipe
            pass


@click.command("repl")
@click.argument("files", nargs=-1, type=str, metavar="[FILE]...")
@click.option(
    "--criterion",
    type=click.Choice(CRITERIA),
    default="specificity",
    show_default=True,
    help="Argument comparison criterion (:criterion changes it).",
)
@click.option("--ascii", "ascii_only", is_flag=True, help="Draw with ASCII only.")
@budget_options
def repl_command(files, criterion, ascii_only, limits):
    """An interactive session over the program in FILE(s) (combined in order).

    \b
    Type queries ending with '.' (with or without '?-'), and commands starting with ':'
    (:help lists them: :explain, :assert, :retract, :listing, :load, :save, ...).
    Without a terminal, standard input is read line by line and only the answers are
    printed; the exit status is 1 if any input failed:
      printf 'choose(box2).\\n' | delp repl programs/paper/example2.delp
    History: $DELP_HISTORY_FILE, else the user's state directory.
    """
    interactive = sys.stdin.isatty() and sys.stdout.isatty()
    session = Session(
        criterion=criterion,
        budget=limits.budget,
        ascii_only=ascii_only,
        interactive=interactive,
        max_input_bytes=limits.max_input_bytes,
    )
    if files:
        try:
            session.load(files)
        except KeyboardInterrupt:  # Ctrl-C while a large program loads
            session.err.print("interrupted", markup=False, highlight=False)
            sys.exit(130)
        except DelpError as e:
            session.files = list(files)
            session.report(str(e))
            if not interactive:
                sys.exit(1)
            session.note("(starting with an empty program; fix the file and type :reload)")
    if interactive:
        from .terminal import run_interactive  # prompt_toolkit: only at a terminal

        sys.exit(run_interactive(session))
    sys.exit(run_plain(session, sys.stdin))
