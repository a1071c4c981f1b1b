"""Explicit resource budgets.  Exceeding one raises `BudgetExceeded`: delp never returns a partial answer."""

from __future__ import annotations

import gc
import os
import time
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterator, final

from .errors import BudgetExceeded, Interrupted
from .interrupts import let_handlers_run


def _statm_reader() -> Callable[[], int] | None:
    """A function giving the process's resident memory in bytes (Linux: /proc/self/statm), or None where
    the platform does not tell it cheaply."""
    try:
        page = os.sysconf("SC_PAGE_SIZE")
        with open("/proc/self/statm", "rb") as f:
            int(f.read().split()[1])
    except (OSError, ValueError, AttributeError, IndexError):
        return None

    def rss() -> int:  # os.open/os.read: about a third of the cost of open() and its buffered reader
        fd = os.open("/proc/self/statm", os.O_RDONLY)
        try:
            return int(os.read(fd, 256).split()[1]) * page
        finally:
            os.close(fd)

    return rss


resident_bytes = _statm_reader()
MEMORY_CHECK_SECONDS = 0.005  # the resident memory is read at most this often (a read costs ~10 µs)


@dataclass(frozen=True, slots=True)
class Budget:
    """Limits for one `Reasoner`.  ``seconds`` applies to each query separately."""

    max_arguments: int = 200_000          # arguments built, over all literals
    max_candidates: int = 2_000_000       # candidate rule sets examined while building arguments
    max_tree_nodes: int = 1_000_000       # dialectical-tree nodes visited per query
    max_activation_sets: int = 200_000    # activation sets built per specificity comparison
    max_ground_rules: int = 2_000_000     # ground rule instances
    seconds: float = 60.0                 # wall-clock seconds per query (and for loading)
    max_memory_mb: float = 2048.0         # MiB the resident memory may grow by during a query (or loading)
    max_instances: int = 100_000          # ground instances of one query with variables


