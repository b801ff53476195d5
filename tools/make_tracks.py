"""Designs the seven shipped tracks and writes them to tracks/*.trk.

    PYTHONPATH=. python tools/make_tracks.py [--check] [--out DIR]

Each track is laid out like a road engineer would: a chain of *pieces* (straights, circular
arcs, a loop) driven by a turtle in the plan (x, z), with a height profile (each piece ends at
a given height and grade: cubic Hermite in the plan arc length, so grades join smoothly) and a
roll profile (every banked arc is banked into its turn, with a smooth ramp on its first and last
sub-segment; a corkscrew straight adds ±360°), a curl profile (a piece may curl the road into a
half-pipe or a tube, eased over the piece) and a surface per piece. Every piece is cut into cubic
Bezier segments
whose handles come from the exact derivatives of that description, so each joint's two handles
lie on the joint's tangent line: G1 by construction, and the curves follow the design to a few
millimetres. Coordinates are rounded to 0.1 mm, so a rerun writes the same bytes.

Positive turn angles turn right (heading ψ increases from +x towards +z), and positive roll
banks a right-hand turn (docs/track-format.md): a left-hand turn gets negative roll.

`--check` only builds the tracks and prints the numbers; it writes nothing.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gforce.physics.trackline import sample_curls
from gforce.track.build import TrackGeometry
from gforce.track.model import Track, TrackPoint
from gforce.track.trackfile import dumps_track, save_track
from gforce.track.verify import check_track

ROOT = Path(__file__).resolve().parent.parent
DECK = 0.6  # road surface to the deck's underside (game/track/sweep.py)
WALL_T = 0.6  # wall thickness, outside the drivable width
DECIMALS = 4  # 0.1 mm: tidy files, byte-identical reruns, G1 far inside its 0.5°


# --- the pieces -------------------------------------------------------------------------------
@dataclass
class Piece:
    kind: str  # "straight", "arc" or "loop"
    length: float  # station length: plan arc length (loop: radius · 2π)
    turn: float = 0.0  # arc: degrees, positive = right
    radius: float = 0.0
    bank: float = 0.0  # arc: degrees, applied into the turn
    dy: float = 0.0  # height change over the piece
    grade_end: float = 0.0  # dy/ds at the end (the start takes the previous piece's)
    roll_add: float = 0.0  # straight: a corkscrew, degrees added over the piece
    shift: float = 0.0  # loop: sideways shift to the right over the loop
    ramp: float = 30.0  # arc: length of the bank ramp at each end
    curl_end: float | None = None  # degrees of curl at the end, eased over the piece (None: kept)
    surface: str = "asphalt"
    max_seg: float = 100.0  # longest segment
    max_deg: float = 60.0  # most turning in one segment
    # filled in by the layout
    s0: float = 0.0
    x0: float = 0.0
    z0: float = 0.0
    y0: float = 0.0
    g0: float = 0.0
    heading: float = 0.0  # radians at the start
    base_roll: float = 0.0  # roll before this piece's own bank (corkscrews move it)
    curl0: float = 0.0  # curl at the start


def straight(length, dy=0.0, grade_end=0.0, roll_add=0.0, max_seg=100.0, curl_end=None,
             surface="asphalt") -> Piece:  # fmt: skip
    return Piece("straight", float(length), dy=dy, grade_end=grade_end, roll_add=roll_add,
                 max_seg=max_seg, curl_end=curl_end, surface=surface)  # fmt: skip


def arc(turn, radius, bank=0.0, dy=0.0, grade_end=0.0, ramp=30.0, surface="asphalt") -> Piece:
    length = radius * math.radians(abs(turn))
    return Piece("arc", length, turn=float(turn), radius=float(radius), bank=float(bank),
                 dy=dy, grade_end=grade_end, ramp=ramp, surface=surface)  # fmt: skip


def loop(radius, shift) -> Piece:
    return Piece("loop", 2.0 * math.pi * radius, radius=float(radius), shift=float(shift))


def _hermite(y0, m0, y1, m1, t):
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * y1
            + (t3 - t2) * m1)  # fmt: skip


class Design:
    """A chain of pieces → a G1 Track of cubic segments."""

    def __init__(self, name, pieces, closed, width, checkpoints=(), heading_deg=0.0):
        self.name, self.pieces, self.closed, self.width = name, pieces, closed, float(width)
        self.checkpoint_fractions = checkpoints
        x = z = y = g = s = roll = curl = 0.0
        psi = math.radians(heading_deg)
        for p in pieces:
            p.s0, p.x0, p.z0, p.y0, p.g0, p.heading, p.base_roll = s, x, z, y, g, psi, roll
            p.curl0 = curl
            curl = p.curl_end if p.curl_end is not None else curl
            end = self.local(p, np.array([p.length]))[0]
            x, y, z = (float(v) for v in end)
            g = p.grade_end
            s += p.length
            psi += math.radians(p.turn)
            roll += p.roll_add
        self.length = s
        self.end = (x, y, z, g, psi, roll)
        self.breaks = self._roll_breaks()
        if closed and (self.roll(0.0) != self.roll(s) or self.roll(0.0)[1] != 0.0):
            raise ValueError(f"{name}: the roll at the seam must be level and unbanked")
        if closed and curl != 0.0:
            raise ValueError(f"{name}: the road must be flat across at the seam")
        if closed:
            gap = math.dist((x, y, z), (0.0, 0.0, 0.0))
            turn = math.degrees(psi - math.radians(heading_deg)) % 360.0
            turn = min(turn, 360.0 - turn)
            if gap > 1e-6 or abs(g) > 1e-12 or abs(roll) > 1e-9 or turn > 1e-6:
                raise ValueError(f"{name}: does not close (gap {gap:.6f} m, turn {turn:.3f}°, "
                                 f"grade {g}, roll {roll})")  # fmt: skip

    # geometry of one piece at local stations sig (m,) → (m, 3)
    def local(self, p: Piece, sig: np.ndarray) -> np.ndarray:
        sig = np.asarray(sig, dtype=float)
        v = np.zeros_like(sig)
        if p.kind == "straight":
            f, lat = sig, np.zeros_like(sig)
        elif p.kind == "arc":
            a = sig / p.radius
            side = math.copysign(1.0, p.turn)
            f, lat = p.radius * np.sin(a), side * p.radius * (1.0 - np.cos(a))
        elif p.kind == "loop":
            phi = sig / p.radius
            f = p.radius * np.sin(phi)
            lat = p.shift * (phi - np.sin(phi)) / (2.0 * math.pi)
            v = p.radius * (1.0 - np.cos(phi))
        else:
            raise ValueError(p.kind)
        c, s = math.cos(p.heading), math.sin(p.heading)
        y1 = p.y0 + p.dy
        height = _hermite(p.y0, p.g0 * p.length, y1, p.grade_end * p.length, sig / p.length)
        return np.stack((p.x0 + f * c - lat * s, height + v, p.z0 + f * s + lat * c), axis=1)

    def _roll_breaks(self) -> list[tuple[float, float]]:
        """(station, roll) knots; roll eases (smoothstep) from one knot to the next."""
        knots: list[tuple[float, float]] = []
        for p in self.pieces:
            s0, s1 = p.s0, p.s0 + p.length
            if p.kind == "arc" and p.bank:
                b = p.base_roll + math.copysign(p.bank, p.turn)
                r = self._ramp(p)
                knots += [(s0 + r, b), (s1 - r, b)]
            else:
                knots += [(s0, p.base_roll), (s1, p.base_roll + p.roll_add)]
        out: list[tuple[float, float]] = []
        for s, r in knots:
            if out and abs(out[-1][0] - s) < 1e-9:
                if abs(out[-1][1] - r) > 1e-9:
                    raise ValueError(f"{self.name}: roll jumps at station {s:.1f}")
                continue
            out.append((s, r))
        return out

    @staticmethod
    def _ramp(p: Piece) -> float:
        if p.kind == "arc" and p.bank:
            return min(p.ramp, p.length / 3.0)
        return 0.0

    def roll(self, s: float) -> tuple[float, float]:
        """Roll (degrees) and its rate (degrees per station metre) at station s."""
        ks = self.breaks
        if s <= ks[0][0]:
            return ks[0][1], 0.0
        for (sa, ra), (sb, rb) in zip(ks, ks[1:], strict=False):
            if s <= sb + 1e-9:
                t = min(1.0, max(0.0, (s - sa) / (sb - sa)))
                return ra + (rb - ra) * t * t * (3 - 2 * t), (rb - ra) * 6 * t * (1 - t) / (sb - sa)
        return ks[-1][1], 0.0

    def curl(self, p: Piece, sig: float) -> tuple[float, float]:
        """Curl (degrees) and its rate (degrees per station metre) at local station sig of p:
        eased (smoothstep) from the previous piece's curl to its own curl_end."""
        c1 = p.curl_end if p.curl_end is not None else p.curl0
        t = min(1.0, max(0.0, sig / p.length))
        return (p.curl0 + (c1 - p.curl0) * t * t * (3 - 2 * t),
                (c1 - p.curl0) * 6 * t * (1 - t) / p.length)  # fmt: skip

    def stations(self, p: Piece) -> list[float]:
        """Local stations of the joints in piece p (0 and its length included)."""
        if p.kind == "loop":  # quarter points: slopes 0° / 90°, never near 45°
            return [p.length * k / 4.0 for k in range(5)]
        r = self._ramp(p)
        body0, body1 = r, p.length - r
        deg = abs(p.turn) * (body1 - body0) / p.length
        n = max(1, math.ceil(deg / p.max_deg - 1e-9), math.ceil((body1 - body0) / p.max_seg - 1e-9))
        body = [body0 + (body1 - body0) * k / n for k in range(n + 1)]
        return ([0.0] if r else []) + body + ([p.length] if r else [])

    def track(self) -> Track:
        points: list[TrackPoint] = []
        segments: list[list[int]] = []
        surfaces: list[str] = []
        joint_s: list[float] = []

        def add(pos, roll, curl=0.0) -> int:
            pos = tuple(_tidy(v) for v in pos)
            curl = _tidy(min(360.0, max(0.0, curl)))
            points.append(TrackPoint(pos, _tidy(roll), self.width, curl=curl))
            return len(points) - 1

        h = 1e-3
        prev = None
        last_piece = len(self.pieces) - 1
        for pi, p in enumerate(self.pieces):
            st = self.stations(p)
            for sub in range(len(st) - 1):
                a, b = st[sub], st[sub + 1]
                d = b - a
                pa, pb = self.local(p, np.array([a, b]))
                da, db = (self.local(p, np.array([a + h, b + h]))
                          - self.local(p, np.array([a - h, b - h]))) / (2 * h)  # fmt: skip
                ra, rra = self.roll(p.s0 + a)
                rb, rrb = self.roll(p.s0 + b)
                ca, rca = self.curl(p, a)
                cb, rcb = self.curl(p, b)
                if prev is None:
                    prev = add(pa, ra, ca)
                    joint_s.append(p.s0 + a)
                # handles a third of the way, lengthened on curves the way a cubic best
                # follows a circular arc (4/3·tan(θ/4) of the radius): exact on straights
                cos_t = np.dot(da, db) / (np.linalg.norm(da) * np.linalg.norm(db))
                theta = math.acos(min(1.0, max(-1.0, float(cos_t))))
                stretch = 4.0 * math.tan(theta / 4.0) / theta if theta > 1e-9 else 1.0
                h1 = add(pa + stretch * da * d / 3.0, ra + rra * d / 3.0, ca + rca * d / 3.0)
                h2 = add(pb - stretch * db * d / 3.0, rb - rrb * d / 3.0, cb - rcb * d / 3.0)
                closing = self.closed and pi == last_piece and sub == len(st) - 2
                end = 0 if closing else add(pb, rb, cb)
                segments.append([prev, h1, h2, end])
                surfaces.append(p.surface)
                if not closing:
                    joint_s.append(p.s0 + b)
                prev = end
        checkpoints = []
        interior = joint_s[1:] if self.closed else joint_s[1:-1]
        for frac in self.checkpoint_fractions:
            s = frac * self.length
            j = 1 + int(np.argmin([abs(v - s) for v in interior]))
            if j not in checkpoints:
                checkpoints.append(j)
        # joint j (in driving order) is the first point of segment j
        cp_points = sorted((segments[j][0] for j in checkpoints), key=lambda i: _order(segments, i))
        if all(name == "asphalt" for name in surfaces):
            surfaces = []  # as the version-1 tracks always were
        return Track(points, segments, self.closed, self.name, cp_points, surfaces=surfaces)


