"""Parsing delp source text into rules (Lark, LALR(1), positions kept).

The grammar is package data (``grammar.lark``).  `parse_statements` turns one text into a list of
`Rule`, `Priority` and `Include` statements; `parse_query` reads one query literal.  Errors become
`DelpSyntaxError` with file:line:column, the line, a caret, the expected tokens and a hint.
"""

from __future__ import annotations

import functools
import re
import os
import sys
import threading
from types import ModuleType, SimpleNamespace
from typing import TYPE_CHECKING, Any, Callable, Final, Union, final

if TYPE_CHECKING:
    from lark import Token
    from lark.exceptions import UnexpectedInput, UnexpectedToken

from . import plain as _plain
from .errors import DelpError, DelpSyntaxError, ProgramError
from .plain import unquote as _unquote
from .terms import (
    ANONYMOUS, FUNCTIONS, Builtin, BuiltinOp, Const, Expr, Literal, Naf, Position, Priority, Rule, RuleKind, Var,
)

_CMP = {
    "=:=": BuiltinOp.AEQ,
    "=\\=": BuiltinOp.ANE,
    "=": BuiltinOp.EQ,
    "!=": BuiltinOp.NE,
    "\\=": BuiltinOp.NE,
    "≠": BuiltinOp.NE,
    "<": BuiltinOp.LT,
    "=<": BuiltinOp.LE,
    "≤": BuiltinOp.LE,
    ">": BuiltinOp.GT,
    ">=": BuiltinOp.GE,
    "≥": BuiltinOp.GE,
}

# Names that are built-in relations when written as literals, with their arity.
BUILTIN_PREDICATES = {"diff": 2}

_TOKEN_NAMES = {
    "DOT": "'.'",
    "COMMA": "','",
    "LPAR": "'('",
    "RPAR": "')'",
    "STRICT_ARROW": "'<-'",
    "DEF_ARROW": "'-<'",
    "NEG": "'~'",
    "NAME": "a predicate or constant name",
    "VAR": "a variable",
    "INT": "an integer",
    "STRING": "a quoted string",
    "TRUE": "'true'",
    "CMP_OP": "a comparison operator",
    "GT": "'>'",
    "IS": "'is'",
    "NOT": "'not'",
    "MOD": "'mod'",
    "PLUS": "'+'",
    "MINUS": "'-'",
    "STAR": "'*'",
    "IDIV": "'//'",
    "AT_LABEL": "a label '@name'",
    "INCLUDE": "'#include'",
    "QUERY_PREFIX": "'?-'",
    "$END": "end of input",
}


@final
class Include:
    """An ``#include "file".`` directive, resolved by `delp.program`.  A plain class with `Final`
    attributes, as the values of delp.terms (a dataclass costs about 1 ms to create at import)."""

    __slots__ = ("path", "position")

    def __init__(self, path: str, position: Position) -> None:
        self.path: Final = path
        self.position: Final = position

    def __eq__(self, other: object) -> bool:
        if type(other) is not Include:
            return NotImplemented
        return self.path == other.path and self.position == other.position

    def __hash__(self) -> int:
        return hash((self.path, self.position))

    def __repr__(self) -> str:
        return f"Include(path={self.path!r}, position={self.position!r})"

    def __reduce__(self) -> tuple:
        return (Include, (self.path, self.position))


Statement = Union[Rule, Priority, Include]


_LOCK = threading.Lock()


# lark's runtime classes (Lark, Token, the exceptions), from the standalone parser module or from lark
# itself: set once by `_parser`, before any text is parsed.
_RT: Any = None
_OPTIONS = dict(parser="lalr", lexer="contextual", start=["start", "query"], maybe_placeholders=False)
_GENERATION = "1"  # part of the standalone module's key (`_key`): changed when the way it is made changes


