"""The track file format `gforce-track` versions 1 and 2 (docs/track-format.md): load, save,
text. Version 2 adds a cross-section per point (curl, walls) and a surface per segment; a track
that uses none of them is written as version 1, byte for byte as before.

Loading never shows a traceback and never hangs: the size and point limits are checked before
parsing, JSON nesting is bounded, and every problem becomes one `TrackError` line
`source: place: what`. Saving goes through gforce.files.write_atomic and keeps `NAME.trk.bak`.
"""

from __future__ import annotations

import codecs
import errno
import json
import os
import re
import stat
from typing import NoReturn

from gforce.files import WriteError, display_name, write_atomic
from gforce.track.model import (
    DEFAULT_SURFACE,
    DEFAULT_WALLS,
    MAX_POINTS,
    Track,
    TrackError,
    TrackPoint,
    uses_version2,
)
from gforce.track.validate import (
    POINT_KEYS,
    POINT_KEYS_V2,
    SEGMENT_KEYS,
    TRACK_KEYS,
    clean_text,
    show,
    validate,
)

FORMAT = "gforce-track"
VERSION = 2  # the newest version read and written; version 1 files load unchanged
MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 32  # the format itself needs 4 levels (object, points, point, pos); extras get more
MAX_INT_DIGITS = 20  # no meaningful integer in a track file is longer than this

# A JSON \u escape of a surrogate: only then can a parsed string hold an unpaired surrogate.
_SURROGATE_ESCAPE = re.compile(rb"\\u[dD][89abAB]")
_SURROGATE = re.compile("[\ud800-\udfff]")


class _BadNumber:
    """Stands in for a number the format refuses, so the error can name where it was."""

    __slots__ = ("text", "why")

    def __init__(self, text: str, why: str) -> None:
        self.text, self.why = text, why

    def __repr__(self) -> str:
        return self.text if len(self.text) <= 24 else self.text[:20] + "…"


class _DuplicateKeys(dict):
    """A JSON object that repeated a key; refused once its place is known."""

    duplicate: str = ""


def _fail(source: str, place: str, what: str) -> NoReturn:
    raise TrackError(f"{source}: {place}: {what}")


# --- loading --------------------------------------------------------------------------------
def loads_track(data: bytes | str, source: str = "<string>") -> tuple[Track, list[str]]:
    """Parses track file text; returns (track, warnings) or raises a one-line TrackError."""
    source = clean_text(str(source))
    try:
        return _loads(data, source)
    except TrackError:
        raise
    except RecursionError:
        raise TrackError(f"{source}: nested too deeply") from None
    except MemoryError:
        raise TrackError(f"{source}: too big to load: out of memory") from None
    except Exception as e:  # the promise is one line for any input, even if a check is missing
        what = clean_text(f"{type(e).__name__}: {e}")[:200]
        raise TrackError(f"{source}: cannot be read ({what})") from None


def _loads(data: bytes | str, source: str) -> tuple[Track, list[str]]:
    raw = _as_bytes(data, source)
    if len(raw) > MAX_FILE_BYTES:
        raise TrackError(f"{source}: larger than the limit of 16 MiB, not loaded")
    if raw.count(b'"pos"') > MAX_POINTS:  # cheap: refuses a huge point list before parsing it
        _fail(source, "points", f"more than {MAX_POINTS} points, not loaded")
    doc = _parse_json(_decode(raw, source), source)
    _check_format(doc, source)
    problem = _scan(doc, check_strings=_SURROGATE_ESCAPE.search(raw) is not None)
    if problem:
        _fail(source, *problem)
    track = _build(doc, source)
    try:
        warnings = validate(track)
    except TrackError as e:
        raise TrackError(f"{source}: {e}") from None
    return track, [f"{source}: {w}" for w in warnings] + _unknown_key_warnings(track, source)


