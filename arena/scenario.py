"""Scenario files (TOML), the paper's presets and seeded random scenarios.

Schema (docs/arena.md has the full description)::

    name = "fig1c"                  # optional, defaults to the file stem
    description = "..."             # optional
    [arena]                         # optional table
    size = 100                      # side of the square arena (units = cm), default 100, at most 1000
    store = 30                      # side of the store square in the top-right corner, default 30
    [thresholds]                    # optional table
    near = 25                       # near(X, O) when distance < near
    far = 35                        # far(X, O) when distance > far
    [[robots]]                      # one table per robot
    name = "khep1"                  # lowercase delp constant
    x = 40                          # centre, cm
    y = 60
    heading = 0                     # degrees counter-clockwise from +x, default 0
    [[boxes]]                       # one table per box
    name = "box1"
    size = "small"                  # small | medium | big
    x = 20                          # centre; omit x and y when `on` is given
    y = 60
    on = "box4"                     # optional: the box this one is stacked on
"""

from __future__ import annotations

import math
import os
import random
import re
import reprlib
import tomllib
from dataclasses import dataclass
from pathlib import Path

from delp.errors import ProgramError
from delp.source import DEFAULT_MAX_INPUT_BYTES, InputCap, InputTooLarge, read_file

from .errors import ArenaError, ArenaInputError
from .geometry import Disc, Square, inside, overlap
from .kinematics import KHEPERA_RADIUS, Pose
from .perception import Thresholds
from .world import ARENA_SIZE, BOX_SIDE, SIZE_RANK, SIZES, STORE_SIZE, Box, Robot, World, check, make_store, violations

PRESETS = ("fig1a", "fig1b", "fig1c")
SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
NAME_RE = re.compile(r"^[a-z][A-Za-z0-9_]*$")
# bounds that keep a hostile scenario from exhausting the machine (the map, the SVG and the planner's grid
# grow with the arena's area, the checks with the square of the number of objects); far above any use:
# the paper's arena is 100 cm with 4 boxes and 2 robots, the benchmarks' largest has 64 boxes
MAX_ARENA_SIZE = 1000.0  # cm
MAX_BOXES = 1000
MAX_ROBOTS = 100

_short = reprlib.Repr()  # values quoted in error messages: never a megabyte, never a deep recursion
_short.maxstring = _short.maxother = 60
_short.maxlevel = 2
_short.maxlist = _short.maxdict = 4


def _show(v: object) -> str:
    return _short.repr(v)


@dataclass(frozen=True, slots=True)
class Scenario:
    name: str
    world: World
    thresholds: Thresholds = Thresholds()
    description: str = ""
    source: str = "<scenario>"


# --- reading ------------------------------------------------------------------------------------
MAX_SCENARIO_BYTES: int | None = None  # None: delp.source.DEFAULT_MAX_INPUT_BYTES (64 MiB)
_NOT_A_FILE_HINT = f"a scenario is a regular TOML file or a preset ({', '.join(PRESETS)})"


def load(spec: str | Path, max_input_bytes: int | None = None) -> Scenario:
    """A scenario from a file path or a preset name (``fig1a``, ``fig1b``, ``fig1c``).

    A path that names something other than a regular file (a directory, FIFO, device, socket) is an
    `ArenaInputError`, not "no preset of that name"; a preset name is a preset unless a regular file of
    that name exists."""
    p = Path(spec)
    if p.is_file():
        return load_file(p, max_input_bytes=max_input_bytes)
    if str(spec) in PRESETS:
        return load_file(SCENARIO_DIR / f"{spec}.toml", name=str(spec))
    if os.path.lexists(p):  # there, but not a regular file (or a dangling link): load_file says what it is
        return load_file(p, max_input_bytes=max_input_bytes)
    raise ArenaError(
        f"no scenario file {str(spec)!r} and no preset of that name (presets: {', '.join(PRESETS)})", "scenario"
    )


def load_file(path: str | Path, name: str | None = None, max_input_bytes: int | None = None) -> Scenario:
    """Read a scenario file through `delp.source`: a regular file only (opened without blocking, so a
    FIFO never hangs), at most ``max_input_bytes`` (default `MAX_SCENARIO_BYTES`), UTF-8.  Any problem
    reading it is an `ArenaInputError` naming the file (and, for a bad byte, its line:column)."""
    path = Path(path)
    limit = max_input_bytes or MAX_SCENARIO_BYTES or DEFAULT_MAX_INPUT_BYTES
    try:
        text = read_file(path, InputCap(limit), None, str(path))
    except InputTooLarge:
        raise ArenaInputError(f"cannot read {path}: the scenario is larger than the input cap of {limit:,} bytes",
                              hint="a scenario file is a few kilobytes of TOML") from None
    except ProgramError as e:
        if e.position is not None:  # not UTF-8: FILE:LINE:COLUMN
            raise ArenaInputError(e.message, None, str(e.position), e.hint) from None
        message = e.message
        special = re.search(r": it is (a|an) [^:]+$", message)
        if special:
            message += ", not a regular file"
        raise ArenaInputError(message, hint=_NOT_A_FILE_HINT if special else None) from None
    return loads(text, source=str(path), default_name=name or path.stem)


