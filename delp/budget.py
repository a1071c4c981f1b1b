"""Explicit resource budgets.  Exceeding one raises `BudgetExceeded`: delp never returns a partial answer."""

from __future__ import annotations

import gc
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator

from .errors import BudgetExceeded, Interrupted


@dataclass(frozen=True, slots=True)
class Budget:
    """Limits for one `Reasoner`.  ``seconds`` applies to each query separately."""

    max_arguments: int = 200_000          # arguments built, over all literals
    max_candidates: int = 2_000_000       # candidate rule sets examined while building arguments
    max_tree_nodes: int = 1_000_000       # dialectical-tree nodes visited per query
    max_activation_sets: int = 200_000    # activation sets built per specificity comparison
    max_ground_rules: int = 2_000_000     # ground rule instances
    seconds: float = 60.0                 # wall-clock seconds per query


@dataclass(slots=True)
class Meter:
    """Counters that check themselves against a `Budget`."""

    budget: Budget
    arguments: int = 0
    candidates: int = 0
    tree_nodes: int = 0  # in the current (or last) query
    tree_nodes_total: int = 0  # over all queries
    comparisons: int = 0
    deadline: float = field(default=float("inf"))
    # set by `Reasoner.interrupt` (a signal handler, another thread): the running query stops at its next
    # check; cleared when a query starts
    interrupted: bool = False

    def start_query(self) -> None:
        self.tree_nodes = 0
        self.interrupted = False
        self.deadline = time.monotonic() + self.budget.seconds

    def stop_query(self) -> None:
        self.deadline = float("inf")

    def tick_time(self) -> None:
        if self.interrupted:
            raise Interrupted()
        if time.monotonic() > self.deadline:
            raise BudgetExceeded("seconds per query", self.budget.seconds, "raise --max-seconds, or simplify the program")

    def add_arguments(self, n: int) -> None:
        self.arguments += n
        if self.arguments > self.budget.max_arguments:
            raise BudgetExceeded("arguments built", self.budget.max_arguments, "raise --max-arguments")
        self.tick_time()

    def add_candidates(self, n: int) -> None:
        self.candidates += n
        if self.candidates > self.budget.max_candidates:
            raise BudgetExceeded("candidate argument sets examined", self.budget.max_candidates, "raise --max-arguments")
        self.tick_time()

    def add_tree_node(self) -> None:
        self.tree_nodes += 1
        self.tree_nodes_total += 1
        if self.tree_nodes > self.budget.max_tree_nodes:
            raise BudgetExceeded("dialectical-tree nodes per query", self.budget.max_tree_nodes, "raise --max-tree-nodes")
        if self.tree_nodes & 255 == 0:
            self.tick_time()


@contextmanager
def no_cyclic_gc() -> Iterator[None]:
    """Pause Python's cyclic garbage collector around one engine call (grounding, a query).

    The engine allocates millions of small acyclic objects (tuples, frozensets, dicts) that reference
    counting frees; the cyclic collector, triggered by allocation counts, would scan them over and over —
    about 40% of a large grounding.  It is switched back on (if it was on) when the call ends.

    Public: wrap a batch of queries in it (``with delp.no_cyclic_gc(): ...``) to keep the collector off
    between them too — otherwise it runs after each query over everything the reasoner holds.  The engine
    leaves no cyclic garbage (a dropped `Reasoner` is freed by reference counting)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
