"""`delp repl`: an interactive session over a DeLP program, for people used to a Prolog top level.

    $ delp repl programs/paper/example2.delp
    ?- choose(box2).
    choose(box2): YES
    ?- :explain choose(box1)

Queries (with or without ``?-``) end with a ``.``; input continues over several lines until it does.  A
line that starts with ``:`` is a command (``:help`` lists them).  The session keeps one `Program` (the
loaded files plus this session's ``:assert`` / ``:retract`` changes) and one `Reasoner` built from it;
every change builds a new `Reasoner` first and replaces the old one only if that succeeds, so a change
that breaks the program (a syntax error, a contradictory Π, a priority naming a removed label) is refused
and nothing changes.

On a terminal it uses prompt_toolkit: persistent history (``DELP_HISTORY_FILE``, else the user's state
directory), history search (up-arrow prefix search, Ctrl-R), tab completion of commands, predicates,
constants, clauses (``:retract``) and files, and syntax highlighting.  Without a terminal it reads
standard input line by line with no prompt, prints plain answers, and exits with status 1 if any input
failed — so ``printf 'choose(box2).\\n' | delp repl prog.delp`` works in scripts.

Answers are computed and shown exactly as ``delp query`` computes and shows them (`Reasoner.query` /
`Reasoner.query_instances`, rendered by `cli.present`).  See docs/repl.md.
"""

from __future__ import annotations

import difflib
import os
import re
import shlex
import signal
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence, TextIO

import click
from rich.console import Console

from delp import (
    Answer,
    Builtin,
    Const,
    DelpError,
    Interrupted,
    Literal,
    Position,
    Priority,
    Program,
    Reasoner,
    Rule,
    Var,
    parse_query,
)
from delp import __version__

from . import present
from .main import CRITERIA, budget_options, make_console

HISTORY_ENV = "DELP_HISTORY_FILE"
HISTORY_LIMIT = 10_000  # entries kept in the history file: older ones are dropped when a session starts
PROMPT = "?- "


# ====================================================================================================
# Reading input: when is it complete, and where do its statements start and end
# ====================================================================================================
def _code_chars(text: str) -> Iterator[tuple[int, str]]:
    """(index, character) of the characters of ``text`` that are code: not in a comment or a string.

    A string is yielded as its opening quote only (so a '.' or '%' inside it is not seen).  An
    unterminated block comment or string swallows the rest of the text.
    """
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "%":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
            continue
        if c == '"':
            yield i, c
            i += 1
            while i < n and text[i] not in '"\n':
                i += 2 if text[i] == "\\" else 1
            i += 1
            continue
        yield i, c
        i += 1


def _open_construct(text: str) -> bool:
    """True if ``text`` ends inside a block comment or a string."""
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "%":
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                return True
            i = j + 2
        elif c == '"':
            i += 1
            while i < n and text[i] not in '"\n':
                i += 2 if text[i] == "\\" else 1
            if i >= n:
                return True
            i += 1
        else:
            i += 1
    return False


def _ends_with_dot(text: str) -> bool:
    if _open_construct(text):
        return False
    last = ""
    for _i, c in _code_chars(text):
        if not c.isspace():
            last = c
    return last == "."


def _is_blank(text: str) -> bool:
    return all(c.isspace() for _i, c in _code_chars(text))


_COMMAND = re.compile(r"\s*:([A-Za-z?]*)")


def is_complete(text: str) -> bool:
    """Whether an input is ready to run: a query or clause ending with '.', or a ':' command line.

    ``:assert`` and ``:retract`` take clauses, so they too wait for the final '.' (except ``:retract
    @LABEL``; an empty argument is complete, and is reported as a usage error).
    """
    if _is_blank(text):
        return True
    m = _COMMAND.match(text)
    if m:
        cmd = _resolve(m.group(1))
        if cmd is not None and cmd.clauses:
            rest = text[m.end():]
            return _is_blank(rest) or _ends_with_dot(rest) or re.fullmatch(r"\s*@\w+\s*", rest) is not None
        return True
    return _ends_with_dot(text)


def statement_spans(text: str, start: int = 0, end: int | None = None) -> list[tuple[int, int]]:
    """[start, end) spans of the statements of text[start:end], each ending with its '.' (the last one
    may lack it); blank pieces and comments are left out."""
    end = len(text) if end is None else end
    spans: list[tuple[int, int]] = []
    begin = None
    for i, c in _code_chars(text[:end]):
        if i < start:
            continue
        if begin is None:
            if c.isspace():
                continue
            begin = i
        if c == ".":
            spans.append((begin, i + 1))
            begin = None
    if begin is not None:
        spans.append((begin, end))
    return spans


