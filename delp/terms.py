"""Terms, literals and rules: the immutable, hashable vocabulary of a DeLP program.

A program is built from these immutable, hashable values.  Schematic (non-ground) and ground objects
share the same classes; `Literal.is_ground` tells them apart.

The hot ones (`Position`, `Var`, `Const`, `Literal`, `Rule`) are plain slotted classes whose attributes
are `Final`, set once in ``__init__``, rather than frozen dataclasses: compiled by mypyc they are native
classes whose attributes are read-only at run time (assigning one raises `AttributeError`), built by
direct stores — a frozen dataclass's generated ``__init__`` and ``__eq__`` stay interpreted Python
under mypyc, about ten times slower (docs/performance.md).  In the pure Python build the type checker
(mypy, part of the test suite) enforces `Final`; assignment is not refused at run time there.  Printing (`str`) gives the canonical source form
that the parser reads back: ``Program.from_text(str(p)) == p``.
"""

from __future__ import annotations

import re
from enum import Enum
from typing import Final, Union, final

_BARE_CONST = re.compile(r"[a-z][A-Za-z0-9_]*\Z")


@final
class Position:
    """Where a piece of source text starts (1-based line and column)."""

    __slots__ = ("source", "line", "column")

    def __init__(self, source: str, line: int, column: int) -> None:
        self.source: Final = source
        self.line: Final = line
        self.column: Final = column

    def __eq__(self, other: object) -> bool:
        if type(other) is not Position:
            return NotImplemented
        return self.line == other.line and self.column == other.column and self.source == other.source

    def __hash__(self) -> int:
        return hash((self.source, self.line, self.column))

    def __repr__(self) -> str:
        return f"Position(source={self.source!r}, line={self.line!r}, column={self.column!r})"

    def __reduce__(self) -> tuple:
        return (Position, (self.source, self.line, self.column))

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.column}"


ANONYMOUS = "_#"  # the name prefix of the anonymous variables `_` (numbered per statement: `_#1`, `_#2`, ...)


@final
class Var:
    """A logic variable (`X`, `_Y`).  Variables are local to one rule.  Each `_` of a rule is a variable
    of its own, named ``_#1``, ``_#2``, ... in order (a name no one can write) and printed ``_``."""

    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name: Final = name

    def __hash__(self) -> int:  # the name's hash is cached by Python: cheap in grounding's hot loops
        return hash(self.name)

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Var:
            return NotImplemented
        return self.name == other.name

    def __lt__(self, other: "Var") -> bool:  # variables are ordered by name
        if type(other) is not Var:
            return NotImplemented
        return self.name < other.name

    def __le__(self, other: "Var") -> bool:
        if type(other) is not Var:
            return NotImplemented
        return self.name <= other.name

    def __gt__(self, other: "Var") -> bool:
        if type(other) is not Var:
            return NotImplemented
        return self.name > other.name

    def __ge__(self, other: "Var") -> bool:
        if type(other) is not Var:
            return NotImplemented
        return self.name >= other.name

    def __repr__(self) -> str:
        return f"Var(name={self.name!r})"

    def __reduce__(self) -> tuple:
        return (Var, (self.name,))

    def __str__(self) -> str:
        return "_" if self.name.startswith(ANONYMOUS) else self.name

    @property
    def anonymous(self) -> bool:
        return self.name.startswith(ANONYMOUS)


@final
class Const:
    """A constant: a symbol (``box1``, ``"New York"``) or an integer.

    Symbols and integers never compare equal: ``Const("1") != Const(1)``.
    """

    __slots__ = ("value",)

    def __init__(self, value: Union[str, int]) -> None:
        self.value: Final = value

    def __repr__(self) -> str:
        return f"Const(value={self.value!r})"

    def __reduce__(self) -> tuple:
        return (Const, (self.value,))

    def __hash__(self) -> int:
        return hash(self.value)

    def __eq__(self, other: object) -> bool:  # hot in grounding: faster than the generated tuple comparison
        if self is other:
            return True
        if type(other) is not Const:
            return NotImplemented
        v, w = self.value, other.value
        return v == w and type(v) is type(w)

    def __str__(self) -> str:
        v = self.value
        if isinstance(v, int):
            return str(v)
        if _BARE_CONST.match(v):
            return v
        escaped = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'

    def sort_key(self) -> tuple[int, Union[str, int]]:
        return (0, self.value) if isinstance(self.value, int) else (1, self.value)


