"""The curled cross-section: a circular arc of road with a wall at each end, over a deck.

The road is an arc of angle `curl` whose length is the width, centred on the centre line and
bending toward the road's up: 0 is the flat road, 180 a half-pipe, 360 a tube. In the frame's
(right, up) plane the arc point at arc length a from the centre (−w/2 ≤ a ≤ w/2) is

    φ = curl · a / w,   x = a · sin(φ)/φ,   y = a · (φ/2) · (sin(φ/2)/(φ/2))²

(r·sin φ and r·(1 − cos φ) for the radius r = w / curl, written so that curl 0 is exact). The
deck under it is an outer skin offset by the deck depth along the arc's normals, so a tube is a
thick-walled pipe. Each wall is the flat road's wall block in the frame of its arc end: it
stands perpendicular to the road there and keeps its shape as the curl changes.

Where the arc's ends come together the walls fade: each block shrinks (height and thickness
together, never below a lip of MIN_LIP) just enough to stay on its own side of the plane through
the centre line and the arc's middle, so the blocks never overlap each other or the road. For
the solid to stay one simple closed surface swept from a fixed polygon, the arc's ends never
quite touch: its angle stops a hair short of 360° (SEAM_GAP between the two lips, about
0.2° on a 12 m road) while its length stays the width.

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
SEAM_GAP = 0.005  # metres kept between the two lips where the arc's ends meet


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


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x) / x, exactly 1 at 0."""
    return np.sinc(x / np.pi)


def arc_angle(curl_rad: np.ndarray, width: np.ndarray) -> np.ndarray:
    """The arc's angle: the curl, stopped short of a full turn by the seam between the lips."""
    limit = 2.0 * np.pi / (1.0 + 4.0 * (MIN_LIP + SEAM_GAP) / width)
    return np.clip(curl_rad, 0.0, limit)


def section(width, curl_rad, walls):
    """The profile at n samples: (xy (n, POLYGON, 2), normals (n, RING, 2), u (n, RING)), in
    the frame's (right, up) plane. width (n,), curl_rad (n,) radians, walls (n, 2) metres."""
    n = len(width)
    theta = arc_angle(curl_rad, width)
    phi = theta[:, None] * _FRACTION[None, :]  # (n, N+1)
    a = width[:, None] * _FRACTION[None, :]
    half = 0.5 * phi
    sin_p, cos_p = np.sin(phi), np.cos(phi)
    xy = np.empty((n, POLYGON, 2))
    px = xy[:, _P, 0] = a * _sinc(phi)
    py = xy[:, _P, 1] = a * half * _sinc(half) ** 2
    xy[:, _S, 0] = px + DECK_DEPTH * sin_p  # the skin: P - D·n with n = (-sin φ, cos φ)
    xy[:, _S, 1] = py - DECK_DEPTH * cos_p
    s, c = sin_p[:, -1], cos_p[:, -1]  # at the right end; the left end is its mirror image
    lips = _wall_sizes(px[:, -1], s, c, walls)
    for side, (h, t) in enumerate(lips):
        sign = 1.0 if side == 1 else -1.0  # right: +x; the left wall is mirrored in x
        ex, ey = sign * px[:, -1], py[:, -1]
        tx, ty = sign * c, s  # outward along the arc at that end
        nx, ny = -sign * s, c  # the arc's normal there (toward the road's up)
        inner = (ex + h * nx, ey + h * ny)
        outer = (inner[0] + t * tx, inner[1] + t * ty)
        bottom = (ex + t * tx - DECK_DEPTH * nx, ey + t * ty - DECK_DEPTH * ny)
        order = (inner, outer, bottom) if side == 1 else (bottom, outer, inner)
        for idx, (vx, vy) in zip(_WR if side == 1 else _WL, order, strict=True):
            xy[:, idx, 0], xy[:, idx, 1] = vx, vy
    return xy, _normals(sin_p, cos_p), _U


def _wall_sizes(end_x, s, c, walls):
    """(height, thickness) of the left and right wall blocks after fading.

    A block of height H and thickness T at the right end has its leftmost corner at
    x = (r − H)·sin φe + min(0, T·cos φe); it must stay at least half the seam right of x = 0.
    Both sizes scale from MIN_LIP toward their full size by one factor, the largest that fits.
    """
    c_neg = np.minimum(c, 0.0)
    room = end_x - MIN_LIP * s + c_neg * MIN_LIP - 0.5 * SEAM_GAP
    t_extra = WALL_THICKNESS - MIN_LIP
    out = []
    for side in (0, 1):
        h_extra = np.maximum(walls[:, side] - MIN_LIP, 0.0)
        need = h_extra * s - c_neg * t_extra
        fade = np.ones_like(s)
        np.divide(room, need, out=fade, where=need > 1e-12)
        fade = np.clip(fade, 0.0, 1.0)
        out.append((MIN_LIP + fade * h_extra, MIN_LIP + fade * t_extra))
    return out


def _normals(sin_p, cos_p):
    """(n, RING, 2) vertex normals: the arc's own on the road and (reversed) on the skin,
    each wall face's on the walls."""
    n = len(sin_p)
    out = np.empty((n, ARC.ring, 2))
    road = np.stack((-sin_p, cos_p), axis=2)  # (n, N+1, 2)
    out[:, 0 : 2 * _N : 2] = road[:, :-1]  # edge k: from P_k to P_k+1
    out[:, 1 : 2 * _N : 2] = road[:, 1:]
    right, left = road[:, -1], road[:, 0]
    t_right = np.stack((right[:, 1], -right[:, 0]), axis=1)  # outward tangent at the right end
    t_left = np.stack((-left[:, 1], left[:, 0]), axis=1)
    e = _N
    for face in (-t_right, right, t_right):  # right wall: inner face, top, outer face
        out[:, 2 * e : 2 * e + 2] = face[:, None]
        e += 1
    out[:, 2 * e : 2 * e + 2] = -right[:, None]  # outer bottom to the skin: the skin's normal
    e += 1
    skin = -road[:, ::-1]  # S_N .. S_0
    out[:, 2 * e : 2 * (e + _N) : 2] = skin[:, :-1]
    out[:, 2 * e + 1 : 2 * (e + _N) : 2] = skin[:, 1:]
    e += _N
    out[:, 2 * e : 2 * e + 2] = -left[:, None]
    e += 1
    for face in (t_left, left, -t_left):  # left wall: outer face, top, inner face
        out[:, 2 * e : 2 * e + 2] = face[:, None]
        e += 1
    return out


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


_U = _u_template()
RING_KIND = np.repeat(ARC.edge_kind, 2).astype(np.uint8)  # material per ring vertex


def ring_xy(xy: np.ndarray) -> np.ndarray:
    """(n, RING, 2): the polygon's vertices as ring vertices (each edge its own two)."""
    return xy[:, _RING_POLY]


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
