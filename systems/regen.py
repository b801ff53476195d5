"""Mesh regeneration: rebuilds only the segments the last commands touched, then brings the
track's entities, the GPU buffers and (when racing) the physics world up to date."""

from __future__ import annotations

import time

import esper
import numpy as np

from components.track import ControlPoint, Segment, TrackChunk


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
        ctx.geometry_version += 1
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
        for ent, _ in esper.get_component(ControlPoint):
            esper.delete_entity(ent, immediate=True)
        for ent, _ in esper.get_component(Segment):
            esper.delete_entity(ent, immediate=True)
        for ent, _ in esper.get_component(TrackChunk):
            esper.delete_entity(ent, immediate=True)
        track, geom = session.track, session.geometry
        for i, (p, kind) in enumerate(zip(track.points, point_kinds(track), strict=True)):
            esper.create_entity(ControlPoint(i, kind, np.array(p.pos, dtype=np.float64)))
        for k, seg in enumerate(track.segments):
            esper.create_entity(Segment(k, len(seg)))
        for chunk in geom.chunks():
            esper.create_entity(TrackChunk(chunk))
        self.structure = session.structure_version
        if self.renderer is not None:
            self.renderer.set_track(geom)
        ctx.physics_world = None  # rebuilt when the race starts

    def update(self, changed: set[int]) -> None:
        geom = self.ctx.session.geometry
        for ent, tc in esper.get_component(TrackChunk):
            if tc.data.segment in changed:
                esper.delete_entity(ent, immediate=True)
        for k in sorted(changed):
            for chunk in geom.segments[k].chunks:
                esper.create_entity(TrackChunk(chunk))
        self.sync_points()
        if self.renderer is not None:
            self.renderer.update_track(geom, changed)
        world = self.ctx.physics_world
        if world is not None and self.ctx.mode == "race":
            world.rebuild()
        else:  # an edit in the editor: the race builds its physics world when it starts
            self.ctx.physics_world = None

    def sync_points(self) -> None:
        track = self.ctx.session.track
        for _, cp in esper.get_component(ControlPoint):
            cp.position[:] = track.points[cp.index].pos
