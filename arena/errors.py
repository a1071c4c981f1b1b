"""The arena's user-facing error: names the offending field, reads well, subclasses ``delp.DelpError``."""

from __future__ import annotations

import os

from delp.errors import DelpError


class ArenaError(DelpError):
    """A bad scenario, an impossible world or a bad arena option.

    ``str()`` reads ``source: field: message`` (``source`` and ``field`` omitted when unknown), e.g.
    ``fig.toml: boxes[2].on: box 'box3' (small) cannot carry 'box1' (medium): a box is never on a smaller box``.
    """

    exit_code = 2

    def __init__(self, message: str, field: str | None = None, source: str | None = None) -> None:
        self.message = message
        self.field = field
        self.source = source
        super().__init__(self._render())

    def _render(self) -> str:
        parts = [p for p in (self.source, self.field) if p]
        return ": ".join(parts + [self.message])

    def with_source(self, source: str) -> "ArenaError":
        return ArenaError(self.message, self.field, source)


class ArenaInputError(ArenaError):
    """A scenario file that cannot be read: missing, not a regular file (a directory, FIFO, device or
    socket), larger than the input cap, or not UTF-8 (``FILE:LINE:COLUMN: not UTF-8 text: ...``).

    Exit code 1, as for every file delp cannot read (docs/cli.md); a scenario that reads but is wrong is
    an `ArenaError` (exit code 2).  ``hint``, if any, is shown on a second line."""

    exit_code = 1

    def __init__(self, message: str, field: str | None = None, source: str | None = None,
                 hint: str | None = None) -> None:
        self.hint = hint
        super().__init__(message, field, source)

    def _render(self) -> str:
        return super()._render() + (f"\nhint: {self.hint}" if self.hint else "")

    def with_source(self, source: str) -> "ArenaError":
        return ArenaInputError(self.message, self.field, source, self.hint)


class StudyInterrupted(DelpError):
    """Ctrl-C during a study (`delp.arena.study`): how many of its runs had finished, and where they are
    recorded if a checkpoint was given.  Exit code 130, as for a process ended by SIGINT."""

    exit_code = 130

    def __init__(self, done: int, total: int, checkpoint: str | os.PathLike | None = None) -> None:
        self.done = done
        self.total = total
        self.checkpoint = checkpoint
        msg = f"interrupted: {done} of {total} runs finished"
        if checkpoint is not None:
            msg += f" (recorded in {checkpoint}: the same command resumes the study)"
        super().__init__(msg)

    def __reduce__(self):
        return (type(self), (self.done, self.total, self.checkpoint))
