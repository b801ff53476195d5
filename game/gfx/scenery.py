"""Trees round the track: low-poly conifers and round broadleaf trees on the ground.

Tree sites come from a fixed world grid (one candidate per cell, jittered by a hash of the
cell); a site is used when it is clear of the track and not too far from it. That forest is
placed once for a track (see world.py) and then stays: an edit only hides the trees the road
now runs through (`on_road`), and shows them again when the road moves away, so undo brings
back exactly what was there. Each tree is a scaled copy of one of two template meshes; the
trees are grouped into square patches with bounding spheres, culled like the track's chunks.
"""

from __future__ import annotations

import numpy as np

from . import mat
from .buffers import GpuMesh
from .shaders import Program

VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3), ("color", np.uint8, 4)])
CELL = 30.0  # metres between tree candidates
PATCH = 160.0  # metres per side of a culling patch
CLEARANCE = 9.0  # metres between a tree and the road's edge
REACH = 170.0  # no trees farther than this from the centre line
CROWN = 5.0  # metres a crown spreads from its trunk (0.33 x the tallest tree, 14 m): a tree
#              whose trunk is this close to the road's edge is in the road's way
CORRIDOR_STEP = 4.0  # metres between the centre-line points of the road-corridor test
CONIFER = np.array([(0.13, 0.32, 0.16), (0.10, 0.27, 0.14), (0.16, 0.36, 0.15)])
BROADLEAF = np.array([(0.24, 0.45, 0.16), (0.30, 0.50, 0.18), (0.20, 0.40, 0.13)])
TRUNK = np.array([0.36, 0.25, 0.16])


def _hash(i: np.ndarray, j: np.ndarray, salt: int) -> np.ndarray:
    """Deterministic pseudo-random numbers in [0, 1) per integer cell."""
    h = (i * 73856093) ^ (j * 19349663) ^ (salt * 83492791)
    h = (h ^ (h >> 13)) * 1274126177
    return ((h ^ (h >> 16)) & 0xFFFFFF) / float(0x1000000)


def tree_sites(cl) -> np.ndarray:
    """(n, 5): x, z, height, kind (0 conifer, 1 broadleaf), shade (0..1) of each tree."""
    plan = cl.position[::_coarse_step(cl), [0, 2]]
    lo = np.floor((plan.min(axis=0) - REACH) / CELL).astype(np.int64)
    hi = np.ceil((plan.max(axis=0) + REACH) / CELL).astype(np.int64)
    i, j = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
    i, j = i.ravel(), j.ravel()
    sel = _hash(i, j, 3) < 0.6  # not every cell: clumps and clearings
    i, j = i[sel], j[sel]
    xz = np.column_stack(((i + 0.15 + 0.7 * _hash(i, j, 1)) * CELL,
                          (j + 0.15 + 0.7 * _hash(i, j, 2)) * CELL))  # fmt: skip
    keep = _coarse_distance(xz, plan) < REACH
    keep[keep] = ~near_road(xz[keep], cl, CLEARANCE)
    i, j, xz = i[keep], j[keep], xz[keep]
    height = 7.0 + 7.0 * _hash(i, j, 4)
    kind = (_hash(i, j, 5) < 0.4).astype(float)
    return np.column_stack((xz, height, kind, _hash(i, j, 6)))


def on_road(sites: np.ndarray, cl) -> np.ndarray:
    """(n,) bool: the trees in the road's way, whose crown the road now covers in plan."""
    return near_road(sites[:, :2], cl, CROWN)


def near_road(xz: np.ndarray, cl, margin: float) -> np.ndarray:
    """(n,) bool: the plan points closer than `margin` to the road's edge (or on the road).

    Exact against the centre line's polyline (every CORRIDOR_STEP metres), after a cheap pass
    against a few hundred samples has set aside the points that cannot be that close."""
    hit = np.zeros(len(xz), dtype=bool)
    if not len(xz) or len(cl.s) < 2:
        return hit
    step = _coarse_step(cl)
    coarse = cl.position[::step, [0, 2]]
    gap = float(np.diff(cl.s).max()) * step  # no point of the line is farther from a sample
    maybe = _coarse_distance(xz, coarse) < 0.5 * float(cl.width.max()) + margin + gap
    idx = np.unique(np.append(np.arange(0, len(cl.s), _step_of(cl, CORRIDOR_STEP)),
                              len(cl.s) - 1))  # fmt: skip
    if cl.closed:
        idx = np.append(idx, idx[0])
    plan = cl.position[idx][:, [0, 2]]
    a, ab = plan[:-1], np.diff(plan, axis=0)
    half = 0.5 * cl.width[idx]
    reach2 = (np.maximum(half[:-1], half[1:]) + margin) ** 2
    ab2 = np.maximum((ab**2).sum(axis=1), 1e-12)
    pts = xz[maybe]
    found = np.zeros(len(pts), dtype=bool)
    for b in range(0, len(pts), 256):  # blocks: points x pieces of the line at once
        ap = pts[b : b + 256, None, :] - a[None]
        t = np.clip((ap * ab[None]).sum(axis=2) / ab2, 0.0, 1.0)
        d2 = ((ap - t[..., None] * ab[None]) ** 2).sum(axis=2)
        found[b : b + 256] = np.any(d2 < reach2[None], axis=1)
    hit[maybe] = found
    return hit


