"""Cameras: plain view parameters, a chase camera for racing and an orbit camera for the editor."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import mat

WORLD_UP = np.array([0.0, 1.0, 0.0])
TOP_PITCH = 89.0  # the orbit camera's steepest pitch: the top view looks straight down


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else v


@dataclass
class Camera:
    eye: np.ndarray
    target: np.ndarray
    up: np.ndarray
    size: tuple[int, int] = (1280, 720)  # viewport pixels (aspect and picking)
    fov_y: float = 65.0  # degrees
    near: float = 0.25
    far: float = 1500.0

    @property
    def aspect(self) -> float:
        return self.size[0] / max(1, self.size[1])

    @property
    def forward(self) -> np.ndarray:
        return _unit(np.asarray(self.target, dtype=np.float64) - self.eye)

    def view(self) -> np.ndarray:
        return mat.look_at(self.eye, self.target, self.up)

    def projection(self) -> np.ndarray:
        return mat.perspective(self.fov_y, self.aspect, self.near, self.far)

    def view_proj(self) -> np.ndarray:
        return mat.multiply(self.view(), self.projection())

    def frustum(self) -> np.ndarray:
        return mat.frustum_planes(self.view_proj())

    def project(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Screen pixels (N, 2), y down, and whether each point is in front of the camera."""
        return mat.project(self.view_proj(), points, self.size)

    def screen_ray(self, mx: float, my: float) -> tuple[np.ndarray, np.ndarray]:
        """World ray (origin, unit direction) through pixel (mx, my), y down from the top."""
        w, h = self.size
        f = self.forward
        r = _unit(np.cross(f, self.up))
        u = np.cross(r, f)
        half_h = math.tan(math.radians(self.fov_y) * 0.5)
        x = (2.0 * (mx + 0.5) / w - 1.0) * half_h * self.aspect
        y = (1.0 - 2.0 * (my + 0.5) / h) * half_h
        return np.asarray(self.eye, dtype=np.float64).copy(), _unit(f + x * r + y * u)


def _smooth(rate: float, dt: float) -> float:
    """Fraction to move towards a target this frame: frame-rate independent."""
    return 1.0 - math.exp(-rate * max(dt, 0.0))


class ChaseCamera:
    """Follows behind and above the car in the car's own frame, so it turns upside down
    through loops with the car; direction and up are smoothed, the car position is not
    (smoothing position lags at speed)."""

    def __init__(self, distance=7.5, height=2.4, look_ahead=5.0, look_height=1.0,
                 rate=6.0, up_rate=4.0, fov_y=68.0):  # fmt: skip
        self.distance, self.height = distance, height
        self.look_ahead, self.look_height = look_ahead, look_height
        self.rate, self.up_rate, self.fov_y = rate, up_rate, fov_y
        self._forward: np.ndarray | None = None
        self._up: np.ndarray | None = None

    def reset(self, forward, up) -> None:
        """Snap to the car's orientation (start, respawn)."""
        self._forward, self._up = _unit(forward), _unit(up)

    def update(self, position, forward, up, dt: float, size=(1280, 720),
               speed: float = 0.0) -> Camera:  # fmt: skip
        f_car, u_car = _unit(forward), _unit(up)
        # On a mostly upright road, lean only half into the bank (a tilting horizon is tiring);
        # through loops and corkscrews follow the car's up completely.
        upright = min(max((float(u_car[1]) - 0.4) / 0.4, 0.0), 1.0)
        u_want = _unit(u_car + WORLD_UP * upright)
        if self._forward is None or float(np.dot(self._forward, f_car)) < -0.2:
            self.reset(f_car, u_want)
        self._forward = _unit(self._forward + (f_car - self._forward) * _smooth(self.rate, dt))
        self._up = _unit(self._up + (u_want - self._up) * _smooth(self.up_rate, dt))
        f = self._forward
        u = _unit(self._up - f * np.dot(self._up, f))  # keep up square to forward
        if np.linalg.norm(u) < 0.5:
            u = _unit(u_car - f * np.dot(u_car, f))
        pull = 1.0 + min(max(speed, 0.0), 90.0) / 90.0 * 0.25  # back off a little at speed
        p = np.asarray(position, dtype=np.float64)
        eye = p - f * self.distance * pull + u * self.height
        target = p + f * self.look_ahead + u * self.look_height
        fov = self.fov_y + min(max(speed, 0.0), 90.0) / 90.0 * 8.0
        return Camera(eye, target, u, tuple(size), fov_y=fov)


