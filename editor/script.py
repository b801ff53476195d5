"""Scripted edits (`gforce apply`): the editor's own commands, one JSON object per line.

Each line names one edit (`{"cmd": "roll", "point": 3, "deg": 20}`). It becomes the same
command class the editor's keys and mouse make, applied through the same TrackDocument, so a
script is refused by exactly the rules the editor refuses by (the model's validation, then the
geometry rebuild) and `undo` / `redo` walk the same history as Ctrl+Z / Ctrl+Y.

Indices are those of the track as it stands before the line runs; a negative one counts from
the end (-1 is the last point, or the last segment for `surface`). A line is checked in full
(its JSON, its command, every field's presence and type, every index's range) before any
command is made, and the first line that is malformed or refused stops the script with one
line, `SCRIPT:LINE: reason`: the caller then writes nothing.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from gforce.document import TrackDocument, new_track
from gforce.events import EditRefused as EditRefusedEvent
from gforce.events import EventBus
from gforce.files import ReadError, display_name, read_regular, safe_track_name
from gforce.state import Status
from gforce.track.model import Track, TrackError
from gforce.track.trackfile import save_track

from . import commands as c
from .commands import Command

MAX_SCRIPT_BYTES = 16 * 1024 * 1024
NEW_TRACK = "new"  # TRACK `new`: the track Ctrl+N makes


class ScriptError(Exception):
    """A script that cannot run to the end; str() is the one line for stderr."""


class _Bad(Exception):
    """One line's reason (the runner adds SCRIPT:LINE)."""


# --- field kinds ------------------------------------------------------------------------------
def _is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _index(v: object, name: str) -> int:
    if not isinstance(v, int) or isinstance(v, bool):
        raise _Bad(f'"{name}" must be a whole number, got {_show(v)}')
    return v


def _number(v: object, name: str) -> float:
    if not _is_number(v) or not math.isfinite(v):
        raise _Bad(f'"{name}" must be a number, got {_show(v)}')
    return float(v)


def _numbers(v: object, name: str, count: int) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != count or not all(_is_number(x) for x in v):
        raise _Bad(f'"{name}" must be a list of {count} numbers, got {_show(v)}')
    return tuple(float(x) for x in v)


def _text(v: object, name: str) -> str:
    if not isinstance(v, str):
        raise _Bad(f'"{name}" must be a string, got {_show(v)}')
    return v


def _show(v: object) -> str:
    text = json.dumps(v, ensure_ascii=False)
    return text if len(text) <= 40 else text[:39] + "…"


def _resolve(index: int, count: int, what: str) -> int:
    """A negative index counts from the end; out of range is refused with the valid range."""
    if -count <= index < count:
        return index % count
    raise _Bad(f"there is no {what} {index}: the track has {count} {what}s "
               f"(0 to {count - 1}, or -{count} to -1)")  # fmt: skip


def _point(track: Track, obj: dict, name: str) -> int:
    return _resolve(_index(obj[name], name), len(track.points), "point")


def _segment(track: Track, obj: dict, name: str) -> int:
    return _resolve(_index(obj[name], name), len(track.segments), "segment")


# --- the commands -----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Spec:
    required: tuple[str, ...]
    optional: tuple[str, ...] = ()
    open_ended: bool = False  # more fields allowed (a piece's parameters)


SPECS: dict[str, _Spec] = {
    "move": _Spec(("point", "to")),
    "roll": _Spec(("point", "deg")),
    "width": _Spec(("point", "m")),
    "insert": _Spec(("after", "at")),
    "delete": _Spec(("point",)),
    "piece": _Spec(("kind", "at"), ("side",), open_ended=True),
    "checkpoint": _Spec(("joint",)),
    "close": _Spec(()),
    "open": _Spec(()),
    "undo": _Spec(()),
    "redo": _Spec(()),
    "curl": _Spec(("point", "deg")),
    "walls": _Spec(("point", "m")),
    "surface": _Spec(("segment", "name")),
}


