"""The G1 rules the editor keeps at every edit (docs/track-format.md, joints).

At a joint the point before it, the joint and the point after it stay collinear, the joint
between them. When points move, `resolve_moves` works out where every other point has to go:

- a moved joint carries its curve handles by the same offset (the joint's shape travels along);
- a moved handle turns the opposite handle across the joint, keeping that handle's length;
- an order-2 (straight) side fixes the direction at its joint: a handle against it can only
  slide along the straight's line, on the far side of the joint;
- a joint between two straights slides onto the line between their other ends, so two straights
  in a row stay collinear.

At each joint the side that changed leads and the other follows; when both changed, the one
set last leads (what the user placed always leads). Each adjustment can change the direction at
a further joint (the middle point of an order-3 segment is the handle of both its ends), so
joints are fixed from a work queue. A point may be adjusted a few times (MAX_ADJUST), which
bounds the work; a joint that still bends once nothing around it may move is a conflict,
reported as `Unsmooth`.
"""

from __future__ import annotations

import math
from collections import defaultdict, deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gforce.track.model import G1_TOLERANCE_DEG, Track

Pos = tuple[float, float, float]

# A joint bending less than this is collinear up to rounding: leave it alone.
EXACT_DEG = 1e-7
# A joint nothing may straighten is still accepted up to this bend (inside the file tolerance,
# with room for the rounding of later edits).
ACCEPT_DEG = G1_TOLERANCE_DEG / 2
# A handle projected behind its joint stays this far in front of it (metres).
MIN_HANDLE = 0.1
# How often one point may be adjusted in one edit: a later adjustment nearby can undo an
# earlier one (a chain of order-3 segments is rigid), and this bounds the back and forth.
MAX_ADJUST = 4
# A joint slid between its two neighbours keeps at least this fraction of the gap to each.
_MIN_SLIDE = 0.01


class Unsmooth(ValueError):
    """An edit after which a joint could not be kept smooth (one-line message)."""


@dataclass(frozen=True)
class Side:
    """One side of a joint: the point next to it and whether that side is a straight."""

    handle: int
    straight: bool  # order 2: the handle is the straight's other joint
    outward: tuple[int, ...]  # the segment's points from the joint on, the handle first


class Joints:
    """Who is next to whom: the sides of every joint and the joints each point is a handle of."""

    def __init__(self, track: Track) -> None:
        self.before: dict[int, Side] = {}  # joint -> side of the segment arriving there
        self.after: dict[int, Side] = {}  # joint -> side of the segment leaving there
        self.handle_of: dict[int, list[int]] = defaultdict(list)
        for seg in track.segments:
            straight = len(seg) == 2
            self.after[seg[0]] = Side(seg[1], straight, tuple(seg[1:]))
            self.before[seg[-1]] = Side(seg[-2], straight, tuple(seg[-2::-1]))
            self.handle_of[seg[1]].append(seg[0])
            self.handle_of[seg[-2]].append(seg[-1])

    def is_joint(self, i: int) -> bool:
        return i in self.before or i in self.after

    def sides(self, j: int) -> list[Side]:
        return [s for s in (self.before.get(j), self.after.get(j)) if s is not None]

    def around(self, i: int) -> list[int]:
        """The joints whose smoothness depends on where point i is."""
        own = [i] if self.is_joint(i) else []
        return own + self.handle_of.get(i, [])


