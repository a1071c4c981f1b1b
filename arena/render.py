"""Drawing the arena in the terminal (``delp arena show``): a character map and a legend, coloured with rich.

One character is 2 cm wide and one line 5 cm tall, so a 10 cm cell is 5 characters by 2 lines and the
100x100 arena is 50x20 characters.  Boxes: ``s`` small, ``m`` medium, ``B`` big (``s/m`` on a box: upper
case of the top box's letter, i.e. ``S``/``M``); robots: ``1``..``9`` in name order, ``@`` beyond; the store
is shaded with ``:``.
"""

from __future__ import annotations

import math

from rich.table import Table
from rich.text import Text

from .planning import cell_of
from .world import World

COL_CM = 2.0
ROW_CM = 5.0
BOX_CHAR = {"small": "s", "medium": "m", "big": "B"}
STYLE = {"s": "bold yellow", "m": "bold dark_orange", "B": "bold magenta", "S": "bold yellow", "M": "bold dark_orange",
         ":": "green", "+": "grey50", "|": "white", "-": "white"}


def robot_symbols(world: World) -> dict[str, str]:
    names = sorted(r.name for r in world.robots)
    return {n: (str(i + 1) if i < 9 else "@") for i, n in enumerate(names)}


def char_map(world: World) -> list[str]:
    """The arena as plain text lines, top row first, framed by ``+--+`` borders."""
    cols = int(math.ceil(world.size / COL_CM))
    rows = int(math.ceil(world.size / ROW_CM))
    grid = [[" "] * cols for _ in range(rows)]

    def put(x: float, y: float, ch: str) -> None:
        c = min(cols - 1, max(0, int(x / COL_CM)))
        r = min(rows - 1, max(0, int((world.size - y) / ROW_CM)))
        grid[r][c] = ch

    for r in range(rows):
        for c in range(cols):
            x, y = (c + 0.5) * COL_CM, world.size - (r + 0.5) * ROW_CM
            if world.store.contains_point(x, y):
                grid[r][c] = ":"
            elif (c * COL_CM) % world.cell == 0 and ((r + 1) * ROW_CM) % world.cell == 0 and c and r < rows - 1:
                grid[r][c] = "+"
    for b in sorted(world.boxes, key=lambda b: (b.on is not None, b.name)):
        if b.held_by is not None and world.is_lifted(b):
            continue
        ch = BOX_CHAR[b.size]
        if b.on is not None:
            ch = ch.upper()
        h = b.half
        x = b.x - h
        while x <= b.x + h + 1e-9:
            y = b.y - h
            while y <= b.y + h + 1e-9:
                put(x, y, ch)
                y += ROW_CM / 2
            x += COL_CM / 2
    sym = robot_symbols(world)
    for robot in world.robots:
        put(robot.x, robot.y, sym[robot.name])
    border = "+" + "-" * cols + "+"
    return [border] + ["|" + "".join(row) + "|" for row in grid] + [border]


def legend(world: World) -> Table:
    t = Table(show_header=True, header_style="bold", box=None, pad_edge=False)
    for col in ("", "name", "kind", "x", "y", "cell", "notes"):
        t.add_column(col)
    sym = robot_symbols(world)
    for r in sorted(world.robots, key=lambda r: r.name):
        heading = math.degrees(r.pose.theta) % 360
        note = f"heading {heading:.0f}°" + (f", {r.grip}s {r.holding}" if r.holding else "")
        t.add_row(sym[r.name], r.name, "robot", f"{r.x:.1f}", f"{r.y:.1f}", str(cell_of(r.x, r.y, world.cell)), note)
    for b in sorted(world.boxes, key=lambda b: b.name):
        notes = []
        if b.on:
            notes.append(f"on {b.on}")
        if b.held_by:
            notes.append(f"held by {b.held_by}")
        if world.delivered(b):
            notes.append("in the store")
        ch = BOX_CHAR[b.size].upper() if b.on else BOX_CHAR[b.size]
        t.add_row(ch, b.name, b.size, f"{b.x:.1f}", f"{b.y:.1f}", str(cell_of(b.x, b.y, world.cell)), ", ".join(notes))
    return t


def key(world: World) -> Text:
    """One line naming the map's symbols: box sizes, stacked boxes, the store, each robot's digit."""
    text = Text()
    for ch, what in (("s", "small"), ("m", "medium"), ("B", "big"), ("S/M", "stacked on a box"), (":", "store")):
        text.append(ch, style=STYLE[ch[0]])
        text.append(f" {what}  ")
    for n, v in sorted(robot_symbols(world).items()):
        if v != "@":
            text.append(v, style="bold cyan")
            text.append(f" {n}  ")
    if "@" in robot_symbols(world).values():
        text.append("@", style="bold cyan")
        text.append(" other robots")
    text.rstrip()
    return text


def styled_map(world: World) -> Text:
    text = Text()
    for line in char_map(world):
        for ch in line:
            style = STYLE.get(ch, "bold cyan" if ch.isdigit() or ch == "@" else "")
            text.append(ch, style=style)
        text.append("\n")
    return text
