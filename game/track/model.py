"""The track model: control points grouped into Bezier segments.

Plain data, no geometry: the generator (bezier, frames, sweep) reads it, the editor's commands
change it, the file format loads and saves it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

MIN_WIDTH = 1.0
MAX_WIDTH = 200.0
MIN_ORDER = 2
MAX_ORDER = 16
MAX_POINTS = 10_000
MAX_COORD = 100_000.0
# Degrees: 2,777 full turns. Beyond this the roll angle loses the precision a frame needs.
MAX_ROLL = 1_000_000.0
G1_TOLERANCE_DEG = 0.5
# Version 2: cross-sections and surfaces.
MAX_CURL = 360.0  # degrees: a closed tube
MAX_WALL = 5.0  # metres
DEFAULT_WALLS = (1.0, 1.0)  # (left, right): the version-1 wall height
SURFACES = ("asphalt", "concrete", "dirt", "ice", "boost")
DEFAULT_SURFACE = "asphalt"
# Columns of Track.segment_controls: position, roll, width, then the cross-section.
COL_ROLL, COL_WIDTH, COL_CURL, COL_WALL_L, COL_WALL_R = 3, 4, 5, 6, 7
CONTROL_COLUMNS = 8


class TrackError(ValueError):
    """A track that cannot be used, with a one-line message naming the place."""


@dataclass
class TrackPoint:
    pos: tuple[float, float, float]
    roll: float = 0.0  # degrees, within ±MAX_ROLL (360 = a full corkscrew turn)
    width: float = 12.0  # metres between the walls
    extra: dict = field(default_factory=dict)  # unknown keys from the file, kept on save
    curl: float = 0.0  # degrees, 0 (flat road) to 360 (a closed tube)
    walls: tuple[float, float] = DEFAULT_WALLS  # (left, right) heights, metres, 0 to 5

    def copy(self) -> TrackPoint:
        return TrackPoint(tuple(self.pos), self.roll, self.width, copy.deepcopy(self.extra),
                          self.curl, tuple(self.walls))  # fmt: skip

    @property
    def is_version1(self) -> bool:
        """True when the point uses no version-2 field (curl, walls)."""
        return self.curl == 0.0 and tuple(self.walls) == DEFAULT_WALLS


@dataclass
class Track:
    points: list[TrackPoint]
    segments: list[list[int]]
    closed: bool = False
    name: str = "Untitled"
    checkpoints: list[int] = field(default_factory=list)
    extra: dict = field(default_factory=dict)  # unknown top-level keys, kept on save
    # One surface name per segment, parallel to `segments`; may be shorter (the rest are
    # asphalt), so code that builds segments need not know about surfaces: read surface(k).
    surfaces: list[str] = field(default_factory=list)

    def copy(self) -> Track:
        return Track(
            [p.copy() for p in self.points],
            [list(s) for s in self.segments],
            self.closed,
            self.name,
            list(self.checkpoints),
            copy.deepcopy(self.extra),
            list(self.surfaces),
        )

    def surface(self, k: int) -> str:
        """The surface of segment k."""
        return self.surfaces[k] if k < len(self.surfaces) else DEFAULT_SURFACE

    def surface_list(self) -> list[str]:
        """One surface name per segment."""
        return [self.surface(k) for k in range(len(self.segments))]

    # --- numpy views used by the generator -------------------------------------------------
    def control_array(self) -> np.ndarray:
        """(n_points, 5) float64: x, y, z, roll (degrees), width."""
        arr = np.empty((len(self.points), 5))
        for i, p in enumerate(self.points):
            arr[i, :3] = p.pos
            arr[i, 3] = p.roll
            arr[i, 4] = p.width
        return arr

    def segment_controls(self, k: int) -> np.ndarray:
        """(order, 8) control values of segment k, in curve order: x, y, z, roll, width, curl,
        left and right wall height (the COL_* constants). The Bezier weights interpolate all
        of them alike."""
        seg = self.segments[k]
        arr = np.empty((len(seg), CONTROL_COLUMNS))
        for j, i in enumerate(seg):
            p = self.points[i]
            arr[j, :3] = p.pos
            arr[j, 3] = p.roll
            arr[j, 4] = p.width
            arr[j, 5] = p.curl
            arr[j, 6:8] = p.walls
        return arr

    # --- topology helpers -------------------------------------------------------------------
    def joints(self) -> list[int]:
        """Point indices of all segment end points, in driving order (start point first)."""
        out = [self.segments[0][0]] + [s[-1] for s in self.segments]
        if self.closed:
            out.pop()
        return out

    def segments_of_point(self, i: int) -> list[int]:
        return [k for k, s in enumerate(self.segments) if i in s]

    def __eq__(self, other: object) -> bool:  # exact comparison, used by undo tests
        if not isinstance(other, Track):
            return NotImplemented
        return (
            self.closed == other.closed
            and self.name == other.name
            and self.segments == other.segments
            and self.checkpoints == other.checkpoints
            and self.extra == other.extra
            and self.surface_list() == other.surface_list()
            and len(self.points) == len(other.points)
            and all(
                tuple(a.pos) == tuple(b.pos)
                and a.roll == b.roll
                and a.width == b.width
                and a.extra == b.extra
                and a.curl == b.curl
                and tuple(a.walls) == tuple(b.walls)
                for a, b in zip(self.points, other.points, strict=True)
            )
        )


def uses_version2(track: Track) -> bool:
    """True when the track uses a version-2 field: a curl, non-default walls or a surface."""
    return any(s != DEFAULT_SURFACE for s in track.surfaces) or not all(
        p.is_version1 for p in track.points
    )
