"""The centre line as a polyline with arc length: frames at any s and a local projection.

The projection searches only a window of arc length around the previous s, so a car on the
lower road of a bridge or at the bottom of a loop is never mistaken for one on the road above.
Lookups by s use `bisect` on plain lists: per call they cost a fraction of numpy's.
"""

from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from gforce.track.build import Centerline, TrackGeometry

BACK = 12.0  # m the projection window reaches behind the previous s ...
AHEAD = 24.0  # ... and ahead of it (a car at 10× top speed moves 6 m per step)


class TrackLine:
    def __init__(self, cl: Centerline):
        self.closed = bool(cl.closed)
        self.length = float(cl.length)
        self.n = len(cl.s)
        ext = (lambda a: np.concatenate((a, a[:1]))) if self.closed else (lambda a: a)
        # Extended arrays: interval i runs from sample i to sample i + 1 (the seam included).
        self.s = np.concatenate((cl.s, [self.length])) if self.closed else cl.s.astype(float)
        self.position = ext(cl.position)
        self.tangent = ext(cl.tangent)
        self.up = ext(cl.up)
        self.right = ext(cl.right)
        self.width = ext(cl.width)
        self.intervals = len(self.s) - 1
        self._s = self.s.tolist()
        self._ds = np.diff(self.s).tolist()
        self._a = self.position[:-1]
        self._ab = np.diff(self.position, axis=0)
        self._ab2 = np.maximum(np.einsum("ij,ij->i", self._ab, self._ab), 1e-18)
        self._windows = self._make_windows()

    # --- arc length ---------------------------------------------------------------------------
    def wrap(self, s: float) -> float:
        """s folded into [0, length) on a closed track, clamped to [0, length] on an open one."""
        if self.closed:
            return s % self.length
        return min(max(s, 0.0), self.length)

    def interval(self, s: float) -> tuple[int, float]:
        """(i, f): s lies between samples i and i + 1 of the extended arrays, at fraction f."""
        s = self.wrap(s)
        i = min(max(bisect_right(self._s, s) - 1, 0), self.intervals - 1)
        f = (s - self._s[i]) / max(self._ds[i], 1e-12)
        return i, min(max(f, 0.0), 1.0)

    def s_at(self, i: int, f: float) -> float:
        return self.wrap(self._s[i] + f * self._ds[i])

    # --- frames -------------------------------------------------------------------------------
    def frame(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
        """(position, tangent, up, right, width) at arc length s, interpolated between samples."""
        i, f = self.interval(s)
        return self.frame_at(i, f)

    def frame_at(self, i: int, f: float):
        g = 1.0 - f
        pos = g * self.position[i] + f * self.position[i + 1]
        t = _unit(g * self.tangent[i] + f * self.tangent[i + 1])
        u = g * self.up[i] + f * self.up[i + 1]
        u = _unit(u - (u @ t) * t)
        r = np.array((t[1] * u[2] - t[2] * u[1], t[2] * u[0] - t[0] * u[2],
                      t[0] * u[1] - t[1] * u[0]))  # fmt: skip
        w = g * float(self.width[i]) + f * float(self.width[i + 1])
        return pos, t, u, r, w

    def up_at(self, i: int, f: float) -> np.ndarray:
        return _unit((1.0 - f) * self.up[i] + f * self.up[i + 1])

    # --- projection ---------------------------------------------------------------------------
    def project(self, p: np.ndarray, s_hint: float,
                beyond_ends: bool = False) -> tuple[float, float]:  # fmt: skip
        """(s, distance) of the point of the centre line nearest p within [s_hint − BACK,
        s_hint + AHEAD]. beyond_ends: on an open track, a point past an end continues the
        end's straight line (s below 0 or above the length), for exact finish times."""
        i, _ = self.interval(s_hint)
        return self._nearest(p, self._windows[i], beyond_ends and not self.closed)

    def project_global(self, p: np.ndarray) -> tuple[float, float]:
        """(s, distance) of the nearest point of the whole centre line."""
        return self._nearest(p, np.arange(self.intervals))

    def _make_windows(self) -> list[np.ndarray]:
        """Per interval, the intervals within the window around it (wrapping on a circuit)."""
        s = self.s
        starts, ends = s[:-1], s[1:]
        lo = np.searchsorted(ends, starts - BACK, side="left")
        hi = np.searchsorted(starts, ends + AHEAD, side="right")
        out = []
        m = self.intervals
        for i in range(m):
            a, b = int(lo[i]), int(hi[i])
            if self.closed:  # reach across the seam: windows in unwrapped indices
                if starts[i] - BACK < 0.0:
                    a = int(np.searchsorted(ends, starts[i] - BACK + self.length)) - m
                if ends[i] + AHEAD > self.length:
                    b = m + int(np.searchsorted(starts, ends[i] + AHEAD - self.length, "right"))
                b = min(b, a + m)
                out.append(np.arange(a, b) % m)
            else:
                out.append(np.arange(a, b))
        return out

    def _nearest(self, p: np.ndarray, idx: np.ndarray,
                 beyond_ends: bool = False) -> tuple[float, float]:  # fmt: skip
        a, ab = self._a[idx], self._ab[idx]
        ap = p - a
        along = np.einsum("ij,ij->i", ap, ab) / self._ab2[idx]
        t = np.minimum(np.maximum(along, 0.0), 1.0)
        d = ap - t[:, None] * ab
        d2 = np.einsum("ij,ij->i", d, d)
        k = int(np.argmin(d2))
        i, tk, dist = int(idx[k]), float(t[k]), math.sqrt(float(d2[k]))
        if beyond_ends:
            raw = float(along[k])
            if i == self.intervals - 1 and raw > 1.0:
                return self.length + (raw - 1.0) * self._ds[i], dist
            if i == 0 and raw < 0.0:
                return raw * self._ds[0], dist
        return self.s_at(i, tk), dist


def _unit(v: np.ndarray) -> np.ndarray:
    n = math.sqrt(float(v @ v))
    return v / n if n > 0.0 else v


def sample_curls(geom: TrackGeometry) -> np.ndarray:
    """(n,) the cross-section's curl in radians at each centre-line sample (in the order of
    geom.centerline(): each joint once), 0 where the road is flat across."""
    n = len(geom.segments)
    parts = []
    for k, g in enumerate(geom.segments):
        sm = g.samples
        end = None if not geom.closed and k == n - 1 else -1
        parts.append(np.zeros(len(sm.s))[:end] if sm.curl is None else sm.curl[:end])
    return np.concatenate(parts)


def arc_offset(x: float, y: float, kappa: float) -> tuple[float, float]:
    """(a, phi) of a point (x right, y up of the centre line) on a road curled into an arc of
    curvature kappa (its curl over its width, 1/m): a is the distance along the arc from the
    centre line (positive to the right), phi the angle the surface has turned there."""
    if kappa == 0.0:
        return x, 0.0
    phi = math.atan2(kappa * x, 1.0 - kappa * y)
    return phi / kappa, phi


def joint_s(geom: TrackGeometry, point: int) -> float | None:
    """Arc length of the joint at track point `point` (None: not a joint)."""
    for k, seg in enumerate(geom.track.segments):
        if seg[0] == point:
            return float(geom.segments[k].s_start)
    if not geom.closed and geom.track.segments and geom.track.segments[-1][-1] == point:
        return float(geom.length)
    return None
