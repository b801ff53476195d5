"""Hypothesis strategies for random valid tracks: any order 2–16, open or closed, flat or steep,
rolled. G1 holds by construction; curves are wide enough that the geometry promises can hold."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from gforce.track.design import from_hermite, from_parametric
from gforce.track.model import Track, TrackPoint


def elevate(ctrl: np.ndarray, order: int) -> np.ndarray:
    """Degree-elevate a Bezier control polygon to `order` points (the same curve)."""
    while len(ctrl) < order:
        n = len(ctrl)  # new degree is n
        i = np.arange(1, n)[:, None] / n
        inner = i * ctrl[:-1] + (1 - i) * ctrl[1:]
        ctrl = np.vstack((ctrl[:1], inner, ctrl[-1:]))
    return ctrl


def _unit(v):
    return v / np.linalg.norm(v)


def _turn(d, yaw, pitch):
    """Turn direction d by yaw about y, then set its pitch (radians)."""
    h = np.array([d[0], 0.0, d[2]])
    h = _unit(h) if np.linalg.norm(h) > 1e-9 else np.array([1.0, 0.0, 0.0])
    c, s = np.cos(yaw), np.sin(yaw)
    h = np.array([c * h[0] + s * h[2], 0.0, -s * h[0] + c * h[2]])
    return _unit(h * np.cos(pitch) + np.array([0.0, np.sin(pitch), 0.0]))


def _jitter_middle(ctrl, rng, amount):
    """Move the middle third of the interior points (never the handles) a little: points near
    the ends of a high-order polygon are close together, and moving them makes kinks."""
    m = len(ctrl)
    lo, hi = max(2, m // 3), min(m - 2, m - m // 3)
    if hi > lo:
        ctrl[lo:hi] += rng.uniform(-amount, amount, (hi - lo, ctrl.shape[1]))


def _segment_controls(p0, d0, p1, d1, order, rng, jitter):
    """Control points (order, 3) from p0 leaving along d0 to p1 arriving along d1."""
    chord = p1 - p0
    length = np.linalg.norm(chord)
    if order == 2:
        return np.vstack((p0, p1))
    if order == 3:  # the single handle sits where both tangent lines meet
        a = 0.5 * length / max(np.dot(d0, _unit(chord)), 0.2)
        return np.vstack((p0, p0 + a * d0, p1))
    cubic = np.vstack((p0, p0 + d0 * length / 3, p1 - d1 * length / 3, p1))
    ctrl = elevate(cubic, order)
    _jitter_middle(ctrl, rng, jitter * length)
    return ctrl


@st.composite
def open_tracks(draw, steep: bool | None = None):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n_seg = draw(st.integers(1, 6))
    orders = [draw(st.integers(2, 16)) for _ in range(n_seg)]
    steep = draw(st.booleans()) if steep is None else steep
    max_pitch = np.radians(80 if steep else 30)
    p = np.zeros(3)
    d = _turn(np.array([1.0, 0.0, 0.0]), 0.0, rng.uniform(-0.3, 0.3) * max_pitch)
    rolls = [float(rng.uniform(-30, 30))]
    widths = [float(rng.uniform(4, 20))]
    ctrls = []
    for order in orders:
        length = rng.uniform(40, 120)
        if order == 2:
            d1 = d
            p1 = p + length * d
        else:
            d1 = _turn(d, rng.uniform(-0.5, 0.5), rng.uniform(-max_pitch, max_pitch))
            p1 = p + length * _unit(d + d1)
        ctrls.append(_segment_controls(p, d, p1, d1, order, rng, 0.02))
        rolls.append(rolls[-1] + float(rng.uniform(-60, 60)))
        widths.append(float(rng.uniform(4, 20)))
        p, d = p1, d1
    return _assemble(ctrls, rolls, widths, closed=False, rng=rng)


def _assemble(ctrls, rolls, widths, closed, rng) -> Track:
    points: list[TrackPoint] = []
    segments = []
    for k, ctrl in enumerate(ctrls):
        m = len(ctrl)
        seg = [] if k == 0 else [segments[-1][-1]]
        for j in range(0 if k == 0 else 1, m):
            if closed and k == len(ctrls) - 1 and j == m - 1:
                seg.append(0)
                continue
            f = j / (m - 1)
            roll = rolls[k] * (1 - f) + rolls[k + 1] * f
            width = widths[k] * (1 - f) + widths[k + 1] * f
            if 0 < j < m - 1:
                roll += float(rng.uniform(-5, 5))
            points.append(TrackPoint(tuple(float(v) for v in ctrl[j]), roll, width))
            seg.append(len(points) - 1)
        segments.append(seg)
    return Track(points, segments, closed, "random")


@st.composite
def closed_tracks(draw):
    """Random closed circuits: a random smooth loop (possibly hilly), re-cut into random orders."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    radius = rng.uniform(120, 300)
    harm = rng.uniform(-0.15, 0.15, (3, 2))
    height = rng.uniform(0, 25)

    def curve(u):
        a = 2 * np.pi * u
        r = radius * (1 + harm[0, 0] * np.cos(2 * a) + harm[0, 1] * np.sin(3 * a))
        y = height * (np.sin(a + harm[1, 0] * 6) + 0.5 * np.sin(2 * a))
        return np.stack((r * np.cos(a), y, r * np.sin(a)), 1)

    joints = draw(st.integers(3, 10))
    roll_amp = rng.uniform(0, 30)
    base = from_parametric(curve, joints, True, roll=lambda u: roll_amp * np.sin(4 * np.pi * u),
                           width=float(rng.uniform(6, 20)))  # fmt: skip
    orders = [draw(st.integers(4, 16)) for _ in range(joints)]
    return _reorder(base, orders, rng)


