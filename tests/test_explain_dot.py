"""`--format dot`: parsed back with pydot; one cluster per dialectical tree, one node per tree node, one
edge per defeat (dotted for blocking); rendered by Graphviz's `dot` when it is installed."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from click.testing import CliRunner

from delp import DefeatKind, Program, Reasoner
from delp.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
P = str(ROOT / "programs" / "paper")

# pyparsing (under pydot) warns about its own deprecated names
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def dot_text(args: list[str]) -> str:
    result = CliRunner(env={"NO_COLOR": "1"}).invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.output


def walk(t):
    stack = [t]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(n.children)


@pytest.mark.parametrize(
    "program, query, full",
    [("example1.delp", "choose(box1)", False), ("example2.delp", "choose(box1)", True), ("example3_khep1_modelling.delp", "choose(box2)", False)],
)
def test_dot_parses_back_with_one_cluster_per_tree(program, query, full):
    pydot = pytest.importorskip("pydot")
    args = ["query", f"{P}/{program}", query, "--format", "dot"] + (["--full"] if full else [])
    text = dot_text(args)
    graphs = pydot.graph_from_dot_data(text)
    assert graphs and len(graphs) == 1
    g = graphs[0]
    ans = Reasoner(Program.from_files([f"{P}/{program}"])).query(query, full=full, explain=True)
    clusters = [c for c in g.get_subgraphs() if c.get_name().startswith("cluster_")]  # not `{ rank=same; ... }`
    assert [c.get_name() for c in clusters] == [f"cluster_{i}" for i in range(1, len(ans.trees) + 1)]
    for c, t in zip(clusters, ans.trees):
        nodes = [n for n in c.get_nodes() if n.get_name() not in ("node", "graph", "edge")]
        edges = c.get_edges()
        tree_nodes = list(walk(t))
        assert len(nodes) == len(tree_nodes)
        assert len(edges) == len(tree_nodes) - 1
        marks = sorted(n.get("mark") for n in nodes)
        assert marks == sorted(x.mark.value for x in tree_nodes)
        styles = sorted(e.get("style") for e in edges)
        kinds = sorted("dotted" if x.kind is DefeatKind.BLOCKING else "solid" for x in tree_nodes[1:])
        assert styles == kinds
        ids = {n.get_name() for n in nodes}
        for e in edges:
            assert e.get_source() in ids and e.get_destination() in ids


@pytest.mark.parametrize("program, query", [("example1.delp", "choose(box1)"), ("example2.delp", "choose(X)")])
def test_dot_structure_without_pydot(program, query):
    """A structural check that needs no parser: balanced braces, one cluster per tree, one edge per defeat."""
    text = dot_text(["query", f"{P}/{program}", query, "--format", "dot"])
    r = Reasoner(Program.from_files([f"{P}/{program}"]))
    answers = r.query_instances(query, explain=True)
    trees = [t for a in answers for t in a.trees]
    assert text.startswith("digraph delp {") and text.rstrip().endswith("}")
    assert text.count("{") == text.count("}")
    assert text.count("subgraph cluster_") == len(trees)
    defeats = [l for l in text.splitlines() if " -> " in l and "style=invis" not in l]
    assert len(defeats) == sum(sum(1 for _ in walk(t)) - 1 for t in trees)
    assert all("kind=" in l for l in defeats)
    assert text.count("mark=") == sum(sum(1 for _ in walk(t)) for t in trees)


def test_dot_for_an_answer_without_trees_is_still_a_graph():
    pydot = pytest.importorskip("pydot")
    text = dot_text(["query", f"{P}/example1.delp", "fly(box1)", "--format", "dot"])
    (g,) = pydot.graph_from_dot_data(text)
    assert not [c for c in g.get_subgraphs() if c.get_name().startswith("cluster_")]
    assert "UNKNOWN" in text


def test_dot_ascii_has_no_symbols():
    text = dot_text(["query", f"{P}/example1.delp", "choose(box1)", "--format", "dot", "--ascii"])
    assert text.isascii()


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_graphviz_renders_it(tmp_path):
    text = dot_text(["query", f"{P}/example1.delp", "choose(box1)", "--explain", "--format", "dot"])
    out = subprocess.run(["dot", "-Tsvg"], input=text.encode(), capture_output=True, check=True)
    assert out.stdout.startswith(b"<?xml") or b"<svg" in out.stdout[:500]
    assert not out.stderr.strip(), out.stderr.decode()


# --- layout: rows of bounded width, stacked top to bottom ---------------------------------------------------
def _rows(text: str) -> list[list[int]]:
    """The clusters (by number) of each row, as written under each ``// row N`` comment."""
    rows: list[list[int]] = []
    for line in text.splitlines():
        if line.startswith("  // row "):
            rows.append([])
        elif line.startswith("  subgraph cluster_"):
            rows[-1].append(int(line.split("cluster_")[1].split()[0]))
    return rows


