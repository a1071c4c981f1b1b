"""What every presentation format shares: argument names, glyphs, plain-text pieces and the reasons.

Nothing here imports rich or click: the JSON documents (`cli/jsondoc.py`) and DOT (`cli/dot.py`) are built
from these pieces alone, so that a program that is not a terminal (an HTTP server) can use them.  Like the
rest of the presentation layer, this module only reads the engine's immutable results (`Answer`,
`Argument`, `TreeNode`, `NonDefeat`) and never calls back into the engine.

Names: arguments are called A1, A2, ... in a stable order (`Namer`): first the arguments for the queries
and their complements (the roots of the dialectical trees, of every answer in the batch, in order), then
the other arguments that appear in the dialectical trees (defeaters and the sub-arguments they attack) in
depth-first order, and last — only when they are shown — the candidates that were not admitted to a line.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

from delp import Answer, Argument, DefeatKind, GroundRule, Literal, Mark, NonDefeat, Status, TreeNode
from delp.terms import RuleKind, format_label

NotDefeaters = Mapping[Argument, Sequence[NonDefeat]]
FactLabels = Mapping[Literal, str]


# --- glyphs -----------------------------------------------------------------------------------------
class Glyphs:
    """The symbols a drawing uses (`UNICODE` or `ASCII`).  (Plain classes here: a dataclass costs about
    1 ms to create at every start.)"""

    __slots__ = ("undefeated", "defeated", "proper", "blocking", "rejected", "dash", "range")

    def __init__(self, undefeated: str, defeated: str, proper: str, blocking: str, rejected: str, dash: str,
                 range: str) -> None:
        self.undefeated = undefeated
        self.defeated = defeated
        self.proper = proper  # an argumentation-line arrow: "is properly defeated by"
        self.blocking = blocking  # "is blocked by"
        self.rejected = rejected
        self.dash = dash
        self.range = range


UNICODE = Glyphs("△", "▲", "←", "⇠", "✗", "—", "–")
ASCII = Glyphs("(U)", "(D)", "<-", "<~", "x", "-", "-")
SYMBOLS = "△▲←⇠✗—–"  # what a terminal must be able to encode for the Unicode form


def glyphs(ascii_only: bool) -> Glyphs:
    return ASCII if ascii_only else UNICODE


def mark_glyph(mark: Mark, ascii_only: bool = False) -> str:
    g = glyphs(ascii_only)
    return g.undefeated if mark is Mark.UNDEFEATED else g.defeated


# --- naming -----------------------------------------------------------------------------------------
class Namer:
    """Names arguments A1, A2, ... in order of first appearance (stable for the same input).

    `visit_answers` fixes the order for a batch of answers: the arguments of every answer (its query's, then
    its complement's: the roots of its trees, which do not depend on pruning), then the other tree nodes,
    and only then (when asked) the candidates that were not admitted, so that asking for more detail only
    adds names and never renames an argument, and the roots keep their names with or without --full.
    """

    __slots__ = ("names", "prefix")

    def __init__(self, names: dict[Argument, str] | None = None, prefix: str = "A") -> None:
        self.names: dict[Argument, str] = {} if names is None else names
        self.prefix = prefix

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
        # the roots first — every answer's arguments for its query, then for the complement — which are
        # the same whether the trees are pruned or full: A1..An name the same arguments in both views
        for ans in answers:
            for a in ans.arguments:
                self.name(a)
            for a in ans.complement_arguments:
                self.name(a)
        for ans in answers:
            for t in ans.trees:
                self.visit_tree(t)
        if rejected or not_defeaters:
            for ans in answers:
                for t in ans.trees:
                    for n in preorder(t):
                        if rejected:
                            for att, _k, sub, _why in n.rejected:
                                self.name(att)
                                self.name(sub)
                        for nd in (not_defeaters or {}).get(n.argument, ()):
                            self.name(nd.attacker)
                            self.name(nd.attacked)

    def visit_tree(self, node: TreeNode) -> None:
        for n in preorder(node):
            self.name(n.argument)
            if n.attacked is not None:
                self.name(n.attacked)


def preorder(root: TreeNode) -> Iterable[TreeNode]:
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


UNSETTLED = "defeated or blocked"  # the outcome of a pruned node whose undefeated defeaters shown all block it


def outcome(node: TreeNode) -> str:
    """How a node of a marked dialectical tree ends up, claiming only what its tree establishes.

    A node is defeated (marked D) iff some defeater of it (a child) is undefeated; the explanation calls it
    *defeated* when one of those is a proper defeater and *blocked* when they are all blocking ones.
    Marks are the same in pruned and full trees, so an undefeated proper defeater shown settles
    'defeated'.  'blocked' is about every undefeated defeater, so it needs them all: a pruned node (its
    search stopped at the first undefeated defeater, the others not explored) whose undefeated defeaters
    shown are blocking ones is only known to be `UNSETTLED` ("defeated or blocked") — an unexplored
    defeater may be an undefeated proper one.  Returns 'undefeated', 'defeated', 'blocked' or UNSETTLED.
    """
    if node.mark is Mark.UNDEFEATED:
        return "undefeated"
    winners = [c for c in node.children if c.mark is Mark.UNDEFEATED]
    if any(c.kind is DefeatKind.PROPER for c in winners):
        return "defeated"
    if winners and not node.pruned:
        return "blocked"
    return UNSETTLED


def outcome_text(node: TreeNode) -> str:
    """`outcome` as a tree's root shows it: UNSETTLED says why it is not settled."""
    o = outcome(node)
    return f"{o} (a blocking defeater stands; others unexplored)" if o == UNSETTLED else o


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
    groups: dict[str, list[Argument]] = {"blocked": [], "defeated": [], UNSETTLED: []}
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
    if words == {UNSETTLED}:
        body += " (each has an undefeated blocking defeater; its other defeaters were not explored)"
    elif verdict == "defeated or blocked":
        shown = [f"{k}: {nl(groups[k])}" for k in ("blocked", "defeated") if groups[k]]
        if groups[UNSETTLED]:
            shown.append(f"an undefeated blocking defeater stands, the others not explored: {nl(groups[UNSETTLED])}")
        body += " (" + "; ".join(shown) + ")"
    elif verdict == "blocked":
        body += " (each by an undefeated blocking defeater)"
    return f"neither is warranted: {body}"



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


def instances_summary(answers: Sequence[Answer], others: int = 0, others_status: Status | None = None) -> str:
    """``6 instances: 1 YES, 1 NO, 4 UNDECIDED`` (statuses with no instance are left out); ``others``
    instances not listed, each with ``others_status``, are counted too."""
    counts: dict[str, int] = {}
    for a in answers:
        counts[a.status.value] = counts.get(a.status.value, 0) + 1
    if others and others_status is not None:
        counts[others_status.value] = counts.get(others_status.value, 0) + others
    parts = [f"{counts[s.value]} {s.value}" for s in Status if s.value in counts]
    n = len(answers) + (others if others_status is not None else 0)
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
