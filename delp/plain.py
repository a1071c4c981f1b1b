"""A fast reader for plain statements, the bulk of most programs: ground facts (``worksFor(alice, dept0).``),
labelled facts and rules whose bodies are plain literals (``(36) pref(X, Y) -< smaller(X, Y).``), includes,
and plain queries (``choose(box1)``).

The LALR parser (delp.syntax, lark) costs about 45 µs a fact and 15 µs a token, and its lexer compiles one
regular expression per parser state the text meets; a knowledge base of 100,000 facts took longer to parse
than to ground, and a small query spent a quarter of its run loading the parser.  `split` reads, statement
by statement, what it can read exactly with a few regular expressions, and leaves every other statement to
the parser.  It reads:

* plain ground facts, on one line: an optional strong negation, a name, constant arguments (names,
  integers, quoted strings), the dot, blanks only between the tokens;
* plain clauses, over several lines too: an optional label (``@r1``, ``(36)``, ``(r1)``), a literal, and
  either nothing (a fact) or an arrow (``<-`` ``←`` ``:-`` or ``-<`` and its variants) and a body of
  literals, each optionally strongly negated, with variables, names, unsigned integers and strings as
  arguments; ``diff(X, Y)`` in a body is the built-in, as the parser reads it;
* ``#include "file".``

It leaves to the parser: priorities, default negation, comparisons and arithmetic, ``true`` bodies,
comments or unusual blanks (no-break space, BOM) inside a statement, the keywords (``true``, ``not``,
``is``, ``mod``) as names in a clause, negative integers in a clause, built-ins where the parser reports an
error (a built-in head, ``~diff``, another arity), anything malformed.  It never reports an error: what it
does not read exactly is the parser's, which reports errors as before.  `query` reads a plain query
(an optional ``?-``, a literal, an optional dot) or returns None.

The statements left to the parser are parsed from a text that holds them where they stand, with only
line breaks and spaces in between (so their lines and columns, and those of any error, are the same), and
the two lists are merged in source order by position.  The statement that follows one left to the parser
is left to the parser too: the parser completes a statement, and reports its errors, on seeing the next
token, so it must see the same next token as in the whole text.  The result is the parser's own,
statement for statement — tests/test_plain.py checks it against the parser alone on random programs.

What it reads is what the grammar reads: names as the parser's lexer takes them (the predicate ``true``
is left to the parser: ``true`` is a keyword where an atom starts, ``true.`` is an error), integers with
an optional minus in facts (``-3``; ``007`` is 7), strings with the grammar's escapes, each ``_`` a
variable of its own (numbered per statement, as the parser does).
"""

from __future__ import annotations

import re
import sys
from typing import Callable

from .terms import ANONYMOUS, Builtin, BuiltinOp, Const, Literal, Position, Rule, RuleKind, Var

_NAME = r"[a-z][A-Za-z0-9_]*"
_STRING = r'"(?:\\.|[^"\\\n])*+"'
_ARG = r"[ \t]*+(?:" + _NAME + r"|-?[0-9]+|" + _STRING + r")[ \t]*+"
# one fact: negation, predicate, arguments, the dot (group 1: negation; 2: predicate; 3: the arguments).
# Possessive quantifiers throughout: a long line that is no fact fails in linear time.
_FACT = re.compile(r"([~∼¬])?[ \t]*+(" + _NAME + r")[ \t]*+(?:\(((?:" + _ARG + r",)*+" + _ARG + r")\))?[ \t]*+\.")
# the arguments one by one: a name, an integer or a string
_ARGS = re.compile(r"[ \t]*(?:(" + _NAME + r")|(-?[0-9]+)|(" + _STRING + r"))[ \t]*(?:,|\Z)")