class OrbitCamera:
    """Editor view: yaw/pitch/distance around a target, with pan, zoom and vertical moves."""

    def __init__(self, target=(0.0, 0.0, 0.0), yaw=45.0, pitch=35.0, distance=250.0,
                 fov_y=55.0):  # fmt: skip
        self.target = np.asarray(target, dtype=np.float64).copy()
        self.yaw, self.pitch, self.distance, self.fov_y = yaw, pitch, distance, fov_y
        self._before_top: tuple | None = None  # the view to go back to from the top view

    @property
    def top_view(self) -> bool:
        return self._before_top is not None

    def toggle_top(self) -> bool:
        """Look straight down on the target (True), or go back to the view from before the
        top view (False)."""
        if self._before_top is None:
            self._before_top = (self.target.copy(), self.yaw, self.pitch, self.distance)
            self.pitch = TOP_PITCH
            return True
        target, self.yaw, self.pitch, self.distance = self._before_top
        self.target, self._before_top = target.copy(), None
        return False

    def _offset(self) -> np.ndarray:
        y, p = math.radians(self.yaw), math.radians(self.pitch)
        return np.array([math.cos(p) * math.sin(y), math.sin(p), math.cos(p) * math.cos(y)])

    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        self.yaw = (self.yaw + d_yaw) % 360.0
        self.pitch = min(89.0, max(-89.0, self.pitch + d_pitch))

    def zoom(self, steps: float) -> None:
        """Positive steps move closer (one mouse-wheel notch = 1)."""
        self.distance = min(20000.0, max(2.0, self.distance * 0.88**steps))

    def pan(self, dx_px: float, dy_px: float, size=(1280, 720)) -> None:
        """Drag the ground under the cursor: move the target across the horizontal plane."""
        per_px = 2.0 * self.distance * math.tan(math.radians(self.fov_y) * 0.5) / max(1, size[1])
        y = math.radians(self.yaw)
        right = np.array([math.cos(y), 0.0, -math.sin(y)])
        back = np.array([math.sin(y), 0.0, math.cos(y)])
        self.target += (-dx_px * right - dy_px * back) * per_px

    def lift(self, dy_px: float, size=(1280, 720)) -> None:
        """Move the camera and its target up (dragging up) or down."""
        per_px = 2.0 * self.distance * math.tan(math.radians(self.fov_y) * 0.5) / max(1, size[1])
        self.target[1] -= dy_px * per_px

    def frame(self, points) -> None:
        """Look at all the points (the track's control points), keeping yaw and pitch."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        lo, hi = p.min(axis=0), p.max(axis=0)
        self.target = 0.5 * (lo + hi)
        radius = max(10.0, 0.5 * float(np.linalg.norm(hi - lo)))
        # Tracks are mostly flat: seen from above at the pitch, the bounding sphere's radius
        # over the half field of view leaves a comfortable margin.
        self.distance = radius / math.tan(math.radians(self.fov_y) * 0.5) * 1.07

    def camera(self, size=(1280, 720)) -> Camera:
        eye = self.target + self._offset() * self.distance
        far = max(1500.0, self.distance * 4.0)
        near = max(0.25, self.distance * 0.002)
        return Camera(eye, self.target.copy(), WORLD_UP.copy(), tuple(size), self.fov_y, near, far)
