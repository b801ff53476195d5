"""Concrete pillars under raised parts of the track, down to the ground.

Placed from the centre line every SPACING metres where the road is upright and more than
MIN_CLEARANCE above the ground, and only where no other part of the track runs underneath
(a pillar must not stand on the road it bridges). Built as one mesh in the track's vertex
format (concrete material) and redrawn whole: a few hundred boxes cost nothing to draw, and
rebuilding them after an edit is one vectorised pass. The ground is the world's, fixed while
the track is edited: a road lowered to or below it simply has no pillars there.
"""

from __future__ import annotations

import numpy as np

SPACING = 24.0  # metres of track between pillars
MIN_CLEARANCE = 1.5  # deck underside above the ground before a pillar is worth it
UPRIGHT = 0.85  # up·y above which the road counts as upright
HALF = 0.55  # half side of a pillar (m)
DECK = 0.6  # road surface to the deck's underside (game/track/sweep.py)
WALL_MATERIAL = 1.0


def pillar_sites(cl, ground_y: float) -> np.ndarray:
    """(n, 4): x, z, top y and yaw (radians) of each pillar."""
    if len(cl.s) < 2:
        return np.zeros((0, 4))
    want = np.arange(SPACING * 0.5, cl.length, SPACING)
    idx = np.clip(np.searchsorted(cl.s, want), 0, len(cl.s) - 1)
    pos, up, tan, width = cl.position[idx], cl.up[idx], cl.tangent[idx], cl.width[idx]
    top = pos[:, 1] - DECK / np.maximum(up[:, 1], 1e-3)
    ok = (up[:, 1] > UPRIGHT) & (top - ground_y > MIN_CLEARANCE)
    idx, pos, tan, width, top = idx[ok], pos[ok], tan[ok], width[ok], top[ok]
    if not len(idx):
        return np.zeros((0, 4))
    # Another part of the track below the site, within its half width: no pillar there.
    # In blocks of sites, so a very long track does not need a sites x samples matrix at once.
    keep = np.ones(len(idx), dtype=bool)
    plan = cl.position[:, [0, 2]]
    for b in range(0, len(idx), 64):
        sl = slice(b, b + 64)
        d_plan = np.linalg.norm(pos[sl, None, :][:, :, [0, 2]] - plan[None], axis=2)
        lower = cl.position[None, :, 1] < top[sl, None] - 1.0
        near = d_plan < 0.5 * cl.width[None, :] + 0.5 * width[sl, None] + 2.0
        ds = np.abs(cl.s[None, :] - cl.s[idx[sl]][:, None])
        if cl.closed:
            ds = np.minimum(ds, cl.length - ds)
        keep[sl] = ~np.any(lower & near & (ds > 2.0 * width[sl, None] + 10.0), axis=1)
    yaw = np.arctan2(tan[keep, 0], tan[keep, 2])
    return np.column_stack((pos[keep, 0], pos[keep, 2], top[keep], yaw))


def pillar_mesh(sites: np.ndarray, ground_y: float):
    """Track-format vertices (positions, normals, uv, material) and triangles of the boxes."""
    n = len(sites)
    if not n:
        return (np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32),
                np.zeros((0, 2), np.float32), np.zeros(0, np.float32),
                np.zeros((0, 3), np.uint32))  # fmt: skip
    # Four side faces, 4 vertices each; the tops are hidden under the deck, the bottoms stand
    # on the ground (which hides nothing, ground.py: so not an inch below it).
    corners = np.array([(-1, -1), (1, -1), (1, 1), (-1, 1)], dtype=np.float64) * HALF
    c, s = np.cos(sites[:, 3]), np.sin(sites[:, 3])
    rot = np.stack((np.stack((c, s), -1), np.stack((-s, c), -1)), -2)  # (n, 2, 2)
    plan = np.einsum("ij,njk->nik", corners, rot) + sites[:, None, :2]  # (n, 4, 2)
    bottom = ground_y
    pos, nrm, uv = [], [], []
    for f in range(4):
        a, b = plan[:, f], plan[:, (f + 1) % 4]
        edge = b - a
        out = np.stack((edge[:, 1], -edge[:, 0]), -1)
        out /= np.linalg.norm(out, axis=1, keepdims=True)
        quad = np.stack((np.column_stack((a[:, 0], np.full(n, bottom), a[:, 1])),
                         np.column_stack((b[:, 0], np.full(n, bottom), b[:, 1])),
                         np.column_stack((b[:, 0], sites[:, 2], b[:, 1])),
                         np.column_stack((a[:, 0], sites[:, 2], a[:, 1]))), 1)  # fmt: skip
        pos.append(quad)
        nrm.append(np.repeat(np.column_stack((out[:, 0], np.zeros(n), out[:, 1]))[:, None], 4, 1))
        height = sites[:, 2] - bottom
        uv.append(np.stack((np.stack((np.zeros(n), np.zeros(n)), -1),
                            np.stack((np.ones(n), np.zeros(n)), -1),
                            np.stack((np.ones(n), height), -1),
                            np.stack((np.zeros(n), height), -1)), 1))  # fmt: skip
    pos = np.concatenate(pos, axis=1).reshape(-1, 3)
    nrm = np.concatenate(nrm, axis=1).reshape(-1, 3)
    uv = np.concatenate(uv, axis=1).reshape(-1, 2)
    base = (np.arange(n * 4) * 4)[:, None]
    quads = np.array([(0, 1, 2), (0, 2, 3)])
    tris = (base[:, None, :] + quads[None]).reshape(-1, 3)
    # Wind each triangle to face its normal.
    p0, p1, p2 = pos[tris[:, 0]], pos[tris[:, 1]], pos[tris[:, 2]]
    flip = np.einsum("ij,ij->i", np.cross(p1 - p0, p2 - p0), nrm[tris[:, 0]]) < 0
    tris[flip] = tris[flip][:, ::-1]
    return (pos.astype(np.float32), nrm.astype(np.float32), uv.astype(np.float32),
            np.full(len(pos), WALL_MATERIAL, np.float32), tris.astype(np.uint32))  # fmt: skip