def _order(segments, point) -> int:
    for k, seg in enumerate(segments):
        if seg[0] == point:
            return k
    return len(segments)


def _tidy(v: float) -> float:
    r = round(float(v), DECIMALS)
    return 0.0 if r == 0 else r  # no "-0.0" in the files


# --- the five tracks --------------------------------------------------------------------------
def default_circuit() -> Design:
    """A figure eight: the second diagonal is a 14 m hill whose crest bridges the first.

    Diagonals cross at the origin at ±30° from x; each lobe is arc–straight–arc, symmetric
    about the x axis, so the layout closes exactly: the lobe straight is D − √3·R long.
    """
    d, a = 270.0, 30.0
    ra, rb = 85.0, 75.0
    la = d - math.sqrt(3.0) * ra
    lb = d - math.sqrt(3.0) * rb
    crest = 14.0
    pieces = [
        straight(0.5 * d + d),  # start/finish, flat; passes under the bridge at 135 m
        arc(-(90 + a), ra, bank=18),  # lobe A: two left-handers
        straight(la),
        arc(-(90 + a), ra, bank=18),
        straight(50.0),  # the hill: up 14 m over 220 m, crest over the crossing
        straight(d - 50.0, dy=crest, max_seg=80.0),
        straight(d - 50.0, dy=-crest, max_seg=80.0),
        straight(50.0),
        arc(90 + a, rb, bank=22),  # lobe B: two right-handers, a little tighter
        straight(lb),
        arc(90 + a, rb, bank=22),
        straight(0.5 * d),
    ]
    return Design("Default Circuit", pieces, True, 14.0, checkpoints=(0.27, 0.52, 0.78),
                  heading_deg=a)  # fmt: skip