@functools.cache
def _parser() -> tuple[Any, "_Build"]:
    """The LALR parser, with the transformer applied inline (no parse tree is built).

    Building the LALR tables costs about 0.1 s, and importing lark about 0.03 s, a large part of a small
    query's whole run.  So the parser is generated once by lark's own tool (``lark.tools.standalone``: the
    tables and lark's LALR runtime in one module) into a file of the user's own cache directory (made
    private, never the shared temporary directory: the file is code), named by a checksum of the grammar
    (and of the options), which are written into it and compared when it is imported; later runs import
    that module (and its byte-code) without importing lark.  An edited grammar gets a module of its own.
    ``DELP_NO_PARSER_CACHE=1`` turns the cache off; a module that cannot be imported is made again, and any
    failure to generate, write or import it falls back to lark itself (building the tables)."""
    global _RT
    grammar = _grammar_text()
    build = _Build("<string>")
    path = _cache_file(grammar)
    for _attempt in range(2 if path is not None else 0):  # a corrupt module is made again, once
        try:
            module = _standalone(path, grammar)  # type: ignore[arg-type]
            _RT = module
            return module.Lark_StandAlone(transformer=build), build
        except Exception:  # unwritable, unreadable or corrupt: remove it; at last, lark itself
            try:
                os.remove(path)  # type: ignore[arg-type]
            except OSError:
                pass
    import lark
    from lark import exceptions

    _RT = SimpleNamespace(Token=lark.Token, **{n: getattr(exceptions, n) for n in _EXCEPTIONS})
    return lark.Lark(grammar, transformer=build, **_OPTIONS), build  # type: ignore[arg-type]


_EXCEPTIONS = ("UnexpectedCharacters", "UnexpectedEOF", "UnexpectedInput", "UnexpectedToken", "VisitError")


def _grammar_text() -> str:
    """grammar.lark, the package's data file (read through the package's loader: a zip too).  Found from
    the package (its interpreted ``__init__``), not from this module's ``__file__``, which is not this
    module's path when it is compiled (mypyc)."""
    package = sys.modules[__name__.rpartition(".")[0] or "delp"]
    where = getattr(package, "__file__", None)
    spec = getattr(package, "__spec__", None)
    loader = spec.loader if spec is not None else None
    get_data = getattr(loader, "get_data", None)
    if get_data is not None and where:
        here = os.path.dirname(where)
        return get_data(os.path.join(here, "grammar.lark")).decode("utf-8")
    from importlib import resources  # pragma: no cover - a loader without get_data

    return resources.files("delp").joinpath("grammar.lark").read_text(encoding="utf-8")


def _standalone(path: str, grammar: str) -> ModuleType:
    """The standalone parser module at ``path``, generated first if it is not there."""
    import importlib.util

    if not os.path.exists(path):
        import io

        import lark
        from lark.tools.standalone import gen_standalone

        out = io.StringIO()
        gen_standalone(lark.Lark(grammar, **_OPTIONS), out=out)  # type: ignore[arg-type]
        code = out.getvalue() + f"\nDELP_KEY = {_key(grammar)!r}\n"
        names = ("Lark_StandAlone", "Token", *_EXCEPTIONS)
        missing = [n for n in names if f"def {n}(" not in code and f"class {n}(" not in code]
        if missing:  # pragma: no cover - another lark's generator
            raise RuntimeError(f"the standalone parser lacks {missing}")
        tmp = f"{path}.{os.getpid()}.{threading.get_ident()}.tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(code)
        os.replace(tmp, path)  # whole or not at all, even with several processes at once
        _compile(path)
    elif not os.path.exists(importlib.util.cache_from_source(path)):
        _compile(path)  # made by another interpreter
    if os.stat(path).st_uid != os.getuid():
        raise RuntimeError("the standalone parser is not the user's own")
    name = "delp._standalone_parser"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover
        raise RuntimeError("cannot import the standalone parser")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    if getattr(module, "DELP_KEY", None) != _key(grammar):  # another grammar's (the names may collide)
        del sys.modules[name]
        raise RuntimeError("the standalone parser was made from another grammar")
    return module


def _compile(path: str) -> None:
    """Write the module's byte-code, even under PYTHONDONTWRITEBYTECODE (which would have every run compile
    the 160 kB module again, slower than building the tables)."""
    import importlib.util
    import py_compile

    py_compile.compile(path, cfile=importlib.util.cache_from_source(path), doraise=True)


def _cache_file(grammar: str) -> str | None:
    if os.environ.get("DELP_NO_PARSER_CACHE"):
        return None
    try:
        import zlib  # the standalone module imports it too (hashlib would cost a few ms more)

        folder = _cache_folder()
        os.makedirs(folder, mode=0o700, exist_ok=True)
        st = os.stat(folder)
        if st.st_uid != os.getuid() or st.st_mode & 0o022:
            return None  # not the user's own, or writable by others: do not run code from it
        digest = f"{zlib.crc32(_key(grammar).encode('utf-8')):08x}"  # the name only: the key is checked
        return os.path.join(folder, f"parser_{digest}.py")
    except Exception:
        return None


