"""Reading what a user hands delp: regular files and standard input only, within a size cap.

Every program text, included file, REPL ``:load`` and arena scenario is read through `read_file` or
`read_stdin`, so that no input can make delp read without end (``/dev/zero``), hang (a FIFO with no
writer) or exhaust memory (a file of gigabytes).  A device, FIFO, socket or directory is refused with a
clear error; so is an input larger than the cap (`DEFAULT_MAX_INPUT_BYTES`, raised with
``--max-input-bytes`` on the command line).  The cap is a total over everything read for one program
(`InputCap`): a diamond of ``#include`` lines cannot multiply it.

Text must be UTF-8; the first bad byte is reported at its line and column.
"""

from __future__ import annotations

import os
import stat
import sys
from typing import BinaryIO

from .errors import ProgramError
from .terms import Position

DEFAULT_MAX_INPUT_BYTES = 64 * 1024 * 1024  # 64 MiB over all the files of one program
_CHUNK = 1 << 20


class InputTooLarge(ProgramError):
    """An input (or the inputs of one program together) larger than the input cap."""


class InputCap:
    """The bytes still allowed for one program's inputs (files, includes, standard input)."""

    __slots__ = ("limit", "used")

    def __init__(self, limit: int = DEFAULT_MAX_INPUT_BYTES) -> None:
        if limit < 1:
            raise ValueError("the input cap must be positive")
        self.limit = limit
        self.used = 0

    @property
    def left(self) -> int:
        return self.limit - self.used

    def take(self, n: int, what: str, position: Position | None) -> None:
        self.used += n
        if self.used > self.limit:
            raise InputTooLarge(
                f"cannot read {what}: the input is larger than the input cap of {self.limit:,} bytes"
                + (" (counting every file of the program)" if self.used > n else ""),
                position,
                hint="raise the cap with --max-input-bytes",
            )


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_bytes(path: str | os.PathLike, cap: InputCap, position: Position | None = None, what: str = "") -> bytes:
    """The bytes of a regular file, counted against ``cap``.  Raises `ProgramError` (``position``: where
    the file was named, e.g. an ``#include``) for a missing file, a special file or an input too large.

    The file is opened without blocking (a FIFO with no writer does not hang the open) and checked with
    ``fstat`` on the open descriptor, so no other file can be swapped in between the check and the read."""
    shown = what or str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise ProgramError(f"cannot read {shown}: no such file", position) from None
    except IsADirectoryError:
        raise ProgramError(f"cannot read {shown}: it is a directory", position,
                           hint="delp reads only regular files (and standard input where '-' is accepted)") from None
    except OSError as e:
        raise ProgramError(f"cannot read {shown}: {e.strerror or e}", position) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ProgramError(
                f"cannot read {shown}: it is {_kind(st.st_mode)}",
                position,
                hint="delp reads only regular files (and standard input where '-' is accepted)",
            )
        if st.st_size > cap.left:
            cap.take(st.st_size, shown, position)  # raises
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            return _read_capped(f, cap, shown, position)
    except OSError as e:
        raise ProgramError(f"cannot read {shown}: {e.strerror or e}", position) from None
    finally:
        if fd >= 0:
            os.close(fd)


def _read_capped(f: BinaryIO, cap: InputCap, shown: str, position: Position | None) -> bytes:
    """Read to the end, but never more than the cap allows (a file may grow while it is read)."""
    parts: list[bytes] = []
    while True:
        chunk = f.read(min(_CHUNK, cap.left + 1))
        if not chunk:
            return b"".join(parts)
        cap.take(len(chunk), shown, position)
        parts.append(chunk)


def decode(data: bytes, source: str) -> str:
    """UTF-8 text (a leading byte-order mark dropped); a bad byte is an error at its line and column."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        start_of_line = data.rfind(b"\n", 0, e.start) + 1
        column = len(data[start_of_line:e.start].decode("utf-8", errors="replace")) + 1
        bad = data[e.start:e.end]
        raise ProgramError(
            f"not UTF-8 text: the byte {bad[:1].hex(' ')} ({e.reason})",
            Position(source, line, column),
            hint="save the file as UTF-8",
        ) from None
    return text[1:] if text.startswith("\ufeff") else text


def read_file(path: str | os.PathLike, cap: InputCap | None = None, position: Position | None = None,
              shown: str | None = None) -> str:
    """The UTF-8 text of a regular file, within ``cap`` (a fresh default cap if none is given)."""
    cap = cap if cap is not None else InputCap()
    name = shown if shown is not None else str(path)
    return decode(read_bytes(path, cap, position, name), name)


def read_stdin(cap: InputCap | None = None, stream: BinaryIO | None = None) -> str:
    """Standard input as UTF-8 text, within ``cap``.  Whatever standard input is (a pipe, a file, a
    device redirected to it), no more than the cap is read."""
    cap = cap if cap is not None else InputCap()
    f = stream if stream is not None else sys.stdin.buffer
    return decode(_read_capped(f, cap, "standard input", None), "<stdin>")


def check_text(text: str, cap: InputCap, source: str) -> None:
    """Count a text handed in directly (`Program.from_text`, a request body) against ``cap``: its UTF-8
    size, bounded by 4 bytes per character so that no encoding is done for small texts."""
    n = len(text)
    if 4 * n > cap.left:
        n = len(text.encode("utf-8", errors="surrogatepass"))
    cap.take(n, source, None)