def _move(track: Track, o: dict) -> Command:
    return c.MovePoints(track, {_point(track, o, "point"): _numbers(o["to"], "to", 3)})


def _roll(track: Track, o: dict) -> Command:
    return c.SetRoll(track, _point(track, o, "point"), _number(o["deg"], "deg"))


def _width(track: Track, o: dict) -> Command:
    return c.SetWidth(track, _point(track, o, "point"), _number(o["m"], "m"))


def _insert(track: Track, o: dict) -> Command:
    """As the E-drag: from the open end a new curve to `at`, elsewhere a point at `at`."""
    after, at = _point(track, o, "after"), _numbers(o["at"], "at", 3)
    if not track.closed and after == track.segments[-1][-1]:
        return c.AppendSegment(at, order=4)
    return c.InsertPoint(after, at)


def _delete(track: Track, o: dict) -> Command:
    return c.DeletePoint(_point(track, o, "point"))


def _piece(track: Track, o: dict) -> Command:
    from .pieces import InsertPiece  # the piece geometry is only loaded by scripts that use it

    # The piece itself judges which kinds, sides and parameters (names, ranges) there are.
    kind, side = _text(o["kind"], "kind"), _text(o.get("side", "right"), "side")
    params = {k: v for k, v in o.items() if k not in ("cmd", "kind", "at", "side")}
    return InsertPiece(kind, _point(track, o, "at"), params, side)


def _checkpoint(track: Track, o: dict) -> Command:
    return c.ToggleCheckpoint(_point(track, o, "joint"))


def _close(track: Track, o: dict) -> Command:
    if track.closed:
        raise _Bad("the track is already a closed loop")
    return c.ToggleClosed()


def _open(track: Track, o: dict) -> Command:
    if not track.closed:
        raise _Bad("the track is already open")
    return c.ToggleClosed()


def _curl(track: Track, o: dict) -> Command:
    return c.SetCurl(track, _point(track, o, "point"), _number(o["deg"], "deg"))


def _walls(track: Track, o: dict) -> Command:
    return c.SetWalls(track, _point(track, o, "point"), _numbers(o["m"], "m", 2))


def _surface(track: Track, o: dict) -> Command:
    return c.SetSurface(track, _segment(track, o, "segment"), _text(o["name"], "name"))


MAKERS: dict[str, Callable[[Track, dict], Command]] = {
    "move": _move, "roll": _roll, "width": _width, "insert": _insert, "delete": _delete,
    "piece": _piece, "checkpoint": _checkpoint, "close": _close, "open": _open,
    "curl": _curl, "walls": _walls, "surface": _surface,
}  # fmt: skip


# --- one line ---------------------------------------------------------------------------------
def _no_constant(text: str) -> float:
    raise _Bad(f"not JSON: {text} is not a number JSON allows")


def _no_duplicates(pairs: list[tuple[str, object]]) -> dict:
    obj = {}
    for k, v in pairs:
        if k in obj:
            raise _Bad(f'the field "{k}" is given twice')
        obj[k] = v
    return obj


def parse_line(text: str) -> dict:
    """One line as a checked command object: valid JSON, an object, a known "cmd", every
    field it needs and none it does not know (a typo is an error, not a silent default)."""
    try:
        obj = json.loads(text, parse_constant=_no_constant, object_pairs_hook=_no_duplicates)
    except json.JSONDecodeError as err:
        raise _Bad(f"not JSON: {err.msg} at column {err.colno}") from None
    except RecursionError:
        raise _Bad("not JSON: nested too deeply") from None
    if not isinstance(obj, dict):
        raise _Bad(f"a line is one JSON object, not {_show(obj)}")
    if "cmd" not in obj:
        raise _Bad('no "cmd" field: say which command, e.g. {"cmd": "roll", ...}')
    name = obj["cmd"]
    if not _known(name):
        known = ", ".join(SPECS)
        raise _Bad(f"unknown command {_show(name)} (the commands: {known})")
    spec = SPECS[name]
    for field in spec.required:
        if field not in obj:
            raise _Bad(f'"{name}" needs the field "{field}"')
    if not spec.open_ended:
        for field in obj:
            if field != "cmd" and field not in spec.required + spec.optional:
                raise _Bad(f'"{name}" has no field "{field}"')
    return obj