def _key(grammar: str) -> str:
    """What the standalone module is made from; written into it, and compared when it is imported."""
    return f"{_GENERATION} {sorted(_OPTIONS.items())}\n{grammar}"


def _cache_folder() -> str:
    """The user's cache directory for delp: on Linux and the other Unixes but macOS, the XDG base directory
    specification's (``$XDG_CACHE_HOME/delp``, else ``~/.cache/delp``: platformdirs' answer there, without
    the cost of importing it); elsewhere ``platformdirs.user_cache_path("delp")``."""
    if os.name == "posix" and sys.platform != "darwin" and not hasattr(sys, "getandroidapilevel"):
        base = os.environ.get("XDG_CACHE_HOME", "").strip() or os.path.expanduser("~/.cache")
        return os.path.join(base, "delp")
    import platformdirs  # pragma: no cover - macOS, Windows, Android

    return str(platformdirs.user_cache_path("delp", appauthor=False))


class _Build:
    """Lark tree -> delp terms.  Positions are attached to rules and priorities.

    Lark calls the method named after each rule (or its alias) with the rule's children; no method is named
    after a terminal, so tokens are passed as they are (``__visit_tokens__`` off: lark looks for none)."""

    __visit_tokens__ = False

    def __init__(self, source: str) -> None:
        self.source = source
        self.anonymous = 0  # `_` met so far in the current statement
        self.tick: Callable[[], None] | None = None  # called every 256 clauses (budgets; `parse_statements`)
        self.clauses = 0
        self._names: dict[str, Const] = {}  # one `Const` per symbol, one string per name (memory)

    def _pos(self, tok_or_meta) -> Position:
        return Position(self.source, tok_or_meta.line, tok_or_meta.column)

    # terms
    def var(self, items):
        name = str(items[0])
        if name == "_":  # each `_` is a variable of its own (Prolog's anonymous variable)
            self.anonymous += 1
            return Var(f"{ANONYMOUS}{self.anonymous}")
        return Var(name)

    def name_const(self, items):
        s = str(items[0])
        got = self._names.get(s)
        if got is None:
            got = self._names[s] = Const(sys.intern(s))
        return got

    def int_const(self, items):
        return Const(int(items[0]))

    def str_const(self, items):
        return Const(_unquote(str(items[0])))

    # atoms and literals
    def atom0(self, items):
        tok = items[0]
        return (sys.intern(str(tok)), (), tok)

    def atomn(self, items):
        tok = items[0]
        args = tuple(i for i in items[1:] if not isinstance(i, _RT.Token))
        return (sys.intern(str(tok)), args, tok)

    def literal(self, items):
        negated = len(items) == 2
        name, args, tok = items[-1]
        lit = Literal(name, args, negated)
        first = items[0] if negated else tok
        return _Located(lit, self._pos(first))

    # expressions (built-in operands) and the body items that share their first tokens
    def e_var(self, items):
        return _Located(self.var(items), self._pos(items[0]))

    def e_name(self, items):
        tok = items[0]
        return _Located(_Call(str(tok), (), True), self._pos(tok))

    def e_int(self, items):
        return _Located(Const(int(items[0])), self._pos(items[0]))

    def e_str(self, items):
        return _Located(Const(_unquote(str(items[0]))), self._pos(items[0]))

    def paren(self, items):
        inner = items[1]
        if isinstance(inner.value, _Call):  # `(abs(X))` is an expression, `(a)` the constant a
            return _Located(_operand(inner), inner.position)
        return inner

    def call(self, items):
        tok = items[0]
        args = tuple(i for i in items[2:] if not isinstance(i, _RT.Token))
        return _Located(_Call(str(tok), args, False), self._pos(tok))

    def binop(self, items):
        left, op, right = items
        return _Located(Expr(str(op), (_operand(left), _operand(right))), left.position)

    def negation(self, items):
        op, arg = items
        return _Located(Expr("neg", (_operand(arg),)), self._pos(op))

    def body_plain(self, items):
        item = items[0]
        v = item.value
        if isinstance(v, _Call):
            return _Located(Literal(v.name, tuple(_literal_arg(a) for a in v.args)), item.position)
        raise ProgramError(
            f"{_operand(item)} is not a literal",
            item.position,
            hint="a rule body holds literals and built-ins such as X < 3 or N1 is N + 1",
        )

    def body_negated(self, items):
        neg, (name, args, _tok) = items
        return _Located(Literal(name, args, True), self._pos(neg))

    def body_naf(self, items):
        tok, lit = items
        if lit.value.predicate in BUILTIN_PREDICATES:
            raise ProgramError(
                f"default negation of a built-in: not {lit.value}",
                self._pos(tok),
                hint="a built-in is a truth of the language, never derived: negate the comparison itself (X = Y for not diff(X, Y))",
            )
        return _Located(Naf(lit.value), self._pos(tok))

    def comparison(self, items):
        left, op, right = items
        b = Builtin(_CMP[str(op)], _operand(left), _operand(right))
        if b.op in (BuiltinOp.EQ, BuiltinOp.NE) and (type(b.left) is Expr or type(b.right) is Expr):
            raise ProgramError(
                f"{b} compares terms, not values: an arithmetic expression cannot be an operand of {op}",
                self._pos(op),
                hint="compare values with =:= or =\\= (N =:= M + 1), or bind one with is",
            )
        return _Located(b, self._pos(op))

    def is_builtin(self, items):
        left, op, right = items
        target = _operand(left)
        if type(target) is Expr:
            raise ProgramError(
                f"the left side of is must be a variable or a constant, not {target}",
                left.position,
                hint="write N is M + 1 (the variable first), or compare values with =:=",
            )
        return _Located(Builtin(BuiltinOp.IS, target, _operand(right)), self._pos(op))

    # bodies
    def true_body(self, items):
        return ()

    def body(self, items):
        return tuple(i for i in items if not isinstance(i, _RT.Token))

    def label(self, items):
        toks = [t for t in items if t.type in ("AT_LABEL", "INT", "NAME")]
        text = str(toks[0])
        return _Located(text[1:] if text.startswith("@") else text, self._pos(items[0]))

    # clauses
    def _rule(self, items, kind: RuleKind, has_body: bool) -> Rule:
        items = [i for i in items if not isinstance(i, _RT.Token)]
        label = None
        if isinstance(items[0], _Located) and isinstance(items[0].value, str):
            label = items.pop(0)
        head = items[0]
        if not isinstance(head.value, Literal):
            raise ProgramError("a rule head must be a literal", head.position)
        body = items[1] if has_body else ()
        position = label.position if label else head.position
        _check_head(head.value, head.position)
        body_items = tuple(_body_item(b) for b in body)
        if kind is not RuleKind.DEFEASIBLE:
            for b in body:
                if type(b.value) is Naf:
                    raise ProgramError(
                        f"default negation in a strict rule: {b.value}",
                        b.position,
                        hint="'not L' is allowed only in the body of a defeasible rule (strict rules are firm "
                        "knowledge, G&S 2004): write the rule with -< , or use strong negation ~L",
                    )
        if kind is RuleKind.STRICT and not body_items and body == ():
            kind = RuleKind.FACT  # `a <- true.` is a fact
        self.anonymous = 0  # the next statement numbers its own `_` from 1
        self.clauses += 1
        if self.tick is not None and not self.clauses & 255:
            self.tick()
        return Rule(head.value, body_items, kind, label.value if label else None, position)

    def fact(self, items):
        return self._rule(items, RuleKind.FACT, False)

    def strict_rule(self, items):
        return self._rule(items, RuleKind.STRICT, True)

    def defeasible_rule(self, items):
        return self._rule(items, RuleKind.DEFEASIBLE, True)

    def priority(self, items):
        labels = [i for i in items if isinstance(i, _Located)]
        return Priority(labels[0].value, labels[1].value, labels[0].position)

    def include(self, items):
        tok = items[1]
        return Include(_unquote(str(tok)), self._pos(items[0]))

    def start(self, items):
        return list(items)

    def query(self, items):
        lits = [i for i in items if isinstance(i, _Located)]
        self.anonymous = 0
        return lits[0]