Term = Union[Var, Const]


@final
class Literal:
    """An atom ``pred(t1, ..., tn)`` or its strong negation ``~pred(...)``."""

    __slots__ = ("predicate", "args", "negated", "_hash")

    def __init__(self, predicate: str, args: tuple[Term, ...] = (), negated: bool = False) -> None:
        self.predicate: Final = predicate
        self.args: Final = args
        self.negated: Final = negated
        # a key of many dicts: hashed once; two bits shorter than a hash, so that the compiled build keeps it
        # unboxed (a native int holds 63 bits): a boxed one is an int object of 32 bytes per literal
        self._hash: Final = hash((predicate, args, negated)) >> 2

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Literal:
            return NotImplemented
        return (
            self._hash == other._hash
            and self.negated == other.negated
            and self.predicate == other.predicate
            and self.args == other.args
        )

    def __repr__(self) -> str:
        return f"Literal(predicate={self.predicate!r}, args={self.args!r}, negated={self.negated!r})"

    def __reduce__(self) -> tuple:
        return (Literal, (self.predicate, self.args, self.negated))

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def signature(self) -> tuple[str, int]:
        return (self.predicate, len(self.args))

    @property
    def is_ground(self) -> bool:
        return all(type(a) is Const for a in self.args)

    def values(self) -> tuple[Union[str, int], ...]:
        """The values of a ground literal's constants, in order."""
        return tuple([a.value for a in self.args])  # type: ignore[union-attr]  # ground: constants only

    def complement(self) -> "Literal":
        return Literal(self.predicate, self.args, not self.negated)

    def variables(self) -> tuple[Var, ...]:
        seen: dict[Var, None] = {}
        for a in self.args:
            if type(a) is Var:
                seen.setdefault(a, None)
        return tuple(seen)

    def substitute(self, binding: dict[Var, Const]) -> "Literal":
        get = binding.get
        return Literal(self.predicate, tuple([get(a, a) if type(a) is Var else a for a in self.args]), self.negated)

    def atom_text(self) -> str:
        if not self.args:
            return self.predicate
        return f"{self.predicate}({', '.join(str(a) for a in self.args)})"

    def __str__(self) -> str:
        return ("~" if self.negated else "") + self.atom_text()

    def sort_key(self) -> tuple:
        return (self.predicate, len(self.args), tuple(_term_key(a) for a in self.args), self.negated)


def _term_key(t: Term) -> tuple:
    if type(t) is Var:
        return (2, t.name)
    return t.sort_key()


class BuiltinOp(str, Enum):
    """The built-in relations.  They are truths of the language, not facts (see docs/semantics.md)."""

    DIFF = "diff"
    EQ = "="
    NE = "!="
    LT = "<"
    LE = "=<"
    GT = ">"
    GE = ">="
    IS = "is"  # X is Expr: the only built-in that binds a variable
    AEQ = "=:="  # equal values of two integer expressions
    ANE = "=\\="  # different values of two integer expressions


_INFIX = {
    BuiltinOp.EQ, BuiltinOp.NE, BuiltinOp.LT, BuiltinOp.LE, BuiltinOp.GT, BuiltinOp.GE,
    BuiltinOp.IS, BuiltinOp.AEQ, BuiltinOp.ANE,
}
# the comparisons that read their operands as integer expressions (type errors raise) even when both
# are plain terms; `<` and the others do so only when an operand has an operator
ARITH_OPS = frozenset({BuiltinOp.IS, BuiltinOp.AEQ, BuiltinOp.ANE})
ORDER_OPS = frozenset({BuiltinOp.LT, BuiltinOp.LE, BuiltinOp.GT, BuiltinOp.GE})

