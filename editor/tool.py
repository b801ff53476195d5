"""The editor's tools: turns input intents (clicks, drags, held keys) into edit commands and
camera moves. It never changes the track itself: it returns commands for the command system.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from gforce.events import ApplyCommand, BeginMacro, EndGesture, EndMacro, Redo, Undo
from gforce.intents import Key, PointerDown, PointerMove, PointerUp, Wheel

from . import precision
from .commands import (
    AppendSegment,
    DeletePoint,
    InsertPoint,
    MovePoints,
    ToggleCheckpoint,
    ToggleClosed,
    insert_after,
)
from .drag_warnings import would_break
from .picking import drag_on_ground, drag_vertical, pick_point, ray_plane
from .piece_tool import PIECE_KEY, PiecePlacement
from .property_panel import PropertyPanel
from .selection_tool import SelectionGestures
from .sketch_tool import SKETCH_KEY, SketchTool
from .snapping import Snapping
from .stepping import STEP_KEYS, SteppedKeys
from .view_follow import ViewFollow

HELD_KEYS = STEP_KEYS  # A/D roll, W/S width: a step a tap, repeating when held (stepping.py)
CTRL_SHORTCUTS = {"z", "y", "s", "o", "n", "d"}  # Ctrl+S saves: it never shrinks the width
INSERT_START_PX = 4.0  # an E-drag inserts once the mouse has moved this far
START_VIEW_M = 240.0  # the editor opens on about this much track from the start line
START_VIEW_YAW, START_VIEW_PITCH = 30.0, 42.0  # degrees: from behind the start, a bit aside
FOCUS_DISTANCE = 90.0

_gesture_ids = itertools.count(1)


@dataclass
class Drag:
    kind: str  # "point", "insert" (E held, not moved yet), "pan", "orbit", "lift", "none",
    # "blocked" (a point drag stopped where the track last built: drag_warnings shows why)
    index: int | None = None
    grab: np.ndarray | None = None  # cursor hit minus the point, kept through the drag
    vertical: bool = False  # Shift at the press: up/down
    moving_vertically: bool = False  # the mode the grab offset was taken for
    start: tuple[float, float] = (0.0, 0.0)
    gesture: int = field(default_factory=lambda: next(_gesture_ids))
    macro: bool = False  # an E-insert: the insert and the drag are one undo step
    new_segment: bool = False  # dragging the end of a segment just added: reshape it
    source: int | None = None  # an E-insert: the point it inserts after
    toggle: bool = False  # a Shift-press on a point: a click toggles it in the selection


Action = ApplyCommand | BeginMacro | EndMacro | EndGesture | Undo | Redo  # what the tool sends


class EditorTool:
    def __init__(self, document, orbit):
        self.document = document  # gforce.document.TrackDocument: read, never changed here
        self.orbit = orbit  # OrbitCamera
        self.selected: int | None = None
        self.drag: Drag | None = None
        self.steps = SteppedKeys(lambda: next(_gesture_ids))  # held A/D/W/S
        self.snapping = Snapping()
        self.panel = PropertyPanel()  # typed values
        self.follow = ViewFollow()  # the camera keeping the selection in view
        self.warnings = None  # drag_warnings.Warnings: where a stopped drag would break
        self._blocked_move = None  # the move to check this frame, past where the drag stopped
        self._last_move = None  # the drag's latest move (the one a refusal refused)
        self.group = SelectionGestures()  # several points selected (selection_tool.py)
        self.pieces = PiecePlacement()  # P: a piece at the selected joint (piece_tool.py)
        self.sketch = SketchTool(self)  # K+drag draws a path that becomes track

    # --- helpers ----------------------------------------------------------------------------
    @property
    def track(self):
        return self.document.track

    def points_array(self) -> np.ndarray:
        return np.array([p.pos for p in self.track.points], dtype=np.float64).reshape(-1, 3)

    def clamp_selection(self) -> None:
        if self.selected is not None and self.selected >= len(self.track.points):
            self.selected = len(self.track.points) - 1 if self.track.points else None
        self.group.sync(self)

    @property
    def selection(self) -> set[int]:
        """Every selected point (the primary `selected` among them)."""
        return self.group.chosen(self)

    @selection.setter
    def selection(self, points: set[int]) -> None:
        primary = self.selected if self.selected in points else min(points, default=None)
        self.group.choose(self, points, primary)

    @property
    def dragging_point(self) -> bool:
        return self.drag is not None and self.drag.kind in ("point", "insert", "blocked")

    # --- camera -----------------------------------------------------------------------------
    def frame_start(self, geometry=None, size=(1280, 720)) -> None:
        """Look at the first stretch of track from behind the start line and a little to the
        side, as close as keeps it all on screen, so the road shows between the markers (Home
        shows the whole track)."""
        track, orbit = self.track, self.orbit
        start = np.array(track.points[track.segments[0][0]].pos, dtype=np.float64)
        if geometry is not None:
            line = geometry.centerline()
            keep = line.s <= START_VIEW_M
            if track.closed:
                keep |= line.s >= line.length - START_VIEW_M / 10
            near, ahead = line.position[keep], line.tangent[0]
        else:
            near = self.points_array()
            near = near[np.linalg.norm(near - start, axis=1) <= START_VIEW_M]
            ahead = near[min(1, len(near) - 1)] - start
        near = np.vstack((near.reshape(-1, 3), start))
        lo, hi = near.min(axis=0), near.max(axis=0)
        orbit.target = 0.5 * (lo + hi)
        if math.hypot(ahead[0], ahead[2]) > 1e-9:  # behind the start, looking along the track
            orbit.yaw = (math.degrees(math.atan2(-ahead[0], -ahead[2])) + START_VIEW_YAW) % 360.0
        orbit.pitch = START_VIEW_PITCH
        w, h = size
        margin = 0.06 * h
        orbit.distance = 30.0
        while orbit.distance < 5000.0:
            px, in_front = orbit.camera(size).project(near)
            inside = (px[:, 0] > margin) & (px[:, 0] < w - margin) & (px[:, 1] > 2 * margin)
            if (in_front & inside & (px[:, 1] < h - 2 * margin)).all():
                break
            orbit.distance *= 1.08

    def frame_all(self) -> None:
        self.orbit.frame(self.points_array())

    def focus_selected(self) -> None:
        if self.selected is not None:
            self.orbit.target = self.points_array()[self.selected].copy()
            self.orbit.distance = min(self.orbit.distance, FOCUS_DISTANCE)

    # --- pointer ----------------------------------------------------------------------------
    def pointer_down(self, ev: PointerDown, camera, insert_held: bool,
                     points: np.ndarray | None = None,
                     sketch_held: bool = False) -> list[Action]:  # fmt: skip
        """points: the control points as the scene shows them (the ControlPoint entities'
        positions, by index); None reads the track."""
        self.follow.stop()  # the player takes the view: the camera stops gliding
        if ev.button == 3:
            self.drag = Drag("orbit")
            return []
        if ev.button == 2:
            self.drag = Drag("pan")
            return []
        if ev.button != 1:
            return []
        if self.pieces.active:  # placing a piece: the left button only pans
            self.drag = Drag("pan", start=tuple(ev.pos))
            return []
        if sketch_held:
            return self.sketch.begin(ev.pos, camera)
        if ev.ctrl:  # Ctrl+drag: box select (Ctrl+Shift adds to the selection)
            self.drag = Drag("box", start=tuple(ev.pos), vertical=ev.shift)
            return []
        hit = pick_point(camera, self.points_array() if points is None else points, ev.pos)
        if hit is None:
            self.drag = Drag("lift" if ev.shift else "pan", start=tuple(ev.pos))
            return []
        if insert_held:
            self.selected = hit
            self.drag = Drag("insert", index=hit, start=tuple(ev.pos))
            return []
        toggle = self.group.press_point(self, hit, ev.shift)
        grab = self._grab(camera, ev.pos, hit, ev.shift)
        self.drag = Drag("point", index=hit, grab=grab, vertical=ev.shift,
                         moving_vertically=ev.shift, start=tuple(ev.pos),
                         toggle=toggle)  # fmt: skip
        return []

    def _grab(self, camera, pixel, i: int, vertical: bool) -> np.ndarray:
        """Where the cursor meets the drag plane, relative to point i: the point keeps this
        offset from the cursor, so it does not jump when the drag starts."""
        anchor = np.array(self.track.points[i].pos, dtype=np.float64)
        origin, direction = camera.screen_ray(*pixel)
        if vertical:
            facing = np.asarray(camera.eye, dtype=np.float64) - anchor
            facing[1] = 0.0
            n = np.linalg.norm(facing)
            hit = ray_plane(origin, direction, anchor, facing / n) if n > 1e-9 else None
            grab = np.zeros(3) if hit is None else hit - anchor
            grab[0] = grab[2] = 0.0
        else:
            hit = ray_plane(origin, direction, anchor, np.array([0.0, 1.0, 0.0]))
            grab = np.zeros(3) if hit is None else hit - anchor
            grab[1] = 0.0
        return grab

    def applied(self, cmd) -> None:
        """The command system applied a command: a new point becomes the selection, and an
        E-drag drags it from now on."""
        new_index = getattr(cmd, "new_index", None)
        if new_index is None:
            return
        self.selected = new_index
        self.group.applied(self, cmd)  # a paste: the pasted run becomes the selection
        d = self.drag
        if d is not None and d.macro and d.index is None:
            d.index = new_index
            d.new_segment = isinstance(cmd, AppendSegment)

    def pointer_move(self, ev: PointerMove, camera, size) -> list[Action]:
        if self.sketch.active:
            return self.sketch.move(ev.pos, ev.buttons, camera)
        d = self.drag
        if d is None:
            return []
        if not any(ev.buttons):  # the release happened where we did not see it
            return self.pointer_up(PointerUp(0, ev.pos), insert=False)
        if d.kind == "orbit":
            self.orbit.orbit(-ev.rel[0] * 0.3, ev.rel[1] * 0.3)
        elif d.kind == "pan":
            self.orbit.pan(ev.rel[0], ev.rel[1], size)
        elif d.kind == "lift":
            self.orbit.lift(ev.rel[1], size)
        elif d.kind == "box":
            self.group.box_move(self, d.start, ev.pos, camera)
        elif d.kind == "insert":
            return self._start_insert(ev, camera)
        elif d.kind in ("point", "blocked") and d.index is not None:
            return self._move_point(d, ev, camera)
        return []

    def _start_insert(self, ev: PointerMove, camera) -> list[Action]:
        d = self.drag
        if math.dist(ev.pos, d.start) < INSERT_START_PX:
            return []
        source = np.array(self.track.points[d.index].pos, dtype=np.float64)
        origin, direction = camera.screen_ray(*ev.pos)
        target = ray_plane(origin, direction, source, np.array([0.0, 1.0, 0.0]))
        if target is None:
            return []
        if not self.track.closed and d.index == self.track.segments[-1][-1]:
            cmd = AppendSegment(tuple(target), order=4)
        else:
            cmd = InsertPoint(d.index, tuple(target))
        begin = [] if d.macro else [BeginMacro("insert point")]  # a retry: the step is open
        self.drag = Drag("point", index=None, grab=np.zeros(3), macro=True, source=d.index,
                         start=d.start, gesture=d.gesture)  # fmt: skip
        return [*begin, ApplyCommand(cmd)]

    def _move_point(self, d: Drag, ev: PointerMove, camera) -> list[Action]:
        if d.toggle:  # a Shift-press: a click toggles the point, a drag moves it
            if math.dist(ev.pos, d.start) < INSERT_START_PX:
                return []
            d.toggle = False
            self.group.start_drag(self, d.index)
        vertical = d.vertical or ev.shift
        if vertical != d.moving_vertically:  # Shift pressed or let go mid-drag: re-grab
            d.grab = self._grab(camera, ev.pos, d.index, vertical)
            d.moving_vertically = vertical
            return []
        current = np.array(self.track.points[d.index].pos, dtype=np.float64)
        if vertical:
            new = drag_vertical(camera, ev.pos, current, d.grab)
        else:
            new = drag_on_ground(camera, ev.pos, current, d.grab)
        if new is None:
            return []
        merge = ("drag", d.gesture)
        for target in self.snapping.drag_targets(self.track, d.index, new, vertical):
            if np.array_equal(target, current):
                if d.kind == "blocked":  # back where the drag stopped: nothing breaks here
                    d.kind, self.warnings = "point", None
                return []
            moves = self.group.drag_moves(self, d.index, target)  # the whole selection follows
            if d.new_segment:
                moves = self._reshape_new_segment(target) or moves
            cmd = MovePoints(self.track, moves, merge_id=merge)
            if cmd.changes:  # a snapped handle that cannot keep its joint smooth: unsnapped
                break
        if d.kind == "blocked":  # checked once a frame, in drag_check
            self._blocked_move = cmd
            return []
        self._last_move = cmd
        return [ApplyCommand(cmd)]

    def drag_check(self) -> list[Action]:
        """Once a frame while a drag is stopped: where the cursor's move would break the track
        (self.warnings, for the renderer), or, once it would build again, that move (the point
        follows the cursor again, in the same undo step)."""
        cmd, self._blocked_move = self._blocked_move, None
        d = self.drag
        if cmd is None or d is None or d.kind != "blocked":
            return []
        warnings = would_break(self.document.geometry, cmd)
        if warnings is None or warnings:
            self.warnings = warnings or self.warnings  # no place to show: keep the last ones
            return []
        d.kind, self.warnings = "point", None
        self._last_move = cmd
        return [ApplyCommand(cmd)]

    def _reshape_new_segment(self, end: np.ndarray) -> dict | None:
        """While the end of a segment just added is dragged, its handles follow: the first on
        the tangent of the track's old end, the others on the way to the cursor (the shape
        AppendSegment gives), so the new curve leaves the old end smoothly at any reach."""
        seg = self.track.segments[-1]
        if self.track.closed or seg[-1] != self.drag.index or len(seg) < 3:
            return None
        p0 = np.array(self.track.points[seg[0]].pos, dtype=np.float64)
        h1 = np.array(self.track.points[seg[1]].pos, dtype=np.float64)
        t = h1 - p0
        if not np.linalg.norm(t) or not np.linalg.norm(end - p0):
            return None
        t /= np.linalg.norm(t)
        reach = float(np.linalg.norm(end - p0))
        order = len(seg)
        h1 = p0 + t * reach / (order - 1)
        moves = {seg[1]: tuple(h1)}
        for m in range(2, order - 1):
            moves[seg[m]] = tuple(h1 + (end - h1) * (m - 1) / (order - 2))
        moves[seg[-1]] = tuple(end)
        return moves

    def pointer_up(self, ev: PointerUp, insert: bool = True) -> list[Action]:
        if self.sketch.active:
            return self.sketch.end() if ev.button == 1 else []
        d, self.drag = self.drag, None
        self.warnings = self._blocked_move = None
        if d is None:
            return []
        if d.kind == "point" and d.index is not None and math.dist(ev.pos, d.start) < 1.0:
            self.follow.request(self.track.points[d.index].pos)  # a click selected it
        self.group.released(self, d, ev.pos, ev.button)
        if d.kind == "insert" and insert:  # E+click: a point halfway, or a straight on
            out = [ApplyCommand(insert_after(self.track, d.index))]
            return out + [EndGesture()] if d.macro else out  # a refused E-drag's step closes
        out = [EndGesture()]
        if d.macro:
            out.append(EndMacro())
        return out

    def release(self) -> list[Action]:
        """The editor lost the mouse (a dialog, the race, another track): end any gesture."""
        self.sketch.cancel()  # a stroke cut short makes no track
        if self.pieces.active:
            return self.pieces.release(self)
        if self.drag is None:
            return []
        return self.pointer_up(PointerUp(0, (0.0, 0.0)), insert=False)

    def cancel_drag(self) -> None:
        """The edit under way was refused: let go of the point (the button is still down).
        An E-insert that could not be made yet (the cursor is still too close for the new
        piece of road to build) tries again on the next move, in the same undo step."""
        d = self.drag
        if d is not None and d.macro and d.index is None and d.source is not None:
            self.drag = Drag("insert", index=d.source, start=d.start, macro=True,
                             gesture=d.gesture)  # fmt: skip
        elif d is not None and d.kind == "point" and d.index is not None:
            d.kind = "blocked"  # keeps following the cursor to show where the track breaks
            self._blocked_move = self._last_move
        elif self.dragging_point:
            self.drag = Drag("none", macro=d.macro)

    def wheel(self, ev: Wheel) -> None:
        self.orbit.zoom(ev.steps)

    # --- keys -------------------------------------------------------------------------------
    def key(self, ev: Key) -> list[Action]:
        k, ctrl, shift = ev.key, ev.ctrl, ev.shift
        if self.pieces.active:  # placing a piece takes the keys (but the camera's)
            placing = self.pieces.key(self, ev)
            if placing is not None:
                return placing
        elif k == PIECE_KEY and not ctrl and not self.panel.typing:
            return self.pieces.open(self)
        mine = precision.key(self, ev) if not ctrl or self.panel.typing else None
        if mine is not None:  # snapping, top view, cross-section, typed values
            return mine
        if (k in HELD_KEYS and not (ctrl and k in CTRL_SHORTCUTS) and self.selected is not None
                and not self.dragging_point):  # fmt: skip
            return self.steps.press(k, ctrl, self.track, self.selected, self.snapping)
        if ctrl and k == "z":
            return [Redo() if shift else Undo()]
        if ctrl and k == "y":
            return [Redo()]
        if ctrl and self.group.handles_clipboard(k):  # Ctrl+C, V, D: copy, paste, duplicate
            return self.group.clipboard_key(self, k)
        if ctrl:  # file shortcuts (Ctrl+S, O, N) belong to the mode system, in both modes
            return []
        if k == "[":
            self._step_selection(-1)
        elif k == "]":
            self._step_selection(1)
        elif k == "home":
            self.frame_all()
        elif k == "f" and self.selected is not None:
            self.focus_selected()
        elif k in ("delete", "backspace", "c", "f") + tuple(HELD_KEYS) and self.selected is None:
            self.document.status.show("click a point first (or [ ] to step through them)", 3.0)
        elif k in ("delete", "backspace"):
            return [ApplyCommand(DeletePoint(self.selected))]
        elif k == "c":
            return [ApplyCommand(ToggleCheckpoint(self.selected))]
        elif k == "l":
            return [ApplyCommand(ToggleClosed())]
        elif k == SKETCH_KEY:
            self.document.status.show("sketch: keep K down and drag on the ground", 3.0)
        elif self.group.handles_key(k):  # rotate, scale, mirror the selection
            return self.group.key(self, k, shift)
        return []

    def held(self, keys: set[str], ctrl: bool, dt: float) -> list[Action]:
        """Repeats of A/D (roll) and W/S (width) held down, after the step each press made at
        once (stepping.py): one undo step per hold. Only keys pressed while the editor had
        the keyboard count: W held when Tab came from the race edits nothing."""
        if self.pieces.active:
            return []  # A D W S do not roll or widen while a piece is placed
        return self.steps.frame(keys, ctrl, dt, self.track, self.selected, self.snapping,
                                self.dragging_point)  # fmt: skip

    def frame_update(self, size, dt: float) -> None:
        """Once a frame: the camera glides on to keep a new selection in view."""
        self.follow.update(self.orbit, size, dt)

    def _step_selection(self, step: int) -> None:
        n = len(self.track.points)
        if n == 0:
            return
        self.selected = 0 if self.selected is None else (self.selected + step) % n
        self.follow.request(self.track.points[self.selected].pos)
