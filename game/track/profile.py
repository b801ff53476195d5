"""The curled cross-section: a circular arc of road with a wall at each end, over a deck.

The road is an arc of angle `curl` whose length is the width, centred on the centre line and
bending toward the road's up: 0 is the flat road, 180 a half-pipe, 360 a tube. In the frame's
(right, up) plane, as a complex number x + iy, the arc point at arc length a from the centre
(−w/2 ≤ a ≤ w/2) is

    φ = curl · a / w,   x + iy = 2r · sin(φ/2) · e^(iφ/2)   with the radius r = w / curl

(that is r·sin φ + i·r·(1 − cos φ), without its cancellation near φ = 0; a curl of 0 counts
as 1e-12 radians, which puts the flat road's points where they belong to well under 1e-9 m). The
deck under it is an outer skin offset by the deck depth along the arc's normals, so a tube is a
thick-walled pipe. Each wall is the flat road's wall block in the frame of its arc end: it
stands perpendicular to the road there and keeps its shape as the curl changes.

Where the arc's ends come together the walls fade: each block shrinks (height and thickness
together, never below a lip of MIN_LIP) just enough to stay on its own side of the plane through
the centre line and the arc's middle, so the blocks never overlap each other or the road. For
the solid to stay one simple closed surface swept from a fixed polygon, the arc's ends never
quite touch: its angle stops TUBE_GAP (2 cm) of arc short of 360° — 0.6° on a 12 m road — and
the two lips there stay at least SEAM_GAP apart, while the arc's length stays the width.

The ring has a fixed layout at every curl (ARC_EDGES road facets, 3 edges per wall, the skin),
so rings of any curl connect. Every profile edge has its own two vertices: normals are smooth
across the road and across the skin (the arc's normals), hard at the corners.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

ROAD, WALL, UNDERSIDE, CAP = 0, 1, 2, 3
WALL_THICKNESS = 0.6
DECK_DEPTH = 0.6

ARC_EDGES = 12  # road facets: 30° each on a full tube
MIN_LIP = 0.005  # metres: the smallest wall (height 0, or faded out): never a zero-area face
SEAM_GAP = 0.005  # metres at least between the two wall blocks where the arc's ends meet
TUBE_GAP = 2.0 * (MIN_LIP + SEAM_GAP)  # metres of arc a full curl leaves open: room for both


@dataclass(frozen=True, eq=False)
class Layout:
    """The ring layout of a cross-section: its edges in order round the profile (clockwise
    in (right, up)), each with two vertices of its own."""

    name: str
    edge_kind: np.ndarray  # (E,) int8: ROAD, WALL or UNDERSIDE per profile edge
    drive_edges: tuple[int, ...]  # the edges a car on the road can touch: road, inner walls

    @property
    def edges(self) -> int:
        return len(self.edge_kind)

    @property
    def ring(self) -> int:  # vertices per cross-section
        return 2 * self.edges

    @property
    def tris_per_interval(self) -> int:
        return 2 * self.edges

    @cached_property
    def strip(self) -> np.ndarray:
        """Two triangles per profile edge between ring i and ring i+1, outward
        (counter-clockwise seen from outside): (A, B, B') and (A, B', A')."""
        a = 2 * np.arange(self.edges)
        b = a + 1
        r = self.ring
        return np.stack((np.stack((a, b, b + r), 1), np.stack((a, b + r, a + r), 1)),
                        1).reshape(-1, 3)  # fmt: skip

    @cached_property
    def strip_kind(self) -> np.ndarray:  # (tris_per_interval,) kind of each strip triangle
        return np.repeat(self.edge_kind, 2)

    @cached_property
    def strip_drive(self) -> np.ndarray:  # (tris_per_interval,) bool: a drive edge's triangle
        return np.repeat(np.isin(np.arange(self.edges), self.drive_edges), 2)


# --- the curled profile's polygon ----------------------------------------------------------
# Polygon vertices in order: arc points P0..PN (left to right), the right wall (inner top,
# outer top, outer bottom), the skin SN..S0 (under the arc), the left wall (outer bottom, outer
# top, inner top). Edge e runs from vertex e to vertex e+1 (the last back to P0).
_N = ARC_EDGES
_P = np.arange(_N + 1)  # arc points
_WR = _N + 1 + np.arange(3)  # right wall: inner top, outer top, outer bottom
_S = (2 * _N + 4) - np.arange(_N + 1)  # _S[k]: skin point under arc point k
_WL = 2 * _N + 5 + np.arange(3)  # left wall: outer bottom, outer top, inner top
POLYGON = 2 * _N + 8  # vertices (= edges) of the profile polygon
_RIGHT_INNER, _LEFT_INNER = _N, POLYGON - 1
_kinds = np.full(POLYGON, UNDERSIDE, dtype=np.int8)
_kinds[:_N] = ROAD
_kinds[[_N, _N + 1, _N + 2, POLYGON - 3, POLYGON - 2, POLYGON - 1]] = WALL
ARC = Layout("arc", _kinds, tuple(range(_N)) + (_RIGHT_INNER, _LEFT_INNER))
# Ring vertex j is polygon vertex _RING_POLY[j]: edge e owns (e, e + 1).
_RING_POLY = np.stack((np.arange(POLYGON), (np.arange(POLYGON) + 1) % POLYGON), 1).reshape(-1)
_FRACTION = np.arange(_N + 1) / _N - 0.5  # arc points: a / w


def arc_angle(curl_rad: np.ndarray, width: np.ndarray) -> np.ndarray:
    """The arc's angle: the curl (0 counts as 1e-12, the flat road's limit), stopped short of
    a full turn by the seam between the lips."""
    limit = (2.0 * np.pi) * width / (width + TUBE_GAP)  # the arc r·(2π − limit) = TUBE_GAP
    return np.minimum(np.maximum(curl_rad, 1e-12), limit)


def _normal_table() -> np.ndarray:
    """Every ring vertex's normal is one of the arc's normals n_k (k = 0..N), its directions
    d_k (k + N + 1), or one of those reversed (+ 2N + 2): its index in that table."""
    n_, d_ = (lambda k: k), (lambda k: _N + 1 + k)
    neg = 2 * _N + 2
    faces = [(n_(k), n_(k + 1)) for k in range(_N)]  # road: smooth
    faces += [(neg + d_(_N),) * 2, (n_(_N),) * 2, (d_(_N),) * 2]  # right wall: inner, top, outer
    faces += [(neg + n_(_N),) * 2]  # outer bottom to the skin: the skin's normal
    faces += [(neg + n_(k), neg + n_(k - 1)) for k in range(_N, 0, -1)]  # skin: smooth
    faces += [(neg + n_(0),) * 2]
    faces += [(neg + d_(0),) * 2, (n_(0),) * 2, (d_(0),) * 2]  # left wall: outer, top, inner
    return np.array(faces).reshape(-1)


_NORMAL_INDEX = _normal_table()
_OUTWARD = np.array([1.0, -1.0])[None, :]  # right end: along the arc; left: against it
_SKIN = slice(_N + 4, 2 * _N + 5)  # the skin's points in the polygon (S_N first)


def section(width, curl_rad, walls):
    """The profile at n samples in the frame's (right, up) plane: (polygon (n, POLYGON, 2),
    ring positions (n, RING, 2), ring normals (n, RING, 2)). width (n,), curl_rad (n,)
    radians, walls (n, 2) left and right heights in metres.

    Points of the plane are complex numbers x + iy here (one operation moves both). With
    h = e^(iφ/2), the arc point r·(sin φ, 1 − cos φ) is 2r·sin(φ/2)·h (exact near φ = 0), the
    arc's direction there is h² and its normal i·h².
    """
    n = len(width)
    theta = arc_angle(curl_rad, width)
    half = np.exp((0.5j * theta)[:, None] * _FRACTION[None, :])  # (n, N+1)
    table = np.empty((n, 4 * _N + 4), np.complex128)  # normals n_k, directions d_k, reversed
    direction = table[:, _N + 1 : 2 * _N + 2]
    np.multiply(half, half, out=direction)
    normal = table[:, : _N + 1]
    np.multiply(direction, 1j, out=normal)
    np.negative(table[:, : 2 * _N + 2], out=table[:, 2 * _N + 2 :])
    polygon = np.empty((n, POLYGON), np.complex128)
    arc = polygon[:, : _N + 1]
    np.multiply((2.0 * width / theta)[:, None] * half.imag, half, out=arc)
    polygon[:, _SKIN] = (arc - DECK_DEPTH * normal)[:, ::-1]
    # The wall blocks, right then left: outward along the arc at each end, its normal there.
    ends = arc[:, _N::-_N]  # (n, 2): right, left
    n_end = normal[:, _N::-_N]
    t_end = table[:, 2 * _N + 1 : _N : -_N] * _OUTWARD
    height, thick = _wall_sizes(arc[:, _N].real, direction[:, _N].imag, direction[:, _N].real,
                                walls[:, ::-1])  # fmt: skip
    corners = np.empty((n, 3, 2), np.complex128)  # inner top, outer top, outer bottom
    inner = corners[:, 0] = ends + height * n_end
    across = thick * t_end
    corners[:, 1] = inner + across
    corners[:, 2] = ends + across - DECK_DEPTH * n_end
    polygon[:, _N + 1 : _N + 4] = corners[:, :, 0]
    polygon[:, 2 * _N + 5 :] = corners[:, ::-1, 1]
    ring = np.take(polygon, _RING_POLY, axis=1)
    normals = np.take(table, _NORMAL_INDEX, axis=1)
    return _xy(polygon), _xy(ring), _xy(normals)


def _xy(z: np.ndarray) -> np.ndarray:
    """Complex points (n, m) as (n, m, 2) float64 x, y: the same memory."""
    return z.view(np.float64).reshape(*z.shape, 2)


def _wall_sizes(end_x, s, c, walls):
    """(height, thickness), each (n, 2) in the order of `walls`, of the wall blocks after fading.

    A block of height H and thickness T at the right end has its leftmost corner at
    x = (r − H)·sin φe + min(0, T·cos φe); it must stay at least half the seam right of x = 0
    (the left block is its mirror image). Both sizes grow from MIN_LIP toward their full size
    by one factor, the largest that fits.
    """
    c_neg = np.minimum(c, 0.0)[:, None]
    room = (end_x - MIN_LIP * s - 0.5 * SEAM_GAP)[:, None] + c_neg * MIN_LIP
    h_extra = np.maximum(walls - MIN_LIP, 0.0)
    t_extra = WALL_THICKNESS - MIN_LIP
    need = h_extra * s[:, None] - c_neg * t_extra
    fade = np.minimum(room / np.maximum(need, 1e-12), 1.0)  # need 0: nothing to fade
    np.maximum(fade, 0.0, out=fade)
    return MIN_LIP + fade * h_extra, MIN_LIP + fade * t_extra


def _u_template() -> np.ndarray:
    """Texture u per ring vertex: across the road from left (0) to right (1), across the skin
    likewise, 0 to 1 across each wall face."""
    u = np.tile(np.array([0.0, 1.0]), POLYGON)
    u[0 : 2 * _N : 2] = np.arange(_N) / _N
    u[1 : 2 * _N : 2] = np.arange(1, _N + 1) / _N
    skin_first = _N + 3  # edge index of outer bottom → S_N
    m = _N + 2  # skin edges
    k = np.arange(m)
    u[2 * skin_first : 2 * (skin_first + m) : 2] = k / m
    u[2 * skin_first + 1 : 2 * (skin_first + m) : 2] = (k + 1) / m
    u.setflags(write=False)
    return u


RING_U = _u_template()
RING_KIND = np.repeat(ARC.edge_kind, 2).astype(np.uint8)  # material per ring vertex


def _cap_triangles() -> np.ndarray:
    """The polygon split into triangles: a quad between each arc facet and the skin under
    it, and a fan over each wall block (with the skin point under the arc's end)."""
    tris = []
    for k in range(_N):
        tris += [(_P[k], _P[k + 1], _S[k + 1]), (_P[k], _S[k + 1], _S[k])]
    e_r, e_l = _P[-1], _P[0]
    tris += [(e_r, _WR[0], _WR[1]), (e_r, _WR[1], _WR[2]), (e_r, _WR[2], _S[-1])]
    tris += [(e_l, _WL[2], _WL[1]), (e_l, _WL[1], _WL[0]), (e_l, _WL[0], _S[0])]
    tris = np.array(tris)
    # Orient each counter-clockwise in (right, up) on a reference profile, i.e. facing -T
    # (the triangulation stays valid at every curl, so its orientation never flips).
    xy = section(np.array([12.0]), np.array([0.0]), np.array([[1.0, 1.0]]))[0][0]
    p, q, r = xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]]
    cross = (q - p)[:, 0] * (r - p)[:, 1] - (q - p)[:, 1] * (r - p)[:, 0]
    tris[cross < 0] = tris[cross < 0][:, ::-1]
    return tris


CAP_TRIS_BACK = _cap_triangles()  # facing -T: the start of an open track
CAP_TRIS_FRONT = CAP_TRIS_BACK[:, ::-1].copy()  # facing +T: its end
