"""Rendering: hands the renderer this frame's camera, the track's chunk entities, the car,
the checkpoint gates, the editor's overlays and the HUD."""

from __future__ import annotations

import esper
import numpy as np

from gforce.components.car import Car
from gforce.components.editor import SelectionBox
from gforce.components.race import Checkpoint
from gforce.components.sketch import SketchStroke
from gforce.components.track import (
    ControlPoint,
    PointKind,
    Segment,
    SegmentBuffers,
    Selected,
    TrackChunk,
)
from gforce.events import Request, Requested, TrackChanged
from gforce.gfx import mat
from gforce.gfx.chunk_table import ChunkTable
from gforce.gfx.scene import Gate, Lines, Markers
from gforce.state import Mode

from .camera import interpolated_pose
from .editor_clarity import marker_sizes, polygon_edges, warning_overlays

KIND_COLORS = {
    PointKind.END: (1.0, 0.25, 0.2),  # start/finish line and open ends
    PointKind.JOINT: (1.0, 0.85, 0.2),
    PointKind.HANDLE: (0.3, 0.85, 1.0),
    PointKind.INNER: (0.85, 0.85, 0.9),
}
SELECTED_COLOR = (1.0, 0.2, 1.0)
SKETCH_COLOR = (1.0, 0.6, 0.1, 0.95)
FLAG_LIFT = np.array([0.0, 4.0, 0.0])  # a checkpoint flag floats this far above its joint


def chunk_table() -> ChunkTable:
    """The TrackChunk entities in drawing order, with their segments' GPU buffers."""
    slots: dict[int, tuple[int, object]] = {
        ent: (seg.index, buf.gpu)
        for ent, (seg, buf) in esper.get_components(Segment, SegmentBuffers)
    }
    order = sorted(slots, key=lambda ent: slots[ent][0])
    slot_of = {ent: i for i, ent in enumerate(order)}
    chunks = [(slot_of[tc.segment], tc.data.tri_start, tc.data)
              for _, tc in esper.get_component(TrackChunk) if tc.segment in slot_of]  # fmt: skip
    chunks.sort(key=lambda c: (c[0], c[1]))
    return ChunkTable.build([c[2] for c in chunks], [c[0] for c in chunks],
                            [slots[ent][1] for ent in order])  # fmt: skip


def gates() -> list[Gate]:
    """The Checkpoint entities as the renderer's gate arches, in race order."""
    found = sorted(esper.get_component(Checkpoint), key=lambda ec: ec[1].order)
    return [Gate(cp.position, cp.tangent, cp.up, float(cp.width), cp.kind, cp.state)
            for _, cp in found]  # fmt: skip


def editor_overlays(checkpoint_joints, camera=None) -> list:
    """Markers on the ControlPoint entities (the Selected one highlighted), the control
    polygon of every Segment entity, and a flag over each checkpoint joint. Seen by `camera`,
    markers shrink with distance and handles thin out in the overview (editor_clarity)."""
    points = sorted(esper.get_component(ControlPoint), key=lambda ec: ec[1].index)
    if not points:
        return []
    pos = np.array([cp.position for _, cp in points])
    colors = np.array([KIND_COLORS[cp.kind] for _, cp in points])
    sizes = np.array([16.0 if cp.kind in (PointKind.JOINT, PointKind.END) else 13.0
                      for _, cp in points])  # fmt: skip
    for ent, tag in esper.get_component(Selected):
        cp = esper.try_component(ent, ControlPoint)
        if cp is not None and cp.index < len(points):
            colors[cp.index] = SELECTED_COLOR
            sizes[cp.index] = 20.0 if tag.primary else 17.0
    segments = sorted(esper.get_component(Segment), key=lambda ec: ec[1].index)
    sizes, shown = marker_sizes(pos, [cp.kind for _, cp in points], sizes, camera,
                                [seg.points for _, seg in segments])  # fmt: skip
    shown |= np.all(colors == SELECTED_COLOR, axis=1)  # a selected point always shows
    a, b = polygon_edges([seg.points for _, seg in segments], shown)
    out = []
    if len(a):
        out.append(Lines(np.stack((pos[a], pos[b]), axis=1).reshape(-1, 3), (1.0, 1.0, 1.0, 0.7),
                         1.5, pairs=True))  # fmt: skip
    joints = [j for j in checkpoint_joints if 0 <= j < len(points)]
    if joints:
        out.append(Markers(pos[joints] + FLAG_LIFT, np.tile((0.2, 1.0, 0.4), (len(joints), 1)),
                           10.0))  # fmt: skip
    out.append(Markers(pos[shown], colors[shown], sizes[shown]))
    for _, box in esper.get_component(SelectionBox):  # a box select being drawn
        out.append(Lines(box.corners, (1.0, 0.2, 1.0, 0.9), 1.5, closed=True))
    for _, stroke in esper.get_component(SketchStroke):  # a path being sketched (K+drag)
        out.append(Lines(stroke.points, SKETCH_COLOR, 3.0))
    return out + warning_overlays()  # where a stopped drag would break the track


class RenderSystem(esper.Processor):
    def __init__(self, ui, view, clock, document, hud_frame, renderer, bus, ghost=None):
        self.ui, self.view, self.clock = ui, view, clock
        self.document, self.hud_frame, self.renderer = document, hud_frame, renderer
        self.ghost = ghost  # gforce.systems.ghost.GhostView: the ghost car to draw, if any
        self._table: ChunkTable | None = None
        bus.subscribe(TrackChanged, self._stale)
        bus.subscribe(Requested, self._requested)

    def _requested(self, event: Requested) -> None:
        if event.request is Request.PLACE_WORLD:  # "Re-place ground and scenery"
            self.renderer.place_world(self.document.geometry)

    def _stale(self, _event) -> None:
        self._table = None  # rebuilt from the entities after the regeneration system ran

    def process(self) -> None:
        if self._table is None:
            self._table = chunk_table()
        car_matrix = None
        for _, car in esper.get_component(Car):
            pos, fwd, up = interpolated_pose(car, self.clock.alpha)
            car_matrix = mat.from_frame(pos, fwd, up)
            break
        racing = self.ui.mode in (Mode.RACE, Mode.REPLAY)  # a replay shows the race's gates
        editing = self.ui.mode is Mode.EDITOR  # the menu shows the track without its points
        overlays = (editor_overlays(self.document.track.checkpoints, self.view.camera)
                    if editing else [])  # fmt: skip
        ghost_matrix = None
        if self.ghost is not None and self.ghost.visible and self.ui.mode is Mode.RACE:
            ghost_matrix = mat.from_frame(*interpolated_pose(self.ghost, self.clock.alpha))
        self.renderer.draw_frame(self.view.camera, car_matrix, gates() if racing else [],
                                 overlays, self.hud_frame.hud, chunks=self._table,
                                 ghost_matrix=ghost_matrix)  # fmt: skip