def loads(text: str, source: str = "<scenario>", default_name: str = "scenario") -> Scenario:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ArenaError(f"not valid TOML: {e}", None, source) from None
    except RecursionError:  # tomllib reads nested arrays and inline tables recursively
        raise ArenaError("not valid TOML for a scenario: arrays or tables nested too deeply", None, source) from None
    try:
        return from_dict(data, source=source, default_name=default_name)
    except ArenaError as e:
        raise e.with_source(source) from None


def _number(table: dict, key: str, field: str, default: float | None = None) -> float:
    if key not in table:
        if default is None:
            raise ArenaError("missing (a number is required)", field)
        return default
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ArenaError(f"must be a finite number, got {_show(v)}", field)
    return float(v)


def _string(table: dict, key: str, field: str, default: str | None = None) -> str:
    if key not in table:
        if default is None:
            raise ArenaError("missing (a string is required)", field)
        return default
    v = table[key]
    if not isinstance(v, str):
        raise ArenaError(f"must be a string, got {_show(v)}", field)
    return v


def _keys(table: object, allowed: set[str], field: str) -> dict:
    if not isinstance(table, dict):
        raise ArenaError(f"must be a table, got {_show(table)}", field)
    for k in table:
        if k not in allowed:
            key = k if len(k) <= 60 else k[:57] + "..."
            raise ArenaError(f"unknown key {_show(k)} (allowed: {', '.join(sorted(allowed))})",
                             f"{field}.{key}" if field else key)
    return table


def _name(table: dict, field: str) -> str:
    n = _string(table, "name", f"{field}.name")
    if not NAME_RE.match(n):
        raise ArenaError(f"{_show(n)} is not a delp constant (lowercase letter, then letters, digits, _)", f"{field}.name")
    if n == "store":
        raise ArenaError("'store' is reserved for the store", f"{field}.name")
    return n


