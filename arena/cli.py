"""Commands: ``delp arena show|dump|decide|random|study`` and ``delp simulate`` (registered by the main CLI).

No command overwrites an existing file without ``--force``; on any error nothing is written.
"""

from __future__ import annotations

import json
import os
import stat
import sys
import tempfile
from pathlib import Path
from typing import NoReturn

import click
from rich.console import Console
from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TaskID, TextColumn,
                           TimeElapsedColumn, TimeRemainingColumn)
from rich.table import Table
from rich.text import Text

from .errors import ArenaError
from .perception import Thresholds, perceive
from .scenario import Scenario, dumps, load, random_scenario


def _fail(e: Exception) -> None:
    # an engine error (a bad rules file) reads "FILE:LINE:COLUMN: error: ..." already, as `delp query` shows it
    click.echo(f"error: {e}" if isinstance(e, ArenaError) else str(e), err=True)
    sys.exit(getattr(e, "exit_code", 1))


def _errors(f):
    """Report ArenaError / DelpError readably (no traceback) with their exit codes."""
    import functools

    @functools.wraps(f)
    def wrapper(*a, **kw):
        try:
            return f(*a, **kw)
        except ArenaError as e:
            _fail(e)
        except Exception as e:
            try:
                from delp import DelpError
            except Exception:  # pragma: no cover
                raise e
            if isinstance(e, DelpError):
                _fail(e)
            raise

    return wrapper


def _scenario(spec: str | None, boxes: int | None, robots: int | None, seed: int | None) -> Scenario:
    if spec is not None and boxes is not None:
        raise ArenaError("give either a SCENARIO or --boxes/--robots/--seed, not both", "SCENARIO")
    if spec is None:
        if boxes is None:
            raise ArenaError("give a SCENARIO (a .toml file or fig1a, fig1b, fig1c) or --boxes N [--robots K] [--seed S]", "SCENARIO")
        return random_scenario(boxes, robots if robots is not None else 1, seed if seed is not None else 0)
    return load(spec)


def _kind(mode: int) -> str:
    return {stat.S_IFDIR: "a directory", stat.S_IFIFO: "a FIFO (named pipe)", stat.S_IFCHR: "a character device",
            stat.S_IFBLK: "a block device", stat.S_IFSOCK: "a socket"}.get(stat.S_IFMT(mode), "not a regular file")


def _refuse(path: Path, force: bool, what: str) -> None:
    """Before any work is done: refuse an output path that would lose data or cannot be written.

    An existing file is kept unless ``force``; a directory, device, FIFO or socket is never written to
    (``--force`` or not: replacing /dev/null or a FIFO by a file is never what was meant); the nearest
    existing ancestor of the path must be a directory."""
    try:
        st: os.stat_result | None = path.stat()
    except (FileNotFoundError, NotADirectoryError):  # a parent that is a file: named by _check_parent
        st = None
    except OSError as e:
        _cannot_write(path, e, what)
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise ArenaError(f"{path} is a directory; give a file name", what)
        if not stat.S_ISREG(st.st_mode):
            raise ArenaError(f"{path} is {_kind(st.st_mode)}, not a regular file; not writing to it", what)
        if not force:
            raise ArenaError(f"{path} exists; not overwriting it (use --force)", what)
    elif path.is_symlink() and not force:
        raise ArenaError(f"{path} exists (a link to nothing); not overwriting it (use --force)", what)
    _check_parent(path, what)


def _check_parent(path: Path, what: str) -> None:
    """The nearest existing ancestor of ``path`` is a directory (the rest is created by `_write`)."""
    parent = path.absolute().parent
    try:
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        is_dir = parent.is_dir()
    except OSError as e:
        _cannot_write(path, e, what)
    if not is_dir:
        raise ArenaError(f"cannot create {path}: {parent} is not a directory", what)


def _cannot_write(path: Path, e: OSError, what: str | None) -> NoReturn:
    raise ArenaError(f"cannot write {path}: {e.strerror or e}", what) from None


