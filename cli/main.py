"""The `delp` command line (click).  A thin layer: load, ask the engine, hand the results to `present`.

Exit codes: 0 the queries were answered (whatever the answers); 1 a bad program, query or file;
2 bad usage; 3 a budget was exceeded (no answer is given rather than a partial one); 70 an internal
error (a bug: please report it); 130 interrupted (Ctrl-C); 141 the output pipe was closed.
"""

from __future__ import annotations

import functools
import gc
import importlib
import os
import sys
import time
from typing import TYPE_CHECKING, Any, Sequence

import click

from delp import DelpError, Program, Reasoner, Status, no_cyclic_gc

from .answering import Unlisted, answer_queries, context_lines, context_summary, contextual, unlisted_line
from .options import Limits, limit_options
from .present_common import SYMBOLS, Namer, ground_program_text, status_line

if TYPE_CHECKING:
    from rich.console import Console

# rich (for --explain and `delp args`) and the formats' modules (`present`: rich, JSON, DOT) are imported
# when a command needs them, not at start-up: a plain `delp query` prints without them (`_print_lines`).

CRITERIA = ["specificity", "priorities"]
EXIT_INTERNAL = 70  # EX_SOFTWARE (sysexits.h)
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a process ended by Ctrl-C
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE


class _PipeClosed(Exception):
    """The reader of standard output went away (``delp query ... | head``)."""


class _CtrlC(Exception):
    """Ctrl-C while a command ran."""


class LazyGroup(click.Group):
    """Sub-commands whose modules are imported only when used (the REPL, the arena)."""

    lazy = {
        "repl": ("delp.cli.repl", "repl_command"),
        "arena": ("delp.arena.cli", "arena"),
        "simulate": ("delp.arena.cli", "simulate"),
        "serve": ("delp.cli.serve", "serve"),
    }

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except BrokenPipeError:  # not click's own handling (exit 1, the code of a bad program): `main`'s
            raise _PipeClosed() from None
        except KeyboardInterrupt:  # not click's (a blank line, then "Aborted!" and exit 1): `main`'s
            raise _CtrlC() from None

    def list_commands(self, ctx):
        return sorted(set(super().list_commands(ctx)) | set(self.lazy))

    def get_command(self, ctx, name):
        if name in self.lazy:
            mod, attr = self.lazy[name]
            try:
                return getattr(importlib.import_module(mod), attr)
            except (ImportError, AttributeError) as e:  # pragma: no cover - packaging error
                raise click.ClickException(f"the '{name}' command is not available: {e}")
        return super().get_command(ctx, name)


def program_options(f):
    f = click.option(
        "-i",
        "--include",
        "includes",
        multiple=True,
        metavar="FILE",
        help="Another program file to combine with FILE (repeatable; '-' reads standard input).",
    )(f)
    f = click.option(
        "--criterion",
        type=click.Choice(CRITERIA),
        default="specificity",
        show_default=True,
        help="Argument comparison criterion.",
    )(f)
    return f


def load_program(file: str, includes: Sequence[str], limits: Limits | None = None) -> Program:
    """Read and parse the program, under the input cap and the time and memory budgets."""
    limits = limits or Limits()
    return Program.from_files([file, *includes], limits.max_input_bytes, limits.budget)


def load_reasoner(
    file: str, includes: Sequence[str], criterion: str, limits: Limits, grounding: str = "demand"
) -> tuple[Program, Reasoner]:
    """Load, ground and check, or report the error and exit."""
    try:
        prog = load_program(file, includes, limits)
        return prog, Reasoner(prog, criterion, limits.budget, grounding=grounding)
    except DelpError as e:
        fail(e)
        raise  # unreachable: fail() exits


def make_console(ascii_only: bool, width: int | None) -> "tuple[Console, bool]":
    enc = (getattr(sys.stdout, "encoding", None) or "ascii").lower()
    if not ascii_only:
        try:
            SYMBOLS.encode(enc)
        except (UnicodeEncodeError, LookupError):
            ascii_only = True
    console = _console_class()(width=width, highlight=False, soft_wrap=False, emoji=False)
    return console, ascii_only


