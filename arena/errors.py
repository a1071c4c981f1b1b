"""The arena's user-facing error: names the offending field, reads well, subclasses ``delp.DelpError``."""

from __future__ import annotations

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
