"""Mesh regeneration: after the document rebuilt the geometry (TrackChanged), brings the
track's entities and their GPU buffers up to date, touching only what changed.

Entities: one ControlPoint per point, one Segment per segment (with its SegmentBuffers when
there is a renderer), one TrackChunk per chunk of the mesh (pointing at its Segment entity).
"""

from __future__ import annotations

import time

import esper
import numpy as np

from gforce.components.track import (
    ControlPoint,
    PointKind,
    Segment,
    SegmentBuffers,
    TrackChunk,
)
from gforce.events import TrackChanged


def point_kinds(track) -> list[PointKind]:
    """Kind of every control point: end (start line or open end), joint, handle or inner."""
    kinds = [PointKind.INNER] * len(track.points)
    for seg in track.segments:
        if len(seg) > 2:
            kinds[seg[1]] = kinds[seg[-2]] = PointKind.HANDLE
    for seg in track.segments:  # an order-2 segment's ends are joints, not handles
        kinds[seg[0]] = kinds[seg[-1]] = PointKind.JOINT
    kinds[track.segments[0][0]] = PointKind.END
    if not track.closed:
        kinds[track.segments[-1][-1]] = PointKind.END
    return kinds


class RegenerationSystem(esper.Processor):
    def __init__(self, bus, document, stats, renderer=None):
        self.document, self.stats, self.renderer = document, stats, renderer
        self.finish_gpu = False  # benchmarks: wait for the upload to reach the GPU (glFinish)
        self.point_entities: list[int] = []  # ControlPoint entities, by point index
        self.segment_entities: list[int] = []  # Segment entities, by segment index
        self.chunk_entities: list[list[int]] = []  # TrackChunk entities, by segment
        self._pending: set[int] | None = set()
        self._structural = True  # the first frame makes every entity
        self._opened = True
        self._shape: tuple | None = None  # segments when the point kinds were worked out
        bus.subscribe(TrackChanged, self._on_changed)

    def _on_changed(self, event: TrackChanged) -> None:
        if event.segments is None:
            self._structural = True
        elif self._pending is not None:
            self._pending |= event.segments
        self._opened |= event.opened

    def process(self) -> None:
        if not self._structural and not self._pending:
            self.stats.edit_started = None  # the motion changed nothing
            return
        t0 = time.perf_counter()
        if self._structural:
            self.resync_all(self._opened)
        else:
            self.update(self._pending)
        self._pending, self._structural, self._opened = set(), False, False
        if self.finish_gpu and self.renderer is not None:
            from OpenGL import GL

            GL.glFinish()
        now = time.perf_counter()
        self.stats.rebuild_ms.append((now - t0) * 1e3)
        if self.stats.edit_started is not None:
            self.stats.latency_ms.append((now - self.stats.edit_started) * 1e3)
            self.stats.edit_started = None

    # --- entities -----------------------------------------------------------------------------
    def resync_all(self, opened: bool = False) -> None:
        """Every Segment and TrackChunk entity made again (the renderer keeps the buffers of
        the segments the geometry kept)."""
        for ent in self.segment_entities:
            esper.delete_entity(ent, immediate=True)
        for ents in self.chunk_entities:
            for ent in ents:
                esper.delete_entity(ent, immediate=True)
        track, geom = self.document.track, self.document.geometry
        self.sync_points()
        if self.renderer is not None:
            if opened:  # another track: the ground and the scenery are placed for it
                self.renderer.set_track(geom)
            else:  # the same track edited: the world stays where it is
                self.renderer.update_track(geom, None)
        self.segment_entities = []
        self.chunk_entities = []
        for k, seg in enumerate(track.segments):
            ent = esper.create_entity(Segment(k, tuple(seg)))
            if self.renderer is not None:
                esper.add_component(ent, SegmentBuffers(self.renderer.track.segments[k]))
            self.segment_entities.append(ent)
            self.chunk_entities.append([esper.create_entity(TrackChunk(c, ent))
                                        for c in geom.segments[k].chunks])  # fmt: skip

    def update(self, changed: set[int]) -> None:
        """Some segments were re-meshed in place: their chunks, the control points and the
        GPU buffers."""
        geom, track = self.document.geometry, self.document.track
        for k in sorted(changed):  # the segment's chunk entities take its new chunks
            ents, chunks = self.chunk_entities[k], geom.segments[k].chunks
            while len(ents) > len(chunks):
                esper.delete_entity(ents.pop(), immediate=True)
            for m, chunk in enumerate(chunks):
                if m < len(ents):
                    esper.component_for_entity(ents[m], TrackChunk).data = chunk
                else:
                    ents.append(esper.create_entity(TrackChunk(chunk, self.segment_entities[k])))
            esper.component_for_entity(self.segment_entities[k], Segment).points = \
                tuple(track.segments[k])  # fmt: skip
        self.sync_points(changed)
        if self.renderer is not None:
            self.renderer.update_track(geom, changed)

    def sync_points(self, changed: set[int] | None = None) -> None:
        """One ControlPoint entity per point, in index order, with its kind and position;
        entities are kept, and made or deleted only when the number of points changes. With
        the segments unchanged in number and membership (a drag), only the points of the
        `changed` segments are copied."""
        track = self.document.track
        shape = (track.closed, [list(seg) for seg in track.segments])
        ents = self.point_entities
        if changed is not None and shape == self._shape and len(ents) == len(track.points):
            for i in {i for k in changed for i in track.segments[k]}:
                esper.component_for_entity(ents[i], ControlPoint).position[:] = \
                    track.points[i].pos  # fmt: skip
            return
        self._shape = shape
        n = len(track.points)
        while len(ents) > n:
            esper.delete_entity(ents.pop(), immediate=True)
        kinds = point_kinds(track)
        for i in range(len(ents), n):
            ents.append(esper.create_entity(ControlPoint(i, kinds[i], np.zeros(3))))
        for i, ent in enumerate(ents):
            cp = esper.component_for_entity(ent, ControlPoint)
            cp.kind = kinds[i]
            cp.position[:] = track.points[i].pos
