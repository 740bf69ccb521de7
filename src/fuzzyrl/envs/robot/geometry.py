"""2-D geometry of the robot worlds: walls as segments and circles, vectorized ray casting.

A world's obstacles are two arrays, batch first:

* ``segments``: ``float64[n, 4]`` rows ``(x1, y1, x2, y2)`` — straight walls; rectangles,
  polygons and polygonal arcs (curved walls) are built from them by :func:`rectangle`,
  :func:`polygon` and :func:`arc`;
* ``circles``: ``float64[m, 3]`` rows ``(cx, cy, r)`` — round obstacles.

:func:`cast_rays` returns, for every ray from one origin, the distance to the first
obstacle it meets, capped at ``max_range`` (a Numba-compiled loop over rays × obstacles:
at 15 rays and a few dozen walls a NumPy version spends its time in call overhead).
:func:`clearance` is the distance from a point to the nearest obstacle surface (the
collision test: a disc robot of radius ``R`` collides when ``clearance < R``).

Ray–segment: ray ``p + t d`` (``|d| = 1``), segment ``a + u (b − a)``; with ``e = b − a`` and
``w = a − p``, ``den = d × e``, ``t = (w × e) / den``, ``u = (w × d) / den``; a hit needs
``den ≠ 0``, ``t ≥ 0`` and ``0 ≤ u ≤ 1`` (parallel segments are not hit).
Ray–circle: the smallest ``t ≥ 0`` with ``|p + t d − c| = r`` (from inside: the exit point).

:func:`cone_distance` is a range sensor with a beam: the distance from the apex ``p`` to the
nearest obstacle point inside the cone of half-angle ``h ≤ π/2`` about a direction (the
intersection of two half-planes through ``p``).  A segment is clipped to the cone
(Liang–Barsky on the two half-planes), then its point nearest ``p`` taken; for a disc, the
nearest point of the disc is used when it lies in the cone, else the first hit along one of the
cone's two edge rays (the distance is convex, so its minimum over disc ∩ cone lies on an edge
when the free minimum is outside).  As ``h → 0`` it tends to the ray cast along the axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

from fuzzyrl.errors import ConfigError

__all__ = [
    "arc",
    "cast_rays",
    "clearance",
    "cone_distance",
    "no_circles",
    "no_segments",
    "point_segment_distances",
    "polygon",
    "rectangle",
    "segments_array",
]

_EPS = 1e-12


def no_segments() -> np.ndarray:
    """An empty ``float64[0, 4]`` segment array."""
    return np.zeros((0, 4))


def no_circles() -> np.ndarray:
    """An empty ``float64[0, 3]`` circle array."""
    return np.zeros((0, 3))


def segments_array(rows: Sequence[Sequence[float]] | np.ndarray, where: str = "segments") -> np.ndarray:
    """Validate ``rows`` as an ``(n, 4)`` array of finite, non-degenerate segments."""
    arr = np.asarray(rows, dtype=np.float64).reshape(-1, 4) if len(rows) else no_segments()
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{where}: segment coordinates must be finite")
    length = np.hypot(arr[:, 2] - arr[:, 0], arr[:, 3] - arr[:, 1])
    if np.any(length <= 0.0):
        i = int(np.nonzero(length <= 0.0)[0][0])
        raise ConfigError(f"{where}: segment #{i} {arr[i].tolist()} has zero length")
    return arr


def polygon(points: Sequence[Sequence[float]] | np.ndarray, closed: bool = True) -> np.ndarray:
    """The segments joining ``points`` in order (and the last to the first when ``closed``)."""
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise ConfigError(f"polygon: points must be a list of at least two (x, y) pairs, got shape {pts.shape}")
    ends = np.roll(pts, -1, axis=0) if closed else pts[1:]
    starts = pts if closed else pts[:-1]
    return segments_array(np.hstack([starts, ends]), "polygon")


def rectangle(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """The four sides of the axis-aligned rectangle with corners ``(x0, y0)``, ``(x1, y1)``."""
    return polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


def arc(cx: float, cy: float, r: float, start: float, stop: float, n: int = 16) -> np.ndarray:
    """A curved wall: the circular arc of radius ``r`` about ``(cx, cy)`` from angle ``start``
    to ``stop`` (radians), as ``n`` segments."""
    if n < 1 or r <= 0.0:
        raise ConfigError(f"arc: needs n >= 1 segments and r > 0, got n={n}, r={r}")
    t = np.linspace(start, stop, n + 1)
    return polygon(np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)]), closed=False)


@numba.njit(cache=True, nogil=True, inline="always")
def _relative(seg: np.ndarray, i: int, px: float, py: float) -> tuple[float, float, float, float]:  # pragma: no cover
    """Segment ``i`` seen from ``p``: ``(a − p, e = b − a)`` as ``(ax, ay, ex, ey)``."""
    return seg[i, 0] - px, seg[i, 1] - py, seg[i, 2] - seg[i, 0], seg[i, 3] - seg[i, 1]


@numba.njit(cache=True, nogil=True)
def _cast(px: float, py: float, angles: np.ndarray, seg: np.ndarray, circ: np.ndarray, max_range: float,
          out: np.ndarray) -> None:  # pragma: no cover - compiled
    for k in range(angles.shape[0]):
        dx = math.cos(angles[k])
        dy = math.sin(angles[k])
        best = max_range
        for i in range(seg.shape[0]):
            ax, ay, ex, ey = _relative(seg, i, px, py)
            den = dx * ey - dy * ex
            if abs(den) <= _EPS:
                continue
            t = (ax * ey - ay * ex) / den
            u = (ax * dy - ay * dx) / den
            if 0.0 <= t < best and 0.0 <= u <= 1.0:
                best = t
        for i in range(circ.shape[0]):
            best = min(best, _ray_circle(px, py, dx, dy, circ[i, 0], circ[i, 1], circ[i, 2]))
        out[k] = best


def cast_rays(
    origin: np.ndarray, angles: np.ndarray, segments: np.ndarray, circles: np.ndarray, max_range: float,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Distance along each ray (heading ``angles``, radians) from ``origin`` to the first
    segment or circle it meets, ``max_range`` when none is nearer; ``float64[len(angles)]``
    (written into ``out`` when given).  A compiled loop over rays × obstacles."""
    res = np.empty(angles.shape[0]) if out is None else out
    _cast(float(origin[0]), float(origin[1]), np.ascontiguousarray(angles, dtype=np.float64),
          segments, circles, float(max_range), res)
    return res


