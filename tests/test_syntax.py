"""delp.syntax: the grammar, its aliases, positions, and error messages."""

import sys

import pytest

from delp import DelpError, DelpSyntaxError, Program, ProgramError
from delp.syntax import parse_query, parse_statements
from delp.terms import Builtin, BuiltinOp, Literal, Priority, RuleKind, Var


def rules(text):
    return [s for s in parse_statements(text, "t.delp")]


def test_all_rule_forms():
    st = rules(
        """
        box(box1).  ~near(box1, khep1).  a <- true.
        h <- b1, b2.   h2 ← b1.   h3 :- b1.
        d -< b.   d2 –≺ b.   d3 -≺ b.
        pres -< true.
        """
    )
    kinds = [s.kind for s in st]
    assert kinds == [RuleKind.FACT] * 3 + [RuleKind.STRICT] * 3 + [RuleKind.DEFEASIBLE] * 4
    assert str(st[1]) == "~near(box1, khep1)."
    assert str(st[2]) == "a."  # LIDIA's `a <- true.` is a fact
    assert st[-1].body == () and st[-1].kind is RuleKind.DEFEASIBLE  # a presumption


def test_negation_spellings():
    for neg in ("~", "∼", "¬"):
        (r,) = rules(f"{neg}p(a).")
        assert r.head.negated


def test_terms_and_comments():
    (r,) = rules('% comment\n/* block\ncomment */ p(X, _y, abc, 42, -7, "New York").')
    assert [str(t) for t in r.head.args] == ["X", "_y", "abc", "42", "-7", '"New York"']


def test_labels_and_priorities():
    st = rules("@r1 f(X) -< b(X).\n(36) g -< true.\n@r1 > @36.")
    assert st[0].label == "r1" and st[1].label == "36"
    assert st[2] == Priority("r1", "36")


def test_builtins_in_bodies():
    (r,) = rules("p(X) -< q(X, Y), diff(X, Y), X != Y, X = Y, N < 3, N =< 3, N > 3, N >= 3.")
    ops = [b.op for b in r.body if isinstance(b, Builtin)]
    assert ops == [BuiltinOp.DIFF, BuiltinOp.NE, BuiltinOp.EQ, BuiltinOp.LT, BuiltinOp.LE, BuiltinOp.GT, BuiltinOp.GE]


def test_positions_are_kept():
    st = rules("a.\n\n   @x b -< a.")
    assert (st[1].position.line, st[1].position.column) == (3, 4)


def test_query_error_at_the_end_points_there_and_asks_for_the_parenthesis():
    # a query needs no '.', so the hint is about the unclosed '(' only
    with pytest.raises(DelpSyntaxError) as e:
        parse_query("choose(box1")
    msg = str(e.value)
    assert msg.startswith("<query>:1:12: error: unexpected end of input")
    assert "is a ')' missing?" in msg and "'.' missing" not in msg


def test_query_forms():
    for text in ("choose(box1)", "?- choose(box1).", "choose(box1)."):
        lit, _ = parse_query(text)
        assert str(lit) == "choose(box1)"


@pytest.mark.parametrize(
    "text,line,col,hint",
    [
        ("p(a)\nq(b).", 2, 1, "missing at the end of the previous clause"),
        # the end of input is just after the last character, and what is missing there is the ')'
        ("p(a", 1, 4, "is a ')' missing?"),
        ("p(a)", 1, 5, "missing at the end of the last clause"),
        ("p(a) -< q(b.", 1, 12, "is a ')' missing?"),
        ("p(a -< q(b).", 1, 5, "is a ')' missing?"),
        ("a > b.", 1, 3, "priorities are written"),
        ("p(a) -< .", 1, 9, "presumption"),
        ("P(a).", 1, 1, "lowercase"),
        ("p('a').", 1, 3, "double quotes"),
    ],
)
def test_syntax_errors_have_position_caret_and_hint(text, line, col, hint):
    with pytest.raises(DelpSyntaxError) as e:
        parse_statements(text, "bad.delp")
    msg = str(e.value)
    assert msg.startswith(f"bad.delp:{line}:{col}: error:")
    assert "^" in msg
    assert hint in msg


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("p -< diff(a).", "takes 2 arguments"),
        ("p -< ~diff(a, b).", "cannot be negated"),
        ("diff(a, b).", "cannot be the head"),
    ],
)
def test_builtin_misuse(text, fragment):
    with pytest.raises(ProgramError) as e:
        parse_statements(text, "bad.delp")
    assert fragment in str(e.value) and "bad.delp:1:" in str(e.value)


