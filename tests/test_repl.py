"""`delp repl`: input handling, commands, completion and highlighting in-process, and piped (non-terminal)
mode through a subprocess.  The pseudo-terminal tests are in test_repl_pty.py."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from prompt_toolkit.completion import CompleteEvent
from prompt_toolkit.document import Document
from rich.console import Console

from delp import Program
from delp.cli import repl
from delp.cli.repl import Input, Session, is_complete, statement_spans

from helpers import PROGRAMS, ROOT

EXAMPLE2 = str(PROGRAMS / "paper" / "example2.delp")
BIRDS = str(PROGRAMS / "classic" / "birds.delp")
DELP = Path(sys.executable).with_name("delp")


# --- helpers ----------------------------------------------------------------------------------------
def session(*files: str, interactive: bool = False) -> tuple[Session, io.StringIO, io.StringIO]:
    out, err = io.StringIO(), io.StringIO()
    s = Session(
        interactive=interactive,
        out=Console(file=out, width=100, highlight=False, color_system=None),
        err=Console(file=err, width=100, highlight=False, color_system=None),
    )
    if files:
        s.load(files)
    return s, out, err


def run(s: Session, out: io.StringIO, *inputs: str) -> str:
    """Execute each input; return what was printed on the answer stream."""
    start = out.tell()
    for text in inputs:
        try:
            s.execute(Input(text))
        except repl.Quit:
            break
    out.seek(start)
    got = out.read()
    out.seek(0, io.SEEK_END)
    return got


def piped(stdin: str, *args: str, cwd: Path | None = None, env_extra: dict | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "NO_COLOR": "1", **(env_extra or {})}
    env.pop("DELP_DEBUG", None)
    return subprocess.run(
        [str(DELP), "repl", *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=60,
        cwd=cwd,
        env=env,
    )


# --- when is an input complete ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "text, complete",
    [
        ("choose(box2).", True),
        ("?- choose(box2).", True),
        ("choose(box2)", False),
        ("choose(\n box2)\n.", True),
        ("choose(box2). % a comment", True),
        ("choose(box2) % not yet.", False),
        ("p(\"a.b\")", False),
        ("p(\"a.b\").", True),
        ("p(\"unterminated.", False),
        ("/* a comment. */", True),  # blank: nothing to run
        ("p. /* open comment.", False),
        ("", True),
        ("   \n", True),
        (":help", True),
        (":listing choose", True),
        (":explain choose(box1)", True),
        (":assert near(box1, store)", False),
        (":assert near(box1, store).", True),
        (":assert p(X) -<\n  q(X).", True),
        (":retract far(box1,", False),
        (":retract @68", True),
        (":retract @68 far(box1,", False),
        (":retract @68.", True),
        (":assert", True),  # reported as a usage error
        (":ass p.", True),  # unique prefix
    ],
)
def test_is_complete(text, complete):
    assert is_complete(text) is complete


def test_statement_spans_split_at_top_level_dots_only():
    text = 'p("a.b"). q(X). % r.\n ?- s'
    spans = statement_spans(text)
    assert [text[a:b] for a, b in spans] == ['p("a.b").', "q(X).", "?- s"]


def test_errors_point_into_the_input():
    s, out, err = session(EXAMPLE2)
    s.execute(Input("choose(box2).\n\n   choose(box1", "<stdin>", 5))
    assert "choose(box2): YES" in out.getvalue()
    # the second statement starts on line 7 of stdin; the error is at its end
    assert err.getvalue().startswith("<stdin>:7:")


# --- queries ----------------------------------------------------------------------------------------
def test_queries_with_and_without_prefix_and_several_per_line():
    s, out, _ = session(EXAMPLE2)
    got = run(s, out, "choose(box2).", "?- choose(box4).", "choose(box2). ~choose(box4).")
    assert got.splitlines() == ["choose(box2): YES", "choose(box4): NO", "choose(box2): YES", "~choose(box4): YES"]


def test_query_with_variables_lists_every_instance_in_a_stable_order():
    s, out, _ = session(EXAMPLE2)
    got = run(s, out, "choose(X).").splitlines()
    # one `delp query` line per instance, constants in natural order (the statuses are the engine's)
    assert [line.split(": ")[0] for line in got] == [f"choose({c})" for c in ("box1", "box2", "box3", "box4", "khep1", "store")]
    assert got[1] == "choose(box2): YES" and got[3] == "choose(box4): NO"


def test_interactive_summary_of_instances():
    s, out, _ = session(EXAMPLE2, interactive=True)
    got = run(s, out, "choose(X).")
    assert "6 instances:" in got.splitlines()[-1]


def test_answers_are_the_same_as_delp_query():
    q = subprocess.run([str(DELP), "query", EXAMPLE2, "choose(X)", "pref(box2, box1)", "~far(box2, store)"], capture_output=True, text=True, timeout=60)
    r = piped("choose(X).\npref(box2, box1).\n~far(box2, store).\n", EXAMPLE2)
    assert r.returncode == 0 and q.returncode == 0
    assert r.stdout == q.stdout


def _nonblank(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


@pytest.mark.parametrize(
    "repl_input, command",
    [
        (":explain flies(opus) --why-not --derivation", ["query", BIRDS, "flies(opus)", "--why-not", "--derivation"]),
        (":explain flies(X) --lines --full", ["query", BIRDS, "flies(X)", "--lines", "--full"]),
        (":args flies(tina) --defeaters --derivation", ["args", BIRDS, "flies(tina)", "--defeaters", "--derivation"]),
        (":args flies(X)", ["args", BIRDS, "flies(X)"]),
    ],
)
def test_explain_and_args_are_the_same_as_the_commands(repl_input, command):
    env = {**os.environ, "NO_COLOR": "1"}
    q = subprocess.run([str(DELP), *command], capture_output=True, text=True, timeout=60, env=env)
    r = piped(repl_input + "\n", BIRDS)
    assert r.returncode == 0 and q.returncode == 0, r.stderr + q.stderr
    assert _nonblank(r.stdout) == _nonblank(q.stdout)


def test_unknown_and_no_constants():
    s, out, _ = session()
    assert run(s, out, "p(a).", "p(X).") == "p(a): UNKNOWN\np(X): no ground instances (the program has no constants)\n"


def test_a_clause_typed_as_a_query_is_explained():
    s, out, err = session(EXAMPLE2)
    run(s, out, "p(X) -< q(X).")
    assert "that is a clause, not a query" in err.getvalue()
    assert ":assert p(X) -< q(X)." in err.getvalue()
    assert s.failures == 1


def test_halt_quits_unless_it_is_a_predicate():
    s, out, _ = session()
    with pytest.raises(repl.Quit):
        s.execute(Input("halt."))
    s.execute(Input(":assert halt."))
    s.execute(Input("halt."))  # now a query
    assert "halt: YES" in out.getvalue()


# --- assert / retract -------------------------------------------------------------------------------
def test_assert_and_retract_change_the_answers():
    s, out, _ = session(BIRDS)
    got = run(
        s,
        out,
        "flies(tweety).",
        ":assert penguin(tweety).",
        "flies(tweety).",
        ":retract penguin(tweety).",
        "flies(tweety).",
    )
    assert got.splitlines() == [
        "flies(tweety): YES",
        "asserted: penguin(tweety).",
        "flies(tweety): NO",
        "retracted: penguin(tweety).",
        "flies(tweety): YES",
    ]
    assert s.changes == 2


def test_assert_rules_and_multi_line_clauses():
    s, out, _ = session(BIRDS)
    got = run(s, out, ":assert ~flies(X) -<\n    broken_wing(X).\nbroken_wing(tweety).", "flies(tweety).")
    assert "asserted: ~flies(X) -< broken_wing(X)." in got
    assert got.splitlines()[-1] == "flies(tweety): UNDECIDED"


def test_assert_that_makes_pi_contradictory_is_refused_and_nothing_changes():
    s, out, err = session(EXAMPLE2)
    before = s.program
    r_before = s.reasoner
    run(s, out, ":assert ~near(box2, store).")
    assert s.program is before and s.reasoner is r_before
    msg = err.getvalue()
    assert msg.startswith("<input>:1: refused (the program is unchanged): the strict part")
    assert "near(box2, store)" in msg and "~near(box2, store)" in msg
    assert run(s, out, "choose(box2).") == "choose(box2): YES\n"


def test_assert_a_priority_between_labels_of_the_program():
    s, out, err = session(EXAMPLE2)
    got = run(s, out, ":assert @52 > @53.  % choosing beats not choosing", ":criterion priorities", "choose(box1).")
    assert got.splitlines() == ["asserted: @52 > @53.", "criterion: priorities", "choose(box1): YES"], err.getvalue()
    assert run(s, out, ":retract (52) > (53).") == "retracted: @52 > @53.\n"
    run(s, out, ":assert @52 > @nothing.")
    assert "refused" in err.getvalue() and "@nothing" in err.getvalue()


def test_assert_reusing_a_label_is_refused():
    s, out, err = session(EXAMPLE2)
    before = s.program
    run(s, out, ":assert (68) near(box9, store).")
    assert s.program is before
    assert "refused" in err.getvalue() and "@68" in err.getvalue()


def test_assert_twice_is_reported_not_duplicated():
    s, out, _ = session(BIRDS)
    n = len(s.program.rules)
    got = run(s, out, ":assert bird(tweety).")
    assert got == "already in the program: bird(tweety).\n"
    assert len(s.program.rules) == n


def test_retract_ignores_the_label_and_variable_names():
    s, out, _ = session(EXAMPLE2)
    n = len(s.program.rules)
    got = run(s, out, ":retract far(box1, store).", ":retract pref(A, B) -< smaller(A, B).")
    assert got.splitlines() == ["retracted: @68 far(box1, store).", "retracted: @36 pref(X, Y) -< smaller(X, Y)."]
    assert len(s.program.rules) == n - 2


def test_retract_by_label_and_priorities():
    s, out, err = session()
    run(s, out, ":assert @a p -< true. @b ~p -< true. @a > @b.")
    assert run(s, out, ":criterion priorities", "p.").splitlines()[-1] == "p: YES"
    # the label is named by a priority: refused with the reason
    run(s, out, ":retract @a")
    assert "refused" in err.getvalue() and "the priority names @a" in err.getvalue()
    got = run(s, out, ":retract @a > @b.", ":retract @a", "p.")
    assert got.splitlines() == ["retracted: @a > @b.", "retracted: @a p -< true.", "p: NO"]


def test_retract_of_a_missing_clause_changes_nothing():
    s, out, err = session(BIRDS)
    before = s.program
    run(s, out, ":retract bird(tweety). bird(nobody).")
    assert s.program is before
    assert "no such clause: bird(nobody)." in err.getvalue()


# --- other commands ---------------------------------------------------------------------------------
def test_help_lists_every_command_with_a_description():
    s, out, _ = session()
    got = run(s, out, ":help")
    for name, c in repl.COMMANDS.items():
        assert any(line.strip().startswith(f":{name}") and c.summary in line for line in got.splitlines()), name
    assert ":retract CLAUSE" in run(s, out, ":help retract")
    assert "--why-not" in run(s, out, ":help :explain")


def test_command_prefixes_aliases_and_unknown_commands():
    s, out, err = session(BIRDS)
    assert run(s, out, ":lis bird/1").splitlines() == ["bird(X) <- penguin(X).", "bird(X) <- chicken(X).", "bird(tweety)."]
    with pytest.raises(repl.Quit):
        s.execute(Input(":q"))
    run(s, out, ":l")
    assert "ambiguous command :l: :load, :listing" in err.getvalue()
    run(s, out, ":explian flies(tweety)")
    assert "did you mean :explain?" in err.getvalue()


def test_listing():
    s, out, _ = session(BIRDS)
    assert run(s, out, ":listing") == str(s.program)
    assert run(s, out, ":listing flies/1").splitlines()[0] == "flies(X) -< bird(X)."
    assert run(s, out, ":listing swims") == "% no clauses for swims\n"


def test_explain_and_args_render_through_present():
    s, out, _ = session(BIRDS)
    got = run(s, out, ":explain flies(opus) --lines --why-not")
    assert got.startswith("flies(opus): NO")
    assert "Arguments for flies(opus)" in got and "Dialectical trees" in got
    got = run(s, out, ":args flies(opus) --defeaters")
    assert "Arguments for flies(opus) (1):" in got and "defeater" in got
    assert run(s, out, ":args swims(opus)") == "no argument for swims(opus)\n"


def test_criterion_ground_and_time():
    s, out, err = session(BIRDS)
    assert run(s, out, ":criterion") == "criterion: specificity\n"
    assert run(s, out, ":criterion priorities") == "criterion: priorities\n"
    assert s.reasoner.criterion_name == "priorities"
    run(s, out, ":criterion nonsense")
    assert "usage: :criterion" in err.getvalue() and s.criterion == "priorities"
    ground = run(s, out, ":ground")
    assert ground.startswith("% ground program:") and "flies(tweety) -< bird(tweety)." in ground
    got = run(s, out, ":time", "bird(opus).", ":time").splitlines()
    assert got[0] == "timing on" and got[1] == "bird(opus): YES"
    assert got[2].startswith("% time: ") and got[3] == "timing off"


def test_save_never_overwrites_without_force(tmp_path):
    s, out, err = session(BIRDS)
    run(s, out, ":assert penguin(tweety).")
    target = tmp_path / "saved.delp"
    target.write_text("% precious\n")
    run(s, out, f":save {target}")
    assert "exists" in err.getvalue() and "--force" in err.getvalue()
    assert target.read_text() == "% precious\n"
    got = run(s, out, f":save {target} --force")
    assert got.startswith("saved 12 clauses, 0 priorities to")
    assert Program.from_file(target) == s.program
    fresh = tmp_path / "new.delp"
    run(s, out, f":save '{fresh}'")
    assert Program.from_file(fresh) == s.program


def test_load_and_reload(tmp_path):
    prog = tmp_path / "p.delp"
    prog.write_text("a. b -< a.\n")
    s, out, err = session(str(prog))
    assert run(s, out, "b.") == "b: YES\n"
    run(s, out, ":assert c.")
    prog.write_text("a. ~b -< a. b -< a, c.\n")
    assert run(s, out, ":reload", "b.").splitlines() == [f"reloaded {prog}: 3 clauses, 0 priorities", "b: NO"]
    assert s.changes == 0
    # a file that no longer loads: the program stays
    prog.write_text("a. b -< \n")
    before = s.program
    run(s, out, ":reload")
    assert s.program is before and "error" in err.getvalue()
    run(s, out, f":load {tmp_path / 'missing.delp'}")
    assert s.program is before and "no such file" in err.getvalue()
    assert run(s, out, f":load {EXAMPLE2}", "choose(box2).").splitlines()[-1] == "choose(box2): YES"
    assert s.files == [EXAMPLE2]


def test_unexpected_exceptions_are_reported_in_one_line_and_the_session_goes_on(monkeypatch):
    s, out, err = session(BIRDS)

    def boom(*a, **k):
        raise RuntimeError("boom")

    monkeypatch.setattr(s.reasoner, "query", boom)
    run(s, out, "flies(tweety).")
    assert err.getvalue().count("\n") == 1
    assert err.getvalue().startswith("<input>:1: error: internal error: RuntimeError: boom")
    # the reasoner is rebuilt: the next query works
    assert run(s, out, "flies(tweety).") == "flies(tweety): YES\n"


def test_interrupt_discards_the_reasoner_but_keeps_the_program():
    s, out, err = session(BIRDS)
    prog = s.program
    run(s, out, ":assert penguin(tweety).")
    s.interrupted()
    assert s.program is not prog and s.program.rules[-1].head.predicate == "penguin"
    assert run(s, out, "flies(tweety).") == "flies(tweety): NO\n"


# --- completion and highlighting --------------------------------------------------------------------
def complete(s: Session, text: str) -> list[str]:
    c = repl.make_completer(s)
    return [x.text for x in c.get_completions(Document(text, len(text)), CompleteEvent(completion_requested=True))]


def test_completion_of_commands_predicates_and_constants():
    s, _out, _ = session(EXAMPLE2)
    assert complete(s, ":li") == [":listing"]
    assert set(complete(s, ":")) == {":" + n for n in repl.COMMANDS}
    assert complete(s, "cho") == ["choose"]
    assert complete(s, "?- ~ne") == ["near", "nearer_than"]
    assert complete(s, "choose(bo") == ["box1", "box2", "box3", "box4"]
    assert complete(s, "far(box4, st") == ["store"]
    assert complete(s, "choose(X") == []  # a variable
    assert complete(s, ":explain pref(box1, b") == ["box1", "box2", "box3", "box4"]
    assert complete(s, ":explain choose(box1) --w") == ["--why-not"]
    assert complete(s, ":criterion p") == ["priorities"]
    assert complete(s, ":help ret") == ["retract"]
    assert complete(s, ":listing sm") == ["small", "smaller"]


def test_completion_follows_the_program():
    s, out, _ = session(EXAMPLE2)
    assert complete(s, "wobb") == []
    run(s, out, ":assert wobbly(box9).")
    assert complete(s, "wobb") == ["wobbly"]
    assert "box9" in complete(s, "wobbly(b")


def test_completion_of_clauses_to_retract_and_of_files(tmp_path):
    s, _out, _ = session(EXAMPLE2)
    assert complete(s, ":retract far(box4") == ["far(box4, khep1).", "far(box4, store)."]
    (tmp_path / "prog_one.delp").write_text("a.")
    got = complete(s, f":load {tmp_path}/prog_o")
    assert got == ["ne.delp"]


def test_highlighting_classes():
    frags = repl.highlight(":assert @r1 ~p(X, box1, \"s\") -< q(X), X != 3. % c")
    styles = {text: style for style, text in frags if text.strip()}
    assert styles[":assert"] == "class:delp.command"
    assert styles["@r1"] == "class:delp.label"
    assert styles["~"] == "class:delp.neg"
    assert styles["p"] == "class:delp.predicate"
    assert styles["X"] == "class:delp.var"
    assert styles["box1"] == "class:delp.constant"
    assert styles['"s"'] == "class:delp.string"
    assert styles["-<"] == "class:delp.arrow"
    assert styles["!="] == "class:delp.op"
    assert styles["3"] == "class:delp.number"
    assert styles["% c"] == "class:delp.comment"
    # the fragments cover the text exactly
    text = "p(a).\n/* two\nlines */ q."
    assert "".join(t for _s, t in repl.highlight(text)) == text
    lexer = repl.make_lexer()
    get_line = lexer.lex_document(Document(text))
    assert "".join(t for _s, t in get_line(1)) == "/* two"
    assert get_line(2)[0] == ("class:delp.comment", "lines */")


def test_history_lives_in_the_state_directory_not_the_cwd(monkeypatch, tmp_path):
    monkeypatch.delenv("DELP_HISTORY_FILE", raising=False)
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    path = repl.history_path()
    assert path == tmp_path / "state" / "delp" / "repl_history"
    monkeypatch.setenv("DELP_HISTORY_FILE", str(tmp_path / "h"))
    assert repl.history_path() == tmp_path / "h"
    monkeypatch.setenv("DELP_HISTORY_FILE", "")
    assert repl.history_path() is None



def test_the_history_file_keeps_the_newest_entries_only(tmp_path):
    # prompt_toolkit appends every input to the file; a session start trims it to the newest entries
    # (multi-line entries stay whole, and a line starting with # inside an entry is not a boundary)
    from prompt_toolkit.history import FileHistory

    path = tmp_path / "h"
    h = FileHistory(str(path))
    entries = [f"choose(box{i})." if i % 3 else f"p(a) -<\n# {i}\n  q(a)." for i in range(30)]
    for e in entries:
        h.store_string(e)
    assert repl.trim_history(path, limit=10) == 20
    assert list(reversed(list(FileHistory(str(path)).load_history_strings()))) == entries[-10:]
    assert repl.trim_history(path, limit=10) == 0  # within the limit: left alone
    assert repl.trim_history(tmp_path / "missing", limit=10) == 0


# --- piped mode (no terminal) -----------------------------------------------------------------------
def test_piped_prints_plain_answers_only():
    r = piped("choose(box2).\n", EXAMPLE2)
    assert (r.returncode, r.stdout, r.stderr) == (0, "choose(box2): YES\n", "")


def test_piped_multi_line_and_last_line_without_newline_or_dot():
    r = piped("choose(\n  box2\n)\n.\n:assert box(\n  box5).\nbox(box5)", EXAMPLE2)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["choose(box2): YES", "asserted: box(box5).", "box(box5): YES"]
    assert r.stderr == ""


def test_piped_failure_sets_exit_status_1_and_goes_on():
    r = piped("choose(box2).\nchoose(box1\n.\n:nonsense\n:assert ~near(box2, store).\nchoose(box2).\n", EXAMPLE2)
    assert r.returncode == 1
    assert r.stdout.splitlines() == ["choose(box2): YES", "choose(box2): YES"]
    err = r.stderr.splitlines()
    assert err[0].startswith("<stdin>:3:1: error: unexpected '.'")
    assert any(line.startswith("<stdin>:4: error: unknown command :nonsense") for line in err)
    assert any(line.startswith("<stdin>:5: refused (the program is unchanged)") for line in err)


def test_piped_quit_stops_reading():
    r = piped("bird(opus).\n:quit\nbird(nobody).\n", BIRDS)
    assert (r.returncode, r.stdout) == (0, "bird(opus): YES\n")


def test_piped_bad_program_exits_1_at_once(tmp_path):
    bad = tmp_path / "bad.delp"
    bad.write_text("p -< .\n")
    r = piped("p.\n", str(bad))
    assert r.returncode == 1 and r.stdout == ""
    assert "bad.delp:1:" in r.stderr


def test_piped_without_files_and_relative_paths(tmp_path):
    (tmp_path / "p.delp").write_text("a. b -< a.\n")
    r = piped(":load p.delp\nb.\n:save q.delp\n:save q.delp\n", cwd=tmp_path)
    assert r.returncode == 1  # the second :save refused
    assert r.stdout.splitlines() == ["loaded p.delp: 2 clauses, 0 priorities", "b: YES", "saved 2 clauses, 0 priorities to q.delp"]
    assert (tmp_path / "q.delp").read_text() == "a.\nb -< a.\n"


def test_repl_help_option():
    r = subprocess.run([str(DELP), "repl", "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "interactive session" in r.stdout


def test_module_has_the_command_main_expects():
    import click

    assert isinstance(repl.repl_command, click.Command)
    assert (ROOT / "cli" / "repl.py").exists()
