"""Which build of the engine runs: `delp --version` says it, and it is the build the tests were meant for.

`pip install .` compiles the engine's modules with mypyc (setup.py); an editable install, DELP_COMPILE=0 or
a machine without a C compiler gives the pure Python engine.  The whole suite runs on both builds in CI
(.ci/run); the answers, trees and work counts are the recorded ones on both (tests/snapshots, the golden
tests), so both builds agree.  CI sets DELP_EXPECT_BUILD to the build it installed, so a compiled run that
silently imported the pure sources (the source tree shadowing the installed package) fails here.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import os
import pkgutil
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import delp
from delp.build import describe_build, engine_build

# the modules setup.py compiles: all but these (setup.py's INTERPRETED)
NOT_COMPILED = {"__init__", "__main__", "build", "interrupts"}


def _is_extension(module) -> bool:
    return (getattr(module, "__file__", None) or "").endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES))


def _engine_modules() -> list:
    names = [m.name for m in pkgutil.iter_modules(delp.__path__) if not m.ispkg and m.name not in NOT_COMPILED]
    # the shared library of a compiled build holds the modules' code; it is not an engine module itself
    names = [n for n in names if not n.endswith("__mypyc")]
    assert "reasoner" in names and "grounding" in names, names
    return [importlib.import_module(f"delp.{n}") for n in names]


def test_every_engine_module_is_of_the_same_build():
    # a half-compiled engine (some modules .so, some .py) would be a broken fallback: all or none
    kinds = {m.__name__: _is_extension(m) for m in _engine_modules()}
    assert len(set(kinds.values())) == 1, kinds
    expected = "compiled" if next(iter(kinds.values())) else "pure"
    assert engine_build() == expected


def test_the_build_is_the_one_ci_installed():
    # .ci/run sets DELP_EXPECT_BUILD=compiled for the wheel's run and =pure for the editable one; a plain
    # `pytest` run by hand has it unset and checks only that the build is one of the two
    want = os.environ.get("DELP_EXPECT_BUILD")
    assert engine_build() in ("compiled", "pure")
    if want is not None:
        assert engine_build() == want, (want, delp.__file__)


def test_version_says_which_build_runs():
    exe = Path(sys.executable).with_name("delp")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "delp"]
    out = subprocess.run([*cmd, "--version"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    words = "engine compiled with mypyc" if engine_build() == "compiled" else "engine in pure Python"
    assert describe_build() == words
    assert out.stdout == f"delp, version {version('delp')} ({words})\n"
    assert delp.__version__ == version("delp")  # the one version: pyproject.toml reads delp.__version__
