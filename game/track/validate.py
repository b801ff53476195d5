"""The rules of the file format for a track in memory: limits, topology, G1 joints, checkpoints.

The editor calls `validate` after every edit and the file loader calls it last, so every check
is a single pass over the points and segments (linear time, plain Python over the lists).
"""

from __future__ import annotations

import json
import math
import numbers
from typing import NoReturn

import numpy as np

from gforce.track.model import (
    DEFAULT_WALLS,
    G1_TOLERANCE_DEG,
    MAX_COORD,
    MAX_CURL,
    MAX_ORDER,
    MAX_POINTS,
    MAX_ROLL,
    MAX_WALL,
    MAX_WIDTH,
    MIN_ORDER,
    MIN_WIDTH,
    SURFACES,
    Track,
    TrackError,
    TrackPoint,
)

# Keys the file format itself uses: an extra with one of these names could not be saved.
TRACK_KEYS = ("format", "version", "name", "closed", "points", "segments", "checkpoints")
POINT_KEYS = ("pos", "roll", "width")
POINT_KEYS_V2 = ("curl", "walls")  # optional, version 2
SEGMENT_KEYS = ("points", "surface")  # a version-2 segment written as an object

# Rounding slack so that a joint built at exactly the tolerance is not refused.
_BEND_SLACK_DEG = 1e-9
_SHOW_CHARS = 40


# --- message helpers (shared with the file loader) ---------------------------------------------
def clean_text(text: str) -> str:
    """`text` with line breaks and other unprintable characters escaped: messages stay one line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def show(value: object) -> str:
    """A short one-line rendering of a value for an error message, JSON-like."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        cut = value[:_SHOW_CHARS]
        more = "…" if len(value) > len(cut) else ""
        return clean_text(json.dumps(cut, ensure_ascii=False)) + more
    if isinstance(value, float):
        return _number_text(value)
    if isinstance(value, int):
        return str(value) if value.bit_length() < 64 else "a very large integer"
    if isinstance(value, (list, tuple)):
        if len(value) <= 4 and all(not isinstance(v, (list, tuple, dict)) for v in value):
            return "[" + ", ".join(show(v) for v in value) + "]"
        return f"a list of {len(value)} items"
    if isinstance(value, dict):
        return "an object"
    return clean_text(repr(value))[:_SHOW_CHARS]


def _number_text(x: float) -> str:
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))  # "got -3", not "got -3.0"
    return repr(x)


def _fail(place: str, what: str) -> NoReturn:
    raise TrackError(f"{place}: {what}")


# --- the entry point ------------------------------------------------------------------------
def validate(track: Track) -> list[str]:
    """Warnings for a usable track; raises TrackError (`place: what`) for the first problem."""
    _check_header(track)
    positions = _check_points(track.points)
    _check_segments(track.segments, len(positions))
    _check_surfaces(track)
    _check_joints(track)
    _check_usage(track)
    _check_lengths(track, positions)
    _check_smooth(track, positions)
    _check_checkpoints(track)
    return _warnings(track)


def _warnings(track: Track) -> list[str]:
    if not track.name.strip():
        return ["name: empty"]
    return []


# --- header and extras ----------------------------------------------------------------------
def _check_header(track: Track) -> None:
    if not isinstance(track.name, str):
        _fail("name", f"must be a string, got {show(track.name)}")
    if not _valid_unicode(track.name):
        _fail("name", "contains an unpaired surrogate, not valid text")
    if not isinstance(track.closed, bool):
        _fail("closed", f"must be true or false, got {show(track.closed)}")
    _check_extra("extra", track.extra, TRACK_KEYS)


