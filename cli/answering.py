"""Answering a list of queries the way `delp query` does, for the command line and the server alike (no
rich, no click): each query parsed by the reasoner, a ground one answered once, one with variables for
each of its ground instances."""

from __future__ import annotations

from typing import Sequence

from delp import Answer, Context, Literal, Reasoner, Status, no_cyclic_gc
from delp.context import describe
from delp.source import DEFAULT_MAX_INPUT_BYTES

Results = list[tuple[str, Literal | None, list[Answer]]]


Unlisted = dict[Literal, tuple[int, Status]]  # a query with variables -> (instances not listed, their status)


def answer_queries(r: Reasoner, queries: Sequence[str], *, full: bool = False, trees: bool = False,
                   all_instances: bool = False, unlisted: Unlisted | None = None) -> Results:
    """``(text, None, [answer])`` for a ground query, ``(text, literal, answers)`` for one with variables
    (the shape `cli.jsondoc.query_document` takes).  Every query is parsed before any is answered, so a
    syntax error in the last one is reported before any work is done.

    A query with variables is answered for the instances that have an argument on either side
    (`Reasoner.instances_with_arguments`); how many others there are, and their status, goes into
    ``unlisted``.  With ``all_instances``, every instance is answered (`Reasoner.query_instances`)."""
    parsed = [(q, r.parse(q)) for q in queries]
    results: Results = []
    for text, lit in parsed:
        if lit.is_ground:
            results.append((text, None, [r.query(lit, full=full, explain=trees)]))
        elif all_instances:
            results.append((text, lit, r.query_instances(lit, full=full, explain=trees)))
        else:
            listed, others, status = r.instances_with_arguments(lit)
            with no_cyclic_gc():
                results.append((text, lit, [r.query(l, full=full, explain=trees) for l in listed]))
            if others and unlisted is not None:
                unlisted[lit] = (others, status)
    return results


def unlisted_line(lit: Literal, others: int, status: Status) -> str:
    """The line that stands for the instances of a query with variables that are not listed."""
    why = "not in the program's language" if status is Status.UNKNOWN else "no argument on either side"
    s = "" if others == 1 else "s"
    return f"and {others:,} other instance{s} of {lit}: {status.value}, {why} (--all lists them)"


def contextual(r: Reasoner, specs: Sequence[str | tuple[str, str]],
               max_input_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> tuple[Reasoner, dict | None]:
    """The reasoner of ``r``'s program under the context ``specs`` (`Reasoner.under`), and the context
    report as plain data (`delp.context.describe`); ``(r, None)`` when no context set is given."""
    if not specs:
        return r, None
    view = r.under(Context.parse([_split(s) for s in specs], max_input_bytes))
    return view, report_of(view)


def report_of(view: Reasoner) -> dict:
    """What the context of ``view`` (a reasoner made by `Reasoner.under`) did, as plain data."""
    report = view.context_report
    return describe(report) if report is not None else describe_empty()


def _split(spec: str | tuple[str, str]) -> str | tuple[str, str]:
    """``"+ f."`` as ``("+", "  f.")``: the operator, and the clauses with what came before them blanked
    out, so that an error's column counts from the start of the whole set as written."""
    if isinstance(spec, tuple):
        return spec
    body = spec.lstrip()
    if not body:
        return spec
    at = len(spec) - len(body)
    blank = "".join(c if c == "\n" else " " for c in spec[: at + 1])
    return body[0], blank + body[1:]


def describe_empty() -> dict:
    """The report of a context that changed nothing (`Reasoner.under` of an empty context)."""
    return {"added": [], "left_out": [], "ignored": []}


def context_summary(report: dict) -> str:
    """One line: ``context: added 2, left out 1, ignored 0``."""
    return f"context: added {len(report['added'])}, left out {len(report['left_out'])}, ignored {len(report['ignored'])}"


def context_lines(report: dict) -> list[str]:
    """What `delp query --explain` (and the REPL's ``:context``) shows of a context: the summary line, then
    each clause added, each program fact left out, and each clause ignored with the reason."""
    lines = [context_summary(report)]
    lines += [f"  added: {c}" for c in report["added"]]
    lines += [f"  left out: {c}" for c in report["left_out"]]
    lines += [f"  ignored: {i['clause']} ({i['reason']})" for i in report["ignored"]]
    return lines
