"""Which chunks can a sphere or a moving sphere touch: the broad phase over chunk spheres.

The index's chunks are the generator's chunks (geom.chunks()), each cut into runs of at most
MAX_INTERVALS sample intervals with their own bounding spheres: the generator makes chunks
one track width long, so on a wide track one chunk holds hundreds of triangles, and the
narrow phase would test them all for a car that touches a few.
Up to GRID_FROM chunks (a track of about 10 km) a query is numpy over all chunk spheres: a
handful of array operations, cheaper than any Python-level structure. Longer tracks get a
uniform grid hash of the chunk spheres, so the cost stays flat. Measured on this machine for a
sphere query: brute force 7 µs at 200 chunks, 15 µs at 1,000, 55 µs at 5,000, 240 µs at
20,000; the grid 13 µs at any size.
The triangles of all chunks are packed once (collision.pack) in chunk order, so the candidates'
triangles are a slice of one array — a view when the candidates are neighbours, as they are.
A curled road's triangles also carry the mesh's smooth vertex normals, so the car's up follows
the surface across the arc (a flat road's up is the centre line's, as it always was).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gforce.track.build import TrackGeometry
from gforce.track.chunks import Chunk
from gforce.track.sweep import ROAD, WALL

from . import collision

MAX_INTERVALS = 8  # sample intervals per chunk of the index (at most about 14 m of track) ...
MAX_DRIVE_TRIANGLES = 64  # ... and no more drive triangles than this (a curled profile has more)
GRID_FROM = 800  # chunks: from here on a grid beats testing every chunk sphere
CURVED_EPS = 1e-12  # squared difference of two unit normals across a face: it curves across
LOW_WALL = 0.05  # m: a wall face narrower than this (its smallest altitude) is a kerb


class ChunkIndex:
    def __init__(self, geom: TrackGeometry, chunks: list[Chunk] | None = None):
        self._packed: dict[int, tuple[Chunk, collision.Triangles]] = {}
        self.rebuild(geom, chunks)

    def rebuild(self, geom: TrackGeometry, chunks: list[Chunk] | None = None) -> None:
        """Re-reads the chunks: call after the editor re-meshed segments. `chunks`: every
        chunk of `geom` in driving order (the game passes its TrackChunk entities'); None
        takes geom.chunks(). Chunks the rebuild kept (the same objects: the generator makes
        new ones for a re-meshed segment) keep their packed triangles, so an edit costs about
        its own segments (measured: 6 ms for the default circuit, against 20 ms for packing
        all of it)."""
        chunks = geom.chunks() if chunks is None else chunks
        if not chunks:
            empty = collision.pack(*(np.zeros((0, 3)),) * 3)
            self.all = self.drive = _Packed(empty, np.zeros(1, dtype=np.int64))
            self._packed = {}
            none = np.zeros(0, dtype=np.int64)
            self._set_spheres(np.zeros((0, 3)), np.zeros(0), none, none)
            return
        normals: dict[int, np.ndarray | None] = {}  # per segment, made once per rebuild
        self._packed = {id(c): (c, self._pack(c, geom, normals)) for c in chunks}
        tris = collision.Triangles.concatenate([self._packed[id(c)][1] for c in chunks])
        counts = np.array([len(c.a) for c in chunks], dtype=np.int64)
        per_interval = np.repeat([c.tris_per_interval for c in chunks], counts)
        # Centre-line index of each segment's first sample (joints appear once, as the start
        # of the segment that begins there), and so of each triangle's interval.
        sizes = [len(g.samples.t) - 1 for g in geom.segments]
        seg_offset = np.concatenate(([0], np.cumsum(sizes)))
        local = np.concatenate([np.arange(n) for n in counts.tolist()])
        interval = local // per_interval
        segment = np.array([c.segment for c in chunks], dtype=np.int64)
        ring = np.repeat([c.first_ring for c in chunks], counts) + interval
        tris.aux[collision.SAMPLE] = seg_offset[np.repeat(segment, counts)] + ring
        tris.aux[collision.CHUNK] = np.repeat(np.arange(len(chunks)), counts)
        # Cut each chunk into runs of at most MAX_INTERVALS intervals, as even as they come.
        starts = []
        offset = 0
        for c, n in zip(chunks, counts.tolist(), strict=True):
            intervals = c.last_ring - c.first_ring
            per_part = min(MAX_INTERVALS, max(1, MAX_DRIVE_TRIANGLES // _drive_per_interval(c)))
            parts = max(1, math.ceil(intervals / per_part))
            cuts = np.linspace(0, intervals, parts + 1).round().astype(np.int64)[:-1]
            starts.extend((offset + cuts * c.tris_per_interval).tolist())
            offset += n
        starts_arr = np.array(starts + [offset], dtype=np.int64)
        self.all = _Packed(tris, starts_arr)
        # What a car on the road can touch: the road and the walls' inner faces.
        keep = np.flatnonzero(np.concatenate([c.drive for c in chunks]))
        self.drive = _Packed(tris.take(keep), np.searchsorted(keep, starts_arr))
        center, radius = _spheres(tris.corners(), starts_arr[:-1])
        chunk_of = tris.aux[collision.CHUNK, starts_arr[:-1]].astype(np.int64)
        self._set_spheres(center, radius, chunk_of, segment[chunk_of])

    def _set_spheres(self, centers, radii, chunk_of, segment) -> None:
        self.count = len(radii)
        self.centers, self.radii = centers, radii
        self.chunk_of = chunk_of  # the generator chunk each chunk of the index comes from
        self.segment = segment
        self.grid = _Grid(centers, radii) if self.count >= GRID_FROM else None

    def _pack(self, chunk: Chunk, geom: TrackGeometry,
              normals: dict[int, np.ndarray | None]) -> collision.Triangles:  # fmt: skip
        cached = self._packed.get(id(chunk))
        if cached is not None and cached[0] is chunk:
            return cached[1]
        local = np.arange(len(chunk.a))
        tris = collision.pack(chunk.a, chunk.b, chunk.c, kind=chunk.kind, tri_type=local % 2)
        if chunk.segment not in normals:
            normals[chunk.segment] = _corner_normals(geom, chunk)
        corner = normals[chunk.segment]
        if corner is not None:
            _mark_curved(tris, corner[:, chunk.tri_start : chunk.tri_start + chunk.tri_count])
        _mark_lips(tris, chunk)
        return tris

    # --- queries ------------------------------------------------------------------------------
    def query_sphere(self, center: np.ndarray, radius: float) -> np.ndarray:
        """Indices (ascending) of the chunks whose bounding sphere meets the sphere."""
        ids = None if self.grid is None else self.grid.near(center, center, radius)
        centers, radii = (self.centers, self.radii) if ids is None else (
            self.centers[ids], self.radii[ids])  # fmt: skip
        d = centers - center
        reach = radii + radius
        hits = np.flatnonzero(np.einsum("ij,ij->i", d, d) <= reach * reach)
        return hits if ids is None else ids[hits]

    def query_capsule(self, p0: np.ndarray, p1: np.ndarray, radius: float) -> np.ndarray:
        """Chunks whose bounding sphere meets the sphere of `radius` swept from p0 to p1."""
        seg = p1 - p0
        len2 = float(seg @ seg)
        if len2 < 1e-12:
            return self.query_sphere(p0, radius)
        ids = None if self.grid is None else self.grid.near(p0, p1, radius)
        centers, radii = (self.centers, self.radii) if ids is None else (
            self.centers[ids], self.radii[ids])  # fmt: skip
        rel = centers - p0
        t = np.minimum(np.maximum(rel @ seg / len2, 0.0), 1.0)
        d = rel - t[:, None] * seg
        reach = radii + radius
        hits = np.flatnonzero(np.einsum("ij,ij->i", d, d) <= reach * reach)
        return hits if ids is None else ids[hits]

    def triangles(self, chunk_ids: np.ndarray, drive: bool = False) -> collision.Triangles:
        """Triangles of the given chunks (ascending ids), in chunk order; with drive=True only
        the road and the walls' inner faces, all a car on the road can touch."""
        packed = self.drive if drive else self.all
        ids = chunk_ids.tolist()
        starts, tris = packed.starts, packed.tris
        if not ids:
            return tris[0:0]
        if ids[-1] - ids[0] == len(ids) - 1:  # neighbours: one view, no copy
            return tris[starts[ids[0]] : starts[ids[-1] + 1]]
        parts, run = [], ids[0]
        for a, b in zip(ids, ids[1:] + [None], strict=True):
            if b != a + 1:
                parts.append(tris[starts[run] : starts[a + 1]])
                run = b
        return collision.Triangles.concatenate(parts)

    def lowest_point(self) -> float:
        """Lowest y of any vertex of the track."""
        if not len(self.all.tris):
            return 0.0
        return float(self.all.tris.corners()[:, :, 1].min())

    def highest_point(self) -> float:
        """Highest y of any vertex of the track."""
        if not len(self.all.tris):
            return 0.0
        return float(self.all.tris.corners()[:, :, 1].max())


def _drive_per_interval(chunk: Chunk) -> int:
    return max(1, int(chunk.drive[: chunk.tris_per_interval].sum()))


def _corner_normals(geom: TrackGeometry, chunk: Chunk) -> np.ndarray | None:
    """(3 corners, T, 3) the mesh's vertex normals at the corners of every strip triangle of
    the chunk's segment (in the strip order of chunks.SegmentTriangles), or None for a
    segment whose road is flat across everywhere (its up is the centre line's)."""
    g = geom.segments[chunk.segment]
    rings = chunk.triangles.rings
    n, ring = rings.shape[:2]
    nrm = g.mesh.normals[: n * ring].reshape(n, ring, 3).astype(np.float64)
    road = np.repeat(chunk.triangles.layout.edge_kind == ROAD, 2)
    across = nrm[:, road][:, 0::2] - nrm[:, road][:, 1::2]  # each road face's two ends
    if float(np.einsum("ijk,ijk->ij", across, across).max(initial=0.0)) <= CURVED_EPS:
        return None
    a_i, b_i = nrm[:-1, 0::2], nrm[:-1, 1::2]
    a_n, b_n = nrm[1:, 0::2], nrm[1:, 1::2]
    a = np.stack((a_i, a_i), axis=2).reshape(-1, 3)
    b = np.stack((b_i, b_n), axis=2).reshape(-1, 3)
    c = np.stack((b_n, a_n), axis=2).reshape(-1, 3)
    return np.stack((a, b, c))


def _mark_curved(tris: collision.Triangles, corner: np.ndarray) -> None:
    """Road triangles whose corners' normals differ across the road (the two corners on one
    ring: a, b of the first triangle of an interval, b, c of the second) carry them."""
    a, b, c = corner
    first = (np.arange(len(a)) % 2) == 0
    across = np.where(first[:, None], a - b, b - c)
    curved = (np.einsum("ij,ij->i", across, across) > CURVED_EPS) & (tris.kind == ROAD)
    aux = tris.aux
    aux[collision.NORMAL_A], aux[collision.NORMAL_B], aux[collision.NORMAL_C] = a.T, b.T, c.T
    aux[collision.CURVED] = curved


def _mark_lips(tris: collision.Triangles, chunk: Chunk) -> None:
    """Wall faces lower than LOW_WALL across the track (a wall of height 0, or one faded where
    a tube's edges meet) are kerbs: the car rolls over them instead of being pushed back."""
    a, b, c = chunk.a, chunk.b, chunk.c
    first = (np.arange(len(a)) % 2) == 0
    across = np.where(first[:, None], a - b, b - c)  # the face's profile edge, on one ring
    low = np.einsum("ij,ij->i", across, across) < LOW_WALL * LOW_WALL
    tris.aux[collision.LIP] = low & (tris.kind == WALL)


def _spheres(corners: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding spheres (box centre, farthest corner) of runs of triangles starting at starts."""
    lo = np.minimum.reduceat(corners.min(axis=1), starts, axis=0)
    hi = np.maximum.reduceat(corners.max(axis=1), starts, axis=0)
    center = 0.5 * (lo + hi)
    run = np.repeat(np.arange(len(starts)), np.diff(np.append(starts, len(corners))))
    d2 = ((corners - center[run][:, None, :]) ** 2).sum(axis=2).max(axis=1)
    return center, np.sqrt(np.maximum.reduceat(d2, starts))


@dataclass
class _Packed:
    tris: collision.Triangles
    starts: np.ndarray  # chunk k's triangles are tris[starts[k]:starts[k + 1]]


class _Grid:
    """Uniform grid hash of chunk spheres: cell → chunks whose sphere's box overlaps it."""

    def __init__(self, centers: np.ndarray, radii: np.ndarray):
        self.cell = max(8.0, 2.0 * float(np.median(radii)))
        lo = np.floor((centers - radii[:, None]) / self.cell).astype(np.int64)
        hi = np.floor((centers + radii[:, None]) / self.cell).astype(np.int64)
        cells: dict[tuple[int, int, int], list[int]] = {}
        for k in range(len(centers)):
            for key in _cells(lo[k].tolist(), hi[k].tolist()):
                cells.setdefault(key, []).append(k)
        self.cells = {key: np.array(v, dtype=np.int64) for key, v in cells.items()}
        self.empty = np.zeros(0, dtype=np.int64)

    def near(self, p0: np.ndarray, p1: np.ndarray, radius: float) -> np.ndarray:
        """Sorted chunks in the cells the box around p0, p1 (grown by radius) touches."""
        c = self.cell
        x0, x1 = p0.tolist(), p1.tolist()
        a = [math.floor((min(u, v) - radius) / c) for u, v in zip(x0, x1, strict=True)]
        b = [math.floor((max(u, v) + radius) / c) for u, v in zip(x0, x1, strict=True)]
        cells = self.cells
        found = [cells[key] for key in _cells(a, b) if key in cells]
        if not found:
            return self.empty
        return found[0] if len(found) == 1 else np.unique(np.concatenate(found))


def _cells(a: list[int], b: list[int]):
    for i in range(a[0], b[0] + 1):
        for j in range(a[1], b[1] + 1):
            for m in range(a[2], b[2] + 1):
                yield (i, j, m)
