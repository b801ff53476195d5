"""HUD: what the overlay shows this frame, as plain data for the renderer (gforce.gfx.scene.Hud)."""

from __future__ import annotations

import esper

from gforce.components.car import Car
from gforce.editor.precision import KEY_ROWS as PRECISION_KEYS
from gforce.gfx.scene import Hud, Menu
from gforce.settings import binding_label
from gforce.state import DEFAULT_BINDINGS, Mode

from .editor_clarity import editor_panel
from .race import race_hud
from .regen import point_kinds
from .render import KIND_COLORS, SELECTED_COLOR
from .surface_warning import SurfaceWarning

RACE_KEYS = [
    ("W / Up", "accelerate"),
    ("S / Down", "brake, reverse"),
    ("A D / Left Right", "steer"),
    ("Shift", "boost (heats the engine)"),
    ("R", "back to the last checkpoint"),
    ("Tab", "edit this track"),
    ("Ctrl+S / Ctrl+O", "save / open a track"),
    ("Esc", "pause menu"),
    ("F1  /  F11", "these keys (the race waits)  /  fullscreen"),
    ("pad: triggers", "accelerate / brake (B brakes too)"),
    ("pad: left stick, d-pad", "steer"),
    ("pad: A  /  Y", "boost / back to the last checkpoint"),
    ("pad: Back  /  Start", "restart / pause menu (menus: d-pad, A confirms, B back)"),
]
BOUND_ROWS = 5  # RACE_KEYS' first rows are the race actions' keys, which the player rebinds


def race_keys(bindings) -> list[tuple[str, str]]:
    """The race's help with the player's keys (gforce.state.Settings.bindings) in place of the
    default ones in its first rows."""

    def keys(action: str) -> str:
        return binding_label(bindings.get(action, ())) or "none"

    bound = [(keys("throttle"), "accelerate"), (keys("brake"), "brake, reverse"),
             (f"{keys('left')}  ·  {keys('right')}", "steer left · right"),
             (keys("boost"), "boost (heats the engine)"),
             (keys("reset"), "back to the last checkpoint"),
             (keys("restart"), "restart the race")]  # fmt: skip
    return bound + RACE_KEYS[BOUND_ROWS:]


DEFAULT_RACE_KEYS = race_keys(DEFAULT_BINDINGS)
EDITOR_KEYS = [
    ("drag a point", "move it on the ground (Shift: up/down)"),
    ("drag empty space", "pan (Shift: camera up/down)"),
    ("right-drag / wheel", "orbit / zoom"),
    ("A D  /  W S", "roll / width: a step a tap, repeats held (Ctrl: bigger)"),
    *PRECISION_KEYS,
    ("[  ]", "previous / next point"),
    ("E + drag a point", "insert a point after it (end: new segment)"),
    ("K + drag", "sketch a path: from the end it carries on, else a new track"),
    ("P", "a piece at the selected joint: loop, corkscrew, helix, hairpin, jump, S-bend"),
    ("Shift+click / Ctrl+drag", "select more points / a box of them (Ctrl+Shift: add)"),
    (",  .   -  =   M   Ctrl+C V D", "rotate, scale, mirror them; copy, paste, duplicate"),
    ("Delete", "remove the selected point"),
    ("C  /  L", "checkpoint on a joint / close or open the loop"),
    ("Ctrl+Z / Ctrl+Y", "undo / redo (a whole drag is one step)"),
    ("Ctrl+S F5 / Ctrl+O F6", "save / open (in the race too)"),
    ("Ctrl+Shift+S / Ctrl+N", "save as / new track"),
    ("Home  /  F", "view the whole track / the selected point"),
    ("Tab / F2", "race this track"),
    ("Shift+Tab", "race from the selected joint (a test run)"),
    ("Esc", "menu (with several points selected: keep just one)"),
]


def editor_status(document, selected: int | None, status: str, chosen: int = 1) -> str:
    """The editor's status line: how many points are selected when several are, the selected
    point (index, kind, position, roll, width), or the track in brief; then the latest message
    (a refusal, undo, saved...)."""
    track = document.track
    parts = [f"{chosen} points selected"] if chosen > 1 else []
    if selected is not None and selected < len(track.points):
        i = selected
        p = track.points[i]
        kind = point_kinds(track)[i].value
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
        size = f"{len(track.points)} points in {len(track.segments)} segments"
        parts.append(f"{shape} of {document.geometry.length:.0f} m, {size} · click a point to "
                     "select it · F1 keys")  # fmt: skip
    if status:
        parts.append(status)
    return "   ·   ".join(parts)


class HudSystem(esper.Processor):
    """Fills the HudFrame resource: title, status line, help, the open dialog and, racing,
    the race's speed, timers, splits and banners."""

    def __init__(self, ui, clock, document, tool, race_state, hud_frame, settings=None):
        self.ui, self.clock, self.document, self.tool = ui, clock, document, tool
        self.race_state, self.hud_frame, self.settings = race_state, hud_frame, settings
        self.surface_warning = SurfaceWarning()

    def process(self) -> None:
        ui, doc = self.ui, self.document
        hud = Hud()
        name = doc.track.name
        message = doc.status.current()
        if ui.mode is Mode.EDITOR:
            hud.title = f"EDITOR — {name}{' •' if doc.dirty else ''}"
            hud.status = editor_status(doc, self.tool.selected, message,
                                       len(self.tool.selection))  # fmt: skip
            hud.help = EDITOR_KEYS if ui.show_help else None
            hud.editor = editor_panel(doc, self.tool, KIND_COLORS, SELECTED_COLOR)
            hud.piece = self.tool.pieces.panel(self.tool)
        else:
            hud.title = name
            if ui.show_help:
                s = self.settings
                hud.help = race_keys(s.bindings) if s is not None else DEFAULT_RACE_KEYS
            hud.status = message
            for _, car in esper.get_component(Car):
                race_hud(self.race_state, car, hud, self.clock.time)
                hud.surface_warning = self.surface_warning.follow(self.race_state.sim, car.state,
                                                                  self.clock.time)  # fmt: skip
                break
        if ui.dialog is not None:
            d = ui.dialog
            title = d.title + (f"  ({d.hint})" if d.hint else "")
            hud.menu = Menu(title, d.rows(), d.highlighted())
        self.hud_frame.hud = hud
