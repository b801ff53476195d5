"""Mesh regeneration: rebuilds only the segments the last commands touched, then brings the
track's entities, the GPU buffers and (when racing) the physics world up to date."""

from __future__ import annotations

import time

import esper
import numpy as np

from gforce.components.track import ControlPoint, Segment, TrackChunk


def point_kinds(track) -> list[str]:
    """Kind of every control point: end (start line or open end), joint, handle or inner."""
    kinds = ["inner"] * len(track.points)
    for seg in track.segments:
        if len(seg) > 2:
            kinds[seg[1]] = kinds[seg[-2]] = "handle"
    for seg in track.segments:  # an order-2 segment's ends are joints, not handles
        kinds[seg[0]] = kinds[seg[-1]] = "joint"
    kinds[track.segments[0][0]] = "end"
    if not track.closed:
        kinds[track.segments[-1][-1]] = "end"
    return kinds


class RegenerationSystem(esper.Processor):
    def __init__(self, ctx, renderer=None):
        self.ctx = ctx
        self.renderer = renderer
        self.structure = -1
        self.last_ms: list[float] = []  # rebuild and upload, every time something changed
        self.latency_ms: list[float] = []  # drag event handled → its mesh on the GPU
        self.finish_gpu = False  # benchmarks: wait for the upload to reach the GPU (glFinish)
        self.point_entities: list[int] = []  # ControlPoint entities, by point index
        self.chunk_entities: list[list[int]] = []  # TrackChunk entities, by segment
        self._shape: tuple | None = None  # closed and segments when the kinds were worked out

    def process(self) -> None:
        ctx = self.ctx
        session = ctx.session
        if session.pending is not None and not session.pending and \
                self.structure == session.structure_version:  # fmt: skip
            session.edit_started = None  # the motion changed nothing
            return
        t0 = time.perf_counter()
        changed = session.rebuild()
        if changed is None or self.structure != session.structure_version:
            self.resync_all()
        elif changed:
            self.update(changed)
        else:
            self.sync_points()
        if self.finish_gpu and self.renderer is not None:
            from OpenGL import GL

            GL.glFinish()
        now = time.perf_counter()
        self.last_ms.append((now - t0) * 1e3)
        if session.edit_started is not None:
            self.latency_ms.append((now - session.edit_started) * 1e3)
            session.edit_started = None

    # --- entities ---------------------------------------------------------------------------
    def resync_all(self) -> None:
        ctx, session = self.ctx, self.ctx.session
        for ent, _ in esper.get_component(Segment):
            esper.delete_entity(ent, immediate=True)
        for ent, _ in esper.get_component(TrackChunk):
            esper.delete_entity(ent, immediate=True)
        track, geom = session.track, session.geometry
        self.sync_points()
        for k, seg in enumerate(track.segments):
            esper.create_entity(Segment(k, len(seg)))
        self.chunk_entities = [[esper.create_entity(TrackChunk(c)) for c in g.chunks]
                               for g in geom.segments]  # fmt: skip
        self.structure = session.structure_version
        if self.renderer is not None:
            # the renderer keeps the buffers of the segments the geometry kept
            self.renderer.set_track(geom)
        ctx.physics_world = None  # rebuilt when the race starts

    def update(self, changed: set[int]) -> None:
        """Some segments were re-meshed (their number is the same): their chunks, their
        order, the control points (an insert or a delete renumbers them) and the GPU."""
        session = self.ctx.session
        geom, track = session.geometry, session.track
        for k in sorted(changed):  # the segment's chunk entities take its new chunks
            ents, chunks = self.chunk_entities[k], geom.segments[k].chunks
            while len(ents) > len(chunks):
                esper.delete_entity(ents.pop(), immediate=True)
            for m, chunk in enumerate(chunks):
                if m < len(ents):
                    esper.component_for_entity(ents[m], TrackChunk).data = chunk
                else:
                    ents.append(esper.create_entity(TrackChunk(chunk)))
        for _, seg in esper.get_component(Segment):
            if seg.index in changed:
                seg.order = len(track.segments[seg.index])
        self.sync_points(changed)
        if self.renderer is not None:
            self.renderer.update_track(geom, changed)
        world = self.ctx.physics_world
        if world is not None and self.ctx.mode == "race":
            world.rebuild()
        else:  # an edit in the editor: the race builds its physics world when it starts
            self.ctx.physics_world = None

    def sync_points(self, changed: set[int] | None = None) -> None:
        """One ControlPoint entity per point, in index order, with its kind and position;
        entities are kept, and made or deleted only when the number of points changes. With
        the segments unchanged in number and membership (a drag), only the points of the
        `changed` segments are copied."""
        track = self.ctx.session.track
        shape = (track.closed, [list(seg) for seg in track.segments])
        ents = self.point_entities
        if changed is not None and shape == self._shape and len(ents) == len(track.points):
            points = {i for k in changed for i in track.segments[k]}
            for i in points:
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