@final
class _Located:
    """A parsed item and where it was written (a plain class with `Final` attributes: see delp.terms)."""

    __slots__ = ("value", "position")

    def __init__(self, value: Any, position: Position) -> None:
        self.value: Final = value
        self.position: Final = position


@final
class _Call:
    """``name`` or ``name(a1, ..., an)`` read where a literal or an expression may stand: a literal in a
    body, an arithmetic function (or, bare, a symbol) in a built-in's operand."""

    __slots__ = ("name", "args", "bare")

    def __init__(self, name: str, args: tuple, bare: bool) -> None:
        self.name: Final = name
        self.args: Final = args  # of _Located
        self.bare: Final = bare


def _operand(item: _Located):
    """The term or expression an operand stands for."""
    v = item.value
    if not isinstance(v, _Call):
        return v
    if v.bare:
        return Const(v.name)
    spec = FUNCTIONS.get(v.name)
    if spec is None or spec[2] or v.name == "neg" or spec[0] != len(v.args):
        known = "abs/1, min/2, max/2 and the operators + - * // mod"
        raise ProgramError(
            f"unknown arithmetic function {v.name}/{len(v.args)}", item.position, hint=f"the functions are {known}"
        )
    return Expr(v.name, tuple(_operand(a) for a in v.args))


