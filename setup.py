"""The build of delp: the engine (delp/) compiled to C extensions with mypyc where it can be, else pure Python.

All metadata is in pyproject.toml; this file only chooses the extension modules.

- ``pip install .`` (a wheel, an sdist) compiles the engine's modules with mypyc (pinned in
  pyproject.toml's [build-system] requires) when a C compiler is there.
- ``DELP_COMPILE=0 pip install .`` forces pure Python; ``DELP_COMPILE=1`` makes a failed compilation an
  error instead of a fallback (CI uses it, so a broken compiled build cannot pass as a pure one).
- An editable install (``pip install -e .``, the README's development set-up) is pure Python: the
  sources are what runs, and an edit needs no rebuild.
- Without a C compiler, or when mypyc or the C compiler fails, the build says so and falls back to the
  pure Python engine, which gives the same answers (the test suite runs on both builds).

``delp --version`` says which build runs.
"""

from __future__ import annotations

import glob
import os
import shutil
import sys

from setuptools import setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

# the engine's modules, compiled.  Interpreted: __init__ (the public names) and __main__; build (it reports
# which build runs); interrupts (an interpreted call, where CPython runs a Ctrl-C handler: see that module).
# errors is compiled: a compiled exception class deriving from an interpreted one (InvalidContext from
# ProgramError) crashed the interpreter at garbage collection with mypyc 2.5.
INTERPRETED = ("__init__.py", "__main__.py", "build.py", "interrupts.py")
COMPILED = sorted(p for p in glob.glob("delp/*.py") if os.path.basename(p) not in INTERPRETED)


def _say(msg: str) -> None:
    print(f"delp build: {msg}", file=sys.stderr)


def _mode() -> str:
    """'0' (pure), '1' (compiled, or fail) or 'auto' (compiled, else pure)."""
    value = os.environ.get("DELP_COMPILE", "auto").strip().lower()
    if value in ("0", "no", "false", "off"):
        return "0"
    if value in ("1", "yes", "true", "on"):
        return "1"
    return "auto"


def _builds_extensions() -> bool:
    """Whether this run of setup.py builds the wheel's contents.  pip also runs it for metadata (egg_info,
    dist_info) and an sdist, which need no compilation; setuptools' editable hook runs ``editable_wheel``,
    which is meant to stay pure."""
    return any(arg in ("bdist_wheel", "build", "build_ext", "install") for arg in sys.argv[1:])


def _have_compiler() -> bool:
    try:
        from setuptools._distutils.ccompiler import new_compiler
        from setuptools._distutils.sysconfig import customize_compiler
        import shutil

        cc = new_compiler()
        customize_compiler(cc)
        exe = getattr(cc, "compiler_so", None) or getattr(cc, "compiler", None)
        if exe:
            return shutil.which(exe[0]) is not None
        return True  # MSVC and the like: let the build try
    except Exception:
        return False


class BuildExtOrPure(build_ext):
    """build_ext that, unless DELP_COMPILE=1, falls back to the pure Python engine when compiling fails."""

    def run(self) -> None:
        try:
            super().run()
        except Exception as e:  # a compiler error, a missing header: the .py files are in the wheel anyway
            if _mode() == "1":
                raise
            _say(f"compiling the engine failed ({e}); installing the pure Python engine")
            for ext in self.extensions:
                path = self.get_ext_fullpath(ext.name)
                if os.path.exists(path):
                    os.remove(path)
            self.extensions = []


class BuildPyFresh(build_py):
    """build_py that starts from an empty build/lib*/delp: setuptools reuses the build directory of a
    checkout, so a module renamed or removed since an earlier `pip install .` (its .py, and its compiled
    shim) would otherwise be copied into the wheel again.  (build_ext runs after build_py.)"""

    def run(self) -> None:
        stale = os.path.join(self.build_lib, "delp")
        if os.path.isdir(stale):
            shutil.rmtree(stale)
        super().run()


def _ext_modules() -> list:
    mode = _mode()
    if mode == "0":
        _say("DELP_COMPILE=0: pure Python engine")
        return []
    if not _builds_extensions():
        if "editable_wheel" in sys.argv or "develop" in sys.argv:
            _say("editable install: pure Python engine")
        return []
    if not _have_compiler():
        if mode == "1":
            raise SystemExit("delp build: DELP_COMPILE=1 but no C compiler was found")
        _say("no C compiler found: pure Python engine")
        return []
    try:
        from mypyc.build import mypycify

        # MYPYC_OPT_LEVEL (as for the mypyc command): 0 compiles much faster, for working on the build itself
        return mypycify(COMPILED, opt_level=os.environ.get("MYPYC_OPT_LEVEL", "3"), group_name="delp._engine")
    except (Exception, SystemExit) as e:
        if mode == "1":
            raise
        _say(f"mypyc failed ({e}); pure Python engine")
        return []


setup(ext_modules=_ext_modules(), cmdclass={"build_ext": BuildExtOrPure, "build_py": BuildPyFresh})