def from_dict(data: dict, source: str = "<scenario>", default_name: str = "scenario") -> Scenario:
    _keys(data, {"name", "description", "arena", "thresholds", "robots", "boxes"}, "")
    name = _string(data, "name", "name", default_name)
    description = _string(data, "description", "description", "")
    arena = _keys(data.get("arena", {}), {"size", "store"}, "arena")
    size = _number(arena, "size", "arena.size", ARENA_SIZE)
    store = _number(arena, "store", "arena.store", STORE_SIZE)
    if not 0 < size <= MAX_ARENA_SIZE:
        raise ArenaError(f"must be in (0, {MAX_ARENA_SIZE:g}] (cm), got {size:g}", "arena.size")
    if not 0 < store <= size:
        raise ArenaError(f"must be in (0, arena.size], got {store:g}", "arena.store")
    th = _keys(data.get("thresholds", {}), {"near", "far"}, "thresholds")
    near = _number(th, "near", "thresholds.near", Thresholds().near)
    far = _number(th, "far", "thresholds.far", Thresholds().far)
    if near <= 0:
        raise ArenaError(f"must be positive, got {near:g}", "thresholds.near")
    if far < near:
        raise ArenaError(f"must be >= thresholds.near ({near:g}), got {far:g}", "thresholds.far")
    thresholds = Thresholds(near, far)
    bounds_world = World(size, make_store(size, store), (), ())
    names: dict[str, str] = {}

    def claim(n: str, field: str) -> None:
        if n in names:
            raise ArenaError(f"name {n!r} already used by {names[n]}", field)
        names[n] = field

    raw_robots = data.get("robots", [])
    if not isinstance(raw_robots, list):
        raise ArenaError("must be an array of tables ([[robots]])", "robots")
    if len(raw_robots) > MAX_ROBOTS:
        raise ArenaError(f"{len(raw_robots)} robots: a scenario has at most {MAX_ROBOTS}", "robots")
    robots: list[Robot] = []
    for i, t in enumerate(raw_robots):
        f = f"robots[{i}]"
        _keys(t, {"name", "x", "y", "heading"}, f)
        n = _name(t, f)
        claim(n, f)
        rx, ry = _number(t, "x", f"{f}.x"), _number(t, "y", f"{f}.y")
        heading = math.radians(_number(t, "heading", f"{f}.heading", 0.0))
        if not inside(Disc(rx, ry, KHEPERA_RADIUS), bounds_world.bounds):
            raise ArenaError(
                f"robot {n} at ({rx:g}, {ry:g}) with radius {KHEPERA_RADIUS:g} is not inside the {size:g}x{size:g} arena",
                f"{f}.x" if not KHEPERA_RADIUS <= rx <= size - KHEPERA_RADIUS else f"{f}.y",
            )
        robots.append(Robot(n, Pose(rx, ry, heading)))
    if not robots:
        raise ArenaError("a scenario needs at least one robot ([[robots]])", "robots")

    raw_boxes = data.get("boxes", [])
    if not isinstance(raw_boxes, list):
        raise ArenaError("must be an array of tables ([[boxes]])", "boxes")
    if len(raw_boxes) > MAX_BOXES:
        raise ArenaError(f"{len(raw_boxes)} boxes: a scenario has at most {MAX_BOXES}", "boxes")
    pre: list[tuple[str, str, float | None, float | None, str | None, str]] = []
    for i, t in enumerate(raw_boxes):
        f = f"boxes[{i}]"
        _keys(t, {"name", "size", "x", "y", "on"}, f)
        n = _name(t, f)
        claim(n, f)
        sz = _string(t, "size", f"{f}.size")
        if sz not in SIZES:
            raise ArenaError(f"unknown size {_show(sz)} (sizes: {', '.join(SIZES)})", f"{f}.size")
        on = _string(t, "on", f"{f}.on") if "on" in t else None
        x = _number(t, "x", f"{f}.x") if ("x" in t or on is None) else None
        y = _number(t, "y", f"{f}.y") if ("y" in t or on is None) else None
        pre.append((n, sz, x, y, on, f))
    by_name = {p[0]: p for p in pre}
    boxes: list[Box] = []
    for n, sz, x, y, on, f in pre:
        if on is not None:
            lower = by_name.get(on)
            if lower is None:
                raise ArenaError(f"box {n} is on {_show(on)}, which is not a box of this scenario", f"{f}.on")
            _, lsz, lx, ly, lon, _lf = lower
            if on == n:
                raise ArenaError(f"box {n} cannot be on itself", f"{f}.on")
            if sz == "big":
                raise ArenaError(f"box {n} is big: big boxes are always on the floor", f"{f}.on")
            if SIZE_RANK[sz] > SIZE_RANK[lsz]:
                raise ArenaError(
                    f"box {n} ({sz}) cannot be on {on} ({lsz}): a box is never stacked on a smaller box", f"{f}.on"
                )
            if lon is not None:
                raise ArenaError(f"box {on} is itself on {lon}: at most two boxes are stacked", f"{f}.on")
            for other in pre:
                if other[4] == on and other[0] != n:
                    raise ArenaError(f"box {on} already carries {other[0]}: at most two boxes are stacked", f"{f}.on")
            for coord, mine, theirs in (("x", x, lx), ("y", y, ly)):
                if mine is not None and mine != theirs:
                    raise ArenaError(f"a stacked box takes the position of the box below; omit it or use {theirs:g}", f"{f}.{coord}")
            x, y = lx, ly
        assert x is not None and y is not None
        side = BOX_SIDE[sz]
        if not inside(Square(x, y, side / 2), bounds_world.bounds):
            raise ArenaError(
                f"box {n} ({sz}, side {side:g}) at ({x:g}, {y:g}) is not inside the {size:g}x{size:g} arena",
                f"{f}.x" if not side / 2 <= x <= size - side / 2 else f"{f}.y",
            )
        boxes.append(Box(n, sz, x, y, on))
    world = World(size, make_store(size, store), tuple(robots), tuple(boxes))
    _check_overlaps(world, {p[0]: p[5] for p in pre} | {r.name: f"robots[{i}]" for i, r in enumerate(robots)})
    check(world)
    return Scenario(name, world, thresholds, description, source)


def _check_overlaps(world: World, fields: dict[str, str]) -> None:
    shapes = world.floor_shapes()
    for i, (na, sa) in enumerate(shapes):
        for nb, sb in shapes[i + 1 :]:
            if overlap(sa, sb):
                raise ArenaError(f"{na} overlaps {nb}: objects may touch but not interpenetrate", fields[nb])


# --- writing --------------------------------------------------------------------------------------
def _num(v: float) -> str:
    r = round(v, 6)
    return repr(int(r)) if r == int(r) else repr(r)