@functools.cache
def _console_class() -> "type[Console]":
    from rich.console import Console

    class _Console(Console):
        """rich's console, with a closed output pipe reported to `main` (rich itself exits with 1, the code
        of a bad program)."""

        def on_broken_pipe(self) -> None:
            self.quiet = True
            raise _PipeClosed()

    return _Console


def _print_lines(lines: Sequence[str], ascii_only: bool, width: int | None) -> None:
    """Print lines of plain text as ``console.print(line, markup=False, soft_wrap=True)`` does, each followed
    by a newline.  Printable ASCII goes through rich unchanged (no markup, no wrapping, no control codes to
    strip, no tabs to expand), so such lines are written directly, without importing rich; any other line
    (a quoted string with a tab, a non-ASCII letter, ...) is printed by rich itself."""
    out = sys.stdout
    if out is not None and sys.platform != "win32" and all(l.isascii() and l.isprintable() for l in lines):
        for line in lines:  # one write and a flush per line, as rich does (a closed pipe is seen as soon)
            out.write(line + "\n")
            out.flush()
        return
    console, _ascii = make_console(ascii_only, width)
    for line in lines:
        console.print(line, markup=False, soft_wrap=True)


def fail(e: DelpError) -> None:
    click.echo(str(e), err=True)
    sys.exit(getattr(e, "exit_code", 1))


def _print_version(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    if not value or ctx.resilient_parsing:
        return
    # delp.__version__ is the package's version (pyproject.toml reads it from there): importlib.metadata
    # would cost about 40 ms here (it imports the email package)
    from delp import __version__
    from delp.build import describe_build

    click.echo(f"delp, version {__version__} ({describe_build()})")
    ctx.exit()


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--version", is_flag=True, expose_value=False, is_eager=True, callback=_print_version,
              help="Show the version and which build of the engine runs (compiled or pure Python), and exit.")
def cli() -> None:
    """delp: a Defeasible Logic Programming interpreter (García & Simari 2004).

    \b
    Examples:
      delp query programs/paper/example1.delp "choose(box1)"
      delp query programs/paper/example2.delp "choose(X)" --explain
      delp check programs/paper/example2.delp
    """


