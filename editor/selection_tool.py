"""The editor's multi-selection: which points are chosen, and the gestures and keys that choose
and transform them. The editor tool owns one of these and calls it from its pointer and key
handlers; like the tool, it never changes the track itself but returns commands.

- Shift+click a point adds it to the selection or takes it out; Shift+drag still moves a
  point (the selection, if the point is in it) up and down.
- Ctrl+drag draws a box: the points inside become the selection (Ctrl+Shift: added to it).
- A click on empty space (or a box round nothing) and Esc drop all but the primary point: the
  single-point keys and features keep the point they work on.
- Dragging a selected point moves them all.
- Ctrl+C copies the selected run of segments, Ctrl+V pastes it at the primary joint (or the
  end of an open track), Ctrl+D duplicates it at its own end; the pasted run is selected.
- , and . rotate the selection about its centre, - and = scale it, M mirrors it left-right as
  seen on screen (Shift+M: across x). A tap is one step; holding repeats, and a hold is one
  undo step.

The tool's `selected` stays the primary point (what the single-point keys and other features
work on). The selection is meaningful only while it holds the primary: anything that selects a
point some other way ([ ], a new point) leaves just that point selected.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from gforce.events import ApplyCommand, EndGesture

from .clipboard import DuplicateRun, Run, copy_run, paste_command
from .commands import EditRefused
from .selection import (
    BOX_MIN_PX,
    NOTHING_SELECTED,
    ROTATE_STEP_DEG,
    SCALE_STEP,
    TRANSFORM_KEYS,
    MirrorPoints,
    RotatePoints,
    ScalePoints,
    points_in_box,
    view_mirror_normal,
)
from .stepping import Hold

_gestures = itertools.count(1)


class SelectionGestures:
    def __init__(self) -> None:
        self.points: set[int] = set()  # the selection (with the tool's primary point in it)
        self.box: tuple[tuple[float, float], tuple[float, float]] | None = None  # screen px
        self.box_hits: set[int] = set()  # the points inside the box as last drawn
        self.holds: dict[str, Hold] = {}  # transform keys held down
        self.clipboard: Run | None = None  # the last run copied (Ctrl+C)
        self._point_count: int | None = None

    # --- what is selected -------------------------------------------------------------------
    def chosen(self, tool) -> set[int]:
        """The selected points: the selection if it holds the primary, else the primary."""
        primary = tool.selected
        if primary is None:
            return set()
        return set(self.points) if primary in self.points else {primary}

    def choose(self, tool, points: set[int], primary: int | None) -> None:
        """The selection becomes `points` with `primary` (added to them) the tool's point."""
        self.points = set(points)
        if primary is not None:
            self.points.add(primary)
        tool.selected = primary

    def drop_extra(self, tool) -> bool:
        """Esc: keep only the primary point. False when there was nothing to drop."""
        if len(self.chosen(tool)) < 2:
            return False
        self.choose(tool, set(), tool.selected)
        return True

    def sync(self, tool) -> None:
        """After an edit: when points came or went the indices moved, so only the primary
        stays selected; points past the end are dropped."""
        n = len(tool.track.points)
        if self._point_count is not None and n != self._point_count:
            self.points = set()
        self._point_count = n
        self.points = {i for i in self.points if i < n}

    # --- pointer ----------------------------------------------------------------------------
    def press_point(self, tool, hit: int, shift: bool) -> bool:
        """A left press on point `hit`. Returns True when it may be a Shift+click (decided on
        release); the primary moves to `hit` unless that toggle is still undecided."""
        members = self.chosen(tool)
        if hit in members:
            self.choose(tool, members, hit)
            return shift
        if shift:
            return True
        self.choose(tool, set(), hit)
        return False

    def start_drag(self, tool, hit: int) -> None:
        """A Shift-press on an unselected point turned into a drag: it becomes the selection."""
        if hit not in self.chosen(tool):
            self.choose(tool, set(), hit)

    def drag_moves(self, tool, index: int, new: np.ndarray) -> dict[int, tuple]:
        """Dragging point `index` to `new`: every selected point moves by the same offset."""
        members = self.chosen(tool)
        if index not in members or len(members) < 2:
            return {index: tuple(new)}
        offset = new - np.array(tool.track.points[index].pos, dtype=np.float64)
        pos = np.array([tool.track.points[i].pos for i in sorted(members)], dtype=np.float64)
        return {i: tuple(p) for i, p in zip(sorted(members), pos + offset, strict=True)}

    def box_move(self, tool, start, now, camera) -> None:
        self.box = (tuple(start), tuple(now))
        self.box_hits = points_in_box(camera, tool.points_array(), start, now)

    def released(self, tool, drag, pos, button: int) -> None:
        """The end of a left-button gesture: a box selects, a click toggles or drops the group."""
        box, hits = self.box, self.box_hits
        self.box, self.box_hits = None, set()
        if button != 1:
            return  # the mouse went elsewhere: nothing is decided
        click = math.dist(pos, drag.start) < BOX_MIN_PX
        if drag.kind == "box":
            adding = drag.vertical  # Ctrl+Shift
            if box is None or click or not (hits or adding):
                if not adding:
                    self.drop_extra(tool)
                return
            self._select_box(tool, hits, adding)
        elif drag.kind == "pan" and click:
            self.drop_extra(tool)
        elif drag.kind == "point" and drag.toggle and click:
            self._toggle(tool, drag.index)
        elif drag.kind == "point" and click and drag.index is not None:
            self.choose(tool, set(), drag.index)  # a click in a selection picks out that point

    def _select_box(self, tool, hits: set[int], adding: bool) -> None:
        members = self.chosen(tool) | hits if adding else hits
        primary = tool.selected if tool.selected in members else min(members, default=None)
        self.choose(tool, members, primary)

    def _toggle(self, tool, i: int) -> None:
        members = self.chosen(tool)
        if i in members:
            members.discard(i)
            primary = tool.selected if tool.selected in members else max(members, default=None)
        else:
            members.add(i)
            primary = i
        self.choose(tool, members, primary)

    def applied(self, tool, cmd) -> None:
        """A paste or duplicate was accepted: its run is the selection, its end the primary."""
        pasted = getattr(cmd, "new_points", None)
        if pasted:
            self.choose(tool, pasted, tool.selected)
            self._point_count = len(tool.track.points)

    # --- copy and paste ---------------------------------------------------------------------
    @staticmethod
    def handles_clipboard(key: str) -> bool:
        return key in ("c", "v", "d")

    def clipboard_key(self, tool, key: str) -> list:
        status = tool.document.status
        try:
            if key == "c":
                self.clipboard = copy_run(tool.track, self.chosen(tool))
                n = len(self.clipboard.segments)
                status.show(f"copied {n} segment{'s' if n > 1 else ''}: Ctrl+V pastes at a joint",
                            3.0)  # fmt: skip
                return []
            if key == "v":
                return [ApplyCommand(paste_command(self.clipboard, tool.selected))]
            return [ApplyCommand(DuplicateRun(tool.track, self.chosen(tool)))]
        except EditRefused as err:
            status.show(str(err), 4.0)
            return []

    # --- keys -------------------------------------------------------------------------------
    def handles_key(self, key: str) -> bool:
        return key in TRANSFORM_KEYS or key == "m"

    def key(self, tool, key: str, shift: bool) -> list:
        members = self.chosen(tool)
        if not members:
            tool.document.status.show(NOTHING_SELECTED, 3.0)
            return []
        if key == "m":
            normal = np.array([1.0, 0.0, 0.0]) if shift else view_mirror_normal(tool.orbit.camera())
            return [ApplyCommand(MirrorPoints(members, normal))]
        hold = self.holds.get(key)
        if hold is None:
            hold = self.holds[key] = Hold(next(_gestures))
        return self._steps(tool, key, hold, hold.advance(0.0))

    def held(self, tool, keys: set[str], dt: float) -> list:
        """Repeats of the transform keys still held; a released key ends its undo step."""
        out = []
        for key, hold in list(self.holds.items()):
            if key not in keys or tool.dragging_point:
                del self.holds[key]
                out.append(EndGesture())
                continue
            out += self._steps(tool, key, hold, hold.advance(dt))
        return out

    def _steps(self, tool, key: str, hold: Hold, steps: int) -> list:
        """One command for all the steps due this frame (a command is built from the track as
        it stands, so several in one frame would each start from the same place)."""
        if steps <= 0:
            return []
        what, sign = TRANSFORM_KEYS[key]
        members, merge = self.chosen(tool), (what, hold.gesture)
        if what == "rotate":
            cmd = RotatePoints(tool.track, members, sign * ROTATE_STEP_DEG * steps, merge)
        else:
            cmd = ScalePoints(tool.track, members, SCALE_STEP ** (sign * steps), merge)
        return [ApplyCommand(cmd)]