def _valid_unicode(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _check_extra(place: str, extra: object, reserved: tuple[str, ...]) -> None:
    if not isinstance(extra, dict):
        _fail(place, f"must be a dict of unknown keys, got {show(extra)}")
    for key in extra:
        if not isinstance(key, str):
            _fail(place, f"keys must be strings, got {show(key)}")
        if key in reserved:
            _fail(place, f"key {show(key)} is a key of the format itself")


# --- points ---------------------------------------------------------------------------------
def _is_number(v: object) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _is_finite(v: numbers.Real) -> bool:
    return isinstance(v, int) or math.isfinite(v)  # math.isfinite overflows on huge ints


def _check_points(points: object) -> list[tuple[float, float, float]]:
    """Checks every point; returns the positions as float triples for the geometry checks."""
    if not isinstance(points, list):
        _fail("points", f"must be a list of points, got {show(points)}")
    if not points:
        _fail("points", "empty: a track needs at least 2 points")
    if len(points) > MAX_POINTS:
        _fail("points", f"{len(points)} points, at most {MAX_POINTS}")
    return [_check_point(i, p) for i, p in enumerate(points)]


def _check_point(i: int, p: object) -> tuple[float, float, float]:
    if not isinstance(p, TrackPoint):
        _fail(f"points[{i}]", f"must be a TrackPoint, got {show(p)}")
    pos = _check_pos(i, p.pos)
    roll = p.roll
    if not (_is_number(roll) and _is_finite(roll)):
        _fail(f"points[{i}].roll", f"must be a finite number (degrees), got {show(roll)}")
    if not -MAX_ROLL <= roll <= MAX_ROLL:
        _fail(
            f"points[{i}].roll",
            f"must be between {show(-MAX_ROLL)} and {show(MAX_ROLL)}, got {show(roll)}",
        )
    width = p.width
    if not (_is_number(width) and MIN_WIDTH <= width <= MAX_WIDTH):
        _fail(
            f"points[{i}].width",
            f"must be between {show(MIN_WIDTH)} and {show(MAX_WIDTH)}, got {show(width)}",
        )
    if p.curl != 0.0 or p.walls is not DEFAULT_WALLS:
        _check_section(i, p)
    if p.extra:
        _check_extra(f"points[{i}].extra", p.extra, POINT_KEYS + POINT_KEYS_V2)
    return pos


def _check_section(i: int, p: TrackPoint) -> None:
    """Version 2: the cross-section's curl (degrees) and wall heights (metres)."""
    curl = p.curl
    if not (_is_number(curl) and 0.0 <= curl <= MAX_CURL):
        _fail(f"points[{i}].curl", f"must be between 0 and {show(MAX_CURL)}, got {show(curl)}")
    walls = p.walls
    if not isinstance(walls, (tuple, list)) or len(walls) != 2:
        _fail(f"points[{i}].walls", f"must be 2 heights [left, right], got {show(walls)}")
    for side, h in enumerate(walls):
        if not (_is_number(h) and 0.0 <= h <= MAX_WALL):
            _fail(f"points[{i}].walls[{side}]",
                  f"must be between 0 and {show(MAX_WALL)}, got {show(h)}")  # fmt: skip


def _check_surfaces(track: Track) -> None:
    surfaces = track.surfaces
    if not isinstance(surfaces, list):
        _fail("surfaces", f"must be a list of surface names, got {show(surfaces)}")
    if len(surfaces) > len(track.segments):
        _fail("surfaces", f"{len(surfaces)} surfaces for {len(track.segments)} segments")
    for k, name in enumerate(surfaces):
        if name not in SURFACES:
            names = ", ".join(SURFACES)
            _fail(f"segments[{k}].surface", f"must be one of {names}, got {show(name)}")


def _check_pos(i: int, pos: object) -> tuple[float, float, float]:
    if not isinstance(pos, (tuple, list, np.ndarray)) or len(pos) != 3:
        _fail(f"points[{i}].pos", f"must be 3 numbers [x, y, z], got {show(pos)}")
    x, y, z = pos
    # Fast path for the usual case; NaN fails the comparisons and takes the slow path.
    if type(x) is float and type(y) is float and type(z) is float:
        if -MAX_COORD <= x <= MAX_COORD and -MAX_COORD <= y <= MAX_COORD:
            if -MAX_COORD <= z <= MAX_COORD:
                return (x, y, z)
    for c, v in enumerate(pos):
        place = f"points[{i}].pos[{c}]"
        if not _is_number(v) or not _is_finite(v):
            _fail(place, f"must be a finite number, got {show(v)}")
        if not -MAX_COORD <= v <= MAX_COORD:
            _fail(place, f"must be between {show(-MAX_COORD)} and {show(MAX_COORD)}, got {show(v)}")
    return (float(x), float(y), float(z))


# --- segments and topology ------------------------------------------------------------------
def _is_index(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _check_segments(segments: object, n_points: int) -> None:
    if not isinstance(segments, list):
        _fail("segments", f"must be a list of segments, got {show(segments)}")
    if not segments:
        _fail("segments", "empty: a track needs at least one segment")
    if len(segments) > n_points:  # each segment brings at least one point of its own
        _fail("segments", f"{len(segments)} segments for only {n_points} points")
    for k, seg in enumerate(segments):
        if not isinstance(seg, list):
            _fail(f"segments[{k}]", f"must be a list of point indices, got {show(seg)}")
        if not MIN_ORDER <= len(seg) <= MAX_ORDER:
            count = f"{len(seg)} point" + ("" if len(seg) == 1 else "s")
            _fail(f"segments[{k}]", f"has {count}, a segment has {MIN_ORDER} to {MAX_ORDER}")
        for j, i in enumerate(seg):
            if not _is_index(i):
                _fail(f"segments[{k}][{j}]", f"must be a point index (integer), got {show(i)}")
            if not 0 <= i < n_points:
                _fail(
                    f"segments[{k}][{j}]",
                    f"points[{show(i)}] does not exist (the track has {n_points} points)",
                )


def _check_joints(track: Track) -> None:
    segs = track.segments
    for k in range(1, len(segs)):
        end, start = segs[k - 1][-1], segs[k][0]
        if start != end:
            _fail(
                f"segments[{k}]",
                f"must start on the end of segments[{k - 1}] (points[{end}]), "
                f"starts on points[{start}]",
            )
    if track.closed and segs[-1][-1] != segs[0][0]:
        _fail(
            f"segments[{len(segs) - 1}]",
            f"must end on the start of segments[0] (points[{segs[0][0]}]) to close the track, "
            f"ends on points[{segs[-1][-1]}]",
        )


def _check_usage(track: Track) -> None:
    """Every point in exactly one segment; a joint is shared by the two segments it joins."""
    segs, closed = track.segments, track.closed
    owner = [-1] * len(track.points)
    last = len(segs) - 1
    for k, seg in enumerate(segs):
        lo = 1 if k > 0 else 0  # the start of segment k is the end of segment k-1
        hi = len(seg) - 1 if closed and k == last else len(seg)  # the seam is segments[0][0]
        for j in range(lo, hi):
            i = seg[j]
            if owner[i] >= 0:
                _fail_reuse(track, k, j, i, owner[i])
            owner[i] = k
    for i, k in enumerate(owner):
        if k < 0:
            _fail(f"points[{i}]", "not used by any segment")


def _fail_reuse(track: Track, k: int, j: int, i: int, other: int) -> None:
    segs = track.segments
    if other == k:
        _fail(f"segments[{k}]", f"uses points[{i}] twice")
    if k == len(segs) - 1 and j == len(segs[k]) - 1 and i == segs[0][0]:
        _fail(f"segments[{k}]", f"ends on the start (points[{i}]) but the track is not closed")
    _fail(
        f"points[{i}]",
        f"belongs to segments[{other}] and segments[{k}] (only a joint belongs to two segments: "
        "the end of one and the start of the next)",
    )


# --- geometry -------------------------------------------------------------------------------
def _check_lengths(track: Track, positions: list[tuple[float, float, float]]) -> None:
    for k, seg in enumerate(track.segments):
        first = positions[seg[0]]
        if all(positions[i] == first for i in seg):
            where = ", ".join(show(c) for c in first)
            _fail(f"segments[{k}]", f"has zero length: all its points are at [{where}]")


def _check_smooth(track: Track, positions: list[tuple[float, float, float]]) -> None:
    """G1: at every joint the incoming and outgoing directions agree within the tolerance."""
    segs = track.segments
    first = 0 if track.closed else 1  # for a closed track segments[-1] -> segments[0] is the seam
    for k in range(first, len(segs)):
        before, after = segs[k - 1], segs[k]
        joint = after[0]
        p = positions[joint]
        # Handles lying on the joint carry no direction: use the nearest distinct point.
        # There is one, because zero-length segments were refused already.
        a = next(positions[i] for i in reversed(before) if positions[i] != p)
        b = next(positions[i] for i in after if positions[i] != p)
        bend = _angle_deg(_sub(p, a), _sub(b, p))
        if bend > G1_TOLERANCE_DEG + _BEND_SLACK_DEG:
            _fail(
                f"joint points[{joint}] (segments[{(k - 1) % len(segs)}]→segments[{k}])",
                f"not smooth, bends {_degrees_text(bend)}° (at most {G1_TOLERANCE_DEG}°)",
            )


def _sub(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float]:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _angle_deg(u: tuple[float, ...], v: tuple[float, ...]) -> float:
    """Angle between two non-zero vectors; scaled first so tiny vectors do not underflow."""
    su = max(abs(c) for c in u)
    sv = max(abs(c) for c in v)
    ux, uy, uz = (c / su for c in u)
    vx, vy, vz = (c / sv for c in v)
    cross = math.hypot(uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)
    dot = ux * vx + uy * vy + uz * vz
    return math.degrees(math.atan2(cross, dot))


def _degrees_text(angle: float) -> str:
    return f"{angle:.1f}" if angle >= 1 else f"{angle:.3f}"


# --- checkpoints ----------------------------------------------------------------------------
def _check_checkpoints(track: Track) -> None:
    cps, segs = track.checkpoints, track.segments
    if not isinstance(cps, list):
        _fail("checkpoints", f"must be a list of point indices, got {show(cps)}")
    n = len(track.points)
    start, end = segs[0][0], segs[-1][-1]
    # The joints a gate may stand on, with their place in driving order. The last segment's end
    # is the start (closed) or the finish (open), so it is never one of them.
    order = {segs[k][-1]: k for k in range(len(segs) - 1)}
    prev_k = -1
    for c, i in enumerate(cps):
        place = f"checkpoints[{c}]"
        if not _is_index(i):
            _fail(place, f"must be a point index (integer), got {show(i)}")
        if not 0 <= i < n:
            _fail(place, f"points[{show(i)}] does not exist (the track has {n} points)")
        if i == start:
            _fail(place, f"points[{i}] is the start/finish line, not a checkpoint joint")
        if i == end and not track.closed:
            _fail(place, f"points[{i}] is the end of the track, not a checkpoint joint")
        k = order.get(i)
        if k is None:
            _fail(place, f"points[{i}] is not a joint")
        if k == prev_k:
            _fail(place, f"points[{i}] is listed twice")
        if k < prev_k:
            _fail(
                place,
                f"points[{i}] comes before points[{cps[c - 1]}] (checkpoints[{c - 1}]) "
                "in driving order",
            )
        prev_k = k
