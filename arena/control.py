"""Low-level robot behaviour: reach a box, grab or push it, deliver it to the store.

A robot's work is a :class:`Task` (``fetch`` a box, then ``deliver`` it).  Each task has a goal pose for the
robot's centre, waypoints from the planner, and a final ``align`` phase (turn in place to face the box or the
drop spot) before acting.  Motion is applied with :func:`move`, which never lets anything interpenetrate:
a step that would collide is reduced to the pure rotation, and if that collides too, to nothing.

Geometry of contact (docs/arena.md): a grabbing robot stops ``gap`` away from the box (exact distance from the
robot disc to the square); a pushing robot holds the box's centre ``r + gap + h*sqrt(2)`` in front of its own
centre, so the (axis-aligned) box never touches the robot whatever the robot's heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .geometry import Disc, Square, inside, overlap, point_square_distance
from .kinematics import Pose, clamp_wheels, drive_towards, step as kin_step, turn_towards, wrap_angle
from .planning import path_length, plan
from .world import GRABBABLE, SIZE_RANK, Box, Robot, World, pushed_box_position

DIRECTIONS = tuple((math.cos(k * math.pi / 8), math.sin(k * math.pi / 8)) for k in range(16))


@dataclass(frozen=True, slots=True)
class ControlConfig:
    dt: float = 0.1  # s per step
    vmax: float = 20.0  # cm/s wheel speed limit
    push_factor: float = 0.5  # pushing speed as a fraction of vmax
    gap: float = 0.5  # cm between a robot and the box it reaches or drops
    arrive_tol: float = 0.3  # cm: goal reached
    waypoint_tol: float = 2.0  # cm: intermediate waypoint passed
    align_tol: float = 0.02  # rad: facing the box / spot
    plan_res: float = 2.0  # cm: planner grid resolution
    stuck_limit: int = 15  # blocked steps before replanning
    max_replans: int = 4  # replans before giving a task up
    plan_attempts: int = 8  # goal candidates tried per (re)plan
    wheel_base: float = 5.3


@dataclass(frozen=True, slots=True)
class Task:
    kind: str  # "fetch" | "deliver" | "leave"
    box: str
    goal: tuple[float, float]  # robot centre at the end
    face: tuple[float, float]  # point to face before acting
    waypoints: tuple[tuple[float, float], ...]
    phase: str = "move"  # "move" | "align"
    spot: tuple[float, float] | None = None  # deliver: where the box ends
    stack_on: str | None = None  # deliver: box to stack on
    blocked: float = 0.0  # stuck score: +1 per blocked step, +0.4 per step turning on the spot
    replans: int = 0


# --- geometry helpers ---------------------------------------------------------------------------------
def contact_distance(ux: float, uy: float, h: float, reach: float) -> float:
    """Distance ``d`` along unit ``(ux, uy)`` from a square's centre (half side ``h``) at which a point is
    exactly ``reach`` away from the square."""
    lo, hi = 0.0, h * math.sqrt(2) + reach + 1.0
    for _ in range(60):
        mid = (lo + hi) / 2
        dx = max(abs(mid * ux) - h, 0.0)
        dy = max(abs(mid * uy) - h, 0.0)
        if math.hypot(dx, dy) < reach:
            lo = mid
        else:
            hi = mid
    return hi


def push_distance(h: float, radius: float, gap: float) -> float:
    return radius + gap + h * math.sqrt(2)


def _order_dirs(pref: tuple[float, float]) -> list[tuple[float, float]]:
    a = math.atan2(pref[1], pref[0])
    return sorted(DIRECTIONS, key=lambda u: (round(abs(wrap_angle(math.atan2(u[1], u[0]) - a)), 9), u))


def _disc_free(world: World, d: Disc, exclude: frozenset[str]) -> bool:
    if not inside(d, world.bounds):
        return False
    return not any(overlap(d, s) for _, s in world.floor_shapes(exclude))


def _square_free(world: World, s: Square, exclude: frozenset[str], margin: float = 0.0) -> bool:
    if not inside(s, world.bounds):
        return False
    g = Square(s.x, s.y, s.h + margin)
    return not any(overlap(g, o) for _, o in world.floor_shapes(exclude))


def _sweep_free(world: World, a: tuple[float, float], b: tuple[float, float], half: float, r: float, d: float,
                u: tuple[float, float], exclude: frozenset[str]) -> bool:
    """The pushed box (half side ``half``) can slide straight from ``a`` to ``b`` with the robot ``d`` behind it
    along ``u`` (sampled every 0.5 cm)."""
    n = max(1, int(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / 0.5)))
    for k in range(n + 1):
        t = k / n
        x, y = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        if not _square_free(world, Square(x, y, half), exclude) or not _disc_free(world, Disc(x - d * u[0], y - d * u[1], r), exclude):
            return False
    return True


def contact_half(world: World, box: Box) -> float:
    """Half side of what a robot touches when reaching ``box`` (the lower box when stacked)."""
    if box.on is not None:
        return max(box.half, world.box(box.on).half)
    return box.half


# --- planning tasks -------------------------------------------------------------------------------------
def plan_fetch(world: World, robot: Robot, box: Box, cfg: ControlConfig) -> Task | None:
    """Approach pose and path to take ``box``: any side for grabbing (shortest path), the side away from the
    store for pushing (first side, in order of alignment, with a path)."""
    me = frozenset({robot.name})
    r = robot.radius
    bx, by = box.x, box.y
    if box.size in GRABBABLE:
        pref = (robot.x - bx, robot.y - by)
    else:
        sx, sy = _store_corner(world)
        pref = (bx - sx, by - sy)
    if pref == (0.0, 0.0):
        pref = (1.0, 0.0)
    h = contact_half(world, box)
    best: tuple[float, Task] | None = None
    tries = 0
    for u in _order_dirs(pref):
        if box.size in GRABBABLE:
            d = contact_distance(u[0], u[1], h, r + cfg.gap)
        else:
            d = push_distance(h, r, cfg.gap)
        gx, gy = bx + d * u[0], by + d * u[1]
        if not _disc_free(world, Disc(gx, gy, r), me):
            continue
        if box.size not in GRABBABLE:
            # the box must be able to slide a little in the pushing direction (-u), or it is wedged that way
            ahead = (bx - 3.0 * u[0], by - 3.0 * u[1])
            if not _sweep_free(world, (bx, by), ahead, box.half, r, d, (-u[0], -u[1]), me | {box.name}):
                continue
        tries += 1
        wps = plan(world, (robot.x, robot.y), (gx, gy), r, me, res=cfg.plan_res)
        if wps is not None:
            task = Task("fetch", box.name, (gx, gy), (bx, by), tuple(wps))
            if box.size not in GRABBABLE:
                return task
            cost = path_length((robot.x, robot.y), wps)
            if best is None or cost < best[0] - 1e-9:
                best = (cost, task)
        if tries >= cfg.plan_attempts:
            break
    return best[1] if best else None


def _store_corner(world: World) -> tuple[float, float]:
    return world.store.x1, world.store.y1


def store_slots(world: World) -> list[tuple[float, float]]:
    """Centres of the store's cells (the paper's 10x10 cells), deepest first: by distance to the store's
    outer corner, then by position.  Each slot takes one box on the floor (and one stacked on it)."""
    st, c = world.store, world.cell
    nx = max(1, int(round((st.x1 - st.x0) / c)))
    ny = max(1, int(round((st.y1 - st.y0) / c)))
    wx, wy = (st.x1 - st.x0) / nx, (st.y1 - st.y0) / ny
    cx, cy = _store_corner(world)
    pts = [(st.x0 + (i + 0.5) * wx, st.y0 + (j + 0.5) * wy) for i in range(nx) for j in range(ny)]
    return sorted(pts, key=lambda p: (round(math.hypot(cx - p[0], cy - p[1]), 9), -p[1], -p[0]))


def store_spots(world: World, box: Box, exclude: frozenset[str]) -> list[tuple[tuple[float, float], str | None]]:
    """Where ``box`` may go in the store, best first.

    A big box: free floor slots (deepest first), then any free place on a 1 cm lattice.  A grabbed box:
    first the tops of delivered boxes that are not smaller and carry nothing (stacking saves floor room),
    then floor slots *while more slots are free than big boxes are pending* (big boxes can only use the
    floor, so slots are kept for them), then lattice places that spoil no free slot, and only then the
    remaining slots and places (so a robot is never left holding a box it cannot put down).
    """
    slots = store_slots(world)
    cx, cy = _store_corner(world)
    floor = [sh for _, sh in world.floor_shapes(exclude)]
    st = world.store

    def free(p: tuple[float, float], half: float) -> bool:
        g = Square(p[0], p[1], half + 0.5)
        return st.contains_square(Square(p[0], p[1], half)) and not any(overlap(g, o) for o in floor)

    big_half = 4.0
    free_slots = [p for p in slots if free(p, big_half)]
    lattice = [(st.x0 + box.half + 0.5 + i, st.y0 + box.half + 0.5 + j)
               for i in range(int(st.x1 - st.x0 - 2 * box.half - 1) + 1)
               for j in range(int(st.y1 - st.y0 - 2 * box.half - 1) + 1)]
    lattice.sort(key=lambda p: (round(math.hypot(cx - p[0], cy - p[1]), 9), -p[1], -p[0]))
    lattice = [p for p in lattice if p not in slots and free(p, box.half)]
    if box.size not in GRABBABLE:
        plain: list[tuple[tuple[float, float], str | None]] = [(p, None) for p in slots if free(p, box.half)]
        return plain + [(p, None) for p in lattice[:: max(1, len(lattice) // 8)][:8]]
    out: list[tuple[tuple[float, float], str | None]] = []
    bases = [b for b in world.boxes
             if b.name != box.name and world.delivered(b) and b.on is None and world.box_on(b.name) is None
             and SIZE_RANK[b.size] >= SIZE_RANK[box.size]]
    bases.sort(key=lambda b: (round(math.hypot(cx - b.x, cy - b.y), 9), b.name))
    out += [((b.x, b.y), b.name) for b in bases]
    pending_big = sum(1 for b in world.boxes if b.size == "big" and not world.delivered(b))
    own_slots = [p for p in slots if free(p, box.half)]
    if len(free_slots) > pending_big:
        out += [(p, None) for p in own_slots]
    harmless = [p for p in lattice
                if not any(overlap(Square(p[0], p[1], box.half + 0.5), Square(q[0], q[1], big_half)) for q in free_slots)]
    out += [(p, None) for p in harmless[:6]]
    if len(free_slots) <= pending_big:
        out += [(p, None) for p in own_slots]
    out += [(p, None) for p in lattice[:: max(1, len(lattice) // 6)][:6] if (p, None) not in out]
    return out


def plan_deliver(world: World, robot: Robot, cfg: ControlConfig) -> Task | None:
    """Drop spot (or push target) in the store, robot goal pose and path.

    Grabbed box: the robot goes to the contact pose in front of the spot, faces it and drops.  Pushed box:
    the *box centre* is planned from where it is to 10 cm before the slot, then straight into the slot; the
    robot steers the box with front-point control (see :func:`wheel_command`).
    """
    assert robot.holding is not None
    box = world.box(robot.holding)
    me = frozenset({robot.name, box.name})
    r = robot.radius
    tries = 0
    for spot, stack_on in store_spots(world, box, me):
        cx, cy = _store_corner(world)
        pref = (cx - spot[0], cy - spot[1])
        if math.hypot(*pref) < 1e-9:
            pref = (1.0, 1.0)
        for u in _order_dirs(pref)[:5]:
            if robot.grip == "grab":
                h = box.half if stack_on is None else max(box.half, world.box(stack_on).half)
                d = contact_distance(u[0], u[1], h, r + cfg.gap)
                gx, gy = spot[0] - d * u[0], spot[1] - d * u[1]
                if not _disc_free(world, Disc(gx, gy, r), me):
                    continue
                tries += 1
                wps = plan(world, (robot.x, robot.y), (gx, gy), r, me, res=cfg.plan_res)
                if wps is not None:
                    return Task("deliver", box.name, (gx, gy), spot, tuple(wps), spot=spot, stack_on=stack_on)
            else:
                assert robot.offset is not None
                d = math.hypot(*robot.offset)
                pre = (spot[0] - 10.0 * u[0], spot[1] - 10.0 * u[1])
                ok = _sweep_free(world, pre, spot, box.half, r, d, u, me)
                if not ok:
                    continue
                tries += 1
                wps = None
                for radius in (box.half * math.sqrt(2) + 0.5, box.half * 1.25, box.half + 0.25):
                    wps = plan(world, (box.x, box.y), pre, radius, me, res=cfg.plan_res)
                    if wps is not None:
                        break
                if wps is not None:
                    goal = (spot[0] - d * u[0], spot[1] - d * u[1])
                    return Task("deliver", box.name, goal, spot, tuple(wps) + (spot,), spot=spot)
            if tries >= cfg.plan_attempts:
                return None
    return None


def park_spot(world: World, robot: Robot) -> tuple[float, float]:
    """Where an idle robot waits: along the bottom wall from the bottom-left corner (far from the store),
    one place per robot in name order (8 cm apart), moved to the nearest free point if a box is there."""
    names = sorted(r.name for r in world.robots)
    i = names.index(robot.name)
    base = (robot.radius + 2.0 + 9.0 * (i % 10), robot.radius + 2.0 + 9.0 * (i // 10))
    me = frozenset({robot.name})
    for k in range(0, 200):
        ring = 1.0 * k
        for a in range(max(1, 8 * k)):
            t = 2 * math.pi * a / max(1, 8 * k)
            p = (base[0] + ring * math.cos(t), base[1] + ring * math.sin(t))
            if _disc_free(world, Disc(p[0], p[1], robot.radius + 1.0), me):
                return p
    return (robot.x, robot.y)


def plan_park(world: World, robot: Robot, cfg: ControlConfig) -> Task | None:
    """A path to the robot's parking place (``None`` if it is there already or cannot get there), so that an
    idle robot neither blocks the store nor the paths of the others."""
    p = park_spot(world, robot)
    if math.hypot(p[0] - robot.x, p[1] - robot.y) < 3.0:
        return None
    wps = plan(world, (robot.x, robot.y), p, robot.radius, frozenset({robot.name}), res=cfg.plan_res)
    return Task("leave", "", p, p, tuple(wps)) if wps is not None else None


def in_store_zone(world: World, robot: Robot, margin: float = 2.0) -> bool:
    st = world.store
    return robot.x + robot.radius > st.x0 - margin and robot.y + robot.radius > st.y0 - margin


# --- motion -----------------------------------------------------------------------------------------------
def _pose_ok(world: World, robot: Robot, pose: Pose) -> bool:
    exclude = {robot.name}
    if robot.holding is not None:
        exclude.add(robot.holding)
    ex = frozenset(exclude)
    if not _disc_free(world, Disc(pose.x, pose.y, robot.radius), ex):
        return False
    if robot.grip == "push" and robot.holding is not None and robot.offset is not None:
        box = world.box(robot.holding)
        bx, by = pushed_box_position(pose, robot.offset)
        sq = Square(bx, by, box.half)
        if not _square_free(world, sq, ex):
            return False
        if overlap(sq, Disc(pose.x, pose.y, robot.radius)):
            return False
    return True


def _place(world: World, robot: Robot, pose: Pose) -> World:
    moved = replace(robot, pose=pose)
    world = world.with_robot(moved)
    if robot.holding is not None:
        box = world.box(robot.holding)
        if robot.grip == "grab":
            world = world.with_box(replace(box, x=pose.x, y=pose.y))
        elif robot.offset is not None:
            bx, by = pushed_box_position(pose, robot.offset)
            world = world.with_box(replace(box, x=bx, y=by))
    return world


def move(world: World, name: str, vl: float, vr: float, cfg: ControlConfig) -> tuple[World, float, bool]:
    """Apply wheel speeds for one step.  Returns (world, distance travelled, blocked?).

    If the exact arc collides, only the rotation part is tried; if that collides too, nothing moves.
    """
    robot = world.robot(name)
    vl, vr = clamp_wheels(vl, vr, cfg.vmax)
    new = kin_step(robot.pose, vl, vr, cfg.dt, cfg.wheel_base)
    if _pose_ok(world, robot, new):
        return _place(world, robot, new), math.hypot(new.x - robot.x, new.y - robot.y), False
    w = (vr - vl) / 2.0
    rot = kin_step(robot.pose, -w, w, cfg.dt, cfg.wheel_base)
    if w != 0.0 and _pose_ok(world, robot, Pose(robot.x, robot.y, rot.theta)):
        return _place(world, robot, Pose(robot.x, robot.y, rot.theta)), 0.0, True
    return world, 0.0, True


def wheel_command(robot: Robot, task: Task, cfg: ControlConfig, box_xy: tuple[float, float] | None = None) -> tuple[Task, tuple[float, float], bool]:
    """(task with waypoint/phase progress, wheel speeds, ready-to-act?).

    A pushing robot's waypoints are for the box centre ``box_xy``; it is steered by front-point control:
    the desired velocity of the box (towards the waypoint) is mapped exactly onto (v, w) through the rigid
    offset, which is well defined because the offset's forward component is positive.
    """
    pose = robot.pose
    pushing = robot.grip == "push" and task.kind == "deliver"
    vmax = cfg.vmax * (cfg.push_factor if pushing else 1.0)
    point = box_xy if pushing and box_xy is not None else (pose.x, pose.y)
    if task.phase == "move":
        wps = list(task.waypoints)
        while wps:
            tx, ty = wps[0]
            last = len(wps) == 1
            d = math.hypot(tx - point[0], ty - point[1])
            if d < (cfg.arrive_tol if last else cfg.waypoint_tol):
                wps.pop(0)
                continue
            if pushing and not last and d < 3 * cfg.waypoint_tol:
                behind = abs(wrap_angle(math.atan2(ty - point[1], tx - point[0]) - pose.theta)) > math.pi / 2
                if behind:  # the box has gone past this waypoint: do not swing back for it
                    wps.pop(0)
                    continue
            break
        if not wps:
            task = replace(task, waypoints=(), phase="align")
        else:
            task = replace(task, waypoints=tuple(wps))
            tx, ty = wps[0]
            if pushing:
                return task, _front_point(pose, robot.offset or (1.0, 0.0), point, (tx, ty), vmax, len(wps) == 1, cfg), False
            cmd = drive_towards(pose, tx, ty, vmax, wheel_base=cfg.wheel_base, dt=cfg.dt,
                                slow_radius=4.0 if len(wps) == 1 else 0.5)
            return task, cmd, False
    if pushing or task.kind == "leave":  # a pushed box is released where it stopped; leaving needs no aim
        return task, (0.0, 0.0), True
    fx, fy = task.face
    heading = math.atan2(fy - pose.y, fx - pose.x)
    if abs(wrap_angle(heading - pose.theta)) <= cfg.align_tol:
        return task, (0.0, 0.0), True
    return task, turn_towards(pose, heading, vmax, wheel_base=cfg.wheel_base, dt=cfg.dt), False


def _front_point(pose: Pose, offset: tuple[float, float], f: tuple[float, float], target: tuple[float, float],
                 vmax: float, last: bool, cfg: ControlConfig) -> tuple[float, float]:
    ox, oy = offset
    dx, dy = target[0] - f[0], target[1] - f[1]
    dist = math.hypot(dx, dy)
    speed = vmax * (min(1.0, dist / 4.0) if last else 1.0)
    speed = min(speed, 0.8 * dist / cfg.dt)
    fx, fy = (dx / dist * speed, dy / dist * speed) if dist > 1e-12 else (0.0, 0.0)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    v = ((c * ox - s * oy) * fx + (s * ox + c * oy) * fy) / ox
    w = (-s * fx + c * fy) / ox
    if v <= 1e-9 and dist > 1e-9:
        # the box would have to be pulled: turn in place towards the target instead (the box swings along)
        err = wrap_angle(math.atan2(dy, dx) - pose.theta)
        w_max = 2.0 * vmax / cfg.wheel_base
        return clamp_wheels(*_ws(0.0, math.copysign(min(w_max, 0.8 * abs(err) / cfg.dt), err), cfg.wheel_base), vmax)
    vl, vr = clamp_wheels(*_ws(v, w, cfg.wheel_base), vmax)
    return vl, vr


def _ws(v: float, w: float, wheel_base: float) -> tuple[float, float]:
    return v - w * wheel_base / 2.0, v + w * wheel_base / 2.0


# --- acting ------------------------------------------------------------------------------------------------
def act(world: World, name: str, task: Task, cfg: ControlConfig) -> tuple[World, str]:
    """Grab, start pushing, drop or release at the end of a task.  Returns (world, event) where event is
    ``grab``, ``push``, ``drop``, ``stack``, ``release`` or ``fail:<why>`` (world unchanged on failure)."""
    robot = world.robot(name)
    if task.kind == "fetch":
        box = world.box(task.box)
        if not world.takeable(box):
            return world, "fail:box no longer available"
        h = contact_half(world, box)
        dist = math.hypot(box.x - robot.x, box.y - robot.y)
        if box.size in GRABBABLE:
            if _gap(robot, Square(box.x, box.y, h)) > cfg.gap + 1.0:
                return world, "fail:not at the box"
            nb = replace(box, x=robot.x, y=robot.y, on=None, held_by=name)
            world = world.with_box(nb).with_robot(replace(robot, holding=box.name, grip="grab", offset=None))
            return world, "grab"
        if abs(dist - push_distance(h, robot.radius, cfg.gap)) > 1.5:
            return world, "fail:not at the box"
        c, s = math.cos(robot.pose.theta), math.sin(robot.pose.theta)
        dx, dy = box.x - robot.x, box.y - robot.y
        offset = (c * dx + s * dy, -s * dx + c * dy)
        # keep the box exactly where it is; the offset makes it follow the robot rigidly from now on
        world = world.with_robot(replace(robot, holding=box.name, grip="push", offset=offset))
        world = world.with_box(replace(box, held_by=name))
        # re-derive the box position through the offset so the invariant holds bit-for-bit
        bx, by = pushed_box_position(robot.pose, offset)
        world = world.with_box(replace(world.box(box.name), x=bx, y=by))
        return world, "push"
    # deliver
    assert robot.holding == task.box
    box = world.box(task.box)
    if robot.grip == "push":
        if not world.store.contains_square(box.footprint):
            return world, "fail:pushed box not inside the store"
        world = world.with_box(replace(box, held_by=None)).with_robot(replace(robot, holding=None, grip=None, offset=None))
        return world, "release"
    assert task.spot is not None
    sx, sy = task.spot
    placed = replace(box, x=sx, y=sy, held_by=None, on=task.stack_on)
    if task.stack_on is not None:
        lower = world.box(task.stack_on)
        if not (world.delivered(lower) and lower.on is None and world.box_on(lower.name) is None and (lower.x, lower.y) == (sx, sy)):
            return world, "fail:stack spot taken"
    elif not _square_free(world, placed.footprint, frozenset({box.name})):  # the robot itself included
        return world, "fail:drop spot taken"
    world = world.with_box(placed).with_robot(replace(robot, holding=None, grip=None, offset=None))
    return world, "stack" if task.stack_on else "drop"


def _gap(robot: Robot, sq: Square) -> float:
    return point_square_distance(robot.x, robot.y, sq) - robot.radius
