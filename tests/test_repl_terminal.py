"""`cli.terminal` in-process: completion, highlighting, the history file.  The real prompt is driven through
a pseudo-terminal in test_repl_pty.py."""

from __future__ import annotations

import io

import pytest
from prompt_toolkit.completion import CompleteEvent
from rich.console import Console
from prompt_toolkit.document import Document

from delp.cli import terminal
from delp.cli.commands import COMMANDS
from delp.cli.session import Session

from helpers import ROOT
from repl_helpers import EXAMPLE2, run, session


# --- completion and highlighting --------------------------------------------------------------------
def complete(s: Session, text: str) -> list[str]:
    c = terminal.DelpCompleter(s)
    return [x.text for x in c.get_completions(Document(text, len(text)), CompleteEvent(completion_requested=True))]


def test_completion_of_commands_predicates_and_constants():
    s, _out, _ = session(EXAMPLE2)
    assert complete(s, ":li") == [":listing"]
    assert set(complete(s, ":")) == {":" + n for n in COMMANDS}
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
    frags = terminal.highlight(":assert @r1 ~p(X, box1, \"s\") -< q(X), X != 3. % c")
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
    assert "".join(t for _s, t in terminal.highlight(text)) == text
    lexer = terminal.DelpLexer()
    get_line = lexer.lex_document(Document(text))
    assert "".join(t for _s, t in get_line(1)) == "/* two"
    assert get_line(2)[0] == ("class:delp.comment", "lines */")


def test_history_lives_in_the_state_directory_not_the_cwd(monkeypatch, tmp_path):
    monkeypatch.delenv("DELP_HISTORY_FILE", raising=False)
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    path = terminal.history_path()
    assert path == tmp_path / "state" / "delp" / "repl_history"
    monkeypatch.setenv("DELP_HISTORY_FILE", str(tmp_path / "h"))
    assert terminal.history_path() == tmp_path / "h"
    monkeypatch.setenv("DELP_HISTORY_FILE", "")
    assert terminal.history_path() is None



def test_the_history_file_keeps_the_newest_entries_only(tmp_path):
    # prompt_toolkit appends every input to the file; a session start trims it to the newest entries
    # (multi-line entries stay whole, and a line starting with # inside an entry is not a boundary)
    from prompt_toolkit.history import FileHistory

    path = tmp_path / "h"
    h = FileHistory(str(path))
    entries = [f"choose(box{i})." if i % 3 else f"p(a) -<\n# {i}\n  q(a)." for i in range(30)]
    for e in entries:
        h.store_string(e)
    assert terminal.trim_history(path, limit=10) == 20
    assert list(reversed(list(FileHistory(str(path)).load_history_strings()))) == entries[-10:]
    assert terminal.trim_history(path, limit=10) == 0  # within the limit: left alone
    assert terminal.trim_history(tmp_path / "missing", limit=10) == 0


# --- the banner ---------------------------------------------------------------------------------------
def banner_at(width: int, files: list[str]) -> str:
    s = Session(
        interactive=True,
        out=Console(file=io.StringIO(), width=width, highlight=False, color_system=None),
        err=Console(file=io.StringIO(), width=width, highlight=False, color_system=None),
    )
    s.load(files)
    terminal.banner(s)
    return s.out.file.getvalue()


@pytest.mark.parametrize("width", [30, 60, 80, 110])
def test_the_banner_wraps_at_word_boundaries_for_the_terminal_width(width, monkeypatch):
    monkeypatch.chdir(ROOT)  # the banner of issue 17; its longest word fits in 30 columns
    whole = banner_at(1000, ["programs/paper/example2.delp"])
    assert len(whole.splitlines()) == 2  # one line each when it fits
    wrapped = banner_at(width, ["programs/paper/example2.delp"])
    assert all(len(line) <= width for line in wrapped.splitlines())
    assert wrapped.split() == whole.split()  # no word broken, none lost
    assert len(wrapped.splitlines()) > 2
