"""arena/control.py: the store's slots and drop spots, motion that never interpenetrates, grabbing,
pushing and delivering.  The expectations come from the arena's rules (docs/arena.md): a 30 x 30 store
of 10 x 10 cells in the top-right corner, small and medium boxes grabbed and stacked (never on a smaller
box), big boxes pushed and always on the floor."""

from __future__ import annotations

import math
from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from delp.arena.control import ControlConfig, Task, act, move, store_slots, store_spots
from delp.arena.geometry import Square, point_square_distance
from delp.arena.kinematics import Pose
from delp.arena.world import Box, Robot, World, make_store, violations

CFG = ControlConfig()


def world(*things) -> World:
    return World(100.0, make_store(), tuple(t for t in things if isinstance(t, Robot)), tuple(t for t in things if isinstance(t, Box)))


def test_the_store_has_nine_slots_one_per_cell_deepest_first():
    slots = store_slots(world(Robot("khep1", Pose(20, 20, 0))))
    # the 30 x 30 store at (70, 70)-(100, 100) holds 3 x 3 cells of 10 cm: their centres
    assert sorted(slots) == sorted((70 + 10 * i + 5.0, 70 + 10 * j + 5.0) for i in range(3) for j in range(3))
    assert slots[0] == (95.0, 95.0)  # the cell in the store's outer corner comes first
    d = [math.hypot(100 - x, 100 - y) for x, y in slots]
    assert d == sorted(d)  # then ever closer to the arena


def test_a_grabbed_box_is_stacked_on_a_delivered_box_first_never_on_a_smaller_one():
    r = Robot("khep1", Pose(20, 20, 0))
    medium_in_store = Box("m1", "medium", 95.0, 95.0)
    small_in_store = Box("s1", "small", 85.0, 95.0)
    small = Box("s2", "small", 20, 40)
    medium = Box("m2", "medium", 40, 20)
    w = world(r, medium_in_store, small_in_store, small, medium)
    spots = store_spots(w, small, frozenset({"khep1", "s2"}))
    # a small box may go on either delivered box (neither is smaller), the deeper one first
    assert spots[:2] == [((95.0, 95.0), "m1"), ((85.0, 95.0), "s1")]
    spots = store_spots(w, medium, frozenset({"khep1", "m2"}))
    # a medium box may not go on the small one
    assert [on for _, on in spots if on is not None] == ["m1"]


def test_a_big_box_only_goes_on_the_floor():
    r = Robot("khep1", Pose(20, 20, 0))
    big = Box("b1", "big", 40, 40)
    w = world(r, Box("m1", "medium", 95.0, 95.0), big)
    spots = store_spots(w, big, frozenset({"khep1", "b1"}))
    assert spots and all(on is None for _, on in spots)
    assert (95.0, 95.0) not in [p for p, _ in spots]  # that slot is taken by m1


@settings(max_examples=150, deadline=None)
@given(
    x=st.floats(10, 60), y=st.floats(10, 60), theta=st.floats(-math.pi, math.pi),
    vl=st.floats(-30, 30), vr=st.floats(-30, 30), steps=st.integers(1, 40),
)
def test_motion_never_lets_anything_interpenetrate(x, y, theta, vl, vr, steps):
    # a robot driven with any wheel speeds among boxes either moves or is stopped: the world stays valid
    w = world(Robot("khep1", Pose(x, y, theta)), Box("b1", "big", 35, 35), Box("b2", "small", 50, 20), Box("b3", "medium", 20, 55))
    if violations(w):
        return  # the start itself overlaps a box
    for _ in range(steps):
        w, travelled, blocked = move(w, "khep1", vl, vr, CFG)
        assert violations(w) == []
        assert travelled <= CFG.vmax * CFG.dt + 1e-9  # no faster than the wheels allow
        assert not (blocked and travelled > 0)


def test_grabbing_lifts_the_box_with_the_robot_and_dropping_puts_it_on_its_spot():
    box = Box("s1", "small", 30, 20)
    # the robot stands `gap` away from the box's side, facing it
    r = Robot("khep1", Pose(30 - box.half - Robot("x", Pose(0, 0, 0)).radius - CFG.gap, 20, 0))
    w = world(r, box)
    assert point_square_distance(r.x, r.y, Square(30, 20, box.half)) - r.radius == CFG.gap
    w, event = act(w, "khep1", Task("fetch", "s1", (r.x, r.y), (30, 20), ()), CFG)
    assert event == "grab"
    assert w.robot("khep1").holding == "s1" and w.is_lifted(w.box("s1"))
    assert (w.box("s1").x, w.box("s1").y) == (r.x, r.y)  # carried at the robot's centre
    # carried to the store, it is dropped on the spot the task names
    w = w.with_robot(replace(w.robot("khep1"), pose=Pose(85, 85, 0))).with_box(replace(w.box("s1"), x=85, y=85))
    w, event = act(w, "khep1", Task("deliver", "s1", (85, 85), (95, 95), (), spot=(95.0, 95.0)), CFG)
    assert event == "drop"
    assert w.delivered(w.box("s1")) and w.robot("khep1").holding is None
    assert violations(w) == []


def test_a_grab_too_far_from_the_box_fails_and_changes_nothing():
    box = Box("s1", "small", 30, 20)
    r = Robot("khep1", Pose(15, 20, 0))
    w = world(r, box)
    after, event = act(w, "khep1", Task("fetch", "s1", (r.x, r.y), (30, 20), ()), CFG)
    assert event == "fail:not at the box" and after == w


def test_a_delivered_box_is_no_longer_takeable():
    w = world(Robot("khep1", Pose(20, 20, 0)), Box("s1", "small", 95, 95))
    after, event = act(w, "khep1", Task("fetch", "s1", (20, 20), (95, 95), ()), CFG)
    assert event == "fail:box no longer available" and after == w