def loop_track() -> Design:
    """A long straight with a loop, a sweeping S on the back straight, banked hairpins."""
    radius, shift = 20.0, 26.0
    r1, gap = 100.0, 60.0
    r2 = r1 - shift / 2.0  # the second hairpin takes back the loop's sideways shift
    pieces = [
        straight(150.0),  # start/finish
        loop(radius, shift),
        straight(250.0),
        arc(-90, r1, bank=18),
        straight(gap),
        arc(-90, r1, bank=18),
        straight(100.0),
        arc(30, 150.0, bank=10),
        arc(-30, 150.0, bank=10),
        arc(-30, 150.0, bank=10),
        arc(30, 150.0, bank=10),
        straight(100.0),
        arc(-90, r2, bank=20),
        straight(gap),
        arc(-90, r2, bank=20),
        straight(100.0),  # the main straight again, 250 m up to the loop
    ]
    # the back straight + S must come back exactly the 500 m the main straight went
    s_advance = 4 * 150.0 * math.sin(math.radians(30))
    pieces[6].length = pieces[11].length = (500.0 - s_advance) / 2.0
    return Design("Loop", pieces, True, 12.0, checkpoints=(0.2, 0.45, 0.75))


def spiral_track() -> Design:
    """An approach straight, 3¼ turns of a right-hand helix (R 60 m, 13 m a storey), an exit."""
    radius, pitch = 60.0, 13.0
    grade = pitch / (2 * math.pi * radius)
    ease = radius * math.pi / 2  # a quarter turn to ease in and out of the grade
    helix = 3 * 2 * math.pi * radius - ease  # 3¼ turns in all
    pieces = [
        straight(150.0),
        arc(90, radius, dy=grade * ease / 2, grade_end=grade),
        arc(math.degrees((helix) / radius), radius, dy=grade * helix, grade_end=grade),
        arc(90, radius, dy=grade * ease / 2, grade_end=0.0),
        straight(150.0),
    ]
    return Design("Spiral", pieces, False, 14.0, checkpoints=(0.25, 0.5, 0.75))


