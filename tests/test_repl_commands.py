"""`cli.commands`: each ``:`` command in-process, on a `Session` that writes to strings."""

from __future__ import annotations

import errno
import os

import pytest

from delp import Program
from delp.cli import commands
from delp.cli.commands import COMMANDS, Quit
from delp.cli.reading import Input

from helpers import PROGRAMS
from repl_helpers import BIRDS, EXAMPLE2, piped, run, session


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
    for name, c in COMMANDS.items():
        assert any(line.strip().startswith(f":{name}") and c.summary in line for line in got.splitlines()), name
    assert ":retract CLAUSE" in run(s, out, ":help retract")
    assert "--why-not" in run(s, out, ":help :explain")


@pytest.mark.parametrize("width", [50, 70, 100])
@pytest.mark.parametrize("what", [":help", ":help retract", ":help explain"])
def test_help_at_a_terminal_wraps_at_word_boundaries(what, width):
    piped_s, piped_out, _ = session()
    plain = run(piped_s, piped_out, what)
    s, out, _ = session(interactive=True, width=width)
    shown = run(s, out, what)
    assert all(len(line) <= width for line in shown.splitlines())
    assert shown.split() == plain.split()  # the same words, none broken
    if what == ":help":  # a summary that does not fit goes on under itself, not under the command
        column = max(len(c.synopsis) for c in COMMANDS.values()) + 4
        for line in shown.splitlines():
            if line.startswith(" " * 3):
                assert line[:column].strip() == "" and line[column] != " "


def test_command_prefixes_aliases_and_unknown_commands():
    s, out, err = session(BIRDS)
    assert run(s, out, ":lis bird/1").splitlines() == ["bird(X) <- penguin(X).", "bird(X) <- chicken(X).", "bird(tweety)."]
    with pytest.raises(Quit):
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


def test_save_to_a_directory_says_so_and_does_not_suggest_force(tmp_path):
    s, out, err = session(BIRDS)
    for forced in ("", " --force"):
        run(s, out, f":save {tmp_path}{forced}")
        msg = err.getvalue()
        assert f"error: cannot write {tmp_path}: it is a directory" in msg
        assert f"hint: give the file's name, e.g. :save {tmp_path / 'program.delp'}" in msg
        assert "--force" not in msg
        err.seek(0)
        err.truncate()
    assert list(tmp_path.iterdir()) == []
    assert s.failures == 2


