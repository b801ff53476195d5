"""A faithful Python port of the 2012 generator, the baseline the benchmarks measure against.

Per sample: the recursive modified De Casteljau (position, slope, roll and width; exponential
in the order), then the quaternion "nudge" from the previous slope to this one, then a roll
quaternion, then the cross-section rotated and placed (report §3.1–3.2). Then, as the report's
listing ends, "calculate indices and normals for the mesh" (face normals added to their
vertices, triangle by triangle, then normalised), and the chunking algorithm of §3.3 copying
each chunk's vertices slice by slice.
"""

from __future__ import annotations

import math

import numpy as np

from gforce.track.sweep import PROFILE_OFFSET, PROFILE_SIDE, PROFILE_Y


def casteljau_point(points, r, i, t):
    """(position, slope, (roll, width)) by the original recursion."""
    if r == 0:
        p = points[i]
        return p[:3], np.zeros(3), p[3:5]
    a = casteljau_point(points, r - 1, i, t)
    b = casteljau_point(points, r - 1, i + 1, t)
    pos = (1 - t) * a[0] + t * b[0]
    d = b[0] - a[0]
    n = math.sqrt(float(d @ d)) or 1.0
    return pos, d / n, (1 - t) * a[2] + t * b[2]


def quat_axis_angle(axis, angle):
    s = math.sin(angle / 2)
    return np.array([axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)])


def quat_mul(q, r):
    x1, y1, z1, w1 = q
    x2, y2, z2, w2 = r
    return np.array([
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    ])  # fmt: skip


def quat_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def original_segment(points: np.ndarray, resolution: int) -> np.ndarray:
    """Vertices (resolution+1, RING, 3) of one segment the way the original built them."""
    order = len(points)
    rotation = np.array([0.0, 0.0, 0.0, 1.0])
    last_slope = np.array([0.0, 0.0, 1.0])  # Vector3.Backward
    rings = []
    for index in range(resolution + 1):
        t = index / resolution
        pos, slope, rw = casteljau_point(points, order - 1, 0, t)
        axis = np.cross(last_slope, slope)
        n = math.sqrt(float(axis @ axis))
        if n > 1e-12:
            angle = math.acos(max(-1.0, min(1.0, float(last_slope @ slope))))
            rotation = quat_mul(quat_axis_angle(axis / n, angle), rotation)
        roll_q = quat_mul(quat_axis_angle(slope, math.radians(rw[0])), rotation)
        m = quat_matrix(roll_q)
        x = PROFILE_SIDE * 0.5 * rw[1] + PROFILE_OFFSET
        local = np.stack((x, PROFILE_Y, np.zeros_like(x)), 1)
        rings.append(local @ m.T + pos)
        last_slope = slope
    return np.array(rings)


def original_mesh(rings: np.ndarray, widths) -> tuple[list, list, list]:
    """Indices, vertex normals and chunks of one segment, the way the original built them."""
    n, ring = rings.shape[0], rings.shape[1]
    verts = [tuple(v) for v in rings.reshape(-1, 3)]
    indices = []
    for i in range(n - 1):
        for e in range(ring // 2):
            a, b = i * ring + 2 * e, i * ring + 2 * e + 1
            indices += [a, b, b + ring, a, b + ring, a + ring]
    normals = [[0.0, 0.0, 0.0] for _ in verts]
    for t in range(0, len(indices), 3):
        ia, ib, ic = indices[t], indices[t + 1], indices[t + 2]
        a, b, c = verts[ia], verts[ib], verts[ic]
        u = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
        v = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
        nx, ny, nz = u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]
        for k in (ia, ib, ic):
            normals[k][0] += nx
            normals[k][1] += ny
            normals[k][2] += nz
    for nrm in normals:
        length = math.sqrt(nrm[0] ** 2 + nrm[1] ** 2 + nrm[2] ** 2) or 1.0
        nrm[0] /= length
        nrm[1] /= length
        nrm[2] /= length
    chunks = []
    i = 0
    centres = [np.mean(r, axis=0) for r in rings]
    while i < n - 1:
        dist, slices = 0.0, 0
        while i + slices < n - 1 and dist < widths[i]:
            dist += float(np.linalg.norm(centres[i + slices + 1] - centres[i + slices]))
            slices += 1
        if i + slices == n - 2:
            slices += 1
        chunk = []
        for sl in range(slices + 1):
            for j in range(ring):
                chunk.append(verts[(i + sl) * ring + j])
        chunks.append(chunk)
        i += slices
    return indices, normals, chunks


def original_segment_mesh(points: np.ndarray, resolution: int):
    """Everything the original made for one segment: vertices, indices, normals, chunks."""
    rings = original_segment(points, resolution)
    widths = [float(w) for w in np.interp(np.linspace(0, 1, resolution + 1),
                                          np.linspace(0, 1, len(points)), points[:, 4])]
    return original_mesh(rings, widths)