def dumps(scenario: Scenario) -> str:
    """The scenario as TOML text that :func:`loads` reads back to an equal scenario (up to 1e-6 rounding)."""
    w = scenario.world
    store = w.store.x1 - w.store.x0
    lines = [f"name = {_quote(scenario.name)}"]
    if scenario.description:
        lines.append(f"description = {_quote(scenario.description)}")
    lines += ["", "[arena]", f"size = {_num(w.size)}", f"store = {_num(store)}", ""]
    lines += ["[thresholds]", f"near = {_num(scenario.thresholds.near)}", f"far = {_num(scenario.thresholds.far)}"]
    for r in w.robots:
        lines += ["", "[[robots]]", f"name = {_quote(r.name)}", f"x = {_num(r.x)}", f"y = {_num(r.y)}",
                  f"heading = {_num(math.degrees(r.pose.theta))}"]
    for b in w.boxes:
        lines += ["", "[[boxes]]", f"name = {_quote(b.name)}", f"size = {_quote(b.size)}"]
        if b.on is not None:
            lines.append(f"on = {_quote(b.on)}")
        else:
            lines += [f"x = {_num(b.x)}", f"y = {_num(b.y)}"]
    return "\n".join(lines) + "\n"


def _quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


# --- random scenarios -----------------------------------------------------------------------------
def random_scenario(
    boxes: int,
    robots: int,
    seed: int,
    *,
    size: float = ARENA_SIZE,
    store: float = STORE_SIZE,
    thresholds: Thresholds = Thresholds(),
    stack_probability: float = 0.15,
    clearance: float = 2 * KHEPERA_RADIUS + 0.5,
    wall_margin: float = 2.0,
) -> Scenario:
    """A seeded random arena: ``boxes`` boxes (sizes uniform) and ``robots`` robots outside the store.

    Floor objects keep ``clearance`` (a robot diameter plus 0.5 cm) between them, and ``wall_margin`` from
    the walls and ``clearance / 2`` from the store, so that a robot fits between any two objects; a small or medium box is stacked on a free box that is not smaller with ``stack_probability``.
    Same arguments give the same scenario.
    """
    if boxes < 0 or robots < 1:
        raise ArenaError(f"need boxes >= 0 and robots >= 1, got boxes={boxes}, robots={robots}", "random")
    rng = random.Random(seed)
    st = make_store(size, store)
    placed: list[tuple[str, Disc | Square]] = []

    store_zone = Square((st.x0 + st.x1) / 2, (st.y0 + st.y1) / 2, (st.x1 - st.x0) / 2 + clearance / 2)
    inner = World(size, st, (), ())

    def free(shape: Disc | Square) -> bool:
        if isinstance(shape, Disc):
            grown: Disc | Square = Disc(shape.x, shape.y, shape.r + clearance)
            walls = Square(shape.x, shape.y, shape.r + wall_margin)
        else:
            grown = Square(shape.x, shape.y, shape.h + clearance)
            walls = Square(shape.x, shape.y, shape.h + wall_margin)
        if not inside(walls, inner.bounds) or overlap(walls, store_zone):
            return False
        return not any(overlap(grown, other) for _, other in placed)

    def spot(half: float, make) -> tuple[float, float]:
        for _ in range(5000):
            x = rng.uniform(half, size - half)
            y = rng.uniform(half, size - half)
            if free(make(x, y)):
                return x, y
        raise ArenaError(f"cannot place {boxes} boxes and {robots} robots in a {size:g} arena (seed {seed})", "random")

    box_list: list[Box] = []
    for i in range(1, boxes + 1):
        sz = SIZES[rng.randrange(3)]
        name = f"box{i}"
        bases = [b for b in box_list if b.on is None and all(o.on != b.name for o in box_list)
                 and SIZE_RANK[b.size] >= SIZE_RANK[sz]]
        if sz != "big" and bases and rng.random() < stack_probability:
            base = bases[rng.randrange(len(bases))]
            box_list.append(Box(name, sz, base.x, base.y, base.name))
            continue
        h = BOX_SIDE[sz] / 2
        x, y = spot(h, lambda x, y, h=h: Square(x, y, h))
        x, y = round(x, 2), round(y, 2)
        placed.append((name, Square(x, y, h)))
        box_list.append(Box(name, sz, x, y))
    robot_list: list[Robot] = []
    for i in range(1, robots + 1):
        x, y = spot(KHEPERA_RADIUS, lambda x, y: Disc(x, y, KHEPERA_RADIUS))
        x, y = round(x, 2), round(y, 2)
        placed.append((f"khep{i}", Disc(x, y, KHEPERA_RADIUS)))
        heading = round(rng.uniform(-180.0, 180.0), 1)
        robot_list.append(Robot(f"khep{i}", Pose(x, y, math.radians(heading))))
    world = World(size, st, tuple(robot_list), tuple(box_list))
    if violations(world):  # pragma: no cover - the placement above guarantees a valid world
        check(world)
    return Scenario(f"random-b{boxes}-r{robots}-s{seed}", world, thresholds,
                    f"random: {boxes} boxes, {robots} robots, seed {seed}", f"<random seed={seed}>")
