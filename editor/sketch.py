"""Sketching: a stroke drawn on the ground becomes smooth cubic Bezier segments. Pure numpy.

How a stroke is fitted:

1. It is resampled at an even spacing along its length (mouse events come unevenly, and a
   burst of them in one place is jitter, not shape) and lightly smoothed.
2. Corners are where the direction turns by more than `CORNER_DEG` between the stretch just
   before a point and the stretch just after it (each about a road width long); of corners
   closer than that, the sharpest is kept.
3. The track format needs G1 at every joint, so a drawn corner cannot stay a corner: it becomes
   a circular arc of `corner_radius(width)` (1.6 × the half width plus the wall) tangent to
   the two straight legs either side of it, one cubic per 90° of turn. That is tight, but legal
   by a margin: the inner edge of the road still moves forward (no fold) and the road turns by
   far less than 30°/m. A corner too sharp for its legs to hold such an arc is refused.
   Where the stroke leaves a fixed end (extending a track) or arrives at one (closing onto its
   start) more than `JOIN_DEG` askew, the same arc turns from the end onto the stroke.
4. Each stretch between corners is fitted by Schneider's algorithm ("An algorithm for
   automatically fitting digitized curves", Graphics Gems, 1990): least squares for the two
   handle lengths with chord-length parameters, a few Newton steps that move the parameters to
   the nearest points, and a split at the worst point (with the stroke's direction there as the
   shared tangent, so the split is G1) until every sample is within the tolerance. A cubic that
   would turn tighter than the road allows is split too, so a shaky hand gives wide curves.

The fit is made in the plane of the stroke; heights then follow a smooth profile between the
heights and slopes of fixed ends (a sketch on its own stays flat).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CORNER_DEG = 55.0  # a turn sharper than this within about a road width is a corner
WALL_MARGIN = 0.6  # metres beyond the road's edge that the cross-section reaches (the wall)
CORNER_RADIUS_FACTOR = 1.6  # corner arcs: this many times the tightest radius that cannot fold
LEGAL_RADIUS_FACTOR = 1.15  # fitted curves: at least this many times that radius
NEWTON_STEPS = 6
JOIN_DEG = 30.0  # a stroke leaving a fixed end more askew than this starts with an arc
HANDLE_RANGE = (0.2, 0.8)  # handle lengths, as fractions of the chord
MAX_ARC_DEG = 100.0  # one cubic turns at most this far (beyond, it is no longer near a circle)
MAX_SEGMENTS = 400


class SketchError(ValueError):
    """A stroke that cannot become track; the message is one line for the status bar."""


@dataclass(frozen=True)
class End:
    """A fixed end of the fit: the track there, and its direction of travel (unit)."""

    point: np.ndarray
    direction: np.ndarray


def fold_radius(width: float) -> float:
    """The radius below which the inner edge of a road this wide moves backwards (folds)."""
    return 0.5 * width + WALL_MARGIN


def corner_radius(width: float) -> float:
    return CORNER_RADIUS_FACTOR * fold_radius(width)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


# --- preparing the stroke ---------------------------------------------------------------------
def resample(points: np.ndarray, spacing: float, closed: bool = False) -> np.ndarray:
    """The polyline through `points` at even steps of about `spacing` (closed: back to the
    first point, which is not repeated)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9
    p = p[keep]
    if closed:
        p = np.vstack((p, p[:1]))
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))))
    if s[-1] <= 0.0:
        return p[:1]
    n = max(int(math.ceil(s[-1] / spacing)), 1)
    t = np.linspace(0.0, s[-1], n + 1)
    out = np.column_stack([np.interp(t, s, p[:, c]) for c in range(3)])
    return out[:-1] if closed else out


def smooth(p: np.ndarray, sigma: float, closed: bool = False) -> np.ndarray:
    """Gaussian smoothing along the polyline, sigma in samples. Open ends stay put: the
    polyline is mirrored through each end, so a straight line stays straight to its end."""
    if sigma <= 0.0 or len(p) < 3:
        return p.copy()
    r = min(int(math.ceil(3 * sigma)), len(p) - 1)
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    if closed:
        padded = np.vstack((p[-r:], p, p[:r]))
    else:
        padded = np.vstack((2 * p[0] - p[r:0:-1], p, 2 * p[-1] - p[-2 : -r - 2 : -1]))
    out = np.column_stack([np.convolve(padded[:, c], k, mode="valid") for c in range(3)])
    if not closed:
        out[0], out[-1] = p[0], p[-1]
    return out