@cli.command()
@click.argument("file", type=str)
@click.argument("queries", nargs=-1, required=True)
@program_options
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output (same as --format json).")
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["text", "json", "dot"]),
    default=None,
    help="Output format: text (default), json (docs/json-schema.json), dot (Graphviz: one cluster per tree).",
)
@click.option("--explain", is_flag=True, help="Show the arguments, their defeaters and the dialectical trees.")
@click.option("--full", is_flag=True, help="Build full dialectical trees instead of the pruned ones the answer needs.")
@click.option("--lines", is_flag=True, help="List each tree's argumentation lines, one per row (implies --explain).")
@click.option("--derivation", is_flag=True, help="Show the strict rules and facts each argument uses (implies --explain).")
@click.option(
    "--why-not",
    is_flag=True,
    help="Show the candidates not admitted to a line and why: not a defeater, or the acceptability condition broken (implies --explain).",
)
@click.option("--ascii", "ascii_only", is_flag=True, help="Draw with ASCII only (automatic when the terminal cannot show the symbols).")
@click.option("--width", type=click.IntRange(min=20), default=None, help="Output width (default: the terminal's).")
@click.option(
    "--grounding",
    type=click.Choice(["auto", "demand", "full"]),
    default="auto",
    show_default=True,
    help="Ground the whole program when loading (full), only what each query reaches (demand), or full for "
    "small programs and demand otherwise (auto).  Answers and explanations are the same.",
)
@click.option(
    "--stats",
    is_flag=True,
    help="After the answers, print to standard error where the time went and what the engine built "
    "(ground rules, arguments, comparisons, tree nodes).",
)
@click.option(
    "--all",
    "all_instances",
    is_flag=True,
    help="For a query with variables, list every ground instance (by default those with no argument on "
    "either side are summed up in one line).",
)
@click.option(
    "--only",
    "only",
    multiple=True,
    type=click.Choice(["YES", "NO", "UNDECIDED", "UNKNOWN"], case_sensitive=False),
    help="Print only the answers with this status (repeatable).",
)
@click.option(
    "--context",
    "contexts",
    multiple=True,
    metavar="'OP CLAUSES'",
    help="Answer under a context (repeatable, applied in order): '+ f. g.' adds facts, the context "
    "prevailing; '* f.' adds those the program does not contradict; '- f.' leaves program facts out.  "
    "See docs/cli.md.",
)
@limit_options
def query(**kwargs: Any) -> None:
    """Answer each QUERY about the program in FILE: YES, NO, UNDECIDED or UNKNOWN.

    A query with variables (choose(X)) is answered for each ground instance over the program's constants.
    FILE may be '-' for standard input.

    \b
    Explaining an answer (see docs/explain.md):
      delp query programs/paper/example1.delp "choose(box1)" --explain
      delp query programs/paper/example2.delp "choose(box1)" --explain --full --lines
      delp query programs/paper/example1.delp "choose(box1)" --explain --format json > tree.json
      delp query programs/paper/example1.delp "choose(box1)" --format dot | dot -Tsvg > tree.svg

    \b
    Contextual queries (the program itself never changes):
      delp query programs/paper/example3_khep1.delp "choose(box1)" --context '- self(khep1).' --context '+ self(khep2).'
    """
    o = QueryOptions.from_click(kwargs)
    clock = [time.perf_counter()]
    try:
        prog = load_program(o.file, o.includes, o.limits)
        clock.append(time.perf_counter())
        base = Reasoner(prog, o.criterion, o.limits.budget, grounding=o.grounding)
        r, report = contextual(base, o.contexts, o.limits.max_input_bytes)
        clock.append(time.perf_counter())
        if o.fmt == "text" and not o.explain:
            parsed = [(q, r.parse(q)) for q in o.queries]
            # statuses alone: `Reasoner.status` may read them off symmetric queries (docs/api.md)
            lines_out: list[str] = []
            with no_cyclic_gc():
                for _, lit in parsed:
                    if lit.is_ground or o.all_instances:
                        for l in [lit] if lit.is_ground else r.instances(lit):
                            status = r.status(l)
                            if o.shows(status):
                                lines_out.append(status_line(l, status))
                        continue
                    listed, others, others_status = r.instances_with_arguments(lit)
                    for l in listed:
                        status = r.status(l)
                        if o.shows(status):
                            lines_out.append(status_line(l, status))
                    if others and o.shows(others_status):
                        lines_out.append(unlisted_line(lit, others, others_status))
            clock.append(time.perf_counter())
            _print_lines(lines_out, o.ascii_only, o.width)
            if o.stats:
                _stats(r, clock, report)
            return
        want_trees = o.explain or o.fmt == "dot"
        unlisted: Unlisted = {}
        results = answer_queries(r, o.queries, full=o.full, trees=want_trees, all_instances=o.all_instances,
                                 unlisted=unlisted)
        if o.only:
            results = [(t, l, kept) for t, l, ans in results
                       if (kept := [a for a in ans if o.shows(a.status)]) or l is not None]
            unlisted = {k: v for k, v in unlisted.items() if o.shows(v[1])}
        every = [a for _, _, ans in results for a in ans]
        nd = r.non_defeaters_in(every) if o.explain and (o.fmt == "json" or o.why_not) else None
        clock.append(time.perf_counter())
    except DelpError as e:
        fail(e)
        return
    _show(results, every, nd, r.program, o, r.criterion_name, report, unlisted)
    if o.stats:
        _stats(r, clock, report)


