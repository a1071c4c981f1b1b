"""delp.source: only regular files and standard input are read, within the input cap; bad UTF-8 is
reported at its line and column."""

from __future__ import annotations

import io
import os
import pickle

import pytest

from delp import BudgetExceeded, ContradictoryStrictPart, DelpSyntaxError, Interrupted, Position, Program, ProgramError
from delp.source import InputCap, InputTooLarge, decode, read_file, read_stdin


def test_a_regular_file_is_read(tmp_path):
    f = tmp_path / "p.delp"
    f.write_text("p.\n", encoding="utf-8")
    assert read_file(f) == "p.\n"


def test_a_leading_byte_order_mark_is_dropped():
    assert decode("\ufeffp.".encode("utf-8"), "x") == "p."


@pytest.mark.parametrize(
    "data, line, column",
    [
        (b"\xff", 1, 1),
        (b"p.\nq(\xff).", 2, 3),
        # columns count characters, not bytes: "é" is two bytes and one column
        ("p.\n\u00e9\u00e9".encode("utf-8") + b"\xfe", 2, 3),
        (b"a.\nb.\nc.\x80", 3, 3),
    ],
)
def test_a_bad_byte_is_reported_at_its_line_and_column(data, line, column):
    with pytest.raises(ProgramError) as e:
        decode(data, "f.delp")
    assert e.value.position == Position("f.delp", line, column)
    assert "not UTF-8" in str(e.value) and "hint:" in str(e.value)


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(ProgramError, match="it is a directory"):
        Program.from_files([tmp_path])


def test_a_character_device_is_refused():
    with pytest.raises(ProgramError, match="character device"):
        Program.from_files(["/dev/zero"])


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    # the open is non-blocking and the kind is checked on the open descriptor: no hang
    with pytest.raises(ProgramError, match="FIFO"):
        Program.from_files([fifo])


def test_an_include_of_a_special_file_names_the_include(tmp_path):
    main = tmp_path / "main.delp"
    main.write_text('p.\n#include "/dev/zero".\n', encoding="utf-8")
    with pytest.raises(ProgramError) as e:
        Program.from_files([main])
    assert e.value.position is not None and e.value.position.line == 2
    assert "character device" in str(e.value)


def test_a_file_over_the_cap_is_refused_before_it_is_read(tmp_path):
    f = tmp_path / "big.delp"
    f.write_text("p.\n" * 100, encoding="utf-8")
    with pytest.raises(InputTooLarge, match="input cap of 100 bytes") as e:
        Program.from_files([f], max_input_bytes=100)
    assert "--max-input-bytes" in str(e.value)
    # at the cap exactly (300 bytes) it is read: the program keeps every clause as written, 100 facts p.
    assert len(Program.from_files([f], max_input_bytes=300).rules) == 100


def test_the_cap_counts_every_file_of_a_program(tmp_path):
    # a diamond of includes cannot multiply the input: each file read counts against one cap
    (tmp_path / "leaf.delp").write_text("q.\n" * 20, encoding="utf-8")  # 60 bytes
    (tmp_path / "main.delp").write_text('#include "leaf.delp".\n#include "leaf.delp".\n', encoding="utf-8")
    with pytest.raises(InputTooLarge, match="counting every file"):
        Program.from_files([tmp_path / "main.delp"], max_input_bytes=150)
    assert len(Program.from_files([tmp_path / "main.delp"], max_input_bytes=200).rules) == 40


def test_standard_input_is_read_within_the_cap():
    cap = InputCap(10)
    assert read_stdin(cap, io.BytesIO(b"p.\n")) == "p.\n"
    with pytest.raises(InputTooLarge):
        # an endless stream (a device redirected to standard input) is read no further than the cap
        read_stdin(InputCap(1000), _Endless())


class _Endless(io.RawIOBase):
    def readable(self) -> bool:
        return True

    def readinto(self, b) -> int:
        b[: len(b)] = b"\0" * len(b)
        return len(b)


def test_a_text_handed_in_counts_against_the_cap():
    with pytest.raises(InputTooLarge):
        Program.from_text("p." * 100, max_input_bytes=50)


def test_includes_can_be_refused():
    with pytest.raises(ProgramError, match="#include is not allowed here"):
        Program.from_text('#include "x.delp".', includes=False)


def test_includes_nested_too_deep_are_refused(tmp_path):
    for i in range(70):
        (tmp_path / f"f{i}.delp").write_text(f'p{i}.\n#include "f{i + 1}.delp".\n', encoding="utf-8")
    (tmp_path / "f70.delp").write_text("end.\n", encoding="utf-8")
    with pytest.raises(ProgramError, match="nested more than 64"):
        Program.from_files([tmp_path / "f0.delp"])


@pytest.mark.parametrize(
    "error",
    [
        DelpSyntaxError("unexpected name 'x'", Position("f.delp", 2, 3), "p x.", ["'.'"], "is a ',' missing?"),
        ProgramError("bad", Position("f.delp", 1, 1), hint="fix it"),
        InputTooLarge("too big", None, hint="raise it"),
        BudgetExceeded("arguments built", 10, "raise --max-arguments"),
        ContradictoryStrictPart(lambda: "Π derives p and ~p"),
        Interrupted(),
    ],
)
def test_errors_survive_pickling_whole(error):
    # worker processes (the arena study, a server's workers) send errors back pickled: type, message,
    # position and hint must arrive intact, not as one rendered string
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error)
    for attr in ("position", "hint", "what", "limit", "exit_code"):
        assert getattr(back, attr, None) == getattr(error, attr, None)
