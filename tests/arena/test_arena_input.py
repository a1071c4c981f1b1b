"""Hostile scenario files (issue 17): read through delp.source, reported as clear errors (exit code 1,
the file named, no traceback), never read without end, never hanging."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from delp.arena import scenario as scenario_module
from delp.arena.errors import ArenaError, ArenaInputError
from delp.arena.scenario import load, load_file
from delp.cli.main import cli

GOOD = '[[robots]]\nname = "khep1"\nx = 40\ny = 60\n'


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def delp_subprocess(*args):
    """`delp ...` in a child process; the timeout only turns a regression (a hang) into a failure."""
    return subprocess.run([sys.executable, "-m", "delp.cli.main", *args], capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)


def assert_clear_error(r, *words):
    assert r.exit_code == 1, r.output
    assert "Traceback" not in r.output and "internal error" not in r.output
    for w in words:
        assert w in r.output


@pytest.mark.parametrize("command", [("simulate",), ("arena", "show"), ("arena", "dump"), ("arena", "decide")])
def test_non_utf8_scenario_is_reported_at_line_and_column(tmp_path, command):
    f = tmp_path / "bad.toml"
    f.write_bytes(GOOD.encode() + b'# caf\xc3\xa9 \xe9\n')
    r = invoke(*command, str(f))
    assert_clear_error(r, f"{f}:5:8: not UTF-8 text: the byte e9", "save the file as UTF-8")


def test_bom_and_two_bytes_of_garbage(tmp_path):
    f = tmp_path / "a.toml"
    f.write_bytes(b"\xff\xfe")
    assert_clear_error(invoke("simulate", str(f)), f"{f}:1:1: not UTF-8 text: the byte ff")
    f.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())  # a UTF-8 byte-order mark is fine
    r = invoke("arena", "show", str(f))
    assert r.exit_code == 0 and "khep1" in r.output


def test_a_directory_is_not_a_scenario(tmp_path):
    d = tmp_path / "scen.toml"
    d.mkdir()
    r = invoke("arena", "show", str(d))
    assert_clear_error(r, str(d), "it is a directory, not a regular file", "preset")
    assert "no preset of that name" not in r.output


def test_a_directory_named_like_a_preset_does_not_hide_the_preset(tmp_path, monkeypatch):
    (tmp_path / "fig1a").mkdir()
    monkeypatch.chdir(tmp_path)
    r = invoke("arena", "show", "fig1a")
    assert r.exit_code == 0 and "box4" in r.output


def test_dev_zero_is_refused_not_read():
    r = delp_subprocess("simulate", "/dev/zero", "--max-steps", "1")
    assert r.returncode == 1, r.stderr
    assert "/dev/zero" in r.stderr and "character device, not a regular file" in r.stderr
    assert "Traceback" not in r.stderr and "no preset" not in r.stderr


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this system")
def test_a_fifo_without_writer_does_not_hang(tmp_path):
    fifo = tmp_path / "scenario.toml"
    os.mkfifo(fifo)
    r = delp_subprocess("arena", "show", str(fifo))
    assert r.returncode == 1, r.stderr
    assert str(fifo) in r.stderr and "FIFO (named pipe), not a regular file" in r.stderr
    # in-process too (the open is non-blocking)
    with pytest.raises(ArenaInputError, match="FIFO"):
        load(fifo)


def test_over_cap_scenario(tmp_path, monkeypatch):
    f = tmp_path / "big.toml"
    f.write_text(GOOD + "# " + "x" * 2000 + "\n")
    monkeypatch.setattr(scenario_module, "MAX_SCENARIO_BYTES", 1000)
    r = invoke("simulate", str(f))
    assert_clear_error(r, str(f), "larger than the input cap of 1,000 bytes")
    # under the cap it reads
    monkeypatch.setattr(scenario_module, "MAX_SCENARIO_BYTES", 10_000)
    assert invoke("arena", "show", str(f)).exit_code == 0
    with pytest.raises(ArenaInputError, match="input cap of 100 bytes"):
        load_file(f, max_input_bytes=100)


def test_dangling_link_and_nothing_written(tmp_path):
    link = tmp_path / "gone.toml"
    link.symlink_to(tmp_path / "nowhere.toml")
    out = tmp_path / "out.delp"
    r = invoke("arena", "dump", str(link), "-o", str(out))
    assert_clear_error(r, str(link), "no such file")
    assert not out.exists()


def test_input_errors_are_arena_errors_with_exit_code_1_and_scenario_errors_keep_2():
    assert issubclass(ArenaInputError, ArenaError) and ArenaInputError.exit_code == 1
    assert ArenaError.exit_code == 2
    r = invoke("arena", "show", "fig9z")  # neither a file nor a preset: as before
    assert r.exit_code == 2 and "no preset of that name" in r.output


def _rules_dir(tmp_path, rules: bytes | None):
    d = tmp_path / "rules"
    d.mkdir()
    if rules is not None:
        (d / "rules.delp").write_bytes(rules)
    return d


@pytest.mark.parametrize("command", [("simulate", "fig1a"), ("arena", "decide", "fig1a"),
                                     ("arena", "study", "--arenas", "1", "--boxes", "1", "--levels", "0", "-q", "-j", "2")])
def test_a_non_utf8_rules_file_is_reported_once_at_line_and_column(tmp_path, command):
    d = _rules_dir(tmp_path, b"a.\n\xff\n")
    r = invoke(*command, "--rules", str(d))
    assert_clear_error(r, f"{d / 'rules.delp'}:2:1: error: not UTF-8 text: the byte ff")
    assert "error: error:" not in r.output


def test_a_rules_file_that_is_a_fifo_or_a_directory_is_named_not_missing(tmp_path):
    d = _rules_dir(tmp_path, None)
    (d / "rules.delp").mkdir()
    r = invoke("arena", "decide", "fig1a", "--rules", str(d))
    assert_clear_error(r, str(d / "rules.delp"), "it is a directory")
    if hasattr(os, "mkfifo"):
        (d / "rules.delp").rmdir()
        os.mkfifo(d / "rules.delp")
        r = invoke("simulate", "fig1a", "--rules", str(d))
        assert_clear_error(r, str(d / "rules.delp"), "it is a FIFO")


def _scenario_text(size: float = 100, boxes: int = 0, robots: int = 1) -> str:
    text = f"[arena]\nsize = {size}\n" + GOOD * robots
    return text + "".join(f'[[boxes]]\nname = "b{i}"\nsize = "small"\nx = 5\ny = 5\n' for i in range(boxes))


@pytest.mark.parametrize("text, words", [
    (_scenario_text(size=1e7), "arena.size: must be in (0, 1000] (cm), got 1e+07"),
    (_scenario_text(boxes=scenario_module.MAX_BOXES + 1), "boxes: 1001 boxes: a scenario has at most 1000"),
    (_scenario_text(robots=scenario_module.MAX_ROBOTS + 1), "robots: 101 robots: a scenario has at most 100"),
    ("a = " + "[" * 100_000 + "]" * 100_000 + "\n", "nested too deeply"),
    ("a = " + "{b = " * 50_000 + "1" + "}" * 50_000 + "\n", "nested too deeply"),
])
def test_a_scenario_too_large_to_draw_or_plan_is_refused(tmp_path, text, words):
    # the map, the SVG and the planner grow with the arena's area, the checks with the objects squared:
    # a few bytes of TOML must not exhaust the machine; tomllib's recursion is no internal error
    f = tmp_path / "huge.toml"
    f.write_text(text)
    r = invoke("arena", "show", str(f))
    assert r.exit_code == 2, r.output
    assert f"{f}: " in r.output and words in r.output and "internal error" not in r.output


def test_error_messages_quote_values_briefly(tmp_path):
    f = tmp_path / "long.toml"
    f.write_text("name = [" + ", ".join(["1"] * 100_000) + "]\n")
    r = invoke("arena", "show", str(f))
    assert r.exit_code == 2 and "name: must be a string, got [1, 1, 1, 1, ...]" in r.output
    f.write_text("x" * 100_000 + " = 1\n")
    r = invoke("arena", "show", str(f))
    assert r.exit_code == 2 and "unknown key" in r.output and len(r.output) < 400