class Meter:
    """Counters that check themselves against a `Budget`.  A plain slotted class (a dataclass costs about
    1 ms to create at import, at every start)."""

    __slots__ = (
        "budget", "arguments", "supports", "candidates", "tree_nodes", "tree_nodes_total", "comparisons",
        "deadline", "interrupted", "memory_base", "memory_peak", "_memory_cap", "_next_memory",
        "_batches", "_batch_deadline", "_batch_memory",
    )

    def __init__(self, budget: Budget) -> None:
        self.budget = budget
        self.arguments = 0
        self.supports = 0  # minimal supports settled: the arguments of every literal on the way to a query's
        self.candidates = 0
        self.tree_nodes = 0  # in the current (or last) query
        self.tree_nodes_total = 0  # over all queries
        self.comparisons = 0
        self.deadline = float("inf")
        # set by `Reasoner.interrupt` (a signal handler, another thread): the running query stops at its
        # next check; cleared when a query starts
        self.interrupted = False
        self.memory_base = 0  # resident bytes when the query (or loading) started
        self.memory_peak = 0  # the largest growth seen over that, in bytes (statistics)
        self._memory_cap = float("inf")
        self._next_memory = float("inf")
        # a batch of queries (`batch`): nesting depth, its deadline, the resident bytes at its start (-1:
        # not measured)
        self._batches = 0
        self._batch_deadline = float("inf")
        self._batch_memory = -1

    def __repr__(self) -> str:
        return (f"Meter(arguments={self.arguments}, candidates={self.candidates}, tree_nodes={self.tree_nodes}, "
                f"comparisons={self.comparisons})")

    def start_query(self) -> None:
        """Start the budgets of one query, or of loading: the clock, the memory baseline, interrupts.
        Inside a batch (`batch`) the clock and the baseline are the batch's, and a batch already over its
        time or memory stops here, before the query does any work."""
        self.tree_nodes = 0
        now = time.monotonic()
        measured = resident_bytes is not None and self.budget.max_memory_mb != float("inf")
        if not self._batches:
            self.interrupted = False
            self.deadline = now + self.budget.seconds
            if measured:
                self._measure_from(resident_bytes(), now)  # type: ignore[misc]  # measured: known
            return
        if self.interrupted:  # an interrupt between two queries of a batch stops the batch
            raise Interrupted()
        if now > self._batch_deadline:
            raise self._out_of_time()
        self.deadline = self._batch_deadline
        if measured and self._batch_memory >= 0:
            self._measure_from(self._batch_memory, now)
            self._check_memory(resident_bytes())  # type: ignore[misc]  # measured: known

    def stop_query(self) -> None:
        """End one query's budgets (inside a batch, the batch's clock keeps running for the work between
        its queries)."""
        if self._batches:
            self.deadline = self._batch_deadline
            return
        self.deadline = float("inf")
        self._next_memory = float("inf")

    def batch(self) -> "Batch":
        """A context manager: the queries (and loading, and other metered work) inside it share one time
        budget and one memory budget, counted from its start — ``Budget.seconds`` and ``max_memory_mb``
        bound the batch as a whole, as a server bounds one request.  The count budgets (tree nodes,
        arguments, ...) stay as they are.  Nested batches are one: the outermost."""
        return Batch(self)

    def start_batch(self) -> None:
        if not self._batches:
            self.interrupted = False
            now = time.monotonic()
            self._batch_deadline = now + self.budget.seconds
            if resident_bytes is not None and self.budget.max_memory_mb != float("inf"):
                self._batch_memory = resident_bytes()
                self._measure_from(self._batch_memory, now)
            self.deadline = self._batch_deadline
        self._batches += 1

    def stop_batch(self) -> None:
        self._batches -= 1
        if not self._batches:
            self._batch_deadline = float("inf")
            self._batch_memory = -1
            self.deadline = float("inf")
            self._next_memory = float("inf")

    def _measure_from(self, base: int, now: float) -> None:
        """Measure the memory budget from ``base`` resident bytes, read first at the next check."""
        self.memory_base = base
        self._memory_cap = self.budget.max_memory_mb * 1024 * 1024
        self._next_memory = now + MEMORY_CHECK_SECONDS

    def _out_of_time(self) -> BudgetExceeded:
        if self._batches:
            return BudgetExceeded("seconds per batch of queries (one server request)", self.budget.seconds,
                                  "raise --max-seconds, or ask fewer queries at once")
        return BudgetExceeded("seconds per query", self.budget.seconds, "raise --max-seconds, or simplify the program")

    def _check_memory(self, rss: int) -> None:
        grown = rss - self.memory_base
        if grown > self.memory_peak:
            self.memory_peak = grown
        if grown > self._memory_cap:
            if self._batches:
                raise BudgetExceeded(
                    "memory (MiB the process grew by in one batch of queries: one server request)",
                    self.budget.max_memory_mb,
                    "raise --max-memory, or ask fewer queries at once",
                )
            raise BudgetExceeded(
                "memory (MiB the process grew by in one query or load)",
                self.budget.max_memory_mb,
                "raise --max-memory, or bind more of the query or program",
            )

    def tick_time(self) -> None:
        """Check the interrupt flag, the clock and (every `MEMORY_CHECK_SECONDS`) the memory budget.
        Called throughout grounding, argument construction, the tree search and long comparisons."""
        let_handlers_run()  # the compiled engine: a Ctrl-C handler runs here (delp/interrupts.py)
        if self.interrupted:
            raise Interrupted()
        now = time.monotonic()
        if now > self.deadline:
            raise self._out_of_time()
        if now >= self._next_memory:
            self._next_memory = now + MEMORY_CHECK_SECONDS
            self._check_memory(resident_bytes())  # type: ignore[misc]  # set only where it is known

    def add_arguments(self, n: int) -> None:
        self.arguments += n
        if self.arguments > self.budget.max_arguments:
            raise BudgetExceeded("arguments built", self.budget.max_arguments, "raise --max-arguments")
        self.tick_time()

    def add_supports(self, n: int) -> None:
        """Count the minimal supports (arguments) of literals settled on the way to a query's arguments:
        ``max_arguments`` bounds them too, so that it bounds the work before the query's own arguments."""
        self.supports += n
        self.check_supports(0)

    def check_supports(self, pending: int) -> None:
        """Stop a minimization that already holds more arguments than the budget allows (``pending``:
        those it has kept so far); read the clock."""
        if self.supports + pending > self.budget.max_arguments:
            raise BudgetExceeded(
                "arguments built (counting the arguments of the literals they are built from)",
                self.budget.max_arguments,
                "raise --max-arguments",
            )
        self.tick_time()

    def add_candidates(self, n: int) -> None:
        self.candidates += n
        if self.candidates > self.budget.max_candidates:
            raise BudgetExceeded("candidate argument sets examined", self.budget.max_candidates, "raise --max-candidates")
        self.tick_time()

    def add_tree_node(self) -> None:
        self.tree_nodes += 1
        self.tree_nodes_total += 1
        if self.tree_nodes > self.budget.max_tree_nodes:
            raise BudgetExceeded("dialectical-tree nodes per query", self.budget.max_tree_nodes, "raise --max-tree-nodes")
        if self.tree_nodes & 255 == 0:
            self.tick_time()


@final
class Batch:
    """`Meter.batch`'s context manager."""

    __slots__ = ("meter",)

    def __init__(self, meter: Meter) -> None:
        self.meter = meter

    def __enter__(self) -> None:
        self.meter.start_batch()

    def __exit__(self, *exc: object) -> None:
        self.meter.stop_batch()


@contextmanager
def no_cyclic_gc() -> Iterator[None]:
    """Pause Python's cyclic garbage collector around one engine call (grounding, a query).

    The engine allocates millions of small acyclic objects (tuples, frozensets, dicts) that reference
    counting frees; the cyclic collector, triggered by allocation counts, would scan them over and over —
    about 40% of a large grounding.  It is switched back on (if it was on) when the call ends.

    When it ends, what the call allocated and kept is moved to the oldest generation unexamined
    (`_promote`), so that it is not scanned by the young collections that follow.

    Public: wrap a batch of queries in it (``with delp.no_cyclic_gc(): ...``) to keep the collector off
    between them too.  The engine leaves no cyclic garbage (a dropped `Reasoner` is freed by reference
    counting)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            _promote()
            gc.enable()


def _promote() -> None:
    """Move every object the collector tracks into its oldest generation, without a collection:
    ``gc.freeze()`` then ``gc.unfreeze()``, two list splices that also reset the young generation's count.
    Without it, the first allocation after the call would run a young collection over everything the call
    allocated and kept (a reasoner's memo tables: about a tenth of a small query's work), and later ones
    would scan the same objects again on their way to the oldest generation.  Those objects live as long
    as their reasoner, and the engine makes no reference cycles; cyclic garbage of the caller's that was
    young is then found by the next full collection.  Skipped if the process froze objects itself
    (``gc.freeze()`` before forking): ``unfreeze`` would thaw them."""
    if not gc.get_freeze_count():
        gc.freeze()
        gc.unfreeze()
