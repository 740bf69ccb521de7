"""The kick task's discretization: 20 points of the kickable area and coarse velocity grades.

Zhai et al. (2009 §III.B) take TsinghuAeolus's idea: the ball–player distance in the
kickable region has 5 grades and the relative angle 4 grades, "ang = (−180°, −90°, 90°,
180°)" (garbled: −180° and 180° are one direction).  fuzzyrl reads those numbers as the
edges of 4 angle sectors with the missing 0° — sectors [−180°, −90°), [−90°, 0°), [0°, 90°),
[90°, 180°) — and puts each point at its sector's centre (−135°, −45°, 45°, 135°).  The 5
distance grades split the kickable ring ``[player_size + ball_size, kickable_area]`` (the ball
touching the player … the edge of reach) into equal bands; each point sits at its band's
middle distance.  Point index = ``distance_grade · 4 + angle_grade``.

The cell of a ball is the (distance band, angle sector) containing it, i.e. the grid point
nearest in the polar sense; outside the kickable area it has no cell (−1).

Velocity grades (fuzzyrl's choice; the paper gives none): ``vx`` is graded by the edges
``(−0.25, 0.25, 0.75)`` m/cycle (4 grades: backwards, still, slow forward, fast forward) and
``vy`` by ``(−0.25, 0.25)`` (3 grades), grade = ``ix · 3 + iy`` — 12 grades; the edges are
arguments.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from fuzzyrl.envs.kick.server import ServerParams
from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_int

__all__ = ["KickGrid"]

ANGLE_EDGES_DEG = (-180.0, -90.0, 0.0, 90.0, 180.0)


@njit(cache=True)
def _cell_1(g: np.ndarray, px: float, py: float) -> int:
    """Cell index; ``g = (min_distance, band, n_distances, n_angles, kickable_area)``."""
    dist = math.hypot(px, py)
    if dist > g[4]:
        return -1
    nd, na = int(g[2]), int(g[3])
    d_idx = min(max(int(math.floor((dist - g[0]) / g[1])), 0), nd - 1)
    ang = math.atan2(py, px) * 180.0 / math.pi
    a_idx = min(max(int(math.floor((ang + 180.0) / (360.0 / na))), 0), na - 1)
    return d_idx * na + a_idx


@njit(cache=True)
def _grade_1(edges: np.ndarray, x: float) -> int:
    k = 0
    while k < edges.shape[0] and x >= edges[k]:
        k += 1
    return k


@njit(cache=True)
def _state_1(g: np.ndarray, vxe: np.ndarray, vye: np.ndarray, px: float, py: float, vx: float, vy: float) -> int:
    c = _cell_1(g, px, py)
    n_v = (vxe.shape[0] + 1) * (vye.shape[0] + 1)
    if c < 0:
        return int(g[2] * g[3]) * n_v
    return c * n_v + _grade_1(vxe, vx) * (vye.shape[0] + 1) + _grade_1(vye, vy)


@njit(cache=True)
def _states(g: np.ndarray, vxe: np.ndarray, vye: np.ndarray, pos: np.ndarray, vel: np.ndarray,
            what: int) -> np.ndarray:
    out = np.empty(pos.shape[0], dtype=np.int64)
    for i in range(pos.shape[0]):
        if what == 0:
            out[i] = _cell_1(g, pos[i, 0], pos[i, 1])
        elif what == 1:
            out[i] = _grade_1(vxe, vel[i, 0]) * (vye.shape[0] + 1) + _grade_1(vye, vel[i, 1])
        else:
            out[i] = _state_1(g, vxe, vye, pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1])
    return out


def _rows(x: np.ndarray) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    return np.ascontiguousarray(a.reshape(1, 2) if a.ndim == 1 else a)


@dataclass(frozen=True)
class KickGrid:
    """The 5 × 4 = 20 kick points and the 12 velocity grades; all methods take (n, 2) batches."""

    params: ServerParams = field(default_factory=ServerParams)
    n_distances: int = 5
    n_angles: int = 4
    vx_edges: Sequence[float] = (-0.25, 0.25, 0.75)
    vy_edges: Sequence[float] = (-0.25, 0.25)
    _g: np.ndarray = field(init=False, repr=False, compare=False)
    _vxe: np.ndarray = field(init=False, repr=False, compare=False)
    _vye: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_int("n_distances", self.n_distances, 1, where="KickGrid")
        check_int("n_angles", self.n_angles, 1, where="KickGrid")
        for name in ("vx_edges", "vy_edges"):
            edges = np.asarray(getattr(self, name), dtype=np.float64)
            if edges.ndim != 1 or np.any(np.diff(edges) <= 0) or not np.all(np.isfinite(edges)):
                raise ConfigError(f"KickGrid: {name}={getattr(self, name)!r} must be increasing finite numbers")
            object.__setattr__(self, name, tuple(float(e) for e in edges))
        object.__setattr__(self, "_g", np.array([self.params.min_distance, self.band, self.n_distances,
                                                  self.n_angles, self.params.kickable_area]))
        object.__setattr__(self, "_vxe", np.array(self.vx_edges, dtype=np.float64))
        object.__setattr__(self, "_vye", np.array(self.vy_edges, dtype=np.float64))

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(g, vx_edges, vy_edges)`` as the compiled :func:`_state_1` reads them."""
        return self._g, self._vxe, self._vye

    # ---------------------------------------------------------------- points
    @property
    def n_points(self) -> int:
        return self.n_distances * self.n_angles

    @property
    def band(self) -> float:
        """Width of one distance band (``kickable_margin / n_distances``)."""
        return self.params.kickable_margin / self.n_distances

    @property
    def distances(self) -> np.ndarray:
        """The points' centre distances, one per distance grade."""
        return self.params.min_distance + (np.arange(self.n_distances) + 0.5) * self.band

    @property
    def angles_deg(self) -> np.ndarray:
        """The points' angles (sector centres), one per angle grade."""
        width = 360.0 / self.n_angles
        return -180.0 + (np.arange(self.n_angles) + 0.5) * width

    def points(self) -> np.ndarray:
        """The (n_points, 2) positions, index ``distance_grade · n_angles + angle_grade``."""
        r = np.repeat(self.distances, self.n_angles)
        th = np.deg2rad(np.tile(self.angles_deg, self.n_distances))
        return np.stack([r * np.cos(th), r * np.sin(th)], axis=1)

    def cell(self, pos: np.ndarray) -> np.ndarray:
        """The point index of the cell holding each ball, −1 outside the kickable area."""
        p = _rows(pos)
        return _states(self._g, self._vxe, self._vye, p, p, 0)

    # ---------------------------------------------------------------- velocities
    @property
    def n_velocity_grades(self) -> int:
        return (len(self.vx_edges) + 1) * (len(self.vy_edges) + 1)

    def velocity_grade(self, vel: np.ndarray) -> np.ndarray:
        """The velocity grade ``ix · (len(vy_edges) + 1) + iy`` of each velocity."""
        v = _rows(vel)
        return _states(self._g, self._vxe, self._vye, v, v, 1)

    # ---------------------------------------------------------------- states
    @property
    def n_states(self) -> int:
        """Observation count: every (cell, velocity grade) plus one "ball gone" state."""
        return self.n_points * self.n_velocity_grades + 1

    @property
    def gone_state(self) -> int:
        return self.n_points * self.n_velocity_grades

    def state(self, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """The discrete observation: ``cell · n_velocity_grades + velocity grade``, or the gone state."""
        return _states(self._g, self._vxe, self._vye, _rows(pos), _rows(vel), 2)

    def state_1(self, pos: np.ndarray, vel: np.ndarray) -> int:
        """:meth:`state` of one ball."""
        return int(_state_1(self._g, self._vxe, self._vye, float(pos[0]), float(pos[1]), float(vel[0]),
                            float(vel[1])))