# clauses, read token by token with small expressions (one expression for a whole clause took 5 ms to
# compile, at every start): blanks (line breaks too) between the tokens, no comments; the keywords are
# never names here
_B = r"[ \t\r\n\f]*+"
_CNAME = r"(?!(?:true|not|is|mod)(?![A-Za-z0-9_]))[a-z][A-Za-z0-9_]*+"
_VAR = r"[A-Z_][A-Za-z0-9_]*+"
# a literal's start: negation (group 1), predicate (2), an opening parenthesis (3)
_HEAD = re.compile(r"([~∼¬])?" + _B + r"(" + _CNAME + r")" + _B + r"(\()?" + _B)
# one argument and what follows it (group 5: a comma or the closing parenthesis)
_CARG = re.compile(r"(?:(" + _VAR + r")|(" + _CNAME + r")|([0-9]++)|(" + _STRING + r"))" + _B + r"([,)])" + _B)
_LABEL = re.compile(r"(?:@([A-Za-z0-9_]++)|\(" + _B + r"(-?[0-9]++|" + _CNAME + r")" + _B + r"\))" + _B)
_ARROW = re.compile(r"(<-|←|:-|-<|–≺|-≺|—≺|–<)" + _B)
_COMMA = re.compile(r"," + _B)
_INCLUDE = re.compile(r"#include" + _B + r"(" + _STRING + r")" + _B + r"\.")
_QUERY_START = re.compile(_B + r"(?:\?-" + _B + r")?")
_QUERY_END = re.compile(r"(?:\." + _B + r")?\Z")
_STRICT_ARROWS = frozenset(("<-", "←", ":-"))

# what the parser ignores between statements: white space and comments (the grammar's WS and comments)
_BLOCK = r"/\*(?:[^*]|\*(?!/))*+\*/"
_SKIP = re.compile(r"(?:[ \t\r\n\f\u00a0\ufeff]++|%[^\n]*+|" + _BLOCK + r")*+")
# a statement left to the parser, to its dot: anything but a dot, with strings and comments whole
# (an unterminated string or comment ends it without a dot: the rest is the parser's)
_STATEMENT = re.compile(r'(?:[^."%/]++|' + _STRING + r"|%[^\n]*+|" + _BLOCK + r"|/(?!\*))*+\.")

TICK_EVERY = 256  # statements between two calls of ``tick`` (the budgets), as the parser's transformer does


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


class _Reader:
    """The terms of the clauses of one text: one `Const` per symbol (the parser's table, shared) and the
    numbering of the anonymous variables of the current statement."""

    __slots__ = ("names", "builtins", "anonymous")

    def __init__(self, names: dict[str, Const], builtins: dict[str, int]) -> None:
        self.names = names
        self.builtins = builtins
        self.anonymous = 0

    def literal(self, text: str, pos: int, body: bool) -> tuple[Literal | Builtin | None, int]:
        """The literal at ``pos`` and where it ends (its trailing blanks read), or (None, -1) if there is
        none; (None, end) for a built-in the parser must see (an error: a built-in head, ``~diff``, another
        arity)."""
        m = _HEAD.match(text, pos)
        if m is None:
            return None, -1
        pred = m.group(2)
        at = m.end()
        args: tuple = ()
        if m.group(3) is not None:
            got: list = []
            names = self.names
            arg = _CARG.match
            while True:
                a = arg(text, at)
                if a is None:
                    return None, -1
                var, name, num, string, after = a.groups()
                if var:
                    if var == "_":  # each `_` a variable of its own
                        self.anonymous += 1
                        got.append(Var(f"{ANONYMOUS}{self.anonymous}"))
                    else:
                        got.append(Var(var))
                elif name:
                    c = names.get(name)
                    if c is None:
                        c = names[name] = Const(sys.intern(name))
                    got.append(c)
                elif num:
                    got.append(Const(int(num)))
                else:
                    got.append(Const(unquote(string)))
                at = a.end()
                if after == ")":
                    break
            args = tuple(got)
        negated = m.group(1) is not None
        arity = self.builtins.get(pred)
        if arity is not None and (arity == len(args) or body):
            if not body or negated or arity != len(args) or pred != "diff":
                return None, at
            return Builtin(BuiltinOp.DIFF, args[0], args[1]), at
        return Literal(sys.intern(pred), args, negated), at

    def clause(self, text: str, pos: int, source: str, line: int, col: int) -> tuple[Rule | None, int]:
        """The plain clause at ``pos`` (line ``line``, column ``col``) and where it ends (after its dot);
        (None, -1) if there is none, (None, end) for a built-in the parser must see."""
        self.anonymous = 0
        label = None
        at = pos
        m = _LABEL.match(text, pos)
        if m is not None:
            label = m.group(1) if m.group(1) is not None else m.group(2)
            at = m.end()
        head, at = self.literal(text, at, False)
        if at < 0:
            return None, -1
        body: list[Literal | Builtin | None] = []
        kind = RuleKind.FACT
        arrow = _ARROW.match(text, at)
        if arrow is not None:
            kind = RuleKind.STRICT if arrow.group(1) in _STRICT_ARROWS else RuleKind.DEFEASIBLE
            at = arrow.end()
            while True:
                item, at = self.literal(text, at, True)
                if at < 0:
                    return None, -1
                body.append(item)
                comma = _COMMA.match(text, at)
                if comma is None:
                    break
                at = comma.end()
        if not text.startswith(".", at):
            return None, -1
        at += 1
        if head is None or None in body:
            return None, at
        assert type(head) is Literal
        # where its label is, or its head
        return Rule(head, tuple(body), kind, label, Position(source, line, col)), at  # type: ignore[arg-type]