def _write(path: Path, text: str, what: str | None = None) -> None:
    """Write ``text`` to ``path`` whole or not at all: into a fresh temporary file next to it (a name
    no other file has, so nothing else is ever overwritten), then renamed onto ``path``.  A link is
    written through (its target replaced, the link kept).  A failure is an `ArenaError`, no traceback."""
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    tmp: str | None = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            mode = stat.S_IMODE(target.stat().st_mode) if target.is_file() else None
        except OSError:
            mode = None
        if mode is None:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, target)
        tmp = None
    except OSError as e:
        _cannot_write(path, e, what)
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


random_options = [
    click.option("--boxes", type=click.IntRange(0), default=None, help="Random arena with N boxes (instead of SCENARIO)."),
    click.option("--robots", type=click.IntRange(1), default=None, help="Robots in the random arena (default 1)."),
    click.option("--seed", type=int, default=None, help="Seed of the random arena (and of occlusion draws)."),
]


def _random_options(f):
    for o in reversed(random_options):
        f = o(f)
    return f


decider_options = [
    click.option("--fallback", type=click.Choice(["any", "undecided", "idle"]), default="any", show_default=True,
                 help="No box warranted: take an UNDECIDED one, then a NO one (any); only UNDECIDED; or stay idle."),
    click.option("--tie-break", default="distance,name", show_default=True,
                 help="Order among equally acceptable boxes (distance, store, size, name)."),
    click.option("--rules", "rules_dir", type=click.Path(file_okay=False), default=None,
                 help="Directory with rules.delp and modelling.delp (default: the repository's programs/paper)."),
    click.option("--criterion", type=click.Choice(["specificity", "priorities"]), default="specificity", show_default=True),
    click.option("--max-tree-nodes", type=click.IntRange(1), default=50_000, show_default=True,
                 help="Engine budget per query; an exhausted query counts as BUDGET (not warranted)."),
    click.option("--server", "servers", multiple=True, metavar="URL",
                 help="Decide through `delp serve` at URL (http://127.0.0.1:8765), the perceptions sent as "
                      "contexts: a server of rules.delp for level 0, of rules.delp modelling.delp for levels "
                      ">= 1 (give both for mixed levels; docs/server.md)."),
]


def _decider_options(f):
    """The options of how robots decide (`delp arena decide`, `delp simulate`)."""
    for o in reversed(decider_options):
        f = o(f)
    return f


def _policy(tie_break: str, fallback: str):
    from .decide import FALLBACKS, Policy

    return Policy(tie_break=tuple(k.strip() for k in tie_break.split(",") if k.strip()), fallback=FALLBACKS[fallback])


@click.group("arena", context_settings={"help_option_names": ["-h", "--help"]})
def arena() -> None:
    """The Khepera arena of Ferretti et al.: show scenarios, dump a robot's perception, decide.

    SCENARIO is a TOML file (docs/arena.md) or a preset: fig1a, fig1b, fig1c.
    """


@arena.command("show")
@click.argument("scenario", required=False)
@_random_options
@click.option("--svg", "svg_file", type=click.Path(dir_okay=False), default=None,
              help="Also write the arena as an SVG picture (with a legend; every box named).")
@click.option("--force", is_flag=True, help="Overwrite an existing --svg file.")
@_errors
def show(scenario, boxes, robots, seed, svg_file, force):
    """Draw SCENARIO in the terminal (1 character = 2 cm wide, 1 line = 5 cm)."""
    from .render import key, legend, styled_map

    sc = _scenario(scenario, boxes, robots, seed)
    if svg_file:
        from .svg import render_svg

        svg_path = Path(svg_file)
        _refuse(svg_path, force, "--svg")
        _write(svg_path, render_svg(sc.world, title=sc.name + (f": {sc.description}" if sc.description else "")), "--svg")
    console = Console(highlight=False)
    console.print(f"[bold]{sc.name}[/bold]" + (f" — {sc.description}" if sc.description else ""))
    w = sc.world
    console.print(f"arena {w.size:g}x{w.size:g} cm, cells {w.cell:g} cm, store x,y in [{w.store.x0:g}, {w.store.x1:g}], "
                  f"near < {sc.thresholds.near:g}, far > {sc.thresholds.far:g}")
    console.print(styled_map(w), end="")
    console.print(key(w))
    console.print(legend(w))
    if svg_file:
        click.echo(f"wrote {svg_file}", err=True)