@st.composite
def loop_tracks(draw):
    """Closed circuits with a vertical loop (two inversions) and random proportions."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    r = rng.uniform(15, 30)
    shift = rng.uniform(25, 45)
    straight = rng.uniform(80, 150)
    joints_loop = draw(st.integers(5, 8))
    # Loop along +x, shifted sideways in z, then a flat return semicircle-ish path.
    pos, tan = [], []
    for i in range(joints_loop + 1):
        a = 2 * np.pi * i / joints_loop
        # Sideways shift z = shift (a - sin a) / 2π: it leaves and enters along +x.
        pos.append([r * np.sin(a), r * (1 - np.cos(a)), shift * (a - np.sin(a)) / (2 * np.pi)])
        tan.append(np.array([r * np.cos(a), r * np.sin(a), shift * (1 - np.cos(a)) / (2 * np.pi)])
                   * 2 * np.pi / joints_loop)  # fmt: skip
    big = 0.5 * shift + rng.uniform(60, 90)  # the far turn
    small = big - 0.5 * shift  # the near turn closes the gap back to z = 0
    arc = 1.657  # |dP/du| of a cubic quarter circle, per unit radius
    for x, z, t in (
        (straight, shift, (arc * big, 0, 0)),
        (straight + big, shift - big, (0, 0, -arc * big)),
        (straight, shift - 2 * big, (-arc * big, 0, 0)),
        (-straight, shift - 2 * big, (-arc * small, 0, 0)),
        (-straight - small, -small, (0, 0, arc * small)),
        (-straight, 0.0, (arc * small, 0, 0)),
    ):
        pos.append([x, 0.0, z])
        tan.append(np.array(t, dtype=float))
    pos = np.array(pos, dtype=float)
    tangents = [np.asarray(t, dtype=float) for t in tan]
    n = len(pos)
    base = from_hermite(pos, tangents, [0.0] * n, [float(rng.uniform(8, 14))] * n, True, "loop")
    orders = [draw(st.integers(4, 10)) for _ in range(len(base.segments))]
    return _reorder(base, orders, rng, jitter=0.0)


def _reorder(base: Track, orders, rng, jitter: float = 0.01) -> Track:
    """Re-express each cubic of base with a random order (degree elevation + small jitter)."""
    ctrls = []
    for k, order in enumerate(orders):
        cubic = base.segment_controls(k)
        ctrl = elevate(cubic, order)
        if jitter:
            _jitter_middle(ctrl[:, :3], rng, jitter * np.linalg.norm(ctrl[-1, :3] - ctrl[0, :3]))
        ctrls.append(ctrl)
    points: list[TrackPoint] = []
    segments = []
    n = len(ctrls)
    for k, ctrl in enumerate(ctrls):
        seg = [] if k == 0 else [segments[-1][-1]]
        for j in range(0 if k == 0 else 1, len(ctrl)):
            if base.closed and k == n - 1 and j == len(ctrl) - 1:
                seg.append(0)
                continue
            points.append(TrackPoint(tuple(float(v) for v in ctrl[j, :3]), float(ctrl[j, 3]),
                                     float(ctrl[j, 4])))  # fmt: skip
            seg.append(len(points) - 1)
        segments.append(seg)
    return Track(points, segments, base.closed, base.name)


any_tracks = st.one_of(open_tracks(), closed_tracks(), loop_tracks())


def with_cross_sections(track: Track, seed: int) -> Track:
    """A copy of track with random version-2 cross-sections: per point a curl (runs of flat
    road, half-pipe, tube or anything between) and wall heights (0 to 5 m), per segment a
    surface."""
    from gforce.track.model import SURFACES

    rng = np.random.default_rng(seed)
    out = track.copy()
    for p in out.points:
        p.curl = float(rng.choice([0.0, 180.0, 360.0, rng.uniform(0.0, 360.0)]))
        p.walls = (float(rng.choice([0.0, 1.0, rng.uniform(0.0, 5.0)])),
                   float(rng.choice([0.0, 1.0, rng.uniform(0.0, 5.0)])))  # fmt: skip
    out.surfaces = [str(rng.choice(SURFACES)) for _ in out.segments]
    return out
