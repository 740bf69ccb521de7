"""The discretized goal-seeking state of Cherroun & Boumehraz 2012 §II.B (Table I): sectors of E_ang × E_pos.

"The space around the robot is divided into sectors according to the angle between the
robot and the target (E_ang) and the distance between them (E_pos)."  The paper gives the
numbers of states (9, 11, 13, 19) but not the sectors; ours are a polar diagram: three
distance rings, each cut into its own number of angle sectors (finer where it pays):

=====  ===========================  ==============================================
states  angle sectors per ring       angle edges (radians, E_ang > 0 = target left)
        (near, mid, far)
=====  ===========================  ==============================================
9       3, 3, 3                      3 sectors: ±π/12 (right | ahead | left)
11      3, 3, 5                      5 sectors: ±π/12, ±π/2 (adds back-right / back-left)
13      3, 5, 5
19      5, 7, 7                      7 sectors: ±π/12, ±π/3, ±2π/3
=====  ===========================  ==============================================

Distance rings: near ``E_pos < 1.5`` m, mid ``1.5 ≤ E_pos < 4`` m, far ``E_pos ≥ 4`` m.
The "ahead" sector ``|E_ang| ≤ π/12`` (15°) is the same in every layout.  State indices run
ring by ring (near first), each ring's sectors from the most negative angle (target on the
right) up.  Any other layout is a :class:`SectorGrid` built from its own edges.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numba
import numpy as np

from fuzzyrl.errors import ConfigError

__all__ = ["PRESETS", "SectorGrid", "sector_grid"]

_P = math.pi
ANGLE_EDGES: dict[int, tuple[float, ...]] = {
    3: (-_P / 12, _P / 12),
    5: (-_P / 2, -_P / 12, _P / 12, _P / 2),
    7: (-2 * _P / 3, -_P / 3, -_P / 12, _P / 12, _P / 3, 2 * _P / 3),
}
RING_EDGES = (1.5, 4.0)
PRESETS: dict[int, tuple[int, int, int]] = {9: (3, 3, 3), 11: (3, 3, 5), 13: (3, 5, 5), 19: (5, 7, 7)}


@dataclass(frozen=True)
class SectorGrid:
    """Rings of E_pos (``ring_edges``, increasing) each with its angle edges (increasing, in
    ``(−π, π)``); :meth:`index` maps ``(E_pos, E_ang)`` to a state."""

    ring_edges: tuple[float, ...]
    angle_edges: tuple[tuple[float, ...], ...]
    _offsets: tuple[int, ...] = field(init=False, repr=False, compare=False)
    #: The layout as arrays for :func:`sector_index` (compiled loops index with it too).
    arrays: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.angle_edges) != len(self.ring_edges) + 1:
            raise ConfigError(f"SectorGrid: {len(self.ring_edges)} ring edges make {len(self.ring_edges) + 1} "
                              f"rings, but {len(self.angle_edges)} angle-edge lists are given")
        for edges in (self.ring_edges, *self.angle_edges):
            if any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
                raise ConfigError(f"SectorGrid: edges {edges} must increase")
        offsets = np.cumsum([0] + [len(a) + 1 for a in self.angle_edges])
        object.__setattr__(self, "_offsets", tuple(int(x) for x in offsets))
        starts = np.cumsum([0] + [len(a) for a in self.angle_edges]).astype(np.int64)
        flat = np.array([e for a in self.angle_edges for e in a], dtype=np.float64)
        object.__setattr__(self, "arrays", (np.array(self.ring_edges, dtype=np.float64), flat, starts,
                                            np.array(self._offsets, dtype=np.int64)))

    @property
    def n_states(self) -> int:
        return self._offsets[-1]

    def index(self, e_pos: float, e_ang: float) -> int:
        """The state index of ``(E_pos, E_ang)``; an angle exactly on an edge goes to the
        ahead side (edges are closed towards 0)."""
        return int(sector_index(*self.arrays, float(e_pos), float(e_ang)))  # type: ignore[call-arg,arg-type]

    def describe(self) -> list[str]:
        """One line per state: its ring and angle interval."""
        rings = (0.0, *self.ring_edges, math.inf)
        out = []
        for r, edges in enumerate(self.angle_edges):
            bounds = (-math.pi, *edges, math.pi)
            for k in range(len(edges) + 1):
                out.append(f"E_pos in [{rings[r]:g}, {rings[r + 1]:g}), "
                           f"E_ang in [{bounds[k]:.3f}, {bounds[k + 1]:.3f}]")
        return out


@numba.njit(cache=True, nogil=True)
def sector_index(ring_edges: np.ndarray, angle_edges: np.ndarray, angle_start: np.ndarray, offsets: np.ndarray,
                 e_pos: float, e_ang: float) -> int:  # pragma: no cover - compiled
    """:meth:`SectorGrid.index` over its :attr:`~SectorGrid.arrays`: the ring is the number of
    ring edges ``≤ E_pos``; in it, the number of angle edges ``≤ E_ang`` for a negative angle,
    ``< E_ang`` otherwise."""
    ring = np.searchsorted(ring_edges, e_pos, side="right")
    edges = angle_edges[angle_start[ring]:angle_start[ring + 1]]
    k = np.searchsorted(edges, e_ang, side="right") if e_ang < 0 else np.searchsorted(edges, e_ang, side="left")
    return offsets[ring] + k


def sector_grid(n_states: int | Sequence[int]) -> SectorGrid:
    """The preset layout for 9, 11, 13 or 19 states, or a layout from sectors per ring
    (each 3, 5 or 7)."""
    if isinstance(n_states, int | np.integer) and not isinstance(n_states, bool):
        if int(n_states) not in PRESETS:
            raise ConfigError(f"n_states={n_states!r} has no preset; use one of {sorted(PRESETS)} "
                              "or a tuple of angle sectors per ring, e.g. (3, 5, 5)")
        per_ring: Sequence[int] = PRESETS[int(n_states)]
    else:
        per_ring = tuple(int(k) for k in n_states)  # type: ignore[union-attr]
    if len(per_ring) != len(RING_EDGES) + 1 or any(k not in ANGLE_EDGES for k in per_ring):
        raise ConfigError(f"sectors per ring {tuple(per_ring)!r}: need {len(RING_EDGES) + 1} values, "
                          f"each one of {sorted(ANGLE_EDGES)}")
    return SectorGrid(RING_EDGES, tuple(ANGLE_EDGES[k] for k in per_ring))