# Arithmetic functions: name -> (arity, precedence, infix).  Precedences as in Prolog (yfx for the
# binary operators; unary minus fy 200); functions and leaves have precedence 0.
FUNCTIONS = {
    "+": (2, 500, True),
    "-": (2, 500, True),
    "*": (2, 400, True),
    "//": (2, 400, True),
    "mod": (2, 400, True),
    "neg": (1, 200, False),  # unary minus, printed -E
    "abs": (1, 0, False),
    "min": (2, 0, False),
    "max": (2, 0, False),
}


@final
class Expr:
    """An integer expression with an operator: ``N + 1``, ``abs(X - Y)``, ``-(X)``.  Its leaves are
    terms (a variable, an integer; any other constant is a type error when it is evaluated).  Only the
    arithmetic built-ins hold expressions; printing gives the source form the parser reads back."""

    __slots__ = ("op", "args")

    def __init__(self, op: str, args: tuple["Term | Expr", ...]) -> None:
        self.op: Final = op
        self.args: Final = args

    def __eq__(self, other: object) -> bool:
        if type(other) is not Expr:
            return NotImplemented
        return self.op == other.op and self.args == other.args

    def __hash__(self) -> int:
        return hash((self.op, self.args))

    def __repr__(self) -> str:
        return f"Expr(op={self.op!r}, args={self.args!r})"

    def __reduce__(self) -> tuple:
        return (Expr, (self.op, self.args))

    def variables(self) -> tuple[Var, ...]:
        out: dict[Var, None] = {}
        for t in self.leaves():
            if type(t) is Var:
                out.setdefault(t, None)
        return tuple(out)

    def leaves(self) -> tuple[Term, ...]:
        out: list = []
        todo: list = [self]
        while todo:  # iterative, left to right
            e = todo.pop()
            if type(e) is Expr:
                todo.extend(reversed(e.args))
            else:
                out.append(e)
        return tuple(out)

    def substitute(self, binding: dict) -> "Expr":
        return Expr(
            self.op,
            tuple(a.substitute(binding) if type(a) is Expr else binding.get(a, a) if type(a) is Var else a for a in self.args),
        )

    @property
    def precedence(self) -> int:
        return FUNCTIONS[self.op][1]

    def __str__(self) -> str:
        op, args = self.op, self.args
        _arity, prec, infix = FUNCTIONS[op]
        if infix:
            left, right = args
            return f"{_operand(left, prec)} {op} {_operand(right, prec - 1)}"
        if op == "neg":
            a = args[0]
            # `-1` would read back as the integer -1, `-X` as neg(X): a constant or an operator in parentheses
            return f"-{a}" if type(a) is Var else f"-({a})"
        return f"{op}({', '.join(str(a) for a in args)})"


def _operand(t: "Term | Expr", limit: int) -> str:
    """An operand printed for an operator position that takes precedence up to ``limit``."""
    if type(t) is Expr and t.precedence > limit:
        return f"({t})"
    if type(t) is Const and isinstance(t.value, int) and t.value < 0 and limit < 500:
        return f"({t})"  # X - (-1): clearer, and reads back the same
    return str(t)


Operand = Union[Var, Const, Expr]


