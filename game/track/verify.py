"""Checks of the geometry promises on a built track: used by `gforce check` and the tests.

The rules a user can break (turning, folds, spacing) are decided in rules.py, which the build
applies to every segment it makes; the functions here report them over a whole track through
the same code. The other checks (bank equals roll where the track is level, a watertight and
outward mesh) verify promises the generator keeps by construction: a failure there is a bug in
the generator, never in the track. Each check returns problems as one-line strings naming
where on the track they are.
"""

from __future__ import annotations

import numpy as np

from . import rules
from .build import Centerline, TrackGeometry
from .frames import SIN45
from .sweep import Mesh

MAX_TURN_DEG_PER_M = rules.MAX_TURN_DEG_PER_M
BANK_TOLERANCE = 0.01
MAX_SPACING = rules.MAX_SPACING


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
    return rules.turn_rates(cl.position, cl.up, cl.right, cl.closed)


def check_smooth(cl: Centerline) -> list[str]:
    """U and R turn by at most 30° per metre, joints and seam included."""
    problem = rules.turn_problem(lambda i: f"segments[{int(cl.segment[i])}]", cl.s,
                                 cl.position, cl.up, cl.right, cl.closed)  # fmt: skip
    return [problem] if problem else []


def check_spacing(cl: Centerline) -> list[str]:
    """Samples at most 2 m apart."""
    problem = rules.spacing_problem(lambda i: f"segments[{int(cl.segment[i])}]", cl.s,
                                    cl.position, cl.closed)  # fmt: skip
    return [problem] if problem else []


def check_folds(geom: TrackGeometry) -> list[str]:
    """No folds: every corner of the cross-section moves forward from one sample to the next
    (one numpy pass over the whole track; the message comes from the rule's own words)."""
    segs = geom.segments
    counts = np.array([len(g.samples.t) for g in segs])
    rings = np.concatenate([g.rings for g in segs])
    tangent = np.concatenate([g.samples.tangent for g in segs])
    inside = np.ones(len(rings) - 1, dtype=bool)  # intervals within one segment
    inside[np.cumsum(counts)[:-1] - 1] = False
    ahead = np.einsum("ijk,ik->ij", rings[1:] - rings[:-1], tangent[1:] + tangent[:-1])
    bad = np.flatnonzero(inside & (ahead <= 0.0).any(axis=1))
    if not len(bad):
        return []
    k = int(np.searchsorted(np.cumsum(counts), bad[0], side="right"))
    g = segs[k]
    problem = rules.fold_problem(k, g.s_start, g.rings, g.samples.tangent, g.samples.s)
    return [problem or f"segments[{k}]: the track folds over itself"]


def weld(positions: np.ndarray, tolerance: float = 1e-4) -> np.ndarray:
    """Index of the welded vertex for every vertex (coincident within tolerance).

    One lexicographic sort of the rounded coordinates; ids follow the sorted order.
    """
    keys = np.round(positions.astype(np.float64) / tolerance).astype(np.int64)
    order = np.lexsort((keys[:, 2], keys[:, 1], keys[:, 0]))
    ordered = keys[order]
    first = np.empty(len(keys), dtype=bool)
    first[:1] = True
    np.any(ordered[1:] != ordered[:-1], axis=1, out=first[1:])
    ids = np.empty(len(keys), dtype=np.int64)
    ids[order] = np.cumsum(first) - 1
    return ids


def check_solid(mesh: Mesh, closed: bool) -> list[str]:
    """Watertight after welding, consistently wound, outward, a torus or a sphere."""
    ids = weld(mesh.positions)
    tris = ids[mesh.indices.astype(np.int64)]
    if np.any((tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])):
        return ["mesh: degenerate triangles after welding"]
    n = int(ids.max()) + 1
    nxt = np.roll(tris, -1, axis=1)
    code = (tris * n + nxt).reshape(-1)  # every directed edge a -> b as one integer
    rev = (nxt * n + tris).reshape(-1)
    del nxt, tris
    code.sort()
    if np.any(code[1:] == code[:-1]):
        return ["mesh: an edge is used twice in the same direction (inconsistent winding)"]
    at = np.minimum(np.searchsorted(code, rev), len(code) - 1)
    if not np.array_equal(code[at], rev):
        return ["mesh: not watertight (an edge has only one triangle)"]
    del at, rev
    edges = len(code) // 2
    euler = n - edges + len(mesh.indices)
    if euler != (0 if closed else 2):
        return [f"mesh: wrong topology (Euler characteristic {euler})"]
    p = mesh.positions.astype(np.float64)
    idx = mesh.indices
    volume = np.einsum("ij,ij->i", p[idx[:, 0]], np.cross(p[idx[:, 1]], p[idx[:, 2]])).sum() / 6
    if volume <= 0:
        return ["mesh: faces point inwards"]
    return []


def check_track(geom: TrackGeometry) -> list[str]:
    """Every promise that can be checked on any track. A geometry that was built already
    keeps the rules (the build refuses what breaks them); they are reported here again so a
    track made by other means is judged by the same code."""
    cl = geom.centerline()
    problems = check_level(cl) + check_smooth(cl) + check_spacing(cl) + check_folds(geom)
    if not problems:
        problems += check_solid(geom.mesh(), geom.closed)
    return problems