def test_several_trees_are_set_in_rows_of_bounded_width():
    """Example 2's choose(X) has 45 trees; drawn side by side they made one row about 29,000 points wide.
    They are set in rows: each answer starts a row, a row takes trees in order while their estimated widths
    fit ROW_WIDTH (a wider tree is alone in its row), and the clusters keep the order of the answers."""
    from delp.cli import dot as dotmod
    from delp.cli.present_common import Namer

    text = dot_text(["query", f"{P}/example2.delp", "choose(X)", "--format", "dot"])
    answers = Reasoner(Program.from_files([f"{P}/example2.delp"])).query_instances("choose(X)", explain=True)
    assert all(a.trees for a in answers[:-2]) and not answers[-1].trees  # choose(store): no argument
    namer = Namer()
    namer.visit_answers(answers)
    drawn = [(i, d) for i, d in dotmod.drawings(answers, namer, False) if d.root_id.startswith("t")]
    assert len(drawn) == sum(len(a.trees) for a in answers) == 45
    rows = [row for row in _rows(text) if row]  # (the notes of the answers without trees are rows of no cluster)
    assert [k for row in rows for k in row] == list(range(1, len(drawn) + 1))  # the order of the answers
    assert len(rows) > 1
    width = {k: d.width for k, (_, d) in enumerate(drawn, 1)}
    answer_of = {k: i for k, (i, _) in enumerate(drawn, 1)}
    for r, row in enumerate(rows):
        assert len(row) == 1 or sum(width[k] for k in row) <= dotmod.ROW_WIDTH
        assert len({answer_of[k] for k in row}) == 1  # a row holds the trees of one answer
        if r:
            prev = rows[r - 1]
            # a new row starts only for a new answer or because the next tree did not fit
            assert answer_of[row[0]] != answer_of[prev[-1]] or sum(width[k] for k in prev) + width[row[0]] > dotmod.ROW_WIDTH


def test_the_layout_attributes_that_stack_the_rows_are_there():
    """What the layout relies on: newrank (rank constraints across clusters), the roots of a row on one
    rank and chained left to right, and above each row an invisible point below the previous row's roots
    with ordered edges to every leaf of the row."""
    pydot = pytest.importorskip("pydot")
    text = dot_text(["query", f"{P}/example2.delp", "choose(box1)", "--explain", "--format", "dot"])
    (g,) = pydot.graph_from_dot_data(text)
    assert 'graph [rankdir=TB, fontname="Helvetica", newrank=true];' in text
    ans = Reasoner(Program.from_files([f"{P}/example2.delp"])).query("choose(box1)", explain=True)
    rows = _rows(text)
    clusters = {int(c.get_name().split("_")[1]): c for c in g.get_subgraphs() if c.get_name().startswith("cluster_")}
    assert sorted(clusters) == list(range(1, len(ans.trees) + 1))

    def leaves(k):
        c = clusters[k]
        ids = [n.get_name() for n in c.get_nodes() if n.get_name() not in ("node", "graph", "edge")]
        heads = {e.get_destination() for e in c.get_edges()}  # an edge goes from a defeater to its parent
        return [x for x in ids if x not in heads]

    top_edges = [(e.get_source(), e.get_destination()) for e in g.get_edges()]
    for r, row in enumerate(rows, 1):
        anchor = g.get_node(f"row{r}")[0]
        assert anchor.get("style") == "invis" and anchor.get("ordering") == "out"
        assert [d for s, d in top_edges if s == f"row{r}"] == [x for k in row for x in leaves(k)]
        if r > 1:
            assert sorted(s for s, d in top_edges if d == f"row{r}") == sorted(f"t{k}_0" for k in rows[r - 2])
        if len(row) > 1:
            roots = " ".join(f"t{k}_0;" for k in row)
            assert "{ rank=same; " + roots + " }" in text
            assert "  " + " -> ".join(f"t{k}_0" for k in row) + " [style=invis];" in text


def test_edges_go_from_the_defeater_to_the_defeated_argument():
    """Figure 6 draws an arrow from each defeater to the argument it defeats: an edge's tail is the child."""
    pydot = pytest.importorskip("pydot")
    text = dot_text(["query", f"{P}/example1.delp", "choose(box1)", "--format", "dot"])
    (g,) = pydot.graph_from_dot_data(text)
    (c,) = [c for c in g.get_subgraphs() if c.get_name() == "cluster_1"]
    assert all(e.get_destination() != "t1_0" or e.get_source() != "t1_0" for e in c.get_edges())
    assert "t1_0" not in {e.get_source() for e in c.get_edges()}  # the root defeats nothing
    assert "t1_0" in {e.get_destination() for e in c.get_edges()}


def test_the_dot_layout_is_deterministic():
    args = ["query", f"{P}/example2.delp", "choose(X)", "--format", "dot"]
    assert dot_text(args) == dot_text(args)


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_graphviz_stacks_the_rows_top_to_bottom():
    """Laid out by dot, each row of trees lies below the one before it (the page grows down, not across)."""
    import json

    text = dot_text(["query", f"{P}/example2.delp", "choose(box1)", "--explain", "--format", "dot"])
    out = subprocess.run(["dot", "-Tjson"], input=text.encode(), capture_output=True, check=True)
    layout = json.loads(out.stdout)
    box = {}
    for o in layout["objects"]:
        if o.get("name", "").startswith("cluster_"):
            x0, y0, x1, y1 = map(float, o["bb"].split(","))
            box[int(o["name"].split("_")[1])] = (x0, y0, x1, y1)
    rows = _rows(text)
    for prev, row in zip(rows, rows[1:]):  # y grows upwards in Graphviz's coordinates
        assert max(box[k][3] for k in row) < min(box[k][1] for k in prev)
    for row in rows:
        xs = [box[k] for k in row]
        assert all(a[2] <= b[0] for a, b in zip(xs, xs[1:]))  # left to right in order
