"""A study's checkpoint: every finished run appended as one JSON line, so that an interrupted study resumes.

The file (``delp arena study --checkpoint FILE``) is JSON lines:

* the first line names the study: ``{"delp-arena-study-checkpoint": 1, "params": {...}}``, the parameters
  every run depends on (seeds, robot counts, levels, box counts, policies, step bound, engine budget,
  criterion, and a SHA-256 of the rules read);
* every further line is one finished run: ``{"boxes": B, "policy": P, "seed": S, "level": L, "run": {...}}``
  (``run``: :meth:`RunSummary.to_dict`, its wall-clock fields included).

Each line is written whole with one ``write``, then flushed and ``fsync``'d, before the next run is
recorded, so a crash loses at most the line being written.  On reading, a last line that does not parse or
has no newline (a torn write) is dropped, the file cut back to the last whole line, and that run is redone;
a bad line anywhere else, or a first line of another study, is refused (:class:`~.errors.ArenaError`,
field ``--checkpoint``).  While a study appends to it, the file is locked (``flock``): a second study on
the same file is refused instead of interleaving its lines.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import IO, Any

from .errors import ArenaError

MAGIC = "delp-arena-study-checkpoint"
VERSION = 1
FIELD = "--checkpoint"

RunKey = tuple[int, str, int, int]  # (boxes, policy description, seed, level)


def _describe(params: dict, other: dict) -> str:
    diff = [k for k in sorted(set(params) | set(other)) if params.get(k) != other.get(k)]
    parts = []
    for k in diff[:4]:
        here, there = params.get(k), other.get(k)
        parts.append(f"{k} {_short(there)} there, {_short(here)} here")
    return "; ".join(parts) + ("; ..." if len(diff) > 4 else "")


def _short(v: Any) -> str:
    s = json.dumps(v, ensure_ascii=False)
    return s if len(s) <= 40 else s[:37] + "..."


class Checkpoint:
    """An open checkpoint file: the runs it already holds (`done`) and `append` for new ones."""

    def __init__(self, path: str | os.PathLike, params: dict) -> None:
        self.path = Path(path)
        self.params = params
        self.done: dict[RunKey, dict] = {}
        self.dropped_torn_line = False
        self._f: IO[bytes] | None = None
        self._open()

    # --- reading ------------------------------------------------------------------------------------------
    def _open(self) -> None:
        try:
            created = not self.path.exists()
            f = open(self.path, "a+b")
        except OSError as e:
            raise ArenaError(f"cannot open {self.path}: {e.strerror or e}", FIELD) from None
        try:
            self._lock(f)
            f.seek(0)
            data = f.read()
            good = self._parse(data)
            if good < len(data):  # a torn last line: cut it off, so the next line starts on a line of its own
                f.truncate(good)
                self.dropped_torn_line = True
            if good == 0:  # new, empty, or nothing whole in it: start with the header
                f.truncate(0)
                self._write(f, {MAGIC: VERSION, "params": self.params})
            else:
                os.fsync(f.fileno())
        except BaseException:
            f.close()
            raise
        if created:
            self._fsync_dir()
        self._f = f

    @staticmethod
    def _lock(f: IO[bytes]) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no lock
            return
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ArenaError(f"{f.name} is in use by another study (it is locked); wait for it, or give another file",
                             FIELD) from None
        except OSError:  # pragma: no cover - a file system without locks
            pass

    def _parse(self, data: bytes) -> int:
        """Read the header and the runs; return the length of the whole lines that parsed (the rest is torn)."""
        pos = 0
        lineno = 0
        while pos < len(data):
            end = data.find(b"\n", pos)
            last = end == -1 or end == len(data) - 1
            line = data[pos:] if end == -1 else data[pos:end]
            lineno += 1
            try:
                if end == -1:
                    raise ValueError("no newline")
                doc = json.loads(line.decode("utf-8"))
                if not isinstance(doc, dict):
                    raise ValueError("not an object")
            except (ValueError, UnicodeDecodeError):
                if lineno == 1 and not (last and self._header_prefix(line)):
                    raise ArenaError(f"{self.path} is not a checkpoint of delp arena study; give another file",
                                     FIELD) from None
                if last:
                    return pos  # torn (a crash while it was written): dropped, redone
                raise ArenaError(f"{self.path}:{lineno}: not a checkpoint line (the file is damaged); "
                                 "give another file", FIELD) from None
            if lineno == 1:
                self._check_header(doc)
            else:
                self._add(doc, lineno)
            pos = end + 1
        return pos

    @staticmethod
    def _header_prefix(line: bytes) -> bool:
        """A torn first line that is the start of a header (anything else is some other file: kept)."""
        prefix = ('{"' + MAGIC + '"').encode()
        return line[: len(prefix)] == prefix[: len(line)]

    def _check_header(self, doc: dict) -> None:
        if doc.get(MAGIC) != VERSION or not isinstance(doc.get("params"), dict):
            raise ArenaError(f"{self.path} is not a checkpoint of delp arena study; give another file", FIELD)
        if doc["params"] != self.params:
            raise ArenaError(f"{self.path} is the checkpoint of a study with other parameters "
                             f"({_describe(self.params, doc['params'])}); run that study again to resume it, "
                             "or give another file", FIELD)

    def _add(self, doc: dict, lineno: int) -> None:
        try:
            run = doc["run"]
            if not isinstance(run, dict):
                raise ValueError
            key = (int(doc["boxes"]), str(doc["policy"]), int(run["seed"]), int(run["level"]))
            if int(doc["seed"]) != key[2] or int(doc["level"]) != key[3]:
                raise ValueError
        except (KeyError, TypeError, ValueError):
            raise ArenaError(f"{self.path}:{lineno}: not a run of a study (the file is damaged); give another file",
                             FIELD) from None
        self.done.setdefault(key, run)  # a run recorded twice (two sessions raced): the first one counts

    # --- writing ------------------------------------------------------------------------------------------
    def append(self, key: RunKey, run: dict) -> None:
        """Record a finished run: one line, written whole, flushed and fsync'd."""
        assert self._f is not None, "closed"
        boxes, policy, seed, level = key
        self._write(self._f, {"boxes": boxes, "policy": policy, "seed": seed, "level": level, "run": run})
        self.done.setdefault(key, run)

    def _write(self, f: IO[bytes], doc: dict) -> None:
        line = (json.dumps(doc, ensure_ascii=False, separators=(",", ":")) + "\n").encode("utf-8")
        try:
            f.seek(0, os.SEEK_END)
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
        except OSError as e:
            raise ArenaError(f"cannot write {self.path}: {e.strerror or e}", FIELD) from None

    def _fsync_dir(self) -> None:
        try:
            fd = os.open(self.path.absolute().parent, os.O_RDONLY)
        except OSError:  # pragma: no cover
            return
        try:
            os.fsync(fd)
        except OSError:  # pragma: no cover - not every file system syncs directories
            pass
        finally:
            os.close(fd)

    def close(self) -> None:
        if self._f is not None:
            self._f.close()  # closing releases the lock
            self._f = None

    def __enter__(self) -> "Checkpoint":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
