"""Keeping the selected point in view: when a selection lands off-screen or near the edge,
the editor's orbit camera glides until the point is in the middle (smoothly, frame-rate
independent); a point already well inside the view moves nothing."""

from __future__ import annotations

import math

import numpy as np

EDGE = 0.12  # fraction of the window: a point closer to an edge than this brings the camera
RATE = 7.0  # 1/s: how fast the glide closes the distance
ARRIVED = 0.05  # metres (times the orbit distance / 100): close enough, stop


def needs_view(camera, point) -> bool:
    """True when the point is behind the camera, off-screen or near the window's edge."""
    px, in_front = camera.project(np.asarray(point, dtype=np.float64).reshape(1, 3))
    if not in_front[0]:
        return True
    w, h = camera.size
    x, y = px[0]
    return not (EDGE * w <= x <= (1 - EDGE) * w and EDGE * h <= y <= (1 - EDGE) * h)


class ViewFollow:
    """Where the orbit camera is gliding to (None: it stays put)."""

    def __init__(self) -> None:
        self.asked: np.ndarray | None = None  # a point just selected, not looked at yet
        self.goal: np.ndarray | None = None

    def request(self, point) -> None:
        """A point was selected: the next update glides to it if the view does not show it
        comfortably."""
        self.asked = np.array(point, dtype=np.float64)

    def stop(self) -> None:
        self.asked = self.goal = None

    def update(self, orbit, size, dt: float) -> None:
        if self.asked is not None:
            if needs_view(orbit.camera(size), self.asked):
                self.goal = self.asked
            self.asked = None
        if self.goal is None:
            return
        gap = self.goal - orbit.target
        if float(np.linalg.norm(gap)) <= ARRIVED * max(1.0, orbit.distance / 100.0):
            orbit.target = self.goal.copy()
            self.goal = None
            return
        orbit.target = orbit.target + gap * (1.0 - math.exp(-RATE * max(dt, 0.0)))
