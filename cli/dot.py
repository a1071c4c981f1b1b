"""DOT (Graphviz) for `delp query --format dot`: the dialectical trees of a batch of answers, one cluster each."""

from __future__ import annotations

from typing import Iterable

from delp import Answer, DefeatKind, Mark, TreeNode

from .present_common import Namer, answer_line, mark_glyph, rule_text


def _dot_quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def answers_dot(answers: Iterable[Answer], namer: Namer, *, ascii_only: bool = False) -> str:
    """One digraph; one cluster per dialectical tree (root at the bottom, as in the paper's Figure 6).

    Edges go from a defeater to the argument it defeats: solid for proper defeaters, dotted for blocking
    ones (Figure 6's dotted arrows), labelled with the kind and the attacked literal.  Undefeated nodes are
    white, defeated ones dark.  Each node's tooltip lists the argument's rules.
    """
    answers = list(answers)
    namer.visit_answers(answers)
    out = [
        "digraph delp {",
        "  graph [rankdir=BT, fontname=\"Helvetica\", compound=true];",
        "  node [shape=box, style=\"rounded,filled\", fontname=\"Helvetica\"];",
        "  edge [fontname=\"Helvetica\", fontsize=10, dir=back];",
    ]
    k = 0
    for ai, ans in enumerate(answers, 1):
        if not ans.trees:
            out.append(f"  q{ai} [shape=note, style=solid, label={_dot_quote(f'{answer_line(ans)} (no argument)')}];")
            continue
        for t in ans.trees:
            k += 1
            how = "full" if ans.full else "pruned"
            out.append(f"  subgraph cluster_{k} {{")
            title = f"{answer_line(ans)} {chr(8212) if not ascii_only else '-'} tree of {namer.name(t.argument)} ({how})"
            out.append(f"    label={_dot_quote(title)};")
            out.append("    style=rounded; color=gray60;")
            counter = 0
            stack: list[tuple[TreeNode, str | None, TreeNode | None]] = [(t, None, None)]
            edges: list[str] = []
            while stack:
                n, parent_id, parent = stack.pop()
                nid = f"t{k}_{counter}"
                counter += 1
                u = n.mark is Mark.UNDEFEATED
                mark = mark_glyph(n.mark, ascii_only)
                label = f"{namer.name(n.argument)} {mark}\n{n.argument.conclusion}"
                tip = "\n".join(rule_text(r) for r in n.argument.rules) or "(no defeasible rule)"
                fill = "white" if u else "gray25"
                font = "black" if u else "white"
                extra = ", peripheries=2" if n.pruned else ""
                out.append(
                    f"    {nid} [label={_dot_quote(label)}, fillcolor={fill}, fontcolor={font}, "
                    f"tooltip={_dot_quote(tip)}, mark={n.mark.value}{extra}];"
                )
                if parent_id is not None and n.kind is not None and n.attacked is not None:
                    style = "dotted" if n.kind is DefeatKind.BLOCKING else "solid"
                    elabel = f"{n.kind.value}\nat {n.attacked.conclusion}"
                    edges.append(f"    {parent_id} -> {nid} [style={style}, label={_dot_quote(elabel)}, kind={n.kind.value}];")
                for c in reversed(n.children):
                    stack.append((c, nid, n))
            out.extend(edges)
            out.append("  }")
    out.append("}")
    return "\n".join(out) + "\n"
