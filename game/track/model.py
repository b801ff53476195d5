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


class TrackError(ValueError):
    """A track that cannot be used, with a one-line message naming the place."""


@dataclass
class TrackPoint:
    pos: tuple[float, float, float]
    roll: float = 0.0  # degrees, within ±MAX_ROLL (360 = a full corkscrew turn)
    width: float = 12.0  # metres between the walls
    extra: dict = field(default_factory=dict)  # unknown keys from the file, kept on save

    def copy(self) -> TrackPoint:
        return TrackPoint(tuple(self.pos), self.roll, self.width, copy.deepcopy(self.extra))


@dataclass
class Track:
    points: list[TrackPoint]
    segments: list[list[int]]
    closed: bool = False
    name: str = "Untitled"
    checkpoints: list[int] = field(default_factory=list)
    extra: dict = field(default_factory=dict)  # unknown top-level keys, kept on save

    def copy(self) -> Track:
        return Track(
            [p.copy() for p in self.points],
            [list(s) for s in self.segments],
            self.closed,
            self.name,
            list(self.checkpoints),
            copy.deepcopy(self.extra),
        )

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
        """(order, 5) control values of segment k, in curve order."""
        seg = self.segments[k]
        arr = np.empty((len(seg), 5))
        for j, i in enumerate(seg):
            p = self.points[i]
            arr[j, :3] = p.pos
            arr[j, 3] = p.roll
            arr[j, 4] = p.width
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
            and len(self.points) == len(other.points)
            and all(
                tuple(a.pos) == tuple(b.pos)
                and a.roll == b.roll
                and a.width == b.width
                and a.extra == b.extra
                for a, b in zip(self.points, other.points, strict=True)
            )
        )
