"""Text layout with rich: chunks that wrap to the width with a hanging indent, prose, and ASCII-only output.

Lines break only between chunks, so a literal such as ``pref(box1, box3)`` stays whole where it can.
"""

from __future__ import annotations

from typing import Sequence

from rich.cells import cell_len
from rich.console import Console, ConsoleOptions, RenderResult
from rich.measure import Measurement
from rich.text import Text

Piece = tuple[str, str]  # (text, style): an unbreakable chunk, including the separator that follows it


class Hanging:
    """Chunks laid out greedily to the available width; continuation lines start at column ``hang``.

    Lines break only between chunks (a literal stays whole); a chunk wider than a line is folded.  When
    ``hang`` would leave less than 40% of the width, continuation lines use ``fallback`` instead.
    """

    def __init__(self, pieces: Sequence[Piece], indent: int = 0, hang: int | None = None, fallback: int | None = None):
        self.pieces = [(t, s) for t, s in pieces if t]
        self.indent = indent
        self.hang = indent + 4 if hang is None else hang
        self.fallback = indent + 4 if fallback is None else fallback

    def plain(self) -> str:
        return " " * self.indent + "".join(t for t, _ in self.pieces).rstrip()

    def layout(self, width: int) -> Text:
        width = max(width, 8)
        longest = max((cell_len(t.strip()) for t, _ in self.pieces[1:]), default=0)
        hang = self.hang
        if hang > width * 0.6 or hang + longest > width:
            hang = self.fallback
        if hang > width - 12 or hang + longest > width:
            hang = min(self.indent, width // 3)
        out = Text(no_wrap=False, overflow="fold")
        line = Text(" " * min(self.indent, width // 2))
        used = line.cell_len
        fresh = True
        for t, s in self.pieces:
            w = cell_len(t.rstrip())
            if not fresh and used + w > width:
                line.rstrip()
                out.append_text(line)
                out.append("\n")
                line = Text(" " * hang)
                used = hang
                t = t.lstrip()
                w = cell_len(t.rstrip())
            line.append(t, style=s or None)
            used += cell_len(t)
            fresh = False
        line.rstrip()
        out.append_text(line)
        return out

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.layout(options.max_width)

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        total = self.indent + sum(cell_len(t) for t, _ in self.pieces)
        longest = max((cell_len(t) for t, _ in self.pieces), default=0)
        return Measurement(min(longest + self.hang, total), total)


def words(text: str, style: str = "") -> list[Piece]:
    """Prose as chunks, one word each (with its trailing space); a literal such as pref(box1, box3) is one
    chunk (a '(' right after a name opens a group that spaces do not split)."""
    out: list[Piece] = []
    cur: list[str] = []
    depth = 0
    prev = " "
    for ch in text:
        if ch == "(" and (depth or prev.isalnum() or prev == "_"):
            depth += 1
        elif ch == ")" and depth:
            depth -= 1
        if ch == " " and not depth:
            if cur:
                out.append(("".join(cur) + " ", style))
                cur = []
        else:
            cur.append(ch)
        prev = ch
    if cur:
        out.append(("".join(cur), style))
    return out


def prose(text: str, style: str = "", indent: int = 0, hang: int | None = None) -> Hanging:
    return Hanging(words(text, style), indent, indent + 2 if hang is None else hang)


class AsciiOnly:
    """Render a renderable as if the terminal could only show ASCII (rich Trees then use ASCII guides)."""

    def __init__(self, renderable) -> None:
        self.renderable = renderable

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        opts = options.copy()
        opts.encoding = "ascii"
        yield from console.render(self.renderable, opts)

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        return Measurement.get(console, options, self.renderable)

