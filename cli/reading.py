"""Reading REPL input as text: which characters are code, where statements start and end, and how a piece
of an input is parsed so that error positions point into the input itself.

No engine, no terminal: `cli.session` decides when an input is complete with these, `cli.commands` reads
the arguments of commands with them, and `cli.terminal` completes and highlights with them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterator

COMMAND = re.compile(r"\s*:([A-Za-z?]*)")  # a ':' command at the start of an input, and its name


def code_chars(text: str) -> Iterator[tuple[int, str]]:
    """(index, character) of the characters of ``text`` that are code: not in a comment or a string.

    A string is yielded as its opening quote only (so a '.' or '%' inside it is not seen).  An
    unterminated block comment or string swallows the rest of the text.
    """
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "%":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
            continue
        if c == '"':
            yield i, c
            i += 1
            while i < n and text[i] not in '"\n':
                i += 2 if text[i] == "\\" else 1
            i += 1
            continue
        yield i, c
        i += 1


def open_construct(text: str) -> bool:
    """True if ``text`` ends inside a block comment or a string."""
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "%":
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                return True
            i = j + 2
        elif c == '"':
            i += 1
            while i < n and text[i] not in '"\n':
                i += 2 if text[i] == "\\" else 1
            if i >= n:
                return True
            i += 1
        else:
            i += 1
    return False


def ends_with_dot(text: str) -> bool:
    """True if the last character of code in ``text`` is a '.' (not one in a comment or a string)."""
    if open_construct(text):
        return False
    last = ""
    for _i, c in code_chars(text):
        if not c.isspace():
            last = c
    return last == "."


def is_blank(text: str) -> bool:
    """True if ``text`` holds nothing but spaces and comments."""
    return all(c.isspace() for _i, c in code_chars(text))


def statement_spans(text: str, start: int = 0, end: int | None = None) -> list[tuple[int, int]]:
    """[start, end) spans of the statements of text[start:end], each ending with its '.' (the last one
    may lack it); blank pieces and comments are left out."""
    end = len(text) if end is None else end
    spans: list[tuple[int, int]] = []
    begin = None
    for i, c in code_chars(text[:end]):
        if i < start:
            continue
        if begin is None:
            if c.isspace():
                continue
            begin = i
        if c == ".":
            spans.append((begin, i + 1))
            begin = None
    if begin is not None:
        spans.append((begin, end))
    return spans


def paren_depth(text: str) -> int:
    """How many parentheses are open at the end of ``text`` (a '.' closes them all)."""
    depth = 0
    for _i, c in code_chars(text):
        if c == "(":
            depth += 1
        elif c == ")":
            depth = max(depth - 1, 0)
        elif c == ".":
            depth = 0
    return depth


@dataclass(frozen=True)
class Input:
    """One complete input (perhaps several lines), where it came from, and how to parse a piece of it so
    that error positions point into the input itself (``<stdin>:LINE:COLUMN`` when piped)."""

    text: str
    source: str = "<input>"
    line: int = 1  # line of the source where the input starts

    def masked(self, start: int, end: int | None = None) -> str:
        """text[start:end], preceded by blank lines and spaces so that positions are those of the source."""
        end = len(self.text) if end is None else end
        before = "".join(c if c == "\n" else " " for c in self.text[:start])
        return "\n" * (self.line - 1) + before + self.text[start:end]

    def line_of(self, index: int) -> int:
        return self.line + self.text.count("\n", 0, index)