@arena.command("dump")
@click.argument("scenario", required=False)
@click.option("--robot", "-r", "robot", default=None, help="Whose perception (self/1); default: the first robot.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default="-", show_default=True, help="Output .delp file ('-' = stdout).")
@click.option("--force", is_flag=True, help="Overwrite an existing output file.")
@click.option("--occlusion", type=click.FloatRange(0, 1), default=0.0, show_default=True, help="Probability of dropping each near/far fact.")
@click.option("--near", type=float, default=None, help="Override the scenario's near threshold.")
@click.option("--far", type=float, default=None, help="Override the scenario's far threshold.")
@_random_options
@_errors
def dump(scenario, robot, output, force, occlusion, near, far, boxes, robots, seed):
    """Write ROBOT's perception of SCENARIO as a delp fact file (sorted, one fact per line)."""
    import random

    sc = _scenario(scenario, boxes, robots, seed)
    th = Thresholds(near if near is not None else sc.thresholds.near, far if far is not None else sc.thresholds.far)
    names = sorted(r.name for r in sc.world.robots)
    who = robot or names[0]
    if who not in names:
        raise ArenaError(f"no robot named {who!r} in {sc.name} (robots: {', '.join(names)})", "--robot")
    rng = random.Random(seed if seed is not None else 0)
    frame = perceive(sc.world, th, occlusion=occlusion, rng=rng)
    head = (f"% perception of {who} in {sc.name} (near < {th.near:g}, far > {th.far:g}"
            + (f", occlusion {occlusion:g}" if occlusion else "") + ")\n")
    text = head + frame.text_for(who)
    path = _output(text, output, force)
    if path is not None:
        click.echo(f"wrote {path} ({len(frame.facts_for(who))} facts)", err=True)


def _output(text: str, output: str, force: bool) -> Path | None:
    """Write ``text`` to standard output ("-") or to a new file (refused if it exists, unless --force)."""
    if output == "-":
        click.echo(text, nl=False)
        return None
    path = Path(output)
    _refuse(path, force, "--output")
    _write(path, text, "--output")
    return path


@arena.command("decide")
@click.argument("scenario", required=False)
@click.option("--robot", "-r", "robot", default=None, help="Who decides (default: the first robot).")
@_random_options
@click.option("--modelling-level", "level", type=click.IntRange(0), default=0, show_default=True,
              help="Recursive-modelling level (0: no modelling; k: model the other robots at k-1).")
@_decider_options
@click.option("--json", "as_json", is_flag=True, help="Print the decision as JSON.")
@click.option("--no-timing", is_flag=True, help="Leave the reasoning time out (output then depends only on the inputs).")
@click.option("--program", "program_file", type=click.Path(dir_okay=False), default=None,
              help="Write the decision's whole program, with its answers as expect lines (for delp query --explain).")
@click.option("--force", is_flag=True, help="Overwrite an existing --program file.")
@_errors
def decide(scenario, robot, boxes, robots, seed, level, fallback, tie_break, rules_dir, criterion, max_tree_nodes,
           servers, as_json, no_timing, program_file, force):
    """ROBOT's decision on SCENARIO as the camera sees it now: the status of choose(B) for every box, the box
    it takes and why, and (with --modelling-level) what it models the other robots to choose.

    \b
      delp arena decide fig1c --robot khep1
      delp arena decide fig1c --robot khep1 --modelling-level 1 --program khep1.delp
      delp query khep1.delp "choose(box1)" --explain
    """
    from .decide import Decider, header, natural_key

    sc = _scenario(scenario, boxes, robots, seed)
    names = sorted(r.name for r in sc.world.robots)
    who = robot or names[0]
    if who not in names:
        raise ArenaError(f"no robot named {who!r} in {sc.name} (robots: {', '.join(names)})", "--robot")
    out_path = Path(program_file) if program_file else None
    if out_path is not None:
        _refuse(out_path, force, "--program")
    policy = _policy(tie_break, fallback)
    decider = Decider.from_rules(rules_dir, policy=policy, criterion=criterion, need_modelling=level > 0,
                                 max_tree_nodes=max_tree_nodes, servers=tuple(servers))
    frame = perceive(sc.world, sc.thresholds)
    d = decider.decide(frame, who, level)
    if out_path is not None:
        _write(out_path, header(d, 0, 0.0, criterion) + d.program, "--program")
    if as_json:
        doc = d.as_dict()
        if no_timing:
            doc.pop("reasoning_seconds", None)
        click.echo(json.dumps({"scenario": sc.name, **doc}, indent=2))
    else:
        console = Console(highlight=False)
        console.print(f"[bold]{sc.name}[/bold]: {who} decides at modelling level {level}")
        console.print(f"  policy: {d.policy}", markup=False)
        for other, chosen in d.modelled:
            console.print(f"  modelled: {other} chooses {', '.join(chosen) or 'nothing'}", markup=False)
        t = Table(show_header=True, header_style="bold")
        t.add_column("box")
        t.add_column("choose(box)")
        for b, status in sorted(d.answers, key=lambda a: natural_key(a[0])):  # box2 before box10
            t.add_row(b, status)
        console.print(t)
        console.print(f"chosen: {d.chosen or 'none'} ({d.reason})", markup=False)
        if not no_timing:
            console.print(f"reasoning time: {d.seconds:.2f} s", markup=False)
    if out_path is not None:
        click.echo(f"wrote {out_path}", err=True)


@arena.command("random")
@click.option("--boxes", type=click.IntRange(0), required=True, help="Number of boxes.")
@click.option("--robots", type=click.IntRange(1), default=1, show_default=True, help="Number of robots.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default="-", show_default=True, help="Output .toml file.")
@click.option("--force", is_flag=True, help="Overwrite an existing output file.")
@_errors
def random_cmd(boxes, robots, seed, output, force):
    """Write a seeded random scenario as a TOML file."""
    text = dumps(random_scenario(boxes, robots, seed))
    _output(text, output, force)


def _levels(values: tuple[str, ...]) -> tuple[tuple[str, int], ...]:
    out = []
    for v in values:
        name, sep, lv = v.partition("=")
        if not sep or not lv.strip().isdigit():
            raise ArenaError(f"expected ROBOT=LEVEL (e.g. khep2=0), got {v!r}", "--robot-level")
        out.append((name.strip(), int(lv)))
    return tuple(out)


@click.command("simulate", context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("scenario", required=False)
@_random_options
@click.option("--modelling-level", "level", type=click.IntRange(0), default=0, show_default=True,
              help="Recursive-modelling level of every robot (0: no modelling; k: model the others at k-1).")
@click.option("--robot-level", "robot_levels", multiple=True, metavar="ROBOT=K", help="Per-robot level (repeatable).")
@click.option("--occlusion", type=click.FloatRange(0, 1), default=0.0, show_default=True, help="Probability of dropping each near/far fact.")
@click.option("--max-steps", type=click.IntRange(0), default=20000, show_default=True, help="Step bound (0.1 s per step).")
@_decider_options
@click.option("--json", "as_json", is_flag=True, help="Print the whole result as JSON.")
@click.option("--no-timing", is_flag=True, help="Leave wall-clock times out (output then depends only on the inputs).")
@click.option("--svg", "svg_file", type=click.Path(dir_okay=False), default=None, help="Write an SVG picture of the run.")
@click.option("--dump-dir", type=click.Path(file_okay=False), default=None, help="Write every decision's program as DIR/NNNN-ROBOT.delp.")
@click.option("--force", is_flag=True, help="Overwrite existing output files.")
@_errors
def simulate(scenario, boxes, robots, seed, level, robot_levels, occlusion, max_steps, fallback, tie_break, rules_dir,
             criterion, max_tree_nodes, servers, as_json, no_timing, svg_file, dump_dir, force):
    """Run robots that decide by DeLP which box to take to the store, until every box is delivered.

    \b
      delp simulate fig1c --svg run.svg --dump-dir run/
      delp simulate --boxes 12 --robots 3 --seed 7 --json
      delp simulate fig1c --modelling-level 1 --robot-level khep2=0
    """
    from .decide import header
    from .simulate import SimConfig, run
    from .svg import render_svg

    sc = _scenario(scenario, boxes, robots, seed)
    policy = _policy(tie_break, fallback)
    levels = _levels(robot_levels)
    names = {r.name for r in sc.world.robots}
    for n, _ in levels:
        if n not in names:
            raise ArenaError(f"no robot named {n!r} (robots: {', '.join(sorted(names))})", "--robot-level")
    svg_path = Path(svg_file) if svg_file else None
    if svg_path is not None:
        _refuse(svg_path, force, "--svg")
    ddir = Path(dump_dir) if dump_dir else None
    if ddir is not None:
        if ddir.exists() and not ddir.is_dir():
            raise ArenaError(f"{ddir} is not a directory", "--dump-dir")
        _check_parent(ddir, "--dump-dir")
        if ddir.is_dir() and any(ddir.glob("*.delp")) and not force:
            raise ArenaError(f"{ddir} already holds .delp files; not overwriting them (use --force)", "--dump-dir")
    config = SimConfig(modelling_level=level, levels=levels, occlusion=occlusion, seed=seed if seed is not None else 0,
                       max_steps=max_steps, policy=policy, criterion=criterion, rules_dir=rules_dir,
                       max_tree_nodes=max_tree_nodes, servers=tuple(servers))
    err = Console(stderr=True, highlight=False)
    if err.is_terminal and not as_json:
        # a live line on the terminal (never in pipes or files): decisions as they are taken
        with err.status(f"simulating {sc.name} ...") as status:

            def on_decision(rec) -> None:
                d = rec.decision
                status.update(
                    f"simulating {sc.name}: t = {rec.time:.1f} s, {rec.index} decisions; "
                    f"{d.robot} -> {d.chosen or 'idle'} ({d.reason})"
                )

            result = run(sc, config, on_decision=on_decision)
    else:
        result = run(sc, config)
    if ddir is not None:
        for rec in result.decisions:
            d = rec.decision
            _write(ddir / f"{rec.index:04d}-{d.robot}.delp", header(d, rec.index, rec.time, criterion) + d.program,
                   "--dump-dir")
    if svg_path is not None:
        _write(svg_path, render_svg(result.initial, result.final, result.trajectories,
                                    f"{sc.name}: {result.outcome}, {result.steps} steps, {result.sim_time:.1f} s"),
               "--svg")
    if as_json:
        click.echo(json.dumps(result.to_dict(timing=not no_timing), indent=2, sort_keys=False))
        return
    _summary(result, timing=not no_timing)
    if ddir is not None:
        click.echo(f"wrote {len(result.decisions)} decision programs to {ddir}/", err=True)
    if svg_path is not None:
        click.echo(f"wrote {svg_path}", err=True)


def _summary(result, timing: bool = True) -> None:
    console = Console(highlight=False)
    outcome = {"complete": "[green]complete[/green]: every box is in the store",
               "step-bound": f"[yellow]step bound hit[/yellow] ({result.config.max_steps} steps)",
               "stalled": "[yellow]stalled[/yellow]: nothing moved or was decided for "
                          f"{result.config.stall_steps} steps"}[result.outcome]
    console.print(f"[bold]{result.scenario}[/bold]: {outcome}")
    t = Table(show_header=True, header_style="bold", title=None)
    t.add_column("")
    t.add_column("value", justify="right")
    got, total = result.delivered_by_size(), result.totals_by_size()
    for s in ("small", "medium", "big"):
        t.add_row(f"delivered {s}", f"{got[s]}/{total[s]}")
    t.add_row("simulated time", f"{result.sim_time:.1f} s")
    t.add_row("steps", str(result.steps))
    t.add_row("decisions", str(len(result.decisions)))
    t.add_row("conflicts (same box)", str(result.conflicts))
    t.add_row("engine calls", str(result.engine_calls))
    if timing:
        t.add_row("reasoning time", f"{result.reasoning_seconds:.2f} s")
    left = result.boxes_left()
    if left:
        t.add_row("boxes left", ", ".join(left))
    console.print(t)
    for note in result.notes:
        console.print(f"[yellow]note:[/yellow] {note}")
    r = Table(show_header=True, header_style="bold")
    for c in ("robot", "distance", "decisions", "delivered", "gave up"):
        r.add_column(c, justify="right" if c != "robot" else "left")
    for n, s in sorted(result.robots.items()):
        r.add_row(n, f"{s.distance:.1f} cm", str(s.decisions), str(s.delivered), str(s.aborted))
    console.print(r)


@arena.command("study")
@click.option("--arenas", type=click.IntRange(1), default=100, show_default=True, help="Number of random arenas (seeds SEED0, SEED0+1, ...).")
@click.option("--robots", "robots_spec", default="2-4", show_default=True,
              help="Robot counts, e.g. 2-4 or 2,4; the arena of seed s has the (s mod K)-th count.")
@click.option("--levels", "levels_spec", default="0,1,2", show_default=True, help="Modelling levels to compare (every robot at that level).")
@click.option("--boxes", "boxes_spec", default="10", show_default=True,
              help="Boxes per arena; several (e.g. 6,10) make a study grid: the same seeds with each count.")
@click.option("--seed0", type=int, default=0, show_default=True, help="First seed.")
@click.option("--max-steps", type=click.IntRange(0), default=20000, show_default=True, help="Step bound per run (0.1 s per step).")
@click.option("--max-tree-nodes", type=click.IntRange(1), default=50_000, show_default=True,
              help="Engine budget per query; an exhausted query counts as BUDGET (not warranted).")
@click.option("--fallback", "fallback_spec", default="any", show_default=True, metavar="any|undecided|idle[,...]",
              help="No box warranted: see `delp simulate --help`; several (e.g. any,idle) make a study grid.")
@click.option("--rules", "rules_dir", type=click.Path(file_okay=False), default=None,
              help="Directory with rules.delp and modelling.delp (default: the repository's programs/paper).")
@click.option("--svg", "svg_file", type=click.Path(dir_okay=False), default=None, help="Write the picture (SVG).")
@click.option("--markdown", "md_file", type=click.Path(dir_okay=False), default=None, help="Write the tables as a markdown fragment.")
@click.option("--json", "as_json", is_flag=True, help="Print the whole result (statistics and every run) as JSON.")
@click.option("--no-timing", is_flag=True, help="Leave wall-clock times out (output then depends only on the inputs).")
@click.option("--jobs", "-j", type=click.IntRange(1), default=1, show_default=True,
              help="Worker processes for the runs (the results are the same; the runs are independent).")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
              help="Run each run as a task on this Dask cluster (needs delp[dask]; the results are the same).")
@click.option("--checkpoint", "checkpoint_file", type=click.Path(dir_okay=False), default=None,
              help="Append every finished run to FILE (JSON lines); run the same command again to resume.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar (there is none when stderr is not a terminal).")
@click.option("--force", is_flag=True, help="Overwrite existing output files.")
@_errors
def study_cmd(arenas, robots_spec, levels_spec, boxes_spec, seed0, max_steps, max_tree_nodes, fallback_spec, rules_dir,
              svg_file, md_file, as_json, no_timing, jobs, scheduler, checkpoint_file, quiet, force):
    """Run the same seeded random arenas at several modelling levels and compare them (paired).

    \b
      delp arena study --arenas 100 --robots 2-4 --levels 0,1,2 --boxes 10 --svg study.svg --markdown study.md
      delp arena study --arenas 100 --boxes 6,10 --fallback any,idle --checkpoint study.jsonl
      delp arena study --arenas 100 --scheduler tcp://scheduler:8786 --checkpoint study.jsonl
    """
    from .decide import FALLBACKS, Policy
    from .study import robot_counts, study_grid

    counts = robot_counts(robots_spec)
    try:
        levels = tuple(int(v) for v in levels_spec.split(",") if v.strip())
    except ValueError:
        raise ArenaError(f"expected levels like 0,1,2, got {levels_spec!r}", "--levels") from None
    try:
        box_counts = tuple(sorted(int(v) for v in boxes_spec.split(",") if v.strip()))  # the grid's rows, ascending
    except ValueError:
        raise ArenaError(f"expected box counts like 10 or 6,10, got {boxes_spec!r}", "--boxes") from None
    fallbacks = tuple(v.strip() for v in fallback_spec.split(",") if v.strip())
    for fb in fallbacks:
        if fb not in FALLBACKS:
            raise ArenaError(f"unknown fallback {fb!r} (one of: any, undecided, idle)", "--fallback")
    if not fallbacks or len(set(fallbacks)) != len(fallbacks):
        raise ArenaError(f"expected distinct fallbacks like any or any,idle, got {fallback_spec!r}", "--fallback")
    if scheduler is not None and not scheduler.strip():
        raise ArenaError("expected a scheduler address like tcp://HOST:PORT", "--scheduler")
    outputs = [(Path(p), what) for p, what in ((svg_file, "--svg"), (md_file, "--markdown")) if p]
    for path, what in outputs:
        _refuse(path, force, what)
    if len(outputs) == 2 and os.path.realpath(outputs[0][0]) == os.path.realpath(outputs[1][0]):
        raise ArenaError(f"--svg and --markdown are the same file ({svg_file}); the second would overwrite the first",
                         "--markdown")
    if checkpoint_file:
        _check_checkpoint(Path(checkpoint_file), outputs)
    seeds = range(seed0, seed0 + arenas)
    err = Console(stderr=True, highlight=False)

    def resumed(ckpt) -> None:
        if quiet:
            return
        if ckpt.dropped_torn_line:
            click.echo(f"{ckpt.path}: the last line was cut short (a crash while it was written); that run is "
                       "done again", err=True)
        if ckpt.done:
            click.echo(f"resuming: {len(ckpt.done)} finished runs read back from {ckpt.path}", err=True)

    with _StudyProgress(err, enabled=not quiet and err.is_terminal) as on_progress:
        res = study_grid(seeds, counts, levels, box_counts, tuple(Policy(fallback=FALLBACKS[fb]) for fb in fallbacks),
                         max_steps=max_steps, max_tree_nodes=max_tree_nodes, rules_dir=rules_dir,
                         on_progress=on_progress, jobs=jobs, scheduler=scheduler, checkpoint=checkpoint_file,
                         on_checkpoint=resumed)
    command = (f"delp arena study --arenas {arenas} --robots {robots_spec} --levels {','.join(map(str, levels))} "
               f"--boxes {','.join(map(str, box_counts))} --seed0 {seed0}"
               + (f" --max-steps {max_steps}" if max_steps != 20000 else "")
               + (f" --max-tree-nodes {max_tree_nodes}" if max_tree_nodes != 50_000 else "")
               + (f" --fallback {','.join(fallbacks)}" if fallbacks != ("any",) else ""))
    if svg_file:
        _write(Path(svg_file), res.svg(), "--svg")
    if md_file:
        link = None
        if svg_file:
            link = os.path.relpath(Path(svg_file).resolve(), Path(md_file).resolve().parent)
        _write(Path(md_file), res.markdown(timing=not no_timing, command=command, svg_link=link), "--markdown")
    if as_json:
        click.echo(json.dumps(res.to_dict(timing=not no_timing), indent=2))
    else:
        for b, fb, cell in res.labelled():
            if len(res.cells) > 1:
                Console(highlight=False).print(f"\n[bold]{b} boxes, fallback {fb}[/bold]")
            _study_table(cell, timing=not no_timing)
    for path, _ in outputs:
        click.echo(f"wrote {path}", err=True)


def _check_checkpoint(path: Path, outputs: list[tuple[Path, str]]) -> None:
    """A checkpoint may exist (it is how a study resumes) but must be a regular file, and not an output."""
    try:
        st: os.stat_result | None = path.stat()
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as e:
        _cannot_write(path, e, "--checkpoint")
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise ArenaError(f"{path} is a directory; give a file name", "--checkpoint")
        if not stat.S_ISREG(st.st_mode):
            raise ArenaError(f"{path} is {_kind(st.st_mode)}, not a regular file; not writing to it", "--checkpoint")
    _check_parent(path, "--checkpoint")
    for out, what in outputs:
        if os.path.realpath(out) == os.path.realpath(path):
            raise ArenaError(f"{what} and --checkpoint are the same file ({path})", "--checkpoint")


class _StudyProgress:
    """A rich progress bar of the finished runs on stderr (their rate and the time left), if ``enabled``;
    the context value is the study's ``on_progress(done, total)``."""

    def __init__(self, console: Console, enabled: bool) -> None:
        self.console = console
        self.enabled = enabled
        self.progress: Progress | None = None
        self.task: TaskID | None = None

    def __enter__(self):
        if not self.enabled:
            return None
        self.progress = Progress(TextColumn("study"), BarColumn(), MofNCompleteColumn(), TextColumn("runs"),
                                 _RateColumn(), TimeElapsedColumn(), TextColumn("elapsed,"), TimeRemainingColumn(),
                                 TextColumn("left"), console=self.console, speed_estimate_period=120)
        self.progress.start()
        return self.update

    def update(self, done: int, total: int) -> None:
        assert self.progress is not None
        if self.task is None:  # the first call: the runs read back from a checkpoint count, but not in the rate
            self.task = self.progress.add_task("study", total=total, completed=done)
        else:
            self.progress.update(self.task, completed=done)

    def __exit__(self, *exc) -> None:
        if self.progress is not None:
            self.progress.stop()


class _RateColumn(ProgressColumn):
    """Finished runs per second or minute (rich's estimate over the last two minutes)."""

    def render(self, task):
        speed = task.finished_speed or task.speed
        if speed is None:
            return Text("– runs/min")
        return Text(f"{speed:.1f} runs/s" if speed >= 1 else f"{speed * 60:.1f} runs/min")


def _study_table(res, timing: bool = True) -> None:
    console = Console(highlight=False)
    if not console.is_terminal:
        console = Console(highlight=False, width=max(console.width, 170))
    n = len(res.arenas())
    console.print(f"[bold]{n} arenas[/bold], {res.boxes} boxes, robots {', '.join(map(str, res.robot_counts))}, "
                  f"levels {', '.join(map(str, res.levels))}; times (simulated) over the arenas completed at every "
                  "level (n)")
    t = Table(show_header=True, header_style="bold")
    cols = ["robots", "level", "complete", "stalled", "step bound", "median time (n)", "mean time", "conflicts",
            "first round", "decisions", "over budget (runs)", "Π contradictory (runs)"]
    if timing:
        cols.append("reasoning s/run (wall)")
    for c in cols:
        t.add_column(c, justify="right")
    groups = [None] + list(res.robot_counts)
    for g in groups:
        for lv in res.levels:
            s = res.level_stats(lv, g, timing)
            row = ["all" if g is None else str(g), str(lv), f"{s['complete']}/{s['runs']}", str(s["stalled"]),
                   str(s["step_bound"]),
                   ("–" if s["median_time"] is None else f"{s['median_time']:.1f} s") + f" ({s['common_complete']})",
                   "–" if s["mean_time"] is None else f"{s['mean_time']:.1f} s",
                   str(s["conflicts"]), str(s["first_round_conflicts"]), str(s["decisions"]),
                   f"{s['budget_queries']} ({s['runs_with_budget']})",
                   f"{s['contradictory_programs']} ({s['runs_with_contradictory']})"]
            if timing:
                row.append("–" if s["mean_reasoning_seconds"] is None else f"{s['mean_reasoning_seconds']:.2f}")
            t.add_row(*row, end_section=lv == res.levels[-1])
    console.print(t)
    p = Table(show_header=True, header_style="bold",
              title="paired: arenas where level b has fewer / the same / more than level a (sign-test p)")
    p.add_column("a → b")
    p.add_column("metric")
    for g in groups:
        p.add_column("all" if g is None else f"{g} robots", justify="right")
    for a, b, metrics in res.paired_rows(groups):
        for label, counts in metrics:
            p.add_row(f"{a} → {b}", label, *(f"{c['fewer']}/{c['same']}/{c['more']} (p {c['p']:.2g})" for c in counts))
    console.print(p)