def bend_deg(incoming: Sequence[float], outgoing: Sequence[float]) -> float:
    """Angle between the direction into a joint and the direction out of it (plain floats:
    for one pair of 3-vectors this is many times quicker than numpy, and a drag asks often)."""
    ax, ay, az = (float(c) for c in incoming)
    bx, by, bz = (float(c) for c in outgoing)
    sa = max(abs(ax), abs(ay), abs(az)) or 1.0  # scaled first: tiny vectors do not underflow
    sb = max(abs(bx), abs(by), abs(bz)) or 1.0
    ax, ay, az, bx, by, bz = ax / sa, ay / sa, az / sa, bx / sb, by / sb, bz / sb
    cross = math.hypot(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    return math.degrees(math.atan2(cross, ax * bx + ay * by + az * bz))


def unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    if n == 0.0:
        raise Unsmooth("a handle would sit on its joint: no direction left")
    return v / n


def resolve_moves(
    track: Track, moves: Mapping[int, Sequence[float]], lead: Iterable[int] = ()
) -> dict[int, Pos]:
    """Final positions of every point that changes when the points in `moves` go where asked.

    `lead` names points that stay put but whose side of a joint counts as changed (a structural
    edit gave the joint a new handle): the other side follows them. Raises Unsmooth when a joint
    cannot be kept smooth. The track is not modified.
    """
    return _Resolver(track, moves, set(lead)).run()


class _Resolver:
    def __init__(self, track: Track, moves: Mapping[int, Sequence[float]], lead: set[int]):
        self.track = track
        self.joints = Joints(track)
        self.placed = set(moves) | lead  # where the user (or the edit) put them: never turned
        self.explicit = set(moves)
        self.new: dict[int, np.ndarray] = {i: np.array(p, dtype=float) for i, p in moves.items()}
        self.count: dict[int, int] = defaultdict(int)  # adjustments made to each point
        self.stamp: dict[int, int] = {}  # when each point was last adjusted
        self.clock = 0
        self.queue: deque[int] = deque()
        self.queued: set[int] = set()
        # Moved joints take their curve handles along; a handle between two moved joints (order
        # 3) goes by the mean of their offsets.
        offsets: dict[int, list[np.ndarray]] = defaultdict(list)
        for j in sorted(self.explicit):
            for h in self._carried_handles(j):
                offsets[h].append(self.new[j] - self.old(j))
        for h, offs in offsets.items():
            self.new[h] = self.old(h) + sum(offs) / len(offs)
        for p in sorted({j for i in [*self.new, *lead] for j in self.joints.around(i)}):
            self._enqueue(p)

    def old(self, i: int) -> np.ndarray:
        return np.array(self.track.points[i].pos, dtype=float)

    def pos(self, i: int) -> np.ndarray:
        p = self.new.get(i)
        return self.old(i) if p is None else p

    def _enqueue(self, j: int) -> None:
        if j not in self.queued:
            self.queue.append(j)
            self.queued.add(j)

    def _carried_handles(self, j: int) -> list[int]:
        """The handles a moving joint takes along: its curve handles nobody placed."""
        return [
            s.handle for s in self.joints.sides(j) if not s.straight and s.handle not in self.placed
        ]

    def run(self) -> dict[int, Pos]:
        while self.queue:
            j = self.queue.popleft()
            self.queued.discard(j)
            fix = self._fix(j)
            if fix is not None:
                self._adjust(*fix)
        out = {}
        for i, p in self.new.items():
            pos = (float(p[0]), float(p[1]), float(p[2]))
            if pos != tuple(self.track.points[i].pos):
                out[i] = pos
        return out

    def _adjust(self, i: int, p: np.ndarray) -> None:
        offset = p - self.pos(i)
        self.new[i] = p
        self.count[i] += 1
        self.clock += 1
        self.stamp[i] = self.clock
        for h in self._carried_handles(i):  # an adjusted joint carries its handles too
            self.new[h] = self.pos(h) + offset
            for k in self.joints.around(h):
                self._enqueue(k)
        for k in self.joints.around(i):
            self._enqueue(k)

    # --- the rules at one joint -----------------------------------------------------------
    def _arm(self, side: Side, pj: np.ndarray) -> np.ndarray:
        """From the joint to the first point of the side that is not on it: a handle lying on
        its joint carries no direction (validate reads joints the same way)."""
        for i in side.outward:
            v = self.pos(i) - pj
            if v.any():
                return v
        return v

    def _changed(self, side: Side, j: int) -> bool:
        """Did the side's handle move relative to the joint (a carried handle did not)?"""
        h = side.handle
        if h in self.placed and h not in self.explicit:
            return True  # a new handle given by a structural edit
        if h not in self.new and j not in self.new:
            return False
        was = self.old(h) - self.old(j)
        now = self.pos(h) - self.pos(j)
        scale = 1.0 + float(np.abs(self.old(j)).max())
        return float(np.abs(now - was).max()) > 1e-9 * scale

    def _rank(self, side: Side, j: int) -> float:
        """How recently the side's direction was set: placed points lead, then the latest."""
        ends = (side.handle, j) if side.straight else (side.handle,)
        return max(math.inf if i in self.placed else self.stamp.get(i, 0) for i in ends)

    def _can_adjust(self, i: int) -> bool:
        return self.count[i] < MAX_ADJUST

    def _free(self, side: Side) -> bool:
        """May this handle turn about its joint? A curve handle nobody placed."""
        h = side.handle
        return not side.straight and h not in self.placed and self._can_adjust(h)

    def _slidable(self, i: int) -> bool:
        """May this point slide onto a line? A curve handle, or a joint the user moved."""
        return self._can_adjust(i) and (i in self.explicit or not self.joints.is_joint(i))

    def _fix(self, j: int) -> tuple[int, np.ndarray] | None:
        """The one point to move next so that joint j gets smooth, or None if it is."""
        a_side, b_side = self.joints.before.get(j), self.joints.after.get(j)
        if a_side is None or b_side is None:
            return None  # an open end has no opposite handle
        pj = self.pos(j)
        va, vb = self._arm(a_side, pj), self._arm(b_side, pj)
        bend = bend_deg(-va, vb)
        if bend <= EXACT_DEG:
            return None
        ca, cb = self._changed(a_side, j), self._changed(b_side, j)
        if not (ca or cb) and bend <= ACCEPT_DEG:
            return None  # untouched, or carried along whole: its bend is the file's
        # The side that changed leads; if both did, the one set last.
        a_leads = ca if ca != cb else self._rank(a_side, j) >= self._rank(b_side, j)
        sides = [(a_side, va), (b_side, vb)]
        if not a_leads:
            sides.reverse()
        (leader, v_leader), (follower, v_follower) = sides
        # 1. the follower's handle turns to the leader's direction, keeping its length; failing
        #    that the leader's handle turns (if the user did not place it either).
        for side, towards in ((follower, v_leader), (leader, v_follower)):
            length = float(np.linalg.norm(self.pos(side.handle) - pj))
            if self._free(side) and length > 0.0:
                return side.handle, pj - unit(towards) * length
        # 2. a handle against a fixed side slides onto that side's line, beyond the joint.
        for side, other in ((leader, v_follower), (follower, v_leader)):
            if self._slidable(side.handle):
                d = -unit(other)
                along = float(np.dot(self.pos(side.handle) - pj, d))
                return side.handle, pj + d * max(along, MIN_HANDLE)
        # 3. a joint the user moved, with both sides fixed, slides between its neighbours.
        if j in self.explicit and self._can_adjust(j):
            pa, pb = self.pos(a_side.handle), self.pos(b_side.handle)
            ab = pb - pa
            if np.dot(ab, ab) > 0.0:
                t = float(np.dot(pj - pa, ab) / np.dot(ab, ab))
                return j, pa + ab * min(max(t, _MIN_SLIDE), 1.0 - _MIN_SLIDE)
        if bend <= ACCEPT_DEG:
            return None
        raise Unsmooth(f"point {j} would not stay smooth (bends {bend:.1f}°)")