def point_segment_distances(point: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Euclidean distance from ``point`` to each segment; ``float64[n]``."""
    px, py = float(point[0]), float(point[1])
    ex = segments[:, 2] - segments[:, 0]
    ey = segments[:, 3] - segments[:, 1]
    wx = px - segments[:, 0]
    wy = py - segments[:, 1]
    u = np.clip((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    return np.hypot(wx - u * ex, wy - u * ey)


@numba.njit(cache=True, nogil=True)
def _clearance(px: float, py: float, seg: np.ndarray, circ: np.ndarray) -> float:  # pragma: no cover - compiled
    best = math.inf
    for i in range(seg.shape[0]):
        ex = seg[i, 2] - seg[i, 0]
        ey = seg[i, 3] - seg[i, 1]
        wx = px - seg[i, 0]
        wy = py - seg[i, 1]
        u = min(max((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        best = min(best, math.hypot(wx - u * ex, wy - u * ey))
    for i in range(circ.shape[0]):
        best = min(best, math.hypot(circ[i, 0] - px, circ[i, 1] - py) - circ[i, 2])
    return best


def clearance(point: np.ndarray, segments: np.ndarray, circles: np.ndarray) -> float:
    """Distance from ``point`` to the nearest obstacle surface (negative inside a circle);
    ``inf`` in an empty world.  Compiled."""
    return float(_clearance(float(point[0]), float(point[1]), segments, circles))


@numba.njit(cache=True, nogil=True, inline="always")
def _ray_circle(px: float, py: float, dx: float, dy: float, cx: float, cy: float,
                r: float) -> float:  # pragma: no cover - compiled
    """The first ``t ≥ 0`` at which the ray ``p + t d`` meets the circle, ``inf`` if never."""
    ox = px - cx
    oy = py - cy
    b = dx * ox + dy * oy
    disc = b * b - (ox * ox + oy * oy - r * r)
    if disc < 0.0:
        return math.inf
    root = math.sqrt(disc)
    t = -b - root
    if t < 0.0:
        t = -b + root
    return t if t >= 0.0 else math.inf


@numba.njit(cache=True, nogil=True, inline="always")
def _clip(k: float, m: float, u0: float, u1: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``[u0, u1]`` cut to where ``k + u m ≥ 0`` (empty: ``u0 > u1``)."""
    if abs(m) <= _EPS:
        return (u0, u1) if k >= 0.0 else (1.0, 0.0)
    if m > 0.0:
        return max(u0, -k / m), u1
    return u0, min(u1, -k / m)


@numba.njit(cache=True, nogil=True)
def _cone(px: float, py: float, axis: float, half: float, seg: np.ndarray, circ: np.ndarray,
          max_range: float) -> float:  # pragma: no cover - compiled
    """See :func:`cone_distance`."""
    b1 = axis - half  # the right edge: the cone lies to its left
    b2 = axis + half  # the left edge: the cone lies to its right
    n1x, n1y = -math.sin(b1), math.cos(b1)
    n2x, n2y = math.sin(b2), -math.cos(b2)
    best = max_range
    for i in range(seg.shape[0]):
        ax, ay, ex, ey = _relative(seg, i, px, py)
        u0, u1 = _clip(n1x * ax + n1y * ay, n1x * ex + n1y * ey, 0.0, 1.0)
        u0, u1 = _clip(n2x * ax + n2y * ay, n2x * ex + n2y * ey, u0, u1)
        if u0 > u1:
            continue
        u = min(max(-(ax * ex + ay * ey) / (ex * ex + ey * ey), u0), u1)
        best = min(best, math.hypot(ax + u * ex, ay + u * ey))
    for i in range(circ.shape[0]):
        cx = circ[i, 0] - px
        cy = circ[i, 1] - py
        if n1x * cx + n1y * cy >= 0.0 and n2x * cx + n2y * cy >= 0.0:
            d = math.hypot(cx, cy) - circ[i, 2]
        else:
            d = min(_ray_circle(px, py, math.cos(b1), math.sin(b1), circ[i, 0], circ[i, 1], circ[i, 2]),
                    _ray_circle(px, py, math.cos(b2), math.sin(b2), circ[i, 0], circ[i, 1], circ[i, 2]))
        best = min(best, max(d, 0.0))
    return best


def cone_distance(origin: np.ndarray, axis: float, half_angle: float, segments: np.ndarray, circles: np.ndarray,
                  max_range: float) -> float:
    """Distance from ``origin`` to the nearest obstacle point within the cone of half-angle
    ``half_angle`` (radians, in ``(0, π/2]``) about the direction ``axis``, ``max_range`` when
    none is nearer (see the module docstring).  Compiled."""
    if not 0.0 < half_angle <= math.pi / 2:
        raise ConfigError(f"cone_distance: half_angle={half_angle!r} must be in (0, pi/2]")
    return float(_cone(float(origin[0]), float(origin[1]), float(axis), float(half_angle), segments, circles,
                       float(max_range)))
