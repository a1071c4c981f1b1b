"""A hand-written SVG picture of an arena or of a run: cells, store, boxes, robots, paths, and a legend.

`render_svg(initial, final, trajectories, title)` draws a run (``delp simulate --svg``): where every box
and robot started (dashed outlines, each labelled with its name), the robots' paths, and where everything
ended (filled).  `render_svg(world)` (no ``final``) draws one state (``delp arena show --svg``).

Every box carries its name.  A stacked box is drawn offset up and to the right of the box below it, so
that both stay visible, and the pair is captioned ``box1 on box4``.  A legend to the right of the arena
explains each mark.  The text is a deterministic function of the arguments (no clock, no randomness, no
dictionary-order surprises): the same run gives the same bytes.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import escape

from .world import BOX_SIDE, SIZES, Box, World

SCALE = 6.0  # pixels per cm
PAD = 30.0
LEGEND_GAP = 24.0  # between the arena and the legend
LEGEND_W = 210.0
TITLE_H = 20.0
STACK_SHIFT = 4.0  # pixels: a stacked box is drawn this far right and up of the box below
ROBOT_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2")
BOX_COLOURS = {"small": "#f2c14e", "medium": "#f78154", "big": "#8d6a9f"}
START_TEXT = "#555555"
STORE_STROKE = "#2e7d32"
FONT = 'font-family="sans-serif"'
HALO = 'stroke="white" stroke-width="2.5" stroke-linejoin="round" paint-order="stroke"'  # text readable on anything


def _f(v: float) -> str:
    s = f"{v:.2f}"
    s = s.rstrip("0").rstrip(".") if "." in s else s
    return "0" if s == "-0" else s


def _stacks(world: World) -> dict[str, str]:
    """Base box name -> name of the box on it."""
    return {b.on: b.name for b in world.boxes if b.on is not None}


def render_svg(initial: World, final: World | None = None,
               trajectories: dict[str, list[tuple[float, float]]] | None = None, title: str = "") -> str:
    """The picture of a run from ``initial`` to ``final`` (with the robots' ``trajectories``), or, with
    no ``final``, of the one world ``initial``."""
    run = final is not None
    end = final if final is not None else initial
    size = initial.size
    side = size * SCALE
    legend_x = PAD + side + LEGEND_GAP
    names = [r.name for r in initial.robots]
    colour = {n: ROBOT_COLOURS[i % len(ROBOT_COLOURS)] for i, n in enumerate(names)}
    legend, legend_h = _legend(legend_x, PAD, initial, colour, run, bool(trajectories))
    W = legend_x + LEGEND_W + PAD / 2
    H = max(PAD + side + TITLE_H + 12, PAD + legend_h + PAD / 2)

    def X(x: float) -> float:
        return PAD + x * SCALE

    def Y(y: float) -> float:
        return PAD + (size - y) * SCALE

    out: list[str] = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_f(W)}" height="{_f(H)}" viewBox="0 0 {_f(W)} {_f(H)}">',
        f"<title>{escape(title)}</title>",
        f'<rect x="0" y="0" width="{_f(W)}" height="{_f(H)}" fill="white"/>',
        f'<rect x="{_f(X(0))}" y="{_f(Y(size))}" width="{_f(side)}" height="{_f(side)}" fill="#fafafa" stroke="black" stroke-width="2"/>',
    ]
    st = initial.store
    out.append(f'<rect x="{_f(X(st.x0))}" y="{_f(Y(st.y1))}" width="{_f((st.x1 - st.x0) * SCALE)}" '
               f'height="{_f((st.y1 - st.y0) * SCALE)}" fill="#d9f2d9" stroke="{STORE_STROKE}" stroke-width="1.5"/>')
    out.append(f'<text x="{_f(X(st.x0) + 4)}" y="{_f(Y(st.y0) - 4)}" {FONT} font-size="12" fill="{STORE_STROKE}">store</text>')
    c = initial.cell
    k = c
    while k < size - 1e-9:
        out.append(f'<line x1="{_f(X(k))}" y1="{_f(Y(0))}" x2="{_f(X(k))}" y2="{_f(Y(size))}" stroke="#dddddd" stroke-width="0.5"/>')
        out.append(f'<line x1="{_f(X(0))}" y1="{_f(Y(k))}" x2="{_f(X(size))}" y2="{_f(Y(k))}" stroke="#dddddd" stroke-width="0.5"/>')
        k += c
    labels: list[str] = []  # drawn last, over everything

    def box_rect(b: Box, style: str, tip: str) -> str:
        h = b.half
        dx, dy = (STACK_SHIFT, -STACK_SHIFT) if b.on is not None else (0.0, 0.0)
        return (f'<rect x="{_f(X(b.x - h) + dx)}" y="{_f(Y(b.y + h) + dy)}" width="{_f(2 * h * SCALE)}" '
                f'height="{_f(2 * h * SCALE)}" {style}><title>{escape(tip)}</title></rect>')

    def caption(b: Box, text: str, cls: str, fill: str, line: int = 0) -> None:
        """Below box ``b`` (the base of a stack, or a box alone), on the ``line``-th line."""
        labels.append(f'<text class="{cls}" x="{_f(X(b.x))}" y="{_f(Y(b.y - b.half) + 9 + 9 * line)}" text-anchor="middle" '
                      f'font-size="8" fill="{fill}">{escape(text)}</text>')

    # --- paths -------------------------------------------------------------------------------------------
    for n, pts in sorted((trajectories or {}).items()):
        if len(pts) >= 2:
            d = " ".join(f"{_f(X(x))},{_f(Y(y))}" for x, y in pts)
            out.append(f'<polyline class="path" points="{d}" fill="none" stroke="{colour.get(n, "#555")}" '
                       f'stroke-width="1.5" stroke-opacity="0.8"><title>path of {escape(n)}</title></polyline>')
    # --- boxes where they are (at the end of a run): filled, named; a stack offset and captioned ----------
    end_on_top = _stacks(end)
    out.append('<g id="boxes">')
    for b in sorted(end.boxes, key=lambda b: (b.on is not None, b.name)):
        notes = [f"on {b.on}"] if b.on else []
        if b.name in end_on_top:
            notes.append(f"carries {end_on_top[b.name]}")
        if b.held_by:
            notes.append(f"held by {b.held_by}")
        if end.delivered(b):
            notes.append("in the store")
        tip = f"{b.name} ({b.size})" + (": " + ", ".join(notes) if notes else "")
        out.append(box_rect(b, f'fill="{BOX_COLOURS[b.size]}" stroke="black" stroke-width="0.8"', tip))
        dx, dy = (STACK_SHIFT, -STACK_SHIFT) if b.on is not None else (0.0, 0.0)
        if b.name not in end_on_top:  # a base's own name is under its top box: the caption names both
            labels.append(f'<text class="box-label" x="{_f(X(b.x) + dx)}" y="{_f(Y(b.y) + 3 + dy)}" text-anchor="middle" '
                          f'font-size="8" fill="black">{escape(b.name)}</text>')
        if b.on is None and b.name in end_on_top:
            caption(b, f"{end_on_top[b.name]} on {b.name}", "stack-label", "black")
    out.append("</g>")
    # --- where the boxes that moved started: dashed outlines over the boxes, each named (a stack: "top
    # on base"); a box that did not move is just drawn where it is ----------------------------------------
    if run:
        moved = {b.name for b in initial.boxes if _place(b) != _place(end.box(b.name))}
        on_top = _stacks(initial)
        out.append('<g id="start-boxes">')
        for b in sorted(initial.boxes, key=lambda b: (b.on is not None, b.name)):
            if b.name in moved:
                what = f"{b.name} ({b.size}) at the start" + (f", on {b.on}" if b.on else "")
                out.append(box_rect(b, f'fill="none" stroke="{BOX_COLOURS[b.size]}" stroke-width="1.2" stroke-dasharray="3,2"', what))
            if b.on is not None:
                continue
            top = on_top.get(b.name)
            line = 1 if b.name not in moved and b.name in end_on_top else 0  # under the stack's own caption
            if top is None and b.name in moved:
                caption(b, b.name, "start-label", START_TEXT)
            elif top is not None and {b.name, top} & moved:
                caption(b, f"{top} on {b.name}", "start-label stack-label", START_TEXT, line)
        out.append("</g>")
    # --- robots: where they started (dashed, named) and where they are --------------------------------------
    if run:
        out.append('<g id="start-robots">')
        for r0 in initial.robots:
            out.append(f'<circle cx="{_f(X(r0.x))}" cy="{_f(Y(r0.y))}" r="{_f(r0.radius * SCALE)}" fill="none" '
                       f'stroke="{colour[r0.name]}" stroke-width="1" stroke-dasharray="2,2"><title>{escape(r0.name)} at the start</title></circle>')
            r1 = end.robot(r0.name)
            if (_f(r1.x), _f(r1.y)) != (_f(r0.x), _f(r0.y)):
                labels.append(f'<text class="start-label" x="{_f(X(r0.x))}" y="{_f(Y(r0.y) + r0.radius * SCALE + 10)}" '
                              f'text-anchor="middle" font-size="9" fill="{colour[r0.name]}">{escape(r0.name)}</text>')
        out.append("</g>")
    out.append('<g id="robots">')
    for r in end.robots:
        cx, cy = X(r.x), Y(r.y)
        hx, hy = X(r.x + r.radius * math.cos(r.pose.theta)), Y(r.y + r.radius * math.sin(r.pose.theta))
        tip = r.name + (f": {r.grip}s {r.holding}" if r.holding else "")
        out.append(f'<circle cx="{_f(cx)}" cy="{_f(cy)}" r="{_f(r.radius * SCALE)}" fill="{colour[r.name]}" fill-opacity="0.85" '
                   f'stroke="black" stroke-width="0.8"><title>{escape(tip)}</title></circle>')
        out.append(f'<line x1="{_f(cx)}" y1="{_f(cy)}" x2="{_f(hx)}" y2="{_f(hy)}" stroke="white" stroke-width="2"/>')
        labels.append(f'<text class="robot-label" x="{_f(cx)}" y="{_f(cy - r.radius * SCALE - 3)}" text-anchor="middle" '
                      f'font-size="10" fill="black">{escape(r.name)}</text>')
    out.append("</g>")
    out.append(f'<g id="labels" {FONT} {HALO}>')
    out.extend(labels)
    out.append("</g>")
    out.extend(legend)
    if title:
        out.append(f'<text class="title" x="{_f(PAD)}" y="{_f(PAD + side + TITLE_H)}" {FONT} font-size="12">{escape(title)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _place(b: Box) -> tuple[str, str, str | None]:
    return (_f(b.x), _f(b.y), b.on)


def _legend(x0: float, y0: float, world: World, colour: dict[str, str], run: bool, paths: bool) -> tuple[list[str], float]:
    """The legend's elements (a group with id ``legend``) at (x0, y0), and its height in pixels.  Boxes
    are drawn to the arena's scale; robots smaller."""
    out = [f'<g id="legend" {FONT} font-size="11">']
    y = y0  # top of the next row
    icon_x = x0 + 14  # centre of the icons' column
    text_x = x0 + 46
    rr = 8.0

    def heading(text: str) -> None:
        nonlocal y
        out.append(f'<text class="legend-heading" x="{_f(x0)}" y="{_f(y + 11)}" font-size="12" font-weight="bold">{escape(text)}</text>')
        y += 18

    def row(height: float, label: str, *icon: str, note: str = "") -> None:
        nonlocal y
        out.extend(icon)
        mid = y + height / 2 + 4 - (5 if note else 0)
        out.append(f'<text class="legend-entry" x="{_f(text_x)}" y="{_f(mid)}">{escape(label)}</text>')
        if note:
            out.append(f'<text class="legend-note" x="{_f(text_x)}" y="{_f(mid + 11)}" font-size="9" fill="{START_TEXT}">{escape(note)}</text>')
        y += max(height, 22 if note else 0) + 6

    heading("Robots")
    for i, n in enumerate(colour):  # one row per robot, in its colour (its circles, its path)
        cy = y + rr
        row(2 * rr, n,
            f'<circle cx="{_f(icon_x)}" cy="{_f(cy)}" r="{_f(rr)}" fill="{colour[n]}" fill-opacity="0.85" stroke="black" stroke-width="0.8"/>',
            f'<line x1="{_f(icon_x)}" y1="{_f(cy)}" x2="{_f(icon_x + rr)}" y2="{_f(cy)}" stroke="white" stroke-width="2"/>',
            note="white line: heading" if i == 0 else "")
    if run:
        row(2 * rr, "robot at the start",
            f'<circle cx="{_f(icon_x)}" cy="{_f(y + rr)}" r="{_f(rr)}" fill="none" stroke="#555555" stroke-width="1" stroke-dasharray="2,2"/>')
    if paths:
        row(10, "path of a robot",
            f'<polyline points="{_f(icon_x - 12)},{_f(y + 8)} {_f(icon_x - 3)},{_f(y + 2)} {_f(icon_x + 12)},{_f(y + 6)}" '
            'fill="none" stroke="#555555" stroke-width="1.5"/>', note="in the robot's colour")
    y += 4
    heading("Boxes")
    for s in SIZES:
        w = BOX_SIDE[s] * SCALE
        row(w, f"{s} ({BOX_SIDE[s]:g} cm)",
            f'<rect x="{_f(icon_x - w / 2)}" y="{_f(y)}" width="{_f(w)}" height="{_f(w)}" fill="{BOX_COLOURS[s]}" stroke="black" stroke-width="0.8"/>')
    if run:
        w = BOX_SIDE["medium"] * SCALE
        row(w, "box at the start",
            f'<rect x="{_f(icon_x - w / 2)}" y="{_f(y)}" width="{_f(w)}" height="{_f(w)}" fill="none" stroke="{BOX_COLOURS["medium"]}" '
            'stroke-width="1.2" stroke-dasharray="3,2"/>', note="dashed, in its size's colour")
    wb, wt = BOX_SIDE["big"] * SCALE, BOX_SIDE["small"] * SCALE
    top_x, top_y = icon_x - wt / 2 + STACK_SHIFT, y + wb / 2 - wt / 2 - STACK_SHIFT
    row(wb, "A on B: a stack",
        f'<rect x="{_f(icon_x - wb / 2)}" y="{_f(y)}" width="{_f(wb)}" height="{_f(wb)}" fill="{BOX_COLOURS["big"]}" stroke="black" stroke-width="0.8"/>',
        f'<rect x="{_f(top_x)}" y="{_f(top_y)}" width="{_f(wt)}" height="{_f(wt)}" fill="{BOX_COLOURS["small"]}" stroke="black" stroke-width="0.8"/>',
        note="A drawn shifted up and right")
    y += 4
    heading("Arena")
    row(16, "store (deliver here)",
        f'<rect x="{_f(icon_x - 12)}" y="{_f(y)}" width="24" height="16" fill="#d9f2d9" stroke="{STORE_STROKE}" stroke-width="1.5"/>')
    row(12, f"cell ({world.cell:g} cm)",
        f'<rect x="{_f(icon_x - 12)}" y="{_f(y)}" width="24" height="12" fill="#fafafa" stroke="#dddddd" stroke-width="0.8"/>')
    if run:
        out.append(f'<text class="legend-note" x="{_f(x0)}" y="{_f(y + 8)}" font-size="9" fill="{START_TEXT}">'
                   "filled: where things are at the end of the run</text>")
        y += 14
    out.append("</g>")
    return out, y - y0
