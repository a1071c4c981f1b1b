"""delp.budget: explicit budgets fail loudly, never with a partial answer."""

import pytest

from delp import Budget, BudgetExceeded, Program, Reasoner
from helpers import PROGRAMS

EX2 = PROGRAMS / "paper" / "example2.delp"


@pytest.mark.parametrize(
    "budget,what",
    [
        (Budget(max_tree_nodes=3), "dialectical-tree nodes"),
        (Budget(max_arguments=5), "arguments built"),
        (Budget(max_candidates=5), "candidate argument sets"),
        (Budget(seconds=0.0), "seconds per query"),
    ],
)
def test_each_budget_raises(budget, what):
    # (a time budget of 0 s already stops the loading: it is bounded by the same budget)
    with pytest.raises(BudgetExceeded) as e:
        r = Reasoner(Program.from_files([EX2]), budget=budget)
        r.query("choose(box1)")
    assert what in str(e.value) and "budget exceeded" in str(e.value) and "hint:" in str(e.value)
    assert e.value.exit_code == 3


def test_ground_rule_budget():
    with pytest.raises(BudgetExceeded, match="ground rule instances"):
        Reasoner(Program.from_files([EX2]), budget=Budget(max_ground_rules=10))


def test_activation_set_budget():
    r = Reasoner(Program.from_files([EX2]), budget=Budget(max_activation_sets=1))
    with pytest.raises(BudgetExceeded, match="activation sets"):
        r.query("choose(box1)")


def test_generous_budget_answers():
    assert Reasoner(Program.from_files([EX2]), budget=Budget()).query("choose(box2)").status.value == "YES"


def _slow_program(n: int = 13) -> Program:
    """Arguments for q_n double at every step (q_i from q_(i-1) directly or through r_(i-1)): seconds."""
    lines = ["q0."]
    for i in range(1, n + 1):
        lines += [f"q{i} -< q{i - 1}.", f"q{i} -< r{i - 1}.", f"r{i - 1} -< q{i - 1}."]
    lines.append(f"~q{n} -< q0.")
    return Program.from_text("\n".join(lines))


def test_interrupt_stops_the_running_query_and_the_reasoner_stays_usable():
    import threading

    from delp import Interrupted

    r = Reasoner(_slow_program(), budget=Budget(max_arguments=100_000_000, max_candidates=100_000_000, seconds=600))
    # from another thread, as a signal handler would: the query stops at its next budget check
    timer = threading.Timer(0.2, r.interrupt)
    timer.start()
    try:
        with pytest.raises(Interrupted) as e:
            r.query("q13")
    finally:
        timer.cancel()
    assert str(e.value) == "interrupted" and e.value.exit_code == 130
    # the flag does not outlive the query: the next one runs to its answer (q3 has 2^3 arguments and
    # no counter-argument: warranted)
    assert r.query("q3").status.value == "YES"


def test_an_interrupt_before_a_query_does_not_stop_it():
    r = Reasoner(_slow_program(4))
    r.interrupt()
    assert r.query("q2").status.value == "YES"


def test_a_long_specificity_comparison_reads_the_clock_too():
    # c's argument has 10^4 activation candidates: each of x1..x4 follows from any of ten facts by a
    # strict rule.  A comparison that large checks the time budget and interrupts as it goes.
    from delp import Interrupted

    lines = ["c -< x1, x2, x3, x4.", "~c -< y1_1."]
    for i in range(1, 5):
        for j in range(1, 11):
            lines += [f"x{i} <- y{i}_{j}.", f"y{i}_{j}."]
    r = Reasoner(Program.from_text("\n".join(lines)), grounding="full")
    (a,) = r.arguments("c")
    (b,) = r.arguments("~c")
    r.interrupt()  # outside a query: the flag stays set until one starts
    with pytest.raises(Interrupted):
        r.better(a, b)
    fresh = Reasoner(Program.from_text("\n".join(lines)), grounding="full")
    (a2,) = fresh.arguments("c")
    (b2,) = fresh.arguments("~c")
    # without the interrupt it completes: {x1, x2, x3, x4} activates c's argument and not ~c's, which needs
    # y1_1; {y1_1} activates ~c's and not c's: neither is more specific
    assert fresh.better(a2, b2) is False and fresh.better(b2, a2) is False