def _as_bytes(data: object, source: str) -> bytes:
    if isinstance(data, str):
        if len(data) > MAX_FILE_BYTES:  # each character takes at least one byte
            raise TrackError(f"{source}: larger than the limit of 16 MiB, not loaded")
        try:
            return data.encode("utf-8")
        except UnicodeEncodeError as e:
            raise TrackError(
                f"{source}: character {e.start}: unpaired surrogate, not valid text"
            ) from None
    if isinstance(data, (bytes, bytearray, memoryview)):
        return bytes(data)
    raise TrackError(f"{source}: track data must be text or bytes, got {type(data).__name__}")


def _decode(raw: bytes, source: str) -> str:
    skip = len(codecs.BOM_UTF8) if raw.startswith(codecs.BOM_UTF8) else 0  # Windows editors
    try:
        return raw[skip:].decode("utf-8")
    except UnicodeDecodeError as e:
        at = e.start + skip
        line = raw.count(b"\n", 0, at) + 1
        raise TrackError(f"{source}: byte {at} (line {line}): not valid UTF-8") from None


def _parse_json(text: str, source: str) -> object:
    if not text.strip():
        raise TrackError(f"{source}: empty file, not a track")
    try:
        return json.loads(
            text,
            parse_constant=_refuse_constant,
            parse_float=_parse_float,
            parse_int=_parse_int,
            object_pairs_hook=_PointCounter(),
        )
    except _TooManyPoints:
        _fail(source, "points", f"more than {MAX_POINTS} points, not loaded")
    except json.JSONDecodeError as e:
        where = f"line {e.lineno} column {e.colno}"
        raise TrackError(f"{source}: {where}: not valid JSON: {e.msg}") from None
    except RecursionError:
        raise TrackError(f"{source}: nested too deeply (more than {MAX_DEPTH} levels)") from None


def _refuse_constant(text: str) -> _BadNumber:
    return _BadNumber(text, "numbers must be finite")


def _parse_float(text: str) -> float | _BadNumber:
    x = float(text)
    if x in (float("inf"), float("-inf")):
        return _BadNumber(text, "too large, numbers must be finite")
    return x


def _parse_int(text: str) -> int | _BadNumber:
    if len(text) > MAX_INT_DIGITS + 1:  # +1 for a sign; also avoids int()'s digit limit error
        return _BadNumber(text, "too large")
    return int(text)


class _TooManyPoints(Exception):
    """More objects with a "pos" key than a track may have points: parsing stops at once."""


class _PointCounter:
    """Counts objects with a decoded "pos" key while parsing (an escaped key like "p\\u006fs"
    passes the cheap byte count before parsing), so a huge point list is never built."""

    def __init__(self) -> None:
        self.count = 0

    def __call__(self, pairs: list[tuple[str, object]]) -> dict:
        for key, _ in pairs:
            if key == "pos":
                self.count += 1
                if self.count > MAX_POINTS:
                    raise _TooManyPoints
                break
        return _make_object(pairs)


def _make_object(pairs: list[tuple[str, object]]) -> dict:
    obj = dict(pairs)
    if len(obj) == len(pairs):
        return obj
    dup = _DuplicateKeys(obj)
    seen: set[str] = set()
    for key, _ in pairs:
        if key in seen:
            dup.duplicate = key
            break
        seen.add(key)
    return dup


# --- structure ------------------------------------------------------------------------------
def _check_format(doc: object, source: str) -> None:
    if not isinstance(doc, dict):
        _fail(source, "top level", f"must be a JSON object {{...}}, got {show(doc)}")
    if "format" not in doc:
        _fail(source, "format", "required key missing: not a GForce track file")
    if doc["format"] != FORMAT:
        _fail(source, "format", f'must be "{FORMAT}", got {show(doc["format"])}')
    if "version" not in doc:
        _fail(source, "version", "required key missing")
    version = doc["version"]
    if type(version) is not int:
        _fail(source, "version", f"must be the integer 1 or {VERSION}, got {show(version)}")
    if version > VERSION:
        raise TrackError(
            f"{source}: version {version} is newer than this GForce understands ({VERSION})"
        )
    if version < 1:
        _fail(source, "version", f"must be 1 or {VERSION}, got {version}")


