"""Presentation: every way delp shows an answer (text with rich, JSON, DOT) lives here.

Renderers only read the engine's immutable results (`Answer`, `Argument`, `TreeNode`, `NonDefeat`) and
plain data handed to them (fact labels); they never call back into the engine, so nothing here can change
or recompute an answer.  The REPL uses the same functions (`Namer`, `answer_line`, `explain_renderables`,
`group`).

Names: arguments are called A1, A2, ... in a stable order (`Namer`): first the arguments for the query,
then those for its complement, then the other arguments that appear in the dialectical trees (defeaters
and the sub-arguments they attack) in depth-first order, and last — only when they are shown — the
candidates that were not admitted to a line.

Text output wraps to the console's width with a hanging indent, keeps literals whole where it can, and
has an ASCII form (``ascii_only``) for terminals that cannot show △ ▲ ← ⇠ ✗.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

from rich.cells import cell_len
from rich.console import Console, ConsoleOptions, Group, RenderResult
from rich.measure import Measurement
from rich.text import Text
from rich.tree import Tree

from delp import Answer, Argument, DefeatKind, GroundRule, Literal, Mark, NonDefeat, Rejection, Status, TreeNode
from delp.terms import RuleKind, format_label

JSON_SCHEMA_VERSION = 1

NotDefeaters = Mapping[Argument, Sequence[NonDefeat]]
FactLabels = Mapping[Literal, str]


# --- glyphs -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Glyphs:
    undefeated: str
    defeated: str
    proper: str  # an argumentation-line arrow: "is properly defeated by"
    blocking: str  # "is blocked by"
    rejected: str
    dash: str
    range: str


UNICODE = Glyphs("△", "▲", "←", "⇠", "✗", "—", "–")
ASCII = Glyphs("(U)", "(D)", "<-", "<~", "x", "-", "-")
SYMBOLS = "△▲←⇠✗—–"  # what a terminal must be able to encode for the Unicode form


def glyphs(ascii_only: bool) -> Glyphs:
    return ASCII if ascii_only else UNICODE


def mark_glyph(mark: Mark, ascii_only: bool = False) -> str:
    g = glyphs(ascii_only)
    return g.undefeated if mark is Mark.UNDEFEATED else g.defeated


MARK_STYLE = {Mark.UNDEFEATED: "bold green", Mark.DEFEATED: "bold red"}
STATUS_STYLE = {"YES": "bold green", "NO": "bold red", "UNDECIDED": "bold yellow", "UNKNOWN": "bold magenta"}


# --- naming -----------------------------------------------------------------------------------------
@dataclass
class Namer:
    """Names arguments A1, A2, ... in order of first appearance (stable for the same input).

    `visit_answers` fixes the order for a batch of answers: all their arguments and tree nodes first, and
    only then (when asked) the candidates that were not admitted, so that asking for more detail only adds
    names and never renames an argument.
    """

    names: dict[Argument, str] = field(default_factory=dict)
    prefix: str = "A"

    def name(self, a: Argument) -> str:
        got = self.names.get(a)
        if got is None:
            got = f"{self.prefix}{len(self.names) + 1}"
            self.names[a] = got
        return got

    def order(self, a: Argument) -> int:
        """The position of ``a`` in naming order (A1 is 0)."""
        return int(self.name(a)[len(self.prefix) :]) - 1

    def visit_answer(self, ans: Answer, *, rejected: bool = False, not_defeaters: NotDefeaters | None = None) -> None:
        self.visit_answers([ans], rejected=rejected, not_defeaters=not_defeaters)

    def visit_answers(
        self, answers: Iterable[Answer], *, rejected: bool = False, not_defeaters: NotDefeaters | None = None
    ) -> None:
        answers = list(answers)
        for ans in answers:
            for a in ans.arguments:
                self.name(a)
            for a in ans.complement_arguments:
                self.name(a)
            for t in ans.trees:
                self.visit_tree(t)
        if rejected or not_defeaters:
            for ans in answers:
                for t in ans.trees:
                    for n in _preorder(t):
                        if rejected:
                            for att, _k, sub, _why in n.rejected:
                                self.name(att)
                                self.name(sub)
                        for nd in (not_defeaters or {}).get(n.argument, ()):
                            self.name(nd.attacker)
                            self.name(nd.attacked)

    def visit_tree(self, node: TreeNode) -> None:
        for n in _preorder(node):
            self.name(n.argument)
            if n.attacked is not None:
                self.name(n.attacked)


def _preorder(root: TreeNode) -> Iterable[TreeNode]:
    stack = [root]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(reversed(n.children))


def name_list(args: Sequence[Argument], namer: Namer, ascii_only: bool = False) -> str:
    """'A1, A2' or, for three or more consecutive names, 'A5–A9'."""
    names = [namer.name(a) for a in args]
    nums: list[int | None] = []
    for n in names:
        tail = n[len(namer.prefix) :]
        nums.append(int(tail) if n.startswith(namer.prefix) and tail.isdigit() else None)
    out: list[str] = []
    i = 0
    dash = glyphs(ascii_only).range
    while i < len(names):
        j = i
        while j + 1 < len(names) and (k := nums[j]) is not None and nums[j + 1] == k + 1:
            j += 1
        if j - i >= 2:
            out.append(f"{names[i]}{dash}{names[j]}")
        else:
            out.extend(names[i : j + 1])
        i = j + 1
    return ", ".join(out)


# --- plain text pieces ------------------------------------------------------------------------------
def label_text(label: str | None) -> str:
    return "" if label is None else format_label(label)


def rule_text(r: GroundRule, labels: bool = True) -> str:
    t = r.display.text()
    if labels and r.label is not None:
        t = f"{format_label(r.label)} {t}"
    return t


def argument_text(a: Argument, labels: bool = True) -> str:
    if not a.rules:
        return f"<{{}}, {a.conclusion}>"
    return "<{" + "; ".join(rule_text(r, labels) for r in a.rules) + "}, " + str(a.conclusion) + ">"


def answer_line(ans: Answer) -> str:
    return status_line(ans.query, ans.status)


def status_line(query, status) -> str:
    """``query: STATUS``, the plain answer of `delp query`."""
    return f"{query}: {status.value}"


def stats_text(seconds: dict[str, float], counts: dict[str, int], grounding: str) -> str:
    """`delp query --stats`: where the time went (``parse``, ``load``, ``queries``, and ``grounding``
    within the queries) and what the engine built (its statistics, as counted).  ``grounding`` is the
    grounding mode: ``full`` grounds the whole program when loading, ``demand`` in the queries."""
    ms = {k: f"{v * 1000:.1f} ms" for k, v in seconds.items()}
    if grounding == "full":
        where = f"load {ms['load']} (grounding the whole program), queries {ms['queries']}"
    else:
        where = f"load {ms['load']}, queries {ms['queries']} (of which grounding on demand {ms['grounding']})"
    lines = [
        f"stats: parse {ms['parse']}, {where}",
        f"stats: ground rules {counts['ground_rules']:,}, arguments {counts['arguments_built']:,}, "
        f"comparisons {counts['comparisons']:,}, tree nodes {counts['tree_nodes']:,}",
        f"stats: statuses searched {counts['queries_searched']:,}, read off by symmetry "
        f"{counts['statuses_by_symmetry']:,}",
    ]
    return "\n".join(lines)


def outcome(node: TreeNode) -> str:
    """'undefeated', 'defeated' (some undefeated proper defeater) or 'blocked' (only blocking ones)."""
    if node.mark is Mark.UNDEFEATED:
        return "undefeated"
    winners = [c for c in node.children if c.mark is Mark.UNDEFEATED]
    if winners and all(c.kind is DefeatKind.BLOCKING for c in winners):
        return "blocked"
    return "defeated"


def _verdict(words: set[str]) -> str:
    if words == {"blocked"}:
        return "blocked"
    if words == {"defeated"}:
        return "defeated"
    return "defeated or blocked"


def reason(ans: Answer, namer: Namer, *, ascii_only: bool = False) -> str:
    """One line a person can follow: why this answer."""
    q, c = ans.query, ans.complement
    dash = glyphs(ascii_only).dash
    if ans.status is Status.UNKNOWN:
        return f"{q} is not in the language of the program (an unknown predicate or constant)"
    if ans.builtin:
        return f"{q} is a built-in relation, evaluated directly: no argument is involved"
    roots = {t.argument: t for t in ans.trees}
    if ans.status in (Status.YES, Status.NO):
        subject = f"{q} is warranted" if ans.status is Status.YES else f"its complement {c} is warranted"
        w = ans.warranting
        if w is None:  # pragma: no cover - the engine always names the warranting argument
            return subject
        wn = namer.name(w)
        if not w.rules:
            return f"{subject}: it follows from the facts and strict rules alone ({wn} uses no defeasible rule, so nothing can attack it)"
        t = roots.get(w)
        if t is None or (not t.children and not t.rejected):
            return f"{subject}: {wn} supports it and has no defeaters"
        if not t.children:
            return f"{subject}: {wn} supports it, and none of its defeaters can enter an acceptable argumentation line"
        n = len(t.children)
        verdict = _verdict({outcome(ch) for ch in t.children})
        who = f"its defeater {name_list([ch.argument for ch in t.children], namer, ascii_only)} is" if n == 1 else (
            f"each of its {n} defeaters ({name_list([ch.argument for ch in t.children], namer, ascii_only)}) is"
        )
        return f"{subject}: {wn} supports it and is undefeated {dash} {who} {verdict} in turn"
    pro, con = list(ans.arguments), list(ans.complement_arguments)
    if not pro and not con:
        return f"neither is warranted: there is no argument for {q} nor for {c}"
    groups: dict[str, list[Argument]] = {"blocked": [], "defeated": []}
    for a in pro + con:
        t = roots.get(a)
        if t is not None and t.mark is Mark.DEFEATED:
            groups[outcome(t)].append(a)
    words = {k for k, v in groups.items() if v}
    verdict = _verdict(words) if words else "defeated or blocked"
    nl = lambda xs: name_list(xs, namer, ascii_only)  # noqa: E731
    if pro and con:
        body = f"every argument for {q} ({nl(pro)}) and for {c} ({nl(con)}) is {verdict}"
    elif pro:
        body = f"every argument for {q} ({nl(pro)}) is {verdict}, and there is none for {c}"
    else:
        body = f"every argument for {c} ({nl(con)}) is {verdict}, and there is none for {q}"
    if verdict == "defeated or blocked":
        body += f" (blocked: {nl(groups['blocked'])}; defeated: {nl(groups['defeated'])})"
    elif verdict == "blocked":
        body += " (each by an undefeated blocking defeater)"
    return f"neither is warranted: {body}"


# --- a wrapping renderable with a hanging indent --------------------------------------------------
Piece = tuple[str, str]  # (text, style): an unbreakable chunk, including the separator that follows it


class Hanging:
    """Chunks laid out greedily to the available width; continuation lines start at column ``hang``.

    Lines break only between chunks (a literal stays whole); a chunk wider than a line is folded.  When
    ``hang`` would leave less than 40% of the width, continuation lines use ``fallback`` instead.
    """

    def __init__(self, pieces: Sequence[Piece], indent: int = 0, hang: int | None = None, fallback: int | None = None):
        self.pieces = [(t, s) for t, s in pieces if t]
        self.indent = indent
        self.hang = indent + 4 if hang is None else hang
        self.fallback = indent + 4 if fallback is None else fallback

    def plain(self) -> str:
        return " " * self.indent + "".join(t for t, _ in self.pieces).rstrip()

    def layout(self, width: int) -> Text:
        width = max(width, 8)
        longest = max((cell_len(t.strip()) for t, _ in self.pieces[1:]), default=0)
        hang = self.hang
        if hang > width * 0.6 or hang + longest > width:
            hang = self.fallback
        if hang > width - 12 or hang + longest > width:
            hang = min(self.indent, width // 3)
        out = Text(no_wrap=False, overflow="fold")
        line = Text(" " * min(self.indent, width // 2))
        used = line.cell_len
        fresh = True
        for t, s in self.pieces:
            w = cell_len(t.rstrip())
            if not fresh and used + w > width:
                line.rstrip()
                out.append_text(line)
                out.append("\n")
                line = Text(" " * hang)
                used = hang
                t = t.lstrip()
                w = cell_len(t.rstrip())
            line.append(t, style=s or None)
            used += cell_len(t)
            fresh = False
        line.rstrip()
        out.append_text(line)
        return out

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.layout(options.max_width)

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        total = self.indent + sum(cell_len(t) for t, _ in self.pieces)
        longest = max((cell_len(t) for t, _ in self.pieces), default=0)
        return Measurement(min(longest + self.hang, total), total)


def words(text: str, style: str = "") -> list[Piece]:
    """Prose as chunks, one word each (with its trailing space); a literal such as pref(box1, box3) is one
    chunk (a '(' right after a name opens a group that spaces do not split)."""
    out: list[Piece] = []
    cur: list[str] = []
    depth = 0
    prev = " "
    for ch in text:
        if ch == "(" and (depth or prev.isalnum() or prev == "_"):
            depth += 1
        elif ch == ")" and depth:
            depth -= 1
        if ch == " " and not depth:
            if cur:
                out.append(("".join(cur) + " ", style))
                cur = []
        else:
            cur.append(ch)
        prev = ch
    if cur:
        out.append(("".join(cur), style))
    return out


def prose(text: str, style: str = "", indent: int = 0, hang: int | None = None) -> Hanging:
    return Hanging(words(text, style), indent, indent + 2 if hang is None else hang)


class AsciiOnly:
    """Render a renderable as if the terminal could only show ASCII (rich Trees then use ASCII guides)."""

    def __init__(self, renderable) -> None:
        self.renderable = renderable

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        opts = options.copy()
        opts.encoding = "ascii"
        yield from console.render(self.renderable, opts)

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        return Measurement.get(console, options, self.renderable)


# --- arguments as text ------------------------------------------------------------------------------
def rule_pieces(r: GroundRule, label_width: int, style: str = "") -> tuple[list[Piece], int]:
    """The chunks of a rule: its label (padded), 'head -<' and each body element; and where the body starts."""
    d = r.display
    lab = label_text(r.label)
    lab = lab.ljust(label_width) + " " if label_width else ""
    pieces: list[Piece] = []
    if lab:
        pieces.append((lab, "cyan" if not style else style))
    if d.kind is RuleKind.FACT:
        pieces.append((str(d.head), style))
        return pieces, cell_len(lab)
    arrow = "-<" if d.kind is RuleKind.DEFEASIBLE else "<-"
    head = f"{d.head} {arrow} "
    pieces.append((head, style))
    body = [str(b) for b in d.body] or ["true"]
    for i, b in enumerate(body):
        pieces.append((b + (", " if i < len(body) - 1 else ""), style))
    return pieces, cell_len(lab) + cell_len(head)


def rule_renderable(r: GroundRule, indent: int, label_width: int, style: str = "") -> Hanging:
    pieces, body_at = rule_pieces(r, label_width, style)
    lab = label_width + 1 if label_width else 0
    return Hanging(pieces, indent, indent + body_at, indent + lab + 4)


def _label_width(rules: Iterable[GroundRule]) -> int:
    return max((cell_len(label_text(r.label)) for r in rules), default=0)


def argument_renderable(
    a: Argument,
    namer: Namer,
    *,
    derivation: bool = False,
    fact_labels: FactLabels | None = None,
    ascii_only: bool = False,
    indent: int = 2,
) -> Group:
    """An argument as in the paper: its name, its conclusion, and its defeasible rules with their labels.

    With ``derivation`` also the strict rules and facts its derivation uses (top-down order of use).
    """
    parts: list = []
    name = namer.name(a)
    head: list[Piece] = [(name, "bold"), (" for ", ""), (f"{a.conclusion}", "")]
    if not a.rules:
        head[-1] = (f"{a.conclusion}: ", "")
        head += words("no defeasible rule; it follows from the facts and strict rules alone", "italic")
    elif a.rules[0].display.head != a.conclusion:
        head[-1] = (f"{a.conclusion} ", "")
        head += words("(concluded by a strict rule from these):", "italic")
    else:
        head[-1] = (f"{a.conclusion}:", "")
    parts.append(Hanging(head, indent, indent + 4))
    inner = indent + 4
    lw = _label_width(a.rules)
    for r in a.rules:
        parts.append(rule_renderable(r, inner, lw))
    if derivation:
        strict, facts = derivation_parts(a)
        if strict or facts:
            parts.append(Hanging([("uses, from the strict part:", "dim")], inner))
        slw = _label_width(strict)
        for r in strict:
            parts.append(rule_renderable(r, inner + 2, slw, style="dim"))
        if facts:
            pieces: list[Piece] = [("facts: ", "dim")]
            for i, lit in enumerate(facts):
                lab = (fact_labels or {}).get(lit)
                sep = ", " if i < len(facts) - 1 else ""
                pieces.append(((f"{format_label(lab)} " if lab else "") + f"{lit}{sep}", "dim"))
            parts.append(Hanging(pieces, inner + 2, inner + 2 + 7))
    return Group(*parts)


def derivation_parts(a: Argument) -> tuple[list[GroundRule], list[Literal]]:
    """The strict rules and the facts the derivation of ``a`` uses, each once, from the conclusion down."""
    strict: list[GroundRule] = []
    facts: list[Literal] = []
    seen_r: set[int] = set()
    seen_f: set[Literal] = set()
    for st in reversed(a.derivation):
        if st.rule is None:
            if st.literal not in seen_f:
                seen_f.add(st.literal)
                facts.append(st.literal)
        elif st.rule.kind is RuleKind.STRICT and st.rule.id not in seen_r:
            seen_r.add(st.rule.id)
            strict.append(st.rule)
    return strict, facts


# --- trees as text ----------------------------------------------------------------------------------
def _defeat_pieces(n: TreeNode, parent: TreeNode, namer: Namer) -> list[Piece]:
    kind = n.kind.value if n.kind is not None else "?"
    pn = namer.name(parent.argument)
    pieces = words(f"{kind} defeater of {pn} at ", "dim")
    pieces[0] = ("  " + pieces[0][0], "dim")
    at = str(n.attacked.conclusion) if n.attacked is not None else "?"
    if n.attacked is not None and n.attacked != parent.argument:
        pieces.append((at + " ", "dim"))
        pieces += words(f"(its sub-argument {namer.name(n.attacked)})", "dim")
    else:
        pieces.append((at, "dim"))
    return pieces


def node_label(n: TreeNode, parent: TreeNode | None, namer: Namer, ascii_only: bool = False) -> Hanging:
    """'A8 ▲ ~pref(box1, box3)  blocking defeater of A1 at pref(box1, box3) (its sub-argument A9)'."""
    pieces: list[Piece] = [
        (namer.name(n.argument) + " ", "bold"),
        (mark_glyph(n.mark, ascii_only) + " ", MARK_STYLE[n.mark]),
        (str(n.argument.conclusion), ""),
    ]
    if parent is None:
        pieces.append(("  " + outcome(n), MARK_STYLE[n.mark].replace("bold ", "")))
    else:
        pieces += _defeat_pieces(n, parent, namer)
    if n.pruned:
        pieces.append(("  (pruned)", "dim italic"))
    return Hanging(pieces, 0, 4)


_CONDITION = {
    Rejection.BLOCKING_AFTER_BLOCKING: "blocking after blocking",
    Rejection.SUB_ARGUMENT: "sub-argument repetition",
    Rejection.NOT_CONCORDANT: "concordance",
}


def _why_text(why: Rejection, node: TreeNode, depth: int, namer: Namer, plural: bool) -> str:
    it, its = ("they", "their") if plural else ("it", "its")
    if why is Rejection.BLOCKING_AFTER_BLOCKING:
        return f"{namer.name(node.argument)} is itself a blocking defeater, so only a proper defeater may answer it"
    if why is Rejection.SUB_ARGUMENT:
        return f"{it} {'are' if plural else 'is'} a sub-argument of an argument already in the line"
    side = "supporting" if (depth + 1) % 2 == 0 else "interfering"
    return (
        f"{its} rules and those of the {side} arguments already in the line, with the facts and strict rules, "
        f"derive complementary literals"
    )


def why_not_items(
    node: TreeNode,
    depth: int,
    namer: Namer,
    not_defeaters: NotDefeaters | None,
    criterion: str | None,
    ascii_only: bool = False,
) -> list[Hanging]:
    """Why candidates were not admitted below ``node``: grouped by condition and attack point."""
    g = glyphs(ascii_only)
    out: list[Hanging] = []
    groups: dict[tuple, list[Argument]] = {}
    for att, kind, sub, why in node.rejected:
        groups.setdefault(("rejected", why, kind, sub), []).append(att)
    for nd in (not_defeaters or {}).get(node.argument, ()):
        groups.setdefault(("not", None, None, nd.attacked), []).append(nd.attacker)
    pn = namer.name(node.argument)
    for (what, why, kind, sub), atts in groups.items():
        plural = len(atts) > 1
        names = name_list(atts, namer, ascii_only)
        at = f"{sub.conclusion}"
        subref = f" (its sub-argument {namer.name(sub)})" if sub != node.argument else ""
        if what == "rejected":
            kinds = f"{kind.value} defeater{'s' if plural else ''}"
            text = (
                f"{names}: {kinds} of {pn} at {at}{subref}, not admitted to the line "
                f"({_CONDITION[why]}: {_why_text(why, node, depth, namer, plural)})"
            )
        else:
            by = f" by {criterion}" if criterion else ""
            better = f"{namer.name(sub)} is" if sub != node.argument else f"{pn} itself is"
            text = (
                f"{names}: counter-argument{'s' if plural else ''} of {pn} at {at}{subref}, "
                f"not {'defeaters' if plural else 'a defeater'} (the attacked sub-argument {better} better{by})"
            )
        out.append(Hanging([(g.rejected + " ", "yellow")] + words(text, "yellow"), 0, 2))
    return out


def tree_renderable(
    root: TreeNode,
    namer: Namer,
    ascii_only: bool = False,
    why_not: bool = False,
    *,
    not_defeaters: NotDefeaters | None = None,
    criterion: str | None = None,
    max_depth: int | None = None,
) -> "DialecticalTree":
    """A dialectical tree as a rich Tree: name, mark, conclusion, defeater kind and attack point per node."""
    return DialecticalTree(root, namer, ascii_only, why_not, not_defeaters, criterion, max_depth)


class DialecticalTree:
    """A marked dialectical tree drawn as rich Trees that fit the width.

    Each level of a rich Tree costs 4 columns.  When a tree is deeper than the width allows (deepest level
    ``max_depth``, by default what leaves 40 columns for the labels), the subtrees below that level are
    drawn after it as numbered parts ("continued in part 2"), each headed by where it hangs.
    """

    def __init__(
        self,
        root: TreeNode,
        namer: Namer,
        ascii_only: bool = False,
        why_not: bool = False,
        not_defeaters: NotDefeaters | None = None,
        criterion: str | None = None,
        max_depth: int | None = None,
    ) -> None:
        self.root = root
        self.namer = namer
        self.ascii_only = ascii_only
        self.why_not = why_not
        self.not_defeaters = not_defeaters
        self.criterion = criterion
        self.max_depth = max_depth

    def parts(self, width: int) -> list:
        max_depth = self.max_depth if self.max_depth is not None else max(2, (width - 40) // 4)
        namer, g = self.namer, glyphs(self.ascii_only)
        out: list = []
        # (node, its parent, depth of the node in the whole tree, part number)
        pending: list[tuple[TreeNode, TreeNode | None, int, int]] = [(self.root, None, 0, 1)]
        count = 1
        while pending:
            start, start_parent, base, part = pending.pop(0)
            if part > 1:
                out.append(
                    prose(
                        f"{namer.name(self.root.argument)}'s tree, part {part}: the subtree under "
                        f"{namer.name(start_parent.argument) if start_parent else '?'} at depth {base}, continued:",
                        "dim",
                    )
                )
            top = Tree(node_label(start, start_parent, namer, self.ascii_only), guide_style="dim")
            stack: list[tuple[TreeNode, Tree, int]] = [(start, top, base)]
            while stack:
                n, t, depth = stack.pop()
                if depth - base >= max_depth and (n.children or (self.why_not and n is not start)):
                    count += 1
                    pending.append((n, _parent_of(self.root, n, start), depth, count))
                    t.add(Text(f"{g.dash} continued in part {count}", style="dim italic"))
                    continue
                subs = []
                for c in n.children:
                    sub = t.add(node_label(c, n, namer, self.ascii_only))
                    subs.append((c, sub, depth + 1))
                if self.why_not:
                    for item in why_not_items(n, depth, namer, self.not_defeaters, self.criterion, self.ascii_only):
                        t.add(item)
                stack.extend(reversed(subs))
            out.append(AsciiOnly(top) if self.ascii_only else top)
        return out

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        for part in self.parts(options.max_width):
            yield part


def _parent_of(root: TreeNode, target: TreeNode, hint: TreeNode) -> TreeNode | None:
    """The parent of ``target`` (searched from ``hint``, then from the root)."""
    for top in (hint, root):
        stack = [top]
        while stack:
            n = stack.pop()
            for c in n.children:
                if c is target:
                    return n
                stack.append(c)
    return None


def lines_text(root: TreeNode, namer: Namer, ascii_only: bool = False) -> list[str]:
    """The argumentation lines, root first: 'A1 ▲ ⇠ A12 △' (⇠ blocking, ← proper)."""
    return [Hanging(p).plain() for p in _line_pieces(root, namer, ascii_only)]


def _line_pieces(root: TreeNode, namer: Namer, ascii_only: bool) -> list[list[Piece]]:
    g = glyphs(ascii_only)
    out = []
    for line in root.lines():
        pieces: list[Piece] = []
        for i, n in enumerate(line):
            arrow = ""
            if i:
                arrow = (g.blocking if n.kind is DefeatKind.BLOCKING else g.proper) + " "
            sep = " " if i < len(line) - 1 else ""
            pieces.append((f"{arrow}{namer.name(n.argument)} {mark_glyph(n.mark, ascii_only)}{sep}", ""))
        out.append(pieces)
    return out


def lines_renderables(root: TreeNode, namer: Namer, ascii_only: bool = False, indent: int = 4) -> list:
    g = glyphs(ascii_only)
    parts: list = [
        prose(
            f"argumentation lines of {namer.name(root.argument)}'s tree, root first "
            f"({g.proper} proper defeat, {g.blocking} blocking defeat):",
            "dim",
            indent - 2,
        )
    ]
    for pieces in _line_pieces(root, namer, ascii_only):
        parts.append(Hanging(pieces, indent, indent + 4))
    return parts


# --- whole answers as text --------------------------------------------------------------------------
def referenced_arguments(
    ans: Answer, *, why_not: bool = False, not_defeaters: NotDefeaters | None = None
) -> list[Argument]:
    """Arguments the trees mention (nodes, attacked sub-arguments, and with why-not the rejected ones)."""
    seen: dict[Argument, None] = {}
    for t in ans.trees:
        for n in _preorder(t):
            seen.setdefault(n.argument, None)
            if n.attacked is not None:
                seen.setdefault(n.attacked, None)
    if why_not:
        for t in ans.trees:
            for n in _preorder(t):
                for att, _k, sub, _w in n.rejected:
                    seen.setdefault(att, None)
                    seen.setdefault(sub, None)
                for nd in (not_defeaters or {}).get(n.argument, ()):
                    seen.setdefault(nd.attacker, None)
                    seen.setdefault(nd.attacked, None)
    return list(seen)


def explain_renderables(
    ans: Answer,
    namer: Namer,
    *,
    ascii_only: bool = False,
    derivation: bool = False,
    lines: bool = False,
    why_not: bool = False,
    not_defeaters: NotDefeaters | None = None,
    fact_labels: FactLabels | None = None,
    criterion: str | None = None,
) -> list:
    """Everything `--explain` shows for one answer, as rich renderables (see docs/explain.md).

    ``not_defeaters`` (argument -> counter-arguments that are not defeaters) and ``fact_labels`` (fact
    literal -> label) are plain data the caller may have; without them --why-not shows only the
    acceptability conditions and --derivation shows facts without their labels.
    """
    namer.visit_answer(ans, rejected=why_not, not_defeaters=not_defeaters if why_not else None)
    g = glyphs(ascii_only)
    parts: list = []
    head = Text()
    head.append(f"{ans.query}: ", style="bold")
    head.append(ans.status.value, style=STATUS_STYLE.get(ans.status.value, "bold"))
    parts.append(head)
    parts.append(prose(reason(ans, namer, ascii_only=ascii_only), "italic", 2, 4))
    if ans.status is Status.UNKNOWN or ans.builtin:
        return parts
    listed: set[Argument] = set()
    for lit, args in ((ans.query, ans.arguments), (ans.complement, ans.complement_arguments)):
        parts.append(Text(""))
        title = f"Arguments for {lit} ({len(args)}):" if args else f"Arguments for {lit}: none"
        parts.append(Text(title, style="bold"))
        for a in args:
            listed.add(a)
            parts.append(argument_renderable(a, namer, derivation=derivation, fact_labels=fact_labels, ascii_only=ascii_only))
    others = [a for a in referenced_arguments(ans, why_not=why_not, not_defeaters=not_defeaters) if a not in listed]
    if others:
        others.sort(key=namer.order)
        parts.append(Text(""))
        parts.append(prose("Other arguments in the trees (defeaters, and the sub-arguments they attack):", "bold"))
        for a in others:
            parts.append(argument_renderable(a, namer, derivation=derivation, fact_labels=fact_labels, ascii_only=ascii_only))
    if ans.trees:
        parts.append(Text(""))
        if ans.full:
            title = "Dialectical trees (full):"
        else:
            title = (
                "Dialectical trees (pruned: once a defeater is found undefeated, its siblings are not explored; "
                "--full shows the whole trees):"
            )
        parts.append(prose(title, "bold"))
        parts.append(
            prose(
                (f"{g.undefeated} undefeated, {g.defeated} defeated" if ascii_only else f"{g.undefeated} undefeated (U), {g.defeated} defeated (D)")
                + "; each defeater is shown under the argument "
                "it defeats" + ("" if ans.full else "; (pruned): the node was settled before all its defeaters were explored; the unexplored ones are not shown"),
                "dim",
                2,
            )
        )
        for i, t in enumerate(ans.trees):
            if i:
                parts.append(Text(""))
            parts.append(tree_renderable(t, namer, ascii_only, why_not, not_defeaters=not_defeaters, criterion=criterion))
            if lines:
                parts.extend(lines_renderables(t, namer, ascii_only))
    return parts


def arguments_renderables(
    found: Sequence[tuple[Literal, Sequence[Argument]]],
    namer: Namer,
    *,
    derivation: bool = False,
    defeaters: Mapping[Argument, Sequence[tuple[Argument, str, Argument]]] | None = None,
    not_defeaters: NotDefeaters | None = None,
    fact_labels: FactLabels | None = None,
    ascii_only: bool = False,
    criterion: str | None = None,
) -> list:
    """`delp args`: the arguments for each literal; with ``defeaters``, each one's defeaters and non-defeaters."""
    g = glyphs(ascii_only)
    parts: list = []
    listed: list[Argument] = []
    for lit, args in found:
        for a in args:
            namer.name(a)
    for lit, args in found:
        for a in args:
            for b, _k, s in (defeaters or {}).get(a, ()):
                namer.name(b)
                namer.name(s)
            for nd in (not_defeaters or {}).get(a, ()):
                namer.name(nd.attacker)
                namer.name(nd.attacked)
    mentioned: dict[Argument, None] = {}
    for lit, args in found:
        if parts:
            parts.append(Text(""))
        parts.append(Text(f"Arguments for {lit} ({len(args)}):", style="bold"))
        for a in args:
            listed.append(a)
            parts.append(argument_renderable(a, namer, derivation=derivation, fact_labels=fact_labels, ascii_only=ascii_only))
            if defeaters is None:
                continue
            ds = defeaters.get(a, ())
            if not ds:
                parts.append(prose("no defeaters", "dim", 6))
            for b, k, s in ds:
                mentioned.setdefault(b, None)
                mentioned.setdefault(s, None)
                where = f"{s.conclusion}" + (f" (its sub-argument {namer.name(s)})" if s != a else "")
                parts.append(prose(f"{k} defeater: {namer.name(b)} for {b.conclusion}, at {where}", "", 6, 8))
            for nd in (not_defeaters or {}).get(a, ()):
                mentioned.setdefault(nd.attacker, None)
                mentioned.setdefault(nd.attacked, None)
                s = nd.attacked
                where = f"{s.conclusion}" + (f" (its sub-argument {namer.name(s)})" if s != a else "")
                by = f" by {criterion}" if criterion else ""
                parts.append(
                    prose(
                        f"{g.rejected} not a defeater: {namer.name(nd.attacker)} for {nd.attacker.conclusion} counter-argues at "
                        f"{where}, but the attacked sub-argument is better{by}",
                        "yellow",
                        6,
                        8,
                    )
                )
    others = [a for a in mentioned if a not in set(listed)]
    if others:
        others.sort(key=namer.order)
        parts.append(Text(""))
        parts.append(prose("Defeaters, counter-arguments and sub-arguments mentioned above:", "bold"))
        for a in others:
            parts.append(argument_renderable(a, namer, derivation=derivation, fact_labels=fact_labels, ascii_only=ascii_only))
    return parts


