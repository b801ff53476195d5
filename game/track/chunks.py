"""Chunks for racing: pieces about one track width long, each with a bounding sphere of all its
vertices and its triangles as arrays, ready for vectorised sphere–triangle tests (made when
first asked for, once per segment)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .profile import Layout
from .sweep import FLAT
from .vec import cross, norm


class SegmentTriangles:
    """All triangles of one segment, as float64 arrays in the mesh's strip order (per
    interval, per profile edge: (A, B, B') and (A, B', A')), made on first use: the editor
    rebuilds segments many times a second and never tests collisions, the race does."""

    def __init__(self, rings: np.ndarray, layout: Layout = FLAT):
        self.rings = rings
        self.layout = layout
        self._arrays: tuple[np.ndarray, ...] | None = None

    def arrays(self) -> tuple[np.ndarray, ...]:
        if self._arrays is None:
            rings = self.rings
            a_i, b_i = rings[:-1, 0::2], rings[:-1, 1::2]
            a_n, b_n = rings[1:, 0::2], rings[1:, 1::2]
            a = np.stack((a_i, a_i), axis=2).reshape(-1, 3)
            b = np.stack((b_i, b_n), axis=2).reshape(-1, 3)
            c = np.stack((b_n, a_n), axis=2).reshape(-1, 3)
            nrm = cross(b - a, c - a)
            nrm /= np.maximum(norm(nrm), 1e-300)[:, None]
            kind = np.tile(self.layout.strip_kind, len(rings) - 1)
            drive = np.tile(self.layout.strip_drive, len(rings) - 1)
            self._arrays = (a, b, c, nrm, kind, drive)
        return self._arrays


@dataclass
class Chunk:
    segment: int
    first_ring: int  # rings first_ring..last_ring (inclusive) of its segment
    last_ring: int
    tri_start: int  # its triangles in the segment mesh's index buffer
    tri_count: int
    center: np.ndarray  # (3,) bounding sphere of all its vertices
    radius: float
    s0: float  # arc length range on the segment (local)
    s1: float
    triangles: SegmentTriangles  # its segment's triangles; the chunk's are a slice of them

    def _part(self, i: int) -> np.ndarray:
        return self.triangles.arrays()[i][self.tri_start : self.tri_start + self.tri_count]

    @property
    def a(self) -> np.ndarray:  # (T, 3) float64 triangle corners
        return self._part(0)

    @property
    def b(self) -> np.ndarray:
        return self._part(1)

    @property
    def c(self) -> np.ndarray:
        return self._part(2)

    @property
    def normal(self) -> np.ndarray:  # (T, 3) unit, outward
        return self._part(3)

    @property
    def kind(self) -> np.ndarray:  # (T,) int8: sweep.ROAD (the driving surface), WALL, UNDERSIDE
        return self._part(4)

    @property
    def drive(self) -> np.ndarray:  # (T,) bool: what a car on the road touches (road, inner walls)
        return self._part(5)

    @property
    def tris_per_interval(self) -> int:  # triangles per sample interval, by its profile
        return self.triangles.layout.tris_per_interval


def make_chunks(segment: int, rings: np.ndarray, s: np.ndarray, width: np.ndarray,
                layout: Layout = FLAT) -> list[Chunk]:  # fmt: skip
    """Cut one segment's swept rings (n, layout.ring, 3) into chunks about one width long."""
    n = len(rings)
    triangles = SegmentTriangles(rings, layout)
    per_interval = layout.tris_per_interval
    # Chunk coordinate: arc length measured in track widths; one chunk per unit, rounded.
    w_mid = 0.5 * (width[1:] + width[:-1])
    c = np.concatenate(([0.0], np.cumsum(np.diff(s) / w_mid)))
    count = max(1, int(round(c[-1])))
    corners = rings[:, 0::2]  # every profile corner once (edge e's second vertex is e+1's first)
    if count == 1:  # a short segment (tracks of many short segments): one box, no cutting
        flat = corners.reshape(-1, 3)
        lo, hi = flat.min(axis=0), flat.max(axis=0)
        return [Chunk(segment=segment, first_ring=0, last_ring=n - 1, tri_start=0,
                      tri_count=(n - 1) * per_interval, center=0.5 * (lo + hi),
                      radius=float(0.5 * np.sqrt(((hi - lo) ** 2).sum())), s0=float(s[0]),
                      s1=float(s[-1]), triangles=triangles)]  # fmt: skip
    mid = 0.5 * (c[1:] + c[:-1])
    chunk_of_interval = np.minimum((mid * (count / max(c[-1], 1e-12))).astype(int), count - 1)
    bounds = np.flatnonzero(np.diff(chunk_of_interval)) + 1
    starts = np.concatenate(([0], bounds))
    ends = np.concatenate((bounds, [n - 1]))

    # Bounding spheres from each chunk's box (rings i0..i1 inclusive): they hold every vertex.
    ring_lo, ring_hi = corners.min(axis=1), corners.max(axis=1)
    lo = np.minimum(np.minimum.reduceat(ring_lo, starts), ring_lo[ends])
    hi = np.maximum(np.maximum.reduceat(ring_hi, starts), ring_hi[ends])
    centers = 0.5 * (lo + hi)
    radii = 0.5 * norm(hi - lo)
    out = []
    for j, (i0, i1) in enumerate(zip(starts.tolist(), ends.tolist(), strict=True)):
        t0, t1 = i0 * per_interval, i1 * per_interval
        out.append(Chunk(
            segment=segment, first_ring=i0, last_ring=i1, tri_start=t0, tri_count=t1 - t0,
            center=centers[j], radius=float(radii[j]), s0=float(s[i0]), s1=float(s[i1]),
            triangles=triangles,
        ))  # fmt: skip
    return out
