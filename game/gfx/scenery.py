"""Trees round the track: low-poly conifers and round broadleaf trees on the ground.

Tree sites come from a fixed world grid (one candidate per cell, jittered by a hash of the
cell), so an edit only removes or brings back the trees near the part of the track that
moved; the others stay where they were. A site is used when it is clear of the track and
not too far from it.
"""

from __future__ import annotations

import numpy as np

from .buffers import GpuMesh
from .shaders import Program

VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3), ("color", np.uint8, 4)])
CELL = 26.0  # metres between tree candidates
CLEARANCE = 9.0  # metres between a tree and the road's edge
REACH = 180.0  # no trees farther than this from the centre line
CONIFER = np.array([(0.13, 0.32, 0.16), (0.10, 0.27, 0.14), (0.16, 0.36, 0.15)])
BROADLEAF = np.array([(0.24, 0.45, 0.16), (0.30, 0.50, 0.18), (0.20, 0.40, 0.13)])
TRUNK = (0.36, 0.25, 0.16)


def _hash(i: np.ndarray, j: np.ndarray, salt: int) -> np.ndarray:
    """Deterministic pseudo-random numbers in [0, 1) per integer cell."""
    h = (i * 73856093) ^ (j * 19349663) ^ (salt * 83492791)
    h = (h ^ (h >> 13)) * 1274126177
    return ((h ^ (h >> 16)) & 0xFFFFFF) / float(0x1000000)


def tree_sites(cl) -> np.ndarray:
    """(n, 5): x, z, height, kind (0 conifer, 1 broadleaf), shade (0..1) of each tree."""
    plan = cl.position[:, [0, 2]]
    half = 0.5 * cl.width
    step = max(1, len(plan) // 400)  # the centre line every few metres is close enough
    plan, half = plan[::step], half[::step]
    lo = np.floor((plan.min(axis=0) - REACH) / CELL).astype(np.int64)
    hi = np.ceil((plan.max(axis=0) + REACH) / CELL).astype(np.int64)
    i, j = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
    i, j = i.ravel(), j.ravel()
    xz = np.column_stack(((i + 0.15 + 0.7 * _hash(i, j, 1)) * CELL,
                          (j + 0.15 + 0.7 * _hash(i, j, 2)) * CELL))  # fmt: skip
    keep = np.zeros(len(xz), dtype=bool)
    for b in range(0, len(xz), 256):  # blocks: candidates x centre-line samples at once
        d = np.linalg.norm(xz[b : b + 256, None] - plan[None], axis=2)
        clear = np.all(d > half[None] + CLEARANCE, axis=1)
        keep[b : b + 256] = clear & (d.min(axis=1) < REACH)
    keep &= _hash(i, j, 3) < 0.55  # not every cell: clumps and clearings
    i, j, xz = i[keep], j[keep], xz[keep]
    height = 7.0 + 7.0 * _hash(i, j, 4)
    kind = (_hash(i, j, 5) < 0.4).astype(float)
    return np.column_stack((xz, height, kind, _hash(i, j, 6)))


def _cone(center, radius, bottom, top, sides):
    """Side triangles of a cone (or a frustum with a zero top radius), outward wound."""
    a = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.stack((np.cos(a), np.zeros(sides), np.sin(a)), -1) * radius + center
    ring[:, 1] = bottom
    apex = np.array([center[0], top, center[2]])
    tris = []
    for k in range(sides):
        tris.append((ring[k], apex, ring[(k + 1) % sides]))
    return tris


def _conifer(x, z, y, h):
    c = np.array([x, y, z])
    tris = _cone(c, 0.35, y, y + h * 0.35, 4)
    tris += _cone(c, h * 0.28, y + h * 0.2, y + h * 0.75, 7)
    tris += _cone(c, h * 0.2, y + h * 0.5, y + h, 7)
    return tris[:4], tris[4:]


def _broadleaf(x, z, y, h):
    c = np.array([x, y, z])
    trunk = _cone(c, 0.4, y, y + h * 0.55, 4)
    r = h * 0.33
    mid = y + h * 0.62
    # An octahedron stretched up, with its equator twisted for a less regular outline.
    a = np.linspace(0.0, 2.0 * np.pi, 6, endpoint=False)
    eq = np.stack((np.cos(a) * r + x, np.full(6, mid), np.sin(a) * r + z), -1)
    top, bottom = np.array([x, mid + r * 1.2, z]), np.array([x, mid - r * 0.8, z])
    crown = []
    for k in range(6):
        crown.append((eq[k], top, eq[(k + 1) % 6]))
        crown.append((eq[(k + 1) % 6], bottom, eq[k]))
    return trunk[:4], crown


def scenery_vertices(sites: np.ndarray, ground_y: float) -> np.ndarray:
    groups: list[tuple[list, tuple]] = []
    for x, z, h, kind, shade in sites:
        trunk, crown = (_broadleaf if kind else _conifer)(x, z, ground_y, h)
        palette = BROADLEAF if kind else CONIFER
        color = palette[int(shade * len(palette)) % len(palette)] * (0.85 + 0.3 * shade)
        groups.append((trunk, TRUNK))
        groups.append((crown, tuple(color)))
    if not groups:
        return np.zeros(0, dtype=VERTEX)
    tris = np.array([t for g, _ in groups for t in g], dtype=np.float64)
    colors = np.concatenate([np.tile(c, (len(g), 1)) for g, c in groups])
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    center = tris.mean(axis=1)
    axis = np.zeros_like(center)
    axis[:, [0, 2]] = center[:, [0, 2]]
    # Wind outward: away from the tree's vertical axis (the trunk is at the site's x, z).
    site_xz = np.repeat(np.array([s[:2] for s in sites for _ in (0, 1)]),
                        [len(g) for g, _ in groups], axis=0)  # fmt: skip
    out = center.copy()
    out[:, 0] -= site_xz[:, 0]
    out[:, 2] -= site_xz[:, 1]
    out[:, 1] = 0.0
    flip = np.einsum("ij,ij->i", n, out) < 0
    tris[flip] = tris[flip][:, ::-1]
    n[flip] = -n[flip]
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-12)[:, None]
    v = np.empty(len(tris) * 3, dtype=VERTEX)
    v["pos"] = tris.reshape(-1, 3)
    v["normal"] = np.repeat(n, 3, axis=0)
    v["color"][:, :3] = np.repeat(np.round(np.clip(colors, 0, 1) * 255).astype(np.uint8), 3, 0)
    v["color"][:, 3] = 255
    return v


class SceneryRenderer:
    """All trees in one vertex buffer and one draw call: a few thousand flat triangles with
    per-vertex light cost less to draw whole than to cull in pieces."""

    def __init__(self):
        self.program = Program("scenery")
        self.gpu = GpuMesh(np.zeros(0, dtype=VERTEX))
        self.count = 0

    def update(self, cl, ground_y: float) -> None:
        sites = tree_sites(cl)
        self.count = len(sites)
        self.gpu.upload(scenery_vertices(sites, ground_y))

    def draw(self) -> None:
        if not self.gpu.vertex_count:
            return
        self.program.use()
        self.gpu.bind()
        self.gpu.draw()

    def delete(self) -> None:
        self.gpu.delete()
        self.program.delete()