@dataclass(frozen=True)
class Input:
    """One complete input (perhaps several lines), where it came from, and how to parse a piece of it so
    that error positions point into the input itself (``<stdin>:LINE:COLUMN`` when piped)."""

    text: str
    source: str = "<input>"
    line: int = 1  # line of the source where the input starts

    def masked(self, start: int, end: int | None = None) -> str:
        """text[start:end], preceded by blank lines and spaces so that positions are those of the source."""
        end = len(self.text) if end is None else end
        before = "".join(c if c == "\n" else " " for c in self.text[:start])
        return "\n" * (self.line - 1) + before + self.text[start:end]

    def line_of(self, index: int) -> int:
        return self.line + self.text.count("\n", 0, index)


# ====================================================================================================
# Commands
# ====================================================================================================
@dataclass(frozen=True)
class Command:
    name: str
    usage: str
    summary: str
    detail: str
    run: Callable[["Session", Input, int], None]  # (session, input, index where the argument starts)
    aliases: tuple[str, ...] = ()
    clauses: bool = False  # the argument is clauses: the input is complete only at a final '.'

    @property
    def synopsis(self) -> str:
        """The usage without its options (for the :help list)."""
        if self.usage.count("[--") < 2:
            return self.usage
        return re.sub(r"\s*\[--.*", " [OPTIONS]", self.usage)


COMMANDS: dict[str, Command] = {}


def command(name: str, usage: str, summary: str, detail: str = "", aliases: tuple[str, ...] = (), clauses: bool = False):
    def deco(fn):
        COMMANDS[name] = Command(name, usage, summary, detail, fn, aliases, clauses)
        return fn

    return deco


def _resolve(word: str) -> Command | None:
    """A command by name, alias or unique prefix."""
    word = word.lower()
    if word in COMMANDS:
        return COMMANDS[word]
    for c in COMMANDS.values():
        if word in c.aliases:
            return c
    hits = [c for c in COMMANDS.values() if c.name.startswith(word)] if word else []
    return hits[0] if len(hits) == 1 else None


class Quit(Exception):
    """Raised by :quit."""


class UsageError(DelpError):
    """A command used wrongly (reported like any error; the session goes on)."""


class Refused(DelpError):
    """A change to the program that was refused; the program is unchanged."""


# ====================================================================================================
# The session
# ====================================================================================================
class Session:
    """The state of one REPL session and the execution of its inputs.  Prints answers to ``out`` and
    errors to ``err``; never raises for a bad input (except `Quit` and `KeyboardInterrupt`)."""

    def __init__(
        self,
        *,
        criterion: str = "specificity",
        budget=None,
        ascii_only: bool = False,
        interactive: bool = False,
        out: Console | None = None,
        err: Console | None = None,
    ) -> None:
        self.criterion = criterion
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

    # --- the reasoner ---------------------------------------------------------------------------
    @property
    def reasoner(self) -> Reasoner:
        """The reasoner for `program`.  Rebuilt after an interrupted or crashed query, whose partly
        filled memo tables are not trusted."""
        if self._reasoner is None:
            self._reasoner = Reasoner(self.program, self.criterion, self.budget)
        return self._reasoner

    def discard_reasoner(self) -> None:
        self._reasoner = None

    def replace_program(self, program: Program, criterion: str | None = None) -> None:
        """Switch to ``program`` only if a `Reasoner` can be built for it (Π non-contradictory, ...)."""
        crit = criterion or self.criterion
        r = Reasoner(program, crit, self.budget)  # raises: nothing changes
        self.program, self._reasoner, self.criterion = program, r, crit

    def load(self, files: Sequence[str]) -> None:
        prog = Program.from_files(list(files))
        self.replace_program(prog)
        self.files = list(files)
        self.changes = 0

    # --- output ---------------------------------------------------------------------------------
    def say(self, text: str, style: str | None = None) -> None:
        self.out.print(text, markup=False, highlight=False, soft_wrap=True, style=style)

    def note(self, text: str) -> None:
        """A remark that only makes sense to a person at a terminal (dim; not printed when piped)."""
        if self.interactive:
            self.say(text, style="dim")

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

    def interrupted(self) -> None:
        self.discard_reasoner()
        self.failures += 1
        self.err.print("interrupted (the program is unchanged)", markup=False, highlight=False)

    def _execute(self, inp: Input) -> None:
        text = inp.text
        if _is_blank(text):
            return
        m = _COMMAND.match(text)
        if m:
            word = m.group(1)
            cmd = _resolve(word)
            if cmd is None:
                raise UsageError(_unknown_command(word))
            cmd.run(self, inp, m.end())
            return
        for start, end in statement_spans(text):
            self._statement(inp, start, end)

    def _statement(self, inp: Input, start: int, end: int) -> None:
        piece = inp.text[start:end]
        code = "".join(c for _i, c in _code_chars(piece))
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
    def answers(self, lit: Literal, *, full: bool = False, explain: bool = False) -> list[Answer]:
        r = self.reasoner
        if lit.is_ground:
            return [r.query(lit, full=full, explain=explain)]
        return r.query_instances(lit, full=full, explain=explain)

    def ask(self, lit: Literal) -> None:
        t0 = time.perf_counter()
        answers = self.answers(lit)
        elapsed = time.perf_counter() - t0
        if not answers:
            self.say(f"{lit}: no ground instances (the program has no constants)")
        for a in answers:
            self.say(present.answer_line(a))
        if not lit.is_ground and len(answers) > 1:
            self.note(present.instances_summary(answers))
        self.show_time(elapsed)

    def show_time(self, elapsed: float) -> None:
        if self.timing:
            shown = f"{elapsed * 1000:.1f} ms" if elapsed < 1 else f"{elapsed:.2f} s"
            self.say(f"% time: {shown}", style="dim")

    def explain(self, lit: Literal, *, full: bool, lines: bool, derivation: bool, why_not: bool) -> None:
        """As `delp query --explain`: the same calls, the same extras, one `Namer` for all instances."""
        r = self.reasoner
        t0 = time.perf_counter()
        answers = self.answers(lit, full=full, explain=True)
        nd = r.non_defeaters_in(answers) if why_not else None
        elapsed = time.perf_counter() - t0
        labels = self.program.fact_labels() if derivation else None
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


