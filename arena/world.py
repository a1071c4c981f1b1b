"""The arena's state: robots, boxes, the store; its physical rules and their invariants.

Everything here is an immutable value: updates return a new :class:`World`.

Physical rules (paper, Section 1):
* the gripper grabs small and medium boxes; big boxes can only be pushed;
* at most two boxes are stacked, never on a smaller box, so big boxes are always on the floor;
* a box with another box on top cannot be taken.

Modelling choices (docs/arena.md): boxes are axis-aligned squares, robots discs.  A grabbed box is lifted by
the gripper and travels with the robot (it is not a floor obstacle while carried).  A pushed (big) box stays
on the floor, rigidly in front of the robot, and collides like any floor object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .errors import ArenaError
from .geometry import Disc, Rect, Shape, Square, inside, overlap
from .kinematics import KHEPERA_RADIUS, Pose

SIZES = ("small", "medium", "big")
SIZE_RANK = {"small": 0, "medium": 1, "big": 2}
BOX_SIDE = {"small": 3.0, "medium": 5.0, "big": 8.0}  # cm, square footprints (docs/arena.md)
GRABBABLE = frozenset({"small", "medium"})

ARENA_SIZE = 100.0  # units (1 unit = 1 cm), paper Section 1
CELL_SIZE = 10.0  # paper: "conceptually divided into square cells of 10 units per side"
STORE_SIZE = 30.0  # paper: "the store is a 30x30 units square on the top-right corner"


@dataclass(frozen=True, slots=True)
class Box:
    name: str
    size: str
    x: float
    y: float
    on: str | None = None  # the box directly below, if stacked
    held_by: str | None = None  # the robot grabbing or pushing it

    @property
    def half(self) -> float:
        return BOX_SIDE[self.size] / 2

    @property
    def footprint(self) -> Square:
        return Square(self.x, self.y, self.half)


@dataclass(frozen=True, slots=True)
class Robot:
    name: str
    pose: Pose
    holding: str | None = None
    grip: str | None = None  # "grab" (lifted) or "push" (box on the floor in front)
    offset: tuple[float, float] | None = None  # pushed box centre in the robot's frame
    radius: float = KHEPERA_RADIUS

    @property
    def x(self) -> float:
        return self.pose.x

    @property
    def y(self) -> float:
        return self.pose.y

    @property
    def disc(self) -> Disc:
        return Disc(self.pose.x, self.pose.y, self.radius)


@dataclass(frozen=True, slots=True)
class World:
    size: float
    store: Rect
    robots: tuple[Robot, ...]
    boxes: tuple[Box, ...]
    cell: float = CELL_SIZE

    # --- lookup ---------------------------------------------------------------------------------
    @property
    def bounds(self) -> Rect:
        return Rect(0.0, 0.0, self.size, self.size)

    def box(self, name: str) -> Box:
        for b in self.boxes:
            if b.name == name:
                return b
        raise KeyError(name)

    def robot(self, name: str) -> Robot:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)

    def box_on(self, name: str) -> Box | None:
        """The box lying directly on box ``name``, if any."""
        for b in self.boxes:
            if b.on == name:
                return b
        return None

    # --- updates --------------------------------------------------------------------------------
    def with_box(self, box: Box) -> "World":
        return replace(self, boxes=tuple(box if b.name == box.name else b for b in self.boxes))

    def with_robot(self, robot: Robot) -> "World":
        return replace(self, robots=tuple(robot if r.name == robot.name else r for r in self.robots))

    # --- derived facts ----------------------------------------------------------------------------
    def is_lifted(self, box: Box) -> bool:
        if box.held_by is None:
            return False
        return self.robot(box.held_by).grip == "grab"

    def floor_shapes(self, exclude: frozenset[str] = frozenset()) -> list[tuple[str, Shape]]:
        """(name, shape) of everything standing on the floor: robots and un-stacked, un-lifted boxes."""
        out: list[tuple[str, Shape]] = []
        for r in self.robots:
            if r.name not in exclude:
                out.append((r.name, r.disc))
        for b in self.boxes:
            if b.name in exclude or b.on is not None or self.is_lifted(b):
                continue
            out.append((b.name, b.footprint))
        return out

    def delivered(self, box: Box) -> bool:
        """A box is delivered when it rests (not held) with its whole footprint inside the store."""
        return box.held_by is None and self.store.contains_square(box.footprint)

    def pending(self) -> tuple[Box, ...]:
        """Boxes still to be delivered (including held ones)."""
        return tuple(b for b in self.boxes if not self.delivered(b))

    def takeable(self, box: Box) -> bool:
        """Physically available to be grabbed or pushed now: resting, not delivered, nothing on top."""
        return box.held_by is None and not self.delivered(box) and self.box_on(box.name) is None


def make_store(size: float = ARENA_SIZE, store: float = STORE_SIZE) -> Rect:
    return Rect(size - store, size - store, size, size)


def pushed_box_position(pose: Pose, offset: tuple[float, float]) -> tuple[float, float]:
    ox, oy = offset
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return pose.x + c * ox - s * oy, pose.y + s * ox + c * oy


def violations(world: World) -> list[str]:
    """Every broken invariant of ``world`` (empty when the world is physically possible)."""
    out: list[str] = []
    names = [b.name for b in world.boxes] + [r.name for r in world.robots]
    seen: set[str] = set()
    for n in names:
        if n in seen:
            out.append(f"duplicate name {n!r}")
        seen.add(n)
    if "store" in seen:
        out.append("'store' is reserved for the store")
    boxes = {b.name: b for b in world.boxes}
    robots = {r.name: r for r in world.robots}
    for r in world.robots:
        if not inside(r.disc, world.bounds):
            out.append(f"robot {r.name} at ({r.x:.2f}, {r.y:.2f}) is not inside the arena")
        if r.holding is not None:
            b = boxes.get(r.holding)
            if b is None:
                out.append(f"robot {r.name} holds unknown box {r.holding!r}")
            elif b.held_by != r.name:
                out.append(f"robot {r.name} holds {b.name} but the box says held_by={b.held_by!r}")
            elif r.grip == "grab":
                if b.size not in GRABBABLE:
                    out.append(f"robot {r.name} grabbed {b.name}, a {b.size} box (only small and medium can be grabbed)")
                if (b.x, b.y) != (r.x, r.y):
                    out.append(f"grabbed box {b.name} is not with robot {r.name}")
            elif r.grip == "push":
                if r.offset is None:
                    out.append(f"robot {r.name} pushes {b.name} without an offset")
                elif max(abs(p - q) for p, q in zip(pushed_box_position(r.pose, r.offset), (b.x, b.y))) > 1e-6:
                    out.append(f"pushed box {b.name} is not in front of robot {r.name}")
            else:
                out.append(f"robot {r.name} holds {b.name} with unknown grip {r.grip!r}")
    on_top: dict[str, str] = {}
    for b in world.boxes:
        if b.size not in BOX_SIDE:
            out.append(f"box {b.name} has unknown size {b.size!r}")
            continue
        if b.held_by is not None:
            holder = robots.get(b.held_by)
            if holder is None or holder.holding != b.name:
                out.append(f"box {b.name} says held_by={b.held_by!r} but that robot does not hold it")
            if b.on is not None:
                out.append(f"held box {b.name} is also on {b.on}")
        if b.on is not None:
            lower = boxes.get(b.on)
            if lower is None:
                out.append(f"box {b.name} is on unknown box {b.on!r}")
                continue
            if b.on in on_top:
                out.append(f"box {b.on} carries two boxes ({on_top[b.on]}, {b.name})")
            on_top[b.on] = b.name
            if lower.on is not None:
                out.append(f"stack {b.name}/{lower.name}/{lower.on} has more than two boxes")
            if b.size == "big":
                out.append(f"big box {b.name} is on {lower.name}: big boxes are always on the floor")
            elif SIZE_RANK[b.size] > SIZE_RANK.get(lower.size, 99):
                out.append(f"box {b.name} ({b.size}) is on a smaller box {lower.name} ({lower.size})")
            if lower.held_by is not None:
                out.append(f"box {b.name} is on {lower.name}, which is held by {lower.held_by}")
            if (b.x, b.y) != (lower.x, lower.y):
                out.append(f"box {b.name} is on {lower.name} but not at its position")
        elif not world.is_lifted(b) and not inside(b.footprint, world.bounds):
            out.append(f"box {b.name} at ({b.x:.2f}, {b.y:.2f}) is not inside the arena")
    shapes = world.floor_shapes()
    for i, (na, sa) in enumerate(shapes):
        for nb, sb in shapes[i + 1 :]:
            if overlap(sa, sb):
                out.append(f"{na} and {nb} overlap")
    return out


def check(world: World, source: str | None = None) -> World:
    """Return ``world`` if it is physically possible, else raise :class:`ArenaError` naming the first problem."""
    problems = violations(world)
    if problems:
        raise ArenaError(problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""), "world", source)
    return world
