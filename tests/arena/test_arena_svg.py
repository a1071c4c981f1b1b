"""The arena SVG (arena/svg.py): a legend, every box and start position named, stacks visible, same bytes
for the same input."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import replace

from click.testing import CliRunner

from delp.arena.scenario import load
from delp.arena.svg import STACK_SHIFT, render_svg
from delp.arena.world import SIZES
from delp.cli.main import cli

NS = "{http://www.w3.org/2000/svg}"


def texts(root, cls: str | None = None) -> list[str]:
    return [t.text or "" for t in root.iter(f"{NS}text")
            if cls is None or cls in (t.get("class") or "").split()]


def legend_texts(root) -> list[str]:
    legend = root.find(f".//{NS}g[@id='legend']")
    assert legend is not None, "no legend"
    return [t.text or "" for t in legend.iter(f"{NS}text")]


def rect_of(root, group: str, title_start: str):
    g = root.find(f".//{NS}g[@id='{group}']")
    for r in g.iter(f"{NS}rect"):
        t = r.find(f"{NS}title")
        if t is not None and t.text.startswith(title_start):
            return r
    raise AssertionError(f"no rect {title_start!r} in {group}")


def moved(world, **places):
    """``world`` with boxes moved: name=(x, y, on)."""
    for name, (x, y, on) in places.items():
        world = world.with_box(replace(world.box(name), x=x, y=y, on=on))
    return world


def test_one_world_has_a_legend_and_every_box_named():
    w = load("fig1c").world
    root = ET.fromstring(render_svg(w, title="fig1c"))
    legend = " ".join(legend_texts(root))
    for s in SIZES:
        assert s in legend
    for word in ("khep1", "khep2", "store", "stack", "heading", "cell"):
        assert word in legend
    assert "at the start" not in legend and "path" not in legend  # nothing of a run is drawn
    assert sorted(texts(root, "box-label")) == sorted(b.name for b in w.boxes)
    assert sorted(texts(root, "robot-label")) == ["khep1", "khep2"]


def test_a_stack_is_drawn_shifted_and_captioned():
    w = load("fig1a").world  # box1 (small) on box4 (big)
    root = ET.fromstring(render_svg(w))
    assert texts(root, "stack-label") == ["box1 on box4"]
    assert "box1" in texts(root, "box-label") and "box4" not in texts(root, "box-label")  # named by the caption
    top, base = rect_of(root, "boxes", "box1 (small)"), rect_of(root, "boxes", "box4 (big)")
    # the top box's centre is STACK_SHIFT right of and above the base's centre
    cx = lambda r: float(r.get("x")) + float(r.get("width")) / 2  # noqa: E731
    cy = lambda r: float(r.get("y")) + float(r.get("height")) / 2  # noqa: E731
    assert (cx(top) - cx(base), cy(top) - cy(base)) == (STACK_SHIFT, -STACK_SHIFT)


def test_same_size_stack_keeps_both_boxes_visible():
    w = load("fig1c").world
    w = moved(w, box2=(20.0, 60.0, "box1"))  # small on small: the same footprint
    root = ET.fromstring(render_svg(w))
    top, base = rect_of(root, "boxes", "box2"), rect_of(root, "boxes", "box1")
    assert (top.get("x"), top.get("y")) != (base.get("x"), base.get("y"))
    assert "box2 on box1" in texts(root, "stack-label")


def test_a_run_names_every_start_position_that_moved():
    sc = load("fig1a")
    end = moved(sc.world, box1=(85.0, 85.0, None), box3=(90.0, 80.0, None))
    root = ET.fromstring(render_svg(sc.world, end, {"khep1": [(40.0, 60.0), (80.0, 80.0)]}, "t"))
    legend = " ".join(legend_texts(root))
    assert "box at the start" in legend and "robot at the start" in legend and "path of a robot" in legend
    # box1 started on box4 (which stayed): the start caption says so; box3 moved alone: its name
    assert sorted(texts(root, "start-label")) == ["box1 on box4", "box3"]
    assert sorted(texts(root, "box-label")) == ["box1", "box3", "box4"]
    starts = root.find(f".//{NS}g[@id='start-boxes']")
    assert sorted(r.find(f"{NS}title").text for r in starts.iter(f"{NS}rect")) == [
        "box1 (small) at the start, on box4", "box3 (medium) at the start"]
    assert texts(root, "stack-label") == ["box1 on box4"]  # the start caption; nothing is stacked at the end
    # the robot did not move here: its start is not labelled twice
    assert texts(root, "robot-label") == ["khep1"]


def test_robot_start_is_labelled_when_it_moved():
    sc = load("fig1c")
    r = sc.world.robot("khep2")
    end = sc.world.with_robot(replace(r, pose=replace(r.pose, x=80.0, y=40.0)))
    root = ET.fromstring(render_svg(sc.world, end, {}, ""))
    assert texts(root, "start-label") == ["khep2"]


def test_svg_is_deterministic_and_escapes_the_title():
    sc = load("fig1c")
    a = render_svg(sc.world, sc.world, {"khep1": [(40.0, 60.0), (41.0, 61.0)]}, "a < b & c")
    b = render_svg(sc.world, sc.world, {"khep1": [(40.0, 60.0), (41.0, 61.0)]}, "a < b & c")
    assert a == b
    assert ET.fromstring(a).find(f"{NS}title").text == "a < b & c"


def test_arena_show_writes_an_svg_and_simulate_draws_the_legend(tmp_path):
    svg = tmp_path / "fig1a.svg"
    r = CliRunner().invoke(cli, ["arena", "show", "fig1a", "--svg", str(svg)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    assert "S/M stacked on a box" in r.output and "1 khep1" in r.output  # the terminal map's key
    root = ET.parse(svg).getroot()
    assert "box1 on box4" in texts(root, "stack-label") and legend_texts(root)
    again = CliRunner().invoke(cli, ["arena", "show", "fig1a", "--svg", str(svg)], catch_exceptions=False)
    assert again.exit_code == 2 and "--force" in again.output
    run = tmp_path / "run.svg"
    r = CliRunner().invoke(cli, ["simulate", "fig1c", "--svg", str(run)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    root = ET.parse(run).getroot()
    assert {"box1", "box2", "box3", "box4"} <= set(texts(root, "start-label")) | set(texts(root, "stack-label"))
    assert "path of a robot" in legend_texts(root)
