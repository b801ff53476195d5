"""Chunks for racing: pieces about one track width long, each with a bounding sphere of all its
vertices and its triangles as arrays, ready for vectorised sphere–triangle tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sweep import _STRIP, EDGE_KIND, RING, TRIS_PER_INTERVAL


@dataclass
class Chunk:
    segment: int
    first_ring: int  # rings first_ring..last_ring (inclusive) of its segment
    last_ring: int
    tri_start: int  # its triangles in the segment mesh's index buffer
    tri_count: int
    center: np.ndarray  # (3,) bounding sphere of all its vertices
    radius: float
    a: np.ndarray  # (T, 3) float64 triangle corners
    b: np.ndarray
    c: np.ndarray
    normal: np.ndarray  # (T, 3) unit, outward
    kind: np.ndarray  # (T,) int8: sweep.ROAD, WALL or UNDERSIDE
    s0: float  # arc length range on the segment (local)
    s1: float


_STRIP_KIND = np.repeat(EDGE_KIND, 2)


def make_chunks(segment: int, rings: np.ndarray, s: np.ndarray, width: np.ndarray) -> list[Chunk]:
    """Cut one segment's swept rings (n, RING, 3) into chunks about one width long."""
    n = len(rings)
    # Chunk coordinate: arc length measured in track widths; one chunk per unit, rounded.
    ds = np.diff(s)
    w_mid = 0.5 * (width[1:] + width[:-1])
    c = np.concatenate(([0.0], np.cumsum(ds / w_mid)))
    count = max(1, int(round(c[-1])))
    mid = 0.5 * (c[1:] + c[:-1])
    chunk_of_interval = np.minimum((mid / max(c[-1], 1e-12) * count).astype(int), count - 1)
    bounds = np.flatnonzero(np.diff(chunk_of_interval)) + 1
    starts = np.concatenate(([0], bounds))
    ends = np.concatenate((bounds, [n - 1]))
    flat = rings.reshape(-1, 3)
    tri_local = _STRIP  # triangle template of one interval, indices into two rings
    out = []
    for i0, i1 in zip(starts.tolist(), ends.tolist(), strict=True):
        verts = flat[i0 * RING : (i1 + 1) * RING]
        lo, hi = verts.min(axis=0), verts.max(axis=0)
        center = 0.5 * (lo + hi)
        radius = float(np.sqrt(((verts - center) ** 2).sum(axis=1).max()))
        idx = ((np.arange(i1 - i0) * RING)[:, None, None] + tri_local[None]).reshape(-1, 3)
        a, b, cc = verts[idx[:, 0]], verts[idx[:, 1]], verts[idx[:, 2]]
        nrm = np.cross(b - a, cc - a)
        lens = np.linalg.norm(nrm, axis=1)
        nrm /= np.maximum(lens, 1e-300)[:, None]
        out.append(Chunk(
            segment=segment, first_ring=i0, last_ring=i1,
            tri_start=i0 * TRIS_PER_INTERVAL, tri_count=(i1 - i0) * TRIS_PER_INTERVAL,
            center=center, radius=radius, a=a, b=b, c=cc, normal=nrm,
            kind=np.tile(_STRIP_KIND, i1 - i0), s0=float(s[i0]), s1=float(s[i1]),
        ))  # fmt: skip
    return out
