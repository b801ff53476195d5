"""The property panel: the selected point's values (position, roll, width, cross-section) and
its segment's surface, each of which can be typed in. Enter applies the typed value as one
command (so it undoes exactly), Esc drops it; text that is not a value is refused with one line.

Pure state and parsing: the tool sends the command it returns, the HUD draws `rows()`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gforce.track.model import SURFACES

from . import commands

FIELDS = ("x", "y", "z", "roll", "width", "curl", "wall left", "wall right", "surface")
UNITS = {"x": "m", "y": "m", "z": "m", "roll": "°", "width": "m", "curl": "°",
         "wall left": "m", "wall right": "m", "surface": ""}  # fmt: skip
SUFFIXES = ("°", "deg", "m")  # a unit typed after the number is allowed
CONFIRM = ("return", "enter", "keypad enter")
MAX_TEXT = 24


class BadValue(ValueError):
    """Typed text that is not a value for its field (the message is one line)."""


def selected_segment(track, i: int) -> int:
    """The segment a point stands for: the one leaving it (a joint's next segment), else the
    one it belongs to."""
    segs = track.segments_of_point(i)
    for k in segs:
        if track.segments[k][0] == i:
            return k
    return segs[0]


def value_text(track, i: int, name: str) -> str:
    """The field's current value as the panel shows it."""
    p = track.points[i]
    if name in ("x", "y", "z"):
        return f"{p.pos['xyz'.index(name)]:.2f}"
    if name == "surface":
        return track.surface(selected_segment(track, i))
    value = {"roll": p.roll, "width": p.width, "curl": p.curl,
             "wall left": p.walls[0], "wall right": p.walls[1]}[name]  # fmt: skip
    return f"{value:.1f}"


def parse_number(name: str, text: str) -> float:
    s = text.strip().lower()
    for suffix in SUFFIXES:
        if s.endswith(suffix):
            s = s[: -len(suffix)].strip()
            break
    try:
        value = float(s)
    except ValueError:
        raise BadValue(f"{name}: not a number: {text.strip()!r}") from None
    if not math.isfinite(value):
        raise BadValue(f"{name}: must be a finite number, got {text.strip()!r}")
    return value


def parse_surface(text: str) -> str:
    s = text.strip().lower()
    found = [name for name in SURFACES if name.startswith(s)] if s else []
    if len(found) != 1:
        raise BadValue(f"surface: one of {', '.join(SURFACES)}, not {text.strip()!r}")
    return found[0]


def command_for(track, i: int, name: str, text: str) -> commands.Command:
    """The one command that sets field `name` of point i (or its segment) to the typed text.
    Raises BadValue (one line) for text that is not such a value; a value out of range is
    refused by the command itself, as any edit is."""
    if name == "surface":
        return commands.SetSurface(track, selected_segment(track, i), parse_surface(text))
    value = parse_number(name, text)
    p = track.points[i]
    if name in ("x", "y", "z"):
        pos = list(p.pos)
        pos["xyz".index(name)] = value
        return commands.MovePoints(track, {i: tuple(pos)})
    if name == "roll":
        return commands.SetRoll(track, i, value)
    if name == "width":
        return commands.SetWidth(track, i, value)
    if name == "curl":
        return commands.SetCurl(track, i, value)
    walls = list(p.walls)
    walls[0 if name == "wall left" else 1] = value
    return commands.SetWalls(track, i, tuple(walls))


@dataclass
class PanelRow:
    name: str
    value: str  # the current value, or what is being typed
    unit: str
    focused: bool = False


@dataclass
class PanelKey:
    """What a key did to the panel: a command to apply, a one-line error, or nothing."""

    command: commands.Command | None = None
    error: str | None = None


class PropertyPanel:
    """Which field has the keyboard (None: none) and the text typed into it."""

    def __init__(self) -> None:
        self.focus: int | None = None
        self.text = ""

    @property
    def typing(self) -> bool:
        return self.focus is not None

    def focus_field(self, k: int) -> None:
        self.focus = k % len(FIELDS)
        self.text = ""

    def cancel(self) -> None:
        self.focus, self.text = None, ""

    def rows(self, track, i: int) -> list[PanelRow]:
        out = []
        for k, name in enumerate(FIELDS):
            focused = k == self.focus
            value = self.text + "_" if focused else value_text(track, i, name)
            out.append(PanelRow(name, value, UNITS[name], focused))
        return out

    def key(self, key: str, text: str, track, i: int) -> PanelKey:
        """A key while a field has the keyboard: typing, Backspace, Up/Down to another field,
        Enter applies (and lets go of the keyboard), Esc cancels."""
        if key == "escape":
            self.cancel()
        elif key in CONFIRM:
            name, typed = FIELDS[self.focus], self.text
            self.cancel()
            if not typed.strip():
                return PanelKey()
            try:
                return PanelKey(command=command_for(track, i, name, typed))
            except BadValue as err:
                return PanelKey(error=str(err))
        elif key == "backspace":
            self.text = self.text[:-1]
        elif key in ("up", "down"):
            self.focus_field(self.focus + (1 if key == "down" else -1))
        elif text and text.isprintable() and len(self.text) < MAX_TEXT:
            self.text += text
        return PanelKey()
