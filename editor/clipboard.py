"""Copy, paste and duplicate a run of segments.

A copy takes the selected run: the segments all of whose points are selected, which must follow
one another along the track. It is kept as a `Run`, in the run's own frame: its first point at
the origin, heading +x (turned about the vertical axis only, so its climbs and banks stay).

Pasting inserts the run after a joint (at the end of an open track it grows the track): turned
about the vertical axis to leave the joint in the track's direction there, its first point on
the joint. The track that came after the joint continues from the run's end, carried rigidly
(turned about the vertical axis by the run's change of heading, and moved by its change of
place), as a piece carries it. A circuit must still close at its start line, which stays put:
there each point of the rest makes only a share of that motion, all of it at the run's end and
less and less along the rest, none at the start line, so the loop bends back gradually (a
piece, editor/pieces.py, redraws the closing segment instead; a pasted run is often long, and
spreading the change keeps more circuits valid). Where the run's slope at either end differs
from the track's, the G1 rules turn the free handle next to that joint (continuity.
resolve_moves). A paste that cannot stay smooth or folds the road is refused.

The run keeps its banks and cross-sections, its rolls starting from the joint's; the track after
it rolls on by the run's own change of roll (a copied corkscrew's turns). Checkpoints stay on
the points they stand on: a copy carries none.

Duplicating is a copy of the selected run pasted at its own end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gforce.track.model import Track, TrackPoint

from .commands import EditRefused, _direction_in, _direction_out, _Log, _Structural
from .continuity import Joints
from .selection import rotated_about_y

NO_RUN = "select every point of the segments to copy (Ctrl+drag a box round them)"
BROKEN_RUN = "the selected segments must follow one another along the track"


@dataclass(frozen=True)
class Run:
    """Copied segments in their own frame: points[0] at the origin, leaving along +x."""

    points: tuple[TrackPoint, ...]  # in driving order; segments index into these
    segments: tuple[tuple[int, ...], ...]
    surfaces: tuple[str, ...]

    @property
    def exit(self) -> tuple[np.ndarray, float]:
        """Where the run ends and its heading there (yaw, radians), in its own frame."""
        seg = [self.points[i].pos for i in self.segments[-1]]
        end = np.array(seg[-1])
        prev = next(np.array(p) for p in reversed(seg) if tuple(p) != tuple(seg[-1]))
        return end, _yaw(end - prev, "the copied run ends going straight up or down")


def _yaw(direction: np.ndarray, why: str) -> float:
    """The heading of a direction about the vertical axis: 0 along +x, positive towards -z
    (counter-clockwise seen from above, as selection.rotated_about_y turns)."""
    if math.hypot(direction[0], direction[2]) < 1e-6 * (1.0 + float(np.linalg.norm(direction))):
        raise EditRefused(why)
    return math.atan2(-float(direction[2]), float(direction[0]))


def _turn(pos: np.ndarray, yaw: float) -> np.ndarray:
    """Positions (N, 3) turned by yaw radians about the vertical axis through the origin."""
    return rotated_about_y(pos, np.zeros(3), math.degrees(yaw))


def selected_run(track: Track, chosen: set[int]) -> list[int]:
    """The indices, in driving order, of the segments whose points are all chosen; raises
    EditRefused unless they are one unbroken run."""
    segs = track.segments
    inside = [k for k, seg in enumerate(segs) if chosen.issuperset(seg)]
    if not inside:
        raise EditRefused(NO_RUN)
    n = len(segs)
    if len(inside) == n:
        return inside
    # The run starts at a chosen segment whose predecessor is not chosen (on a loop the run
    # may go round the start line).
    starts = [k for k in inside if (k - 1) % n not in inside or (k == 0 and not track.closed)]
    if len(starts) != 1:
        raise EditRefused(BROKEN_RUN)
    run = [starts[0]]
    while len(run) < len(inside):
        k = run[-1] + 1
        if k == n and not track.closed:
            break
        run.append(k % n)
    if set(run) != set(inside):
        raise EditRefused(BROKEN_RUN)
    return run


def copy_run(track: Track, chosen: set[int]) -> Run:
    """The selected run of segments as a Run (raises EditRefused with the reason)."""
    ks = selected_run(track, chosen)
    order: list[int] = [track.segments[ks[0]][0]]
    segments = []
    for k in ks:
        seg = track.segments[k]
        start = len(order) - 1
        order += seg[1:]
        segments.append(tuple(range(start, start + len(seg))))
    pts = [track.points[i].copy() for i in order]
    origin = np.array(pts[0].pos)
    yaw = _yaw(_direction_out(track, track.segments[ks[0]]),
               "the run starts going straight up or down: copy from another joint")  # fmt: skip
    local = _turn(np.array([p.pos for p in pts]) - origin, -yaw)
    for p, q in zip(pts, local, strict=True):
        p.pos = (float(q[0]), float(q[1]), float(q[2]))
    return Run(tuple(pts), tuple(segments), tuple(track.surface(k) for k in ks))


def _rest(track: Track, joint: int) -> tuple[int, list[int]]:
    """The segment leaving `joint` (its index, len(segments) at an open end) and the segments
    from it to the end of the track (to the segment closing the loop, on a circuit)."""
    segs = track.segments
    k0 = next((k for k, seg in enumerate(segs) if seg[0] == joint), len(segs))
    return k0, list(range(k0, len(segs)))


class PasteRun(_Structural):
    """Inserts a copied Run after joint `at` (see the module's docstring). `new_index` is the
    run's end point, `new_points` every point of the pasted run (its start joint too)."""

    text = "Paste"

    def __init__(self, run: Run, at: int | None) -> None:
        super().__init__()
        self.run = run
        self.at = at
        self.new_index: int | None = None
        self.new_points: set[int] = set()

    def _target(self, track: Track) -> int:
        segs = track.segments
        if self.at is None:
            if track.closed:
                raise EditRefused("select the joint to paste at")
            return segs[-1][-1]
        if not Joints(track).is_joint(self.at) or not 0 <= self.at < len(track.points):
            raise EditRefused(f"point {self.at} is not a joint: paste at a joint (yellow or red)")
        return self.at

    def _edit(self, track: Track, log: _Log) -> None:
        run, j = self.run, self._target(track)
        segs = track.segments
        k0, rest = _rest(track, j)
        out_of = k0 < len(segs)  # the track leaves the joint (else: its open end)
        along = _direction_out(track, segs[k0]) if out_of else _direction_in(track, segs[-1])
        heading = _yaw(along, "the track runs straight up or down here: paste at another joint")
        pj = np.array(track.points[j].pos)
        placed = _turn(np.array([p.pos for p in run.points]), heading) + pj
        # Where the rest of the track goes, worked out before any index moves; it rolls on by
        # the run's own roll (a copied corkscrew's turns), as the track after a piece does.
        carried = self._carry(track, j, rest, pj, placed[-1], run.exit[1])
        spin = run.points[-1].roll - run.points[0].roll
        before = next((seg[-2] for seg in segs if seg[-1] == j), None)
        # On a loop a straight or a quadratic whose ends turn by different amounts would bend
        # at its joints: given as moves (to where they are), the handles beside them follow.
        settle = {i for k in rest if track.closed and len(segs[k]) <= 3
                  for i in (segs[k][0], segs[k][-1])} - {j, segs[0][0]}  # fmt: skip
        q, r = j + 1, len(run.points) - 1
        end_index = self._insert(track, log, j, k0, placed)
        shift = lambda i: i + r if i >= q else i  # noqa: E731  (indices after the insert)
        if rest:
            k = k0 + len(run.segments)
            log.set_segment(track, k, [end_index, *track.segments[k][1:]])
        for i, (pos, share) in carried.items():
            log.set_attr(track, shift(i), "pos", pos)
            if spin and share:
                log.set_attr(track, shift(i), "roll", track.points[shift(i)].roll + spin * share)
        lead = {end_index - 1}  # the run's last handle: the rest's first handle follows it
        if before is not None:
            lead.add(shift(before))  # the track's handle into the joint: the run's follows
        log.move(track, {i: track.points[i].pos for i in sorted(map(shift, settle))}, lead)
        self.new_index = end_index
        self.new_points = {j, *range(q, q + r)}

    def _insert(self, track: Track, log: _Log, j: int, k0: int, placed: np.ndarray) -> int:
        """The run's points right after joint j (driving order) at `placed`, its rolls starting
        from the joint's, and its segments before segment k0. Returns its end point's index."""
        run, q = self.run, j + 1
        roll = track.points[j].roll - run.points[0].roll
        for m, p in enumerate(run.points[1:]):
            point = p.copy()
            point.pos = (float(placed[m + 1][0]), float(placed[m + 1][1]), float(placed[m + 1][2]))
            point.roll = p.roll + roll
            log.add_point(track, q + m, point)
        local = lambda i: j if i == 0 else q + i - 1  # noqa: E731
        for t, (seg, surface) in enumerate(zip(run.segments, run.surfaces, strict=True)):
            log.add_segment(track, k0 + t, [local(i) for i in seg], surface)
        return local(len(run.points) - 1)

    def _carry(self, track: Track, j: int, rest: list[int], pj: np.ndarray, end: np.ndarray,
               turn: float) -> dict[int, tuple[tuple[float, float, float], float]]:  # fmt: skip
        """Where the rest of the track's points go, and the share of the run's motion each
        makes: all of it (turned about the joint and moved to the run's end) on an open track.
        On a loop, which must still close at the start line, a share from all at the run's end
        to none at the start line, by its joint's distance along the rest (the same share of
        the turn and of the move); a joint and its handles share it, so they stay in line."""
        segs = track.segments
        fixed = {j, segs[0][0]} if track.closed else {j}  # a loop's start line stays put
        moving = sorted({i for k in rest for i in segs[k]} - fixed)
        if not moving:
            return {}
        old = np.array([track.points[i].pos for i in moving])
        go = np.ones(len(moving))
        if track.closed:
            stay = _loop_weights(track, rest)
            go -= np.array([stay[i] for i in moving])
        new = np.array([_turn((p - pj)[None], turn * g)[0] + pj + (end - pj) * g
                        for p, g in zip(old, go, strict=True)])  # fmt: skip
        return {i: ((float(p[0]), float(p[1]), float(p[2])), float(g))
                for i, p, g in zip(moving, new, go, strict=True)}  # fmt: skip


def _loop_weights(track: Track, rest: list[int]) -> dict[int, float]:
    """How much each point of the rest of a loop stays where it was: 0 at the joint the run
    pasted at, 1 at the start line, by distance along the joints in between. Handles take
    their joint's weight; the inner points of a long segment go between its ends' weights."""
    segs = track.segments
    joints = [segs[rest[0]][0]] + [segs[k][-1] for k in rest]
    pos = np.array([track.points[i].pos for i in joints])
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))))
    s = s / s[-1] if s[-1] > 0.0 else np.zeros_like(s)
    out: dict[int, float] = {}
    for n, k in enumerate(rest):
        seg, wa, wb = segs[k], float(s[n]), float(s[n + 1])
        m = len(seg) - 1
        for t, i in enumerate(seg):
            if t == 0 or (t == 1 and m > 2):
                w = wa
            elif t == m or (t == m - 1 and m > 2):
                w = wb
            elif m == 2:
                w = 0.5 * (wa + wb)  # the handle of both ends
            else:
                w = wa + (wb - wa) * (t - 1) / (m - 2)
            out[i] = w
    return out


def paste_command(run: Run | None, at: int | None) -> PasteRun:
    if run is None:
        raise EditRefused("nothing copied yet: select a run of segments and press Ctrl+C")
    return PasteRun(run, at)


class DuplicateRun(PasteRun):
    """The selected run copied and pasted at its own end: it repeats there."""

    text = "Duplicate"

    def __init__(self, track: Track, chosen: set[int]) -> None:
        try:
            run = copy_run(track, set(chosen))
        except EditRefused as err:
            super().__init__(Run((), (), ()), None)
            self._why = str(err)
            return
        ks = selected_run(track, set(chosen))
        super().__init__(run, track.segments[ks[-1]][-1])
        self._why = None

    def _edit(self, track: Track, log: _Log) -> None:
        if self._why:
            raise EditRefused(self._why)
        super()._edit(track, log)