def _literal_arg(item: _Located):
    v = item.value
    if isinstance(v, _Call):
        if v.bare:
            return Const(v.name)
        raise ProgramError(
            f"the argument {v.name}(...) is a compound term; DeLP's terms are constants and variables",
            item.position,
        )
    if type(v) is Expr:
        raise ProgramError(
            f"an argument of a literal cannot be an arithmetic expression: {v}",
            item.position,
            hint="compute it first with is: N1 is N + 1, p(N1)",
        )
    return v


def _check_head(lit: Literal, pos: Position) -> None:
    if lit.predicate in BUILTIN_PREDICATES and lit.arity == BUILTIN_PREDICATES[lit.predicate]:
        raise ProgramError(
            f"the built-in {lit.predicate}/{lit.arity} cannot be the head of a rule or a fact",
            pos,
            hint="built-ins are truths of the language; they may only appear in rule bodies",
        )


def _body_item(item: _Located):
    v = item.value
    if isinstance(v, (Builtin, Naf)):
        return v
    assert isinstance(v, Literal)
    if v.predicate in BUILTIN_PREDICATES:
        arity = BUILTIN_PREDICATES[v.predicate]
        if v.arity != arity:
            raise ProgramError(
                f"the built-in {v.predicate} takes {arity} arguments, not {v.arity}",
                item.position,
                hint=f"write {v.predicate}(X, Y)",
            )
        if v.negated:
            raise ProgramError(
                f"a built-in cannot be negated: ~{v.atom_text()}",
                item.position,
                hint="use X = Y instead of ~diff(X, Y)",
            )
        return Builtin(BuiltinOp.DIFF, v.args[0], v.args[1])
    return v


def parse_statements(text: str, source: str = "<string>", tick: Callable[[], None] | None = None) -> list[Statement]:
    """Parse a whole program text into statements (rules, priorities, includes).  ``tick`` is called as
    the clauses are built (the time and memory budgets of `delp.program.Program.from_files`).  Plain
    statements are read by `delp.plain` and the rest by the parser (the same statements as the parser
    alone)."""
    return _run(text, source, "start", tick)


def parse_query(text: str, source: str = "<query>") -> tuple[Literal, Position]:
    """Parse one query literal (``choose(box1)``, ``?- ~p(a).``)."""
    if not text.strip():
        raise DelpSyntaxError("empty query", Position(source, 1, 1), text, ["a literal"], "write e.g. choose(box1)")
    return _query(text, source)


def _query(text: str, source: str, fast: bool = True) -> tuple[Literal, Position]:
    """A plain query by `delp.plain` (unless ``fast`` is false), any other by the parser."""
    got = _plain.query(text, source, BUILTIN_PREDICATES) if fast else None
    if got is None:
        located = _run(text, source, "query")
        got = (located.value, located.position)
    lit, position = got
    if isinstance(lit, Literal) and lit.predicate in BUILTIN_PREDICATES and lit.arity != BUILTIN_PREDICATES[lit.predicate]:
        raise ProgramError(f"the built-in {lit.predicate} takes 2 arguments, not {lit.arity}", position)
    return lit, position