@final
class Builtin:
    """A built-in condition in a rule body, e.g. ``diff(X, Y)`` or ``N < 3``."""

    __slots__ = ("op", "left", "right")

    def __init__(self, op: BuiltinOp, left: "Term | Expr", right: "Term | Expr") -> None:
        self.op: Final = op
        self.left: Final = left
        self.right: Final = right

    def __eq__(self, other: object) -> bool:
        if type(other) is not Builtin:
            return NotImplemented
        return self.op == other.op and self.left == other.left and self.right == other.right

    def __hash__(self) -> int:
        return hash((self.op, self.left, self.right))

    def __repr__(self) -> str:
        return f"Builtin(op={self.op!r}, left={self.left!r}, right={self.right!r})"

    def __reduce__(self) -> tuple:
        return (Builtin, (self.op, self.left, self.right))

    @property
    def is_ground(self) -> bool:
        return not self.variables()

    @property
    def arithmetic(self) -> bool:
        """Does it read its operands as integer expressions (``is``, ``=:=``, ``=\\=``, or an operand
        with an operator)?  Then a non-integer is a type error; plain ``N < 3`` is a comparison of terms."""
        return self.op in ARITH_OPS or type(self.left) is Expr or type(self.right) is Expr

    def terms(self) -> tuple[Term, ...]:
        """Its leaf terms (variables and constants, inside expressions too), left to right."""
        out: list = []
        for t in (self.left, self.right):
            if type(t) is Expr:
                out.extend(t.leaves())
            else:
                out.append(t)
        return tuple(out)

    def variables(self) -> tuple[Var, ...]:
        out: dict[Var, None] = {}
        for t in (self.left, self.right):
            if type(t) is Var:
                out.setdefault(t, None)
            elif type(t) is Expr:
                for v in t.variables():
                    out.setdefault(v, None)
        return tuple(out)

    def substitute(self, binding: dict[Var, Const]) -> "Builtin":
        def s(t):
            if type(t) is Var:
                return binding.get(t, t)
            if type(t) is Expr:
                return t.substitute(binding)
            return t

        return Builtin(self.op, s(self.left), s(self.right))

    def __str__(self) -> str:
        if self.op in _INFIX:
            return f"{self.left} {self.op.value} {self.right}"
        return f"{self.op.value}({self.left}, {self.right})"


@final
class Naf:
    """A default-negated literal ``not L`` (García & Simari 2004, extended defeasible rules): an
    *assumption* of the rule, in the bodies of defeasible rules only.  It is not a derived literal: a rule
    fires from its positive body; ``not L`` is the condition that no argument for L prevails (an argument
    for L attacks the assumption: docs/semantics.md, *Default negation*)."""

    __slots__ = ("literal",)

    def __init__(self, literal: Literal) -> None:
        self.literal: Final = literal

    def __eq__(self, other: object) -> bool:
        if type(other) is not Naf:
            return NotImplemented
        return self.literal == other.literal

    def __hash__(self) -> int:
        return hash((self.literal,))

    def __repr__(self) -> str:
        return f"Naf(literal={self.literal!r})"

    def __reduce__(self) -> tuple:
        return (Naf, (self.literal,))

    def variables(self) -> tuple[Var, ...]:
        return self.literal.variables()

    def terms(self) -> tuple[Term, ...]:
        return self.literal.args

    @property
    def is_ground(self) -> bool:
        return self.literal.is_ground

    def substitute(self, binding: dict[Var, Const]) -> "Naf":
        return Naf(self.literal.substitute(binding))

    def __str__(self) -> str:
        return f"not {self.literal}"


BodyItem = Union[Literal, Builtin, Naf]


class RuleKind(str, Enum):
    FACT = "fact"
    STRICT = "strict"
    DEFEASIBLE = "defeasible"


