"""Placing a piece from the keyboard, with the piece shown on the track while it is tuned.

P opens placement at the selected joint (with nothing selected, at the end of an open track;
on a handle, at the joint its segment ends on). The piece is applied at once as a preview;
every change of kind, parameter or side sends a new InsertPiece that replaces it, and the undo
stack merges them (one merge id per placement), so Enter keeps one undo step and Esc takes it
back, leaving the track exactly as it was. A change that cannot fit is refused as any edit is:
the track keeps the last piece that fitted and the panel says why.

Keys while placing: 1-6 or P (Shift: back) the kind; Up Down the row; Left Right or - +
(Shift: five steps) the value; Space the side; Enter keep; Esc (or Ctrl+Z) cancel. Home and F
still move the camera; the mouse still orbits, pans and zooms.
"""

from __future__ import annotations

import itertools

from gforce.events import ApplyCommand, EndGesture, Undo
from gforce.gfx.scene import PiecePanel
from gforce.intents import Key

from .continuity import Joints
from .pieces import KINDS, PARAMS, SIDES, InsertPiece, defaults

PIECE_KEY = "p"
CONFIRM = ("return", "enter", "keypad enter")
KIND_KEYS = {str(n + 1): kind for n, kind in enumerate(KINDS)}
KIND_KEYS.update({f"[{n + 1}]": kind for n, kind in enumerate(KINDS)})  # the keypad's digits
MORE, LESS = ("right", "=", "+", "[+]"), ("left", "-", "[-]")
FAST_STEPS = 5
CAMERA_KEYS = ("home", "f")  # still the tool's own while placing
KEY_HELP = ("1-6 or P: kind     Up Down: row",
            "Left Right or - +: value (Shift: x5)     Space: side",
            "Enter: keep the piece     Esc: cancel")  # fmt: skip
_placements = itertools.count(1)


def piece_joint(track, selected: int | None) -> int | None:
    """Where P places a piece: the selected joint, the end of a selected handle's segment, or
    with nothing selected the end of an open track (None on a circuit)."""
    if selected is None or selected >= len(track.points):
        return None if track.closed else track.segments[-1][-1]
    if Joints(track).is_joint(selected):
        return selected
    return next(seg[-1] for seg in track.segments if selected in seg)


class PiecePlacement:
    def __init__(self) -> None:
        self.active = False
        self.at: int | None = None
        self.kind = KINDS[0]
        self.side = SIDES[0]
        self.row = 0  # a parameter of the kind, or the side (the last row)
        self.values = {kind: defaults(kind) for kind in KINDS}  # kept between placements
        self.merge_id: tuple | None = None
        self.base = None  # the undo step below the preview
        self.shown: InsertPiece | None = None  # the preview step on the undo stack
        self.latest: InsertPiece | None = None  # the last command sent
        self.note = ""

    # --- opening and closing ------------------------------------------------------------------
    def open(self, tool) -> list:
        if tool.dragging_point:
            return []  # one edit at a time: the drag goes on
        track = tool.track
        j = piece_joint(track, tool.selected)
        if j is None:
            tool.document.status.show("select a joint for the piece first ([ ] or click)", 4.0)
            return []
        self.active, self.at, self.row, self.note = True, j, 0, ""
        self.merge_id = ("piece", next(_placements))
        self.base = tool.document.stack.top()
        self.shown = self.latest = None
        return self._preview(tool)

    def _close(self) -> None:
        self.active = False
        self.shown = self.latest = None
        self.note = ""

    def confirm(self, tool) -> list:
        self._sync(tool)
        shown = self.shown
        self._close()
        if shown is None:
            tool.document.status.show("no piece placed", 3.0)
            return []
        tool.selected = shown.new_index  # ready for the next piece after this one
        tool.document.status.show(f"{shown.kind} placed (Ctrl+Z takes it back)", 3.0)
        return [EndGesture()]

    def cancel(self, tool) -> list:
        self._sync(tool)
        back = tool.document.stack.distance_to(self.base) if self.shown is not None else 0
        tool.selected = self.at
        self._close()
        return [Undo()] * (-back if back is not None and back < 0 else 0)

    def release(self, tool) -> list:
        """The editor lost the keys (a dialog, the race): the piece as it stands is kept."""
        return self.confirm(tool) if self.active else []

    # --- keys ---------------------------------------------------------------------------------
    def key(self, tool, ev: Key) -> list | None:
        """The actions for a key while placing; None: a camera key the tool handles itself."""
        k = ev.key
        if k in CONFIRM:
            return self.confirm(tool)
        if k == "escape" or (ev.ctrl and k == "z"):
            return self.cancel(tool)
        if k in CAMERA_KEYS:
            return None
        if ev.ctrl:
            return []  # file shortcuts are the mode system's
        rows = self._rows()
        if k in KIND_KEYS or k == PIECE_KEY:
            if k == PIECE_KEY:
                step = -1 if ev.shift else 1
                self.kind = KINDS[(KINDS.index(self.kind) + step) % len(KINDS)]
            else:
                self.kind = KIND_KEYS[k]
            self.row = 0
            return self._preview(tool)
        if k in ("up", "down"):
            self.row = (self.row + (1 if k == "down" else -1)) % len(rows)
            return []
        if k == "space" or (k in MORE + LESS and self.row == len(rows) - 1):
            self.side = SIDES[1 - SIDES.index(self.side)]
            return self._preview(tool)
        if k in MORE + LESS:
            p = PARAMS[self.kind][self.row]
            steps = (FAST_STEPS if ev.shift else 1) * (1 if k in MORE else -1)
            value = min(max(self.values[self.kind][p.name] + steps * p.step, p.lo), p.hi)
            if value == self.values[self.kind][p.name]:
                tool.document.status.show(f"{p.name}: {p.lo:g} to {p.hi:g} {p.unit}", 3.0)
                return []
            self.values[self.kind][p.name] = round(value, 6)
            return self._preview(tool)
        tool.document.status.show("placing a piece: Enter keeps it, Esc cancels", 3.0)
        return []

    # --- the preview --------------------------------------------------------------------------
    def _sync(self, tool) -> None:
        """Which piece the track shows now that the last command was applied or refused."""
        latest = self.latest
        if latest is None:
            return
        top = tool.document.stack.top()
        if top is latest:
            self.shown = latest  # the first preview (or one kept as its own step)
        accepted = top is latest or (top is self.shown and self.shown is not None
                                     and self.shown._log is latest._log)  # fmt: skip
        if not accepted and not self.note:
            self.note = tool.document.status.current() or "that piece does not fit here"
        self.latest = None

    def _preview(self, tool) -> list:
        self._sync(tool)
        self.note = ""
        cmd = InsertPiece(self.kind, self.at, dict(self.values[self.kind]), self.side,
                          merge_id=self.merge_id, replaces=self.shown)  # fmt: skip
        self.latest = cmd
        return [ApplyCommand(cmd)]

    def _rows(self) -> list[tuple[str, str]]:
        rows = [(p.name, f"{self.values[self.kind][p.name]:g} {p.unit}".rstrip())
                for p in PARAMS[self.kind]]  # fmt: skip
        return rows + [("side", self.side)]

    def panel(self, tool) -> PiecePanel | None:
        if not self.active:
            return None
        self._sync(tool)
        rows = [(label, value, n == self.row) for n, (label, value) in enumerate(self._rows())]
        return PiecePanel(f"{self.kind.upper()} at point {self.at}", rows, self.note, KEY_HELP)
