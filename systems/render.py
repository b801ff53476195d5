"""Rendering: hands the renderer this frame's camera, car, gates, editor overlays and HUD."""

from __future__ import annotations

import esper
import numpy as np

from gforce.components.car import Car
from gforce.components.track import ControlPoint
from gforce.context import EDITOR
from gforce.gfx import mat
from gforce.gfx.scene import Lines, Markers

from .camera import interpolated_pose

KIND_COLORS = {
    "end": (1.0, 0.25, 0.2),  # start/finish line and open ends
    "joint": (1.0, 0.85, 0.2),
    "handle": (0.3, 0.85, 1.0),
    "inner": (0.85, 0.85, 0.9),
}
SELECTED_COLOR = (1.0, 0.2, 1.0)


def editor_overlays(ctx) -> list:
    points = sorted(esper.get_component(ControlPoint), key=lambda ec: ec[1].index)
    if not points:
        return []
    pos = np.array([cp.position for _, cp in points])
    colors = np.array([KIND_COLORS[cp.kind] for _, cp in points])
    sizes = np.full(len(points), 13.0)
    for i, (_, cp) in enumerate(points):
        if cp.kind in ("joint", "end"):
            sizes[i] = 16.0
    selected = ctx.tool.selected if ctx.tool is not None else None
    if selected is not None and selected < len(points):
        colors[selected] = SELECTED_COLOR
        sizes[selected] = 20.0
    pairs = []
    for seg in ctx.session.track.segments:
        for a, b in zip(seg[:-1], seg[1:], strict=True):
            pairs += [pos[a], pos[b]]
    out = [Lines(np.array(pairs), (1.0, 1.0, 1.0, 0.7), 1.5, pairs=True)]
    cps = ctx.session.track.checkpoints
    if cps:
        lifted = pos[cps] + np.array([0.0, 4.0, 0.0])  # a flag above each checkpoint joint
        out.append(Markers(lifted, np.tile((0.2, 1.0, 0.4), (len(cps), 1)), 10.0))
    out.append(Markers(pos, colors, sizes))
    return out


class RenderSystem(esper.Processor):
    def __init__(self, ctx, renderer, hud_system, gates=None):
        self.ctx = ctx
        self.renderer = renderer
        self.hud_system = hud_system
        self.gates = gates  # () -> list of scene.Gate

    def process(self) -> None:
        ctx = self.ctx
        car_matrix = None
        for _, car in esper.get_component(Car):
            pos, fwd, up = interpolated_pose(car, ctx.alpha)
            car_matrix = mat.from_frame(pos, fwd, up)
            break
        overlays = editor_overlays(ctx) if ctx.mode == EDITOR else []
        gates = self.gates() if self.gates else []
        self.renderer.draw_frame(ctx.camera, car_matrix, gates, overlays, self.hud_system.hud)
