"""Checks of the geometry promises (SPEC §3) on a built track: used by `gforce check` and tests.

Each check returns problems as one-line strings naming where on the track they are.
"""

from __future__ import annotations

import numpy as np

from .build import Centerline, TrackGeometry
from .frames import SIN45
from .sweep import Mesh

MAX_TURN_DEG_PER_M = 30.0
BANK_TOLERANCE = 0.01
MAX_SPACING = 2.0


def _where(cl: Centerline, i: int) -> str:
    return f"segments[{int(cl.segment[i])}] at {cl.s[i]:.1f} m"


def check_level(cl: Centerline) -> list[str]:
    """Promise 1: where the slope is at most 45°, the bank equals the roll (up or upside down)."""
    slope_cos = np.sqrt(np.maximum(0.0, 1.0 - cl.tangent[:, 1] ** 2))
    level = np.abs(cl.tangent[:, 1]) <= SIN45
    r = np.radians(cl.roll)
    want_u = slope_cos * np.cos(r)
    want_r = -slope_cos * np.sin(r)
    err = np.minimum(
        np.maximum(np.abs(cl.up[:, 1] - want_u), np.abs(cl.right[:, 1] - want_r)),
        np.maximum(np.abs(cl.up[:, 1] + want_u), np.abs(cl.right[:, 1] + want_r)),
    )
    bad = np.flatnonzero(level & (err > BANK_TOLERANCE))
    if len(bad):
        i = int(bad[0])
        return [f"{_where(cl, i)}: bank differs from the roll by {err[i]:.3f} on a level part"]
    return []


def turn_rates(cl: Centerline) -> tuple[np.ndarray, np.ndarray]:
    """Degrees per metre that U and R turn between consecutive samples (seam included)."""
    idx = np.arange(len(cl.s))
    nxt = (idx + 1) % len(idx) if cl.closed else idx[1:]
    idx = idx[: len(nxt)]
    dist = np.linalg.norm(cl.position[nxt] - cl.position[idx], axis=1)
    rates = []
    for v in (cl.up, cl.right):
        dots = np.clip(np.einsum("ij,ij->i", v[idx], v[nxt]), -1.0, 1.0)
        rates.append(np.degrees(np.arccos(dots)) / np.maximum(dist, 1e-9))
    return rates[0], rates[1]


def check_smooth(cl: Centerline) -> list[str]:
    """Promise 3: U and R turn by at most 30° per metre, joints and seam included."""
    ru, rr = turn_rates(cl)
    worst = np.maximum(ru, rr)
    i = int(np.argmax(worst))
    if worst[i] > MAX_TURN_DEG_PER_M:
        return [f"{_where(cl, i)}: the track turns {worst[i]:.0f}°/m there (at most 30°/m): "
                "make the turn wider or the roll change longer"]  # fmt: skip
    return []


def check_spacing(cl: Centerline) -> list[str]:
    """Promise 7: samples at most 2 m apart."""
    pos = np.concatenate((cl.position, cl.position[:1])) if cl.closed else cl.position
    gaps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    i = int(np.argmax(gaps))
    if gaps[i] > MAX_SPACING:
        return [f"{_where(cl, min(i, len(cl.s) - 1))}: samples {gaps[i]:.2f} m apart (at most 2)"]
    return []


def check_folds(geom: TrackGeometry) -> list[str]:
    """No folds: every corner of the cross-section moves forward from one sample to the next."""
    for k, g in enumerate(geom.segments):
        rings = g.rings
        step = rings[1:] - rings[:-1]  # (n-1, RING, 3)
        t = g.samples.tangent
        t_mid = t[1:] + t[:-1]
        ahead = np.einsum("ijk,ik->ij", step, t_mid)
        bad = np.argwhere(ahead <= 0.0)
        if len(bad):
            i = int(bad[0, 0])
            return [f"segments[{k}] at {g.s_start + g.samples.s[i]:.1f} m: the track folds over "
                    "itself (a turn tighter than half its width)"]  # fmt: skip
    return []


def weld(positions: np.ndarray, tolerance: float = 1e-4) -> np.ndarray:
    """Index of the welded vertex for every vertex (coincident within tolerance)."""
    keys = np.round(positions.astype(np.float64) / tolerance).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return inverse.reshape(-1)


def check_solid(mesh: Mesh, closed: bool) -> list[str]:
    """Promise 6: watertight after welding, consistently wound, outward, torus or sphere."""
    ids = weld(mesh.positions)
    tris = ids[mesh.indices.astype(np.int64)]
    if np.any((tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])):
        return ["mesh: degenerate triangles after welding"]
    directed = np.concatenate((tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]))
    n = int(ids.max()) + 1
    code = directed[:, 0] * n + directed[:, 1]
    rev = directed[:, 1] * n + directed[:, 0]
    if len(np.unique(code)) != len(code):
        return ["mesh: an edge is used twice in the same direction (inconsistent winding)"]
    if not np.isin(rev, code).all():
        return ["mesh: not watertight (an edge has only one triangle)"]
    edges = len(code) // 2
    euler = (len(np.unique(ids))) - edges + len(tris)
    if euler != (0 if closed else 2):
        return [f"mesh: wrong topology (Euler characteristic {euler})"]
    p = mesh.positions.astype(np.float64)
    a, b, c = p[mesh.indices[:, 0]], p[mesh.indices[:, 1]], p[mesh.indices[:, 2]]
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    if volume <= 0:
        return ["mesh: faces point inwards"]
    return []


def check_track(geom: TrackGeometry) -> list[str]:
    """Every promise that can be checked on any track."""
    cl = geom.centerline()
    problems = check_level(cl) + check_smooth(cl) + check_spacing(cl) + check_folds(geom)
    if not problems:
        problems += check_solid(geom.mesh(), geom.closed)
    return problems