class QueryOptions:
    """What `delp query` was asked: one object instead of a long parameter list.  A plain class (a
    dataclass of 19 fields costs about 1.5 ms to create, at every start)."""

    __slots__ = (
        "file", "queries", "includes", "criterion", "fmt", "explain", "full", "lines", "derivation", "why_not",
        "ascii_only", "width", "grounding", "stats", "limits", "contexts", "all_instances", "only",
    )

    def __init__(
        self, *, file: str, queries: tuple[str, ...], includes: tuple[str, ...], criterion: str, fmt: str,
        explain: bool, full: bool, lines: bool, derivation: bool, why_not: bool, ascii_only: bool,
        width: int | None, grounding: str, stats: bool, limits: Limits, contexts: tuple[str, ...] = (),
        all_instances: bool = False, only: tuple[str, ...] = (),
    ) -> None:
        self.file = file
        self.queries = queries
        self.includes = includes
        self.criterion = criterion
        self.fmt = fmt  # text, json, dot
        self.explain = explain  # --explain, or an option that implies it
        self.full = full
        self.lines = lines
        self.derivation = derivation
        self.why_not = why_not
        self.ascii_only = ascii_only
        self.width = width
        self.grounding = grounding
        self.stats = stats
        self.limits = limits
        self.contexts = contexts
        self.all_instances = all_instances
        self.only = only  # statuses to print (all when empty)

    def shows(self, status: Status) -> bool:
        return not self.only or status.value in self.only

    @classmethod
    def from_click(cls, kw: dict[str, Any]) -> "QueryOptions":
        fmt = kw.pop("fmt") or ("json" if kw.pop("as_json") else "text")
        kw.pop("as_json", None)
        explain = kw.pop("explain") or kw["lines"] or kw["derivation"] or kw["why_not"]
        return cls(fmt=fmt, explain=explain, queries=tuple(kw.pop("queries")), includes=tuple(kw.pop("includes")),
                   contexts=tuple(kw.pop("contexts")), only=tuple(x.upper() for x in kw.pop("only")), **kw)


def _stats(r: Reasoner, clock: list[float], report: dict | None = None) -> None:
    """`--stats` (to standard error, so that the answers on standard output stay byte for byte the same);
    with --context, first the line of what the context did (`context_summary`).  The statistics are the
    contextual reasoner's (its "load" includes applying the context)."""
    if report is not None:
        click.echo(context_summary(report), err=True)
    seconds = {"parse": clock[1] - clock[0], "load": clock[2] - clock[1], "queries": clock[3] - clock[2],
               "grounding": r.ground_seconds}
    from .present_common import stats_text

    click.echo(stats_text(seconds, r.stats(), r.grounding), err=True)


def _show(results, every, nd, prog: Program, o: QueryOptions, criterion: str, report: dict | None = None,
          unlisted: "Unlisted | None" = None) -> None:
    """Print the answers of `query` (with their explanations) in the chosen format."""
    fmt, explain, derivation, lines, why_not = o.fmt, o.explain, o.derivation, o.lines, o.why_not
    labels = prog.fact_labels() if derivation else None
    namer = Namer()
    if fmt == "json":
        from .jsondoc import dumps, query_document

        doc = query_document(results, namer, explain, not_defeaters=nd, derivation=derivation,
                                     fact_labels=labels, context=report, unlisted=unlisted)
        click.echo(dumps(doc), nl=False)
        return
    if fmt == "dot":
        from .dot import answers_dot

        click.echo(answers_dot(every, namer, ascii_only=o.ascii_only), nl=False)
        return
    from . import present

    console, ascii_only = make_console(o.ascii_only, o.width)
    if explain:
        namer.visit_answers(every, rejected=why_not, not_defeaters=nd if why_not else None)
    first = True
    if explain and report is not None:
        for line in context_lines(report):
            console.print(line, markup=False, soft_wrap=True)
        first = False
    for text, lit, answers in results:
        for a in answers:
            if explain:
                if not first:
                    console.print()
                console.print(
                    present.group(
                        present.explain_renderables(
                            a,
                            namer,
                            ascii_only=ascii_only,
                            derivation=derivation,
                            lines=lines,
                            why_not=why_not,
                            not_defeaters=nd,
                            fact_labels=labels,
                            criterion=criterion,
                        )
                    )
                )
            else:
                console.print(present.answer_line(a), markup=False, soft_wrap=True)
            first = False
        more = unlisted.get(lit) if unlisted and lit is not None else None
        if more:
            if explain and not first:
                console.print()
            console.print(unlisted_line(lit, *more), markup=False, soft_wrap=True)
            first = False


