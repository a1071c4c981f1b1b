"""Shared by the presentation tests (tests/test_present.py, tests/test_text.py): running `delp` in process
with plain output, and rendering a rich renderable to text."""

from __future__ import annotations

import io
import re
from pathlib import Path

from click.testing import CliRunner
from rich.console import Console

from delp.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "programs" / "paper"
CLASSIC = ROOT / "programs" / "classic"
ENV = {"NO_COLOR": "1", "FORCE_COLOR": None, "TTY_COMPATIBLE": None, "COLUMNS": None}


def run(args, env=ENV, charset="utf-8") -> str:
    result = CliRunner(env=env, charset=charset).invoke(cli, [str(a) for a in args], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.output


def render(renderable, width=100) -> str:
    buf = io.StringIO()
    Console(file=buf, width=width, color_system=None, highlight=False, force_terminal=False).print(renderable)
    return buf.getvalue()


def names_defined(text: str) -> dict[str, str]:
    """The arguments an explanation defines, by name: ``{"A1": "choose(box1)", ...}``."""
    return dict(re.findall(r"^  (A\d+) for (.+?)(?::| \(concluded)", text, re.M))