def _place_of(place: str, key: str | int) -> str:
    """`points[3].pos`-style place of a child; odd keys are quoted so the line stays readable."""
    if isinstance(key, int):
        return f"{place}[{key}]"
    if key.isidentifier():
        return f"{place}.{key}" if place else key
    return f"{place}[{show(key)}]"


def _scan(doc: object, check_strings: bool) -> tuple[str, str] | None:
    """The first nesting, duplicate-key, number or text problem anywhere, as (place, what).

    Iterative, so depth is bounded by MAX_DEPTH and not by Python's stack.
    """
    stack: list[tuple[object, str, int]] = [(doc, "", 1)]
    while stack:
        value, place, depth = stack.pop()
        if depth > MAX_DEPTH:
            return place, f"nested too deeply (more than {MAX_DEPTH} levels)"
        if isinstance(value, dict):
            if isinstance(value, _DuplicateKeys):
                return place or "top level", f"duplicate key {show(value.duplicate)}"
            items = reversed(value.items())  # reversed: the stack then pops in file order
        else:
            items = reversed(list(enumerate(value)))
        for key, item in items:
            kind = type(item)
            if kind is dict or kind is list or kind is _DuplicateKeys:
                stack.append((item, _place_of(place, key), depth + 1))
            elif kind is _BadNumber:
                return _place_of(place, key), f"{item!r} is not allowed ({item.why})"
            elif check_strings and kind is str and _SURROGATE.search(item):
                return _place_of(place, key), "contains an unpaired surrogate, not valid text"
            if check_strings and type(key) is str and _SURROGATE.search(key):
                return _place_of(place, key), "key contains an unpaired surrogate, not valid text"
    return None


def _build(doc: dict, source: str) -> Track:
    required = (
        ("name", str, "a string"),
        ("closed", bool, "true or false"),
        ("points", list, "a list of points"),
        ("segments", list, "a list of segments"),
        ("checkpoints", list, "a list of point indices"),
    )
    for key, kind, noun in required:
        if key not in doc:
            _fail(source, key, "required key missing")
        if type(doc[key]) is not kind:
            _fail(source, key, f"must be {noun}, got {show(doc[key])}")
    v2 = doc["version"] >= 2
    points = [_build_point(i, p, source, v2) for i, p in enumerate(doc["points"])]
    extra = {k: v for k, v in doc.items() if k not in TRACK_KEYS}
    segments, surfaces = doc["segments"], []
    if v2 and any(type(seg) is dict for seg in segments):
        segments, surfaces = _split_segments(segments, source)
    # Segments and checkpoints are plain lists of the parsed values: validate checks them.
    return Track(points, segments, doc["closed"], doc["name"], doc["checkpoints"], extra,
                 surfaces)  # fmt: skip


def _split_segments(items: list, source: str) -> tuple[list, list[str]]:
    """Version 2: a segment may be {"points": [...], "surface": NAME}; returns the point lists
    and the surface names (validate checks both)."""
    segments, surfaces = [], []
    for k, seg in enumerate(items):
        if type(seg) is not dict:
            segments.append(seg)
            surfaces.append(DEFAULT_SURFACE)
            continue
        place = f"segments[{k}]"
        if "points" not in seg:
            _fail(source, f"{place}.points", "required key missing")
        unknown = [key for key in seg if key not in SEGMENT_KEYS]
        if unknown:
            _fail(source, place, f"unknown key {show(unknown[0])} (a segment object has "
                                 '"points" and "surface")')  # fmt: skip
        segments.append(seg["points"])
        surfaces.append(seg.get("surface", DEFAULT_SURFACE))
    return segments, surfaces


