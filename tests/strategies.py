"""Hypothesis strategies: small random DeLP programs, as clause lists and as text."""

from __future__ import annotations

from hypothesis import strategies as st

ATOMS = ["p", "q", "r", "s", "t"]


@st.composite
def literal(draw, atoms=ATOMS):
    a = draw(st.sampled_from(atoms))
    return ("~" if draw(st.booleans()) else "") + a


@st.composite
def clauses(draw, max_facts=3, max_strict=3, max_defeasible=6):
    """A list of clause texts: facts, strict rules (non-empty bodies), defeasible rules and presumptions."""
    out = []
    for _ in range(draw(st.integers(0, max_facts))):
        out.append(f"{draw(literal())}.")
    for _ in range(draw(st.integers(0, max_strict))):
        body = draw(st.lists(literal(), min_size=1, max_size=2, unique=True))
        out.append(f"{draw(literal())} <- {', '.join(body)}.")
    for _ in range(draw(st.integers(1, max_defeasible))):
        body = draw(st.lists(literal(), min_size=0, max_size=2, unique=True))
        out.append(f"{draw(literal())} -< {', '.join(body) if body else 'true'}.")
    return out


def all_literals():
    return ATOMS + ["~" + a for a in ATOMS]


@st.composite
def unary_programs(draw, max_constants=5):
    """Programs whose rules repeat over constants (so that alike arguments abound, as in the arena): a
    nullary conclusion c, unary predicates q0..q3 over the constants 1..n, rules over one variable X with
    heads c, ~c or q_j(X), and random facts q_j(i).  Returns (text, queries)."""
    n = draw(st.integers(1, max_constants))
    preds = ["q0", "q1", "q2", "q3"]

    def unary():
        return ("~" if draw(st.booleans()) else "") + draw(st.sampled_from(preds)) + "(X)"

    lines = [f"{p}({i})." for p in preds for i in range(1, n + 1) if draw(st.integers(0, 2)) == 0]
    for _ in range(draw(st.integers(2, 7))):
        head = draw(st.sampled_from(["c", "~c", "c", "~c", "unary"]))
        head = unary() if head == "unary" else head
        body = draw(st.lists(st.sampled_from(preds), min_size=1, max_size=2, unique=True))
        arrow = draw(st.sampled_from(["-<", "-<", "-<", "<-"]))
        lines.append(f"{head} {arrow} {', '.join(b + '(X)' for b in body)}.")
    lines.append("c -< q0(1).")  # c is always in the language
    queries = ["c", "~c"] + [f"{p}({i})" for p in preds[:2] for i in range(1, n + 1)]
    return " ".join(lines), queries
