"""A fast reader for plain ground facts, the bulk of a large knowledge base (``worksFor(alice, dept0).``).

The LALR parser (delp.syntax, lark) costs about 45 µs a fact, and its lexer compiles one regular expression
per parser state the text meets; a knowledge base of 100,000 facts took longer to parse than to ground.
`split` reads, statement by statement, the facts it can read exactly with two regular expressions — an
optional strong negation, a name, constant arguments (names, integers, quoted strings), the dot, on one
line with blanks only between the tokens — and leaves every other statement to the parser: rules, labels,
priorities, includes, facts with variables, comments inside a statement, anything malformed.  It never
reports an error: what it does not read exactly is the parser's, which reports errors as before.

The statements left to the parser are parsed from a text that holds them where they stand, with only
line breaks and spaces in between (so their lines and columns, and those of any error, are the same), and
the two lists are merged in source order by position.  The fact that follows such a statement is left to
the parser too: the parser completes a statement, and reports its errors, on seeing the next token, so
it must see the same next token as in the whole text.  The result is the parser's own, statement for statement — tests/test_facts.py
checks it against the parser alone on random programs.

What it reads as a fact is what the grammar reads: names as the parser's lexer takes them (the predicate
``true`` is left to the parser: ``true`` is a keyword where an atom starts, ``true.`` is an error),
integers with an optional minus (``-3``, ``007`` is 7), strings with the grammar's escapes; a built-in
(``diff/2``) is never read here, so that its error comes from the parser, in order.
"""

from __future__ import annotations

import re
import sys
from typing import Callable

from .terms import Const, Literal, Position, Rule, RuleKind

_NAME = r"[a-z][A-Za-z0-9_]*"
_STRING = r'"(?:\\.|[^"\\\n])*+"'
_ARG = r"[ \t]*+(?:" + _NAME + r"|-?[0-9]+|" + _STRING + r")[ \t]*+"
# one fact: negation, predicate, arguments, the dot (group 1: negation; 2: predicate; 3: the arguments).
# Possessive quantifiers throughout: a long line that is no fact fails in linear time.
_FACT = re.compile(r"([~∼¬])?[ \t]*+(" + _NAME + r")[ \t]*+(?:\(((?:" + _ARG + r",)*+" + _ARG + r")\))?[ \t]*+\.")
# the arguments one by one: a name, an integer or a string
_ARGS = re.compile(r"[ \t]*(?:(" + _NAME + r")|(-?[0-9]+)|(" + _STRING + r"))[ \t]*(?:,|\Z)")
# what the parser ignores between statements: white space and comments (the grammar's WS and comments)
_BLOCK = r"/\*(?:[^*]|\*(?!/))*+\*/"
_SKIP = re.compile(r"(?:[ \t\r\n\f\u00a0\ufeff]++|%[^\n]*+|" + _BLOCK + r")*+")
# a statement left to the parser, to its dot: anything but a dot, with strings and comments whole
# (an unterminated string or comment ends it without a dot: the rest is the parser's)
_STATEMENT = re.compile(r'(?:[^."%/]++|' + _STRING + r"|%[^\n]*+|" + _BLOCK + r"|/(?!\*))*+\.")

TICK_EVERY = 256  # facts between two calls of ``tick`` (the budgets), as the parser's transformer does


def unquote(s: str) -> str:
    """The text of a quoted string token (``"a\\"b"`` is ``a"b``; ``\\n`` and ``\\t`` are escapes)."""
    body = s[1:-1]
    if "\\" not in body:
        return body
    out = []
    i = 0
    while i < len(body):
        c = body[i]
        if c == "\\" and i + 1 < len(body):
            n = body[i + 1]
            out.append({"n": "\n", "t": "\t"}.get(n, n))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def split(
    text: str,
    source: str,
    names: dict[str, Const],
    builtins: dict[str, int],
    tick: Callable[[], None] | None = None,
) -> tuple[list[Rule], str | None]:
    """The plain facts of ``text`` (as `Rule`, in order, with their positions) and the text left to the
    parser — its statements at their lines and columns, blanks in between — or None if no statement is
    left.  ``names``: the parser's table of symbol constants (one `Const` per symbol); ``builtins``: the
    built-in predicates by name and arity (never read here)."""
    facts: list[Rule] = []
    kept: list[tuple[int, int]] = []  # the spans of the statements left to the parser
    # the first fact after a statement left to the parser is the parser's too: its first token is what the
    # parser looks ahead to when it completes that statement (an LALR parser reduces a statement, and
    # reports its errors, on seeing the next token), so each error is reported as by the parser alone
    follow = False
    n = len(text)
    pos = 0
    line, line_start = 1, 0  # the line at ``pos`` and where it starts
    fact, args_of, skip, statement = _FACT.match, _ARGS.findall, _SKIP.match, _STATEMENT.match
    intern = sys.intern
    fact_kind = RuleKind.FACT
    while True:
        blank = skip(text, pos)  # always matches (perhaps nothing)
        at = blank.end() if blank is not None else pos
        if at >= n:
            break
        nl = text.count("\n", pos, at)
        if nl:
            line += nl
            line_start = text.rfind("\n", pos, at) + 1
        pos = at
        m = fact(text, pos)
        if m is not None:
            pred = m.group(2)
            arg_text = m.group(3)
            args: tuple[Const, ...] = ()
            if arg_text is not None:
                got = []
                for name, num, string in args_of(arg_text):
                    if name:
                        c = names.get(name)
                        if c is None:
                            c = names[name] = Const(intern(name))
                        got.append(c)
                    elif num:
                        got.append(Const(int(num)))
                    else:
                        got.append(Const(unquote(string)))
                args = tuple(got)
            if follow and pred != "true" and builtins.get(pred) != len(args):
                follow = False  # a fact the parser completes without an error: what follows is read here
                kept.append((pos, m.end()))
                pos = m.end()
                continue
            if pred != "true" and builtins.get(pred) != len(args):
                head = Literal(intern(pred), args, m.group(1) is not None)
                facts.append(Rule(head, (), fact_kind, None, Position(source, line, pos - line_start + 1)))
                pos = m.end()
                if tick is not None and not len(facts) % TICK_EVERY:
                    tick()
                continue
        # a statement for the parser: up to its dot, or (no dot: an error the parser reports) the rest
        s = statement(text, pos)
        if s is None:
            kept.append((pos, n))
            break
        end = s.end()
        kept.append((pos, end))
        follow = True
        nl = text.count("\n", pos, end)
        if nl:
            line += nl
            line_start = text.rfind("\n", pos, end) + 1
        pos = end
    if not kept:
        return facts, None
    if not facts:
        return facts, text
    # the parser's text: its statements where they stand, and in between (facts, blanks, comments) only
    # the line breaks and the spaces that keep each statement at its line and column
    pieces = []
    prev = 0
    for a, b in kept:
        nl = text.count("\n", prev, a)
        if nl:
            pieces.append("\n" * nl + " " * (a - text.rfind("\n", prev, a) - 1))
        else:
            pieces.append(" " * (a - prev))
        pieces.append(text[a:b])
        prev = b
    return facts, "".join(pieces)