# --- batches: one time and one memory budget for several queries (a server request) ---------------
def test_a_batch_shares_one_deadline(monkeypatch):
    import time

    now = [1000.0]
    monkeypatch.setattr(time, "monotonic", lambda: now[0])
    r = Reasoner(Program.from_files([EX2]), budget=Budget(seconds=10))
    with r.batch():
        assert r.query("choose(box2)").status.value == "YES"  # at 1000 s: the batch ends at 1010 s
        now[0] = 1006.0
        r.query("choose(box1)")  # 6 s in: each query alone would have 10 s of its own
        now[0] = 1011.0  # 11 s in: the batch is out of time, and the next query stops before any work
        with pytest.raises(BudgetExceeded) as e:
            r.query("choose(box3)")
    assert "seconds per batch of queries" in str(e.value) and "hint:" in str(e.value)
    # outside the batch each query has its own 10 s again (choose(box3) at 1011 s: ends at 1021 s)
    assert r.query("choose(box3)").status.value == "UNDECIDED"  # as programs/paper/example2.delp states


def test_without_a_batch_each_query_has_its_own_deadline(monkeypatch):
    import time

    now = [1000.0]
    monkeypatch.setattr(time, "monotonic", lambda: now[0])
    r = Reasoner(Program.from_files([EX2]), budget=Budget(seconds=10))
    statuses = []
    for q in ("choose(box2)", "choose(box1)", "choose(box3)"):
        statuses.append(r.query(q).status.value)  # raises if a query is over its own 10 s
        now[0] += 6.0  # 18 s over three queries, 6 s between each two: none is over its own 10 s
    assert statuses == ["YES", "UNDECIDED", "UNDECIDED"]  # example2.delp's expected answers


def test_a_batch_shares_one_memory_budget(monkeypatch):
    import delp.budget as budget_module

    if budget_module.resident_bytes is None:
        pytest.skip("this platform does not tell the resident memory cheaply")
    rss = [500 * 2**20]
    monkeypatch.setattr(budget_module, "resident_bytes", lambda: rss[0])
    r = Reasoner(Program.from_files([EX2]), budget=Budget(max_memory_mb=100))
    with r.batch():  # measured from 500 MiB
        r.query("choose(box2)")
        rss[0] = 560 * 2**20  # the batch has grown by 60 MiB: each query would start from here alone
        r.query("choose(box1)")
        rss[0] = 610 * 2**20  # 110 MiB over the batch's start
        with pytest.raises(BudgetExceeded) as e:
            r.query("choose(box3)")
    assert "one batch of queries" in str(e.value)
    assert r.query("choose(box3)").status.value == "UNDECIDED"  # alone: measured from 610 MiB


def test_an_interrupt_between_the_queries_of_a_batch_stops_the_next():
    from delp import Interrupted

    r = Reasoner(Program.from_files([EX2]))
    with r.batch():
        r.query("choose(box2)")
        r.interrupt()
        with pytest.raises(Interrupted):
            r.query("choose(box1)")
    r.interrupt()  # outside a batch: cleared when the next query starts, as before
    assert r.query("choose(box1)").status.value == "UNDECIDED"


def test_after_a_query_what_it_kept_is_not_left_to_the_young_collections():
    # no_cyclic_gc's end moves what the call allocated and kept to the oldest generation (`_promote`) and
    # resets the young generation's count: loading and answering run no collection at all, where the
    # first allocation after each call would otherwise start a young collection over everything it kept
    import gc

    from delp import no_cyclic_gc

    assert gc.isenabled()
    prog = Program.from_files([PROGRAMS / "paper" / "example2.delp"])
    gc.collect()
    runs: list[int] = []

    def seen(phase: str, info: dict) -> None:
        if phase == "start":
            runs.append(info["generation"])

    gc.callbacks.append(seen)
    try:
        r = Reasoner(prog)
        r.query("choose(box2)")
    finally:
        gc.callbacks.remove(seen)
    assert runs == []
    # and nothing is lost to the collector: a cycle made inside the pause is found by a full collection
    with no_cyclic_gc():
        a: list = []
        a.append(a)
        del a
    assert gc.collect() >= 1


def test_objects_the_process_froze_stay_frozen():
    # a process that froze its objects (gc.freeze() before forking) keeps them frozen across queries:
    # the promotion would thaw them, so it is skipped
    import gc

    keep = [[] for _ in range(10)]
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        assert frozen > 0
        r = Reasoner(Program.from_files([PROGRAMS / "paper" / "example2.delp"]))
        r.query("choose(box2)")
        assert gc.get_freeze_count() >= frozen
    finally:
        gc.unfreeze()
    assert keep
