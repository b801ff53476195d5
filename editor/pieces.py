"""Track pieces: a loop, corkscrew, helix, banked hairpin, jump or S-bend inserted at a joint
as one undoable command, `InsertPiece(kind, at, params, side)`.

How a piece is made
- Each piece is a curve in its own frame: forward (the track's heading at the joint), up (y)
  and right, over stations 0..length, with a roll profile added to the joint's roll. It is cut
  into cubic segments between joint stations; every handle lies on the exact tangent at its
  joint (cubic Hermite), so each joint of the piece is G1 by construction, and the first
  tangent is the track's own direction at the joint.
- The joint's grade carries on through the piece (a piece on a climbing road keeps climbing),
  so the piece leaves with the direction it came in with, turned about y by its own turn
  (a hairpin 180°, a helix 360° per turn, the others none).
- The track after the joint is carried along rigidly by the piece's exit transform: the turn
  about y and the translation from the joint to the piece's end. Turning about y keeps every
  level frame level, so the rest of the track drives exactly as before.
- A circuit must still close at its start line, so there the rest of the loop bends back
  gradually instead (as a paste does): each joint, with its handles, makes a share of the exit
  transform, all of it at the piece and none at the start line. That works for the pieces that
  move the road (a loop, a corkscrew, a jump, an S-bend, a helix of whole turns); one that turns
  the road round (a hairpin, half a helix) is refused on a circuit, as the rest of the loop
  cannot turn back after it: place it before closing the loop. Whatever the rest cannot follow
  without folding or turning too fast, the document refuses, saying where.
- Corkscrew rolls are kept as numbers: the track after a corkscrew carries +360° per turn
  (the same frames). A circuit's rolls must come back to the start's roll, so on a circuit the
  last segment unrolls them (refused when it is too short for that), as closing an open track
  after a corkscrew does: two corkscrews to opposite sides need no unrolling.

The pieces (parameters in metres and degrees; `side` is "right" or "left")
- loop (radius): a vertical circle with roll 0, upside down at its top and out upright, shifted
  sideways by the road's width plus room for its walls so its exit passes beside its entry.
- corkscrew (length, turns): a straight whose road rolls a whole number of turns about its
  centre line towards `side` (eased in and out, so it starts and ends without a jerk).
- helix (radius, turns, climb): a spiral turning towards `side`; `climb` is the height gained
  over the whole helix (negative: down). Turns that pass over each other need room between.
- hairpin (radius, bank): a 180° turn towards `side`, banked `bank` degrees into the turn
  and back out on ramps at its ends.
- jump (gap, height): a kicker that climbs `height` to a 12° lip, a short crest, then a stretch
  `gap` long whose road falls away below the lip's line, and a landing ramp easing back to the
  grade the piece started with. One segment chain cannot have a hole in its road, so the gap is
  a drop under the flight path rather than a hole: the track stays one continuous, valid
  surface (a recovered car never falls through anything). Whether the car flies over the drop
  is the physics' call: today's car is held to the road within a metre below it at any speed,
  so it rides the crest and the drop like a roller coaster; a car that let go of a crest curving
  away faster than gravity can pull it down would fly from the lip and land on the ramp.
- s-bend (length, offset): moves the road `offset` metres towards `side` over `length`, on a
  quintic ease (no kink in the steering at either end); its exit keeps the entry's heading.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from gforce.track.bezier import bernstein
from gforce.track.model import Track, TrackPoint

from .clipboard import _loop_weights
from .commands import (
    Command,
    EditRefused,
    _direction_in,
    _direction_out,
    _lerp,
    _Log,
    _Structural,
)
from .continuity import Joints

SIDES = ("right", "left")
MAX_JOINT_SLOPE_DEG = 20.0  # a piece goes on a road that is close to level
LIP_DEG = 12.0  # the jump's kicker leaves at this angle
CREST_M = 4.0  # the jump's crest, from the lip's climb to the drop
LANDING_TOP = 0.4  # the landing ramp starts at this fraction of the jump's height
MAX_DROP_DEG = 35.0  # steepest drop under a jump
LOOP_ROOM_M = 4.0  # a loop's exit passes this far (plus the width) beside its entry
HELIX_ROOM_M = 4.0  # height between the turns of a helix, above the walls
MAX_GRADE_DEG = 30.0  # steepest climb of a helix, grade at the joint included
MAX_SEGMENT_TURN_DEG = 45.0  # an arc is cut into cubics of at most this much turn
MAX_CIRCUIT_TURN_DEG = 100.0  # a circuit's rest cannot bend back after a piece turning more
UNROLL_DEG_PER_M = 12.0  # a circuit's redrawn last segment unrolls a corkscrew at most this fast
CROSSING_CLEARANCE_M = 4.0  # a road may pass over or under a piece with this much room
OVERLAP_SAMPLES = 16  # per segment, for the test that a piece runs into no other road


@dataclass(frozen=True)
class Param:
    name: str
    default: float
    lo: float
    hi: float
    step: float  # one tap in the piece panel
    unit: str


@dataclass(frozen=True)
class Shape:
    """A piece in its own frame: columns forward, up, right (metres) at stations (metres)."""

    curve: Callable[[np.ndarray], np.ndarray]  # (m,) stations -> (m, 3)
    stations: np.ndarray  # the joints' stations, 0 and the length included
    roll: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]  # degrees added, degrees/m
    turn: float  # radians about y from entry to exit, positive to the right


PARAMS: dict[str, tuple[Param, ...]] = {
    "loop": (Param("radius", 20.0, 8.0, 100.0, 1.0, "m"),),
    "corkscrew": (Param("length", 120.0, 30.0, 600.0, 10.0, "m"),
                  Param("turns", 1.0, 1.0, 4.0, 1.0, "")),
    "helix": (Param("radius", 40.0, 10.0, 300.0, 5.0, "m"),
              Param("turns", 1.0, 0.25, 5.0, 0.25, ""),
              Param("climb", 10.0, -200.0, 200.0, 1.0, "m")),
    "hairpin": (Param("radius", 25.0, 8.0, 300.0, 1.0, "m"),
                Param("bank", 20.0, 0.0, 60.0, 5.0, "°")),
    "jump": (Param("gap", 15.0, 5.0, 80.0, 1.0, "m"),
             Param("height", 3.0, 0.5, 15.0, 0.5, "m")),
    "s-bend": (Param("length", 80.0, 20.0, 600.0, 5.0, "m"),
               Param("offset", 15.0, 1.0, 200.0, 1.0, "m")),
}  # fmt: skip
KINDS = tuple(PARAMS)


def defaults(kind: str) -> dict[str, float]:
    return {p.name: p.default for p in PARAMS[kind]}


# --- profiles -----------------------------------------------------------------------------------
def _smoothstep(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """3u² − 2u³ and its derivative, u clipped to 0..1."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u)