def _run(text: str, source: str, start: str, tick: Callable[[], None] | None = None, fast: bool = True):
    """Parse ``text`` from ``start``; a program's plain statements by `delp.plain` unless ``fast`` is
    false (the parser alone: what tests/test_plain.py compares with)."""
    with _LOCK:
        facts: list = []
        rest = text
        names: dict[str, Const] = {}
        if start == "start" and fast:
            facts, left = _plain.split(text, source, names, BUILTIN_PREDICATES, tick, Include)
            if left is None:  # plain statements only: the parser is not even loaded
                return facts
            rest = left
        lark, build = _parser()
        build.source = source
        build.anonymous = 0
        build.tick = tick
        build.clauses = 0
        build._names = names  # one `Const` per symbol in the whole text
        try:
            got = lark.parse(rest, start=start)
        except _RT.UnexpectedInput as e:
            raise _syntax_error(e, rest, source, start, text) from None
        except _RT.VisitError as e:  # an error raised by the transformer (a program error, a budget)
            if isinstance(e.orig_exc, DelpError):
                raise e.orig_exc from None
            raise
        finally:
            build.tick = None
            build._names = {}  # shared within one text only
        return _merge(facts, got) if facts else got


def _merge(facts: list[Statement], statements: list[Statement]) -> list[Statement]:
    """The statements read by `delp.plain` and the parser's, in source order (each list is)."""
    out: list[Statement] = []
    i = 0
    n = len(facts)
    for st in statements:
        p = st.position
        assert p is not None
        while i < n:
            q = facts[i].position
            assert q is not None
            if (q.line, q.column) > (p.line, p.column):
                break
            out.append(facts[i])
            i += 1
        out.append(st)
    out.extend(facts[i:])
    return out


_NOT_BEFORE = re.compile(r"\bnot[ \t\r\n\f]+\Z")  # the word `not` just before a token (`not not L`)

_NOT_TRUE_BEFORE = re.compile(r"\bnot[ \t\r\n\f]+true[ \t\r\n\f]*\Z")  # `not true`

_KINDS = {"NAME": "name", "VAR": "variable", "INT": "integer", "STRING": "string", "AT_LABEL": "label"}


def _describe(tok: Token | None) -> str:
    if tok is None or tok.type == "$END":
        return "end of input"
    kind = _KINDS.get(tok.type)
    return f"{kind} {str(tok)!r}" if kind else repr(str(tok))