def _unknown_command(word: str) -> str:
    names = [c.name for c in COMMANDS.values()]
    if not word:
        return "a command needs a name after ':'\nhint: type :help for the list"
    hits = [c.name for c in COMMANDS.values() if c.name.startswith(word.lower())]
    if len(hits) > 1:
        return f"ambiguous command :{word}: " + ", ".join(f":{h}" for h in hits)
    close = difflib.get_close_matches(word.lower(), names, n=1)
    hint = f"did you mean :{close[0]}? " if close else ""
    return f"unknown command :{word}\nhint: {hint}type :help for the list"


# --- arguments of commands --------------------------------------------------------------------------
_FLAG = re.compile(r"(?<!\S)--[A-Za-z][\w-]*")


def _take_flags(inp: Input, start: int, allowed: Sequence[str]) -> tuple[set[str], Input]:
    """Remove --flags from the argument (replacing them with spaces, so positions stay right)."""
    text = inp.text
    found: set[str] = set()
    out = list(text)
    code = {i for i, _c in _code_chars(text)}
    for m in _FLAG.finditer(text, start):
        if m.start() not in code:
            continue
        flag = m.group(0)
        if flag not in allowed:
            raise UsageError(f"unknown option {flag}; this command takes: {' '.join(allowed) or 'no options'}")
        found.add(flag)
        for i in range(m.start(), m.end()):
            out[i] = " "
    return found, Input("".join(out), inp.source, inp.line)


def _words(inp: Input, start: int) -> list[str]:
    try:
        return shlex.split(inp.text[start:])
    except ValueError as e:
        raise UsageError(f"cannot read the arguments: {e}") from None


def _query_literals(inp: Input, start: int, what: str) -> list[Literal]:
    spans = statement_spans(inp.text, start)
    if not spans:
        raise UsageError(f"{what} needs a query, e.g. {what} choose(box1)")
    return [parse_query(inp.masked(s, e), inp.source)[0] for s, e in spans]


_LABEL = r"(?:@([A-Za-z0-9_]+)|\(\s*([A-Za-z0-9_]+)\s*\))"
_PRIORITY = re.compile(rf"\s*{_LABEL}\s*>\s*{_LABEL}\s*\.?\s*")


def _clauses(inp: Input, start: int, what: str) -> tuple[list[Rule], list[Priority]]:
    """The clauses and priorities written after a command.

    Priorities are read here (``@r1 > @r2.``), not by `Program.from_text`, because a program checks
    that its priorities name its own labels, and these name labels of the session's program.
    """
    if _is_blank(inp.text[start:]):
        raise UsageError(f"{what} needs one or more clauses, e.g. {what} near(box1, store).")
    prios: list[Priority] = []
    keep = [False] * len(inp.text)
    for a, b in statement_spans(inp.text, start):
        m = _PRIORITY.fullmatch("".join(c for _i, c in _code_chars(inp.text[a:b])))
        if m:
            line = inp.line_of(a)
            col = a - (inp.text.rfind("\n", 0, a) + 1) + 1
            prios.append(Priority(m.group(1) or m.group(2), m.group(3) or m.group(4), Position(inp.source, line, col)))
        else:
            keep[a:b] = [True] * (b - a)
    text = "\n" * (inp.line - 1) + "".join(c if k or c == "\n" else " " for c, k in zip(inp.text, keep))
    rules = list(Program.from_text(text, inp.source, base_dir=Path.cwd()).rules) if any(keep) else []
    return rules, prios


def _shape(rule: Rule) -> tuple:
    """A rule up to the names of its variables (and without its label)."""
    names: dict[str, int] = {}

    def term(t):
        if type(t) is Var:
            return ("V", names.setdefault(t.name, len(names)))
        return ("C", t)

    def item(b):
        if type(b) is Builtin:
            return ("B", b.op, term(b.left), term(b.right))
        return ("L", b.predicate, b.negated, tuple(term(a) for a in b.args))

    return (item(rule.head), tuple(item(b) for b in rule.body), rule.kind)


