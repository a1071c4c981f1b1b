"""What a quotient over alike boxes could gain at most: `python bench/quotient_bound.py [--boxes 64]`.

A quotient would ground and build only some members of each class of alike boxes (docs/performance.md).
This experiment bounds its gain from above.  It takes the programs of one level-1 decision of khep1 (the
three modelled robots' level-0 programs and khep1's own level-1 program, synthetic perception as in
bench/arena_decision.py) and keeps only the first k boxes of each class. A class groups boxes by size,
by near or far from the store and from the deciding robot, and by being another robot's modelled choice.
It then times every `choose` status of the kept boxes (best of 3, one process).

Keeping k boxes per class is *not* sound: it can change answers (docs/performance.md).  A sound quotient
has to keep at least as many members as this does, and to pay for its own bookkeeping, so its time would
be at least this. The seconds printed exclude parsing the text and include loading the program.
"""

from __future__ import annotations

import argparse
import gc
import math
import re
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from arena_decision import synthetic_perception  # noqa: E402

from delp import Budget, Program, Reasoner  # noqa: E402
from delp.arena.decide import Decider, DelpEngine, find_rules_dir  # noqa: E402

FACT = re.compile(r"^(\w+)\(([^)]*)\)\.$", re.M)
BOX = re.compile(r"\bbox\d+\b")


def truncate(text: str, k: int) -> tuple[str, list[str], int]:
    """``text`` with the facts about all but the first ``k`` boxes of each class left out: the program,
    the boxes kept, the number of classes."""
    me = re.search(r"^self\((\w+)\)\.", text, re.M)
    assert me is not None
    self_ = me.group(1)
    features: dict[str, set] = defaultdict(set)
    for m in FACT.finditer(text):
        pred, args = m.group(1), [a.strip() for a in m.group(2).split(",")]
        if pred in ("small", "medium", "big"):
            features[args[0]].add(pred)
        elif pred in ("near", "far") and args[0].startswith("box") and args[1] in ("store", self_):
            features[args[0]].add((pred, args[1]))
        elif pred == "choose_other":
            features[args[1]].add(("modelled", args[0]))
    classes: dict[frozenset, list[str]] = defaultdict(list)
    for b in sorted(features, key=lambda b: int(b[3:])):
        classes[frozenset(features[b])].append(b)
    keep = {b for members in classes.values() for b in members[:k]}
    lines = [line for line in text.splitlines() if line.startswith("@") or all(b in keep for b in BOX.findall(line))]
    return "\n".join(lines) + "\n", sorted(keep, key=lambda b: int(b[3:])), len(classes)


def seconds(text: str, boxes: list[str]) -> float:
    prog = Program.from_text(text)
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        r = Reasoner(prog, budget=Budget(max_tree_nodes=2_000_000, seconds=math.inf))
        for b in boxes:
            r.status(f"choose({b})")
        del r
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--boxes", type=int, default=64)
    args = ap.parse_args()
    per = synthetic_perception(args.boxes)
    decider = Decider(DelpEngine(find_rules_dir(None, need_modelling=True), max_tree_nodes=2_000_000))
    own = decider.decide(per, per.robots[0], 1)
    programs = [(f"{r} level 0", decider.decide(per, r, 0).program) for r in per.robots[1:]] + [(f"{own.robot} level 1", own.program)]
    gc.disable()
    print(f"{args.boxes} boxes, 4 robots; seconds per program (best of 3), and the sum over the decision's programs\n")
    print("| boxes kept per class | " + " | ".join(name for name, _ in programs) + " | sum |")
    print("|---|" + "---|" * (len(programs) + 1))
    for k in (1, 2, 3, args.boxes):
        cells, total = [], 0.0
        for _, text in programs:
            small, kept, n_classes = truncate(text, k)
            s = seconds(small, kept)
            total += s
            cells.append(f"{s:.2f} ({len(kept)} boxes, {n_classes} classes)")
        label = "all" if k == args.boxes else str(k)
        print(f"| {label} | " + " | ".join(cells) + f" | {total:.2f} |")


if __name__ == "__main__":
    main()
