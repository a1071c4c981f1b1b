"""delp.terms: immutable literals and rules, and their canonical text."""

from delp.terms import Builtin, BuiltinOp, Const, Literal, Rule, RuleKind, Var


def test_literals_are_hashable_values():
    a = Literal("near", (Const("box1"), Const("khep1")))
    b = Literal("near", (Const("box1"), Const("khep1")))
    assert a == b and hash(a) == hash(b)
    assert a.complement() == Literal("near", a.args, True)
    assert a.complement().complement() == a


def test_literal_text():
    assert str(Literal("near", (Const("box1"), Const("khep1")), True)) == "~near(box1, khep1)"
    assert str(Literal("p")) == "p"
    # constants that are not bare lowercase names are quoted, so the text parses back
    assert str(Const("New York")) == '"New York"'
    assert str(Const('a"b')) == '"a\\"b"'
    assert str(Const(-3)) == "-3"


def test_symbols_and_integers_differ():
    assert Const("1") != Const(1)


def test_ground_and_variables():
    lit = Literal("p", (Var("X"), Const("a"), Var("X")))
    assert not lit.is_ground
    assert lit.variables() == (Var("X"),)
    assert lit.substitute({Var("X"): Const("b")}) == Literal("p", (Const("b"), Const("a"), Const("b")))


def test_rule_text_and_equality_ignores_position():
    from delp.terms import Position

    head = Literal("pref", (Var("X"), Var("Y")))
    body = (Literal("smaller", (Var("X"), Var("Y"))),)
    r1 = Rule(head, body, RuleKind.DEFEASIBLE, "36", Position("a", 1, 1))
    r2 = Rule(head, body, RuleKind.DEFEASIBLE, "36", Position("b", 9, 9))
    assert r1 == r2
    assert str(r1) == "@36 pref(X, Y) -< smaller(X, Y)."
    assert Rule(Literal("n"), (), RuleKind.DEFEASIBLE).text() == "n -< true"
    assert str(Builtin(BuiltinOp.DIFF, Var("X"), Var("Y"))) == "diff(X, Y)"
    assert str(Builtin(BuiltinOp.LE, Var("N"), Const(3))) == "N =< 3"


# --- the values as values: equality, hashing, pickling, immutability ------------------------------------

import pickle  # noqa: E402

import pytest  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from delp.build import engine_build  # noqa: E402
from delp.terms import Expr, Naf, Position, Priority  # noqa: E402

_consts = st.one_of(st.integers(-5, 5), st.sampled_from(["a", "b", "New York"])).map(Const)
_vars = st.sampled_from(["X", "Y", "_#1"]).map(Var)
_literals = st.builds(
    Literal, st.sampled_from(["p", "q"]), st.lists(st.one_of(_consts, _vars), max_size=3).map(tuple), st.booleans()
)


def _samples():
    x, a = Var("X"), Const("a")
    lit = Literal("p", (x, a), True)
    pos = Position("f.delp", 3, 7)
    return [
        pos, x, a, Const(7), lit,
        Expr("+", (x, Const(1))), Builtin(BuiltinOp.IS, Var("N"), Expr("+", (x, Const(1)))), Naf(lit),
        Rule(lit, (Literal("q", (x,)), Naf(Literal("r", (x,)))), RuleKind.DEFEASIBLE, "r1", pos),
        Priority("r1", "r2", pos),
    ]


@pytest.mark.parametrize("value", _samples(), ids=lambda v: type(v).__name__)
def test_every_value_pickles_to_an_equal_value(value):
    # worker processes (the server's, the arena study's) send literals, rules and positions pickled
    back = pickle.loads(pickle.dumps(value))
    assert type(back) is type(value) and back == value and hash(back) == hash(value)
    assert repr(back) == repr(value)
    if isinstance(value, (Rule, Priority)):
        assert back.position == value.position  # kept, though it takes no part in equality


@given(_literals, _literals)
def test_literal_equality_is_structural_and_agrees_with_hashing(a, b):
    same = (a.predicate, a.args, a.negated) == (b.predicate, b.args, b.negated)
    assert (a == b) is same
    if same:
        assert hash(a) == hash(b)
    assert a.complement() != a and a.complement().complement() == a


def test_values_of_different_classes_are_never_equal():
    # Const("X") and Var("X") print alike in no program, and must not unify as dict keys
    assert Const("X") != Var("X") and Var("X") != Const("X")
    assert Literal("p") != Rule(Literal("p"))
    assert Priority("a", "b", Position("f", 1, 1)) == Priority("a", "b", None)  # the position is not compared


def test_variables_are_ordered_by_name():
    assert sorted([Var("Y"), Var("X"), Var("_#1")]) == [Var("X"), Var("Y"), Var("_#1")]
    assert Var("X") <= Var("X") < Var("Y") and Var("Y") >= Var("X") > Var("A")


_FIRST_ATTRIBUTE = {
    "Position": "source", "Var": "name", "Const": "value", "Literal": "predicate", "Expr": "op", "Builtin": "op",
    "Naf": "literal", "Rule": "head", "Priority": "higher",
}


@pytest.mark.parametrize("value", _samples(), ids=lambda v: type(v).__name__)
def test_values_take_no_new_attributes_and_compiled_ones_no_reassignment(value):
    # slotted in both builds: no attribute can be added
    with pytest.raises(AttributeError):
        value.color = "red"
    name = _FIRST_ATTRIBUTE[type(value).__name__]
    if engine_build() == "compiled":  # mypyc makes the `Final` attributes read-only
        with pytest.raises(AttributeError):
            setattr(value, name, None)
    # (the pure Python build leaves `Final` to the type checker: the next test)


def test_a_type_checker_refuses_assignment_to_a_value(tmp_path, monkeypatch):
    # the attributes are `Final`: mypy rejects a client that assigns one (in either build)
    from pathlib import Path

    from mypy import api

    import delp

    root = Path(delp.__file__).resolve().parent.parent
    if root.name not in ("site-packages", "dist-packages"):
        monkeypatch.setenv("MYPYPATH", str(root))
    client = tmp_path / "client.py"
    client.write_text(
        "from delp import Literal, Rule, GroundRule, Reasoner, Program\n"
        "lit = Literal('p')\n"
        "lit.predicate = 'q'\n"
        "rule = Rule(lit)\n"
        "rule.head = lit\n"
        "gr = Reasoner(Program.from_text('p.')).gp.rules[0]\n"
        "gr.head = 3\n"
    )
    monkeypatch.chdir(tmp_path)
    out, err, status = api.run(["--follow-imports=silent", "--cache-dir", str(tmp_path / "cache"), str(client)])
    assert status == 1, out + err
    assert out.count("Cannot assign to final attribute") == 3, out
