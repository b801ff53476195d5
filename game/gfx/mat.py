"""The one place that knows pyrr's conventions.

Matrices are float32 (4, 4), row-major, for row vectors: a point p (x, y, z, 1) maps to
p @ M, and transforms chain left to right (`multiply(model, view, proj)`). Uploaded with
transpose=False, GLSL reads them as the column-major transpose, so shaders write `M * p`.
Models face -z: `from_frame` maps local x to right, y to up and -z to forward.
"""

from __future__ import annotations

import numpy as np
from pyrr import matrix44

F32 = np.float32


def _vec(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float64)


def identity() -> np.ndarray:
    return np.eye(4, dtype=F32)


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    return matrix44.create_perspective_projection(fov_y_deg, aspect, near, far, dtype=F32)


def look_at(eye, target, up) -> np.ndarray:
    return matrix44.create_look_at(_vec(eye), _vec(target), _vec(up), dtype=F32)


def translation(v) -> np.ndarray:
    return matrix44.create_from_translation(_vec(v), dtype=F32)


def scale(s) -> np.ndarray:
    return matrix44.create_from_scale(np.broadcast_to(_vec(s), (3,)), dtype=F32)


def from_frame(origin, forward, up) -> np.ndarray:
    """Model matrix of an object at origin facing forward with the given up (re-orthogonalised)."""
    f = _vec(forward)
    f = f / np.linalg.norm(f)
    r = np.cross(f, _vec(up))
    r = r / np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3], m[3, :3] = r, u, -f, _vec(origin)
    return m.astype(F32)


def multiply(*ms: np.ndarray) -> np.ndarray:
    out = ms[0]
    for m in ms[1:]:
        out = matrix44.multiply(out, m)
    return np.asarray(out, dtype=F32)


def inverse(m: np.ndarray) -> np.ndarray:
    return np.linalg.inv(np.asarray(m, dtype=np.float64)).astype(F32)


def transform_points(m: np.ndarray, points) -> np.ndarray:
    """(N, 3) points through m with the perspective divide."""
    p = np.atleast_2d(_vec(points))
    h = np.hstack((p, np.ones((len(p), 1)))) @ np.asarray(m, dtype=np.float64)
    return h[:, :3] / h[:, 3:4]


def project(view_proj: np.ndarray, points, size) -> tuple[np.ndarray, np.ndarray]:
    """Screen pixels (N, 2) with y down from the top, and whether each point is in front."""
    p = np.atleast_2d(_vec(points))
    h = np.hstack((p, np.ones((len(p), 1)))) @ np.asarray(view_proj, dtype=np.float64)
    w = h[:, 3]
    ndc = h[:, :2] / np.where(np.abs(w) < 1e-12, 1e-12, w)[:, None]
    px = np.empty_like(ndc)
    px[:, 0] = (ndc[:, 0] + 1.0) * 0.5 * size[0]
    px[:, 1] = (1.0 - ndc[:, 1]) * 0.5 * size[1]
    return px, w > 0


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """(6, 4) planes (n, d), unit n pointing inside: a point p is inside when n·p + d >= 0."""
    m = np.asarray(view_proj, dtype=np.float64)
    cols = [m[:, i] for i in range(4)]  # row-vector convention: clip_i = p · column i
    planes = np.array([cols[3] + cols[0], cols[3] - cols[0], cols[3] + cols[1],
                       cols[3] - cols[1], cols[3] + cols[2], cols[3] - cols[2]])  # fmt: skip
    return planes / np.linalg.norm(planes[:, :3], axis=1)[:, None]


def spheres_in_frustum(planes: np.ndarray, centers, radii) -> np.ndarray:
    """(N,) bool: the sphere is at least partly inside every plane."""
    c = np.atleast_2d(_vec(centers))
    dist = c @ planes[:, :3].T + planes[:, 3]
    return np.all(dist >= -np.asarray(radii, dtype=np.float64).reshape(-1, 1), axis=1)


def sphere_in_frustum(planes: np.ndarray, center, radius: float) -> bool:
    return bool(spheres_in_frustum(planes, [center], [radius])[0])