def group(parts: list) -> Group:
    return Group(*parts)


# --- JSON (docs/json-schema.json) ---------------------------------------------------------------------
def rule_json(r: GroundRule) -> dict:
    d = r.display
    return {
        "label": r.label,
        "text": d.text(),
        "kind": r.kind.value,
        "head": str(d.head),
        "body": [str(b) for b in d.body],
    }


def argument_json(a: Argument, namer: Namer, *, derivation: bool = False, fact_labels: FactLabels | None = None) -> dict:
    out: dict = {
        "name": namer.name(a),
        "conclusion": str(a.conclusion),
        "strict": not a.rules,
        "rules": [rule_json(r) for r in a.rules],
    }
    if derivation:
        steps: list[dict] = []
        for st in a.derivation:
            if st.rule is None:
                lab = (fact_labels or {}).get(st.literal)
                steps.append({"literal": str(st.literal), "kind": "fact", "label": lab, "rule": None})
            else:
                steps.append({"literal": str(st.literal), "kind": st.rule.kind.value, "label": st.rule.label, "rule": rule_json(st.rule)})
        out["derivation"] = steps
    return out


def tree_json(root: TreeNode, namer: Namer, *, not_defeaters: NotDefeaters | None = None) -> dict:
    def node(n: TreeNode, parent: TreeNode | None) -> dict:
        j: dict = {
            "argument": namer.name(n.argument),
            "conclusion": str(n.argument.conclusion),
            "mark": n.mark.value,
            "defeat": None,
            "pruned": n.pruned,
            "children": [],
            "rejected": [
                {
                    "argument": namer.name(a),
                    "conclusion": str(a.conclusion),
                    "kind": k.value,
                    "attacked": namer.name(s),
                    "at": str(s.conclusion),
                    "condition": why.value,
                }
                for a, k, s, why in n.rejected
            ],
        }
        if parent is not None and n.kind is not None and n.attacked is not None:
            j["defeat"] = {
                "kind": n.kind.value,
                "of": namer.name(parent.argument),
                "attacked": namer.name(n.attacked),
                "at": str(n.attacked.conclusion),
            }
        if not_defeaters is not None:
            j["not_defeaters"] = [
                {
                    "argument": namer.name(nd.attacker),
                    "conclusion": str(nd.attacker.conclusion),
                    "attacked": namer.name(nd.attacked),
                    "at": str(nd.attacked.conclusion),
                }
                for nd in not_defeaters.get(n.argument, ())
            ]
        return j

    out = node(root, None)
    stack = [(root, out)]
    while stack:
        n, j = stack.pop()
        for c in n.children:
            cj = node(c, n)
            j["children"].append(cj)
            stack.append((c, cj))
    return out