@cli.command()
@click.argument("file", type=str)
@program_options
@limit_options
def check(file, includes, criterion, limits: Limits):
    """Parse, ground and check the program in FILE; print its counts."""
    prog, r = load_reasoner(file, includes, criterion, limits, grounding="full")
    gp = r.gp
    s = r.stats()
    rows = [
        ("facts", len(prog.facts)),
        ("strict rules", len(prog.strict_rules)),
        ("defeasible rules", len(prog.defeasible_rules)),
        ("priorities", len(prog.priorities)),
        ("predicates", len(gp.signatures)),
        ("constants", len(gp.universe)),
        ("ground facts", s["facts"]),
        ("ground strict rules", s["ground_strict_rules"]),
        ("ground defeasible rules", s["ground_defeasible_rules"]),
        ("derivable literals (F)", s["literals_derivable"]),
        ("strict closure of Π", s["strict_closure"]),
    ]
    click.echo(f"{file}: ok — Π is non-contradictory")
    for name, n in rows:
        click.echo(f"  {name:<26} {n}")
    for rule in prog.rules:  # as SWI-Prolog: a named variable used once is usually a typo
        single = rule.singletons()
        if single:
            where = f"{rule.position}: " if rule.position else ""
            names = ", ".join(v.name for v in single)
            click.echo(
                f"{where}warning: singleton variable{'s' if len(single) > 1 else ''} {names} in {rule}\n"
                f"hint: write _ (or a name starting with _, such as _{single[0].name}) for a variable meant to be used once",
                err=True,
            )


@cli.command("ground")
@click.argument("file", type=str)
@program_options
@limit_options
def ground_cmd(file, includes, criterion, limits: Limits):
    """Print the relevant ground program of FILE (facts, strict rules, defeasible rules)."""
    _, r = load_reasoner(file, includes, criterion, limits, grounding="full")
    click.echo(ground_program_text(r.gp), nl=False)



@cli.command()
@click.argument("file", type=str)
@click.argument("literal")
@program_options
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output (same as --format json).")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default=None, help="Output format.")
@click.option("--derivation", is_flag=True, help="Show the strict rules and facts each argument uses.")
@click.option("--defeaters", is_flag=True, help="Also list each argument's defeaters, and its counter-arguments that are not defeaters.")
@click.option("--ascii", "ascii_only", is_flag=True, help="Draw with ASCII only.")
@click.option("--width", type=click.IntRange(min=20), default=None, help="Output width (default: the terminal's).")
@limit_options
def args(file, literal, includes, criterion, as_json, fmt, derivation, defeaters, ascii_only, width, limits: Limits):
    """List the arguments for LITERAL in the program FILE, as in the paper: rules, labels, conclusion.

    A literal with variables lists the arguments of each ground instance that has some.
    """
    fmt = fmt or ("json" if as_json else "text")
    try:
        prog = load_program(file, includes, limits)
        r = Reasoner(prog, criterion, limits.budget)
        lits = [r.parse(literal)]
        variables = not lits[0].is_ground
        if variables:
            lits = r.instances(lits[0])
        found = [(l, r.arguments(l)) for l in lits]
        if variables:
            found = [(l, xs) for l, xs in found if xs]
        defs = {a: r.defeaters(a) for _, xs in found for a in xs} if defeaters else None
        nds = {a: r.non_defeaters(a) for _, xs in found for a in xs} if defeaters else None
    except DelpError as e:
        fail(e)
        return
    labels = prog.fact_labels() if derivation else None
    namer = Namer()
    if fmt == "json":
        from .jsondoc import arguments_document_json

        click.echo(
            arguments_document_json(found, namer, defeaters=defs, not_defeaters=nds, derivation=derivation, fact_labels=labels),
            nl=False,
        )
        return
    from . import present

    console, ascii_only = make_console(ascii_only, width)
    if not any(xs for _, xs in found):
        console.print(f"no argument for {literal}", markup=False)
        return
    console.print(
        present.group(
            present.arguments_renderables(
                found,
                namer,
                derivation=derivation,
                defeaters=defs,
                not_defeaters=nds,
                fact_labels=labels,
                ascii_only=ascii_only,
                criterion=r.criterion_name,
            )
        )
    )


