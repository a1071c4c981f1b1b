"""The simulation loop, callable as a function: ``run(scenario, config) -> RunResult``.

Each step (``dt`` seconds):
1. idle robots that are due take a camera frame and decide (in name order; the decision is assigned at once,
   so a later robot in the same step sees nothing of it - there is no communication - except through
   modelling); a decision for a box another robot is already heading for counts as a *conflict*;
2. every robot (name order) advances its task: plan, drive with the exact kinematics, grab/push/drop;
3. the run ends when every box is delivered (``complete``), when ``max_steps`` is reached (``step-bound``) or
   when nothing has moved or been decided for ``stall_steps`` steps (``stalled``).

Same scenario and config give the same run, byte for byte, except the wall-clock ``reasoning_seconds``.
"""

from __future__ import annotations

import math
import random
from dataclasses import asdict, dataclass, field, replace
from typing import Callable

from .control import ControlConfig, Task, act, move, plan_deliver, plan_fetch, plan_park, store_spots, wheel_command
from .decide import Decider, Decision, Policy
from .errors import ArenaError
from .perception import Perception, perceive
from .scenario import Scenario
from .world import SIZES, World, check, violations


@dataclass(frozen=True, slots=True)
class SimConfig:
    modelling_level: int = 0
    levels: tuple[tuple[str, int], ...] = ()  # per-robot overrides of modelling_level
    occlusion: float = 0.0
    seed: int = 0  # seeds the occlusion draws
    max_steps: int = 20000
    decide_interval: int = 10  # steps between two decisions of an idle robot
    stall_steps: int = 600
    cooldown_steps: int = 300  # after two failed attempts on a box, a robot leaves it alone this long
    policy: Policy = Policy()
    criterion: str = "specificity"
    rules_dir: str | None = None
    max_tree_nodes: int = 50_000  # engine budget per query (count, not time: runs stay deterministic)
    servers: tuple[str, ...] = ()  # decide through `delp serve` (arena.remote) instead of in this process
    control: ControlConfig = ControlConfig()
    check_invariants: bool = False  # verify world invariants after every step (tests)
    trajectory_step: float = 1.0  # cm between two recorded trajectory points

    def level_of(self, robot: str) -> int:
        return dict(self.levels).get(robot, self.modelling_level)


@dataclass(frozen=True, slots=True)
class DecisionRecord:
    index: int  # 1-based, in order of decisions in the run
    step: int
    time: float
    decision: Decision
    conflict_with: str | None  # robot already heading for the chosen box


@dataclass(frozen=True, slots=True)
class Event:
    step: int
    robot: str
    kind: str  # decide, grab, push, drop, stack, release, abort, fail
    box: str | None
    detail: str = ""


@dataclass
class RobotStats:
    distance: float = 0.0
    decisions: int = 0
    delivered: int = 0
    aborted: int = 0


@dataclass
class RunResult:
    scenario: str
    outcome: str  # complete | step-bound | stalled
    steps: int
    sim_time: float
    initial: World
    final: World
    decisions: list[DecisionRecord]
    events: list[Event]
    robots: dict[str, RobotStats]
    trajectories: dict[str, list[tuple[float, float]]]
    conflicts: int
    engine_calls: int
    reasoning_seconds: float
    config: SimConfig
    notes: list[str] = field(default_factory=list)

    # --- summaries --------------------------------------------------------------------------------
    def delivered_by_size(self) -> dict[str, int]:
        out = {s: 0 for s in SIZES}
        for b in self.final.boxes:
            if self.final.delivered(b):
                out[b.size] += 1
        return out

    def totals_by_size(self) -> dict[str, int]:
        out = {s: 0 for s in SIZES}
        for b in self.initial.boxes:
            out[b.size] += 1
        return out

    def boxes_left(self) -> list[str]:
        return [b.name for b in self.final.boxes if not self.final.delivered(b)]

    def to_dict(self, timing: bool = True) -> dict:
        """Everything as plain JSON-able data; ``timing=False`` leaves out the wall-clock fields."""
        d = {
            "scenario": self.scenario,
            "outcome": self.outcome,
            "steps": self.steps,
            "sim_time": round(self.sim_time, 6),
            "max_steps": self.config.max_steps,
            "modelling_level": self.config.modelling_level,
            "levels": dict(self.config.levels),
            "occlusion": self.config.occlusion,
            "policy": self.config.policy.describe(),
            "delivered": self.delivered_by_size(),
            "boxes": self.totals_by_size(),
            "boxes_left": self.boxes_left(),
            "conflicts": self.conflicts,
            "decisions_total": len(self.decisions),
            "engine_calls": self.engine_calls,
            "robots": {
                n: {"distance": round(s.distance, 6), "decisions": s.decisions, "delivered": s.delivered, "aborted": s.aborted}
                for n, s in sorted(self.robots.items())
            },
            "decisions": [
                {"index": r.index, "step": r.step, "time": round(r.time, 6), "conflict_with": r.conflict_with,
                 **{k: v for k, v in r.decision.as_dict().items() if timing or k != "reasoning_seconds"}}
                for r in self.decisions
            ],
            "events": [asdict(e) for e in self.events],
            "final": {
                "robots": {r.name: [round(r.x, 6), round(r.y, 6), round(r.pose.theta % (2 * math.pi), 6)] for r in self.final.robots},
                "boxes": {b.name: {"x": round(b.x, 6), "y": round(b.y, 6), "on": b.on, "delivered": self.final.delivered(b)}
                          for b in self.final.boxes},
            },
        }
        d["notes"] = list(self.notes)
        if timing:
            d["reasoning_seconds"] = self.reasoning_seconds
        return d


