"""What the car drives in: the chunk index, the centre line, each segment's surface, world
gravity, and the kill height and air timeout after which a lost car is put back."""

from __future__ import annotations

import math

import numpy as np

from gforce.track.build import TrackGeometry

from .spatial import ChunkIndex
from .surfaces import ASPHALT, Surface, surface
from .trackline import TrackLine

GRAVITY = 9.81
KILL_DEPTH = 30.0  # below the lowest point of the track a falling car is put back


class World:
    def __init__(self, geom: TrackGeometry, gravity: float = GRAVITY, chunks=None):
        """chunks: the collision chunks in driving order (None: geom.chunks())."""
        self.geom = geom
        self.gravity = np.array((0.0, -gravity, 0.0))
        self.index = ChunkIndex(geom, chunks)
        self._measure()

    def rebuild(self, chunks=None) -> None:
        """After the editor re-meshed segments of the same geometry object."""
        self.index.rebuild(self.geom, chunks)
        self._measure()

    def _measure(self) -> None:
        cl = self.geom.centerline()
        self.line = TrackLine(cl)
        # The surface of each centre-line interval (a closed track's seam interval belongs to
        # the last segment), so the surface under the car is a function of its arc length.
        surfaces = [surface(name) for name in self.geom.track.surface_list()]
        self._surfaces = [surfaces[k] for k in cl.segment.tolist()] if surfaces else []
        self.uniform = all(srf is ASPHALT for srf in surfaces)
        self.kill_height = self.index.lowest_point() - KILL_DEPTH
        # Longest a car can be in the air and still be falling: from the highest point of the
        # track to the kill height, at rest. A car airborne longer is stuck (on a wall top).
        drop = float(self.index.highest_point()) - self.kill_height
        self.air_timeout = 1.5 * math.sqrt(2.0 * drop / -float(self.gravity[1])) + 2.0

    def surface_at(self, s: float) -> Surface:
        """The surface of the road at arc length s (no blending: a segment's own)."""
        if self.uniform:
            return ASPHALT
        return self._surfaces[self.line.interval(s)[0]]

    def pose(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position on the road, forward, up) on the centre line at arc length s."""
        pos, t, u, _, _ = self.line.frame(s)
        return pos, t, u
