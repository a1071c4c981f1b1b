"""A study's runs collected by key whatever order they finish in; the checkpoint (resume, torn lines,
other studies refused); Ctrl-C (exit 130, how many runs finished); the progress bar; no Dask unless asked."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from delp.arena.checkpoint import Checkpoint
from delp.arena.errors import ArenaError, StudyInterrupted
from delp.arena.study import _Collector, study
from delp.cli.main import cli

TINY = dict(boxes=2, max_steps=300)
SEEDS, ROBOTS, LEVELS = (0, 1, 2), "2-3", (0, 1)
DELP = str(Path(sys.executable).with_name("delp"))


def canon(res) -> str:
    return json.dumps(res.to_dict(timing=False), sort_keys=True)


@pytest.fixture(scope="module")
def tiny():
    return study(SEEDS, ROBOTS, LEVELS, **TINY)


def run_lines(path: Path) -> list[dict]:
    lines = path.read_text().splitlines()
    assert json.loads(lines[0])["delp-arena-study-checkpoint"] == 1
    return [json.loads(line) for line in lines[1:]]


def test_runs_are_collected_by_key_in_any_order_and_once(tiny, tmp_path):
    # the order a cluster finishes runs in, with a run reported twice (a task Dask ran again after its
    # worker died): the same study, each run recorded once, on_run in the study's order
    order = [(r.boxes, tiny.policy, r.seed, r.level) for r in tiny.runs]
    finished = list(zip(order, tiny.runs))
    random.Random(7).shuffle(finished)
    finished.insert(3, finished[0])
    finished.append(finished[2])
    seen, progress = [], []
    with Checkpoint(tmp_path / "c.jsonl", {"p": 1}) as ckpt:
        c = _Collector(order, lambda s, done, total: seen.append((s.seed, s.level, done, total)),
                       lambda done, total: progress.append((done, total)), ckpt)
        c.start()
        for key, summary in finished:
            c.add(key, summary)
    assert [c.results[k] for k in order] == tiny.runs
    assert seen == [(r.seed, r.level, i + 1, 6) for i, r in enumerate(tiny.runs)]
    assert progress == [(i, 6) for i in range(7)]
    lines = run_lines(tmp_path / "c.jsonl")
    assert sorted((d["seed"], d["level"]) for d in lines) == sorted((r.seed, r.level) for r in tiny.runs)


def test_checkpoint_records_every_run_and_a_resumed_study_redoes_only_the_rest(tiny, tmp_path):
    path = tmp_path / "study.jsonl"
    whole = study(SEEDS, ROBOTS, LEVELS, **TINY, checkpoint=path)
    assert canon(whole) == canon(tiny)
    lines = run_lines(path)
    assert len(lines) == 6
    for d in lines:  # each line: the run with its seed, level and parameters
        assert d["boxes"] == 2 and d["policy"] == tiny.policy and d["run"]["seed"] == d["seed"]
        assert d["run"]["level"] == d["level"] and "wall_seconds" in d["run"]
    header = json.loads(path.read_text().splitlines()[0])["params"]
    assert header["seeds"] == [0, 1, 2] and header["max_steps"] == 300 and header["rules"].startswith("sha256:")
    # a crash after two runs, in the middle of writing the third line
    text = path.read_text().splitlines(keepends=True)
    path.write_text("".join(text[:3]) + text[3][: len(text[3]) // 2])
    progress = []
    again = study(SEEDS, ROBOTS, LEVELS, **TINY, checkpoint=path, on_progress=lambda d, t: progress.append(d))
    assert progress == [2, 3, 4, 5, 6]  # two read back, four run (the torn one again)
    assert canon(again) == canon(tiny)
    assert [r.wall_seconds for r in again.runs[:2]] == [r.wall_seconds for r in whole.runs[:2]]  # read back
    lines = run_lines(path)
    assert len(lines) == 6 and len({(d["seed"], d["level"]) for d in lines}) == 6
    # everything done: nothing runs, the same study comes back
    progress.clear()
    assert canon(study(SEEDS, ROBOTS, LEVELS, **TINY, checkpoint=path, on_progress=lambda d, t: progress.append(d))) \
        == canon(tiny)
    assert progress == [6] and len(run_lines(path)) == 6


def test_a_checkpoint_of_other_parameters_or_damaged_is_refused(tmp_path):
    path = tmp_path / "c.jsonl"
    study((0,), 2, (0,), boxes=1, max_steps=100, checkpoint=path)
    before = path.read_bytes()
    with pytest.raises(ArenaError, match=r"other parameters \(max_steps 100 there, 200 here\)"):
        study((0,), 2, (0,), boxes=1, max_steps=200, checkpoint=path)
    with pytest.raises(ArenaError, match="seeds"):
        study((0, 1), 2, (0,), boxes=1, max_steps=100, checkpoint=path)
    assert path.read_bytes() == before
    lines = before.decode().splitlines(keepends=True)
    path.write_text(lines[0] + "garbage\n" + lines[1])  # not the last line: not a torn write
    with pytest.raises(ArenaError, match=r"c\.jsonl:2: not a checkpoint line"):
        study((0,), 2, (0,), boxes=1, max_steps=100, checkpoint=path)
    other = tmp_path / "notes.txt"
    other.write_text("my notes")  # some other file, even one line without a newline, is kept
    with pytest.raises(ArenaError, match="not a checkpoint of delp arena study"):
        study((0,), 2, (0,), boxes=1, max_steps=100, checkpoint=other)
    assert other.read_text() == "my notes"


def test_a_checkpoint_in_use_is_refused(tmp_path):
    with Checkpoint(tmp_path / "c.jsonl", {"p": 1}):
        with pytest.raises(ArenaError, match="in use by another study"):
            Checkpoint(tmp_path / "c.jsonl", {"p": 1})
    Checkpoint(tmp_path / "c.jsonl", {"p": 1}).close()  # released


def test_interrupting_a_study_says_how_many_runs_finished(tiny, tmp_path):
    path = tmp_path / "c.jsonl"

    def stop(summary, done, total):
        if done == 4:
            raise KeyboardInterrupt

    with pytest.raises(StudyInterrupted) as e:
        study(SEEDS, ROBOTS, LEVELS, **TINY, checkpoint=path, on_run=stop)
    assert (e.value.done, e.value.total, e.value.exit_code) == (4, 6, 130)
    assert str(e.value).startswith("interrupted: 4 of 6 runs finished") and str(path) in str(e.value)
    assert len(run_lines(path)) == 4
    assert canon(study(SEEDS, ROBOTS, LEVELS, **TINY, checkpoint=path)) == canon(tiny)


def test_command_resumes_from_its_checkpoint_and_refuses_other_parameters(tmp_path):
    ckpt = tmp_path / "c.jsonl"
    args = ["arena", "study", "--arenas", "2", "--robots", "2", "--levels", "0,1", "--boxes", "1", "--max-steps", "200",
            "--json", "--no-timing"]
    plain = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert plain.exit_code == 0 and plain.stderr == ""  # not a terminal: no progress
    first = CliRunner().invoke(cli, args + ["--checkpoint", str(ckpt)], catch_exceptions=False)
    assert first.exit_code == 0 and first.stdout == plain.stdout
    lines = ckpt.read_text().splitlines(keepends=True)
    ckpt.write_text("".join(lines[:3]))
    again = CliRunner().invoke(cli, args + ["--checkpoint", str(ckpt)], catch_exceptions=False)
    assert again.exit_code == 0 and again.stdout == plain.stdout
    assert f"resuming: 2 finished runs read back from {ckpt}" in again.stderr
    assert len(ckpt.read_text().splitlines()) == 5
    other = CliRunner().invoke(cli, args[:-2] + ["--max-steps", "300", "--checkpoint", str(ckpt)], catch_exceptions=False)
    assert other.exit_code == 2 and "other parameters" in other.stderr and "Traceback" not in other.stderr
    (tmp_path / "d").mkdir()
    bad = CliRunner().invoke(cli, args + ["--checkpoint", str(tmp_path / "d")], catch_exceptions=False)
    assert bad.exit_code == 2 and "is a directory" in bad.stderr
    same = CliRunner().invoke(cli, args + ["--checkpoint", str(ckpt), "--markdown", str(ckpt), "--force"],
                              catch_exceptions=False)
    assert same.exit_code == 2 and "same file" in same.stderr


def test_ctrl_c_stops_the_study_with_exit_130_and_the_same_command_resumes(tmp_path):
    ckpt = tmp_path / "c.jsonl"
    args = [DELP, "arena", "study", "--arenas", "6", "--robots", "2-3", "--levels", "0,1", "--boxes", "3",
            "--max-steps", "300", "--json", "--no-timing", "--jobs", "2", "--checkpoint", str(ckpt)]
    # its own process group, as a terminal's Ctrl-C reaches the study and its worker processes together
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        while p.poll() is None and not (ckpt.exists() and len(ckpt.read_text().splitlines()) >= 2):
            time.sleep(0.02)
        os.killpg(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    done = len(run_lines(ckpt))
    assert p.returncode == 130, err
    assert f"interrupted: {done} of 12 runs finished (recorded in {ckpt}" in err
    assert "Traceback" not in err and out == ""
    assert 1 <= done < 12
    resumed = subprocess.run(args[:-4] + ["--checkpoint", str(ckpt)], capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    expected = study(range(6), "2-3", (0, 1), boxes=3, max_steps=300)
    assert resumed.stdout == json.dumps(expected.to_dict(timing=False), indent=2) + "\n"


def test_progress_bar_on_a_terminal_only():
    pexpect = pytest.importorskip("pexpect")
    args = ["arena", "study", "--arenas", "2", "--robots", "2", "--levels", "0", "--boxes", "1", "--max-steps", "100",
            "--json", "--no-timing"]
    child = pexpect.spawn(DELP, args, encoding="utf-8", timeout=60, dimensions=(24, 160))
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
    assert "2/2" in child.before and "runs" in child.before and "left" in child.before
    quiet = pexpect.spawn(DELP, args + ["-q"], encoding="utf-8", timeout=60, dimensions=(24, 160))
    quiet.expect(pexpect.EOF)
    assert "elapsed," not in quiet.before and '"runs"' in quiet.before


def test_a_local_study_does_not_import_dask(tmp_path):
    code = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "import delp.arena.study, delp.arena.cli\n"
        "from delp.cli.main import cli\n"
        "delp.arena.study.study((0,), 2, (0,), boxes=1, max_steps=50)\n"
        f"r = CliRunner().invoke(cli, ['arena', 'study', '--arenas', '1', '--robots', '2', '--levels', '0', '--boxes', "
        f"'1', '--max-steps', '50', '--checkpoint', {str(tmp_path / 'c.jsonl')!r}, '--json'])\n"
        "assert r.exit_code == 0, r.output\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('distributed', 'dask')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_scheduler_without_distributed_is_a_clear_error(tmp_path):
    code = (
        "import sys\n"
        "sys.modules['distributed'] = None  # as if the delp[dask] extra were not installed\n"
        "from click.testing import CliRunner\n"
        "from delp.cli.main import cli\n"
        "r = CliRunner().invoke(cli, ['arena', 'study', '--arenas', '1', '--levels', '0', '--boxes', '1', "
        "'--scheduler', 'tcp://127.0.0.1:8786'])\n"
        "print(r.exit_code)\n"
        "print(r.stderr)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    code_line, message = out.stdout.split("\n", 1)
    assert code_line == "2"
    assert "delp[dask]" in message and "Traceback" not in message
