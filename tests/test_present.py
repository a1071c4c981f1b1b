"""The presentation layer as a whole (delp.cli.present and the modules it re-exports): it reads results only
and never calls back into the engine; the shared pieces (cli/present_common.py): names and reasons."""

from __future__ import annotations

import ast
import subprocess
import sys

import pytest

from delp import Program, Reasoner
from delp.cli import present
from present_helpers import CLASSIC, PAPER, ROOT, render, run
from present_helpers import names_defined as _names_defined


# --- the presentation layer reads results only --------------------------------------------------------
PRESENTATION = ["present.py", "present_common.py", "layout.py", "text.py", "jsondoc.py", "dot.py"]


@pytest.mark.parametrize("module", PRESENTATION)
def test_presentation_imports_no_engine_machinery(module):
    """Each presentation module imports from delp only its public results (``delp``) and ``delp.terms``,
    never the Reasoner nor an engine module: rendering cannot run the engine."""
    source = (ROOT / "cli" / module).read_text(encoding="utf-8")
    tree = ast.parse(source)
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported.add(node.module)
            if node.module == "delp":
                assert "Reasoner" not in {a.name for a in node.names}
        elif isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    assert not {m for m in imported if m and m.startswith("delp.") and m != "delp.terms"}
    assert "Reasoner" not in source.replace("no Reasoner", "")


def test_the_presentation_modules_are_the_ones_listed():
    """Every module present.py re-exports is in PRESENTATION, so that the test above covers it."""
    tree = ast.parse((ROOT / "cli" / "present.py").read_text(encoding="utf-8"))
    sources = {f"{n.module}.py" for n in tree.body if isinstance(n, ast.ImportFrom) and n.level == 1}
    assert sources == set(PRESENTATION) - {"present.py"}