def run(
    scenario: Scenario,
    config: SimConfig = SimConfig(),
    *,
    decider: Decider | None = None,
    on_decision: Callable[[DecisionRecord], None] | None = None,
) -> RunResult:
    """Simulate ``scenario`` until every box is delivered, the step bound, or a stall."""
    world = check(scenario.world, scenario.source)
    cfg = config.control
    if config.max_steps < 0:
        raise ArenaError(f"must be >= 0, got {config.max_steps}", "--max-steps")
    for _, lv in config.levels + (("", config.modelling_level),):
        if lv < 0:
            raise ArenaError(f"modelling level must be >= 0, got {lv}", "--modelling-level")
    need_modelling = any(config.level_of(r.name) > 0 for r in world.robots)
    if decider is None:
        decider = Decider.from_rules(config.rules_dir, policy=config.policy, criterion=config.criterion,
                                     need_modelling=need_modelling, max_tree_nodes=config.max_tree_nodes,
                                     servers=config.servers)
    rng = random.Random(config.seed)
    names = sorted(r.name for r in world.robots)
    tasks: dict[str, Task | None] = {n: None for n in names}
    next_decide = {n: 0 for n in names}
    last_frame: dict[str, tuple] = {}
    hold_retry = {n: 0 for n in names}
    failures: dict[tuple[str, str], int] = {}  # (robot, box) -> failed attempts
    cooldown: dict[tuple[str, str], int] = {}  # (robot, box) -> step until which the robot leaves the box alone

    def failed(robot: str, box: str) -> None:
        k = failures.get((robot, box), 0) + 1
        failures[(robot, box)] = k
        if k >= 2:  # twice: let the others try it, or come back later
            cooldown[(robot, box)] = step + config.cooldown_steps
            failures[(robot, box)] = 0
    stats = {n: RobotStats() for n in names}
    traj = {n: [(world.robot(n).x, world.robot(n).y)] for n in names}
    decisions: list[DecisionRecord] = []
    events: list[Event] = []
    conflicts = 0
    reasoning = 0.0
    last_progress = 0
    outcome = "step-bound"
    step = 0
    initial = world
    while True:
        if not world.pending():
            outcome = "complete"
            break
        if step >= config.max_steps:
            outcome = "step-bound"
            break
        if step - last_progress >= config.stall_steps:
            outcome = "stalled"
            break
        # 1. decisions
        due = [n for n in names if tasks[n] is None and world.robot(n).holding is None and step >= next_decide[n]]
        if due:
            frame: Perception = perceive(world, scenario.thresholds, occlusion=config.occlusion, rng=rng)
            available = frozenset(b.name for b in world.boxes if world.takeable(b))
            for n in due:
                level = config.level_of(n)
                mine = frozenset(b for b in available if cooldown.get((n, b), -1) < step)
                key = (frame.facts, level, mine)
                if last_frame.get(n) == key:
                    next_decide[n] = step + config.decide_interval
                    tasks[n] = plan_park(world, world.robot(n), cfg)  # wait out of everybody's way
                    continue
                dec = decider.decide(frame, n, level, mine)
                reasoning += dec.seconds
                conflict = None
                if dec.chosen is not None:
                    for m in names:
                        t = tasks[m]
                        if m != n and t is not None and t.kind == "fetch" and t.box == dec.chosen:
                            conflict = m
                            conflicts += 1
                            break
                rec = DecisionRecord(len(decisions) + 1, step, step * cfg.dt, dec, conflict)
                decisions.append(rec)
                stats[n].decisions += 1
                events.append(Event(step, n, "decide", dec.chosen, dec.reason))
                if on_decision is not None:
                    on_decision(rec)
                next_decide[n] = step + config.decide_interval
                if dec.chosen is None:
                    last_frame[n] = key
                    tasks[n] = plan_park(world, world.robot(n), cfg)  # wait out of everybody's way
                    continue
                last_frame.pop(n, None)
                task = plan_fetch(world, world.robot(n), world.box(dec.chosen), cfg)
                if task is None:
                    events.append(Event(step, n, "fail", dec.chosen, "no path to the box"))
                    failed(n, dec.chosen)
                    continue
                tasks[n] = task
                last_progress = step
        # 2. motion and actions
        for n in names:
            robot = world.robot(n)
            task = tasks[n]
            if task is None and robot.holding is not None:
                if step < hold_retry[n]:
                    continue
                task = plan_deliver(world, robot, cfg)
                if task is None:
                    events.append(Event(step, n, "fail", robot.holding, "no reachable place in the store"))
                    hold_retry[n] = step + config.decide_interval
                    continue
                tasks[n] = task
            if task is None:
                continue
            if task.kind == "fetch" and not world.takeable(world.box(task.box)):
                events.append(Event(step, n, "abort", task.box, "taken by another robot"))
                stats[n].aborted += 1
                tasks[n] = None
                next_decide[n] = step + 1
                continue
            box_xy = None
            if robot.grip == "push" and robot.holding is not None:
                hb = world.box(robot.holding)
                box_xy = (hb.x, hb.y)
            task, (vl, vr), ready = wheel_command(robot, task, cfg, box_xy)
            if ready and task.kind == "leave":
                tasks[n] = None
                continue
            if ready:
                world2, ev = act(world, n, task, cfg)
                if ev.startswith("fail:"):
                    events.append(Event(step, n, "fail", task.box, ev[5:]))
                    tasks[n] = _replan(world, n, task, cfg)
                    if tasks[n] is None:
                        events.append(Event(step, n, "abort", task.box, ev[5:]))
                        stats[n].aborted += 1
                        next_decide[n] = step + 1
                    continue
                world = world2
                events.append(Event(step, n, ev, task.box))
                last_progress = step
                tasks[n] = None
                if ev in ("drop", "stack", "release"):
                    stats[n].delivered += 1
                    next_decide[n] = step + 1
                continue
            before = world.robot(n).pose
            world, dist, blocked = move(world, n, vl, vr, cfg)
            still = world.robot(n).pose == before
            if dist > 0.0 and task.blocked:
                task = replace(task, blocked=0.0)
            if dist > 0 or (vl, vr) != (0.0, 0.0) and not blocked:
                last_progress = step
            stats[n].distance += dist
            if dist > 0:
                p = traj[n][-1]
                r = world.robot(n)
                if math.hypot(r.x - p[0], r.y - p[1]) >= config.trajectory_step:
                    traj[n].append((r.x, r.y))
            if dist == 0.0:  # blocked, or turning on the spot (allowed, but not forever)
                task = replace(task, blocked=task.blocked + (1.0 if blocked or still else 0.4))
                if task.blocked >= cfg.stuck_limit:
                    new = _replan(world, n, task, cfg)
                    if new is None:
                        events.append(Event(step, n, "abort", task.box, "stuck"))
                        stats[n].aborted += 1
                        if task.kind == "fetch" or world.robot(n).grip == "push":
                            failed(n, task.box)
                        next_decide[n] = step + 1
                        if world.robot(n).holding is not None and world.robot(n).grip == "push":
                            world = _let_go(world, n)  # counts as delivered if the box is in the store
                    task = new
            tasks[n] = task
        step += 1
        if config.check_invariants:
            problems = violations(world)
            if problems:
                raise AssertionError(f"step {step}: " + "; ".join(problems))
    for n in names:
        r = world.robot(n)
        if traj[n][-1] != (r.x, r.y):
            traj[n].append((r.x, r.y))
    notes = []
    for b in world.pending():
        holder = b.held_by or "khep?"
        last = [e for e in events if e.box == b.name and e.kind != "decide"][-1:]
        if not store_spots(world, b, frozenset({holder, b.name})):
            notes.append(f"no place left in the store for {b.name} ({b.size})")
        elif last and last[0].detail == "no reachable place in the store":
            notes.append(f"{b.held_by} could not reach any free place in the store for {b.name} ({b.size}); the store is (nearly) full")
    budget = sorted({b for r in decisions for b, s in r.decision.answers if s == "BUDGET"})
    if budget:
        notes.append(f"engine budget exhausted on some queries (counted as not warranted) for: {', '.join(budget)}")
    return RunResult(scenario.name, outcome, step, step * cfg.dt, initial, world, decisions, events, stats, traj,
                     conflicts, getattr(decider, "engine_calls", 0), reasoning, config, notes)


def _replan(world: World, name: str, task: Task, cfg: ControlConfig) -> Task | None:
    if task.replans >= cfg.max_replans:
        return None
    robot = world.robot(name)
    if task.kind == "leave":
        return None
    if task.kind == "fetch":
        box = world.box(task.box)
        if not world.takeable(box):
            return None
        new = plan_fetch(world, robot, box, cfg)
    else:
        new = plan_deliver(world, robot, cfg)
    if new is None:
        return None
    return replace(new, replans=task.replans + 1)


def _let_go(world: World, name: str) -> World:
    """A stuck pushing robot leaves its big box where it is (the box becomes takeable again)."""
    robot = world.robot(name)
    box = world.box(robot.holding) if robot.holding else None
    if box is None:
        return world
    return world.with_box(replace(box, held_by=None)).with_robot(replace(robot, holding=None, grip=None, offset=None))