def test_save_errors_name_what_is_wrong(tmp_path):
    s, out, err = session(BIRDS)
    (tmp_path / "afile").write_text("% not a directory\n")
    cases = {
        f"{tmp_path}/no/such/x.delp": f"cannot write {tmp_path}/no/such/x.delp: the directory {tmp_path}/no/such does not exist",
        f"{tmp_path}/afile/x.delp": f"cannot write {tmp_path}/afile/x.delp: {tmp_path}/afile is not a directory",
        "/dev/null --force": "cannot write /dev/null: it is a character device, not a regular file",
    }
    for arg, message in cases.items():
        err.seek(0)
        err.truncate()
        assert run(s, out, f":save {arg}") == ""
        assert err.getvalue() == f"<input>:1: error: {message}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_save_to_a_fifo_is_refused_without_opening_it(tmp_path):
    # opening a FIFO for writing waits for a reader: run in a subprocess, so that a regression fails
    # (by the subprocess's timeout) instead of hanging the test run
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    r = piped(f":save {fifo} --force\n:save {fifo}\n", BIRDS)
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.splitlines() == [f"<stdin>:{n}: error: cannot write {fifo}: it is a FIFO (named pipe), not a regular file" for n in (1, 2)]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root may write anywhere")
def test_save_without_permission(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    s, out, err = session(BIRDS)
    run(s, out, f":save {locked}/x.delp")
    assert f"cannot write {locked}/x.delp: permission denied (no permission to create files in {locked})" in err.getvalue()


def test_save_permission_denied_is_reported_plainly(tmp_path, monkeypatch):
    # the message for EACCES, as open() raises it for a directory without write permission (the test
    # above cannot show it when the tests run as root)
    def denied(path, *args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    monkeypatch.setattr(commands, "open", denied, raising=False)
    s, out, err = session(BIRDS)
    run(s, out, f":save {tmp_path}/x.delp")
    assert err.getvalue() == f"<input>:1: error: cannot write {tmp_path}/x.delp: permission denied (no permission to create files in {tmp_path})\n"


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


# --- context ----------------------------------------------------------------------------------------
K1 = str(PROGRAMS / "paper" / "example3_khep1.delp")
K2 = str(PROGRAMS / "paper" / "example3_khep2.delp")


def test_context_answers_queries_under_the_sets_in_order():
    # the paper's P3.2 is Π3.1 − {self(khep1)} ∪ {self(khep2)}: khep2's answers, the program unchanged
    s, out, _ = session(K1)
    before = s.program
    plain = run(s, out, "choose(X).")
    got = run(s, out, ":context - self(khep1).", ":context + self(khep2).")
    assert got.splitlines() == [
        "context set 1: - self(khep1).",
        "context: added 0, left out 1, ignored 0",
        "context set 2: + self(khep2).",
        "context: added 1, left out 1, ignored 0",
    ]
    s2, out2, _ = session(K2)
    assert run(s, out, "choose(X).") == run(s2, out2, "choose(X).") != plain
    assert s.program is before
    assert run(s, out, ":context").splitlines() == [
        "context set 1: - self(khep1).",
        "context set 2: + self(khep2).",
        "context: added 1, left out 1, ignored 0",
        "  added: self(khep2).",
        "  left out: @74 self(khep1).",
    ]


def test_explain_and_args_under_a_context_are_those_of_the_changed_program():
    s, out, _ = session(K1)
    run(s, out, ":context - self(khep1).", ":context + self(khep2).")
    s2, out2, _ = session(K2)
    got = run(s, out, ":explain choose(box1) --why-not").splitlines()
    assert got[:4] == ["context: added 1, left out 1, ignored 0", "  added: self(khep2).", "  left out: @74 self(khep1).", ""]
    assert got[4:] == run(s2, out2, ":explain choose(box1) --why-not").splitlines()
    assert run(s, out, ":args ~choose(box1)") == run(s2, out2, ":args ~choose(box1)")


def test_context_pop_and_clear_go_back_to_the_program():
    s, out, _ = session(K1)
    plain = run(s, out, "choose(X).")
    run(s, out, ":context - self(khep1).", ":context + self(khep2).")
    assert run(s, out, ":context pop") == "context: 1 set left\n"
    assert len(s.context) == 1
    assert run(s, out, ":context clear") == "context cleared\n"
    assert run(s, out, "choose(X).") == plain
    assert run(s, out, ":context clear", ":context") == "no context\nno context: queries are answered against the program\n"


def test_a_bad_context_set_is_reported_with_its_position_and_changes_nothing():
    s, out, err = session(K1)
    run(s, out, ":context + self(khep2).")
    for text, what in [
        (":context + a. ~a.", "<input>:1:15: error: the '+' context set holds both a and ~a"),
        (":context + near(box1 khep2).", "<input>:1:22: error: unexpected name 'khep2'"),
        (":context + a <- b.", "<input>:1:12: error: a context holds facts and defeasible rules, not strict rules"),
        (":context ? a.", "error: usage: :context"),
        (':context + #include "x.delp".', "#include"),
    ]:
        start = err.tell()
        run(s, out, text)
        err.seek(start)
        msg = err.read()
        assert what in msg, (text, msg)
        assert len(s.context) == 1


def test_a_context_that_makes_pi_contradictory_is_refused():
    s, out, err = session(EXAMPLE2)
    run(s, out, ":context + far(box2, store).")  # with near(box2, store), (16) derives a contradiction
    assert s.context == ()
    assert err.getvalue().startswith("<input>:1: refused (the context is unchanged): the strict part")


def test_context_input_is_complete_at_a_dot_or_a_word():
    from delp.cli.session import is_complete

    assert is_complete(":context") and is_complete(":context clear") and is_complete(":context pop")
    assert not is_complete(":context + self(khep2)") and is_complete(":context + self(khep2).")
    assert is_complete(":context + self(khep2).\n  near(box1, khep2).")