def turning(p: np.ndarray, m: int, closed: bool = False) -> np.ndarray:
    """Degrees between the chord from m samples back and the chord m samples ahead, at every
    sample (0 within m of an open end)."""
    if closed:
        back, ahead = p - np.roll(p, m, axis=0), np.roll(p, -m, axis=0) - p
    else:
        back, ahead = np.zeros_like(p), np.zeros_like(p)
        if len(p) > 2 * m:
            back[m:-m], ahead[m:-m] = p[m:-m] - p[:-2 * m], p[2 * m:] - p[m:-m]
    cos = np.einsum("ij,ij->i", _unit(back), _unit(ahead))
    ang = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    ang[np.linalg.norm(back, axis=1) * np.linalg.norm(ahead, axis=1) < 1e-12] = 0.0
    return ang


def find_corners(p: np.ndarray, m: int, closed: bool = False) -> list[int]:
    """Sample indices of the corners, in order: sharpest first, none within 2m of another."""
    ang = turning(p, m, closed)
    taken: list[int] = []
    n = len(p)
    for i in np.argsort(-ang, kind="stable"):
        if ang[i] <= CORNER_DEG:
            break
        gaps = [abs(int(i) - j) for j in taken]
        if closed:
            gaps = [min(g, n - g) for g in gaps]
        if all(g > 2 * m for g in gaps):
            taken.append(int(i))
    return sorted(taken)


def _line_direction(p: np.ndarray) -> np.ndarray:
    """Principal direction of points, oriented from the first towards the last."""
    centred = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    d = vt[0]
    return d if np.dot(p[-1] - p[0], d) >= 0 else -d


# --- Schneider's least-squares cubic fit ------------------------------------------------------
def _bernstein(u: np.ndarray) -> np.ndarray:
    v = 1.0 - u
    return np.column_stack((v**3, 3 * u * v * v, 3 * u * u * v, u**3))


def bezier(ctrl: np.ndarray, u: np.ndarray) -> np.ndarray:
    return _bernstein(u) @ ctrl


def _derivatives(ctrl: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    d1 = 3 * np.diff(ctrl, axis=0)
    d2 = 2 * np.diff(d1, axis=0)
    v = (1.0 - u)[:, None]
    uu = u[:, None]
    q1 = v * v * d1[0] + 2 * v * uu * d1[1] + uu * uu * d1[2]
    q2 = v * d2[0] + uu * d2[1]
    return q1, q2


def _chord_params(d: np.ndarray) -> np.ndarray:
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(d, axis=0), axis=1))))
    return s / s[-1] if s[-1] > 0 else np.linspace(0.0, 1.0, len(d))