def corkscrew_track() -> Design:
    """An oval: a +360° corkscrew on the main straight, a −360° one on the back straight."""
    r, run, screw = 100.0, 140.0, 130.0
    pieces = [
        straight(80.0),  # start/finish
        straight(screw, roll_add=360.0),  # rolls to the right
        straight(run),
        arc(-90, r, bank=20),
        straight(60.0),
        arc(-90, r, bank=20),
        straight(run),
        straight(screw, roll_add=-360.0),  # and back to the left
        straight(run),
        arc(-90, r, bank=20),
        straight(60.0),
        arc(-90, r, bank=20),
        straight(run - 80.0),
    ]
    return Design("Corkscrew", pieces, True, 13.0, checkpoints=(0.25, 0.5, 0.75))


def sprint_track() -> Design:
    """Point to point: an S, a long climb to a banked right-hander on the top, a descent, an S."""
    pieces = [
        straight(120.0),
        arc(50, 110.0, bank=15),
        arc(-50, 110.0, bank=15),
        straight(80.0),
        straight(300.0, dy=18.0),
        arc(90, 90.0, bank=20),
        straight(300.0, dy=-18.0),
        arc(-70, 80.0, bank=20),
        arc(70, 80.0, bank=20),
        straight(150.0),
    ]
    return Design("Sprint", pieces, False, 13.0, checkpoints=(0.2, 0.4, 0.6, 0.8))