def main(argv: Sequence[str] | None = None) -> None:
    """The `delp` entry point: every way a command can end becomes one exit code and, on failure, one
    message on standard error, never a traceback (``DELP_DEBUG=1`` shows it for internal errors).

    Run as the process itself (no ``argv``: the `delp` script, ``python -m delp``), the objects made by
    the imports are moved out of the cyclic garbage collector's sight (`gc.freeze`: they live as long as
    the process), once the modules are loaded and again as the process ends, so that neither the
    collections of the run nor the interpreter's final one walk them all again.  The process's standard
    streams then write what their encoding cannot hold as Python escapes instead of failing."""
    if argv is None:
        _escape_unencodable()
        gc.freeze()
    try:
        _main(argv)
    finally:
        if argv is None:
            gc.freeze()


def _escape_unencodable() -> None:
    """A quoted constant may hold any character; an output encoding that cannot show it (``LC_ALL=C``,
    ``PYTHONIOENCODING=ascii``) gets backslash escapes (``"caf\\xe9"``), as Python's standard error does."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None and getattr(stream, "errors", None) == "strict":
            reconfigure(errors="backslashreplace")


def _main(argv: Sequence[str] | None) -> None:
    try:
        code = cli.main(args=list(argv) if argv is not None else None, prog_name="delp", standalone_mode=False)
    except (KeyboardInterrupt, click.exceptions.Abort, _CtrlC):
        _quietly(lambda: click.echo("interrupted", err=True))
        sys.exit(EXIT_INTERRUPTED)
    except click.ClickException as e:  # bad usage: click's message, exit 2
        e.show()
        sys.exit(e.exit_code)
    except DelpError as e:  # commands catch their own; Interrupted (130) may come from anywhere
        fail(e)
    except (BrokenPipeError, _PipeClosed):  # `delp query ... | head`: the reader left; say nothing more
        _stdout_to_devnull()
        sys.exit(EXIT_BROKEN_PIPE)
    except RecursionError:  # pragma: no cover - no recursion depends on the input (docs/cli.md)
        if os.environ.get("DELP_DEBUG"):
            raise
        click.echo("internal error: recursion limit reached (please report this program)", err=True)
        sys.exit(EXIT_INTERNAL)
    except Exception as e:  # pragma: no cover - a bug: never show a traceback unless asked
        if os.environ.get("DELP_DEBUG"):
            raise
        click.echo(f"internal error: {type(e).__name__}: {e}\n(set DELP_DEBUG=1 for a traceback; please report it)", err=True)
        sys.exit(EXIT_INTERNAL)
    sys.exit(code if isinstance(code, int) else 0)


def _quietly(f) -> None:
    try:
        f()
    except OSError:  # pragma: no cover - standard error closed
        pass


def _stdout_to_devnull() -> None:
    """After a broken pipe, point standard output at /dev/null so that the interpreter's final flush
    does not fail again (the Python documentation's recipe, `signal` module)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # pragma: no cover
        pass


if __name__ == "__main__":  # pragma: no cover
    main()