def _handles(d: np.ndarray, u: np.ndarray, t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    """The cubic from d[0] leaving along t1 to d[-1] arriving along t2 whose handle lengths
    fit the samples best (least squares); Wu and Barsky's third of the chord when the system
    is singular or gives handles that would loop."""
    p0, p3 = d[0], d[-1]
    b = _bernstein(u)
    a1, a2 = b[:, 1:2] * t1, -b[:, 2:3] * t2
    rest = d - np.outer(b[:, 0] + b[:, 1], p0) - np.outer(b[:, 2] + b[:, 3], p3)
    c = np.array([[np.sum(a1 * a1), np.sum(a1 * a2)], [np.sum(a1 * a2), np.sum(a2 * a2)]])
    x = np.array([np.sum(a1 * rest), np.sum(a2 * rest)])
    chord = float(np.linalg.norm(p3 - p0))
    alpha = np.full(2, chord / 3.0)
    det = c[0, 0] * c[1, 1] - c[0, 1] ** 2
    if abs(det) > 1e-12 * max(c[0, 0] * c[1, 1], 1e-300):
        solved = np.linalg.solve(c, x)
        if np.all(solved > 0.0):
            # Circular arcs up to 180° and S-bends have handles of 1/3 to 2/3 of the chord; a
            # much shorter one kinks the curve at its end, a longer one makes it loop.
            alpha = np.clip(solved, HANDLE_RANGE[0] * chord, HANDLE_RANGE[1] * chord)
    return np.array([p0, p0 + alpha[0] * t1, p3 - alpha[1] * t2, p3])


def _errors(ctrl: np.ndarray, d: np.ndarray, u: np.ndarray) -> np.ndarray:
    return np.linalg.norm(bezier(ctrl, u) - d, axis=1)


def _newton(ctrl: np.ndarray, d: np.ndarray, u: np.ndarray) -> np.ndarray:
    """One Newton step per sample towards the parameter of its nearest point on the curve."""
    q = bezier(ctrl, u) - d
    q1, q2 = _derivatives(ctrl, u)
    num = np.einsum("ij,ij->i", q, q1)
    den = np.einsum("ij,ij->i", q1, q1) + np.einsum("ij,ij->i", q, q2)
    step = np.where(np.abs(den) > 1e-12, num / np.where(den == 0, 1.0, den), 0.0)
    out = np.clip(u - step, 0.0, 1.0)
    out[0], out[-1] = 0.0, 1.0
    return np.maximum.accumulate(out)  # keep the samples in order along the curve


def max_curvature(ctrl: np.ndarray, n: int = 48) -> float:
    """The largest curvature (1/m) of the cubic in the ground plane."""
    q1, q2 = _derivatives(ctrl, np.linspace(0.0, 1.0, n))
    cross = q1[:, 2] * q2[:, 0] - q1[:, 0] * q2[:, 2]
    speed = np.maximum(np.hypot(q1[:, 0], q1[:, 2]), 1e-9)
    return float(np.max(np.abs(cross) / speed**3))


def total_turn_deg(ctrl: np.ndarray, n: int = 32) -> float:
    """How far the cubic's direction turns along it, in degrees (both ways added up)."""
    q1, _ = _derivatives(ctrl, np.linspace(0.0, 1.0, n))
    heading = np.unwrap(np.arctan2(q1[:, 2], q1[:, 0]))
    return float(np.degrees(np.sum(np.abs(np.diff(heading)))))


def fit_cubics(d: np.ndarray, t1: np.ndarray, t2: np.ndarray, tolerance: float,
               max_curv: float, spread: int = 2) -> list[np.ndarray]:  # fmt: skip
    """Cubics through d[0] and d[-1] with tangents t1 and t2 there (directions of travel),
    within `tolerance` of every sample, G1 where they meet; `spread`: samples either side
    of a split that give its tangent."""
    u = _chord_params(d)
    ctrl = _handles(d, u, t1, t2)
    err = _errors(ctrl, d, u)
    for _ in range(NEWTON_STEPS):
        if err.max() <= tolerance or err.max() > 8 * tolerance:
            break
        u = _newton(ctrl, d, u)
        ctrl = _handles(d, u, t1, t2)
        err = _errors(ctrl, d, u)
    good = (err.max() <= tolerance and max_curvature(ctrl) <= max_curv
            and total_turn_deg(ctrl) <= MAX_ARC_DEG)  # fmt: skip
    shortest = 2 * spread  # samples: no cubic shorter than this (it would follow the jitter)
    if good or len(d) <= 2 * shortest:
        return [ctrl]
    worst = np.argmax(err) if err.max() > tolerance else len(d) // 2
    split = int(np.clip(worst, shortest, len(d) - 1 - shortest))
    k = min(spread, split, len(d) - 1 - split)
    tc = _unit(d[split + k] - d[split - k])
    return (fit_cubics(d[: split + 1], t1, tc, tolerance, max_curv, spread)
            + fit_cubics(d[split:], tc, t2, tolerance, max_curv, spread))  # fmt: skip


# --- corners ----------------------------------------------------------------------------------
def arc_cubics(start: np.ndarray, direction: np.ndarray, turn_deg: float,
               radius: float) -> list[np.ndarray]:  # fmt: skip
    """A circular arc in the ground plane from `start` leaving along `direction`, turning by
    turn_deg (positive: to the left, seen from above), as cubics of at most 90° each."""
    pieces = max(1, int(math.ceil(abs(turn_deg) / 90.0 - 1e-9)))
    phi = math.radians(turn_deg) / pieces
    handle = 4.0 / 3.0 * math.tan(abs(phi) / 4.0) * radius
    out, p, t = [], np.asarray(start, dtype=np.float64), _unit(np.asarray(direction, float))
    for _ in range(pieces):
        t_end = _rotate_y(t, phi)
        left = _rotate_y(t, math.copysign(math.pi / 2, phi))
        centre = p + left * radius
        q = centre + _rotate_y(p - centre, phi)
        out.append(np.array([p, p + handle * t, q - handle * t_end, q]))
        p, t = q, t_end
    return out


def _rotate_y(v: np.ndarray, angle: float) -> np.ndarray:
    """v turned by `angle` radians about +y (right-handed: +x turns towards -z)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]])


def _signed_turn(a: np.ndarray, b: np.ndarray) -> float:
    """Degrees from direction a to b about +y (the sense _rotate_y turns)."""
    return math.degrees(math.atan2(a[2] * b[0] - a[0] * b[2], a[0] * b[0] + a[2] * b[2]))


@dataclass
class _Corner:
    index: int
    apex: np.ndarray  # where the two legs meet
    d_in: np.ndarray
    d_out: np.ndarray
    turn: float  # signed degrees
    cut: float = 0.0  # distance from the apex to where the arc meets each leg
    radius: float = 0.0


def _leg_direction(p: np.ndarray, lo: int, hi: int) -> np.ndarray:
    return _line_direction(p[max(lo, 0) : max(hi, lo + 2) + 1])


def _intersect(a: np.ndarray, da: np.ndarray, b: np.ndarray, db: np.ndarray) -> np.ndarray | None:
    """Where the ground lines a + s·da and b + t·db meet (x, z), at a's height."""
    m = np.array([[da[0], -db[0]], [da[2], -db[2]]])
    if abs(np.linalg.det(m)) < 1e-6:
        return None
    s, _ = np.linalg.solve(m, np.array([b[0] - a[0], b[2] - a[2]]))
    return a + s * da


# --- the whole stroke -------------------------------------------------------------------------
def fit_stroke(stroke, width: float, tolerance: float, start: End | None = None,
               finish: End | None = None, closed: bool = False) -> np.ndarray:  # fmt: skip
    """Cubic segments (S, 4, 3) for a stroke of ground points, joined G1, in drawing order.

    start: the stroke continues the track from there (the first segment starts on its point,
    along its direction). finish: the stroke ends on that point arriving along its direction
    (closing onto the track's start). closed: the stroke is a loop by itself; its last segment
    ends on its first point with the same tangent. Raises SketchError.
    """
    raw = np.asarray(stroke, dtype=np.float64).reshape(-1, 3)
    if len(raw) < 2:
        raise SketchError("sketch: drag further to draw a path")
    height = float(start.point[1]) if start is not None else float(raw[0, 1])
    raw = raw.copy()
    raw[:, 1] = height
    # The fit is made in the plane of the stroke; the heights of fixed ends (and the slopes
    # they leave or arrive at) come back afterwards, in _lift.
    ends = [(float(e.point[1]), _slope(e.direction)) if e is not None else None
            for e in (start, finish)]  # fmt: skip
    start, finish = (None if e is None else End(_flat(e.point, height), _flat_direction(e))
                     for e in (start, finish))  # fmt: skip
    length = float(np.sum(np.linalg.norm(np.diff(raw, axis=0), axis=1)))
    if length < 2.0 * width:
        raise SketchError(f"sketch: the path is {length:.0f} m long, draw at least "
                          f"{2 * width:.0f} m")  # fmt: skip
    spacing = float(np.clip(length / 1000.0, 0.5, 1.0))  # metres between resampled points
    window = max(width, 8.0)  # metres either side of a point that decide if it is a corner
    m = max(2, int(round(window / spacing)))
    join = corner_radius(width)  # room left to turn from a fixed end towards the stroke
    if start is not None:
        raw = _trim_near(raw, start.point, join, from_start=True)
    if finish is not None:
        raw = _trim_near(raw, finish.point, join, from_start=False)
    if closed:  # the end comes back to the start: what was drawn over it again goes
        raw = _trim_near(raw, raw[0], min(join, 0.25 * length), from_start=False)
    p = resample(raw, spacing, closed)
    p = smooth(p, max(1.0, 2 * spacing) / spacing, closed)
    head: list[np.ndarray] = []  # arcs from a fixed end onto the stroke's line
    tail: list[np.ndarray] = []
    if closed:
        corners = find_corners(p, m, closed)
        p, corners, tangent = _open_loop(p, corners, m)
        t_start = t_end = tangent
        start_pt = finish_pt = first = last = p[0]
        p = np.vstack((p, p[:1]))
    else:
        t_start = t_end = None
        start_pt, finish_pt = p[0], p[-1]
        if start is not None:
            head, p, start_pt, t_start = _join(p, start, join, m)
        if finish is not None:
            back, p, finish_pt, t_end = _join(p[::-1], End(finish.point, -finish.direction),
                                              join, m)  # fmt: skip
            tail, p, t_end = [c[::-1] for c in reversed(back)], p[::-1], -t_end
        first = start.point if start is not None else start_pt
        last = finish.point if finish is not None else finish_pt
        corners = [c + 1 for c in find_corners(p, m, closed)]
        p = np.vstack(([start_pt], p, [finish_pt]))
    sigma = max(1.0, 0.25 * width) / spacing
    segs = head + _fit_chain(p, corners, t_start, t_end, width, tolerance, m, sigma) + tail
    if len(segs) > MAX_SEGMENTS:
        raise SketchError(f"sketch: the path would need {len(segs)} segments "
                          f"(at most {MAX_SEGMENTS}): draw it smoother")  # fmt: skip
    out = np.array(segs)
    out[:, :, 1] = height
    out[0, 0] = first
    out[-1, -1] = last
    return _lift(out, ends[0] or (height, 0.0), ends[1])


def _flat(point: np.ndarray, height: float) -> np.ndarray:
    return np.array([point[0], height, point[2]], dtype=np.float64)


def _flat_direction(end: End) -> np.ndarray:
    d = np.array([end.direction[0], 0.0, end.direction[2]], dtype=np.float64)
    if np.linalg.norm(d) < 0.05:
        x, z = end.point[0], end.point[2]
        raise SketchError(f"sketch: the track at ({x:.0f}, {z:.0f}) runs too steeply to "
                          "sketch on from there")  # fmt: skip
    return _unit(d)


def _slope(direction: np.ndarray) -> float:
    """Rise per metre along the ground."""
    return float(direction[1] / max(math.hypot(direction[0], direction[2]), 1e-9))


def _lift(cubics: np.ndarray, start: tuple[float, float],
          finish: tuple[float, float] | None) -> np.ndarray:  # fmt: skip
    """Heights along the flat fit: a smooth (cubic Hermite) profile over the distance along
    the ground from the start's height and slope to the finish's, or, with no fixed finish,
    levelling off. Each joint's two handles lie on the profile's tangent there, so the joints
    stay G1 in 3D."""
    (y0, k0) = start
    run = np.array([np.sum(np.linalg.norm(np.diff(bezier(c, np.linspace(0, 1, 17))[:, [0, 2]],
                                                  axis=0), axis=1)) for c in cubics])  # fmt: skip
    along = np.concatenate(([0.0], np.cumsum(run)))
    total = max(float(along[-1]), 1e-9)
    y1, k1 = finish if finish is not None else (y0 + 0.5 * k0 * total, 0.0)
    if y0 == y1 and k0 == k1 == 0.0:
        return cubics
    s = along / total  # the last is exactly 1: the finish gets its height exactly
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    y = h00 * y0 + h10 * k0 * total + h01 * y1 + h11 * k1 * total
    dy = ((6 * s**2 - 6 * s) * (y0 - y1) / total + (3 * s**2 - 4 * s + 1) * k0
          + (3 * s**2 - 2 * s) * k1)  # fmt: skip
    out = cubics.copy()
    out[:, 0, 1], out[:, 3, 1] = y[:-1], y[1:]
    reach_out = np.linalg.norm((cubics[:, 1] - cubics[:, 0])[:, [0, 2]], axis=1)
    reach_in = np.linalg.norm((cubics[:, 3] - cubics[:, 2])[:, [0, 2]], axis=1)
    out[:, 1, 1] = y[:-1] + dy[:-1] * reach_out
    out[:, 2, 1] = y[1:] - dy[1:] * reach_in
    return out


def _join(p: np.ndarray, end: End, radius: float,
          m: int) -> tuple[list[np.ndarray], np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Where a stroke leaves a fixed end (the track's end, or its start seen backwards) in
    another direction: an arc of `radius` from the end turns onto the stroke's direction, and
    the stroke's first stretch is bent smoothly onto the line the arc comes out on (the arc
    cannot end on the drawn line: it must start on the end). Returns the arcs, the stroke
    from where they end, that point and the direction there."""
    k = min(len(p) - 1, 2 * m)
    if k < 2:
        return [], p, end.point, end.direction
    leaving = _line_direction(p[: k + 1])
    turn = _signed_turn(end.direction, leaving)
    if abs(turn) <= JOIN_DEG:  # near enough: the fit turns from the end on its own
        return [], p, end.point, end.direction
    arcs = arc_cubics(end.point, end.direction, turn, radius)
    out_of_arc = arcs[-1][3]
    on_line = p[0] + np.dot(out_of_arc - p[0], leaving) * leaving
    offset = out_of_arc - on_line
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))))
    x = np.clip(s / max(4.0 * radius, 3.0 * float(np.linalg.norm(offset))), 0.0, 1.0)
    bent = p + offset * (1.0 - x * x * (3.0 - 2.0 * x))[:, None]  # smoothstep back to the stroke
    ahead = np.flatnonzero((bent - out_of_arc) @ leaving > 1e-6)
    bent = bent[ahead[0]:] if len(ahead) else bent[-1:]
    return arcs, bent, out_of_arc, leaving


def _trim_near(p: np.ndarray, point: np.ndarray, radius: float, from_start: bool) -> np.ndarray:
    """Drop the stroke's samples within `radius` of a fixed end at its start (or finish), so
    the curve has room to turn from that end's direction towards the stroke."""
    near = np.hypot(p[:, 0] - point[0], p[:, 2] - point[2]) < radius
    if from_start:
        far = np.flatnonzero(~near)
        return p[far[0]:] if len(far) else p[-1:]
    far = np.flatnonzero(~near)
    return p[: far[-1] + 1] if len(far) else p[:1]


def _open_loop(p: np.ndarray, corners: list[int],
               m: int) -> tuple[np.ndarray, list[int], np.ndarray]:  # fmt: skip
    """A closed stroke cut open where the track will start: halfway between the two corners
    furthest apart (the middle of the longest side), or where drawing began."""
    n = len(p)
    cut = 0
    if corners:
        gaps = [((corners[(j + 1) % len(corners)] - c) % n or n, c) for j, c in enumerate(corners)]
        gap, c = max(gaps)
        cut = (c + gap // 2) % n
    p = np.roll(p, -cut, axis=0)
    corners = sorted((c - cut) % n for c in corners)
    k = max(1, m // 2)
    tangent = _unit(p[k % n] - p[-k % n])
    return p, corners, tangent


def _fit_chain(p: np.ndarray, corners: list[int], t_start, t_end, width: float,
               tolerance: float, m: int, sigma: float) -> list[np.ndarray]:  # fmt: skip
    """Fillets at the corners and least-squares cubics along the stretches between them."""
    fold = fold_radius(width)
    max_curv = 1.0 / (LEGAL_RADIUS_FACTOR * fold)
    found = _measure_corners(p, corners, m)
    # The stretches are fitted to a smoother copy: jitter shorter than a quarter of the road
    # width is not shape (the corners, found and measured on p, are cut out of it anyway).
    fine = smooth(p, sigma, closed=False)
    _size_fillets(p, found, width, fold)
    anchors = [(0, p[0], t_start)]  # (sample where a stretch starts, its point, its tangent)
    stretches = []
    fillets = []
    for c in found:
        t1 = c.apex - c.cut * c.d_in
        t2 = c.apex + c.cut * c.d_out
        i1 = _last_before(p, c.index, c.apex, c.cut)
        i2 = _first_after(p, c.index, c.apex, c.cut)
        stretches.append((anchors[-1], (i1, t1, c.d_in)))
        fillets.append(arc_cubics(t1, c.d_in, c.turn, c.radius))
        anchors.append((i2, t2, c.d_out))
    stretches.append((anchors[-1], (len(p) - 1, p[-1], t_end)))
    out: list[np.ndarray] = []
    for j, ((a, pa, ta), (b, pb, tb)) in enumerate(stretches):
        inner = fine[a + 1 : b] if b > a + 1 else p[:0]
        d = np.vstack(([pa], inner, [pb]))
        if len(inner) == 0 and np.linalg.norm(pb - pa) < 1e-6:
            raise SketchError("sketch: two corners are too close together: draw the side "
                              "between them longer")  # fmt: skip
        k = max(1, min(m // 2, (len(d) - 1) // 2))
        ta = _unit(d[k] - d[0]) if ta is None else ta
        tb = _unit(d[-1] - d[-1 - k]) if tb is None else tb
        out += fit_cubics(d, ta, tb, tolerance, max_curv, spread=max(1, m // 2))
        if j < len(fillets):
            out += fillets[j]
    return out


def _measure_corners(p: np.ndarray, corners: list[int], m: int) -> list[_Corner]:
    """Each corner's two legs (straight lines fitted to the samples either side, clear of the
    rounding the smoothing gave the corner) and where they meet."""
    out = []
    n = len(p)
    bounds = [0] + corners + [n - 1]
    for j, i in enumerate(corners):
        prev, nxt = bounds[j], bounds[j + 2]
        q = max(1, m // 4)
        lo = max(prev + (i - prev) // 2, i - 2 * m)
        hi = min(nxt - (nxt - i) // 2, i + 2 * m)
        d_in = _leg_direction(p, lo, i - q)
        d_out = _leg_direction(p, i + q, hi)
        a = p[lo : i - q + 1].mean(axis=0)
        b = p[i + q : hi + 1].mean(axis=0)
        apex = _intersect(a, d_in, b, d_out)
        turn = _signed_turn(d_in, d_out)
        if apex is None or np.linalg.norm(apex - p[i]) > 2 * np.linalg.norm(p[i] - p[lo]):
            apex = p[i].copy()
        apex[1] = p[i, 1]
        out.append(_Corner(i, apex, d_in, d_out, turn))
    return out


def _size_fillets(p: np.ndarray, found: list[_Corner], width: float, fold: float) -> None:
    """The corner arc's radius and how far along each leg it starts: corner_radius, less
    where the legs are too short to hold it (but never tighter than legal)."""
    ends = [p[0]] + [c.apex for c in found] + [p[-1]]
    for j, c in enumerate(found):
        half = math.tan(math.radians(min(abs(c.turn), 179.0)) / 2.0)
        # A leg shared with another corner holds a little under half of each arc's run-in;
        # a leg to an end of the stretch (an open end, or the seam of a loop) most of it.
        before = (0.45 if j > 0 else 0.85) * np.linalg.norm(c.apex - ends[j])
        after = (0.45 if j < len(found) - 1 else 0.85) * np.linalg.norm(ends[j + 2] - c.apex)
        room = min(before, after)
        radius = min(corner_radius(width), room / max(half, 1e-9))
        if radius < LEGAL_RADIUS_FACTOR * fold:
            x, z = c.apex[0], c.apex[2]
            raise SketchError(f"sketch: the corner at ({x:.0f}, {z:.0f}) is too sharp for a "
                              f"{width:g} m road: draw it wider or its sides longer")  # fmt: skip
        c.radius = radius
        c.cut = radius * half


def _last_before(p: np.ndarray, i: int, apex: np.ndarray, cut: float) -> int:
    """The last sample up to corner i that is at least `cut` from its apex."""
    far = np.flatnonzero(np.linalg.norm(p[: i + 1] - apex, axis=1) >= cut)
    return int(far[-1]) if len(far) else 0


def _first_after(p: np.ndarray, i: int, apex: np.ndarray, cut: float) -> int:
    """The first sample from corner i on that is at least `cut` from its apex."""
    far = np.flatnonzero(np.linalg.norm(p[i:] - apex, axis=1) >= cut)
    return i + int(far[0]) if len(far) else len(p) - 1
