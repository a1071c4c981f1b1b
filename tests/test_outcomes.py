"""What the pruned explanation claims about each argument must follow from the full dialectical trees.

DeLP (García & Simari 2004, Def. 5.1): a node of a marked dialectical tree is U iff every child is D, so
a node is D iff some defeater of it (a child) is U.  The explanation says *defeated* when one of those
undefeated defeaters is a proper defeater and *blocked* when they are all blocking ones.  A pruned tree
stops at the first undefeated defeater it finds (cli/present_common.py `outcome`):

- an undefeated proper defeater shown: *defeated*, established (a mark is the same in pruned and full
  trees, for the same line);
- only blocking ones shown, and nothing left unexplored (``pruned`` false): *blocked*, established;
- only blocking ones shown, the others unexplored: "defeated or blocked" — an unexplored defeater may be
  an undefeated proper one (Example 2's A10 for ~choose(box1): a blocking defeater in the pruned tree, an
  undefeated proper one, through rule (49), in the full tree).

The tests compare every root (and every defeater of a root) of every query of the paper's programs with
the full trees, and the one-line reasons with them; and the names of the roots across the two views.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from delp import DefeatKind, Mark, Program, Reasoner, Status
from delp.cli import present
from delp.cli.present_common import UNSETTLED, outcome

ROOT = Path(__file__).resolve().parent.parent
PAPER = sorted((ROOT / "programs" / "paper").glob("*.delp"))
# the pruned claim -> what the full tree may say
IMPLIES = {"undefeated": {"undefeated"}, "defeated": {"defeated"}, "blocked": {"blocked"}, UNSETTLED: {"defeated", "blocked"}}


def queries(r: Reasoner) -> list[str]:
    """One query per predicate of the program, with a variable per argument (every ground instance)."""
    preds = sorted({(x.head.predicate, x.head.arity) for x in r.program.rules})
    return [p if n == 0 else f"{p}(" + ", ".join(f"X{i}" for i in range(n)) + ")" for p, n in preds]


def both_views(path: Path, query: str):
    """(pruned answers, full answers), each from a reasoner of its own."""
    pruned = Reasoner(Program.from_files([path])).query_instances(query, explain=True)
    full = Reasoner(Program.from_files([path])).query_instances(query, explain=True, full=True)
    return pruned, full


def all_pairs():
    for path in PAPER:
        r = Reasoner(Program.from_files([path]))
        for q in queries(r):
            pruned, full = both_views(path, q)
            assert [a.query for a in pruned] == [a.query for a in full]
            for p, f in zip(pruned, full):
                yield path, p, f


@pytest.fixture(scope="module")
def pairs():
    return list(all_pairs())


def test_every_pruned_outcome_is_implied_by_the_full_tree(pairs):
    seen = {k: 0 for k in IMPLIES}
    for path, p, f in pairs:
        assert p.status == f.status and p.arguments == f.arguments and p.complement_arguments == f.complement_arguments
        full_roots = {t.argument: t for t in f.trees}
        for t in p.trees:
            ft = full_roots[t.argument]
            assert t.mark is ft.mark, (path.name, p.query)  # the roots' marks agree (the engine's invariant)
            claim, truth = outcome(t), outcome(ft)
            assert truth != UNSETTLED  # a full tree explores every defeater
            assert truth in IMPLIES[claim], (path.name, str(p.query), str(t.argument), claim, truth)
            seen[claim] += 1
            # the defeaters of the root (what a YES answer's reason speaks of): the same node in the full tree
            for c in t.children:
                (fc,) = {x for x in ft.children if (x.argument, x.attacked, x.kind) == (c.argument, c.attacked, c.kind)}
                assert c.mark is fc.mark
                assert outcome(fc) in IMPLIES[outcome(c)], (path.name, str(p.query), str(c.argument))
    # not vacuous: the paper's programs have roots of each kind, the unsettled one included
    assert seen["undefeated"] and seen["defeated"] and seen[UNSETTLED], seen


def test_example2_a10_is_not_called_blocked_by_the_pruned_tree():
    """The case behind the rule: in the pruned tree of ~choose(box1) through (53) and (41) the search stops
    at a blocking defeater; the full tree also has an undefeated proper one (through (49)), so A10 is
    defeated.  The pruned view must not say "blocked"."""
    path = ROOT / "programs" / "paper" / "example2.delp"
    (p,), (f,) = both_views(path, "choose(box1)")
    labels = lambda a: [r.label for r in a.rules]  # noqa: E731
    (tp,) = [t for t in p.trees if labels(t.argument) == ["53", "41"]]
    (tf,) = [t for t in f.trees if t.argument == tp.argument]
    assert tp.pruned and all(c.kind is DefeatKind.BLOCKING for c in tp.children if c.mark is Mark.UNDEFEATED)
    assert outcome(tp) == UNSETTLED
    assert any(c.kind is DefeatKind.PROPER and c.mark is Mark.UNDEFEATED for c in tf.children)
    assert outcome(tf) == "defeated"


def _names(listing: str) -> list[str]:
    """'A1–A5, A8' -> ['A1', 'A2', 'A3', 'A4', 'A5', 'A8'] (ranges as `present.name_list` writes them)."""
    out: list[str] = []
    for part in listing.split(", "):
        m = re.fullmatch(r"A(\d+)[–-]A(\d+)", part)
        out += [f"A{i}" for i in range(int(m[1]), int(m[2]) + 1)] if m else [part]
    return out


GROUP = re.compile(r"(blocked|defeated|an undefeated blocking defeater stands, the others not explored): (A[^;)]*)")


def test_the_reasons_claim_only_what_the_full_trees_show(pairs):
    """The one-line reason of an UNDECIDED answer sorts the roots into blocked, defeated and unsettled; of a
    YES/NO answer, it says what the warranting argument's defeaters are.  Each claim holds in the full
    trees."""
    checked = 0
    for path, p, f in pairs:
        namer = present.Namer()
        namer.visit_answer(p)
        text = present.reason(p, namer)
        by_name = {namer.name(a): a for a in list(p.arguments) + list(p.complement_arguments)}
        truth = {t.argument: outcome(t) for t in f.trees}
        if p.status is Status.UNDECIDED and (p.arguments or p.complement_arguments):
            everyone = list(p.arguments) + list(p.complement_arguments)
            if " is blocked (each by an undefeated blocking defeater)" in text:
                assert all(truth[a] == "blocked" for a in everyone), text
            elif re.search(r" is defeated(,|$)", text):
                assert all(truth[a] == "defeated" for a in everyone), text
            elif "(each has an undefeated blocking defeater; its other defeaters were not explored)" in text:
                assert all(truth[a] in IMPLIES[UNSETTLED] for a in everyone), text
            else:
                groups = GROUP.findall(text.split(" is defeated or blocked ", 1)[1])
                assert groups, text
                for word, listing in groups:
                    claim = word if word in ("blocked", "defeated") else UNSETTLED
                    for n in _names(listing):
                        assert truth[by_name[n]] in IMPLIES[claim], (path.name, text, n)
            checked += 1
        elif p.status in (Status.YES, Status.NO) and " in turn" in text:
            w = p.warranting
            (tw,) = [t for t in f.trees if t.argument == w]
            verdict = text.rsplit(" is ", 1)[1].removesuffix(" in turn")
            kids = {outcome(c) for c in tw.children if c.argument in {x.argument for t in p.trees if t.argument == w for x in t.children}}
            assert verdict in ("blocked", "defeated", "defeated or blocked")
            if verdict != "defeated or blocked":
                assert kids == {verdict}, (path.name, text)
            checked += 1
    assert checked


def test_the_example2_summary_names_what_is_known():
    path = ROOT / "programs" / "paper" / "example2.delp"
    (p,), _ = both_views(path, "choose(box1)")
    text = present.reason(p, present.Namer())
    assert text == (
        "neither is warranted: every argument for choose(box1) (A1–A7) and for ~choose(box1) (A8–A11) is "
        "defeated or blocked (defeated: A6, A7, A11; an undefeated blocking defeater stands, the others not "
        "explored: A1–A5, A8–A10)"
    )


@pytest.mark.parametrize("path", PAPER, ids=lambda p: p.name)
def test_the_roots_have_the_same_names_in_both_views(path):
    """The query's own arguments (both sides, every instance) are named first, A1..An, in the answers'
    order — which pruning does not change — so pruned and --full explanations agree on them."""
    r = Reasoner(Program.from_files([path]))
    for q in queries(r):
        pruned, full = both_views(path, q)
        names = []
        for answers in (pruned, full):
            namer = present.Namer()
            namer.visit_answers(answers)
            roots = [a for ans in answers for a in list(ans.arguments) + list(ans.complement_arguments)]
            names.append({a: namer.name(a) for a in roots})
            assert sorted(names[-1].values(), key=lambda n: int(n[1:])) == [f"A{i}" for i in range(1, len(roots) + 1)]
        assert names[0] == names[1], (path.name, q)


def test_the_text_names_the_roots_alike_with_and_without_full():
    """Through the command: Example 2's choose(X) lists, answer by answer, the same "Arguments for ..."
    sections (names and rules) whether the trees are pruned or full."""
    from click.testing import CliRunner

    from delp.cli.main import cli

    def sections(extra: list[str]) -> list[str]:
        args = ["query", str(ROOT / "programs" / "paper" / "example2.delp"), "choose(X)", "--explain", "--width", "200"]
        out = CliRunner(env={"NO_COLOR": "1"}).invoke(cli, args + extra, catch_exceptions=False).output
        kept, inside = [], False
        for line in out.splitlines():
            if line.startswith("Arguments for "):
                inside = True
            elif not line.startswith("  "):
                inside = False
            if inside:
                kept.append(line)
        return kept

    pruned = sections([])
    assert pruned and pruned == sections(["--full"])