def pipe_track() -> Design:
    """An oval whose main straight curls the road up into a half-pipe, closes it into a tube
    that makes a full roll, and opens it out again; a corkscrew on the back straight rolls back."""
    r, side = 90.0, 630.0
    pieces = [
        straight(60.0),  # start/finish, a flat road
        straight(70.0, curl_end=180.0),  # curling up into a half-pipe
        straight(80.0),
        straight(70.0, curl_end=360.0),  # closing into a tube
        straight(180.0, roll_add=360.0),  # a full roll inside the tube
        straight(70.0, curl_end=0.0),  # opening out onto the road again
        straight(side - 590.0),
        arc(180, r, bank=15),
        straight(250.0),
        straight(130.0, roll_add=-360.0),  # the corkscrew that rolls back
        straight(side - 380.0),
        arc(180, r, bank=15),
        straight(60.0),  # the rest of the main straight, up to the line
    ]
    return Design("Pipe", pieces, True, 14.0, checkpoints=(0.25, 0.5, 0.75))


def surfaces_track() -> Design:
    """A rounded rectangle of asphalt, a dirt corner and straight, an ice straight and corner,
    and two boost pads."""
    r = 100.0
    pieces = [
        straight(120.0),  # start/finish
        straight(30.0, surface="boost"),
        straight(110.0),
        arc(90, r, bank=8, surface="dirt"),
        straight(150.0, surface="dirt"),
        arc(90, r, bank=12),
        straight(80.0),
        straight(140.0, surface="ice"),
        straight(80.0),
        arc(90, r, surface="ice"),
        straight(30.0, surface="boost"),
        straight(120.0),
        arc(90, r, bank=12),
        straight(40.0),  # up to the line
    ]
    return Design("Surfaces", pieces, True, 13.0, checkpoints=(0.25, 0.5, 0.75))


TRACKS = {
    "default.trk": default_circuit,
    "loop.trk": loop_track,
    "spiral.trk": spiral_track,
    "corkscrew.trk": corkscrew_track,
    "sprint.trk": sprint_track,
    "pipe.trk": pipe_track,
    "surfaces.trk": surfaces_track,
}


# --- measuring ----------------------------------------------------------------------------------
def curvature(cl, vertical=False):
    """Per interval: lateral (in the road plane) and total curvature, 1/m.

    vertical=True gives the signed curvature towards U instead of the total: negative over a
    crest (the road falls away from the car), positive in a dip or a loop.
    """
    n = len(cl.s)
    idx = np.arange(n)
    nxt = (idx + 1) % n if cl.closed else idx[1:]
    idx = idx[: len(nxt)]
    ds = np.linalg.norm(cl.position[nxt] - cl.position[idx], axis=1)
    dt = (cl.tangent[nxt] - cl.tangent[idx]) / ds[:, None]
    right = cl.right[idx] + cl.right[nxt]
    right /= np.linalg.norm(right, axis=1)[:, None]
    if vertical:
        up = cl.up[idx] + cl.up[nxt]
        up /= np.linalg.norm(up, axis=1)[:, None]
        return np.abs(np.einsum("ij,ij->i", dt, right)), np.einsum("ij,ij->i", dt, up)
    return np.abs(np.einsum("ij,ij->i", dt, right)), np.linalg.norm(dt, axis=1)


