"""Plane shapes of the arena (discs for robots, axis-aligned squares for boxes) and their overlap tests."""

from __future__ import annotations

import math
from dataclasses import dataclass

EPS = 1e-9  # touching is allowed; overlapping by more than EPS is interpenetration


@dataclass(frozen=True, slots=True)
class Disc:
    x: float
    y: float
    r: float


@dataclass(frozen=True, slots=True)
class Square:
    """Axis-aligned square with centre (x, y) and half side ``h``."""

    x: float
    y: float
    h: float


@dataclass(frozen=True, slots=True)
class Rect:
    x0: float
    y0: float
    x1: float
    y1: float

    def contains_point(self, x: float, y: float) -> bool:
        return self.x0 <= x <= self.x1 and self.y0 <= y <= self.y1

    def contains_square(self, s: Square, margin: float = 0.0) -> bool:
        return (
            s.x - s.h >= self.x0 + margin - EPS
            and s.x + s.h <= self.x1 - margin + EPS
            and s.y - s.h >= self.y0 + margin - EPS
            and s.y + s.h <= self.y1 - margin + EPS
        )

    def contains_disc(self, d: Disc, margin: float = 0.0) -> bool:
        return (
            d.x - d.r >= self.x0 + margin - EPS
            and d.x + d.r <= self.x1 - margin + EPS
            and d.y - d.r >= self.y0 + margin - EPS
            and d.y + d.r <= self.y1 - margin + EPS
        )

    def distance_to_point(self, x: float, y: float) -> float:
        """Euclidean distance from (x, y) to the rectangle (0 inside)."""
        dx = max(self.x0 - x, 0.0, x - self.x1)
        dy = max(self.y0 - y, 0.0, y - self.y1)
        return math.hypot(dx, dy)


Shape = Disc | Square


def point_square_distance(x: float, y: float, s: Square) -> float:
    dx = max(abs(x - s.x) - s.h, 0.0)
    dy = max(abs(y - s.y) - s.h, 0.0)
    return math.hypot(dx, dy)


def clearance(x: float, y: float, shape: Shape) -> float:
    """Distance from a point to the boundary of ``shape`` (0 inside it)."""
    if isinstance(shape, Disc):
        return max(math.hypot(x - shape.x, y - shape.y) - shape.r, 0.0)
    return point_square_distance(x, y, shape)


def overlap(a: Shape, b: Shape) -> bool:
    """True if the interiors of ``a`` and ``b`` intersect by more than EPS (touching is not overlapping)."""
    if isinstance(a, Disc) and isinstance(b, Disc):
        return math.hypot(a.x - b.x, a.y - b.y) < a.r + b.r - EPS
    if isinstance(a, Square) and isinstance(b, Square):
        return abs(a.x - b.x) < a.h + b.h - EPS and abs(a.y - b.y) < a.h + b.h - EPS
    if isinstance(a, Disc) and isinstance(b, Square):
        return point_square_distance(a.x, a.y, b) < a.r - EPS
    if isinstance(a, Square) and isinstance(b, Disc):
        return point_square_distance(b.x, b.y, a) < b.r - EPS
    raise TypeError(f"not a shape: {a!r}, {b!r}")


def inside(shape: Shape, arena: Rect) -> bool:
    if isinstance(shape, Disc):
        return arena.contains_disc(shape)
    return arena.contains_square(shape)
