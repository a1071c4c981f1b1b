"""Output files (issue 17): no command loses a file it did not make, and a path it cannot write is a
clear error before any work, never a traceback."""

from __future__ import annotations

import os

import pytest
from click.testing import CliRunner

from delp.cli.main import cli

FAST = ("--max-steps", "5")


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def assert_refused(r, *words):
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output and "internal error" not in r.output
    for w in words:
        assert w in r.output


@pytest.mark.parametrize("command, option", [
    (("simulate", "fig1a", *FAST), "--svg"),
    (("arena", "dump", "fig1a"), "-o"),
    (("arena", "random", "--boxes", "2"), "-o"),
    (("arena", "decide", "fig1a"), "--program"),
    (("arena", "study", "--arenas", "1", "--boxes", "1", "--levels", "0", "-q"), "--svg"),
    (("arena", "study", "--arenas", "1", "--boxes", "1", "--levels", "0", "-q"), "--markdown"),
])
def test_outputs_under_a_file_or_onto_a_directory_are_clear_errors(tmp_path, command, option):
    afile = tmp_path / "afile"
    afile.write_text("mine\n")
    r = invoke(*command, option, str(afile / "out.x"))
    assert_refused(r, f"{afile} is not a directory")
    assert afile.read_text() == "mine\n"
    r = invoke(*command, option, str(tmp_path), "--force")  # a directory: click's usage error, no traceback
    assert_refused(r, "is a directory")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this system")
def test_a_special_file_is_never_replaced_even_with_force(tmp_path):
    fifo = tmp_path / "pipe.svg"
    os.mkfifo(fifo)
    r = invoke("simulate", "fig1a", *FAST, "--svg", str(fifo), "--force")
    assert_refused(r, str(fifo), "FIFO (named pipe), not a regular file")
    assert fifo.is_fifo()
    r = invoke("arena", "dump", "fig1a", "-o", "/dev/null", "--force")
    assert_refused(r, "/dev/null is a character device")
    assert os.path.exists("/dev/null") and not os.path.isfile("/dev/null")


def test_writing_never_touches_another_file_and_follows_links(tmp_path):
    out = tmp_path / "run.svg"
    side = tmp_path / "run.svg.tmp"  # the old temporary name: a user's file of that name survives
    side.write_text("mine\n")
    target = tmp_path / "real.svg"
    target.write_text("old\n")
    link = tmp_path / "link.svg"
    link.symlink_to(target)
    assert invoke("simulate", "fig1a", *FAST, "--svg", str(out)).exit_code == 0
    assert invoke("simulate", "fig1a", *FAST, "--svg", str(link)).exit_code == 2  # the link's target exists
    assert invoke("simulate", "fig1a", *FAST, "--svg", str(link), "--force").exit_code == 0
    assert side.read_text() == "mine\n"
    assert link.is_symlink() and target.read_text() == out.read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.svg", "real.svg", "run.svg", "run.svg.tmp"]


def test_dump_dir_entry_that_is_a_directory_is_a_clear_error(tmp_path):
    ddir = tmp_path / "run"
    (ddir / "0001-khep1.delp").mkdir(parents=True)
    r = invoke("simulate", "fig1a", "--max-steps", "50", "--dump-dir", str(ddir))
    assert_refused(r, "already holds .delp files")
    r = invoke("simulate", "fig1a", "--max-steps", "50", "--dump-dir", str(ddir), "--force")
    assert_refused(r, f"cannot write {ddir / '0001-khep1.delp'}")
    assert not [p for p in ddir.iterdir() if p.name.endswith(".tmp")]


def test_study_refuses_one_file_for_both_outputs(tmp_path):
    out = tmp_path / "s.out"
    r = invoke("arena", "study", "--arenas", "1", "--boxes", "1", "--levels", "0", "-q",
               "--svg", str(out), "--markdown", str(tmp_path / "." / "s.out"))
    assert_refused(r, "the same file")
    assert not out.exists()