def _build_point(i: int, obj: object, source: str, v2: bool = False) -> TrackPoint:
    place = f"points[{i}]"
    if type(obj) is not dict:
        what = f'must be an object {{"pos": …, "roll": …, "width": …}}, got {show(obj)}'
        _fail(source, place, what)
    for key in POINT_KEYS:
        if key not in obj:
            _fail(source, f"{place}.{key}", "required key missing")
    pos = obj["pos"]
    if type(pos) is not list or len(pos) != 3:
        _fail(source, f"{place}.pos", f"must be a list of 3 numbers [x, y, z], got {show(pos)}")
    xyz = tuple(_number(source, f"{place}.pos[{c}]", v) for c, v in enumerate(pos))
    roll = _number(source, f"{place}.roll", obj["roll"])
    width = _number(source, f"{place}.width", obj["width"])
    if len(obj) == 3:
        return TrackPoint(xyz, roll, width)
    known = POINT_KEYS + POINT_KEYS_V2
    extra = {k: v for k, v in obj.items() if k not in known}
    if not v2:
        for key in POINT_KEYS_V2:
            if key in obj:
                _fail(source, f"{place}.{key}", 'a version-2 field in a version-1 file '
                                                '(it needs "version": 2)')  # fmt: skip
        return TrackPoint(xyz, roll, width, extra)
    curl = _number(source, f"{place}.curl", obj["curl"]) if "curl" in obj else 0.0
    walls = DEFAULT_WALLS
    if "walls" in obj:
        given = obj["walls"]
        if type(given) is not list or len(given) != 2:
            _fail(source, f"{place}.walls",
                  f"must be a list of 2 heights [left, right], got {show(given)}")  # fmt: skip
        walls = tuple(_number(source, f"{place}.walls[{c}]", v) for c, v in enumerate(given))
    return TrackPoint(xyz, roll, width, extra, curl, walls)


def _number(source: str, place: str, value: object) -> float:
    kind = type(value)
    if kind is float:
        return value
    if kind is int:  # bool is not int here: `type` is exact
        return float(value)
    _fail(source, place, f"must be a number, got {show(value)}")


def _unknown_key_warnings(track: Track, source: str) -> list[str]:
    out = [f"{source}: unknown key {show(k)} kept" for k in track.extra]
    first: dict[str, int] = {}
    count: dict[str, int] = {}
    for i, p in enumerate(track.points):
        for k in p.extra:
            first.setdefault(k, i)
            count[k] = count.get(k, 0) + 1
    for k, i in first.items():
        more = f" (and in {count[k] - 1} more points)" if count[k] > 1 else ""
        out.append(f"{source}: points[{i}]: unknown key {show(k)} kept{more}")
    return out


def load_track_with_warnings(path: str | os.PathLike) -> tuple[Track, list[str]]:
    """Reads a .trk file; returns (track, warnings) or raises a one-line TrackError."""
    name = display_name(path)
    try:
        data = _read_limited(path)
    except FileNotFoundError:
        raise TrackError(f"{name}: no such file") from None
    except IsADirectoryError:
        raise TrackError(f"{name}: is a directory, not a track file") from None
    except PermissionError:
        raise TrackError(f"{name}: permission denied") from None
    except (OSError, ValueError) as e:  # ValueError: a NUL character in the path
        raise TrackError(f"{name}: cannot read: {_os_reason(e)}") from None
    if data is None:
        raise TrackError(f"{name}: not a regular file")
    return loads_track(data, name)