def _coarse_step(cl) -> int:
    return max(1, len(cl.s) // 300)  # a few hundred samples of the centre line


def _step_of(cl, metres: float) -> int:
    """Samples to skip for about `metres` between the points kept (spacing adapts)."""
    return max(1, int(len(cl.s) * metres / max(cl.length, 1e-9)))


def _coarse_distance(xz: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """(n,) plan distance from each point to the nearest of the samples."""
    out = np.empty(len(xz))
    for b in range(0, len(xz), 512):  # blocks: points x samples at once
        d2 = ((xz[b : b + 512, None] - samples[None]) ** 2).sum(axis=2)
        out[b : b + 512] = d2.min(axis=1)
    return np.sqrt(out)


def _cone(radius: float, bottom: float, top: float, sides: int, twist: float = 0.0):
    a = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False) + twist
    ring = np.stack((np.cos(a) * radius, np.full(sides, bottom), np.sin(a) * radius), -1)
    apex = np.array([0.0, top, 0.0])
    return [(ring[k], apex, ring[(k + 1) % sides]) for k in range(sides)]


def _templates() -> list[tuple[np.ndarray, np.ndarray]]:
    """Triangles (T, 3, 3) of a 1 m tall tree and whether each is trunk, per kind."""
    conifer_trunk = _cone(0.03, 0.0, 0.35, 3)
    conifer = _cone(0.28, 0.2, 0.75, 6) + _cone(0.2, 0.5, 1.0, 6, 0.5)
    r, mid = 0.33, 0.62
    a = np.linspace(0.0, 2.0 * np.pi, 6, endpoint=False)
    eq = np.stack((np.cos(a) * r, np.full(6, mid), np.sin(a) * r), -1)
    top, bottom = np.array([0.0, mid + r * 1.2, 0.0]), np.array([0.0, mid - r * 0.8, 0.0])
    crown = [t for k in range(6) for t in ((eq[k], top, eq[(k + 1) % 6]),
                                           (eq[(k + 1) % 6], bottom, eq[k]))]  # fmt: skip
    broad_trunk = _cone(0.035, 0.0, 0.55, 3)
    out = []
    for trunk, leaves in ((conifer_trunk, conifer), (broad_trunk, crown)):
        tris = np.array(trunk + leaves, dtype=np.float64)
        # Wind outward: away from the tree's vertical axis.
        n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        c = tris.mean(axis=1)
        c[:, 1] = 0.0
        flip = np.einsum("ij,ij->i", n, c) < 0
        tris[flip] = tris[flip][:, ::-1]
        out.append((tris, np.arange(len(tris)) < len(trunk)))
    return out


TEMPLATES = _templates()


def scenery_vertices(sites: np.ndarray, ground_y: float) -> np.ndarray:
    """Flat-shaded triangles of all trees, in the order of `sites`."""
    parts = []
    for kind, palette in ((0, CONIFER), (1, BROADLEAF)):
        s = sites[sites[:, 3] == kind]
        if not len(s):
            continue
        tris, is_trunk = TEMPLATES[kind]
        pos = tris[None] * s[:, 2, None, None, None]  # uniform scale: normals keep direction
        pos[..., 0] += s[:, 0, None, None]
        pos[..., 1] += ground_y
        pos[..., 2] += s[:, 1, None, None]
        leaf = palette[(s[:, 4] * len(palette)).astype(int) % len(palette)]
        leaf = leaf * (0.85 + 0.3 * s[:, 4, None])
        color = np.where(is_trunk[None, :, None], TRUNK, leaf[:, None, :])
        parts.append((s, pos, color))
    if not parts:
        return np.zeros(0, dtype=VERTEX)
    order = np.argsort(np.concatenate([p[0][:, 5] for p in parts]), kind="stable")
    pos = np.concatenate([p[1] for p in parts])[order].reshape(-1, 3, 3)
    color = np.concatenate([p[2] for p in parts])[order].reshape(-1, 3)
    n = np.cross(pos[:, 1] - pos[:, 0], pos[:, 2] - pos[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-12)[:, None]
    v = np.empty(len(pos) * 3, dtype=VERTEX)
    v["pos"] = pos.reshape(-1, 3)
    v["normal"] = np.repeat(n, 3, axis=0)
    v["color"][:, :3] = np.repeat(np.round(np.clip(color, 0, 1) * 255).astype(np.uint8), 3, 0)
    v["color"][:, 3] = 255
    return v


class SceneryRenderer:
    """The placed forest (`plant`), minus the trees the road runs through (`clear_road`)."""

    def __init__(self):
        self.program = Program("scenery")
        self.gpu = GpuMesh(np.zeros(0, dtype=VERTEX))
        self.forest = np.zeros((0, 5))  # every tree placed (tree_sites rows)
        self.ground_y = 0.0
        self.shown = np.zeros(0, dtype=bool)  # per forest tree: drawn (not on the road)
        self._first = self._count = np.zeros(0, dtype=np.int64)
        self._center = np.zeros((0, 3))
        self._radius = np.zeros(0)

    @property
    def count(self) -> int:
        return int(self.shown.sum())

    def plant(self, forest: np.ndarray, ground_y: float) -> None:
        """Place a new forest on the ground at ground_y; every tree shown until clear_road."""
        self.forest, self.ground_y = forest, ground_y
        self.shown = np.ones(len(forest), dtype=bool)
        self._upload(forest)

    def clear_road(self, cl) -> None:
        """Hide the trees the road now passes through and show the others; nothing moves,
        and nothing is uploaded when the same trees are hidden as before."""
        shown = ~on_road(self.forest, cl)
        if np.array_equal(shown, self.shown):
            return
        self.shown = shown
        self._upload(self.forest[shown])

    def _upload(self, sites: np.ndarray) -> None:
        ground_y = self.ground_y
        if not len(sites):
            self.gpu.upload(np.zeros(0, dtype=VERTEX))
            self._first = self._count = np.zeros(0, dtype=np.int64)
            return
        patch = np.floor(sites[:, :2] / PATCH).astype(np.int64)
        key = patch[:, 0] * 1_000_003 + patch[:, 1]
        order = np.argsort(key, kind="stable")
        sites, key = sites[order], key[order]
        sites = np.column_stack((sites, np.arange(len(sites))))  # column 5: draw order
        verts = scenery_vertices(sites, ground_y)
        self.gpu.upload(verts)
        per_tree = np.where(sites[:, 3] == 0, len(TEMPLATES[0][0]), len(TEMPLATES[1][0])) * 3
        starts = np.concatenate(([0], np.cumsum(per_tree)))
        bounds = np.flatnonzero(np.diff(key)) + 1
        first_tree = np.concatenate(([0], bounds))
        last_tree = np.concatenate((bounds, [len(sites)]))
        self._first = starts[first_tree]
        self._count = starts[last_tree] - self._first
        pos = verts["pos"].astype(np.float64)
        lo = np.minimum.reduceat(pos, self._first, axis=0)
        hi = np.maximum.reduceat(pos, self._first, axis=0)
        self._center = 0.5 * (lo + hi)
        self._radius = 0.5 * np.linalg.norm(hi - lo, axis=1)

    def draw(self, planes, eye, far: float) -> None:
        if not len(self._first):
            return
        dist = np.linalg.norm(self._center - np.asarray(eye), axis=1) - self._radius
        # Beyond half the haze distance a tree is a few hazy pixels: not worth its vertices.
        vis = mat.spheres_in_frustum(planes, self._center, self._radius) & (dist < far * 0.5)
        idx = np.flatnonzero(vis)
        if not len(idx):
            return
        self.program.use()
        self.gpu.bind()
        brk = np.flatnonzero(np.diff(idx) != 1) + 1  # neighbouring patches: one draw call
        for run in np.split(idx, brk):
            first = int(self._first[run[0]])
            end = int(self._first[run[-1]] + self._count[run[-1]])
            self.gpu.draw(first=first, count=end - first)

    def delete(self) -> None:
        self.gpu.delete()
        self.program.delete()
