"""The editor's tools: turns input intents (clicks, drags, held keys) into edit commands and
camera moves. It never changes the track itself: it returns commands for the command system.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from components.intents import Key, PointerDown, PointerMove, PointerUp, Wheel

from .commands import (
    AppendSegment,
    DeletePoint,
    InsertPoint,
    MovePoints,
    SetRoll,
    SetWidth,
    ToggleCheckpoint,
    ToggleClosed,
)
from .picking import drag_on_ground, drag_vertical, pick_point

ROLL_RATE = 30.0  # degrees per second while A/D is held (Ctrl: x4)
WIDTH_RATE = 4.0  # metres per second while W/S is held (Ctrl: x4)
FAST = 4.0

_gesture_ids = itertools.count(1)


@dataclass
class Drag:
    kind: str  # "point", "pan", "orbit", "lift"
    index: int | None = None
    anchor: np.ndarray | None = None
    grab: np.ndarray | None = None
    vertical: bool = False
    gesture: int = field(default_factory=lambda: next(_gesture_ids))
    macro: bool = False  # an E-insert: the insert and the drag are one undo step


@dataclass
class Action:
    """What the tool asks for: a command to apply, or a named request (undo, save, race...)."""

    command: object = None
    request: str | None = None
    macro: str | None = None  # "begin:<text>" / "end"


class EditorTool:
    def __init__(self, session, orbit):
        self.session = session
        self.orbit = orbit  # OrbitCamera
        self.selected: int | None = None
        self.drag: Drag | None = None
        self.held_gesture: dict[str, int] = {}

    # --- helpers ----------------------------------------------------------------------------
    @property
    def track(self):
        return self.session.track

    def points_array(self) -> np.ndarray:
        return np.array([p.pos for p in self.track.points], dtype=np.float64).reshape(-1, 3)

    def clamp_selection(self) -> None:
        if self.selected is not None and self.selected >= len(self.track.points):
            self.selected = len(self.track.points) - 1 if self.track.points else None

    # --- pointer ----------------------------------------------------------------------------
    def pointer_down(self, ev: PointerDown, camera, insert_held: bool) -> list[Action]:
        if ev.button == 3:
            self.drag = Drag("orbit")
            return []
        if ev.button != 1:
            return []
        hit = pick_point(camera, self.points_array(), ev.pos)
        if hit is None:
            self.drag = Drag("lift" if ev.shift else "pan")
            return []
        self.selected = hit
        anchor = np.array(self.track.points[hit].pos, dtype=np.float64)
        origin, direction = camera.screen_ray(*ev.pos)
        ground = _ray_at_height(origin, direction, anchor[1])
        grab = (ground - anchor) if ground is not None else np.zeros(3)
        grab[1] = 0.0
        if insert_held:
            target = ground if ground is not None else anchor + np.array([20.0, 0.0, 0.0])
            if not self.track.closed and hit == self.track.segments[-1][-1]:
                cmd = AppendSegment(tuple(target), order=3)
            else:
                cmd = InsertPoint(hit, tuple(target))
            self.drag = Drag("point", index=None, anchor=target, grab=np.zeros(3), macro=True)
            return [Action(macro="begin:insert point"), Action(command=cmd)]
        self.drag = Drag("point", index=hit, anchor=anchor, grab=grab, vertical=ev.shift)
        return []

    def after_insert(self, cmd) -> None:
        """The command system applied an E-insert: drag the new point from now on."""
        if self.drag is not None and self.drag.macro and self.drag.index is None:
            self.drag.index = getattr(cmd, "new_index", None)
            self.selected = self.drag.index
            if self.drag.index is not None:
                self.drag.anchor = np.array(self.track.points[self.drag.index].pos)

    def pointer_move(self, ev: PointerMove, camera, size) -> list[Action]:
        d = self.drag
        if d is None:
            return []
        if d.kind == "orbit":
            self.orbit.orbit(-ev.rel[0] * 0.3, ev.rel[1] * 0.3)
        elif d.kind == "pan":
            self.orbit.pan(ev.rel[0], ev.rel[1], size)
        elif d.kind == "lift":
            self.orbit.lift(ev.rel[1], size)
        elif d.kind == "point" and d.index is not None:
            vertical = d.vertical or ev.shift
            current = np.array(self.track.points[d.index].pos, dtype=np.float64)
            if vertical:
                new = drag_vertical(camera, ev.pos, current, np.zeros(3))
            else:
                new = drag_on_ground(camera, ev.pos, current, d.grab)
            if new is None or np.array_equal(new, current):
                return []
            merge = ("drag", d.gesture)
            return [Action(command=MovePoints(self.track, {d.index: tuple(new)}, merge_id=merge))]
        return []

    def pointer_up(self, ev: PointerUp) -> list[Action]:
        d, self.drag = self.drag, None
        if d is None:
            return []
        out = [Action(request="end-gesture")]
        if d.macro:
            out.append(Action(macro="end"))
        return out

    def cancel_drag(self) -> None:
        """The edit under way was refused: let go of the point (the button is still down)."""
        if self.drag is not None and self.drag.kind == "point":
            self.drag = Drag("none")

    def wheel(self, ev: Wheel) -> None:
        self.orbit.zoom(ev.steps)

    # --- keys -------------------------------------------------------------------------------
    def key(self, ev: Key) -> list[Action]:
        k, ctrl, shift = ev.key, ev.ctrl, ev.shift
        if ctrl and k == "z":
            return [Action(request="redo" if shift else "undo")]
        if ctrl and k == "y":
            return [Action(request="redo")]
        if (ctrl and k == "s") or k == "f5":
            return [Action(request="save")]
        if (ctrl and k == "o") or k == "f6":
            return [Action(request="open")]
        if ctrl and k == "n":
            return [Action(request="new")]
        if k in ("tab", "f2"):
            return [Action(request="race")]
        if k == "[":
            self._step_selection(-1)
        elif k == "]":
            self._step_selection(1)
        elif k == "delete" and self.selected is not None:
            return [Action(command=DeletePoint(self.selected))]
        elif k == "c" and self.selected is not None:
            return [Action(command=ToggleCheckpoint(self.selected))]
        elif k == "l":
            return [Action(command=ToggleClosed())]
        return []

    def held(self, keys: set[str], ctrl: bool, dt: float) -> list[Action]:
        """Continuous edits while A/D (roll) or W/S (width) are held: one undo step per hold."""
        out = []
        for name in ("roll", "width"):
            plus, minus = ("d", "a") if name == "roll" else ("w", "s")
            direction = (plus in keys) - (minus in keys)
            if direction == 0 or self.selected is None:
                if name in self.held_gesture:
                    del self.held_gesture[name]
                    out.append(Action(request="end-gesture"))
                continue
            gesture = self.held_gesture.setdefault(name, next(_gesture_ids))
            p = self.track.points[self.selected]
            rate = (ROLL_RATE if name == "roll" else WIDTH_RATE) * (FAST if ctrl else 1.0)
            step = direction * rate * dt
            merge = (name, gesture, self.selected)
            if name == "roll":
                out.append(Action(command=SetRoll(self.track, self.selected, p.roll + step, merge)))
            else:
                out.append(Action(command=SetWidth(self.track, self.selected, p.width + step,
                                                   merge)))  # fmt: skip
        return out

    def _step_selection(self, step: int) -> None:
        n = len(self.track.points)
        if n == 0:
            return
        self.selected = 0 if self.selected is None else (self.selected + step) % n


def _ray_at_height(origin, direction, y: float) -> np.ndarray | None:
    if abs(direction[1]) < 1e-9:
        return None
    t = (y - origin[1]) / direction[1]
    return origin + t * direction if t > 0 else None
