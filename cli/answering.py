"""Answering a list of queries the way `delp query` does, for the command line and the server alike (no
rich, no click): each query parsed by the reasoner, a ground one answered once, one with variables for
each of its ground instances."""

from __future__ import annotations

from typing import Sequence

from delp import Answer, Context, Literal, Reasoner
from delp.context import describe
from delp.source import DEFAULT_MAX_INPUT_BYTES

Results = list[tuple[str, Literal | None, list[Answer]]]


def answer_queries(r: Reasoner, queries: Sequence[str], *, full: bool = False, trees: bool = False) -> Results:
    """``(text, None, [answer])`` for a ground query, ``(text, literal, answers)`` for one with variables
    (the shape `cli.jsondoc.query_document` takes).  Every query is parsed before any is answered, so a
    syntax error in the last one is reported before any work is done."""
    parsed = [(q, r.parse(q)) for q in queries]
    results: Results = []
    for text, lit in parsed:
        if lit.is_ground:
            results.append((text, None, [r.query(lit, full=full, explain=trees)]))
        else:
            results.append((text, lit, r.query_instances(lit, full=full, explain=trees)))
    return results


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