def answer_json(
    ans: Answer,
    namer: Namer,
    explain: bool = False,
    *,
    not_defeaters: NotDefeaters | None = None,
    ascii_only: bool = False,
) -> dict:
    if explain:
        namer.visit_answer(ans, rejected=True, not_defeaters=not_defeaters)
    d: dict = {
        "query": str(ans.query),
        "answer": ans.status.value,
        "warranted_by": namer.name(ans.warranting) if ans.warranting is not None else None,
    }
    if explain:
        d["reason"] = reason(ans, namer, ascii_only=ascii_only)
        d["in_language"] = ans.in_language
        d["builtin"] = ans.builtin
        d["full"] = ans.full
        d["arguments"] = [namer.name(a) for a in ans.arguments]
        d["complement_arguments"] = [namer.name(a) for a in ans.complement_arguments]
        d["trees"] = [tree_json(t, namer, not_defeaters=not_defeaters) for t in ans.trees]
    return d


def arguments_table_json(namer: Namer, *, derivation: bool = False, fact_labels: FactLabels | None = None) -> list[dict]:
    return [argument_json(a, namer, derivation=derivation, fact_labels=fact_labels) for a in list(namer.names)]


def results_json(
    results: Sequence[dict], namer: Namer, explain: bool, *, derivation: bool = False, fact_labels: FactLabels | None = None
) -> str:
    doc: dict = {"schema": JSON_SCHEMA_VERSION, "results": list(results)}
    doc["arguments"] = arguments_table_json(namer, derivation=derivation, fact_labels=fact_labels)
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def arguments_document_json(
    found: Sequence[tuple[Literal, Sequence[Argument]]],
    namer: Namer,
    *,
    defeaters: Mapping[Argument, Sequence[tuple[Argument, str, Argument]]] | None = None,
    not_defeaters: NotDefeaters | None = None,
    derivation: bool = False,
    fact_labels: FactLabels | None = None,
) -> str:
    """`delp args --format json`."""
    lits = []
    for lit, args in found:
        for a in args:
            namer.name(a)
    for lit, args in found:
        entry: dict = {"literal": str(lit), "arguments": [namer.name(a) for a in args]}
        if defeaters is not None:
            entry["defeaters"] = {
                namer.name(a): [
                    {"argument": namer.name(b), "kind": k, "attacked": namer.name(s), "at": str(s.conclusion)}
                    for b, k, s in defeaters.get(a, ())
                ]
                for a in args
            }
            entry["not_defeaters"] = {
                namer.name(a): [
                    {"argument": namer.name(nd.attacker), "attacked": namer.name(nd.attacked), "at": str(nd.attacked.conclusion)}
                    for nd in (not_defeaters or {}).get(a, ())
                ]
                for a in args
            }
        lits.append(entry)
    doc = {
        "schema": JSON_SCHEMA_VERSION,
        "literals": lits,
        "arguments": arguments_table_json(namer, derivation=derivation, fact_labels=fact_labels),
    }
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


