"""`--format json`: validated against docs/json-schema.json, consistent with the text output, stable across
runs (also under different hash seeds), and a faithful copy of the engine's trees."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from click.testing import CliRunner

from delp import Mark, Program, Reasoner
from delp.cli import present
from delp.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
SCHEMA = json.loads((ROOT / "docs" / "json-schema.json").read_text(encoding="utf-8"))
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)
P = str(ROOT / "programs" / "paper")
ENV = {"NO_COLOR": "1", "FORCE_COLOR": None}


def run_json(args: list[str]) -> dict:
    result = CliRunner(env=ENV).invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return json.loads(result.output)


def validate(doc: dict) -> None:
    errors = sorted(VALIDATOR.iter_errors(doc), key=lambda e: list(e.path))
    assert not errors, "\n".join(f"{list(e.path)}: {e.message}" for e in errors[:5])


def test_the_schema_is_a_valid_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


CASES = [
    ["query", f"{P}/example1.delp", "choose(box1)", "--explain", "--format", "json"],
    ["query", f"{P}/example1.delp", "choose(box1)", "choose(box3)", "choose(box4)", "--json"],
    ["query", f"{P}/example1.delp", "choose(box4)", "--explain", "--json", "--derivation"],
    ["query", f"{P}/example2.delp", "choose(box1)", "--explain", "--full", "--format", "json"],
    ["query", f"{P}/example2.delp", "choose(X)", "--explain", "--format", "json"],
    ["query", f"{P}/example2.delp", "choose(X)", "--format", "json"],
    ["query", f"{P}/example3_khep1_modelling.delp", "choose(box1)", "--explain", "--format", "json"],
    ["query", f"{P}/example3_khep1_modelling.delp", "choose(box2)", "--why-not", "--format", "json"],
    ["query", f"{P}/example1.delp", "fly(box1)", "diff(box1, box3)", "--explain", "--format", "json"],
    ["query", f"{P}/example3_khep1.delp", "choose(X)", "--explain", "--json", "--context", "- self(khep1). self(khep9).",
     "--context", "+ self(khep2). choose(X) -< self(khep2), near(X, khep2)."],
    ["args", f"{P}/example2.delp", "pref(box2,box1)", "--format", "json"],
    ["args", f"{P}/example2.delp", "pref(box2,box1)", "--json", "--defeaters", "--derivation"],
    ["args", f"{P}/example2.delp", "pref(X,box1)", "--json"],
]


@pytest.mark.parametrize("args", CASES, ids=[" ".join(a[2:]) for a in CASES])
def test_json_output_matches_the_schema(args):
    doc = run_json(args)
    validate(doc)
    # every name used is defined exactly once in the arguments table, in order A1, A2, ...
    names = [a["name"] for a in doc["arguments"]]
    assert names == [f"A{i}" for i in range(1, len(names) + 1)]
    used = set()

    def walk(x):
        if isinstance(x, dict):
            for k, v in x.items():
                if k in ("argument", "attacked", "of", "warranted_by") and isinstance(v, str):
                    used.add(v)
                elif k in ("arguments", "complement_arguments") and isinstance(v, list) and v and isinstance(v[0], str):
                    used.update(v)
                else:
                    walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(doc["results"] if "results" in doc else doc["literals"])
    if "defeaters" in json.dumps(doc.get("literals", [])):
        for lit in doc["literals"]:
            used.update(lit["defeaters"])
    assert used <= set(names)


def test_json_is_stable_across_runs_and_hash_seeds():
    args = [sys.executable, "-m", "delp", "query", f"{P}/example2.delp", "choose(box1)", "choose(box2)", "--explain", "--full", "--json"]
    outs = set()
    for seed in ("0", "1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        outs.add(subprocess.run(args, capture_output=True, text=True, env=env, check=True, cwd=ROOT).stdout)
    assert len(outs) == 1


def test_json_trees_are_the_engines_trees():
    r = Reasoner(Program.from_files([f"{P}/example2.delp"]))
    ans = r.query("choose(box2)", explain=True)
    nd = r.non_defeaters_in([ans])
    namer = present.Namer()
    j = present.answer_json(ans, namer, True, not_defeaters=nd)
    assert j["answer"] == "YES" and j["warranted_by"] == namer.name(ans.warranting)
    assert len(j["trees"]) == len(ans.trees) == len(ans.arguments) + len(ans.complement_arguments)
    for t, tj in zip(ans.trees, j["trees"]):
        stack = [(t, tj, None)]
        while stack:
            n, nj, parent = stack.pop()
            assert nj["argument"] == namer.name(n.argument)
            assert nj["conclusion"] == str(n.argument.conclusion)
            assert nj["mark"] == n.mark.value
            assert nj["pruned"] == n.pruned
            if parent is None:
                assert nj["defeat"] is None
            else:
                assert nj["defeat"] == {
                    "kind": n.kind.value,
                    "of": namer.name(parent.argument),
                    "attacked": namer.name(n.attacked),
                    "at": str(n.attacked.conclusion),
                }
            assert [x["argument"] for x in nj["rejected"]] == [namer.name(a) for a, *_ in n.rejected]
            assert [x["argument"] for x in nj["not_defeaters"]] == [namer.name(x.attacker) for x in nd[n.argument]]
            assert len(nj["children"]) == len(n.children)
            stack.extend((c, cj, n) for c, cj in zip(n.children, nj["children"]))


def test_json_and_text_use_the_same_names():
    base = ["query", f"{P}/example1.delp", "choose(box1)", "--explain"]
    doc = run_json(base + ["--json"])
    text = CliRunner(env=ENV).invoke(cli, base + ["--width", "200"], catch_exceptions=False).output
    table = {a["name"]: a for a in doc["arguments"]}
    for a in doc["results"][0]["arguments"] + doc["results"][0]["complement_arguments"]:
        assert f"  {a} for {table[a]['conclusion']}" in text
    for t in doc["results"][0]["trees"]:
        root = f"{t['argument']} {'△' if t['mark'] == 'U' else '▲'} {t['conclusion']}"
        assert root in text


def test_non_explain_json_names_only_the_warranting_arguments():
    doc = run_json(["query", f"{P}/example2.delp", "choose(box1)", "choose(box2)", "--json"])
    validate(doc)
    assert [r["answer"] for r in doc["results"]] == ["UNDECIDED", "YES"]
    assert doc["results"][0]["warranted_by"] is None
    assert [a["name"] for a in doc["arguments"]] == [doc["results"][1]["warranted_by"]]
    assert "trees" not in doc["results"][1]


def test_marks_in_the_json_follow_the_marking_law():
    doc = run_json(["query", f"{P}/example3_khep1_modelling.delp", "choose(box1)", "--explain", "--full", "--json"])
    n = 0
    for t in doc["results"][0]["trees"]:
        stack = [t]
        while stack:
            x = stack.pop()
            n += 1
            kids = x["children"]
            assert (x["mark"] == "U") == all(c["mark"] == "D" for c in kids)
            stack.extend(kids)
    assert n > 1000  # the full trees of Example 3 are large
    assert Mark.UNDEFEATED.value == "U"


def test_the_documents_are_plain_data_and_print_as_delp_prints_them():
    """cli/jsondoc.py builds plain dicts (for a server as much as for `delp`): `results_document` and
    `arguments_document` survive a JSON round trip unchanged and are what `results_json` and
    `arguments_document_json` print."""
    from delp.cli import jsondoc

    r = Reasoner(Program.from_files([f"{P}/example2.delp"]))
    answers = r.query_instances("choose(X)", explain=True)
    nd = r.non_defeaters_in(answers)
    namer = present.Namer()
    namer.visit_answers(answers, rejected=True, not_defeaters=nd)
    results = [jsondoc.answer_json(a, namer, True, not_defeaters=nd) for a in answers]
    doc = jsondoc.results_document(results, namer)
    validate(doc)
    assert json.loads(json.dumps(doc)) == doc
    assert jsondoc.results_json(results, namer, True) == json.dumps(doc, indent=2, ensure_ascii=False) + "\n"
    args = r.arguments("pref(box2, box1)")
    found = [(args[0].conclusion, args)]
    namer = present.Namer()
    adoc = jsondoc.arguments_document(found, namer)
    assert json.loads(json.dumps(adoc)) == adoc
    assert jsondoc.arguments_document_json(found, namer) == jsondoc.dumps(adoc)