@final
class Rule:
    """A fact, strict rule or defeasible rule (a presumption is a defeasible rule with empty body).

    ``label`` is the user's name for the rule (``@36``), ``position`` where it was written; the position
    takes no part in equality or hashing, so that a program equals its re-parse from any file.
    """

    # the position is kept as its parts, not as a `Position` (made when asked): a knowledge base of 100,000
    # facts holds as many rules, and a position object would be 64 bytes more for each
    __slots__ = ("head", "body", "kind", "label", "_source", "_line", "_column")

    def __init__(
        self,
        head: Literal,
        body: tuple[BodyItem, ...] = (),
        kind: RuleKind = RuleKind.FACT,
        label: str | None = None,
        position: Position | None = None,
    ) -> None:
        self.head: Final = head
        self.body: Final = body
        self.kind: Final = kind
        self.label: Final = label
        self._source: Final[str | None] = None if position is None else position.source
        self._line: Final[int] = 0 if position is None else position.line
        self._column: Final[int] = 0 if position is None else position.column

    @property
    def position(self) -> Position | None:
        """Where the rule was written (None for a rule made by a program, not read)."""
        source = self._source
        return None if source is None else Position(source, self._line, self._column)

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Rule:
            return NotImplemented
        return (
            self.head == other.head and self.kind is other.kind and self.body == other.body
            and self.label == other.label
        )

    def __hash__(self) -> int:
        return hash((self.head, self.body, self.kind, self.label))

    def __repr__(self) -> str:
        return (
            f"Rule(head={self.head!r}, body={self.body!r}, kind={self.kind!r}, label={self.label!r}, "
            f"position={self.position!r})"
        )

    def __reduce__(self) -> tuple:
        return (Rule, (self.head, self.body, self.kind, self.label, self.position))

    @property
    def is_defeasible(self) -> bool:
        return self.kind is RuleKind.DEFEASIBLE

    def literals(self) -> tuple[Literal, ...]:
        return tuple(b for b in self.body if type(b) is Literal)

    def builtins(self) -> tuple[Builtin, ...]:
        return tuple(b for b in self.body if type(b) is Builtin)

    def assumptions(self) -> tuple[Literal, ...]:
        """The literals L of the body's ``not L`` (default negation), in order."""
        return tuple(b.literal for b in self.body if type(b) is Naf)

    def variables(self) -> tuple[Var, ...]:
        out: dict[Var, None] = {}
        for v in self.head.variables():
            out.setdefault(v, None)
        for b in self.body:
            for v in b.variables():
                out.setdefault(v, None)
        return tuple(out)

    def singletons(self) -> tuple[Var, ...]:
        """The named variables that occur once in the rule (neither `_` nor a name starting with `_`):
        usually a typing mistake, as SWI-Prolog warns."""
        count: dict[Var, int] = {}
        for part in (self.head, *self.body):
            terms = part.args if type(part) is Literal else part.terms()  # type: ignore[union-attr]
            for t in terms:
                if type(t) is Var:
                    count[t] = count.get(t, 0) + 1
        return tuple(v for v, n in count.items() if n == 1 and not v.name.startswith("_"))

    def text(self) -> str:
        """The rule without label or final dot: ``head -< b1, b2``."""
        if self.kind is RuleKind.FACT:
            return str(self.head)
        arrow = "-<" if self.kind is RuleKind.DEFEASIBLE else "<-"
        body = ", ".join(str(b) for b in self.body) if self.body else "true"
        return f"{self.head} {arrow} {body}"

    def __str__(self) -> str:
        prefix = f"@{self.label} " if self.label is not None else ""
        return f"{prefix}{self.text()}."


class Priority:
    """A declaration ``@r1 > @r2.``: defeasible rules labelled r1 beat those labelled r2."""

    __slots__ = ("higher", "lower", "position")

    def __init__(self, higher: str, lower: str, position: Position | None = None) -> None:
        self.higher: Final = higher
        self.lower: Final = lower
        self.position: Final = position

    def __eq__(self, other: object) -> bool:
        if type(other) is not Priority:
            return NotImplemented
        return self.higher == other.higher and self.lower == other.lower

    def __hash__(self) -> int:
        return hash((self.higher, self.lower))

    def __repr__(self) -> str:
        return f"Priority(higher={self.higher!r}, lower={self.lower!r}, position={self.position!r})"

    def __reduce__(self) -> tuple:
        return (Priority, (self.higher, self.lower, self.position))

    def __str__(self) -> str:
        return f"@{self.higher} > @{self.lower}."


def format_label(label: str) -> str:
    return f"({label})" if label.isdigit() else f"[{label}]"