def _known(name: object) -> bool:
    return isinstance(name, str) and name in SPECS


class ScriptRunner:
    """Runs script lines on a TrackDocument, as the editor would apply the same edits."""

    def __init__(self, document: TrackDocument, source: str = "<script>"):
        self.document = document
        self.source = source
        self._refusal: str | None = None
        document.bus.subscribe(EditRefusedEvent, self._refused)

    def _refused(self, event: EditRefusedEvent) -> None:
        self._refusal = event.reason

    def run_line(self, text: str, number: int) -> None:
        """Apply one line; raises ScriptError("SOURCE:NUMBER: reason") when it is refused."""
        try:
            self._run(parse_line(text))
        except _Bad as bad:
            raise ScriptError(f"{self.source}:{number}: {bad}") from None

    def run(self, text: str) -> int:
        """Every line in order (blank lines are skipped); returns the number of edits run."""
        count = 0
        for number, line in enumerate(text.split("\n"), 1):  # not splitlines(): JSON strings
            line = line.removesuffix("\r")  # may hold U+2028, which is no line break here
            if line.strip():
                self.run_line(line, number)
                count += 1
        return count

    def _run(self, obj: dict) -> None:
        doc, name = self.document, obj["cmd"]
        self._refusal = None
        if name == "undo":
            if not doc.stack.can_undo():
                raise _Bad("nothing to undo")
            doc.undo()
        elif name == "redo":
            if not doc.stack.can_redo():
                raise _Bad("nothing to redo")
            doc.redo()
        else:
            doc.apply(MAKERS[name](doc.track, obj))
        if self._refusal is not None:
            raise _Bad(self._refusal)


# --- the whole run: TRACK + SCRIPT -> OUT -----------------------------------------------------
def open_document(track_arg: str) -> TrackDocument:
    """TRACK as a document: `new` is the editor's new track. Raises ScriptError (one line)."""
    bus, status = EventBus(), Status()
    if track_arg == NEW_TRACK:
        return TrackDocument(new_track(), None, bus, status)
    try:
        return TrackDocument.open(track_arg, bus, status)
    except TrackError as err:
        text = str(err)
        name = display_name(track_arg)
        raise ScriptError(text if text.startswith(name) else f"{name}: {text}") from None
    except MemoryError:
        raise ScriptError(f"{display_name(track_arg)}: too big to build: out of memory") from None


def read_script(path: str) -> str:
    name = display_name(path)
    try:
        data = read_regular(path, MAX_SCRIPT_BYTES)
    except FileNotFoundError:
        raise ScriptError(f"{name}: no such file") from None
    except (ReadError, OSError, ValueError) as err:  # ValueError: a NUL in the path
        reason = err.reason if isinstance(err, ReadError) else (err.strerror or str(err))
        raise ScriptError(f"{name}: cannot read: {reason}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise ScriptError(f"{name}:{line}: not UTF-8 text") from None


def apply_script(track_arg: str, script_path: str, out: str) -> Track:
    """Run SCRIPT on TRACK and save the result to OUT atomically; raises ScriptError (one line)
    with nothing written when TRACK or SCRIPT cannot be read, a line is refused, or OUT cannot
    be written."""
    text = read_script(script_path)
    document = open_document(track_arg)
    ScriptRunner(document, display_name(script_path)).run(text)
    if document.path is None:  # a new track is named after its file, as the editor's save-as does
        document.track.name = safe_track_name(Path(out).stem) or document.track.name
    try:
        save_track(document.track, Path(out))
    except TrackError as err:
        raise ScriptError(str(err)) from None
    return document.track