def _smootherstep(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """6u⁵ − 15u⁴ + 10u³ (zero slope and curvature at both ends) and its derivative."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (u * (6.0 * u - 15.0) + 10.0), 30.0 * u * u * (u - 1.0) ** 2


def eased(knots: list[tuple[float, float]]) -> Callable:
    """A profile that eases (smoothstep) from each (station, value) knot to the next."""
    s = np.array([k[0] for k in knots])
    v = np.array([k[1] for k in knots])

    def profile(sig: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sig = np.asarray(sig, dtype=float)
        i = np.clip(np.searchsorted(s, sig, side="right") - 1, 0, len(s) - 2)
        span = s[i + 1] - s[i]
        e, de = _smoothstep((sig - s[i]) / span)
        return v[i] + (v[i + 1] - v[i]) * e, (v[i + 1] - v[i]) * de / span

    return profile


def _flat(sig: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    z = np.zeros_like(np.asarray(sig, dtype=float))
    return z, z


def _hermite(y0: float, m0: float, y1: float, m1: float, span: float, u: np.ndarray):
    """Cubic Hermite height over one stretch: values y, grades m, u in 0..1."""
    u2, u3 = u * u, u * u * u
    return ((2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0 * span
            + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * m1 * span)  # fmt: skip


def _profile(knots: list[tuple[float, float, float]]) -> Callable[[np.ndarray], np.ndarray]:
    """Height through (station, height, grade) knots, cubic Hermite between them."""
    s = np.array([k[0] for k in knots])

    def height(sig: np.ndarray) -> np.ndarray:
        sig = np.asarray(sig, dtype=float)
        i = np.clip(np.searchsorted(s, sig, side="right") - 1, 0, len(s) - 2)
        out = np.empty_like(sig)
        for j in np.unique(i):
            m = i == j
            (s0, y0, g0), (s1, y1, g1) = knots[j], knots[j + 1]
            out[m] = _hermite(y0, g0, y1, g1, s1 - s0, (sig[m] - s0) / (s1 - s0))
        return out

    return height


def _arc_stations(length: float, turn_rad: float, extra=()) -> np.ndarray:
    n = max(1, math.ceil(abs(math.degrees(turn_rad)) / MAX_SEGMENT_TURN_DEG - 1e-9))
    return np.unique(np.concatenate((np.linspace(0.0, length, n + 1), list(extra))))


def _sign(side: str) -> float:
    return 1.0 if side == "right" else -1.0


# --- the shapes (params already checked against their ranges) -----------------------------------
def _loop(p: Mapping[str, float], side: str, width: float, walls: float) -> Shape:
    r = p["radius"]
    shift = _sign(side) * (width + 2.0 * walls + LOOP_ROOM_M)

    def curve(sig):
        phi = sig / r
        return np.stack((r * np.sin(phi), r * (1.0 - np.cos(phi)),
                         shift * (phi - np.sin(phi)) / (2.0 * math.pi)), axis=1)  # fmt: skip

    # quarter points: slopes of 0° and 90°, never near the 45° where frames change method
    return Shape(curve, np.linspace(0.0, 2.0 * math.pi * r, 5), _flat, 0.0)


def _corkscrew(p, side, width, walls) -> Shape:
    length, turns = p["length"], p["turns"]

    def curve(sig):
        z = np.zeros_like(sig)
        return np.stack((sig, z, z), axis=1)

    stations = np.linspace(0.0, length, int(2 * turns) + 1)
    return Shape(curve, stations, eased([(0.0, 0.0), (length, _sign(side) * 360.0 * turns)]), 0.0)


def _arc(radius: float, turn: float, climb: float, length: float):
    def curve(sig):
        a = sig / radius
        e, _ = _smoothstep(sig / length)
        return np.stack((radius * np.sin(a), climb * e,
                         math.copysign(radius, turn) * (1.0 - np.cos(a))), axis=1)  # fmt: skip

    return curve


def _helix(p, side, width, walls) -> Shape:
    r, turns, climb = p["radius"], p["turns"], p["climb"]
    turn = _sign(side) * 2.0 * math.pi * turns
    length = r * abs(turn)
    return Shape(_arc(r, turn, climb, length), _arc_stations(length, turn), _flat, turn)


def _hairpin(p, side, width, walls) -> Shape:
    r, bank = p["radius"], p["bank"]
    turn = _sign(side) * math.pi
    length = r * math.pi
    ramp = min(30.0, length / 3.0)
    b = math.copysign(bank, turn)
    roll = eased([(0.0, 0.0), (ramp, b), (length - ramp, b), (length, 0.0)])
    stations = _arc_stations(length, turn, (ramp, length - ramp))
    return Shape(_arc(r, turn, 0.0, length), stations, roll, turn)


def jump_knots(gap: float, height: float) -> list[tuple[float, float, float]]:
    """(station, height, grade) of the jump: start, lip, crest end, landing top, end."""
    lip = math.tan(math.radians(LIP_DEG))
    kicker = 2.0 * height / lip  # a parabola from level to the lip's grade
    top = LANDING_TOP * height
    drop = ((1.0 - LANDING_TOP) * height + lip * CREST_M / 2.0) / (gap + CREST_M / 2.0)
    crest = height + (lip - drop) * CREST_M / 2.0
    x1, x2 = kicker, kicker + CREST_M
    x3 = x2 + gap
    x4 = x3 + 2.0 * top / drop  # a parabola from the drop's grade back to level
    return [(0.0, 0.0, 0.0), (x1, height, lip), (x2, crest, -drop), (x3, top, -drop),
            (x4, 0.0, 0.0)]  # fmt: skip


def _jump(p, side, width, walls) -> Shape:
    knots = jump_knots(p["gap"], p["height"])
    height = _profile(knots)

    def curve(sig):
        return np.stack((sig, height(sig), np.zeros_like(sig)), axis=1)

    return Shape(curve, np.array([k[0] for k in knots]), _flat, 0.0)


def _s_bend(p, side, width, walls) -> Shape:
    length, offset = p["length"], _sign(side) * p["offset"]

    def curve(sig):
        e, _ = _smootherstep(sig / length)
        return np.stack((sig, np.zeros_like(sig), offset * e), axis=1)

    return Shape(curve, np.linspace(0.0, length, 5), _flat, 0.0)


SHAPES = {"loop": _loop, "corkscrew": _corkscrew, "helix": _helix, "hairpin": _hairpin,
          "jump": _jump, "s-bend": _s_bend}  # fmt: skip


# --- checking what can be checked before building --------------------------------------------
def _fit_problem(kind: str, p: Mapping[str, float], width: float, walls: float,
                 grade: float) -> str | None:  # fmt: skip
    """Why these parameters cannot make a good piece on this road, or None."""
    min_radius = max(8.0, 0.75 * width + 1.0)  # tighter folds the inner edge (or near it)
    if kind in ("hairpin", "helix") and p["radius"] < min_radius:
        return (f"a {kind} on a {width:g} m wide road needs a radius of at least "
                f"{min_radius:g} m, not {p['radius']:g}")  # fmt: skip
    if kind == "corkscrew":
        if p["turns"] != int(p["turns"]):
            return f"a corkscrew rolls whole turns (to come out upright), not {p['turns']:g}"
        need = 30.0 * p["turns"]
        if p["length"] < need:
            return (f"a corkscrew of {p['turns']:g} turns needs at least {need:g} m, "
                    f"not {p['length']:g}")  # fmt: skip
    if kind == "helix":
        turns, climb = p["turns"], abs(p["climb"])
        room = HELIX_ROOM_M + walls
        if turns >= 0.75:  # its last part passes over (or under) the road before it
            u = np.linspace(0.0, max(0.0, 1.0 - 1.0 / turns), 65)
            lap = min(1.0, 1.0 / turns)
            least = climb * float(np.min(_smoothstep(u + lap)[0] - _smoothstep(u)[0]))
            if least < room:
                need = room * climb / least if least > 0 else room * turns
                return (f"a helix of {turns:g} turns needs a climb of at least {need:.0f} m "
                        f"to pass over itself, not {p['climb']:g}")  # fmt: skip
        length = 2.0 * math.pi * p["radius"] * turns
        steep = math.degrees(math.atan(1.5 * climb / length + abs(grade)))
        if steep > MAX_GRADE_DEG:
            return (f"that helix climbs at {steep:.0f}° (at most {MAX_GRADE_DEG:g}°): "
                    "more radius or turns, or less climb")  # fmt: skip
    if kind == "jump":
        drop = jump_knots(p["gap"], p["height"])[2][2]
        if math.degrees(math.atan(-drop)) > MAX_DROP_DEG:
            return (f"a jump {p['height']:g} m high needs a longer gap than "
                    f"{p['gap']:g} m")  # fmt: skip
    if kind == "s-bend":
        length, offset = p["length"], p["offset"]
        if offset > 0.37 * length:
            return (f"an S-bend {length:.0f} m long moves the road at most "
                    f"{0.37 * length:.0f} m aside, not {offset:g}")  # fmt: skip
        radius = length * length / (5.78 * offset)
        if radius < width:
            return (f"that S-bend turns too tightly for a {width:g} m wide road: "
                    "make it longer or its offset smaller")  # fmt: skip
    return None


def _article(kind: str) -> str:
    return "an" if kind == "s-bend" else "a"


def param_problem(kind: object, params: Mapping[str, object], side: object) -> str | None:
    """Why the kind, the parameters or the side cannot be used at all, or None."""
    if kind not in PARAMS:
        return f"there is no piece {kind!r} (one of {', '.join(KINDS)})"
    if side not in SIDES:
        return f'the side of a piece is "right" or "left", not {side!r}'
    known = {p.name: p for p in PARAMS[kind]}
    for name, value in params.items():
        if name not in known:
            return f"{_article(kind)} {kind} has no {name!r} (it has {', '.join(known)})"
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"the {kind}'s {name} must be a number, not {value!r}"
        spec = known[name]
        if not (math.isfinite(value) and spec.lo <= value <= spec.hi):
            unit = f" {spec.unit}" if spec.unit == "m" else spec.unit
            return (f"{_article(kind)} {kind}'s {name} must be {spec.lo:g} to {spec.hi:g}{unit}, "
                    f"not {value:g}")  # fmt: skip
    return None


# --- the frame at the joint and the world coordinates -----------------------------------------
@dataclass(frozen=True)
class JointFrame:
    origin: np.ndarray  # the joint's position
    heading: np.ndarray  # unit, horizontal
    right: np.ndarray  # unit, horizontal, heading × y
    grade: float  # rise per metre along the heading

    def world(self, local: np.ndarray, sig: np.ndarray) -> np.ndarray:
        """Local (forward, up, right) at stations → world positions; the grade carries on."""
        up = local[:, 1] + self.grade * sig
        return (self.origin + local[:, :1] * self.heading + local[:, 2:3] * self.right
                + up[:, None] * np.array([0.0, 1.0, 0.0]))  # fmt: skip

    def turned(self, turn: float) -> tuple[np.ndarray, np.ndarray]:
        """(heading, right) after turning `turn` radians to the right about y."""
        c, s = math.cos(turn), math.sin(turn)
        heading = self.heading * c + self.right * s
        return heading, np.array([-heading[2], 0.0, heading[0]])

    def direction(self, heading: np.ndarray) -> np.ndarray:
        """d(position)/d(station) where the piece runs along `heading` (its ends)."""
        return heading + np.array([0.0, self.grade, 0.0])


def joint_frame(track: Track, j: int) -> JointFrame:
    """The frame a piece at joint j starts from: the direction the track leaves j with (or
    arrives with, at the end of an open track)."""
    leaving = next((s for s in track.segments if s[0] == j), None)
    if leaving is not None:
        d = _direction_out(track, leaving)
    else:
        d = _direction_in(track, next(s for s in track.segments if s[-1] == j))
    flat = math.hypot(d[0], d[2])
    if flat < 1e-9 or math.degrees(math.atan2(abs(d[1]), flat)) > MAX_JOINT_SLOPE_DEG:
        slope = math.degrees(math.atan2(abs(d[1]), flat))
        raise EditRefused(f"point {j} is too steep for a piece (slope {slope:.0f}°, at most "
                          f"{MAX_JOINT_SLOPE_DEG:g}°)")  # fmt: skip
    heading = np.array([d[0] / flat, 0.0, d[2] / flat])
    right = np.array([-heading[2], 0.0, heading[0]])
    return JointFrame(np.array(track.points[j].pos, dtype=float), heading, right, d[1] / flat)


@dataclass(frozen=True)
class Knot:
    pos: np.ndarray
    deriv: np.ndarray  # d(position)/d(station)
    roll: float  # degrees added to the joint's roll
    rate: float  # degrees per station metre


def piece_knots(shape: Shape, frame: JointFrame) -> list[Knot]:
    """The joints of the piece in world coordinates, with exact end tangents (the track's
    direction at the joint, and that turned by the piece's turn)."""
    sig = shape.stations
    h = 1e-4
    pos = frame.world(shape.curve(sig), sig)
    deriv = (frame.world(shape.curve(sig + h), sig + h)
             - frame.world(shape.curve(sig - h), sig - h)) / (2.0 * h)  # fmt: skip
    deriv[0] = frame.direction(frame.heading)
    deriv[-1] = frame.direction(frame.turned(shape.turn)[0])
    roll, rate = shape.roll(sig)
    return [Knot(pos[i], deriv[i], float(roll[i]), float(rate[i])) for i in range(len(sig))]


def cubic_controls(a: Knot, b: Knot, span: float) -> tuple[np.ndarray, np.ndarray]:
    """The two handles between knots `span` stations apart, on their tangent lines, lengthened
    on curves the way a cubic best follows a circular arc (4/3·tan(θ/4) of the radius)."""
    cos_t = np.dot(a.deriv, b.deriv) / (np.linalg.norm(a.deriv) * np.linalg.norm(b.deriv))
    theta = math.acos(min(1.0, max(-1.0, float(cos_t))))
    stretch = 4.0 * math.tan(theta / 4.0) / theta if theta > 1e-9 else 1.0
    return a.pos + stretch * a.deriv * span / 3.0, b.pos - stretch * b.deriv * span / 3.0


def _as_pos(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


# --- the command ---------------------------------------------------------------------------------
class InsertPiece(_Structural):
    """Inserts a piece at joint `at` (a point index; negative counts from the end); the track
    after the joint continues from the piece's end. `params` may leave out any parameter (its
    default is used). `new_index` is the piece's end joint once applied.

    `replaces`: a piece shown for preview, which this one takes the place of in one step: its
    do() takes that piece back first, and the undo stack merges the two (same merge_id)."""

    def __init__(self, kind: str, at: int, params: Mapping[str, float] | None = None,
                 side: str = "right", merge_id: object = None,
                 replaces: InsertPiece | None = None) -> None:  # fmt: skip
        super().__init__()
        self.kind, self.at, self.side = kind, at, side
        self.params = dict(params or {})
        self.merge_id = merge_id
        self.replaces = replaces
        self._previous: _Log | None = None  # the replaced piece's log, taken back by do()
        self.new_index: int | None = None
        self.text = f"Insert {kind}"

    # --- do / undo with a replaced preview ---------------------------------------------------
    def do(self, track: Track) -> None:
        if self._log is None and self.replaces is not None and self.replaces._log is not None:
            self._previous = self.replaces._log
            self._previous.rollback(track)
            try:
                super().do(track)
            except BaseException:
                self._previous.replay(track)
                self._previous = None
                raise
        elif self._previous is not None:  # redo of a replacement kept as its own step
            self._previous.rollback(track)
            super().do(track)
        else:
            super().do(track)

    def undo(self, track: Track) -> None:
        super().undo(track)
        if self._previous is not None:
            self._previous.replay(track)

    def merge(self, other: Command) -> bool:
        """A replacement of this piece (the next preview) becomes this step."""
        if not (isinstance(other, InsertPiece) and self.merge_id is not None
                and other.merge_id == self.merge_id and other._previous is self._log
                and self._log is not None):  # fmt: skip
            return False
        self._log, self._dirty = other._log, other._dirty
        self.kind, self.params, self.side = other.kind, other.params, other.side
        self.new_index, self.text = other.new_index, other.text
        return True

    # --- the edit ----------------------------------------------------------------------------
    def _edit(self, track: Track, log: _Log) -> None:
        problem = param_problem(self.kind, self.params, self.side)
        if problem:
            raise EditRefused(problem)
        j = self._joint(track)
        point = track.points[j]
        params = {**defaults(self.kind), **{k: float(v) for k, v in self.params.items()}}
        walls = max(point.walls)
        frame = joint_frame(track, j)
        problem = _fit_problem(self.kind, params, point.width, walls, frame.grade)
        if problem:
            raise EditRefused(problem)
        shape = SHAPES[self.kind](params, self.side, point.width, walls)
        knots = piece_knots(shape, frame)
        after = next((k for k, s in enumerate(track.segments) if s[0] == j), None)
        first = len(track.segments) if after is None else after  # the piece's first segment
        settle = self._carry(track, log, j, after, frame, knots[-1].pos, shape.turn,
                             knots[-1].roll)  # fmt: skip
        end = self._add_piece(track, log, j, knots, shape.stations, after)
        if track.closed and knots[-1].roll:
            _unroll(track, log, track.segments[-1])
        if settle:  # a circuit's straights and quadratics that bent: their handles follow
            shift = end - j  # the piece's points came in after j
            moved = [i + shift if i > j else i for i in sorted(settle)]
            log.move(track, {i: track.points[i].pos for i in moved}, {end - 1})
        problem = overlap_problem(track, range(first, first + len(knots) - 1), self.kind)
        if problem:
            raise EditRefused(problem)
        self.new_index = end

    def _joint(self, track: Track) -> int:
        at = self.at
        if isinstance(at, bool) or not isinstance(at, int):
            raise EditRefused(f"a piece goes at a point index, not {at!r}")
        n = len(track.points)
        j = at + n if at < 0 else at
        if not 0 <= j < n:
            raise EditRefused(f"there is no point {at}")
        if not Joints(track).is_joint(j):
            raise EditRefused(f"point {j} is not a joint: a piece goes where two segments meet "
                              "(or at an end)")  # fmt: skip
        return j

    @staticmethod
    def _carry(track, log, j, after, frame, end, turn, roll) -> set[int]:
        """The rest of the track follows the piece's exit: turned about y and moved to its
        end. On a circuit, which must still close at the start line, each point makes only
        part of that motion, from all of it at the piece to none at the start line (a joint
        and its handles alike, so they stay in line; see clipboard._loop_weights). Returns
        the joints of a circuit's straights and quadratics, which bend (their handles must
        follow)."""
        if after is None:
            return set()
        segs = track.segments
        rest = list(range(after, len(segs)))
        fixed = {j, segs[0][0]} if track.closed else {j}
        moving = sorted({i for k in rest for i in segs[k]} - fixed)
        if not moving:
            return set()
        net = math.remainder(turn, 2.0 * math.pi)  # whole turns (a helix's) turn nothing
        if track.closed and abs(net) > math.radians(MAX_CIRCUIT_TURN_DEG):
            raise EditRefused(f"on a circuit the rest of the loop cannot turn back after a piece "
                              f"that turns it {abs(math.degrees(net)):.0f}°: place it before "
                              "closing the loop")  # fmt: skip
        go = np.ones(len(moving))
        if track.closed:
            stay = _loop_weights(track, rest)
            go -= np.array([stay[i] for i in moving])
        rel = np.array([track.points[i].pos for i in moving], dtype=float) - frame.origin
        if abs(abs(net) - math.pi) < 1e-9:
            net = math.copysign(math.pi, turn)  # half a turn: the way the piece turned
        theta = net * go
        c, s_ = np.cos(theta), np.sin(theta)  # about y, turning x towards z (to the right)
        turned = np.stack((rel[:, 0] * c - rel[:, 2] * s_, rel[:, 1],
                           rel[:, 0] * s_ + rel[:, 2] * c), axis=1)  # fmt: skip
        moved = frame.origin + (end - frame.origin) * go[:, None] + turned
        for i, p in zip(moving, moved, strict=True):
            log.set_attr(track, i, "pos", _as_pos(p))
        if roll:
            for i in moving:
                log.set_attr(track, i, "roll", track.points[i].roll + roll)
        if not track.closed:
            return set()
        return {i for k in rest if len(segs[k]) <= 3 for i in (segs[k][0], segs[k][-1])} - fixed

    @staticmethod
    def _add_piece(track, log, j, knots, stations, after) -> int:
        """The piece's points after point j, its segments before the one that left j (which
        now leaves the piece's end). Returns the end joint's index."""
        base = track.points[j]

        def point(pos, roll) -> TrackPoint:
            return TrackPoint(_as_pos(pos), base.roll + roll, base.width, curl=base.curl,
                              walls=tuple(base.walls))  # fmt: skip

        q = j + 1
        prev = j
        segments = []
        for a, b, span in zip(knots, knots[1:], np.diff(stations), strict=False):
            h1, h2 = cubic_controls(a, b, float(span))
            third = float(span) / 3.0
            ids = []
            for pos, roll in ((h1, a.roll + a.rate * third), (h2, b.roll - b.rate * third),
                              (b.pos, b.roll)):  # fmt: skip
                log.add_point(track, q, point(pos, roll))
                ids.append(q)
                q += 1
            segments.append([prev, *ids])
            prev = ids[-1]
        end = prev
        k = len(track.segments) if after is None else after
        if after is not None:  # the segment that left j leaves the piece's end
            seg = track.segments[after]
            log.set_segment(track, after, [end, *seg[1:]])
        for m, seg in enumerate(segments):
            log.add_segment(track, k + m, seg)
        return end


def _segment_samples(track: Track, ks: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """(len(ks)*OVERLAP_SAMPLES, 3) positions along segments ks, and the width at each."""
    t = np.linspace(0.0, 1.0, OVERLAP_SAMPLES)
    pos, width = [], []
    for k in ks:
        ctrl = track.segment_controls(k)
        basis = bernstein(len(ctrl) - 1, t)
        pos.append(basis @ ctrl[:, :3])
        width.append(basis @ ctrl[:, 4])
    return np.concatenate(pos), np.concatenate(width)


def overlap_problem(track: Track, piece: range, kind: str) -> str | None:
    """A piece must not run into another part of the road (the rules of a build see only
    each stretch of road by itself): where its centre line comes within the two roads' half
    widths of another segment's, across and with less than CROSSING_CLEARANCE_M between
    them in height, it is refused. The segments either side of the piece join it there."""
    n = len(track.segments)
    beside = {piece.start - 1, piece.stop}
    if track.closed:
        beside = {k % n for k in beside}
    others = [k for k in range(n) if k not in piece and k not in beside]
    if not others:
        return None
    a, wa = _segment_samples(track, list(piece))
    b, wb = _segment_samples(track, others)
    d = a[:, None, :] - b[None, :, :]
    across = np.hypot(d[..., 0], d[..., 2])
    hit = (across < 0.5 * (wa[:, None] + wb[None, :])) & (np.abs(d[..., 1]) < CROSSING_CLEARANCE_M)
    if not hit.any():
        return None
    i, m = np.unravel_index(int(np.argmax(hit)), hit.shape)
    where = ", ".join(f"{c:.0f}" for c in b[m])
    k = others[m // OVERLAP_SAMPLES]
    return (f"the {kind} would run into the road of segment {k} at ({where}): place it "
            "elsewhere, or change its size or side")


def _unroll(track: Track, log: _Log, closing: list[int]) -> None:
    """A circuit's last segment takes the roll from its start's back to the start line's,
    evenly over its points; refused when that would roll the road too fast."""
    pts = track.points
    ra, rb = pts[closing[0]].roll, pts[closing[-1]].roll
    pos = np.array([pts[i].pos for i in closing])
    length = float(np.linalg.norm(np.diff(pos, axis=0), axis=1).sum())
    if abs(ra - rb) > UNROLL_DEG_PER_M * length:
        raise EditRefused(f"a circuit ends with the roll it starts with: its last segment would "
                          f"unroll {abs(ra - rb):.0f}° in {length:.0f} m; add the corkscrew "
                          "before closing the loop, or another one to the other side first")
    m = len(closing) - 1
    for t, i in enumerate(closing[1:-1], start=1):
        log.set_attr(track, i, "roll", _lerp(ra, rb, t / m))