def _read_limited(path: str | os.PathLike) -> bytes | None:
    """At most the size limit plus one byte (which tells "too large" apart); None if not a file."""
    info = os.stat(path)
    if stat.S_ISDIR(info.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is a directory")
    if not stat.S_ISREG(info.st_mode):  # a FIFO or a device could block or never end
        return None
    with open(path, "rb") as f:
        return f.read(MAX_FILE_BYTES + 1)


def load_track(path: str | os.PathLike) -> Track:
    """Reads a .trk file; raises a one-line TrackError. Warnings: load_track_with_warnings."""
    return load_track_with_warnings(path)[0]


def _os_reason(e: Exception) -> str:
    return clean_text(getattr(e, "strerror", None) or str(e))


# --- canonical text -------------------------------------------------------------------------
def _json(place: str, value: object) -> str:
    try:
        return json.dumps(value, ensure_ascii=False, allow_nan=False)
    except (TypeError, ValueError, RecursionError) as e:
        raise TrackError(f"{place}: cannot be written as JSON: {clean_text(str(e))}") from None


def _float(place: str, value: object) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TrackError(f"{place}: must be a number, got {show(value)}") from None


def _point_json(i: int, p: TrackPoint, v2: bool) -> str:
    place = f"points[{i}]"
    obj = {
        "pos": [_float(f"{place}.pos[{c}]", v) for c, v in enumerate(p.pos)],
        "roll": _float(f"{place}.roll", p.roll),
        "width": _float(f"{place}.width", p.width),
    }
    reserved = POINT_KEYS
    if v2:  # only the fields that differ from the defaults: the file stays small and readable
        reserved = POINT_KEYS + POINT_KEYS_V2
        if p.curl != 0.0:
            obj["curl"] = _float(f"{place}.curl", p.curl)
        if tuple(p.walls) != DEFAULT_WALLS:
            obj["walls"] = [_float(f"{place}.walls[{c}]", v) for c, v in enumerate(p.walls)]
    for k, v in p.extra.items():
        if k in reserved:
            raise TrackError(f"{place}.extra: key {show(k)} is a key of the format itself")
        obj[k] = v
    return _json(place, obj)


def _block(key: str, items: list[str]) -> str:
    """A list written one item per line."""
    if not items:
        return f'  "{key}": []'
    return f'  "{key}": [\n' + ",\n".join("    " + item for item in items) + "\n  ]"


def _segment_json(track: Track, k: int) -> str:
    surface = track.surface(k)
    if surface == DEFAULT_SURFACE:
        return _json(f"segments[{k}]", track.segments[k])
    return _json(f"segments[{k}]", {"points": track.segments[k], "surface": surface})


def dumps_track(track: Track) -> str:
    """The canonical file text: the format's key order, then extras; one point and one segment
    a line. Version 1 unless the track uses a version-2 field."""
    v2 = uses_version2(track)
    entries = [
        f'  "format": "{FORMAT}"',
        f'  "version": {2 if v2 else 1}',
        f'  "name": {_json("name", track.name)}',
        f'  "closed": {"true" if track.closed else "false"}',
        _block("points", [_point_json(i, p, v2) for i, p in enumerate(track.points)]),
        _block("segments", [_segment_json(track, k) for k in range(len(track.segments))]),
        f'  "checkpoints": {_json("checkpoints", track.checkpoints)}',
    ]
    for key, value in track.extra.items():
        if key in TRACK_KEYS:
            raise TrackError(f"extra: key {show(key)} is a key of the format itself")
        entries.append(f"  {_json('extra', key)}: {_json(_place_of('', key), value)}")
    return "{\n" + ",\n".join(entries) + "\n}\n"


# --- saving ---------------------------------------------------------------------------------
def save_track(track: Track, path: str | os.PathLike) -> None:
    """Validates, then writes atomically (gforce.files.write_atomic), keeping the previous
    file as NAME.trk.bak. Raises a one-line TrackError, "<file>: not saved: <why>" for a track
    that is not valid or "<file>: cannot save: <reason>" when the file cannot be written (the
    file is then unchanged)."""
    name = display_name(path)
    try:
        validate(track)
        data = dumps_track(track).encode("utf-8")
    except TrackError as e:
        raise TrackError(f"{name}: not saved: {e}") from None
    except UnicodeEncodeError:
        raise TrackError(f"{name}: not saved: text with an unpaired surrogate") from None
    try:
        write_atomic(path, data, backup=True)
    except WriteError as e:
        raise TrackError(f"{name}: cannot save: {e.reason}") from None


def content_hash(track: Track) -> str:
    """What identifies a track's shape for caches (thumbnails, ghosts, author times): a hash
    of its points, segments, loop and checkpoints, not of its name or extras, so a renamed
    copy keeps them and any edit of the road drops them."""
    import hashlib

    shape = {"points": [[list(p.pos), p.roll, p.width] for p in track.points],
             "segments": track.segments, "closed": track.closed,
             "checkpoints": track.checkpoints}  # fmt: skip
    if uses_version2(track):  # version-1 tracks keep the hashes their caches were made with
        shape["sections"] = [[p.curl, list(p.walls)] for p in track.points]
        shape["surfaces"] = track.surface_list()
    text = json.dumps(shape, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:24]