def test_json_and_dot_need_neither_rich_nor_click():
    """cli/jsondoc.py (to be served over HTTP as well) and cli/dot.py build their documents without rich or
    click: importing them loads neither."""
    code = (
        "import sys, delp.cli.jsondoc, delp.cli.dot, delp.cli.present_common\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'rich', 'click', 'prompt_toolkit'}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_present_re_exports_every_name_of_the_modules():
    """``present.NAME`` keeps working: each public name of the format modules is present's, the same object."""
    import importlib

    for module in PRESENTATION[1:]:
        mod = importlib.import_module(f"delp.cli.{module[:-3]}")
        tree = ast.parse((ROOT / "cli" / module).read_text(encoding="utf-8"))
        for node in tree.body:
            names = []
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                names = [node.name]
            elif isinstance(node, ast.Assign):
                names = [t.id for t in node.targets if isinstance(t, ast.Name)]
            for name in names:
                if not name.startswith("_"):
                    assert getattr(present, name) is getattr(mod, name), (module, name)
                    assert name in present.__all__


def test_rendering_never_calls_the_engine(monkeypatch):
    r = Reasoner(Program.from_files([PAPER / "example1.delp"]))
    answers = [r.query("choose(box1)", explain=True, full=True), r.query("choose(box4)", explain=True)]
    nd = r.non_defeaters_in(answers)
    labels = r.program.fact_labels()

    def boom(*a, **k):  # pragma: no cover - must not run
        raise AssertionError("the renderer called the engine")

    for name in ("query", "query_instances", "arguments", "defeaters", "non_defeaters", "better", "public", "parse"):
        monkeypatch.setattr(Reasoner, name, boom)
    monkeypatch.setattr(type(r.dialectic), "tree", boom)
    monkeypatch.setattr(type(r.dialectic), "defeaters", boom)
    namer = present.Namer()
    for a in answers:
        text = render(
            present.group(
                present.explain_renderables(
                    a, namer, derivation=True, lines=True, why_not=True, not_defeaters=nd, fact_labels=labels, criterion="specificity"
                )
            )
        )
        assert present.answer_line(a) in text
        present.answer_json(a, namer, True, not_defeaters=nd)
    present.results_json([], namer, True)
    present.answers_dot(answers, namer)


def test_the_repl_signature_still_works():
    r = Reasoner(Program.from_files([PAPER / "example2.delp"]))
    a = r.query("choose(box2)", explain=True)
    namer = present.Namer()
    parts = present.explain_renderables(a, namer, ascii_only=True, derivation=False, lines=True, why_not=True)
    text = render(present.group(parts), 90)
    assert text.startswith("choose(box2): YES")
    assert text.isascii()
    assert present.answer_line(a) == "choose(box2): YES"


def test_name_ranges():
    namer = present.Namer()
    r = Reasoner(Program.from_files([PAPER / "example2.delp"]))
    args = r.arguments("pref(box2, box4)") + r.arguments("pref(box2, box3)")
    for a in args:
        namer.name(a)
    assert present.name_list(args[:5], namer) == "A1–A5"
    assert present.name_list(args[:5], namer, ascii_only=True) == "A1-A5"
    assert present.name_list([args[0], args[2], args[3]], namer) == "A1, A3, A4"


# --- names are stable -----------------------------------------------------------------------------------
def test_more_detail_only_adds_names():
    base = ["query", PAPER / "example3_khep1_modelling.delp", "choose(box1)", "--width", "200"]
    plain = _names_defined(run(base + ["--explain"]))
    detailed = _names_defined(run(base + ["--why-not"]))
    assert plain and len(detailed) > len(plain)
    assert {k: detailed[k] for k in plain} == plain


def test_names_are_stable_across_runs():
    args = ["query", PAPER / "example2.delp", "choose(box1)", "choose(box2)", "--explain", "--full"]
    assert run(args) == run(args)


# --- reasons ---------------------------------------------------------------------------------------------
def reason_of(program, query, criterion="specificity"):
    r = Reasoner(Program.from_files([program]), criterion)
    a = r.query(query, explain=True)
    return present.reason(a, present.Namer())


def test_reasons():
    assert reason_of(PAPER / "example1.delp", "choose(box1)").startswith(
        "choose(box1) is warranted: A1 supports it and is undefeated — each of its 3 defeaters"
    )
    assert "follows from the facts and strict rules alone" in reason_of(PAPER / "example1.delp", "choose(box4)")
    assert reason_of(CLASSIC / "birds.delp", "flies(tweety)") == "flies(tweety) is warranted: A1 supports it and has no defeaters"
    assert reason_of(CLASSIC / "birds.delp", "flies(opus)").startswith("its complement ~flies(opus) is warranted")
    assert "not in the language" in reason_of(CLASSIC / "birds.delp", "swims(tweety)")
    # pruned, A3's search stops at its first undefeated (blocking) defeater: the others are unexplored, so
    # A3 is not called blocked; the full tree shows that every argument is blocked
    blocked = reason_of(CLASSIC / "blocking.delp", "p")
    assert blocked == (
        "neither is warranted: every argument for p (A1, A2) and for ~p (A3) is defeated or blocked "
        "(blocked: A1, A2; an undefeated blocking defeater stands, the others not explored: A3)"
    )
    r = Reasoner(Program.from_files([CLASSIC / "blocking.delp"]))
    assert present.reason(r.query("p", explain=True, full=True), present.Namer()) == (
        "neither is warranted: every argument for p (A1, A2) and for ~p (A3) is blocked "
        "(each by an undefeated blocking defeater)"
    )
    mixed = reason_of(PAPER / "example2.delp", "choose(box1)")
    assert mixed.startswith("neither is warranted: every argument for choose(box1) (A1–A7) and for ~choose(box1)")
    # pruned: A1–A5 and A8–A10 meet an undefeated blocking defeater and the search stops there, so the
    # reason does not call them blocked (--full finds an undefeated proper defeater of A10: tests/test_outcomes.py)
    assert "(defeated: A6, A7, A11; an undefeated blocking defeater stands, the others not explored: " in mixed
    full = present.reason(Reasoner(Program.from_files([PAPER / "example2.delp"])).query("choose(box1)", explain=True, full=True), present.Namer())
    assert full.endswith("is defeated or blocked (blocked: A1–A5, A8, A9; defeated: A6, A7, A10, A11)")
    r = Reasoner(Program.from_text("a. b -< c. c -< d."))
    assert present.reason(r.query("b", explain=True), present.Namer()) == (
        "neither is warranted: there is no argument for b nor for ~b"
    )


def test_builtin_reason():
    out = run(["query", PAPER / "example1.delp", "diff(box1, box3)", "--explain"])
    assert out.startswith("diff(box1, box3): YES\n  diff(box1, box3) is a built-in relation")