# --- anonymous variables ----------------------------------------------------------------------------
def test_each_underscore_is_a_variable_of_its_own():
    from delp import Reasoner

    # e(_, _) is e(A, B), not e(X, X): with only e(a, b) the rule still applies (Prolog's reading)
    p = Program.from_text("e(a, b). linked -< e(_, _). loop -< e(X, X).")
    r = Reasoner(p)
    assert r.query("linked").status.value == "YES"
    assert r.query("loop").status.value == "UNDECIDED"  # no e(X, X): no argument either way
    rule = p.rules[1]
    assert len(rule.variables()) == 2 and all(v.anonymous for v in rule.variables())


def test_anonymous_variables_print_as_underscore_and_parse_back_equal():
    p = Program.from_text("p(X) -< q(X, _), r(_, X).\ns(_).")
    assert str(p) == "p(X) -< q(X, _), r(_, X).\ns(_).\n"
    assert Program.from_text(str(p)) == p


def test_a_named_underscore_variable_is_one_variable():
    from delp import Reasoner

    r = Reasoner(Program.from_text("e(a, b). loop -< e(_X, _X)."))
    assert r.query("loop").status.value == "UNDECIDED"


def test_anonymous_variables_in_a_query_range_independently():
    from delp import Reasoner

    r = Reasoner(Program.from_text("e(a, b)."))
    assert [str(l) for l in r.instances("e(_, _)")] == ["e(a, a)", "e(a, b)", "e(b, a)", "e(b, b)"]


def test_singletons_are_the_named_variables_used_once():
    (rule,) = Program.from_text("h(X) -< e(X, Y), f(_Z), g(_), X != W.").rules
    assert [v.name for v in rule.singletons()] == ["Y", "W"]


# --- the parser's table cache -----------------------------------------------------------------------
_PARSE = (
    "import sys; from delp import Program; "
    "print(Program.from_text('p(a). q -< p(X), X != b. @r1 s -< true.') == Program.from_text(str(Program.from_text('p(a). q -< p(X), X != b. @r1 s -< true.')))); "
    "print('lark' in sys.modules)"
)


