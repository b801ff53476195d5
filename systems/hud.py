"""HUD: what the overlay shows this frame, as plain data for the renderer (game.gfx.scene.Hud)."""

from __future__ import annotations

import esper

from gforce.components.car import Car
from gforce.context import EDITOR
from gforce.gfx.scene import Hud, Menu

RACE_KEYS = [
    ("W / Up", "accelerate"),
    ("S / Down", "brake, reverse"),
    ("A D / Left Right", "steer"),
    ("Shift", "boost (heats the engine)"),
    ("R", "back to the last checkpoint"),
    ("Tab", "edit this track"),
    ("Esc", "pause menu"),
    ("F11", "fullscreen"),
]
EDITOR_KEYS = [
    ("drag a point", "move it on the ground (Shift: up/down)"),
    ("drag empty space", "pan (Shift: camera up/down)"),
    ("right-drag / wheel", "orbit / zoom"),
    ("A D  /  W S", "roll / width (Ctrl: faster)"),
    ("[  ]", "previous / next point"),
    ("E + drag a point", "insert a point after it (end: new segment)"),
    ("Delete", "remove the selected point"),
    ("C  /  L", "checkpoint on a joint / close or open the loop"),
    ("Ctrl+Z / Ctrl+Y", "undo / redo (a whole drag is one step)"),
    ("Ctrl+S F5 / Ctrl+O F6", "save / open"),
    ("Ctrl+N", "new track"),
    ("Home  /  F", "view the whole track / the selected point"),
    ("Tab / F2", "race this track"),
    ("Esc", "menu"),
]


def editor_status(ctx) -> str:
    """The editor's status line: the selected point (index, kind, position, roll, width), or
    the track in brief; then the latest message (a refusal, undo, saved...)."""
    session, tool = ctx.session, ctx.tool
    track = session.track
    parts = []
    if tool is not None and tool.selected is not None and tool.selected < len(track.points):
        from gforce.systems.regen import point_kinds

        i = tool.selected
        p = track.points[i]
        kind = point_kinds(track)[i]
        if i == track.segments[0][0]:
            kind = "start"
        elif kind == "end":
            kind = "end of the track"
        segs = track.segments_of_point(i)
        where = "segments " + " & ".join(map(str, segs)) if len(segs) > 1 else f"segment {segs[0]}"
        checkpoint = ", checkpoint" if i in track.checkpoints else ""
        parts.append(
            f"point {i} ({kind}{checkpoint}, {where})   x {p.pos[0]:.1f}  y {p.pos[1]:.1f}"
            f"  z {p.pos[2]:.1f}   roll {p.roll:.1f}°   width {p.width:.1f} m"
        )
    else:
        shape = "circuit" if track.closed else "sprint"
        length = session.geometry.length if session.geometry is not None else 0.0
        size = f"{len(track.points)} points in {len(track.segments)} segments"
        parts.append(f"{shape} of {length:.0f} m, {size} · click a point to select it · F1 keys")
    message = session.status.current()
    if message:
        parts.append(message)
    return "   ·   ".join(parts)


class HudSystem(esper.Processor):
    def __init__(self, ctx, race_hud=None):
        self.ctx = ctx
        self.race_hud = race_hud  # fills the race part: (ctx, car, hud) -> None
        self.hud = Hud()

    def process(self) -> None:
        ctx = self.ctx
        hud = Hud()
        name = ctx.session.track.name
        if ctx.mode == EDITOR:
            hud.title = f"EDITOR — {name}{' •' if ctx.session.dirty else ''}"
            hud.status = editor_status(ctx)
            hud.help = EDITOR_KEYS if ctx.show_help else None
        else:
            hud.title = name
            hud.help = RACE_KEYS if ctx.show_help else None
            hud.status = ctx.session.status.current()
            for _, car in esper.get_component(Car):
                if self.race_hud:
                    self.race_hud(ctx, car, hud)
                break
        if ctx.dialog is not None:
            d = ctx.dialog
            title = d.title + (f"  ({d.hint})" if d.hint else "")
            hud.menu = Menu(title, d.rows(), d.highlighted())
        self.hud = hud
