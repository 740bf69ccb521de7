"""Pitch geometry and the pure functions the teams reason with (Buckland 2005, ch. 4).

Screen coordinates: x to the right, y down.  The playing area is the window inset by 20 px;
the left goal is red's, the right goal blue's.  Regions: 6 × 3, index = 17 − (column·3 + row),
column 0 at the left, row 0 at the top (Buckland 2005, ch. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzyrl.envs.soccer.params import SoccerParams

N_COLS, N_ROWS = 6, 3
N_REGIONS = N_COLS * N_ROWS


def region_index(column: int, row: int) -> int:
    """The book's region numbering: 17 − (column·3 + row)."""
    return N_REGIONS - 1 - (column * N_ROWS + row)


def region_column_row(index: int) -> tuple[int, int]:
    k = N_REGIONS - 1 - index
    return k // N_ROWS, k % N_ROWS


@dataclass(frozen=True)
class Pitch:
    """The playing area, goals and regions derived from :class:`SoccerParams`."""

    left: float
    top: float
    right: float
    bottom: float
    goal_top: float
    goal_bottom: float
    region_rects: np.ndarray  # (18, 4): left, top, right, bottom

    @classmethod
    def from_params(cls, p: SoccerParams) -> Pitch:
        left, top = p.inset, p.inset
        right, bottom = p.window_width - p.inset, p.window_height - p.inset
        cy = (top + bottom) / 2
        w, h = (right - left) / N_COLS, (bottom - top) / N_ROWS
        rects = np.zeros((N_REGIONS, 4))
        for idx in range(N_REGIONS):
            c, r = region_column_row(idx)
            rects[idx] = (left + c * w, top + r * h, left + (c + 1) * w, top + (r + 1) * h)
        return cls(left, top, right, bottom, cy - p.goal_width / 2, cy + p.goal_width / 2, rects)

    @property
    def width(self) -> float:
        return self.right - self.left

    @property
    def height(self) -> float:
        return self.bottom - self.top

    @property
    def center(self) -> tuple[float, float]:
        return (self.left + self.right) / 2, (self.top + self.bottom) / 2

    def goal_center(self, team: int) -> tuple[float, float]:
        """Centre of the goal that ``team`` (0 red, 1 blue) defends."""
        return (self.left if team == 0 else self.right), (self.goal_top + self.goal_bottom) / 2

    def region_center(self, idx: int) -> tuple[float, float]:
        x0, y0, x1, y1 = self._rects[idx]  # type: ignore[attr-defined]
        return (x0 + x1) / 2, (y0 + y1) / 2

    def __post_init__(self) -> None:
        object.__setattr__(self, "_rects", [tuple(float(v) for v in r) for r in self.region_rects])

    def in_region(self, idx: int, x: float, y: float, half_size: bool) -> bool:
        """Inside region ``idx``; ``half_size`` shrinks it by a quarter of its size on each side."""
        x0, y0, x1, y1 = self._rects[idx]  # type: ignore[attr-defined]
        if half_size:
            mx, my = (x1 - x0) * 0.25, (y1 - y0) * 0.25
            x0, x1, y0, y1 = x0 + mx, x1 - mx, y0 + my, y1 - my
        return bool(x0 < x < x1 and y0 < y < y1)

    def inside(self, x: float, y: float) -> bool:
        return bool(self.left <= x <= self.right and self.top <= y <= self.bottom)


def time_to_cover_distance(distance: float, force: float, mass: float, friction: float) -> float:
    """Ticks for a ball kicked with ``force`` to travel ``distance`` under constant deceleration
    ``friction``, from v² = u² + 2as (a = −friction); −1 when it stops first."""
    u = force / mass
    term = u * u - 2.0 * distance * friction
    if term <= 0.0:
        return -1.0
    return (u - math.sqrt(term)) / friction


def tangent_points(cx: float, cy: float, radius: float, px: float, py: float) -> tuple[float, ...] | None:
    """The two points where lines from (px, py) touch the circle (cx, cy, radius), or None when
    the point is inside the circle.  Returns (t1x, t1y, t2x, t2y)."""
    dx, dy = px - cx, py - cy
    sq = dx * dx + dy * dy
    r2 = radius * radius
    if sq <= r2:
        return None
    inv = 1.0 / sq
    root = math.sqrt(sq - r2)
    return (
        cx + radius * (radius * dx - dy * root) * inv,
        cy + radius * (radius * dy + dx * root) * inv,
        cx + radius * (radius * dx + dy * root) * inv,
        cy + radius * (radius * dy - dx * root) * inv,
    )


def future_ball_position(x: float, y: float, vx: float, vy: float, t: float, friction: float) -> tuple[float, float]:
    """Where a free ball is after ``t`` ticks: s = ut − ½ f t², with t capped at the stopping
    time u/f (the book's formula runs the ball backwards beyond it)."""
    u = math.hypot(vx, vy)
    if u <= 0.0:
        return x, y
    t = min(t, u / friction)
    s = u * t - 0.5 * friction * t * t
    return x + vx / u * s, y + vy / u * s


def pass_safe_from_opponent(
    fx: float, fy: float, tx: float, ty: float, ox: float, oy: float, receiver: tuple[float, float] | None,
    opp_speed: float, force: float, p: SoccerParams,
) -> bool:  # fmt: skip
    """Whether a pass from (fx, fy) to (tx, ty) kicked with ``force`` is safe from the opponent
    at (ox, oy) (Buckland 2005, ch. 4, "pass safety"): in the pass's frame an opponent behind the
    passer is safe; one farther than the target is safe when the receiver is closer to the
    target than it (or there is no receiver); otherwise it can reach max speed × t + ball
    radius + its radius sideways in the ball's time t to its x, and must be farther than that."""
    dx, dy = tx - fx, ty - fy
    length = math.sqrt(dx * dx + dy * dy)  # as the compiled kernels.pass_safe_all, to the last bit
    if length == 0.0:
        return True
    hx, hy = dx / length, dy / length
    rx, ry = ox - fx, oy - fy
    local_x = rx * hx + ry * hy
    local_y = -rx * hy + ry * hx
    if local_x < 0.0:
        return True
    if length * length < rx * rx + ry * ry:
        if receiver is None:
            return True
        d_opp = (tx - ox) ** 2 + (ty - oy) ** 2
        d_rec = (tx - receiver[0]) ** 2 + (ty - receiver[1]) ** 2
        return d_opp > d_rec
    t = time_to_cover_distance(local_x, force, p.ball_mass, p.friction)
    reach = opp_speed * t + p.ball_radius + p.player_radius
    return abs(local_y) >= reach