# --- DOT (Graphviz) ---------------------------------------------------------------------------------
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


# --- the REPL (cli/repl.py) -------------------------------------------------------------------------
# Small renderers used by `delp repl`; kept separate so the rest of this module can change freely.
def listing_lines(program, predicate: str | None = None, arity: int | None = None) -> list[str]:
    """The clauses of ``program`` in source order, as source text (``:listing``).

    With ``predicate`` (and optionally ``arity``): only the clauses whose head has that predicate (either
    sign), then the priorities that name one of their labels.
    """
    if predicate is None:
        return [str(r) for r in program.rules] + [str(p) for p in program.priorities]
    rules = [
        r
        for r in program.rules
        if r.head.predicate == predicate and (arity is None or r.head.arity == arity)
    ]
    labels = {r.label for r in rules if r.label is not None}
    prios = [p for p in program.priorities if p.higher in labels or p.lower in labels]
    return [str(r) for r in rules] + [str(p) for p in prios]


def instances_summary(answers: Sequence[Answer]) -> str:
    """``6 instances: 1 YES, 1 NO, 4 UNDECIDED`` (statuses with no instance are left out)."""
    counts: dict[str, int] = {}
    for a in answers:
        counts[a.status.value] = counts.get(a.status.value, 0) + 1
    parts = [f"{counts[s.value]} {s.value}" for s in Status if s.value in counts]
    n = len(answers)
    return f"{n} instance{'s' if n != 1 else ''}" + (": " + ", ".join(parts) if parts else "")


def ground_program_text(gp) -> str:
    """The ground program (`delp ground`, the REPL's :ground), one clause per line."""
    out = [f"% ground program: {len(gp.facts)} facts, {len(gp.rules)} rules"]
    out.append("% facts")
    for f in gp.facts:
        out.append(f"{gp.lit(f)}.")
    for kind, title in ((RuleKind.STRICT, "strict rules"), (RuleKind.DEFEASIBLE, "defeasible rules")):
        out.append(f"% {title}")
        for r in gp.rules:
            if r.kind is kind:
                out.append(str(r.display))
    return "\n".join(out) + "\n"