def query(text: str, source: str, builtins: dict[str, int]) -> tuple[Literal, Position] | None:
    """A plain query (an optional ``?-``, a literal, an optional dot) and its position, or None for the
    parser."""
    start = _QUERY_START.match(text)
    assert start is not None  # it matches the empty string
    at = start.end()
    lit, end = _Reader({}, builtins).literal(text, at, False)
    if type(lit) is not Literal or _QUERY_END.match(text, end) is None:
        return None
    line = text.count("\n", 0, at) + 1
    return lit, Position(source, line, at - (text.rfind("\n", 0, at) + 1) + 1)


def split(
    text: str,
    source: str,
    names: dict[str, Const],
    builtins: dict[str, int],
    tick: Callable[[], None] | None = None,
    include: Callable[[str, Position], object] | None = None,
) -> tuple[list, str | None]:
    """The plain statements of ``text`` (`Rule`, and what ``include`` makes of an include's path and
    position; in order, with their positions) and the text left to the parser — its statements at their
    lines and columns, blanks in between — or None if no statement is left.  ``names``: the parser's
    table of symbol constants (one `Const` per symbol); ``builtins``: the built-in predicates by name and
    arity; ``include``: None leaves includes to the parser."""
    read: list = []
    kept: list[tuple[int, int]] = []  # the spans of the statements left to the parser
    # the first statement after one left to the parser is the parser's too: its first token is what the
    # parser looks ahead to when it completes that statement (an LALR parser reduces a statement, and
    # reports its errors, on seeing the next token), so each error is reported as by the parser alone
    follow = False
    n = len(text)
    pos = 0
    line, line_start = 1, 0  # the line at ``pos`` and where it starts
    fact, args_of, skip, statement = _FACT.match, _ARGS.findall, _SKIP.match, _STATEMENT.match
    include_at = _INCLUDE.match
    reader = _Reader(names, builtins)
    intern = sys.intern
    fact_kind = RuleKind.FACT
    count = 0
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
        got: object = None  # the statement read here, if any
        end = pos
        col = pos - line_start + 1
        m = fact(text, pos)
        if m is not None:
            pred = m.group(2)
            arg_text = m.group(3)
            args: tuple[Const, ...] = ()
            if arg_text is not None:
                terms = []
                for name, num, string in args_of(arg_text):
                    if name:
                        c = names.get(name)
                        if c is None:
                            c = names[name] = Const(intern(name))
                        terms.append(c)
                    elif num:
                        terms.append(Const(int(num)))
                    else:
                        terms.append(Const(unquote(string)))
                args = tuple(terms)
            if pred != "true" and builtins.get(pred) != len(args):
                got = Rule(Literal(intern(pred), args, m.group(1) is not None), (), fact_kind, None, Position(source, line, col))
                end = m.end()
        if got is None:
            rule, stop = reader.clause(text, pos, source, line, col)
            if stop >= 0:
                got = rule  # None: a built-in the parser reports
                end = stop
            elif include is not None:
                cm = include_at(text, pos)
                if cm is not None:
                    got = include(unquote(cm.group(1)), Position(source, line, col))
                    end = cm.end()
        if got is not None and follow:
            # read, but it follows a statement left to the parser, which sees its first token when it
            # completes that one: the parser's too.  It raises no error itself, so what follows it is
            # read here again.
            follow = False
            kept.append((pos, end))
        elif got is not None:
            read.append(got)
            count += 1
            if tick is not None and not count % TICK_EVERY:
                tick()
        else:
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
        return read, None
    if not read:
        return read, text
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
    return read, "".join(pieces)
