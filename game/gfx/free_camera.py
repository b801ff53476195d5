"""A flying camera for watching replays: WASD moves along the view, Q/E down and up,
dragging the mouse looks around. No roll; the pitch stops short of straight up or down."""

from __future__ import annotations

import math

import numpy as np

from .camera import WORLD_UP, Camera

LOOK_PER_PIXEL = 0.25  # degrees of yaw or pitch per pixel of mouse motion


class FreeCamera:
    def __init__(self, position=(0.0, 10.0, 0.0), yaw: float = 0.0, pitch: float = -15.0,
                 speed: float = 30.0, fov_y: float = 65.0):  # fmt: skip
        self.position = np.asarray(position, dtype=np.float64).copy()
        self.yaw, self.pitch = yaw, pitch  # degrees; yaw 0 looks along -z
        self.speed, self.fov_y = speed, fov_y  # m/s

    @property
    def forward(self) -> np.ndarray:
        y, p = math.radians(self.yaw), math.radians(self.pitch)
        return np.array([-math.sin(y) * math.cos(p), math.sin(p), -math.cos(y) * math.cos(p)])

    def look_from(self, eye, target) -> None:
        """Start where another camera is, looking the same way."""
        self.position = np.asarray(eye, dtype=np.float64).copy()
        d = np.asarray(target, dtype=np.float64) - self.position
        self.yaw = math.degrees(math.atan2(-d[0], -d[2]))
        self.pitch = math.degrees(math.atan2(d[1], math.hypot(d[0], d[2])))

    def look(self, dx_px: float, dy_px: float) -> None:
        self.yaw = (self.yaw - dx_px * LOOK_PER_PIXEL) % 360.0
        self.pitch = min(85.0, max(-85.0, self.pitch - dy_px * LOOK_PER_PIXEL))

    def fly(self, ahead: float, right: float, up: float, dt: float, fast: bool = False) -> None:
        """Move by -1..1 along the view, its right and the world's up for dt seconds."""
        f = self.forward
        r = np.cross(f, WORLD_UP)
        r /= max(float(np.linalg.norm(r)), 1e-12)
        step = self.speed * (4.0 if fast else 1.0) * dt
        self.position += (f * ahead + r * right + WORLD_UP * up) * step

    def camera(self, size=(1280, 720)) -> Camera:
        return Camera(self.position.copy(), self.position + self.forward, WORLD_UP.copy(),
                      tuple(size), self.fov_y, 0.25, 3000.0)  # fmt: skip
