"""HUD: what the overlay shows this frame, as plain data for the renderer (game.gfx.scene.Hud)."""

from __future__ import annotations

import esper

from components.car import Car
from game.context import EDITOR
from game.gfx.scene import Hud, Menu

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
    ("Ctrl+Z / Ctrl+Y", "undo / redo"),
    ("Ctrl+S F5 / Ctrl+O F6", "save / open"),
    ("Ctrl+N", "new track"),
    ("Tab / F2", "race this track"),
]


def editor_status(ctx) -> str:
    session, tool = ctx.session, ctx.tool
    parts = []
    if tool is not None and tool.selected is not None and tool.selected < len(session.track.points):
        from systems.regen import point_kinds

        i = tool.selected
        p = session.track.points[i]
        kind = point_kinds(session.track)[i]
        checkpoint = " · checkpoint" if i in session.track.checkpoints else ""
        parts.append(
            f"point {i} ({kind}{checkpoint})  x {p.pos[0]:.1f}  y {p.pos[1]:.1f}  z {p.pos[2]:.1f}"
            f"  roll {p.roll:.1f}°  width {p.width:.1f} m"
        )
    else:
        parts.append("click a point to select it · F1 keys")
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
