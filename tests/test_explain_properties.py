"""Property tests on random small propositional programs: the explanation is faithful to the answer.

From the JSON alone (what a user gets with --format json): recomputing every mark by the marking law (a
node is U iff all its children are D; a leaf is U) gives the marks shown, and the roots' marks give the
engine's answer (YES iff some tree for the query has a U root; else NO iff some tree for the complement
has one; else UNDECIDED).  Full and pruned trees agree on their roots.  The text and DOT renderings of
the same answers never fail, fit the width, and are pure ASCII when asked.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import jsonschema
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from rich.console import Console

from delp import ContradictoryStrictPart, Program, Reasoner
from delp.cli import present

ROOT = Path(__file__).resolve().parent.parent
VALIDATOR = jsonschema.Draft202012Validator(json.loads((ROOT / "docs" / "json-schema.json").read_text(encoding="utf-8")))

ATOMS = "abcde"
literal = st.builds(lambda neg, a: ("~" if neg else "") + a, st.booleans(), st.sampled_from(ATOMS))


@st.composite
def programs(draw):
    """Facts, strict and defeasible rules over a..e; bodies lean on the facts so that arguments exist."""
    facts = draw(st.lists(literal, min_size=1, max_size=3, unique_by=lambda l: l.lstrip("~")))
    body = st.one_of(literal, st.sampled_from(facts))
    strict = draw(st.lists(st.tuples(literal, st.lists(body, min_size=1, max_size=2, unique=True)), max_size=2))
    defeasible = draw(st.lists(st.tuples(literal, st.lists(body, max_size=2, unique=True)), min_size=2, max_size=10))
    lines = [f"{f}." for f in facts]
    lines += [f"{h} <- {', '.join(b)}." for h, b in strict]
    lines += [f"{h} -< {', '.join(b) if b else 'true'}." for h, b in defeasible]
    return "\n".join(lines) + "\n"


# programs whose trees are deeper than random ones tend to be (blocking, reinstatement, rejections)
DEEP = [
    "q. r. s. m. t. u. w. y.\np -< q.\n~p -< r.\np -< s.\nk -< m.\n~k -< n.\nn -< t.\n~n -< t, u.\n"
    "x -< ~v, y.\n~v -< y.\nv -< ~x, w.\n~x -< w.\n",
    "a. b. c.\nd -< a.\n~d -< a, b.\nd -< a, b, c.\n~d -< c.\ne -< d.\n~e -< c, a.\n",
]


def reasoner(text: str) -> Reasoner:
    try:
        return Reasoner(Program.from_text(text))
    except ContradictoryStrictPart:
        assume(False)
        raise  # pragma: no cover


def recompute(node: dict) -> str:
    """The marking law, bottom-up without recursion; returns the root's mark and checks every node's."""
    order, stack = [], [node]
    while stack:
        n = stack.pop()
        order.append(n)
        stack.extend(n["children"])
    mark: dict[int, str] = {}
    for n in reversed(order):
        mark[id(n)] = "U" if all(mark[id(c)] == "D" for c in n["children"]) else "D"
        assert n["mark"] == mark[id(n)], n
        if n["pruned"]:  # pruning happens only after an undefeated defeater was found
            assert n["mark"] == "D" and n["children"][-1]["mark"] == "U"
    return mark[id(node)]


def expected_answer(j: dict) -> tuple[str, str | None]:
    pro, con = set(j["arguments"]), set(j["complement_arguments"])
    roots = [(t["argument"], recompute(t)) for t in j["trees"]]
    for side, answer in ((pro, "YES"), (con, "NO")):
        for name, mark in roots:
            if name in side and mark == "U":
                return answer, name
    return "UNDECIDED", None


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(programs(), literal, st.booleans())
@example(DEEP[0], "k", False)
@example(DEEP[0], "x", True)
@example(DEEP[1], "e", False)
@example(DEEP[1], "~d", True)
def test_json_marks_recompute_to_the_engines_answer(text, query, full):
    r = reasoner(text)
    ans = r.query(query, full=full, explain=True)
    nd = r.non_defeaters_in([ans])
    namer = present.Namer()
    namer.visit_answers([ans], rejected=True, not_defeaters=nd)
    j = present.answer_json(ans, namer, True, not_defeaters=nd)
    doc = json.loads(present.results_json([j], namer, True))
    errors = list(VALIDATOR.iter_errors(doc))
    assert not errors, errors[0].message
    if not j["in_language"]:
        assert j["answer"] == "UNKNOWN" and not j["trees"]
        return
    assert len(j["trees"]) == len(j["arguments"]) + len(j["complement_arguments"])
    assert [t["argument"] for t in j["trees"]] == j["arguments"] + j["complement_arguments"]
    answer, by = expected_answer(j)
    assert j["answer"] == answer, text
    assert j["warranted_by"] == by
    # every defeat points at the parent and at a sub-argument whose conclusion is the attacked literal
    table = {a["name"]: a for a in doc["arguments"]}
    for t in j["trees"]:
        stack = [(t, None)]
        while stack:
            n, parent = stack.pop()
            if parent is not None:
                assert n["defeat"]["of"] == parent["argument"]
                assert table[n["defeat"]["attacked"]]["conclusion"] == n["defeat"]["at"]
            stack.extend((c, n) for c in n["children"])


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(programs(), literal)
def test_full_and_pruned_trees_agree_on_their_roots(text, query):
    r = reasoner(text)
    pruned = r.query(query, explain=True)
    full = r.query(query, explain=True, full=True)
    assert [t.argument for t in pruned.trees] == [t.argument for t in full.trees]
    assert [t.mark for t in pruned.trees] == [t.mark for t in full.trees]
    assert all(t.size() <= f.size() for t, f in zip(pruned.trees, full.trees))
    assert not any(n.pruned for t in full.trees for n in _walk(t))


def _walk(t):
    stack = [t]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(n.children)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(programs(), literal, st.integers(min_value=24, max_value=140), st.booleans(), st.booleans())
def test_text_and_dot_render_any_answer(text, query, width, ascii_only, full):
    r = reasoner(text)
    ans = r.query(query, full=full, explain=True)
    nd = r.non_defeaters_in([ans])
    namer = present.Namer()
    buf = io.StringIO()
    console = Console(file=buf, width=width, color_system=None, highlight=False)
    parts = present.explain_renderables(
        ans, namer, ascii_only=ascii_only, derivation=True, lines=True, why_not=True, not_defeaters=nd, criterion="specificity"
    )
    console.print(present.group(parts))
    out = buf.getvalue()
    assert out.startswith(present.answer_line(ans))
    assert max(len(l) for l in out.splitlines()) <= width
    if ascii_only:
        assert out.isascii()
    marks = sum(1 for t in ans.trees for _ in _walk(t))
    dot = present.answers_dot([ans], namer, ascii_only=ascii_only)
    assert dot.count("mark=") == marks
    # one edge per defeat (the invisible edges only lay the trees out in rows)
    assert sum(1 for l in dot.splitlines() if " -> " in l and "style=invis" not in l) == marks - len(ans.trees)
