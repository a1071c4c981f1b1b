"""The JSON documents of `delp query --format json` and `delp args --format json` (docs/json-schema.json).

Each function builds plain data (dicts, lists, strings, numbers, booleans, None) from the engine's results,
with the names of a `Namer`; `results_json` and `arguments_document_json` serialise a whole document.
No rich and no click here: this module is meant to serve the same documents over HTTP as well.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping, Sequence

from delp import Answer, Argument, GroundRule, Literal, TreeNode

from .present_common import FactLabels, Namer, NotDefeaters, reason

JSON_SCHEMA_VERSION = 1


def rule_json(r: GroundRule) -> dict:
    d = r.display
    return {
        "label": r.label,
        "text": d.text(),
        "kind": r.kind.value,
        "head": str(d.head),
        "body": [str(b) for b in d.body],
    }


def argument_json(a: Argument, namer: Namer, *, derivation: bool = False, fact_labels: FactLabels | None = None) -> dict:
    out: dict = {
        "name": namer.name(a),
        "conclusion": str(a.conclusion),
        "strict": not a.rules,
        "rules": [rule_json(r) for r in a.rules],
    }
    assumed = a.assumptions
    if assumed:  # default negation (only then: documents of programs without `not` are unchanged)
        out["assumptions"] = [str(l) for l in assumed]
    if derivation:
        steps: list[dict] = []
        for st in a.derivation:
            if st.rule is None:
                lab = (fact_labels or {}).get(st.literal)
                steps.append({"literal": str(st.literal), "kind": "fact", "label": lab, "rule": None})
            else:
                steps.append({"literal": str(st.literal), "kind": st.rule.kind.value, "label": st.rule.label, "rule": rule_json(st.rule)})
        out["derivation"] = steps
    return out


def _point(j: dict, attacker: Argument, attacked: Argument, target: Argument) -> dict:
    """``j`` with where ``attacker`` attacks ``target``: ``at`` the attacked literal, or ``assumption`` L
    when it attacks the assumption not L of ``target`` (default negation; the engine reports such an
    attacker so: `Argument.attacks_assumption_of`)."""
    if target.assumptions and attacker.attacks_assumption_of(target):
        j["assumption"] = str(attacker.conclusion)
    else:
        j["at"] = str(attacked.conclusion)
    return j


_TICK_ITEMS = 1024  # tree nodes or arguments put in a document between two calls of its ``tick``


def tree_json(root: TreeNode, namer: Namer, *, not_defeaters: NotDefeaters | None = None,
              tick: Callable[[], None] | None = None) -> dict:
    """The tree as plain data.  ``tick()`` is called every `_TICK_ITEMS` nodes, so that a budget (the
    server's request budget: time, memory) bounds a large document while it is built."""
    def node(n: TreeNode, parent: TreeNode | None) -> dict:
        j: dict = {
            "argument": namer.name(n.argument),
            "conclusion": str(n.argument.conclusion),
            "mark": n.mark.value,
            "defeat": None,
            "pruned": n.pruned,
            "children": [],
            "rejected": [
                _point({
                    "argument": namer.name(a),
                    "conclusion": str(a.conclusion),
                    "kind": k.value,
                    "attacked": namer.name(s),
                }, a, s, n.argument) | {"condition": why.value}
                for a, k, s, why in n.rejected
            ],
        }
        if parent is not None and n.kind is not None and n.attacked is not None:
            j["defeat"] = {
                "kind": n.kind.value,
                "of": namer.name(parent.argument),
                "attacked": namer.name(n.attacked),
            }
            if n.assumption is not None:  # an attack on an assumption, not a counter-argument at a literal
                j["defeat"]["assumption"] = str(n.assumption)
            else:
                j["defeat"]["at"] = str(n.attacked.conclusion)
        if not_defeaters is not None:
            j["not_defeaters"] = [
                {
                    "argument": namer.name(nd.attacker),
                    "conclusion": str(nd.attacker.conclusion),
                    "attacked": namer.name(nd.attacked),
                    "at": str(nd.attacked.conclusion),
                }
                for nd in not_defeaters.get(n.argument, ())
            ]
        return j

    out = node(root, None)
    stack = [(root, out)]
    made = 0
    while stack:
        n, j = stack.pop()
        for c in n.children:
            cj = node(c, n)
            j["children"].append(cj)
            stack.append((c, cj))
            made += 1
            if tick is not None and not made % _TICK_ITEMS:
                tick()
    return out


def answer_json(
    ans: Answer,
    namer: Namer,
    explain: bool = False,
    *,
    not_defeaters: NotDefeaters | None = None,
    ascii_only: bool = False,
    tick: Callable[[], None] | None = None,
) -> dict:
    if explain:
        namer.visit_answer(ans, rejected=True, not_defeaters=not_defeaters)
    d: dict = {
        "query": str(ans.query),
        "answer": ans.status.value,
        "warranted_by": namer.name(ans.warranting) if ans.warranting is not None else None,
    }
    if explain:
        d["reason"] = reason(ans, namer, ascii_only=ascii_only)
        d["in_language"] = ans.in_language
        d["builtin"] = ans.builtin
        d["full"] = ans.full
        d["arguments"] = [namer.name(a) for a in ans.arguments]
        d["complement_arguments"] = [namer.name(a) for a in ans.complement_arguments]
        d["trees"] = [tree_json(t, namer, not_defeaters=not_defeaters, tick=tick) for t in ans.trees]
    return d


def arguments_table_json(namer: Namer, *, derivation: bool = False, fact_labels: FactLabels | None = None,
                         tick: Callable[[], None] | None = None) -> list[dict]:
    out = []
    for k, a in enumerate(list(namer.names)):
        if tick is not None and k and not k % _TICK_ITEMS:
            tick()
        out.append(argument_json(a, namer, derivation=derivation, fact_labels=fact_labels))
    return out


def dumps(doc: dict) -> str:
    """A document as `delp` prints it (indented, UTF-8 kept, one final newline): the text of
    ``json.dumps(doc, indent=2, ensure_ascii=False)``, written without recursion, so that a dialectical
    tree of any depth can be printed (the standard encoder stops at the interpreter's recursion limit)."""
    return encode(doc) + "\n"


_INDENT = "  "


def _scalar(v: object) -> str:
    if isinstance(v, str):
        return _encode_string(v)
    if v is None:
        return "null"
    if v is True:
        return "true"
    if v is False:
        return "false"
    if isinstance(v, int):
        return int.__repr__(v)
    if isinstance(v, float):
        if v != v:
            return "NaN"
        if v in (float("inf"), float("-inf")):
            return "Infinity" if v > 0 else "-Infinity"
        return float.__repr__(v)
    raise TypeError(f"Object of type {type(v).__name__} is not JSON serializable")


def _key(k: object) -> str:
    if isinstance(k, str):
        return _encode_string(k)
    if isinstance(k, (bool, int, float)) or k is None:
        return _encode_string(_scalar(k))
    raise TypeError(f"keys must be str, int, float, bool or None, not {type(k).__name__}")


_encode_string = json.encoder.encode_basestring  # type: ignore[attr-defined]


def encode(value: object) -> str:
    """``json.dumps(value, indent=2, ensure_ascii=False)``, iteratively (an explicit stack)."""
    out: list[str] = []
    # frames: (iterator over the container's items, depth, is a dict, items written so far)
    stack: list[list] = []

    def open_(v: object, depth: int) -> None:
        if isinstance(v, dict):
            if not v:
                out.append("{}")
                return
            out.append("{")
            stack.append([iter(v.items()), depth + 1, True, 0])
        elif isinstance(v, (list, tuple)):
            if not v:
                out.append("[]")
                return
            out.append("[")
            stack.append([iter(v), depth + 1, False, 0])
        else:
            out.append(_scalar(v))

    open_(value, 0)
    while stack:
        frame = stack[-1]
        it, depth, is_dict, n = frame
        item: Any = next(it, _END)
        if item is _END:
            stack.pop()
            out.append("\n" + _INDENT * (depth - 1) + ("}" if is_dict else "]"))
            continue
        out.append(("," if n else "") + "\n" + _INDENT * depth)
        frame[3] = n + 1
        if is_dict:
            k, v = item
            out.append(_key(k) + ": ")
            open_(v, depth)
        else:
            open_(item, depth)
    return "".join(out)


_END = object()


def results_document(
    results: Sequence[dict],
    namer: Namer,
    *,
    derivation: bool = False,
    fact_labels: FactLabels | None = None,
    context: dict | None = None,
    unlisted: Mapping | None = None,
    tick: Callable[[], None] | None = None,
) -> dict:
    """The `delp query --format json` document, as plain data: ``results`` (from `answer_json`, or a query's
    ``instances``), the ``context`` report when a context was given, and the table of every argument
    named so far (``tick``: as for `tree_json`)."""
    doc: dict = {"schema": JSON_SCHEMA_VERSION, "results": list(results)}
    if context is not None:
        doc["context"] = context
    doc["arguments"] = arguments_table_json(namer, derivation=derivation, fact_labels=fact_labels, tick=tick)
    return doc


def summary_json(answers: Sequence[Answer]) -> dict[str, int]:
    """How many instances of a query got each answer (the ``summary`` of an instances object)."""
    out: dict[str, int] = {"YES": 0, "NO": 0, "UNDECIDED": 0, "UNKNOWN": 0}
    for a in answers:
        out[a.status.value] += 1
    return out


QueryResults = Sequence[tuple[str, "Literal | None", Sequence[Answer]]]


def query_document(
    results: QueryResults,
    namer: Namer,
    explain: bool,
    *,
    not_defeaters: NotDefeaters | None = None,
    derivation: bool = False,
    fact_labels: FactLabels | None = None,
    context: dict | None = None,
    unlisted: Mapping | None = None,
    tick: Callable[[], None] | None = None,
) -> dict:
    """The whole `delp query --format json` document, as plain data, from the answers of each query:
    ``(text, None, [answer])`` for a ground query, ``(text, literal, answers)`` for a query with variables
    (its ground instances).  ``context`` (`delp.context.describe`) is added as a top-level ``context``
    object when given.  ``unlisted`` (query literal -> (count, status)): the instances a query with
    variables did not list, each with no argument on either side — an ``unlisted`` object of the query,
    and counted in its ``summary``.  `delp query --json` and `delp serve` both build their documents here.
    ``tick()`` is called as the document grows (`tree_json`): the server passes its request's budget check,
    so that a large explanation is bounded by the request's time and memory while it is built."""
    if explain:
        namer.visit_answers([a for _, _, ans in results for a in ans], rejected=True, not_defeaters=not_defeaters)
    out: list[dict] = []
    for _text, lit, answers in results:
        if lit is None:
            out.append(answer_json(answers[0], namer, explain, not_defeaters=not_defeaters, tick=tick))
        else:
            entry: dict = {
                "query": str(lit),
                "instances": [answer_json(a, namer, explain, not_defeaters=not_defeaters, tick=tick) for a in answers],
                "summary": summary_json(answers),
            }
            more = unlisted.get(lit) if unlisted else None
            if more:
                count, status = more
                entry["summary"][status.value] += count
                entry["unlisted"] = {"count": count, "answer": status.value}
            out.append(entry)
    return results_document(out, namer, derivation=derivation, fact_labels=fact_labels, context=context, tick=tick)


def results_json(
    results: Sequence[dict], namer: Namer, explain: bool, *, derivation: bool = False, fact_labels: FactLabels | None = None
) -> str:
    """`results_document`, serialised (``explain`` is accepted for the callers' sake; the results say it)."""
    return dumps(results_document(results, namer, derivation=derivation, fact_labels=fact_labels))


def arguments_document(
    found: Sequence[tuple[Literal, Sequence[Argument]]],
    namer: Namer,
    *,
    defeaters: Mapping[Argument, Sequence[tuple[Argument, str, Argument]]] | None = None,
    not_defeaters: NotDefeaters | None = None,
    derivation: bool = False,
    fact_labels: FactLabels | None = None,
) -> dict:
    """The `delp args --format json` document, as plain data."""
    lits = []
    for lit, args in found:
        for a in args:
            namer.name(a)
    for lit, args in found:
        entry: dict = {"literal": str(lit), "arguments": [namer.name(a) for a in args]}
        if defeaters is not None:
            entry["defeaters"] = {
                namer.name(a): [
                    _point({"argument": namer.name(b), "kind": k, "attacked": namer.name(s)}, b, s, a)
                    for b, k, s in defeaters.get(a, ())
                ]
                for a in args
            }
            entry["not_defeaters"] = {
                namer.name(a): [
                    {"argument": namer.name(nd.attacker), "attacked": namer.name(nd.attacked), "at": str(nd.attacked.conclusion)}
                    for nd in (not_defeaters or {}).get(a, ())
                ]
                for a in args
            }
        lits.append(entry)
    return {
        "schema": JSON_SCHEMA_VERSION,
        "literals": lits,
        "arguments": arguments_table_json(namer, derivation=derivation, fact_labels=fact_labels),
    }


def arguments_document_json(
    found: Sequence[tuple[Literal, Sequence[Argument]]],
    namer: Namer,
    *,
    defeaters: Mapping[Argument, Sequence[tuple[Argument, str, Argument]]] | None = None,
    not_defeaters: NotDefeaters | None = None,
    derivation: bool = False,
    fact_labels: FactLabels | None = None,
) -> str:
    """`delp args --format json`: `arguments_document`, serialised."""
    doc = arguments_document(
        found, namer, defeaters=defeaters, not_defeaters=not_defeaters, derivation=derivation, fact_labels=fact_labels
    )
    return dumps(doc)

