"""The state of one REPL session and the execution of its inputs, with no terminal: `cli.terminal` and the
plain runner in `cli.repl` read inputs, and hand each complete one (`is_complete`) to `Session.execute`.

The session keeps one `Program` (the loaded files plus this session's ``:assert`` / ``:retract``
changes) and one `Reasoner` built from it; every change builds a new `Reasoner` first and replaces the
old one only if that succeeds, so a change that breaks the program (a syntax error, a contradictory Π, a
priority naming a removed label) is refused and nothing changes.

Answers are computed and shown exactly as ``delp query`` computes and shows them (`Reasoner.query` /
`Reasoner.query_instances`, rendered by `cli.present`).
"""

from __future__ import annotations

import os
import re
import signal
import textwrap
import time
import traceback
from contextlib import contextmanager
from types import FrameType
from typing import Iterator, Sequence

from rich.console import Console

from delp import Answer, Context, ContextSet, DelpError, Interrupted, Literal, Program, ProgramError, Reasoner, parse_query
from delp.context import describe
from delp.source import DEFAULT_MAX_INPUT_BYTES

from . import present
from .answering import Unlisted, answer_queries, context_lines, unlisted_line
from .commands import Quit, UsageError, files_only, resolve, unknown_command
from .main import make_console
from .reading import COMMAND, Input, code_chars, ends_with_dot, is_blank, open_construct, statement_spans


def is_complete(text: str) -> bool:
    """Whether an input is ready to run: a query or clause ending with '.', or a ':' command line.

    ``:assert`` and ``:retract`` take clauses, so they too wait for the final '.' (except ``:retract
    @LABEL``; an empty argument is complete, and is reported as a usage error).
    """
    if is_blank(text):
        return True
    m = COMMAND.match(text)
    if m:
        cmd = resolve(m.group(1))
        if cmd is not None and cmd.clauses:
            rest = text[m.end():]
            if cmd.name == "context" and re.fullmatch(r"\s*(clear|pop)\s*", rest):
                return True
            return is_blank(rest) or ends_with_dot(rest) or re.fullmatch(r"\s*@\w+\s*", rest) is not None
        return True
    return ends_with_dot(text)


def unfinished(text: str) -> str:
    """What an input that is not complete (`is_complete`) still needs, in one line, for a person who
    pressed Enter on an empty line and waits for an answer."""
    if open_construct(text):
        return "a /* comment is not closed: end it with */"  # (a string cannot be open: it ends at its line)
    m = COMMAND.match(text)
    cmd = resolve(m.group(1)) if m else None
    if cmd is not None:
        return f"the clauses of :{cmd.name} are not finished: end each one with '.'"
    return "the clause or query is not finished: end it with '.'"