def overlaps(cl, min_ds: float = 30.0):
    """Pairs of samples on different parts of the track whose roads overlap in plan.

    Returns (i, j) arrays: plan distance below the half widths plus walls, and along the
    track much further apart than in space (so not neighbours on one curve).
    """
    p = cl.position
    plan = p[:, [0, 2]]
    d2 = ((plan[:, None, :] - plan[None, :, :]) ** 2).sum(axis=2)
    reach = (cl.width[:, None] + cl.width[None, :]) / 2 + 2 * WALL_T
    ds = np.abs(cl.s[:, None] - cl.s[None, :])
    if cl.closed:
        ds = np.minimum(ds, cl.length - ds)
    dist = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=2))
    mask = (d2 < reach**2) & (ds > 2 * dist + min_ds)
    i, j = np.nonzero(np.triu(mask, 1))
    return i, j


def measure(geom: TrackGeometry) -> dict:
    cl = geom.centerline()
    lat, tot = curvature(cl)
    out = {
        "length": geom.length,
        "segments": len(geom.track.segments),
        "samples": len(cl.s),
        "min_lateral_radius": 1.0 / max(lat.max(), 1e-12),
        "min_radius": 1.0 / max(tot.max(), 1e-12),
        "min_crest_radius": 1.0 / max(-curvature(cl, vertical=True)[1].min(), 1e-12),
        "max_abs_roll": float(np.abs(cl.roll).max()),
        "roll_span": float(cl.roll.max() - cl.roll.min()),
        "height_range": float(np.ptp(cl.position[:, 1])),
        "max_slope_deg": float(np.degrees(np.arcsin(np.abs(cl.tangent[:, 1]).max()))),
        "min_segment": float(min(g.samples.length for g in geom.segments)),
    }
    i, j = overlaps(cl)
    if len(i):
        lo = np.where(cl.position[i, 1] < cl.position[j, 1], i, j)
        hi = np.where(cl.position[i, 1] < cl.position[j, 1], j, i)
        gap = cl.position[hi, 1] - cl.position[lo, 1]
        under = cl.position[hi, 1] - DECK * cl.up[hi, 1] - cl.position[lo, 1]
        out["crossing_gap"] = float(gap.min())  # road to road
        out["crossing_clearance"] = float(under.min())  # lower road to upper underside
        out["crossing_slope_deg"] = float(
            np.degrees(np.arcsin(np.abs(cl.tangent[np.concatenate((lo, hi)), 1]).max()))
        )
    return out


def features(name: str, geom: TrackGeometry) -> list[str]:
    """The feature each track is for, as printable lines; raises AssertionError if missing."""
    cl = geom.centerline()
    m = measure(geom)
    lines = []
    if name == "default.trk":
        assert geom.closed and m["length"] >= 1500
        assert m.get("crossing_clearance", 0) >= 9.0, m
        lines.append(f"bridge: clearance {m['crossing_clearance']:.2f} m under the deck "
                     f"(road to road {m['crossing_gap']:.2f} m), slope there "
                     f"{m['crossing_slope_deg']:.1f}°")  # fmt: skip
        start_slope = abs(cl.tangent[0, 1])
        assert start_slope < 1e-6 and abs(cl.roll[0]) < 1e-9
        lines.append("start: flat, straight, roll 0")
    elif name == "loop.trk":
        top = int(np.argmax(cl.position[:, 1]))
        after = top + int(np.argmax(cl.position[top:, 1] < 0.01))
        assert cl.up[top, 1] <= -0.99 and cl.up[after, 1] >= 0.99
        ground = cl.position[:, 1] < 0.5
        lines.append(f"loop: top at {cl.position[top, 1]:.1f} m with U·y {cl.up[top, 1]:.4f}; "
                     f"back on the ground at {cl.s[after]:.0f} m with U·y {cl.up[after, 1]:.4f}; "
                     f"lowest U·y on the ground {cl.up[ground, 1].min():.3f}")  # fmt: skip
    elif name == "spiral.trk":
        plan_t = cl.tangent[:, [0, 2]]
        ang = np.arctan2(plan_t[:, 1], plan_t[:, 0])
        turns = np.abs(np.unwrap(ang)[-1] - ang[0]) / (2 * np.pi)
        ry = float(np.abs(cl.right[:, 1]).max())
        assert turns >= 3 and ry < 0.01 and m["crossing_gap"] >= 9.0
        lines.append(f"spiral: {turns:.2f} turns, storey gap {m['crossing_gap']:.2f} m, "
                     f"max |R·y| {ry:.2e}")  # fmt: skip
    elif name == "corkscrew.trk":
        assert m["roll_span"] >= 359.9
        rate = np.abs(np.diff(cl.roll)) / np.diff(cl.s)
        lines.append(f"corkscrew: roll span {m['roll_span']:.1f}° (min {cl.roll.min():.1f}, "
                     f"max {cl.roll.max():.1f}), fastest roll {rate.max():.2f}°/m")  # fmt: skip
    elif name == "sprint.trk":
        assert not geom.closed
        lines.append(f"sprint: open, {m['length']:.0f} m, climbs {m['height_range']:.1f} m")
    elif name == "pipe.trk":
        curl = np.degrees(sample_curls(geom))
        tube = curl >= 359.9
        roll_in_tube = float(np.ptp(cl.roll[tube])) if tube.any() else 0.0
        assert geom.closed and (np.abs(curl - 180.0) < 0.1).any() and roll_in_tube >= 359.9
        lines.append(f"pipe: half-pipe {np.sum(np.abs(curl - 180.0) < 0.1)} samples, tube "
                     f"{tube.sum()} samples with a {roll_in_tube:.0f}° roll inside")  # fmt: skip
    elif name == "surfaces.trk":
        used = set(geom.track.surface_list())
        assert {"asphalt", "dirt", "ice", "boost"} <= used, used
        lines.append(f"surfaces: {', '.join(sorted(used))}")
    return lines


