"""`delp arena study --scheduler`: the runs as tasks on a real Dask cluster (a scheduler and two worker
processes on 127.0.0.1), with the same output as the local study, a worker killed mid-study included."""

from __future__ import annotations

import json
import os
import sys

import pytest
from click.testing import CliRunner

distributed = pytest.importorskip("distributed")

from delp.arena.errors import StudyInterrupted  # noqa: E402
from delp.arena.study import study  # noqa: E402
from delp.cli.main import cli  # noqa: E402

SEEDS, ROBOTS, LEVELS, BOXES, STEPS = (0, 1, 2), "2-3", (0, 1), 2, 300
ARGS = ["arena", "study", "--arenas", "3", "--robots", ROBOTS, "--levels", "0,1", "--boxes", str(BOXES),
        "--max-steps", str(STEPS), "--json", "--no-timing", "-q"]


def canon(res) -> str:
    return json.dumps(res.to_dict(timing=False), sort_keys=True)


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None) as c:
        yield c


@pytest.fixture(scope="module")
def client(cluster):
    with distributed.Client(cluster.scheduler_address, set_as_default=False) as c:
        yield c


@pytest.fixture(scope="module")
def local():
    return study(SEEDS, ROBOTS, LEVELS, BOXES, max_steps=STEPS)


def outputs(tmp_path, extra: list[str]) -> tuple[str, bytes, bytes]:
    svg, md = tmp_path / "s.svg", tmp_path / "s.md"
    r = CliRunner().invoke(cli, ARGS + ["--svg", str(svg), "--markdown", str(md), "--force"] + extra,
                           catch_exceptions=False)
    assert r.exit_code == 0, r.output
    return r.stdout, svg.read_bytes(), md.read_bytes()


def test_a_study_on_the_cluster_has_the_local_output(cluster, tmp_path):
    on_cluster = outputs(tmp_path, ["--scheduler", cluster.scheduler_address])
    local = outputs(tmp_path, [])
    assert on_cluster == local  # --json --no-timing, the SVG and the markdown, byte for byte
    assert len(json.loads(local[0])["runs"]) == 6


class DieOnce(distributed.WorkerPlugin):
    """Kills the worker it runs in as it starts executing a task, once per marker file: a worker lost
    mid-study, with a task of the study on it."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def setup(self, worker) -> None:
        self.worker = worker

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish == "executing" and str(key).startswith("delp-arena-run-") and not os.path.exists(self.marker):
            with open(self.marker, "w") as f:
                f.write(f"{key} {self.worker.address}\n")
            os._exit(1)


def test_a_worker_killed_mid_study_changes_nothing(cluster, client, local, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this test module
    marker = tmp_path / "killed"
    client.register_plugin(DieOnce(str(marker)), name="die-once")
    try:
        ckpt = tmp_path / "c.jsonl"
        res = study(SEEDS, ROBOTS, LEVELS, BOXES, max_steps=STEPS, scheduler=cluster.scheduler_address, checkpoint=ckpt)
    finally:
        client.unregister_worker_plugin("die-once")
    key, address = marker.read_text().split()
    assert key.startswith("delp-arena-run-")  # a worker did die, running one of the study's tasks
    assert address not in client.scheduler_info()["workers"]
    assert canon(res) == canon(local)
    lines = ckpt.read_text().splitlines()[1:]  # every run recorded once, the one that was run twice too
    assert sorted((json.loads(x)["seed"], json.loads(x)["level"]) for x in lines) == [(s, lv) for s in SEEDS for lv in LEVELS]


def test_an_interrupted_study_on_the_cluster_resumes_from_its_checkpoint(cluster, local, tmp_path):
    ckpt = tmp_path / "c.jsonl"

    def stop(summary, done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(StudyInterrupted) as e:
        study(SEEDS, ROBOTS, LEVELS, BOXES, max_steps=STEPS, scheduler=cluster.scheduler_address, checkpoint=ckpt,
              on_run=stop)
    assert e.value.done >= 2 and e.value.done == len(ckpt.read_text().splitlines()) - 1
    progress = []
    res = study(SEEDS, ROBOTS, LEVELS, BOXES, max_steps=STEPS, scheduler=cluster.scheduler_address, checkpoint=ckpt,
                on_progress=lambda done, total: progress.append(done))
    assert progress[0] == e.value.done and progress[-1] == 6
    assert canon(res) == canon(local)


def test_an_unreachable_scheduler_is_an_error_not_a_traceback():
    from delp.arena.cluster import ClusterError, connect

    with pytest.raises(ClusterError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:9") as e:
        connect("tcp://127.0.0.1:9", timeout=0.5)
    assert e.value.exit_code == 1
    r = CliRunner().invoke(cli, ARGS + ["--scheduler", "nosuchproto://x:1"], catch_exceptions=False)
    assert r.exit_code == 2 and "not a scheduler address" in r.stderr
    r = CliRunner().invoke(cli, ARGS + ["--scheduler", "tcp://127.0.0.1:8786", "--jobs", "2"], catch_exceptions=False)
    assert r.exit_code == 2 and "not both" in r.stderr