class Session:
    """The state of one REPL session and the execution of its inputs.  Prints answers to ``out`` and
    errors to ``err``; never raises for a bad input (only `Quit`, and `KeyboardInterrupt` or `Interrupted`
    when Ctrl-C stops an input)."""

    def __init__(
        self,
        *,
        criterion: str = "specificity",
        budget=None,
        ascii_only: bool = False,
        interactive: bool = False,
        max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES,
        out: Console | None = None,
        err: Console | None = None,
    ) -> None:
        self.criterion = criterion
        self.max_input_bytes = max_input_bytes  # the cap on what :load reads for one program (delp.source)
        self.budget = budget
        self.interactive = interactive
        if out is None:
            out, ascii_only = make_console(ascii_only, None)
        self.out = out
        self.ascii_only = ascii_only
        self.err = err or Console(stderr=True, highlight=False, soft_wrap=True, emoji=False)
        self.files: list[str] = []
        self.program = Program()
        self._reasoner: Reasoner | None = Reasoner(self.program, criterion, budget)
        self.changes = 0  # :assert / :retract changes since the files were loaded
        self.timing = False
        self.failures = 0
        self.context: tuple[ContextSet, ...] = ()  # the sets of :context, applied in order to every query

    # --- the reasoner ---------------------------------------------------------------------------
    @property
    def reasoner(self) -> Reasoner:
        """The reasoner for `program`.  Rebuilt after an interrupted or crashed query, whose partly
        filled memo tables are not trusted."""
        if self._reasoner is None:
            self._reasoner = Reasoner(self.program, self.criterion, self.budget)
        return self._reasoner

    @property
    def view(self) -> Reasoner:
        """The reasoner queries use: `reasoner` under the session's context (`Reasoner.under`; itself when
        there is no context)."""
        if not self.context:
            return self.reasoner
        return self.reasoner.under(Context(self.context))

    def discard_reasoner(self) -> None:
        self._reasoner = None

    def replace_program(self, program: Program, criterion: str | None = None) -> None:
        """Switch to ``program`` only if a `Reasoner` can be built for it (Π non-contradictory, ...)."""
        crit = criterion or self.criterion
        r = Reasoner(program, crit, self.budget)  # raises: nothing changes
        self.program, self._reasoner, self.criterion = program, r, crit

    def load(self, files: Sequence[str]) -> None:
        """Switch to the program of ``files`` (combined in order), read as `Program.from_files` reads
        them: regular files only, within the input cap (a device, FIFO or directory is refused without
        being read).  Standard input is not a program here: it is where the REPL reads its input."""
        if "-" in files:
            raise UsageError(
                "cannot load '-': the REPL reads its own input from standard input\nhint: give the program as a file"
            )
        try:
            prog = Program.from_files(list(files), self.max_input_bytes)
        except ProgramError as e:
            raise files_only(e) from None
        self.replace_program(prog)
        self.files = list(files)
        self.changes = 0

    # --- output ---------------------------------------------------------------------------------
    def say(self, text: str, style: str | None = None) -> None:
        """Print a line as it is (an answer, a clause: never broken)."""
        self.out.print(text, markup=False, highlight=False, soft_wrap=True, style=style)

    def say_prose(self, text: str, indent: str = "", hang: str | None = None, style: str | None = None) -> None:
        """Prose (the banner, help, notes): at a terminal, wrapped at word boundaries for its width (the
        terminal would break words), the first line indented by ``indent`` and the others by ``hang``
        (default: ``indent``); piped, one line as it is."""
        if not self.interactive:
            self.say(indent + text, style)
            return
        width = self.out.width
        hang = indent if hang is None else hang
        if width - len(hang) < 24:  # too narrow to hang: a plain indent
            hang = indent if width - len(indent) >= 24 else ""
        for line in textwrap.wrap(text, width, initial_indent=indent, subsequent_indent=hang, break_on_hyphens=False):
            self.say(line, style)

    def note(self, text: str) -> None:
        """A remark that only makes sense to a person at a terminal (dim, wrapped; not printed when piped)."""
        if self.interactive:
            self.say_prose(text, style="dim")

    def report(self, message: str, inp: Input | None = None) -> None:
        self.failures += 1
        first, _, rest = message.partition("\n")
        if not re.match(r"\S+:\d+(:\d+)?: ", first):
            if not first.startswith(("error:", "refused")):
                first = "error: " + first
            if inp is not None and not self.interactive:
                first = f"{inp.source}:{inp.line}: {first}"
        self.err.print(first + ("\n" + rest if rest else ""), markup=False, highlight=False, soft_wrap=True)

    # --- running one input ----------------------------------------------------------------------
    def execute(self, inp: Input) -> None:
        """Run one complete input.  Errors are reported and counted; `Quit` and Ctrl-C (`KeyboardInterrupt`,
        or the engine's `Interrupted`) propagate."""
        try:
            self._execute(inp)
        except (Quit, KeyboardInterrupt, Interrupted):
            raise
        except DelpError as e:
            self.report(str(e), inp)
        except Exception as e:  # a bug: one line, never the end of the session
            self.discard_reasoner()
            if os.environ.get("DELP_DEBUG"):
                self.err.print(traceback.format_exc(), markup=False, highlight=False)
            detail = f": {e}" if str(e) else ""
            self.report(f"internal error: {type(e).__name__}{detail} (set DELP_DEBUG=1 for a traceback; please report it)", inp)

    def interrupt(self) -> None:
        """Ask a running query to stop (`Reasoner.interrupt`; safe from a signal handler)."""
        r = self._reasoner
        if r is not None:
            r.interrupt()

    def interrupted(self) -> None:
        """After Ctrl-C stopped an input: the reasoner's memo tables are not trusted; the program stays."""
        self.discard_reasoner()
        self.failures += 1
        self.err.print("interrupted (the program is unchanged)", markup=False, highlight=False)

    def _execute(self, inp: Input) -> None:
        text = inp.text
        if is_blank(text):
            return
        m = COMMAND.match(text)
        if m:
            word = m.group(1)
            cmd = resolve(word)
            if cmd is None:
                raise UsageError(unknown_command(word))
            cmd.run(self, inp, m.end())
            return
        for start, end in statement_spans(text):
            self._statement(inp, start, end)

    def _statement(self, inp: Input, start: int, end: int) -> None:
        piece = inp.text[start:end]
        code = "".join(c for _i, c in code_chars(piece))
        if re.search(r"-<|<-|:-|←|≺", code) or re.match(r"\s*(\(\w+\)|@\w+)", code):
            raise UsageError(
                f"that is a clause, not a query: {piece.strip()}\nhint: to add it to the program, write :assert {piece.strip()}"
            )
        if code.lstrip().startswith("#include"):
            raise UsageError("#include is not a query\nhint: to read a file, write :load FILE")
        lit, _pos = parse_query(inp.masked(start, end), inp.source)
        if lit == Literal("halt") and not self.reasoner.in_language(lit):
            raise Quit()
        self.ask(lit)

    # --- answering (the same calls as `delp query`) ---------------------------------------------
    def answers(self, lit: Literal, *, full: bool = False, explain: bool = False,
                unlisted: Unlisted | None = None) -> list[Answer]:
        """As `delp query`: a query with variables answers its instances with an argument on either side,
        and puts the count of the others in ``unlisted`` (`cli.answering.answer_queries`)."""
        ((_text, _lit, answers),) = answer_queries(self.view, [str(lit)], full=full, trees=explain,
                                                   unlisted=unlisted)
        return answers

    def ask(self, lit: Literal) -> None:
        t0 = time.perf_counter()
        unlisted: Unlisted = {}
        answers = self.answers(lit, unlisted=unlisted)
        elapsed = time.perf_counter() - t0
        if not answers and not unlisted:
            self.say(f"{lit}: no ground instances (the program has no constants)")
        for a in answers:
            self.say(present.answer_line(a))
        for query, (others, status) in unlisted.items():
            self.say(unlisted_line(query, others, status))
        others, others_status = next(iter(unlisted.values()), (0, None))
        if not lit.is_ground and len(answers) + others > 1:
            self.note(present.instances_summary(answers, others, others_status))
        self.show_time(elapsed)

    def show_time(self, elapsed: float) -> None:
        if self.timing:
            shown = f"{elapsed * 1000:.1f} ms" if elapsed < 1 else f"{elapsed:.2f} s"
            self.say(f"% time: {shown}", style="dim")

    def explain(self, lit: Literal, *, full: bool, lines: bool, derivation: bool, why_not: bool) -> None:
        """As `delp query --explain`: the same calls, the same extras, one `Namer` for all instances; under
        a context, what it did first (as `delp query --context ... --explain`)."""
        r = self.view
        t0 = time.perf_counter()
        answers = self.answers(lit, full=full, explain=True)
        nd = r.non_defeaters_in(answers) if why_not else None
        elapsed = time.perf_counter() - t0
        labels = r.program.fact_labels() if derivation else None
        if r.context_report is not None:
            for line in context_lines(describe(r.context_report)):
                self.say(line)
            self.out.print()
        if not answers:
            self.say(f"{lit}: no ground instances (the program has no constants)")
        namer = present.Namer()
        namer.visit_answers(answers, rejected=why_not, not_defeaters=nd)
        for i, a in enumerate(answers):
            if i:
                self.out.print()
            self.out.print(
                present.group(
                    present.explain_renderables(
                        a,
                        namer,
                        ascii_only=self.ascii_only,
                        derivation=derivation,
                        lines=lines,
                        why_not=why_not,
                        not_defeaters=nd,
                        fact_labels=labels,
                        criterion=r.criterion_name,
                    )
                )
            )
        self.show_time(elapsed)


@contextmanager
def interruptible(session: Session) -> Iterator[None]:
    """While an input runs, Ctrl-C (SIGINT) stops it.  The handler raises `KeyboardInterrupt` at once, as
    Python's own handler does, and also asks the reasoner to stop (`Session.interrupt`): a
    `KeyboardInterrupt` raised where the interpreter cannot pass it on (code run from inside the
    interpreter's own machinery swallows it) would otherwise be lost, and the query would run to its end;
    the reasoner raises `Interrupted` at its next budget check instead.  The caller catches both."""

    def handler(signum: int, frame: FrameType | None) -> None:
        session.interrupt()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
