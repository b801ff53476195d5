"""Grid and angle snapping for the editor: where a dragged point lands, and which rolls the
A/D keys step through. The toggles live here; the tool asks before it makes a command."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GRID_SIZES = (0.0, 1.0, 5.0)  # metres; 0: off. G cycles through them
ANGLE_STEP = 15.0  # degrees: rolls and handle directions with angle snapping on


def snap_value(value: float, step: float) -> float:
    """value rounded to the nearest multiple of step (step 0: unchanged)."""
    if step <= 0.0:
        return float(value)
    return float(round(value / step) * step) + 0.0  # + 0.0: never -0.0


def snap_to_grid(pos, grid: float, vertical: bool) -> np.ndarray:
    """A dragged position on the grid: x and z on the ground plane, y when moving up/down (the
    other coordinates are the drag's own, which keeps the point on its plane)."""
    p = np.array(pos, dtype=np.float64)
    if grid > 0.0:
        axes = (1,) if vertical else (0, 2)
        for a in axes:
            p[a] = snap_value(p[a], grid)
    return p


def snap_heading(joint, handle, step: float = ANGLE_STEP) -> np.ndarray:
    """The handle turned about the joint (about the vertical) to the nearest heading that is a
    multiple of step; its height above the joint and its reach across the ground stay."""
    j = np.asarray(joint, dtype=np.float64)
    d = np.asarray(handle, dtype=np.float64) - j
    reach = math.hypot(d[0], d[2])
    if reach < 1e-9:
        return j + d
    heading = snap_value(math.degrees(math.atan2(d[0], d[2])), step)
    h = math.radians(heading)
    return j + np.array([reach * math.sin(h), d[1], reach * math.cos(h)])


def handle_joint(track, i: int) -> int | None:
    """The joint whose handle point i is (the point next to a segment's end), or None. The
    middle point of a quadratic segment is both ends' handle: the nearer joint wins."""
    best, best_d = None, math.inf
    pos = np.asarray(track.points[i].pos, dtype=np.float64)
    for seg in track.segments:
        if len(seg) < 3:
            continue
        for handle, joint in ((seg[1], seg[0]), (seg[-2], seg[-1])):
            if handle == i:
                d = float(np.linalg.norm(pos - np.asarray(track.points[joint].pos)))
                if d < best_d:
                    best, best_d = joint, d
    return best


@dataclass
class Snapping:
    """The editor's snapping toggles."""

    grid: float = 0.0  # metres, 0: off
    angle: bool = False

    def cycle_grid(self) -> None:
        k = GRID_SIZES.index(self.grid) if self.grid in GRID_SIZES else 0
        self.grid = GRID_SIZES[(k + 1) % len(GRID_SIZES)]

    def toggle_angle(self) -> None:
        self.angle = not self.angle

    def label(self) -> str:
        grid = f"grid {self.grid:g} m" if self.grid else "grid off"
        return f"{grid} · angle {f'{ANGLE_STEP:g}°' if self.angle else 'off'}"

    def step_roll(self, roll: float, steps: int, big: float, step: float) -> float:
        """The roll `steps` steps on (negative: back). With angle snapping each step goes to the
        next multiple of ANGLE_STEP (big times that with Ctrl), so an off-grid roll lands on
        the grid at the first tap; without, steps of `step` degrees (times big)."""
        if not self.angle:
            return float(roll + steps * step * big)
        size = ANGLE_STEP * big
        here = roll / size
        base = math.floor(here + 1e-9) if steps > 0 else math.ceil(here - 1e-9)
        return float((base + steps) * size) + 0.0

    def drag_targets(self, track, i: int, pos, vertical: bool) -> list[np.ndarray]:
        """Where a point dragged to pos should go, best first: snapped (a handle's heading
        about its joint with angle snapping, else the grid), then the plain position, for when
        a snapped heading cannot keep the joint smooth."""
        plain = np.array(pos, dtype=np.float64)
        joint = handle_joint(track, i) if self.angle and not vertical else None
        if joint is None:
            return [snap_to_grid(plain, self.grid, vertical)]
        snapped = snap_heading(track.points[joint].pos, plain)
        return [plain] if np.array_equal(snapped, plain) else [snapped, plain]
