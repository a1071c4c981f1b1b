"""delp/plain.py: the fast reader of plain statements gives the parser's statements, or leaves the text to it.

The law: for every text, parsing with the fast reader (`parse_statements`) and with the parser alone
(`_run(..., fast=False)`) gives the same statements — same classes, same values, same positions, in the
same order — or the same error (class and message, position included); and every query text reads as
the parser reads it (`_query(..., fast=False)`).  Hypothesis draws texts from facts and clauses the reader
takes, pieces it must leave to the parser (keywords, built-ins, negative integers, default negation,
comparisons, odd blanks), labels, includes, priorities, comments anywhere, and broken pieces (no dot, an
unterminated string or comment, stray characters, a missing comma or parenthesis).
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delp import DelpError, syntax
from delp.plain import split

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


_cblank = st.sampled_from(["", " ", "", " ", "\n", "\t ", "\r\n", " \f"])
_plain_args = st.sampled_from(["X", "Y", "_", "_Z", "a", "box1", "007", '"s, t."', "isa", "nota"])
_odd_args = st.sampled_from(["-3", "true", "not", "is", "mod"])
_label = st.sampled_from(["", "", "@r1 ", "@36", "(36) ", "( 7 )", "(-2) ", "(r1)", "(true) ", "@ r1 ", "(1"])
_arrow = st.sampled_from(["<-", "-<", "<-", "-<", "←", ":-", "–≺", "-≺", "—≺", "–<", "< -", "<"])
_bodies_extra = st.sampled_from(["diff(X, Y)", "diff(X)", "~diff(X, Y)", "not p(X)", "X != a", "true", "p(X) q(Y)", "p(X"])


@st.composite
def _atom(draw, extra: bool = False) -> str:
    odd = draw(st.integers(0, 9)) == 0  # now and then a keyword, a built-in or a negative integer
    plain = st.sampled_from(["p", "q", "box", "nearer_than", "isa", "notable"])
    name = draw(st.sampled_from(["true", "not", "is", "mod", "diff"]) if odd else plain)
    args = draw(st.lists(_plain_args, max_size=3))
    if args and draw(st.integers(0, 9)) == 0:
        args[draw(st.integers(0, len(args) - 1))] = draw(_odd_args)
    neg = draw(st.sampled_from(["", "", "~", "~ ", "¬"]))
    text = neg + name + draw(_cblank)
    if args or draw(st.integers(0, 7)) == 0:  # `p()` is an error
        text += "(" + ",".join(draw(_cblank) + a + draw(_cblank) for a in args) + ")"
    if extra and draw(st.integers(0, 9)) == 0:
        return draw(_bodies_extra)
    return text


@st.composite
def _clause(draw) -> str:
    head = draw(_atom())
    text = draw(_label) + head + draw(_cblank)
    if draw(st.integers(0, 3)):
        body = draw(st.lists(_atom(extra=True), min_size=1, max_size=4))
        text += draw(_arrow) + draw(_cblank) + ("," + draw(_cblank)).join(body) + draw(_cblank)
    return text + draw(st.sampled_from([".", ".", ".", "", " ."]))


_includes = st.sampled_from(['#include "rules.delp".', '#include"a b.delp" .', '#include "x.delp"', "#includes \"x\"."])


@st.composite
def _program(draw) -> str:
    parts = draw(st.lists(st.one_of(_fact(), _fact(), _others, _clause(), _clause(), _includes), max_size=8))
    return "".join(draw(_separators) + p for p in parts) + draw(_separators)


def _outcome(text: str, fast: bool):
    try:
        got = syntax._run(text, "t.delp", "start", None, fast=fast)
    except DelpError as e:
        return ("error", type(e).__name__, str(e))
    return ("ok", [(type(s).__name__, repr(s)) for s in got])


def _query_outcome(text: str, fast: bool):
    try:
        lit, pos = syntax._query(text, "<query>", fast=fast)
    except DelpError as e:
        return ("error", type(e).__name__, str(e))
    return ("ok", repr(lit), repr(pos))


@settings(max_examples=400, deadline=None)
@given(_program())
def test_the_fast_reader_gives_the_parsers_statements_or_its_error(text):
    assert _outcome(text, True) == _outcome(text, False)


@st.composite
def _query_text(draw) -> str:
    return draw(_cblank) + draw(st.sampled_from(["", "?-", "?- "])) + draw(_atom()) + draw(_cblank) + draw(
        st.sampled_from(["", ".", ". ", "..", " % c", ". p"])
    )


@settings(max_examples=300, deadline=None)
@given(_query_text())
def test_a_query_reads_as_the_parser_reads_it(text):
    if text.strip():  # the empty query is refused before either reader (parse_query)
        assert _query_outcome(text, True) == _query_outcome(text, False)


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
        ("trueish(a).", 1),
        # ... and plain clauses: labels, variables, line breaks, plain bodies, diff/2, includes
        ("p(X).", 1), ("@l p(a).", 1), ("(36) p(a).", 1), ("p(\na).", 1), ("p(X) <- q(X), ~r(X, _).", 1),
        ("(52) choose(X) -< diff(X, Y), pref(X, Y).", 1), ('#include "rules.delp".', 1),
        # left to the parser: a keyword where an atom starts, built-ins it reports, comments inside, default
        # negation, comparisons, negative integers and keywords in a clause, priorities
        ("true(a).", 0), ("true.", 0), ("diff(a, b).", 0), ("p(a) % c\n.", 0), ("p(X) -< not q(X).", 0),
        ("p(X) -< q(X), X != a.", 0), ("p(X) <- q(X, -1).", 0), ("p(X) <- is(X).", 0), ("p(X) -< ~diff(X, a).", 0),
        ("p(X) -< diff(X).", 0), ("@a > @b.", 0), ("p -< true.", 0),
    ],
)
def test_what_the_reader_takes(text, read):
    facts, rest = split(text, "t", {}, syntax.BUILTIN_PREDICATES, None, syntax.Include)
    assert len(facts) == read
    if read and rest is None:
        assert all(type(f) is syntax.Include or f.head is not None for f in facts)
    if read == 0:
        assert rest == text  # untouched: the parser reads it all


def test_plain_statements_leave_nothing_to_the_parser_and_the_rest_keeps_its_place():
    facts, rest = split("p(a).\nq(b).\nr(X) <- p(X).\n", "t", {}, {})
    assert [str(f) for f in facts] == ["p(a).", "q(b).", "r(X) <- p(X)."] and rest is None
    text = "p(a).\nr(X) -< p(X), not q(X).\n  p(b). /* c */ s(Y) -< r(Y), Y != a.\nq(c).\nq(d).\n"
    facts, rest = split(text, "t", {}, {})
    # p(b) and q(c) are the parser's too: each follows a statement left to the parser, whose end the parser
    # sees at their first token
    assert [str(f.position) for f in facts] == ["t:1:1", "t:5:1"]
    # the parser's statements at their lines and columns, line breaks and spaces in between
    assert rest == "\nr(X) -< p(X), not q(X).\n  p(b).         s(Y) -< r(Y), Y != a.\nq(c)."


def test_the_parser_is_not_loaded_for_plain_programs_and_queries():
    # the point of the reader: a program of plain statements and a plain query never need lark's tables
    import subprocess
    import sys
    from pathlib import Path

    code = (
        "import sys; from delp import Program, Reasoner; "
        "p = Program.from_files([sys.argv[1]]); r = Reasoner(p); r.query('choose(box1)'); "
        "print('delp._standalone_parser' in sys.modules, 'lark' in sys.modules)"
    )
    path = Path(__file__).parent.parent / "programs" / "paper" / "example1.delp"
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize(
    "text",
    [
        "p(" + "a, " * 200_000 + "\n" + "/*" * 100_000,
        "p(X) <- " + "q(X), " * 100_000 + "r(X" + "\n" + "/*" * 100_000,
        "(1) p(X) -< " + "q(X,\n" * 100_000,
    ],
)
def test_long_lines_that_are_no_plain_statements_fail_fast(text):
    # possessive patterns: no backtracking blow-up on a long unterminated argument list, body or comment
    facts, rest = split(text, "t", {}, {})
    assert facts == [] and rest == text