def checkpoint_s(geom: TrackGeometry) -> list[float]:
    """Distance from the start of every checkpoint gate."""
    starts = {seg[0]: k for k, seg in enumerate(geom.track.segments)}
    return [geom.segments[starts[i]].s_start for i in geom.track.checkpoints]


def build(name: str) -> tuple[Track, TrackGeometry]:
    track = TRACKS[name]().track()
    return track, TrackGeometry(track)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "tracks"), help="folder for the .trk files")
    ap.add_argument("--check", action="store_true", help="build and report, write nothing")
    args = ap.parse_args(argv)
    out = Path(args.out)
    failed = False
    header = (f"{'track':15} {'length':>8} {'segs':>5} {'samples':>7} {'min R lat':>9} "
              f"{'min R 3D':>8} {'crest R':>7} {'max|roll|':>9} {'height':>6} {'min seg':>7} "
              f"{'checkpoints (m)'}")  # fmt: skip
    print(header)
    notes = []
    for name in TRACKS:
        track, geom = build(name)
        problems = check_track(geom)
        m = measure(geom)
        print(f"{name:15} {m['length']:8.1f} {m['segments']:5d} {m['samples']:7d} "
              f"{m['min_lateral_radius']:9.1f} {m['min_radius']:8.1f} "
              f"{min(m['min_crest_radius'], 1e5):7.0f} {m['max_abs_roll']:9.1f} "
              f"{m['height_range']:6.1f} {m['min_segment']:7.1f} "
              f"{' '.join(f'{v:.0f}' for v in checkpoint_s(geom))}")  # fmt: skip
        if m.get("crossing_gap", 99.0) < 9.0:
            problems.append(f"a part passes {m['crossing_gap']:.1f} m over another (need 9)")
        try:
            notes += [f"  {name}: {line}" for line in features(name, geom)]
        except AssertionError as e:
            notes.append(f"  {name}: FEATURE MISSING {e}")
            failed = True
        for p in problems:
            notes.append(f"  {name}: PROBLEM {p}")
            failed = True
        if not args.check and not problems:
            notes.append(f"  {name}: {write(track, out / name)}")
    print("\n".join(notes))
    return 1 if failed else 0


def write(track: Track, path: Path) -> str:
    """save_track, unless the file already holds exactly these bytes (then no .bak either)."""
    data = dumps_track(track).encode("utf-8")
    if path.exists() and path.read_bytes() == data:
        return "unchanged"
    bak = path.with_name(path.name + ".bak")
    had_bak = bak.exists()
    save_track(track, path)
    if not had_bak and bak.exists():  # a regenerated file needs no backup of the old design
        os.unlink(bak)
    return f"written to {path}"


if __name__ == "__main__":
    sys.exit(main())