def _count(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _program_size(p: Program) -> str:
    return f"{_count(len(p.rules), 'clause')}, {_count(len(p.priorities), 'priority')}".replace("prioritys", "priorities")


# --- the commands -----------------------------------------------------------------------------------
@command("help", ":help [COMMAND]", "list the commands, or describe one", aliases=("h", "?"))
def _help(s: Session, inp: Input, start: int) -> None:
    words = _words(inp, start)
    if words:
        c = _resolve(words[0].lstrip(":"))
        if c is None:
            raise UsageError(_unknown_command(words[0].lstrip(":")))
        s.say(c.usage)
        s.say(f"  {c.summary}")
        if c.detail:
            for line in c.detail.strip("\n").splitlines():
                s.say(f"  {line}")
        if c.aliases:
            s.say("  also: " + ", ".join(f":{a}" for a in c.aliases))
        return
    width = max(len(c.synopsis) for c in COMMANDS.values())
    s.say("Queries end with '.', with or without '?-':  choose(box2).   ?- ~pref(X, box1).")
    s.say("A query with variables is answered for each ground instance.  Commands:")
    for c in COMMANDS.values():
        s.say(f"  {c.synopsis:<{width}}  {c.summary}")
    s.say("A unique prefix is enough (:expl).  :help COMMAND tells more, and lists the OPTIONS.")
    s.say("Keys: Tab completes; Up/Down recall the history (by prefix); Ctrl-R searches it;")
    s.say("Ctrl-C interrupts a query or clears the input; Ctrl-D on an empty line leaves.")


@command(
    "load",
    ":load FILE...",
    "replace the program with FILE(s), dropping this session's changes",
    "The files are combined in order, as `delp query FILE -i MORE`.  If one cannot be read or the\n"
    "program is not valid, the current program stays.  :reload reads the same files again.",
)
def _load(s: Session, inp: Input, start: int) -> None:
    files = _words(inp, start)
    if not files:
        raise UsageError("usage: :load FILE...")
    dropped = s.changes
    s.load(files)
    s.say(f"loaded {', '.join(files)}: {_program_size(s.program)}")
    if dropped:
        s.note(f"({_count(dropped, 'session change')} dropped)")


@command(
    "reload",
    ":reload",
    "read the loaded files again, dropping this session's changes",
    "Use it after editing the files.  If they no longer load, the current program stays.",
)
def _reload(s: Session, inp: Input, start: int) -> None:
    if _words(inp, start):
        raise UsageError("usage: :reload  (to read other files, use :load FILE...)")
    if not s.files:
        raise UsageError("no files are loaded; use :load FILE...")
    dropped = s.changes
    s.load(s.files)
    s.say(f"reloaded {', '.join(s.files)}: {_program_size(s.program)}")
    if dropped:
        s.note(f"({_count(dropped, 'session change')} dropped)")


EXPLAIN_FLAGS = ("--full", "--lines", "--derivation", "--why-not")


@command(
    "explain",
    ":explain QUERY [--full] [--lines] [--derivation] [--why-not]",
    "the answer with its arguments and dialectical trees",
    "As `delp query --explain`.  --full builds whole trees (not pruned), --lines lists the\n"
    "argumentation lines, --derivation shows the strict rules and facts each argument uses,\n"
    "--why-not shows the defeaters that could not extend a line and why.",
)
def _explain(s: Session, inp: Input, start: int) -> None:
    flags, inp = _take_flags(inp, start, EXPLAIN_FLAGS)
    for lit in _query_literals(inp, start, ":explain"):
        s.explain(
            lit,
            full="--full" in flags,
            lines="--lines" in flags,
            derivation="--derivation" in flags,
            why_not="--why-not" in flags,
        )


ARGS_FLAGS = ("--derivation", "--defeaters")


@command(
    "args",
    ":args LITERAL [--derivation] [--defeaters]",
    "the arguments for LITERAL (for each instance, with variables)",
    "As `delp args`.  --defeaters also lists each argument's defeaters and the counter-arguments\n"
    "that are not defeaters.",
)
def _args(s: Session, inp: Input, start: int) -> None:
    flags, inp = _take_flags(inp, start, ARGS_FLAGS)
    r = s.reasoner
    for lit in _query_literals(inp, start, ":args"):
        lits = [lit] if lit.is_ground else r.instances(lit)
        found = [(l, r.arguments(l)) for l in lits]
        found = [(l, xs) for l, xs in found if xs]
        if not found:
            s.say(f"no argument for {lit}")
            continue
        defs = nds = None
        if "--defeaters" in flags:
            defs = {a: r.defeaters(a) for _l, xs in found for a in xs}
            nds = {a: r.non_defeaters(a) for _l, xs in found for a in xs}
        s.out.print(
            present.group(
                present.arguments_renderables(
                    found,
                    present.Namer(),
                    derivation="--derivation" in flags,
                    defeaters=defs,
                    not_defeaters=nds,
                    fact_labels=s.program.fact_labels() if "--derivation" in flags else None,
                    ascii_only=s.ascii_only,
                    criterion=r.criterion_name,
                )
            )
        )


@command(
    "listing",
    ":listing [PREDICATE[/ARITY]]",
    "the program, or the clauses for one predicate",
    "Clauses are shown in canonical syntax, in program order (includes expanded), with the\n"
    "priorities that name their labels.  ~p and p are the same predicate here.",
)
def _listing(s: Session, inp: Input, start: int) -> None:
    words = _words(inp, start)
    if len(words) > 1:
        raise UsageError("usage: :listing [PREDICATE[/ARITY]]")
    if not words:
        lines = present.listing_lines(s.program)
        for line in lines:
            s.say(line)
        if not lines:
            s.say("% the program is empty")
        return
    m = re.fullmatch(r"~?([a-z][A-Za-z0-9_]*)(?:/(\d+))?\.?", words[0])
    if not m:
        raise UsageError(f"not a predicate: {words[0]} (write e.g. :listing choose or :listing choose/1)")
    name, arity = m.group(1), (int(m.group(2)) if m.group(2) else None)
    lines = present.listing_lines(s.program, name, arity)
    for line in lines:
        s.say(line)
    if not lines:
        s.say(f"% no clauses for {name}{'' if arity is None else f'/{arity}'}")


@command(
    "assert",
    ":assert CLAUSE...",
    "add facts, rules or priorities (for this session)",
    "Write clauses as in a file, each ending with '.'; they may span several lines.  The program is\n"
    "checked again (a new reasoner is built): a change that makes the strict part contradictory, or\n"
    "that reuses a label, is refused with the reason, and nothing changes.",
    clauses=True,
)
def _assert(s: Session, inp: Input, start: int) -> None:
    new_rules, new_prios = _clauses(inp, start, ":assert")
    existing = set(s.program.rules)
    rules: list[Rule] = []
    skipped: list[Rule | Priority] = []
    for r in new_rules:
        if r in existing or r in rules:
            skipped.append(r)
        else:
            rules.append(r)
    prios = [p for p in new_prios if p not in s.program.priorities]
    skipped += [p for p in new_prios if p in s.program.priorities]
    for x in skipped:
        s.say(f"already in the program: {x}")
    if not rules and not prios:
        return
    _change(s, lambda: Program(s.program.rules + tuple(rules), s.program.priorities + tuple(prios)))
    for done in [*rules, *prios]:
        s.say(f"asserted: {done}")
    s.changes += 1


@command(
    "retract",
    ":retract CLAUSE... | @LABEL",
    "remove facts, rules or priorities (for this session)",
    "A clause matches a clause of the program written the same way up to the names of its variables;\n"
    "without a label it matches whatever the label (so `:retract far(box1, store).` removes\n"
    "`(68) far(box1, store).`).  @LABEL removes the rule with that label.  If one clause is not in\n"
    "the program, nothing is removed.  The program is checked again, as for :assert.",
    clauses=True,
)
def _retract(s: Session, inp: Input, start: int) -> None:
    arg = inp.text[start:].strip()
    rules = list(s.program.rules)
    prios = list(s.program.priorities)
    removed: list = []
    m = re.fullmatch(r"@([A-Za-z0-9_]+)\s*\.?", arg)
    if m:
        hit = next((r for r in rules if r.label == m.group(1)), None)
        if hit is None:
            raise UsageError(f"no clause has the label @{m.group(1)}")
        rules.remove(hit)
        removed.append(hit)
    else:
        gone_rules, gone_prios = _clauses(inp, start, ":retract")
        for g in gone_rules:
            key = _shape(g)
            at = next(
                (i for i, r in enumerate(rules) if _shape(r) == key and (g.label is None or g.label == r.label)),
                None,
            )
            if at is None:
                raise UsageError(f"no such clause: {g}" + ("" if g.label is None else " (with that label)"))
            removed.append(rules.pop(at))
        for p in gone_prios:
            if p not in prios:
                raise UsageError(f"no such priority: {p}")
            prios.remove(p)
            removed.append(p)
    _change(s, lambda: Program(tuple(rules), tuple(prios)))
    for x in removed:
        s.say(f"retracted: {x}")
    s.changes += 1


def _change(s: Session, build: Callable[[], Program]) -> None:
    """Switch to the program ``build()`` makes, or refuse (and change nothing) if it is not valid."""
    try:
        s.replace_program(build())
    except DelpError as e:
        raise Refused(f"refused (the program is unchanged): {e}") from None


@command(
    "criterion",
    ":criterion [specificity|priorities]",
    "show or set the comparison criterion",
    "specificity is generalized specificity; priorities compares rules by the program's\n"
    "@r1 > @r2 declarations.",
)
def _criterion(s: Session, inp: Input, start: int) -> None:
    words = _words(inp, start)
    if not words:
        s.say(f"criterion: {s.criterion}")
        return
    if len(words) > 1 or words[0] not in CRITERIA:
        raise UsageError(f"usage: :criterion [{'|'.join(CRITERIA)}]")
    try:
        s.replace_program(s.program, words[0])
    except DelpError as e:
        raise Refused(f"refused (the criterion is unchanged): {e}") from None
    s.say(f"criterion: {s.criterion}")


@command("ground", ":ground", "the relevant ground program (as `delp ground`)")
def _ground(s: Session, inp: Input, start: int) -> None:
    if _words(inp, start):
        raise UsageError("usage: :ground")
    for line in present.ground_program_text(s.reasoner.full_ground()).splitlines():
        s.say(line)


@command("time", ":time [on|off]", "toggle (or set) timing of each answer")
def _time(s: Session, inp: Input, start: int) -> None:
    words = _words(inp, start)
    if words and words[0] not in ("on", "off"):
        raise UsageError("usage: :time [on|off]")
    s.timing = (words[0] == "on") if words else not s.timing
    s.say(f"timing {'on' if s.timing else 'off'}")


@command(
    "save",
    ":save FILE [--force]",
    "write the program to FILE (--force to overwrite)",
    "The program is written in canonical syntax with includes expanded; loading the file gives the\n"
    "same program.",
)
def _save(s: Session, inp: Input, start: int) -> None:
    flags, inp = _take_flags(inp, start, ("--force",))
    words = _words(inp, start)
    if len(words) != 1:
        raise UsageError("usage: :save FILE [--force]")
    path = Path(words[0]).expanduser()
    text = str(s.program)
    try:
        with open(path, "w" if "--force" in flags else "x", encoding="utf-8") as f:
            f.write(text)
    except FileExistsError:
        raise UsageError(f"{words[0]} exists; to overwrite it, write :save {words[0]} --force") from None
    except OSError as e:
        raise UsageError(f"cannot write {words[0]}: {e.strerror or e}") from None
    s.say(f"saved {_program_size(s.program)} to {words[0]}")


@command("quit", ":quit", "leave the REPL (also Ctrl-D, or halt.)", aliases=("q", "exit", "halt"))
def _quit(s: Session, inp: Input, start: int) -> None:
    raise Quit()


# ====================================================================================================
# The terminal: completion, highlighting, history
# ====================================================================================================
def history_path() -> Path | None:
    """``$DELP_HISTORY_FILE`` (empty: no persistent history), else the user's state directory."""
    env = os.environ.get(HISTORY_ENV)
    if env is not None:
        return Path(env).expanduser() if env.strip() else None
    import platformdirs

    return platformdirs.user_state_path("delp", appauthor=False) / "repl_history"


def trim_history(path: Path, limit: int = HISTORY_LIMIT) -> int:
    """Keep the newest ``limit`` entries of a prompt_toolkit history file (an entry is a ``#`` timestamp
    line and its ``+`` lines), so that the file does not grow without bound; the file is replaced
    atomically, and left alone when it holds no more than ``limit``.  Returns the entries dropped."""
    try:
        data = path.read_bytes()
    except OSError:
        return 0
    starts = [0] if data.startswith(b"#") else []
    i = data.find(b"\n#")
    while i != -1:
        starts.append(i + 1)
        i = data.find(b"\n#", i + 1)
    if len(starts) <= limit:
        return 0
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_bytes(b"\n" + data[starts[-limit]:])
        os.replace(tmp, path)
    except OSError:
        return 0
    return len(starts) - limit


def _vocabulary(program: Program) -> tuple[dict[str, set[int]], list[str]]:
    preds: dict[str, set[int]] = {}
    consts: dict[str, None] = {}
    for r in program.rules:
        for item in (r.head, *r.body):
            if type(item) is Literal:
                preds.setdefault(item.predicate, set()).add(item.arity)
                args = item.args
            else:
                args = (item.left, item.right)
            for a in args:
                if type(a) is Const:
                    consts.setdefault(str(a), None)
    return preds, sorted(consts)


def _paren_depth(text: str) -> int:
    depth = 0
    for _i, c in _code_chars(text):
        if c == "(":
            depth += 1
        elif c == ")":
            depth = max(depth - 1, 0)
        elif c == ".":
            depth = 0
    return depth


def make_completer(session: Session):
    from prompt_toolkit.completion import Completer, Completion, PathCompleter
    from prompt_toolkit.document import Document

    paths = PathCompleter(expanduser=True)

    class DelpCompleter(Completer):
        def __init__(self) -> None:
            self._for: Program | None = None
            self._vocab: tuple[dict[str, set[int]], list[str]] = ({}, [])

        def vocab(self):
            if self._for is not session.program:
                self._for = session.program
                self._vocab = _vocabulary(session.program)
            return self._vocab

        def get_completions(self, document, complete_event):
            text = document.text_before_cursor
            m = re.fullmatch(r"\s*:([A-Za-z?]*)", text)
            if m:
                word = m.group(1).lower()
                for c in COMMANDS.values():
                    if c.name.startswith(word):
                        yield Completion(":" + c.name, -len(word) - 1, display_meta=c.summary)
                return
            m = re.match(r"\s*:([A-Za-z?]+)\s", text)
            cmd = _resolve(m.group(1)) if m else None
            if cmd is not None:
                arg = text[m.end():]
                last = re.split(r"\s", arg)[-1]
                if cmd.name in ("load", "save") and not last.startswith("--"):
                    yield from paths.get_completions(Document(last, len(last)), complete_event)
                    return
                if cmd.name in ("criterion", "help", "time"):
                    choices = {"criterion": CRITERIA, "help": list(COMMANDS), "time": ["on", "off"]}[cmd.name]
                    for ch in choices:
                        if ch.startswith(last):
                            yield Completion(ch, -len(last))
                    return
                flags = {"explain": EXPLAIN_FLAGS, "args": ARGS_FLAGS, "save": ("--force",)}.get(cmd.name, ())
                if last.startswith("-"):
                    for f in flags:
                        if f.startswith(last):
                            yield Completion(f, -len(last))
                    return
                if cmd.name == "retract":
                    typed = arg.lstrip()
                    if typed:
                        clauses = [r.text() + "." for r in session.program.rules]
                        clauses += [str(p) for p in session.program.priorities]
                        hits = [c for c in dict.fromkeys(clauses) if c.startswith(typed) and c != typed]
                        for c in hits:
                            yield Completion(c, -len(typed))
                        if hits:
                            return
                if cmd.name in ("quit", "reload", "ground"):
                    return
            yield from self.words(text, listing=cmd is not None and cmd.name == "listing")

        def words(self, text: str, listing: bool):
            m = re.search(r"[A-Za-z0-9_]*\Z", text)
            word = m.group(0) if m else ""
            if word[:1].isupper() or word[:1] == "_":
                return  # a variable
            preds, consts = self.vocab()
            if _paren_depth(text) > 0 and not listing:
                for c in consts:
                    if c.startswith(word) and (word or not c.startswith('"')):
                        yield Completion(c, -len(word), display_meta="constant")
                    elif not word and c.startswith('"'):
                        yield Completion(c, 0, display_meta="constant")
                return
            for name in sorted(preds):
                if name.startswith(word):
                    sig = ", ".join(f"{name}/{n}" for n in sorted(preds[name]))
                    yield Completion(name, -len(word), display=name, display_meta=sig)

    return DelpCompleter()


_LEX = re.compile(
    r"""
    (?P<comment>%[^\n]*|/\*.*?(?:\*/|\Z))
  | (?P<string>"(?:\\.|[^"\\\n])*"?)
  | (?P<arrow>-<|<-|:-|←|[-–—]≺|–<)
  | (?P<query>\?-)
  | (?P<neg>[~∼¬])
  | (?P<label>@[A-Za-z0-9_]+|\#include)
  | (?P<flag>(?<![\w-])--[A-Za-z][\w-]*)
  | (?P<var>[A-Z_][A-Za-z0-9_]*)
  | (?P<name>[a-z][A-Za-z0-9_]*)
  | (?P<number>-?[0-9]+)
  | (?P<op>!=|\\=|=<|>=|[<>=≠≤≥])
  | (?P<punct>[.,()])
  | (?P<other>\s+|.)
    """,
    re.S | re.X,
)


def highlight(text: str) -> list[tuple[str, str]]:
    """Style fragments for a whole input (used by the prompt_toolkit lexer; tested directly)."""
    out: list[tuple[str, str]] = []
    pos = 0
    m = _COMMAND.match(text)
    if m:
        out.append(("class:delp.command", text[: m.end()]))
        pos = m.end()
    depth = 0
    for t in _LEX.finditer(text, pos):
        kind, s = t.lastgroup, t.group(0)
        if kind == "name":
            if s == "true":
                kind = "keyword"
            elif depth == 0 or text[t.end():].lstrip().startswith("("):
                kind = "predicate"
            else:
                kind = "constant"
        elif kind == "punct":
            if s == "(":
                depth += 1
            elif s == ")":
                depth = max(depth - 1, 0)
            elif s == ".":
                depth = 0
        out.append(("" if kind == "other" else f"class:delp.{kind}", s))
    return out


STYLE = {
    "delp.comment": "italic ansibrightblack",
    "delp.string": "ansigreen",
    "delp.command": "bold ansicyan",
    "delp.arrow": "bold ansimagenta",
    "delp.query": "bold ansimagenta",
    "delp.neg": "bold ansired",
    "delp.label": "ansiyellow",
    "delp.flag": "ansiyellow",
    "delp.var": "ansiblue",
    "delp.predicate": "bold",
    "delp.constant": "",
    "delp.keyword": "italic ansimagenta",
    "delp.number": "ansicyan",
    "delp.op": "ansimagenta",
    "delp.punct": "",
}


def make_lexer():
    from prompt_toolkit.lexers import Lexer

    class DelpLexer(Lexer):
        def lex_document(self, document):
            lines: list[list[tuple[str, str]]] = [[]]
            for style, s in highlight(document.text):
                parts = s.split("\n")
                for i, p in enumerate(parts):
                    if i:
                        lines.append([])
                    if p:
                        lines[-1].append((style, p))

            def get_line(n: int):
                return lines[n] if n < len(lines) else []

            return get_line

    return DelpLexer()


def make_prompt_session(session: Session):
    from prompt_toolkit import PromptSession
    from prompt_toolkit.enums import DEFAULT_BUFFER
    from prompt_toolkit.filters import has_focus, is_searching
    from prompt_toolkit import search
    from prompt_toolkit.history import FileHistory, InMemoryHistory
    from prompt_toolkit.key_binding import KeyBindings
    from prompt_toolkit.styles import Style

    history: InMemoryHistory | FileHistory = InMemoryHistory()
    path = history_path()
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.touch(exist_ok=True)
            trim_history(path)
            history = FileHistory(str(path))
        except OSError as e:
            session.note(f"(history is not saved: cannot write {path}: {e.strerror or e})")

    kb = KeyBindings()

    # Enter, and Ctrl-J (what Enter sends when the terminal turns CR into LF); not while searching (Ctrl-R)
    @kb.add("enter", filter=has_focus(DEFAULT_BUFFER))
    @kb.add("c-j", filter=has_focus(DEFAULT_BUFFER))
    def _enter(event) -> None:
        """Run the input if it is complete (see `is_complete`); otherwise start a new line."""
        b = event.current_buffer
        cs = b.complete_state
        if cs is not None and cs.current_completion is not None:
            b.apply_completion(cs.current_completion)
            return
        if is_complete(b.text):
            b.validate_and_handle()
        else:
            b.insert_text("\n")

    @kb.add("enter", filter=is_searching)
    def _enter_search(event) -> None:
        """Enter in a history search (Ctrl-R) runs the line found, as in readline."""
        search.accept_search()
        b = event.app.current_buffer
        if is_complete(b.text):
            b.validate_and_handle()

    def continuation(width: int, line_number: int, is_soft_wrap: int) -> str:
        return "|" + " " * max(width - 1, 0)

    return PromptSession(
        PROMPT,
        multiline=True,
        prompt_continuation=continuation,
        history=history,
        enable_history_search=True,
        completer=make_completer(session),
        complete_while_typing=False,
        lexer=make_lexer(),
        style=Style.from_dict(STYLE),
        include_default_pygments_style=False,
        key_bindings=kb,
    )


# ====================================================================================================
# The two loops
# ====================================================================================================
def run_interactive(session: Session) -> int:
    prompt = make_prompt_session(session)
    while True:
        try:
            text = prompt.prompt()
        except KeyboardInterrupt:  # Ctrl-C at the prompt clears the input
            continue
        except EOFError:  # Ctrl-D on an empty line
            break
        previous = signal.signal(signal.SIGINT, _interrupting(session))
        try:
            session.execute(Input(text, "<input>", 1))
        except Quit:
            break
        except (KeyboardInterrupt, Interrupted):
            session.interrupted()
        finally:
            signal.signal(signal.SIGINT, previous)
    return 0


def _interrupting(session: Session):
    """The Ctrl-C handler while an input runs.  It raises `KeyboardInterrupt` at once, as Python's own
    handler does, and also asks the reasoner to stop (`Reasoner.interrupt`): a `KeyboardInterrupt` raised
    where the interpreter cannot pass it on (code run from inside the interpreter's own machinery swallows
    it) would otherwise be lost, and the query would run to its end; the reasoner raises `Interrupted` at
    its next budget check instead."""

    def handler(signum, frame) -> None:
        r = session._reasoner
        if r is not None:
            r.interrupt()
        raise KeyboardInterrupt

    return handler


def run_plain(session: Session, stream: TextIO) -> int:
    """Read ``stream`` line by line; run each input once it is complete; the rest at the end."""
    pending: list[str] = []
    first = 1
    n = 0
    try:
        for n, line in enumerate(iter(stream.readline, ""), 1):
            if not pending:
                first = n
            pending.append(line)
            text = "".join(pending)
            if is_complete(text):
                pending = []
                session.execute(Input(text, "<stdin>", first))
                _flush()
        if pending and not _is_blank("".join(pending)):
            session.execute(Input("".join(pending), "<stdin>", first))
    except Quit:
        pass
    _flush()
    return 1 if session.failures else 0


def _flush() -> None:
    for f in (sys.stdout, sys.stderr):
        try:
            f.flush()
        except (OSError, ValueError):  # pragma: no cover - closed pipe
            pass


def _banner(session: Session) -> None:
    where = f"{', '.join(session.files)}: {_program_size(session.program)}" if session.files else "no program loaded"
    session.say(f"delp {__version__} — Defeasible Logic Programming ({where}, criterion {session.criterion})")
    session.say("Queries end with '.'; :help lists the commands; Ctrl-D leaves.", style="dim")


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
    )
    if files:
        try:
            session.load(files)
        except DelpError as e:
            session.files = list(files)
            session.report(str(e))
            if not interactive:
                sys.exit(1)
            session.note("(starting with an empty program; fix the file and type :reload)")
    if interactive:
        _banner(session)
        sys.exit(run_interactive(session))
    sys.exit(run_plain(session, sys.stdin))
