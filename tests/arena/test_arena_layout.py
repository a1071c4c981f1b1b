"""Layout rules of the arena package: one engine adapter, package data present."""

from __future__ import annotations

import re
from pathlib import Path

import delp.arena

ARENA = Path(delp.arena.__file__).parent


def test_only_decide_talks_to_the_engine():
    for f in sorted(ARENA.glob("*.py")):
        text = f.read_text()
        uses = re.findall(r"^\s*(?:from delp(?:\.\w+)* import .*|import delp\b.*)$", text, re.M)
        uses = [u.strip() for u in uses if "delp.arena" not in u]
        if f.name == "decide.py":
            assert uses, "decide.py is the adapter"
        elif f.name == "remote.py":  # the adapter over `delp serve`: it only reads the rules, to check and replay them
            assert uses == ["from delp import Program", "from delp import ContradictoryStrictPart, Program"], uses
        elif f.name == "errors.py":
            assert uses == ["from delp.errors import DelpError"]  # the base class only
        elif f.name == "scenario.py":  # reads files as delp does (delp.source): not the engine
            assert uses == ["from delp.errors import ProgramError",
                            "from delp.source import DEFAULT_MAX_INPUT_BYTES, InputCap, InputTooLarge, read_file"], uses
        elif f.name == "cli.py":
            assert all(u == "from delp import DelpError" for u in uses), uses
        else:
            assert uses == [], f"{f.name} imports the engine: {uses}"


def test_presets_are_package_data():
    names = sorted(p.name for p in (ARENA / "scenarios").glob("*.toml"))
    assert names == ["fig1a.toml", "fig1b.toml", "fig1c.toml"]
