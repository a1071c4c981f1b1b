"""delp/facts.py: the fast reader of plain facts gives the parser's statements, or leaves the text to it.

The law: for every text, parsing with the fast reader (`parse_statements`) and with the parser alone
(`_run(..., fast_facts=False)`) gives the same statements — same classes, same values, same positions, in
the same order — or the same error (class and message, position included).  Hypothesis draws texts from
facts the reader takes, facts it must leave to the parser (keywords, built-ins, variables, labels, odd
blanks), rules, priorities, comments anywhere, and broken pieces (no dot, an unterminated string or
comment, stray characters).
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delp import DelpError, syntax
from delp.facts import split

_names = st.sampled_from(["p", "q", "worksFor", "a_1", "true", "trueish", "is", "isa", "not", "mod", "diff", "x9"])
_args = st.one_of(
    st.sampled_from(["a", "b", "dept0", "true", "is", "not", "mod", "-3", "007", "0", "X", "_", "Ab"]),
    st.sampled_from(['"New York"', '"a\\"b"', '"x.y, (z) % no comment"', '"tab\\t"', '""', '"unterminated']),
)
_blank = st.sampled_from(["", " ", "  ", "\t"])
_neg = st.sampled_from(["", "~", "~ ", "∼", "¬"])


@st.composite
def _fact(draw) -> str:
    name = draw(_names)
    args = draw(st.lists(_args, max_size=4))
    b = draw(_blank)
    text = f"{draw(_neg)}{name}{b}"
    if args:
        text += "(" + ",".join(f"{draw(_blank)}{a}{draw(_blank)}" for a in args) + ")"
    return text + draw(_blank) + "."


_others = st.sampled_from([
    "p(X) <- q(X).",
    "r(X) -< s(X), not t(X).",
    "@r1 p(a).",
    "(1) q(b).",
    "@r1 > @r2.",
    "p(a) <- true.",
    "n -< true.",
    "big(X) -< box(X), X != a.",
    "p(a) % a comment with a dot.\n.",
    "p(a) /* inside. */ .",
    "p(a)\n.",
    "p(a\n).",
    "p(X)",  # no dot
    "p(a) q(b).",
    "p(a)..",
    "/* unterminated",
    '"stray.',
    "ñ(a).",
    "p(a).5",
    "diff(a, b).",
    "p(\u00a0a).",
])
_separators = st.sampled_from(["\n", " ", "", "\n\n", "\r\n", "\t", " % c.\n", "\n/* c. */\n", "\u00a0", "\ufeff"])


@st.composite
def _program(draw) -> str:
    parts = draw(st.lists(st.one_of(_fact(), _fact(), _others), max_size=8))
    return "".join(draw(_separators) + p for p in parts) + draw(_separators)


def _outcome(text: str, fast: bool):
    try:
        got = syntax._run(text, "t.delp", "start", None, fast_facts=fast)
    except DelpError as e:
        return ("error", type(e).__name__, str(e))
    return ("ok", [(type(s).__name__, repr(s)) for s in got])


@settings(max_examples=400, deadline=None)
@given(_program())
def test_the_fast_reader_gives_the_parsers_statements_or_its_error(text):
    assert _outcome(text, True) == _outcome(text, False)


def test_the_paper_programs_read_alike():
    from pathlib import Path

    for path in sorted((Path(__file__).parent.parent / "programs").rglob("*.delp")):
        text = path.read_text(encoding="utf-8")
        assert _outcome(text, True) == _outcome(text, False), path


@pytest.mark.parametrize(
    "text, read",
    [
        # read here: plain ground facts, negated or not, with blanks between tokens
        ("p(a).", 1), ("~ p(a, -3, \"s\").", 1), ("p .", 1), ("q(b) . r(c).", 2), ("p(true, is, not).", 1),
        # left to the parser: a keyword where an atom starts, a built-in, variables, labels, comments inside
        ("true(a).", 0), ("true.", 0), ("trueish(a).", 1), ("diff(a, b).", 0), ("p(X).", 0), ("@l p(a).", 0),
        ("p(a) % c\n.", 0), ("p(\na).", 0),
    ],
)
def test_what_the_reader_takes(text, read):
    facts, rest = split(text, "t", {}, syntax.BUILTIN_PREDICATES)
    assert len(facts) == read
    if read and rest is None:
        assert all(f.body == () for f in facts)
    if read == 0:
        assert rest == text  # untouched: the parser reads it all


def test_facts_only_leave_nothing_to_the_parser_and_the_rest_keeps_its_place():
    facts, rest = split("p(a).\nq(b).\n", "t", {}, {})
    assert [str(f) for f in facts] == ["p(a).", "q(b)."] and rest is None
    facts, rest = split("p(a).\nr(X) <- p(X).\n  p(b). /* c */ s(Y) -< r(Y).\nq(c).\nq(d).\n", "t", {}, {})
    # p(b) and q(c) are the parser's too: each follows a rule, whose end the parser sees at their first token
    assert [str(f.position) for f in facts] == ["t:1:1", "t:5:1"]
    # the parser's statements at their lines and columns, line breaks and spaces in between
    assert rest == "\nr(X) <- p(X).\n  p(b).         s(Y) -< r(Y).\nq(c)."


def test_long_lines_that_are_no_facts_fail_fast():
    # possessive patterns: no backtracking blow-up on a long unterminated argument list or comment
    text = "p(" + "a, " * 200_000 + "\n" + "/*" * 100_000
    facts, rest = split(text, "t", {}, {})
    assert facts == [] and rest == text
