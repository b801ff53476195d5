"""The track on the GPU: one vertex array per segment, drawn chunk by chunk.

An edit re-uploads only the segments it changed. Each frame the chunks' bounding spheres are
tested against the view frustum and the haze distance in one numpy expression; visible chunks
that follow each other in a segment's index buffer become one draw call, and the calls go
front to back so the depth test rejects hidden pixels before they are shaded.

Each segment's road shows its surface (Track.surface(k)) as a layer of the texture array.
Where neighbouring segments differ, the chunks within BLEND_HALF of their joint are drawn by a
second program that blends the layers across it (the segment's and its neighbours'): the
extra texture reads cost only there, since a software renderer pays for both sides of a
shader's branch.
Surfaces are read from the track every frame, so a surface edit (which re-meshes nothing)
shows at once; a version-1 track (all asphalt) is drawn exactly as it always was.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from . import mat
from .buffers import GpuMesh
from .chunk_table import ChunkTable
from .gl import GL
from .shaders import Program
from .supports import pillar_mesh, pillar_sites
from .textures import CHECKER_LENGTH, LAYER_ROAD, SURFACE_LAYERS

VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3), ("uv", np.float32, 2),
                   ("material", np.float32)])  # fmt: skip
BLEND_HALF = 1.0  # metres: a change of surface blends this far either side of the joint
# Albedo multipliers for ROAD, WALL, UNDERSIDE, CAP.
TINTS = np.array([(1.0, 1.0, 1.0), (0.97, 0.96, 0.94), (0.72, 0.72, 0.74), (0.85, 0.85, 0.85)])


def track_vertices(positions, normals, uv, material) -> np.ndarray:
    v = np.empty(len(positions), dtype=VERTEX)
    v["pos"], v["normal"], v["uv"], v["material"] = positions, normals, uv, material
    return v


def segment_vertices(mesh) -> np.ndarray:
    return track_vertices(mesh.positions, mesh.normals, mesh.uv, mesh.material)


@dataclass
class SegmentGpu:
    gpu: GpuMesh
    s_start: float
    tail_start: int  # triangles after the last chunk (end caps): drawn with the segment
    tail_count: int
    uploads: int = 1
    mesh: object = None  # the geometry's mesh now in the buffers (kept: identity is the key)
    length: float = 0.0  # metres of centre line
    surfaces: tuple[float, float, float] = (0.0, 0.0, 0.0)  # road layers: own, previous, next
    head_end: int = 0  # triangles before this are in chunks within BLEND_HALF of the start
    tail_begin: int = 0  # triangles from this on are in chunks within BLEND_HALF of the end

    def pieces(self, t0: int, t1: int) -> list[tuple[bool, int, int]]:
        """Triangles t0..t1 as (blend, first, end) ranges: blend where a chunk near a joint
        meets another surface."""
        own, prev, after = self.surfaces
        head = min(t1, self.head_end) if prev != own else t0
        tail = max(head, self.tail_begin) if after != own else t1
        parts = [(True, t0, head), (False, max(t0, head), min(t1, tail)), (True, max(t0, tail), t1)]
        return [p for p in parts if p[2] > p[1]]


def surface_layers(track, n: int) -> list[tuple[float, float, float]]:
    """Per segment, the texture layers of its road surface and of the segments before and
    after it (its own where it has no neighbour: the ends of an open track)."""
    own = [float(SURFACE_LAYERS.get(track.surface(k), LAYER_ROAD)) for k in range(n)]
    out = []
    for k in range(n):
        prev = own[k - 1] if k > 0 or track.closed else own[k]
        after = own[k + 1] if k + 1 < n else own[0] if track.closed else own[k]
        out.append((own[k], prev, after))
    return out


class TrackRenderer:
    def __init__(self, textures):
        self.textures = textures
        self.program = Program("track")
        self.blend_program = Program("track", frag="track_blend.frag")
        self.segments: list[SegmentGpu] = []
        self.pillars = GpuMesh(np.zeros(0, dtype=VERTEX), np.zeros((0, 3), np.uint32))
        self.length = 0.0
        self.stats = {"chunks": 0, "visible": 0, "draws": 0, "triangles": 0}
        self._geom = None  # the geometry last uploaded
        self._table: ChunkTable | None = None
        self._surfaces_key = None  # the track's surfaces the segments' layers were set from

    # --- uploads ------------------------------------------------------------------------------
    def update(self, geom, changed: Iterable[int] | None = None) -> int:
        """Upload the changed segments; None: a structural change, where the buffers of meshes
        the geometry kept (TrackGeometry reuses unchanged segments) are kept too. Returns how
        many segments were uploaded."""
        n = len(geom.segments)
        uploads = 0
        if changed is None:
            kept = {id(seg.mesh): seg for seg in self.segments}
            segments = []
            for g in geom.segments:
                seg = kept.pop(id(g.mesh), None)
                if seg is None:
                    seg = self._new_segment(g)
                    uploads += 1
                segments.append(seg)
            for seg in kept.values():
                seg.gpu.delete()
            self.segments = segments
        else:
            if len(self.segments) != n:
                raise ValueError("the number of segments changed: update(geom, None)")
            for k in sorted(changed):
                if 0 <= k < n:
                    self._upload(self.segments[k], g=geom.segments[k])
                    uploads += 1
        for seg, g in zip(self.segments, geom.segments, strict=True):
            seg.s_start = float(g.s_start)
            seg.length = float(g.samples.length)
        self.length = float(geom.length)
        self._geom, self._table = geom, None
        self._surfaces_key = None
        return uploads

    def update_pillars(self, centerline, ground_y: float) -> None:
        """Rebuild the pillars of the whole track (they depend on all of it), each standing
        on the ground at `ground_y` (the world's, which edits do not move)."""
        sites = pillar_sites(centerline, ground_y)
        *attribs, tris = pillar_mesh(sites, ground_y)
        self.pillars.upload(track_vertices(*attribs), tris)

    def _new_segment(self, g) -> SegmentGpu:
        gpu = GpuMesh(segment_vertices(g.mesh), g.mesh.indices)
        seg = SegmentGpu(gpu, float(g.s_start), 0, 0, mesh=g.mesh)
        self._tail(seg, g)
        return seg

    def _upload(self, seg: SegmentGpu, g) -> None:
        seg.gpu.upload(segment_vertices(g.mesh), g.mesh.indices)
        seg.uploads += 1
        seg.mesh = g.mesh
        self._tail(seg, g)

    @staticmethod
    def _tail(seg: SegmentGpu, g) -> None:
        last = g.chunks[-1]
        seg.tail_start = last.tri_start + last.tri_count
        seg.tail_count = len(g.mesh.indices) - seg.tail_start
        length = float(g.samples.length)
        head = [c for c in g.chunks if c.s0 < BLEND_HALF]
        seg.head_end = head[-1].tri_start + head[-1].tri_count if head else 0
        tail = [c.tri_start for c in g.chunks if c.s1 > length - BLEND_HALF]
        seg.tail_begin = tail[0] if tail else seg.tail_start

    def _follow_surfaces(self) -> None:
        """The segments' surface layers, again when the track's surfaces changed."""
        track = self._geom.track if self._geom is not None else None
        if track is None:
            return
        key = (tuple(track.surfaces), track.closed)
        if key == self._surfaces_key:
            return
        for seg, layers in zip(self.segments, surface_layers(track, len(self.segments)),
                               strict=True):  # fmt: skip
            seg.surfaces = layers
        self._surfaces_key = key

    # --- drawing ------------------------------------------------------------------------------
    def own_table(self) -> ChunkTable:
        """Every chunk of the track last uploaded (for callers without chunk entities)."""
        if self._table is None:
            chunks = self._geom.chunks() if self._geom is not None else []
            self._table = ChunkTable.build(chunks, [c.segment for c in chunks], self.segments)
        return self._table

    def visible_runs(self, planes, eye, far: float,
                     table: ChunkTable) -> list[tuple[float, int, int, int]]:  # fmt: skip
        """(distance, slot, first triangle, end triangle) of each run of visible chunks."""
        if not len(table):
            self.stats["visible"] = 0
            return []
        dist = np.linalg.norm(table.center - np.asarray(eye), axis=1) - table.radius
        vis = mat.spheres_in_frustum(planes, table.center, table.radius) & (dist < far)
        idx = np.flatnonzero(vis)
        self.stats["visible"] = len(idx)
        if not len(idx):
            return []
        # A run breaks where the segment changes or the next chunk does not follow on.
        seg, t0, t1 = table.slot[idx], table.tri0[idx], table.tri1[idx]
        brk = np.flatnonzero((seg[1:] != seg[:-1]) | (t0[1:] != t1[:-1])) + 1
        starts = np.concatenate(([0], brk))
        ends = np.concatenate((brk, [len(idx)])) - 1
        near = np.minimum.reduceat(dist[idx], starts)
        runs = list(zip(near.tolist(), seg[starts].tolist(), t0[starts].tolist(),
                        t1[ends].tolist(), strict=True))  # fmt: skip
        runs.sort()
        return runs

    def draw(self, planes, eye, far: float, table: ChunkTable) -> None:
        """Draw the visible chunks of `table`, nearest runs first, from their segments' GPU
        buffers (table.buffers), then the pillars."""
        self.stats["chunks"] = len(table)
        self._follow_surfaces()
        runs = self.visible_runs(planes, eye, far, table)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindTexture(GL.GL_TEXTURE_2D_ARRAY, self.textures.track)
        pieces = [(k, table.buffers[k].pieces(t0, t1)) for _, k, t0, t1 in runs]
        blending = any(blend for _, parts in pieces for blend, _, _ in parts)
        for p in (self.blend_program, self.program) if blending else (self.program,):
            p.use()
            p.set_int("u_tex", 0)
            p.set_vec3_array("u_tint", TINTS)
            p.set_float("u_length", self.length)
            p.set_float("u_checker_half", CHECKER_LENGTH * 0.5)
            p.set_float("u_blend_half", BLEND_HALF)
        p = self.program
        tails = set()
        triangles = draws = 0
        for k, parts in pieces:
            seg = table.buffers[k]
            seg.gpu.bind()
            for blend, t0, t1 in parts:
                wanted = self.blend_program if blend else self.program
                if wanted is not p:
                    p = wanted.use()
                p.set_float("u_s_start", seg.s_start)
                p.set_vec3("u_surfaces", seg.surfaces)
                if blend:
                    p.set_float("u_seg_length", seg.length)
                seg.gpu.draw(first=t0 * 3, count=(t1 - t0) * 3)
                triangles += t1 - t0
                draws += 1
            if seg.tail_count and k not in tails:
                tails.add(k)
                seg.gpu.draw(first=seg.tail_start * 3, count=seg.tail_count * 3)
        if self.pillars.index_count:
            p = self.program.use()
            self.pillars.bind()
            p.set_float("u_s_start", 0.0)
            p.set_vec3("u_surfaces", (LAYER_ROAD,) * 3)
            self.pillars.draw()
        self.stats["draws"] = draws + len(tails) + 1
        self.stats["triangles"] = triangles + self.pillars.index_count // 3

    def delete(self) -> None:
        for seg in self.segments:
            seg.gpu.delete()
        self.segments = []
        self.pillars.delete()
        self.program.delete()
        self.blend_program.delete()