def _run_with_cache(home, env_extra=None):
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "DELP_NO_PARSER_CACHE"}
    env.update(XDG_CACHE_HOME=str(home), **(env_extra or {}))
    r = subprocess.run([sys.executable, "-c", _PARSE], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    same, lark_imported = r.stdout.split()
    assert same == "True"  # a program parses back to itself, whichever parser read it
    return lark_imported == "True"


def test_the_parser_is_generated_into_the_users_own_cache_and_used_without_lark(tmp_path):
    assert _run_with_cache(tmp_path)  # the first run generates the standalone parser with lark
    (module,) = (tmp_path / "delp").glob("parser_*.py")
    assert "Lark_StandAlone" in module.read_text(encoding="utf-8")
    assert (tmp_path / "delp").stat().st_mode & 0o077 == 0  # private: the file is code
    assert not _run_with_cache(tmp_path)  # later runs import it, not lark
    module.write_text("this is not Python\n", encoding="utf-8")  # a corrupt module is made again, never a failure
    assert _run_with_cache(tmp_path)
    assert "Lark_StandAlone" in module.read_text(encoding="utf-8")
    assert not _run_with_cache(tmp_path)


def test_the_modules_byte_code_is_written_even_under_pythondontwritebytecode(tmp_path):
    # else every run would compile the 160 kB module again (slower than building the tables)
    assert _run_with_cache(tmp_path, {"PYTHONDONTWRITEBYTECODE": "1"})
    (module,) = (tmp_path / "delp").glob("parser_*.py")
    (pyc,) = (tmp_path / "delp" / "__pycache__").glob(module.stem + ".*.pyc")
    pyc.unlink()  # another interpreter's byte-code only: written on the first run of this one
    assert not _run_with_cache(tmp_path, {"PYTHONDONTWRITEBYTECODE": "1"})
    assert pyc.exists()


@pytest.mark.skipif(sys.platform != "linux", reason="the folder is computed without platformdirs on Linux only")
@pytest.mark.parametrize("xdg", [None, "", "  ", "/somewhere/cache"])
def test_the_cache_folder_is_the_one_platformdirs_names(xdg, monkeypatch):
    # delp computes the XDG folder itself (importing platformdirs costs more than the rest of the parser's
    # loading); it must be the one platformdirs gives, whatever XDG_CACHE_HOME holds
    import platformdirs

    from delp import syntax

    if xdg is None:
        monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    else:
        monkeypatch.setenv("XDG_CACHE_HOME", xdg)
    assert syntax._cache_folder() == str(platformdirs.user_cache_path("delp", appauthor=False))


def test_a_module_made_from_another_grammar_is_not_used(tmp_path):
    # the module's name is a 32-bit checksum: a collision must not hand a stale parser to the new grammar
    assert _run_with_cache(tmp_path)
    (module,) = (tmp_path / "delp").glob("parser_*.py")
    text = module.read_text(encoding="utf-8")
    module.write_text(text.replace("\nDELP_KEY = '", "\nDELP_KEY = 'another grammar "), encoding="utf-8")
    assert _run_with_cache(tmp_path)  # not used: made again
    assert "another grammar" not in module.read_text(encoding="utf-8")
    assert not _run_with_cache(tmp_path)


def test_a_cache_folder_others_may_write_is_not_used(tmp_path):
    (tmp_path / "delp").mkdir(mode=0o777)
    (tmp_path / "delp").chmod(0o777)
    assert _run_with_cache(tmp_path)
    assert list((tmp_path / "delp").glob("parser*")) == []


def test_the_cache_can_be_turned_off(tmp_path):
    assert _run_with_cache(tmp_path, {"DELP_NO_PARSER_CACHE": "1"})
    assert not (tmp_path / "delp").exists()


def test_default_negation_is_read_in_defeasible_bodies():
    # `not L` is an assumption of a defeasible rule (G&S 2004, extended programs): kept as a `Naf` item
    (r,) = parse_statements("fly(X) -< bird(X), not ab(X), not ~fly(X).", "f.delp")
    assert r.literals() == (Literal("bird", (Var("X"),)),)
    assert r.assumptions() == (Literal("ab", (Var("X"),)), Literal("fly", (Var("X"),), True))
    assert str(r) == "fly(X) -< bird(X), not ab(X), not ~fly(X)."
    # `not` is a word only before a literal: a predicate or constant may still be called not
    assert str(parse_statements("p(not). not(a).", "f.delp")[0]) == "p(not)."


@pytest.mark.parametrize(
    "text, column, words",
    [
        ("p <- q, not r.", 9, "strict rule"),                 # strict rules are firm knowledge
        ("a.\nnot q.", 1, "fact or the head"),               # a fact
        ("not q -< r.", 1, "fact or the head"),              # a head
        ("p -< not not q.", 6, "not not"),                   # nested
        ("p -< q,\n  not  not ~q.", 3, "not not"),
        ("p -< not  true.", 6, "'true'"),                    # not a literal
        ("p -< not X.", 6, "variable X"),
        ("p -< q, not diff(a, b).", 9, "built-in"),
    ],
)
def test_default_negation_where_the_definitions_do_not_allow_it(text, column, words):
    # a clear error at the `not` (or the literal), with a hint — never a silent reading
    with pytest.raises(DelpError) as e:
        parse_statements(text, "f.delp")
    assert e.value.position.column == column and words in e.value.message
    assert e.value.hint is not None and "not" in e.value.hint


def test_a_query_cannot_be_default_negated():
    with pytest.raises(DelpSyntaxError) as e:
        parse_query("?- not p(a).")
    assert e.value.position.column == 4 and "query" in e.value.message and e.value.hint


def test_a_predicate_named_not_is_still_a_predicate():
    (fact, rule) = parse_statements("not(a). p -< not(a).")
    assert str(fact) == "not(a)." and str(rule) == "p -< not(a)."


def test_names_that_begin_with_true_are_names():
    # `true` is a keyword only as a word: before, the lexer read `trueColor` as TRUE then the variable
    # `Color` (an error for a valid name: a name is any lowercase identifier, docs/syntax.md)
    stmts = parse_statements("trueish(a). p(X) -< trueColor(X), true_x(X). q -< true. r(true).")
    assert [str(s) for s in stmts] == ["trueish(a).", "p(X) -< trueColor(X), true_x(X).", "q -< true.", "r(true)."]
    assert parse_query("trueColor(a)")[0].predicate == "trueColor"
    with pytest.raises(DelpSyntaxError):
        parse_statements("true.")  # `true` alone is no atom