def _syntax_error(
    e: UnexpectedInput, text: str, source: str, start: str, shown: str | None = None
) -> DelpSyntaxError:
    """The error for lark's ``e`` on ``text`` (what the parser read); ``shown``, the source text whose line
    the error displays, if other than ``text`` (the parser reads a program's statements other than its
    plain statements at their lines and columns: `delp.plain`)."""
    lines = (text if shown is None else shown).split("\n")
    line: int | None = getattr(e, "line", None)
    column: int | None = getattr(e, "column", None)
    at_end = isinstance(e, _RT.UnexpectedEOF) or (isinstance(e, _RT.UnexpectedToken) and e.token.type == "$END")
    if at_end or not isinstance(line, int) or line < 1:
        # end of input: point just after the last non-blank character
        stripped = text.rstrip()
        line = stripped.count("\n") + 1
        column = len(stripped.split("\n")[-1]) + 1
    line_text = lines[line - 1] if 0 < line <= len(lines) else ""
    pos = Position(source, line, column or 1)
    expected: list[str] = []
    exp_set = getattr(e, "expected", None) or getattr(e, "allowed", None) or set()
    expected = sorted({_TOKEN_NAMES.get(x, x) for x in exp_set})
    hint = None
    if isinstance(e, _RT.UnexpectedCharacters):
        at: int | None = getattr(e, "pos_in_stream", None)  # lark declares it `= None`: no narrower type to check
        ch = text[at] if at is not None and at < len(text) else ""
        msg = f"unexpected character {ch!r}"
        if ch == "-":
            hint = "a defeasible rule is written 'head -< body.'; a strict rule 'head <- body.'"
        elif ch == ">":
            hint = "priorities are written '@r1 > @r2.' between rule labels"
        elif ch == "'":
            hint = "quote constants with double quotes: \"New York\""
        elif ch == "@":
            hint = "a label is '@' followed by letters, digits or '_', e.g. @r1 or @36"
        elif ch.isupper() is False and ch.isalpha():
            hint = "names start with a lowercase letter, variables with an uppercase letter or '_'"
    elif isinstance(e, _RT.UnexpectedToken):
        tok = e.token
        msg = f"unexpected {_describe(tok)}"
        names = set(exp_set)
        if tok.type == "$END":
            msg = "unexpected end of input"
            if "RPAR" in names:
                hint = "is a ')' missing?"
            elif "DOT" in names and start == "start":
                hint = "is the '.' missing at the end of the last clause?"
        elif "DOT" in names and tok.line is not None and tok.line > _prev_line(e):
            hint = "is the '.' missing at the end of the previous clause?"
        elif "DOT" in names and tok.type in ("NAME", "VAR", "NEG"):
            hint = "is a ',' or a '.' missing?"
        elif tok.type == "GT" and start == "start":
            hint = "priorities are written '@r1 > @r2.' between rule labels"
        elif tok.type == "VAR" and "NAME" in names:
            hint = "a predicate name starts with a lowercase letter"
        elif tok.type in ("INT", "STRING") and "NAME" in names:
            hint = "a literal starts with a predicate name"
        elif "RPAR" in names and tok.type in ("DOT", "STRICT_ARROW", "DEF_ARROW", "NEG", "LPAR"):
            hint = "is a ')' missing?"
        elif tok.type == "DOT" and start == "start":
            hint = "a rule body cannot be empty: write 'true' for a presumption ('p -< true.')"
        start_pos = getattr(tok, "start_pos", None)
        before = _NOT_BEFORE.search(text, 0, start_pos) if isinstance(start_pos, int) else None
        true_before = _NOT_TRUE_BEFORE.search(text, 0, start_pos) if isinstance(start_pos, int) else None
        if true_before is not None or (tok.type == "VAR" and before is not None):
            at = (true_before or before).start()  # type: ignore[union-attr]
            line_no = text.count("\n", 0, at) + 1
            col = at - (text.rfind("\n", 0, at) + 1) + 1
            what = "'true'" if true_before is not None else f"the variable {tok}"
            return DelpSyntaxError(
                f"default negation applies to a literal, not to {what}", Position(source, line_no, col),
                lines[line_no - 1], [], "write not L with L a literal: h -< b(X), not ab(X).",
            )
        if tok.type in ("NAME", "NEG", "TRUE", "NOT") and before is not None:
            # `not` where default negation is not allowed (the lexer read it as a name)
            expected = []
            if _NOT_BEFORE.search(text, 0, before.start()):
                msg = "'not not L' is not allowed: default negation applies to a literal"
                hint = "write L, or not L (default negation cannot be nested; ~L is strong negation)"
                before = _NOT_BEFORE.search(text, 0, before.start())
            elif start == "query":
                msg = "a query cannot be default-negated: 'not' before a query"
                hint = "ask the literal itself: 'not L' holds where L is not warranted (answer NO or UNDECIDED)"
            else:
                msg = "default negation cannot be a fact or the head of a rule"
                hint = "'not L' may appear only in the body of a defeasible rule: h -< b, not L."
            assert before is not None
            at = before.start()
            line_no = text.count("\n", 0, at) + 1
            col = at - (text.rfind("\n", 0, at) + 1) + 1
            return DelpSyntaxError(msg, Position(source, line_no, col), lines[line_no - 1], expected, hint)
        if tok.type != "$END" and tok.line is not None:
            pos = Position(source, tok.line, tok.column)
            line_text = lines[tok.line - 1] if 0 < tok.line <= len(lines) else ""
            if hint and "previous clause" in hint:
                pass
    elif isinstance(e, _RT.UnexpectedEOF):
        msg = "unexpected end of input"
        if start == "start":
            hint = "is the '.' missing at the end of the last clause?"
    else:  # pragma: no cover - lark's hierarchy is closed
        msg = str(e).splitlines()[0]
    return DelpSyntaxError(msg, pos, line_text, expected, hint)


def _prev_line(e: UnexpectedToken) -> int:
    """Line of the last token the parser accepted before the failure (best effort)."""
    state = getattr(e, "state", None)
    try:
        stack = state.value_stack  # type: ignore[union-attr]
        for item in reversed(stack):
            if isinstance(item, _RT.Token) and item.line is not None:
                return item.end_line or item.line
            meta = getattr(item, "meta", None)
            if meta is not None and not getattr(meta, "empty", True):
                return meta.end_line
    except Exception:
        pass
    return e.token.line or 0
