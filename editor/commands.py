"""Every change to a track is a Command: do / undo / merge, and the segments it dirtied.

Commands keep deltas, never a copy of the track: the point values they overwrote, or the log of
primitive structural changes (a point inserted at an index, a segment replaced, a checkpoint
removed...) they made. Undo puts the stored old values back, so it restores the track exactly
(bit for bit), and redo replays the stored new values rather than recomputing them.

A command either applies completely and leaves a track that passes `validate`, or raises
`EditRefused` from `do()` with the track as it was: there are no half-applied edits.

Point indices follow the points list, which stays in driving order: inserting or deleting a
point renumbers every segment and checkpoint after it.
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from gforce.editor.continuity import (
    MIN_HANDLE,
    Joints,
    Pos,
    Unsmooth,
    bend_deg,
    resolve_moves,
    unit,
)
from gforce.track.model import (
    DEFAULT_SURFACE,
    G1_TOLERANCE_DEG,
    MAX_COORD,
    MAX_CURL,
    MAX_ORDER,
    MAX_WALL,
    MAX_WIDTH,
    MIN_ORDER,
    MIN_WIDTH,
    SURFACES,
    Track,
    TrackError,
    TrackPoint,
)
from gforce.track.validate import validate


class EditRefused(Exception):
    """An edit that cannot be made; the message is one short line for the status bar."""


def check(track: Track) -> None:
    """validate(), with its one-line TrackError turned into a refusal."""
    try:
        validate(track)
    except TrackError as err:
        raise EditRefused(str(err)) from None


def check_points(track: Track, changed: Iterable[int]) -> None:
    """check() for an edit that changed only the values of some points of a valid track.

    A drag sends an edit every frame, so this first looks where such an edit can break the
    track: the changed points' own values, the segments they are in (zero length) and the
    joints of those segments (G1). When all of that is plainly fine the track is valid (the
    rest did not change); otherwise the full validate() decides, with its message.
    """
    if not _plainly_valid(track, set(changed)):
        check(track)


def _plainly_valid(track: Track, changed: set[int]) -> bool:
    for i in changed:
        p = track.points[i]
        if not all(type(c) is float and -MAX_COORD <= c <= MAX_COORD for c in p.pos):
            return False
        if not (math.isfinite(p.roll) and MIN_WIDTH <= p.width <= MAX_WIDTH):
            return False
        if not (0.0 <= p.curl <= MAX_CURL and all(0.0 <= h <= MAX_WALL for h in p.walls)):
            return False
    segs, n = track.segments, len(track.segments)
    touched = [k for k, seg in enumerate(segs) if not changed.isdisjoint(seg)]
    pos = [p.pos for p in track.points]
    joints = set()
    for k in touched:
        first = pos[segs[k][0]]
        if all(pos[i] == first for i in segs[k]):
            return False
        joints.update((k, k + 1))  # joint k joins segments k-1 and k
    for k in joints:
        if not track.closed and not 0 < k < n:
            continue  # an open end
        before, after = segs[(k - 1) % n], segs[k % n]
        p = pos[after[0]]
        a = next(pos[i] for i in reversed(before) if pos[i] != p)
        b = next(pos[i] for i in after if pos[i] != p)
        if bend_deg(np.subtract(p, a), np.subtract(b, p)) > G1_TOLERANCE_DEG * 0.999:
            return False
    return True


class Command(ABC):
    """One undoable change. `merge_id` not None: consecutive commands with the same id merge."""

    text = ""
    merge_id: object = None

    @abstractmethod
    def do(self, track: Track) -> None:
        """Apply (or re-apply) the change; raises EditRefused with the track unchanged."""

    @abstractmethod
    def undo(self, track: Track) -> None:
        """Restore the track exactly as it was before do()."""

    @abstractmethod
    def dirty(self, track: Track) -> set[int] | None:
        """Indices of the segments whose geometry the command changes; None: rebuild all."""

    def merge(self, other: Command) -> bool:
        """Absorb `other` (already applied after this one) into this command, if possible."""
        return False

    @property
    def obsolete(self) -> bool:
        """True when the command changes nothing (the stack then drops it)."""
        return False


def segments_of(track: Track, points: Iterable[int]) -> set[int]:
    wanted = set(points)
    return {k for k, seg in enumerate(track.segments) if not wanted.isdisjoint(seg)}


def _as_pos(v: Sequence[float] | np.ndarray) -> Pos:
    return (float(v[0]), float(v[1]), float(v[2]))


def _bad_index(track: Track, i: object) -> str | None:
    if not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < len(track.points):
        return f"there is no point {i}"
    return None


def _bad_pos(pos: object) -> str | None:
    try:
        values = [float(c) for c in pos]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        return "a position is 3 numbers"
    if len(values) != 3 or not all(math.isfinite(c) for c in values):
        return "a position is 3 finite numbers"
    return None


def _bad_moves(track: Track, moves: Mapping[int, Sequence[float]]) -> str | None:
    for i, p in moves.items():
        message = _bad_index(track, i) or _bad_pos(p)
        if message:
            return message
    return None


def _refuse_if(message: str | None) -> None:
    if message is not None:
        raise EditRefused(message)


# --- point values: position, roll, width ------------------------------------------------------
class PointValues(Command):
    """Sets one attribute of some points; keeps (old, new) per point so that drags merge."""

    attr = ""

    def __init__(
        self, changes: dict[int, tuple[object, object]], merge_id: object, refusal: str | None
    ) -> None:
        self.changes = changes
        self.merge_id = merge_id
        self._refusal = refusal

    def do(self, track: Track) -> None:
        _refuse_if(self._refusal)
        self._put(track, 1)
        try:
            check_points(track, self.changes)
        except EditRefused:
            self._put(track, 0)
            raise

    def undo(self, track: Track) -> None:
        self._put(track, 0)

    def _put(self, track: Track, which: int) -> None:
        for i, values in self.changes.items():
            setattr(track.points[i], self.attr, values[which])

    def dirty(self, track: Track) -> set[int]:
        return segments_of(track, self.changes)

    def merge(self, other: Command) -> bool:
        if type(other) is not type(self) or self.merge_id is None:
            return False
        if other.merge_id != self.merge_id:
            return False
        assert isinstance(other, PointValues)
        for i, (old, new) in other.changes.items():
            first = self.changes[i][0] if i in self.changes else old
            self.changes[i] = (first, new)
        return True

    def retract(self, track: Track, values: Mapping[int, object]) -> None:
        """Take back the latest part of a merged edit: point i goes back to values[i], a value
        it had during this edit, and the edit now ends there."""
        for i, value in values.items():
            setattr(track.points[i], self.attr, value)
            if i in self.changes:
                self.changes[i] = (self.changes[i][0], value)

    @property
    def obsolete(self) -> bool:
        return all(old == new for old, new in self.changes.values())


class MovePoints(PointValues):
    """Moves points (index -> new position) with the G1 adjustments, worked out right here."""

    attr = "pos"

    def __init__(
        self, track: Track, moves: Mapping[int, Sequence[float]], merge_id: object = None
    ) -> None:
        self.text = "Move point" if len(moves) == 1 else "Move points"
        refusal = _bad_moves(track, moves)
        changes: dict[int, tuple[object, object]] = {}
        if refusal is None:
            try:
                final = resolve_moves(track, {i: _as_pos(p) for i, p in moves.items()})
            except Unsmooth as err:
                refusal = str(err)
            else:
                changes = {i: (track.points[i].pos, p) for i, p in final.items()}
        super().__init__(changes, merge_id, refusal)


class SetRoll(PointValues):
    attr = "roll"
    text = "Roll"

    def __init__(self, track: Track, index: int, roll: float, merge_id: object = None) -> None:
        refusal = _bad_index(track, index)
        if refusal is None and not math.isfinite(roll):
            refusal = "the roll must be a finite number of degrees"
        changes = {} if refusal else {index: (track.points[index].roll, float(roll))}
        super().__init__(changes, merge_id, refusal)


class SetCurl(PointValues):
    """How far the road bends up into a half-pipe (180) or a tube (360), in degrees."""

    attr = "curl"
    text = "Curl"

    def __init__(self, track: Track, index: int, curl: float, merge_id: object = None) -> None:
        refusal = _bad_index(track, index)
        if refusal is None and not (math.isfinite(curl) and 0.0 <= curl <= MAX_CURL):
            refusal = f"the curl must be 0 to {MAX_CURL:g} degrees, not {curl:g}"
        changes = {} if refusal else {index: (track.points[index].curl, float(curl))}
        super().__init__(changes, merge_id, refusal)


class SetWalls(PointValues):
    """The heights of the left and right walls, metres (0: an open edge)."""

    attr = "walls"
    text = "Walls"

    def __init__(
        self, track: Track, index: int, walls: Sequence[float], merge_id: object = None
    ) -> None:
        refusal = _bad_index(track, index)
        if refusal is None and (
            len(walls) != 2 or not all(math.isfinite(h) and 0.0 <= h <= MAX_WALL for h in walls)
        ):
            refusal = f"wall heights must be 0 to {MAX_WALL:g} m, not {list(walls)}"
        new = (float(walls[0]), float(walls[1])) if not refusal else None
        changes = {} if refusal else {index: (tuple(track.points[index].walls), new)}
        super().__init__(changes, merge_id, refusal)


class SetSurface(Command):
    """The surface of one segment (asphalt, concrete, dirt, ice, boost)."""

    text = "Surface"

    def __init__(self, track: Track, segment: int, surface: str) -> None:
        self.segment = segment
        self._refusal = None
        if not (isinstance(segment, int) and 0 <= segment < len(track.segments)):
            self._refusal = f"segment {segment} does not exist"
        elif surface not in SURFACES:
            self._refusal = f"unknown surface {surface!r} (one of {', '.join(SURFACES)})"
        self.old = track.surface(segment) if self._refusal is None else None
        self.new = surface

    def do(self, track: Track) -> None:
        _refuse_if(self._refusal)
        _put_surface(track, self.segment, self.new)

    def undo(self, track: Track) -> None:
        _put_surface(track, self.segment, self.old)

    def dirty(self, track: Track) -> set[int]:
        return {self.segment}

    @property
    def obsolete(self) -> bool:
        return self.old == self.new


def _put_surface(track: Track, k: int, name: str) -> None:
    _pad_surfaces(track)
    track.surfaces[k] = name


def _pad_surfaces(track: Track) -> None:
    """Makes the surface list as long as the segment list (it may be shorter: asphalt)."""
    missing = len(track.segments) - len(track.surfaces)
    if missing > 0:
        track.surfaces.extend([DEFAULT_SURFACE] * missing)


class SetWidth(PointValues):
    attr = "width"
    text = "Width"

    def __init__(self, track: Track, index: int, width: float, merge_id: object = None) -> None:
        refusal = _bad_index(track, index)
        if refusal is None and not MIN_WIDTH <= width <= MAX_WIDTH:
            refusal = f"the width must be {MIN_WIDTH:g} to {MAX_WIDTH:g} m, not {width:g}"
        changes = {} if refusal else {index: (track.points[index].width, float(width))}
        super().__init__(changes, merge_id, refusal)


# --- structural edits: a log of primitive changes ---------------------------------------------
def _renumber(track: Track, f) -> None:
    for seg in track.segments:
        seg[:] = [f(i) for i in seg]
    track.checkpoints[:] = [f(i) for i in track.checkpoints]


def _add_point(track: Track, q: int, point: TrackPoint) -> None:
    _renumber(track, lambda i: i + 1 if i >= q else i)
    track.points.insert(q, point.copy())


def _pop_point(track: Track, q: int) -> None:
    track.points.pop(q)
    _renumber(track, lambda i: i - 1 if i > q else i)


def _rotate(track: Track, r: int) -> None:
    """The last r points move to the front (indices renumbered to match)."""
    n = len(track.points)
    r %= n
    if r:
        track.points[:] = track.points[-r:] + track.points[:-r]
        _renumber(track, lambda i: (i + r) % n)


def _put_segment(
    track: Track, k: int, old: list[int] | None, new: list[int] | None, surface: str
) -> None:
    """A segment added (old None), removed (new None) or changed; `surface` is the surface of
    the segment added or removed: surfaces stay parallel to segments."""
    if old is None:
        _pad_surfaces(track)
        track.segments.insert(k, list(new))
        track.surfaces.insert(k, surface)
    elif new is None:
        _pad_surfaces(track)
        track.segments.pop(k)
        track.surfaces.pop(k)
    else:
        track.segments[k] = list(new)


def _put_checkpoint(track: Track, c: int, i: int, add: bool) -> None:
    if add:
        track.checkpoints.insert(c, i)
    else:
        track.checkpoints.pop(c)


def _run(track: Track, op: tuple, forward: bool) -> None:
    kind = op[0]
    if kind == "attr":
        _, i, name, old, new = op
        setattr(track.points[i], name, new if forward else old)
    elif kind == "point":
        _, q, point, added = op
        if added == forward:
            _add_point(track, q, point)
        else:
            _pop_point(track, q)
    elif kind == "segment":
        _, k, old, new, surface = op
        if not forward:
            old, new = new, old
        _put_segment(track, k, old, new, surface)
    elif kind == "surface":
        _, k, old, new = op
        _put_surface(track, k, new if forward else old)
    elif kind == "checkpoint":
        _, c, i, added = op
        _put_checkpoint(track, c, i, added == forward)
    elif kind == "closed":
        track.closed = op[2] if forward else op[1]
    elif kind == "rotate":
        _rotate(track, op[1] if forward else -op[1])


class _Log:
    """The primitive changes of one structural edit, applied as they are recorded. Rolled back in
    reverse order and replayed in order, they undo and redo the edit exactly."""

    def __init__(self) -> None:
        self.ops: list[tuple] = []

    def _record(self, track: Track, op: tuple) -> None:
        self.ops.append(op)
        _run(track, op, True)

    def rollback(self, track: Track) -> None:
        for op in reversed(self.ops):
            _run(track, op, False)

    def replay(self, track: Track) -> None:
        for op in self.ops:
            _run(track, op, True)

    def set_attr(self, track: Track, i: int, name: str, value: object) -> None:
        self._record(track, ("attr", i, name, getattr(track.points[i], name), value))

    def add_point(self, track: Track, q: int, point: TrackPoint) -> None:
        self._record(track, ("point", q, point.copy(), True))

    def remove_point(self, track: Track, q: int) -> None:
        self._record(track, ("point", q, track.points[q].copy(), False))

    def set_segment(self, track: Track, k: int, seg: list[int]) -> None:
        self._record(track, ("segment", k, list(track.segments[k]), list(seg), None))

    def add_segment(self, track: Track, k: int, seg: list[int], surface: str | None = None) -> None:
        """A new segment k; its surface by default continues the segment before it."""
        if surface is None:
            surface = track.surface(k - 1) if k > 0 else DEFAULT_SURFACE
        self._record(track, ("segment", k, None, list(seg), surface))

    def remove_segment(self, track: Track, k: int) -> None:
        self._record(track, ("segment", k, list(track.segments[k]), None, track.surface(k)))

    def set_surface(self, track: Track, k: int, surface: str) -> None:
        self._record(track, ("surface", k, track.surface(k), surface))

    def add_checkpoint(self, track: Track, c: int, i: int) -> None:
        self._record(track, ("checkpoint", c, i, True))

    def remove_checkpoint(self, track: Track, c: int) -> None:
        self._record(track, ("checkpoint", c, track.checkpoints[c], False))

    def set_closed(self, track: Track, closed: bool) -> None:
        self._record(track, ("closed", track.closed, closed))

    def rotate(self, track: Track, r: int) -> None:
        self._record(track, ("rotate", r))

    def move(
        self, track: Track, moves: Mapping[int, Sequence[float]], lead: Iterable[int] = ()
    ) -> None:
        """Positions with the G1 adjustments (see continuity.resolve_moves)."""
        try:
            final = resolve_moves(track, moves, lead)
        except Unsmooth as err:
            raise EditRefused(str(err)) from None
        for i, p in final.items():
            self.set_attr(track, i, "pos", p)


class _Structural(Command):
    """A command whose first do() records its log; undo rolls it back, redo replays it."""

    def __init__(self) -> None:
        self._log: _Log | None = None
        self._dirty: set[int] | None = None

    @abstractmethod
    def _edit(self, track: Track, log: _Log) -> None:
        """Make the edit through `log`; raise EditRefused (the log is rolled back)."""

    def do(self, track: Track) -> None:
        if self._log is not None:
            self._log.replay(track)
            return
        log = _Log()
        before = _segment_values(track)
        try:
            self._edit(track, log)
            check(track)
        except BaseException:
            log.rollback(track)
            raise
        self._log = log
        self._dirty = _changed_segments(before, _segment_values(track))

    def undo(self, track: Track) -> None:
        if self._log is not None:
            self._log.rollback(track)

    def dirty(self, track: Track) -> set[int] | None:
        """The segments whose control values differ before and after (the same both ways);
        None when segments came or went or the loop opened or closed."""
        return None if self._dirty is None else set(self._dirty)


def _segment_values(track: Track) -> tuple[bool, list[tuple]]:
    """What the geometry of each segment is made from: its points' values, in curve order
    (indices renumbered by an insert or a delete do not matter)."""
    pts = track.points
    values = [(p.pos, p.roll, p.width, p.curl, tuple(p.walls)) for p in pts]
    return track.closed, [(track.surface(k), *(values[i] for i in seg))
                          for k, seg in enumerate(track.segments)]  # fmt: skip


def _changed_segments(before: tuple[bool, list], after: tuple[bool, list]) -> set[int] | None:
    (closed0, segs0), (closed1, segs1) = before, after
    if closed0 != closed1 or len(segs0) != len(segs1):
        return None
    return {k for k, (a, b) in enumerate(zip(segs0, segs1, strict=True)) if a != b}


def _direction_in(track: Track, seg: list[int]) -> np.ndarray:
    """Direction of travel at the end of a segment, from the last point that differs (a
    handle lying on its joint carries no direction; validate reads joints the same way)."""
    end = tuple(track.points[seg[-1]].pos)
    prev = next(p for i in reversed(seg) if (p := tuple(track.points[i].pos)) != end)
    return unit(np.subtract(end, prev))


def _direction_out(track: Track, seg: list[int]) -> np.ndarray:
    """Direction of travel at the start of a segment."""
    return -_direction_in(track, seg[::-1])


def _lerp(a: float, b: float, t: float) -> float:
    return a + (b - a) * t


def _mix_walls(a: Sequence[float], b: Sequence[float], t: float) -> tuple[float, float]:
    return (_lerp(a[0], b[0], t), _lerp(a[1], b[1], t))


def _drop_stray_checkpoints(track: Track, log: _Log) -> None:
    """Checkpoints the edit left off a joint (on the start or an open end) are removed."""
    segs = track.segments
    allowed = {segs[k][-1] for k in range(len(segs) - 1)} - {segs[0][0]}
    for c in reversed(range(len(track.checkpoints))):
        if track.checkpoints[c] not in allowed:
            log.remove_checkpoint(track, c)


def _continuing_segment(track: Track, i: int) -> tuple[int, int] | None:
    """(segment, place) where point i is followed by another point, or None at an open end."""
    for k, seg in enumerate(track.segments):
        for j in range(len(seg) - 1):
            if seg[j] == i:
                return k, j
    return None


class InsertPoint(_Structural):
    """Inserts a control point after point `after` in its segment (the order rises by one).

    Without `pos` the new point goes halfway to the next point, which keeps every joint smooth;
    with `pos` it goes there and the G1 rules adjust its neighbours. `new_index` is its index.
    """

    text = "Insert point"

    def __init__(self, after: int, pos: Sequence[float] | None = None) -> None:
        super().__init__()
        self.after = after
        self.pos = pos
        self.new_index: int | None = None

    def _edit(self, track: Track, log: _Log) -> None:
        _refuse_if(_bad_index(track, self.after))
        if self.pos is not None:
            _refuse_if(_bad_pos(self.pos))
        where = _continuing_segment(track, self.after)
        if where is None:
            raise EditRefused("the track ends here: add a segment instead")
        k, j = where
        seg = track.segments[k]
        if len(seg) >= MAX_ORDER:
            raise EditRefused(f"segment {k} already has {MAX_ORDER} points, the most there can be")
        a, b = track.points[seg[j]], track.points[seg[j + 1]]
        mid = TrackPoint(
            _as_pos([(x + y) / 2 for x, y in zip(a.pos, b.pos, strict=True)]),
            (a.roll + b.roll) / 2,
            (a.width + b.width) / 2,
            curl=(a.curl + b.curl) / 2,
            walls=_mix_walls(a.walls, b.walls, 0.5),
        )
        q = self.after + 1
        log.add_point(track, q, mid)
        seg = track.segments[k]
        log.set_segment(track, k, seg[: j + 1] + [q] + seg[j + 1 :])
        if self.pos is not None:
            log.move(track, {q: _as_pos(self.pos)})
        self.new_index = q


class AppendSegment(_Structural):
    """A new segment from the end of an open track, leaving along the end's tangent (G1).

    Without `pos` all its points lie on the tangent line, one previous-segment chord long. With
    `pos`: an order-2 segment ends at `pos` projected onto the tangent line (the straight must
    continue the track's direction); a longer one keeps its first handle on the tangent line
    and runs its other points to `pos`. `new_index` is the new end point.
    """

    text = "Add segment"

    def __init__(self, pos: Sequence[float] | None = None, order: int = 2) -> None:
        super().__init__()
        self.pos = pos
        self.order = order
        self.new_index: int | None = None

    def _edit(self, track: Track, log: _Log) -> None:
        if track.closed:
            raise EditRefused("the loop is closed: open it (L) to add a segment")
        if not MIN_ORDER <= self.order <= MAX_ORDER:
            raise EditRefused(f"a segment has {MIN_ORDER} to {MAX_ORDER} points")
        if self.pos is not None:
            _refuse_if(_bad_pos(self.pos))
        last_seg = track.segments[-1]
        end = track.points[last_seg[-1]]
        p0 = np.array(end.pos)
        t = _direction_in(track, last_seg)
        steps = range(1, self.order)
        if self.pos is None:
            length = max(float(np.linalg.norm(p0 - track.points[last_seg[0]].pos)), 1.0)
            ctrl = [p0 + t * length * m / (self.order - 1) for m in steps]
        elif self.order == 2:
            ctrl = [p0 + t * max(float(np.dot(np.array(self.pos) - p0, t)), MIN_HANDLE)]
        else:
            target = np.array(self.pos, dtype=float)
            reach = float(np.linalg.norm(target - p0))
            if reach == 0.0:
                raise EditRefused("the new segment would end where it starts")
            h1 = p0 + t * reach / (self.order - 1)
            ctrl = [h1 + (target - h1) * (m - 1) / (self.order - 2) for m in steps]
        n = len(track.points)
        for m, p in enumerate(ctrl):
            log.add_point(track, n + m, TrackPoint(_as_pos(p), end.roll, end.width,
                                                   curl=end.curl, walls=tuple(end.walls)))
        log.add_segment(track, len(track.segments), [last_seg[-1], *range(n, n + len(ctrl))])
        self.new_index = n + len(ctrl) - 1


def insert_after(track: Track, index: int, pos: Sequence[float] | None = None) -> Command:
    """The E-drag edit: a point inserted after `index`, or a new segment from an open end."""
    if not track.closed and index == track.segments[-1][-1]:
        return AppendSegment(pos)
    return InsertPoint(index, pos)


class DeletePoint(_Structural):
    """Removes a point.

    - A point inside a segment: the order drops by one (G1 rules adjust the new handles).
    - A joint of an order-2 segment: the segment goes and the joint merges into its other end.
    - A joint between two curves: the two segments become one (if that is at most order 16).
    - The end point of an open track: its segment ends one point earlier.
    Checkpoints on the point go with it. Removing the start of a loop moves the start back to
    the previous joint, which becomes point 0 again.
    """

    text = "Delete point"

    def __init__(self, index: int) -> None:
        super().__init__()
        self.index = index

    def _edit(self, track: Track, log: _Log) -> None:
        i = self.index
        _refuse_if(_bad_index(track, i))
        if Joints(track).is_joint(i):
            self._delete_joint(track, log, i)
        else:
            self._delete_inner(track, log, i)

    def _delete_inner(self, track: Track, log: _Log, i: int) -> None:
        k, j = _continuing_segment(track, i)
        old = track.segments[k]
        log.set_segment(track, k, old[:j] + old[j + 1 :])
        log.remove_point(track, i)
        seg = track.segments[k]
        # The point after (or before) a removed handle is the joint's new handle: others follow.
        lead = {seg[1]} if j == 1 else set()
        lead |= {seg[-2]} if j == len(old) - 2 else set()
        log.move(track, {}, lead)

    def _delete_joint(self, track: Track, log: _Log, i: int) -> None:
        segs = track.segments
        was_start = i == segs[0][0]
        before = next((k for k, s in enumerate(segs) if s[-1] == i), None)
        after = next((k for k, s in enumerate(segs) if s[0] == i), None)
        straight = [k for k in (before, after) if k is not None and len(segs[k]) == 2]
        if straight:
            if len(segs) == 1:
                raise EditRefused("the last segment cannot be removed")
            gone = straight[0]
            # The straight's other end takes the joint's place in the neighbouring segment;
            # it lies on the same line, so that joint stays smooth.
            other_end = segs[gone][0] if gone == before else segs[gone][-1]
            other = after if gone == before else before
            if other is not None:
                log.set_segment(track, other, [other_end if p == i else p for p in segs[other]])
            log.remove_segment(track, gone)
        elif before is None or after is None:
            k = after if before is None else before
            seg = segs[k]
            log.set_segment(track, k, seg[1:] if before is None else seg[:-1])
        else:
            if before == after:
                raise EditRefused("the start of a one-segment loop cannot be removed")
            joined = segs[before][:-1] + segs[after][1:]
            if len(joined) > MAX_ORDER:
                raise EditRefused(
                    f"joining the two segments would make {len(joined)} points, at most {MAX_ORDER}"
                )
            # Joined across a loop's start, the joined segment becomes the first one.
            log.set_segment(track, min(before, after), joined)
            log.remove_segment(track, max(before, after))
        for c in reversed(range(len(track.checkpoints))):
            if track.checkpoints[c] == i:
                log.remove_checkpoint(track, c)
        log.remove_point(track, i)
        _drop_stray_checkpoints(track, log)
        start = track.segments[0][0]
        if was_start and start:  # a loop's new start: make it point 0 again (driving order)
            log.rotate(track, len(track.points) - start)


class ToggleCheckpoint(_Structural):
    """Adds a checkpoint gate on a joint (in driving order) or removes the one there."""

    text = "Toggle checkpoint"

    def __init__(self, index: int) -> None:
        super().__init__()
        self.index = index

    def _edit(self, track: Track, log: _Log) -> None:
        i = self.index
        _refuse_if(_bad_index(track, i))
        cps, segs = track.checkpoints, track.segments
        if i in cps:
            log.remove_checkpoint(track, cps.index(i))
            self.text = "Remove checkpoint"
            return
        if i == segs[0][0]:
            raise EditRefused(f"point {i} is the start/finish line")
        if i == segs[-1][-1]:
            raise EditRefused(f"point {i} is the end of the track")
        rank = {segs[k][-1]: k for k in range(len(segs) - 1)}
        if i not in rank:
            raise EditRefused(f"point {i} is not a joint: checkpoints stand on joints")
        place = sum(1 for c in cps if rank.get(c, -1) < rank[i])
        log.add_checkpoint(track, place, i)
        self.text = "Add checkpoint"

    def dirty(self, track: Track) -> set[int]:
        return set()  # gates are not segment geometry


class ToggleClosed(_Structural):
    """Closes an open track with a cubic from its end to its start whose handles follow the end
    tangents (G1 at both new joints), or opens a loop by removing its closing segment (a loop of
    one segment is cut at its start instead)."""

    text = "Toggle loop"

    def _edit(self, track: Track, log: _Log) -> None:
        if track.closed:
            self._open(track, log)
        else:
            self._close(track, log)

    def _close(self, track: Track, log: _Log) -> None:
        segs = track.segments
        first, last = track.points[segs[0][0]], track.points[segs[-1][-1]]
        a, b = np.array(last.pos), np.array(first.pos)
        reach = max(float(np.linalg.norm(b - a)) / 3.0, 1.0)
        handles = (
            a + _direction_in(track, segs[-1]) * reach,
            b - _direction_out(track, segs[0]) * reach,
        )
        n = len(track.points)
        for m, p in enumerate(handles):
            t = (m + 1) / 3.0
            point = TrackPoint(
                _as_pos(p), _lerp(last.roll, first.roll, t), _lerp(last.width, first.width, t),
                curl=_lerp(last.curl, first.curl, t), walls=_mix_walls(last.walls, first.walls, t),
            )
            log.add_point(track, n + m, point)
        log.add_segment(track, len(segs), [segs[-1][-1], n, n + 1, segs[0][0]])
        log.set_closed(track, True)
        self.text = "Close loop"

    def _open(self, track: Track, log: _Log) -> None:
        segs = track.segments
        if len(segs) == 1:
            n = len(track.points)
            log.add_point(track, n, track.points[segs[0][0]])
            log.set_segment(track, 0, segs[0][:-1] + [n])
        else:
            closing = segs[-1]
            log.remove_segment(track, len(segs) - 1)
            for p in sorted(closing[1:-1], reverse=True):
                log.remove_point(track, p)
        log.set_closed(track, False)
        _drop_stray_checkpoints(track, log)
        self.text = "Open loop"


class ReplaceTrack(Command):
    """Swaps in a whole other track (new track, opened file). The command holds the other
    track's contents and trades them with the edited track's, so undo is the same swap."""

    def __init__(self, new_track: Track, text: str = "Replace track") -> None:
        self._other = new_track.copy()
        self.text = text
        self._checked = False

    def do(self, track: Track) -> None:
        if not self._checked:
            check(self._other)
            self._checked = True
        self._swap(track)

    def undo(self, track: Track) -> None:
        self._swap(track)

    def _swap(self, track: Track) -> None:
        for f in dataclasses.fields(Track):
            mine, theirs = getattr(track, f.name), getattr(self._other, f.name)
            setattr(track, f.name, theirs)
            setattr(self._other, f.name, mine)

    def dirty(self, track: Track) -> None:
        return None
