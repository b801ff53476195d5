"""The cross-section and its sweep along the samples into a solid, outward-wound mesh.

The profile is a closed polygon in the frame's (right, up) plane: the road surface, a wall on
each side (inner face, top, outer face) and the underside. Road vertices sit on the edges of the
road, so the road stretches with the width; wall vertices are *offset* from the road edges, so
walls move with the width but keep their shape. Every profile edge has its own two vertices,
which makes normals hard at the profile's corners and smooth along the track.

A track whose points all keep the flat road and the version-1 walls is swept with the flat
profile below (FLAT: one road face, 8 edges); any other track with the curled profile of
profile.py (ARC) at every sample, so rings of any curl, wall height and transition connect.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import profile
from .profile import CAP, DECK_DEPTH, ROAD, UNDERSIDE, WALL, WALL_THICKNESS, Layout

WALL_HEIGHT = 1.0
ARC = profile.ARC

# Corners: (side of the road they follow, offset from that edge, height above the road).
_CORNERS = np.array(
    [
        (-1, 0.0, 0.0),
        (1, 0.0, 0.0),
        (1, 0.0, WALL_HEIGHT),
        (1, WALL_THICKNESS, WALL_HEIGHT),
        (1, WALL_THICKNESS, -DECK_DEPTH),
        (-1, -WALL_THICKNESS, -DECK_DEPTH),
        (-1, -WALL_THICKNESS, WALL_HEIGHT),
        (-1, 0.0, WALL_HEIGHT),
    ]
)
# Profile edges, clockwise in (right, up): the outward normal is the edge direction's left normal.
_EDGES = [(0, 1, ROAD), (1, 2, WALL), (2, 3, WALL), (3, 4, WALL), (4, 5, UNDERSIDE),
          (5, 6, WALL), (6, 7, WALL), (7, 0, WALL)]  # fmt: skip


def _build_profile():
    side, off, y, nrm, u, kind = [], [], [], [], [], []
    for a, b, k in _EDGES:
        ca, cb = _CORNERS[a], _CORNERS[b]
        # direction with a reference half width of 1 (the normal does not depend on it)
        d = np.array([cb[0] + cb[1] - ca[0] - ca[1], cb[2] - ca[2]])
        d /= np.linalg.norm(d)
        n = (-d[1], d[0])
        for c, uu in ((ca, 0.0), (cb, 1.0)):
            side.append(c[0])
            off.append(c[1])
            y.append(c[2])
            nrm.append(n)
            u.append(uu)
            kind.append(k)
    return (np.array(side), np.array(off), np.array(y), np.array(nrm), np.array(u),
            np.array(kind, dtype=np.uint8))  # fmt: skip


PROFILE_SIDE, PROFILE_OFFSET, PROFILE_Y, PROFILE_NORMAL, PROFILE_U, PROFILE_KIND = _build_profile()
RING = len(PROFILE_SIDE)  # vertices per cross-section
EDGE_KIND = np.array([k for _, _, k in _EDGES], dtype=np.int8)
# the road and both walls' inner faces (edges 0, 1 and 7) are what a car on the road touches
FLAT = Layout("flat", EDGE_KIND, (0, 1, 7))
TRIS_PER_INTERVAL = FLAT.tris_per_interval  # of the flat profile; ARC.tris_per_interval curled

# End caps: the profile polygon split into triangles (it is not convex: a U with a slab).
_CAP_TRIS = np.array([(1, 2, 3), (1, 3, 4), (0, 1, 4), (0, 4, 5), (0, 5, 6), (0, 6, 7)])


def _cap_orientation() -> np.ndarray:
    """Cap triangles ordered counter-clockwise in (right, up), i.e. facing -T."""
    xy = np.stack((_CORNERS[:, 0] + _CORNERS[:, 1], _CORNERS[:, 2]), 1)
    p, q, r = xy[_CAP_TRIS[:, 0]], xy[_CAP_TRIS[:, 1]], xy[_CAP_TRIS[:, 2]]
    cross = (q - p)[:, 0] * (r - p)[:, 1] - (q - p)[:, 1] * (r - p)[:, 0]
    tris = _CAP_TRIS.copy()
    flip = cross < 0
    tris[flip] = tris[flip][:, ::-1]
    return tris


CAP_TRIS_BACK = _cap_orientation()  # facing -T: the start of an open track
CAP_TRIS_FRONT = CAP_TRIS_BACK[:, ::-1].copy()  # facing +T: its end


@dataclass
class Mesh:
    positions: np.ndarray  # (V, 3) float32
    normals: np.ndarray  # (V, 3) float32
    uv: np.ndarray  # (V, 2) float32: u across the face, v = arc length in metres
    material: np.ndarray  # (V,) uint8: ROAD, WALL, UNDERSIDE, CAP
    indices: np.ndarray  # (F, 3) uint32, outward counter-clockwise

    @staticmethod
    def concatenate(meshes: list[Mesh]) -> Mesh:
        offsets = np.cumsum([0] + [len(m.positions) for m in meshes[:-1]])
        return Mesh(
            np.concatenate([m.positions for m in meshes]),
            np.concatenate([m.normals for m in meshes]),
            np.concatenate([m.uv for m in meshes]),
            np.concatenate([m.material for m in meshes]),
            np.concatenate(
                [m.indices + np.uint32(o) for m, o in zip(meshes, offsets, strict=True)]
            ),
        )


def ring_positions(position, right, up, width) -> np.ndarray:
    """(n, RING, 3) float64 vertex positions of the cross-sections."""
    x = PROFILE_SIDE[None, :] * (0.5 * width)[:, None] + PROFILE_OFFSET[None, :]
    return (
        position[:, None, :]
        + x[:, :, None] * right[:, None, :]
        + PROFILE_Y[None, :, None] * up[:, None, :]
    )


_templates: dict[str, tuple[int, np.ndarray]] = {}


def strip_indices(intervals: int, layout: Layout = FLAT) -> np.ndarray:
    """Triangle indices of a run of `intervals` ring intervals: a slice of a cached template."""
    have, indices = _templates.get(layout.name, (0, None))
    if intervals > have:
        size = max(intervals, 2 * have, 256)
        indices = ((np.arange(size, dtype=np.uint32) * layout.ring)[:, None, None]
                   + layout.strip[None].astype(np.uint32)).reshape(-1, 3)  # fmt: skip
        indices.setflags(write=False)  # shared by every segment's mesh
        _templates[layout.name] = (size, indices)
    return indices[: intervals * layout.tris_per_interval]


def sweep(position, right, up, width, s, cap_start=False, cap_end=False, curl=None, walls=None):
    """Mesh of one run of cross-sections, and its float64 ring positions (for collision).

    curl (n,) radians and walls (n, 2) metres give the curled profile; without them the flat
    one (the version-1 road, exactly as it always was)."""
    if curl is not None:
        return _sweep_arc(position, right, up, width, s, cap_start, cap_end, curl, walls)
    n = len(position)
    rings = ring_positions(position, right, up, width)
    normals = (
        PROFILE_NORMAL[None, :, 0, None] * right[:, None, :]
        + PROFILE_NORMAL[None, :, 1, None] * up[:, None, :]
    )
    uv = np.empty((n, RING, 2), np.float32)
    uv[:, :, 0] = PROFILE_U[None, :]
    uv[:, :, 1] = s[:, None]
    parts = [(rings.reshape(-1, 3), normals.reshape(-1, 3), uv.reshape(-1, 2),
              np.tile(PROFILE_KIND, n), strip_indices(n - 1))]  # fmt: skip
    count = n * RING
    for enabled, i, tris, sign in ((cap_start, 0, CAP_TRIS_BACK, -1.0),
                                   (cap_end, n - 1, CAP_TRIS_FRONT, 1.0)):  # fmt: skip
        if not enabled:
            continue
        corner_pos = _corner_positions(position[i], right[i], up[i], width[i])
        tangent = np.cross(up[i], right[i])
        parts.append((
            corner_pos,
            np.broadcast_to(sign * tangent, corner_pos.shape),
            np.column_stack((_CORNERS[:, 0] * 0.5 + 0.5, np.full(len(_CORNERS), s[i]))),
            np.full(len(_CORNERS), CAP, dtype=np.uint8),
            (tris + count).astype(np.uint32),
        ))  # fmt: skip
        count += len(_CORNERS)
    return _assemble(parts), rings


def _assemble(parts: list[tuple]) -> Mesh:
    """One mesh of the strip and its caps: (positions, normals, uv, material, indices) each."""
    if len(parts) == 1:  # no caps: no concatenation
        pos, nrm, tex, material, indices = parts[0]
        return Mesh(pos.astype(np.float32), nrm.astype(np.float32), tex, material, indices)
    return Mesh(
        np.concatenate([p[0] for p in parts]).astype(np.float32),
        np.concatenate([p[1] for p in parts]).astype(np.float32),
        np.concatenate([p[2] for p in parts]).astype(np.float32),
        np.concatenate([p[3] for p in parts]).astype(np.uint8),
        np.concatenate([p[4] for p in parts]).astype(np.uint32),
    )


def _corner_positions(position, right, up, width) -> np.ndarray:
    x = _CORNERS[:, 0] * 0.5 * width + _CORNERS[:, 1]
    return position[None] + x[:, None] * right[None] + _CORNERS[:, 2, None] * up[None]


def _sweep_arc(position, right, up, width, s, cap_start, cap_end, curl, walls):
    """The curled profile (profile.py) swept along the samples: same layout rules as the flat
    one (each profile edge its own two vertices, strip triangles, optional end caps)."""
    n = len(position)
    xy, ring2, normal2 = profile.section(width, curl, walls)
    ring = ARC.ring
    frame = np.stack((right, up), axis=1)  # (n, 2, 3): (right, up) plane → world
    both = np.concatenate((ring2, normal2), axis=1) @ frame  # positions, normals: one product
    rings = position[:, None, :] + both[:, :ring]
    normals = both[:, ring:]
    uv = np.empty((n, ring, 2), np.float32)
    uv[:, :, 0] = profile.RING_U[None, :]
    uv[:, :, 1] = s[:, None]
    parts = [(rings.reshape(-1, 3), normals.reshape(-1, 3), uv.reshape(-1, 2),
              np.tile(profile.RING_KIND, n), strip_indices(n - 1, ARC))]  # fmt: skip
    count = n * ring
    span = width + 2.0 * WALL_THICKNESS
    for enabled, i, tris, sign in ((cap_start, 0, profile.CAP_TRIS_BACK, -1.0),
                                   (cap_end, n - 1, profile.CAP_TRIS_FRONT, 1.0)):  # fmt: skip
        if not enabled:
            continue
        corners = xy[i]
        corner_pos = (position[i][None] + corners[:, 0, None] * right[i][None]
                      + corners[:, 1, None] * up[i][None])  # fmt: skip
        tangent = np.cross(up[i], right[i])
        parts.append((
            corner_pos,
            np.broadcast_to(sign * tangent, corner_pos.shape),
            np.column_stack((corners[:, 0] / span[i] + 0.5, np.full(len(corners), s[i]))),
            np.full(len(corners), CAP, dtype=np.uint8),
            (tris + count).astype(np.uint32),
        ))  # fmt: skip
        count += len(corners)
    return _assemble(parts), rings
