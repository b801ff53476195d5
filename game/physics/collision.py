"""Segment and sphere tests against many triangles at once.

`Triangles` keeps, per triangle, ten precomputed planes whose dot products with a point say
everything the tests need, so one matrix product `project` evaluates them for all triangles
and for several points at once, and the rest is a few element-wise operations — no Python loop
per triangle, and few numpy calls per query:
- row 0, the face plane: N·x − D is the height of x above the triangle (N: outward unit normal);
- rows 1–3, barycentric planes: M_i·x − C_i is the barycentric coordinate of the vertex opposite
  edge i (edges AB, BC, CA), for any x (the height above the triangle does not change it), so
  x projects inside the triangle when all three are ≥ 0 — no angle sums;
- rows 4–6, edge parameters: E_i·x − F_i is where x projects along edge i (0 at its start,
  1 at its end), for the closest point when the projection falls outside;
- rows 7–9, the edge starts S_i, for squared distances |x − S_i|² = |x|² − 2 S_i·x + |S_i|².
Segments only cross front faces (the motion enters the solid through its outside), so a car
that starts outside the watertight track mesh never gets inside it, at any speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ROWS = 10
BARY_EPS = 1e-9  # a segment through the edge two triangles share hits at least one of them

# rows of `aux`
L2 = slice(0, 3)  # squared edge lengths
S2 = slice(3, 6)  # |S_i|²
KIND = 6  # sweep.ROAD / WALL / UNDERSIDE
TYPE = 7  # 0: triangle (a, b, b') of its interval, 1: (a, b', a') — which corners are ahead
SAMPLE = 8  # centre-line sample at the start of its interval
CHUNK = 9
# The driving surface's smooth normals at the corners a, b, c (the mesh's vertex normals), for
# a road that curves across (a curled cross-section); CURVED says whether to use them.
NORMAL_A, NORMAL_B, NORMAL_C = slice(10, 13), slice(13, 16), slice(16, 19)
CURVED = 19  # 1: a road triangle curved across; 0: flat across (the centre line's up holds)
LIP = 20  # 1: a wall too low to stop a car (a faded or zero-height wall): a kerb it rolls over
AUX = 21


@dataclass
class Triangles:
    """Per-triangle planes for one matrix product, and per-quantity rows (contiguous along the
    triangles, as numpy's element-wise operations are several times faster on those)."""

    planes: np.ndarray  # (T, 10, 3): N, M_0..2, E_0..2, S_0..2
    offsets: np.ndarray  # (10, T): D, C_0..2, F_0..2, 0, 0, 0
    aux: np.ndarray  # (AUX, T): see the row names above

    def __len__(self) -> int:
        return len(self.planes)

    def __getitem__(self, key: slice) -> Triangles:
        return Triangles(self.planes[key], self.offsets[:, key], self.aux[:, key])

    def take(self, rows: np.ndarray) -> Triangles:
        return Triangles(self.planes[rows], self.offsets[:, rows], self.aux[:, rows])

    @staticmethod
    def concatenate(parts: list[Triangles]) -> Triangles:
        return Triangles(np.concatenate([p.planes for p in parts]),
                         np.concatenate([p.offsets for p in parts], axis=1),
                         np.concatenate([p.aux for p in parts], axis=1))  # fmt: skip

    @property
    def kind(self) -> np.ndarray:
        return self.aux[KIND]

    @property
    def normal(self) -> np.ndarray:
        return self.planes[:, 0]

    def corners(self) -> np.ndarray:
        """(T, 3, 3): a, b, c."""
        return self.planes[:, 7:10]

    def project(self, points: np.ndarray) -> np.ndarray:
        """(10, k, T): every plane of every triangle dotted with each of k points (3, k)."""
        t = len(self.planes)
        flat = self.planes.reshape(t * ROWS, 3) @ points
        return np.ascontiguousarray(flat.reshape(t, ROWS, -1).transpose(1, 2, 0))


def pack(a: np.ndarray, b: np.ndarray, c: np.ndarray, kind=None, tri_type=None, sample=None,
         chunk=None) -> Triangles:  # fmt: skip
    """Triangles (a, b, c), counter-clockwise seen from their outside, ready for the tests."""
    t = len(a)
    n = np.cross(b - a, c - a)
    area2 = np.linalg.norm(n, axis=1)
    ok = area2 > 1e-12
    n[ok] /= area2[ok, None]
    starts = np.stack((a, b, c), axis=1)  # (t, 3 edges, 3)
    edges = np.stack((b - a, c - b, a - c), axis=1)
    inward = np.cross(n[:, None, :], edges)  # N × edge points into the triangle
    opposite = np.stack((c, a, b), axis=1)
    height = np.einsum("tij,tij->ti", opposite - starts, inward)
    m = inward / np.where(ok[:, None], height, 1.0)[:, :, None]
    m[~ok] = 0.0  # a degenerate triangle is never hit: its barycentric values are all −1
    cc = np.einsum("tij,tij->ti", starts, m)
    cc[~ok] = 1.0
    l2 = np.maximum(np.einsum("tij,tij->ti", edges, edges), 1e-300)
    e = edges / l2[:, :, None]
    planes = np.concatenate((n[:, None, :], m, e, starts), axis=1)
    offsets = np.zeros((ROWS, t))
    offsets[0] = np.einsum("ij,ij->i", n, a)
    offsets[1:4] = cc.T
    offsets[4:7] = np.einsum("tij,tij->ti", starts, e).T
    aux = np.zeros((AUX, t))
    aux[L2] = l2.T
    aux[S2] = np.einsum("tij,tij->ti", starts, starts).T
    for row, values in ((KIND, kind), (TYPE, tri_type), (SAMPLE, sample), (CHUNK, chunk)):
        if values is not None:
            aux[row] = values
    return Triangles(np.ascontiguousarray(planes), offsets, aux)


# --- segments -------------------------------------------------------------------------------
@dataclass
class Hit:
    t: float  # fraction of the segment where it first crosses a front face
    row: int  # the triangle
    point: np.ndarray
    bary: np.ndarray  # barycentric coordinates of the corners (a, b, c)


def segment_hits(tris: Triangles, origins: np.ndarray, deltas: np.ndarray,
                 allow: np.ndarray | None = None,
                 proj: np.ndarray | None = None) -> list[Hit | None]:  # fmt: skip
    """For each segment origin → origin + delta (R of them: (R, 3) each), its first crossing of
    a front face, or None. allow: optional (R, T) bool, the triangles each segment may hit.
    proj: `tris.project` of [origins.T | deltas.T] (more columns may follow), if already made.

    Continuous detection: the whole motion is one segment, so no speed passes a face.
    """
    r = len(origins)
    if proj is None:
        proj = tris.project(np.concatenate((origins.T, deltas.T), axis=1))
    t, bary = _crossings(tris, proj, r, allow)
    out: list[Hit | None] = []
    for j, k in enumerate(t.argmin(axis=1).tolist()):
        tk = float(t[j, k])
        if tk == math.inf:
            out.append(None)
            continue
        b = bary[:, j, k]  # opposite edges AB, BC, CA → corners c, a, b
        out.append(Hit(tk, k, origins[j] + tk * deltas[j], np.array((b[1], b[2], b[0]))))
    return out


def crossing_params(tris: Triangles, origin: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """(T,): where along origin → origin + delta each front face is crossed (inf: not)."""
    proj = tris.project(np.stack((origin, delta), axis=1))
    return _crossings(tris, proj, 1, None)[0][0]


def _crossings(tris: Triangles, proj: np.ndarray, r: int, allow):
    """(t (R, T), barycentric (3, R, T)) of each segment with each face plane."""
    height = proj[0, :r] - tris.offsets[0]  # of the origins above each face
    dn = proj[0, r : 2 * r]  # motion along the normal
    front = dn < -1e-12
    t = height / np.where(front, -dn, 1.0)
    bary = proj[1:4, :r] - tris.offsets[1:4, None] + t * proj[1:4, r : 2 * r]
    low = np.minimum(np.minimum(bary[0], bary[1]), bary[2])
    ok = front & (t >= 0.0) & (t <= 1.0) & (low >= -BARY_EPS)
    if allow is not None:
        ok &= allow
    return np.where(ok, t, np.inf), bary


# --- spheres --------------------------------------------------------------------------------
@dataclass
class Contact:
    depth: float  # how far the sphere reaches into the triangle: radius − distance
    normal: np.ndarray  # unit, from the triangle towards the sphere's centre
    point: np.ndarray  # closest point on the triangle
    row: int


def distances_sq(tris: Triangles, x: np.ndarray, proj: np.ndarray | None = None):
    """(d², height, edge parameter (3, T) clamped to the edge, inside): squared distance from x
    to every triangle, its height above each face, and where its closest point lies.
    proj: `tris.project` whose last column is x, if already made."""
    p = (tris.project(x[:, None]) if proj is None else proj)[:, -1]
    return _distances(tris, x, p, p[0] - tris.offsets[0])


def _distances(tris: Triangles, x: np.ndarray, p: np.ndarray, h: np.ndarray):
    off = tris.offsets
    bary = p[1:4] - off[1:4]
    inside = np.minimum(np.minimum(bary[0], bary[1]), bary[2]) >= 0.0
    u = p[4:7] - off[4:7]
    t = np.minimum(np.maximum(u, 0.0), 1.0)
    aux = tris.aux
    d2 = float(x @ x) - 2.0 * p[7:10] + aux[S2] + aux[L2] * (t * (t - 2.0 * u))
    edge = np.minimum(np.minimum(d2[0], d2[1]), d2[2])
    return np.where(inside, h * h, np.maximum(edge, 0.0)), h, t, inside


def closest_points(tris: Triangles, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(closest point of each triangle to x (T, 3), distance (T,))."""
    d2, h, t, inside = distances_sq(tris, x)
    corners = tris.corners()
    ends = np.roll(corners, -1, axis=1)
    on_edge = corners + t.T[:, :, None] * (ends - corners)  # (T, 3 edges, 3)
    diff = x - on_edge
    best = np.argmin(np.einsum("tij,tij->ti", diff, diff), axis=1)
    q = np.where(inside[:, None], x - h[:, None] * tris.normal,
                 on_edge[np.arange(len(tris)), best])  # fmt: skip
    return q, np.sqrt(d2)


def sphere_contact(tris: Triangles, center: np.ndarray, radius: float,
                   mask: np.ndarray | None = None,
                   proj: np.ndarray | None = None) -> Contact | None:  # fmt: skip
    """The triangle the sphere reaches deepest into (among those where mask is True), or None.
    proj: `tris.project` whose last column is the centre, if already made."""
    if len(tris) == 0:
        return None
    p = (tris.project(center[:, None]) if proj is None else proj)[:, -1]
    h = p[0] - tris.offsets[0]
    # The distance is at least the height above the face's plane: most triangles are out.
    near = np.abs(h) < radius
    if mask is not None:
        near &= mask
    if not near.any():
        return None
    d2, h, t, inside = _distances(tris, center, p, h)
    d2 = np.where(near, d2, np.inf)
    k = int(np.argmin(d2))
    if not float(d2[k]) < radius * radius:
        return None
    if inside[k]:
        q = center - float(h[k]) * tris.planes[k, 0]
    else:
        corners = tris.planes[k, 7:10]
        ends = np.roll(corners, -1, axis=0)
        pts = corners + t[:, k][:, None] * (ends - corners)
        diff = center - pts
        q = pts[int(np.argmin(np.einsum("ij,ij->i", diff, diff)))]
    diff = center - q
    dist = math.sqrt(float(diff @ diff))
    normal = diff / dist if dist > 1e-9 else tris.planes[k, 0].copy()
    return Contact(radius - dist, normal, q, k)
