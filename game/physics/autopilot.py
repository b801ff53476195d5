"""An autopilot that drives any valid track: pure pursuit on the road's own surface.

The look-ahead point is found on the track *developed* flat: the centre line's heading in the
road plane turns by its geodesic curvature (how fast T turns about U), which is integrated once
into a flat curve. So the target is expressed in the car's local frame of the road surface, and
steering works the same on a banked turn, up a loop or upside down. On a curled road (a half-pipe,
a tube) the car's offset is measured along the arc, so it keeps to the arc's bottom, the centre
line (or to `lane` metres right of it, when told). The speed is limited by the
curvature ahead against the car's grip and steering, with braking distances planned backwards;
grip and brakes are those of the surface at each sample (ice: slow, and braking early).
"""

from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from gforce.track.build import TrackGeometry

from .car import CarParams, CarState, Controls
from .surfaces import surface
from .trackline import TrackLine, arc_offset, sample_curls

GRIP_SHARE = 0.8  # of the car's lateral grip the autopilot plans to use
BRAKE_SHARE = 0.45  # of the brakes, leaving room for downhill runs and reaction
BOOST_MAX_TEMP = 0.8  # no boost above this engine temperature
SPEED_GRID = np.arange(1.0, 140.0, 0.5)


class Autopilot:
    def __init__(self, geom: TrackGeometry, boost: bool = False,
                 params: CarParams | None = None, lane: float = 0.0):  # fmt: skip
        self.boost = boost
        self.params = params or CarParams()
        self.lane = lane  # metres along the road's arc, right of the centre line
        cl = geom.centerline()
        self.line = TrackLine(cl)
        self._surfaces(geom, cl.segment)
        kappa = sample_curls(geom) / cl.width  # the arc's curvature across the road
        self._kappa = (np.append(kappa, kappa[0]) if self.line.closed else kappa).tolist()
        self._develop()
        self._plan_speeds()

    # --- planning (once per track) ------------------------------------------------------------
    def _surfaces(self, geom: TrackGeometry, segment: np.ndarray) -> None:
        """Per sample (of the line's extended arrays), the share of the car's grip and brakes
        its surface leaves: the velocity turns no faster than the lesser of grip and turn."""
        by_segment = [surface(name) for name in geom.track.surface_list()]
        kinds = [by_segment[k] for k in segment.tolist()]
        if self.line.closed:
            kinds.append(kinds[0])
        self.grip_share = np.array([min(k.grip, k.turn) for k in kinds])
        self.brake_share = np.array([k.brake for k in kinds])

    def _develop(self) -> None:
        """The centre line unrolled flat: heading theta (to the right), x forward, y right;
        a closed track is developed over two laps so the look-ahead runs past the seam."""
        ln = self.line
        s, t, r = ln.s, ln.tangent, ln.right
        if ln.closed:  # neighbours across the seam for the central differences
            prev_t = np.concatenate((t[-2:-1], t[:-1]))
            next_t = np.concatenate((t[1:], t[1:2]))
            ds = np.concatenate(([s[1] - s[0] + s[-1] - s[-2]], s[2:] - s[:-2],
                                 [s[1] - s[0] + s[-1] - s[-2]]))  # fmt: skip
        else:
            prev_t = np.concatenate((t[:1], t[:-1]))
            next_t = np.concatenate((t[1:], t[-1:]))
            ds = np.concatenate(([s[1] - s[0]], s[2:] - s[:-2], [s[-1] - s[-2]]))
        self.kappa = np.einsum("ij,ij->i", next_t - prev_t, r) / np.maximum(ds, 1e-9)
        if ln.closed:
            s2 = np.concatenate((s[:-1], s + ln.length))
            k2 = np.concatenate((self.kappa[:-1], self.kappa))
        else:
            s2, k2 = s, self.kappa
        step = np.diff(s2)
        theta = np.concatenate(([0.0], np.cumsum(0.5 * (k2[1:] + k2[:-1]) * step)))
        mid = 0.5 * (theta[1:] + theta[:-1])
        x = np.concatenate(([0.0], np.cumsum(np.cos(mid) * step)))
        y = np.concatenate(([0.0], np.cumsum(np.sin(mid) * step)))
        self._s2, self._theta = s2.tolist(), theta.tolist()
        self._x, self._y = x.tolist(), y.tolist()

    def _plan_speeds(self) -> None:
        """Highest speed at each sample that grip and steering allow, then braking ahead."""
        p = self.params
        v = SPEED_GRID[None, :]
        steer_k = np.tan(p.max_steer / (1.0 + v / p.steer_speed)) / p.wheelbase
        grip_k = GRIP_SHARE * p.grip * self.grip_share[:, None] / (v * v)
        k = np.abs(self.kappa)[:, None]
        ok = (k <= 0.85 * steer_k) & (k <= grip_k)
        # The highest grid speed that is fine (speeds below it are fine too).
        limit = np.where(ok.any(axis=1), SPEED_GRID[np.argmin(ok, axis=1) - 1], SPEED_GRID[0])
        limit = np.where(ok.all(axis=1), SPEED_GRID[-1], limit)
        s = self.line.s
        decel = (2.0 * BRAKE_SHARE * p.brake * self.brake_share).tolist()
        laps = 2 if self.line.closed else 1
        allowed = limit.astype(float).copy()
        for _ in range(laps):  # backwards: a circuit's braking runs across the seam
            if self.line.closed:
                allowed[-1] = min(allowed[-1], allowed[0])
            for i in range(len(s) - 2, -1, -1):
                reach = math.sqrt(allowed[i + 1] ** 2 + decel[i] * (s[i + 1] - s[i]))
                if reach < allowed[i]:
                    allowed[i] = reach
            if self.line.closed:
                allowed[-1] = allowed[0]
        self.speed_limit = limit
        self.allowed = allowed
        self._s, self._allowed = s.tolist(), allowed.tolist()

    # --- driving (every step) -----------------------------------------------------------------
    def target_speed(self, s: float) -> float:
        """The planned speed at arc length s."""
        i, f = self.line.interval(s)
        return (1.0 - f) * self._allowed[i] + f * self._allowed[i + 1]

    def controls(self, state: CarState) -> Controls:
        if not state.on_track:
            return Controls(throttle=1.0)
        p = self.params
        v = state.speed
        s = state.s
        i, f = self.line.interval(s)
        pos, t, u, r, _ = self.line.frame_at(i, f)
        rel = state.position - pos
        fwd = state.forward
        kappa = (1.0 - f) * self._kappa[i] + f * self._kappa[i + 1]
        if kappa == 0.0:  # flat across
            offset = float(rel @ r)
            heading = math.atan2(float(fwd @ r), float(fwd @ t))
        else:  # along the arc, and the heading against the arc's own sideways direction
            offset, phi = arc_offset(float(rel @ r), float(rel @ u), kappa)
            side = r * math.cos(phi) + u * math.sin(phi)
            heading = math.atan2(float(fwd @ side), float(fwd @ t))
        look = self._look(v)
        x_t, z_t = self._ahead(s, look)
        dx = x_t - offset
        if self.lane:
            dx += self.lane
        c, sn = math.cos(heading), math.sin(heading)
        z_c = z_t * c + dx * sn
        x_c = -z_t * sn + dx * c
        curvature = 2.0 * x_c / max(x_c * x_c + z_c * z_c, 1e-6)
        max_angle = p.max_steer / (1.0 + abs(v) / p.steer_speed)
        steer = math.atan(curvature * p.wheelbase) / max_angle
        steer = max(-1.0, min(1.0, steer))
        want = min(self.target_speed(s + 0.15 * max(v, 0.0)), self.target_speed(s))
        err = want - v
        throttle = 1.0 if err > 1.0 else max(0.0, 0.5 + 0.5 * err)
        brake = 0.0 if err > -0.5 else min(1.0, -err / 4.0)
        boost = (self.boost and not state.overheated and state.engine_temp < BOOST_MAX_TEMP
                 and self.target_speed(s + max(v, 10.0)) > v + 6.0 and err > 2.0)  # fmt: skip
        return Controls(throttle=throttle, brake=brake, steer=steer, boost=boost)

    @staticmethod
    def _look(v: float) -> float:
        """Look-ahead distance: longer at speed, for a calm line."""
        return min(30.0, 3.0 + 0.2 * max(v, 0.0))

    def _ahead(self, s: float, look: float) -> tuple[float, float]:
        """(right, forward) of the centre line `look` metres ahead of s, in the track's frame
        at s, on the developed surface."""
        s0 = self.line.wrap(s)
        s1 = s0 + look
        if not self.line.closed:
            s1 = min(s1, self.line.length)
        th0, x0, y0 = self._developed(s0)
        _, x1, y1 = self._developed(s1)
        dx, dy = x1 - x0, y1 - y0
        c, sn = math.cos(th0), math.sin(th0)
        forward = dx * c + dy * sn
        right = -dx * sn + dy * c
        if not self.line.closed and s1 - s0 < look:  # past the end: keep going straight
            end_th = self._theta[-1]
            forward += (look - (s1 - s0)) * math.cos(end_th - th0)
            right += (look - (s1 - s0)) * math.sin(end_th - th0)
        return right, forward

    def _developed(self, s: float) -> tuple[float, float, float]:
        s2 = self._s2
        i = min(max(bisect_right(s2, s) - 1, 0), len(s2) - 2)
        f = (s - s2[i]) / max(s2[i + 1] - s2[i], 1e-12)
        g = 1.0 - f
        return (g * self._theta[i] + f * self._theta[i + 1], g * self._x[i] + f * self._x[i + 1],
                g * self._y[i] + f * self._y[i + 1])  # fmt: skip
