"""Picking control points with the mouse and turning mouse motion into point positions.

Points are picked in screen space (the nearest marker within a few pixels, the closest to the
camera among ties), which is what a user expects from markers drawn at a fixed pixel size.
"""

from __future__ import annotations

import numpy as np

PICK_RADIUS_PX = 14.0


def pick_point(camera, points: np.ndarray, mouse: tuple[float, float],
               radius_px: float = PICK_RADIUS_PX) -> int | None:  # fmt: skip
    """Index of the point drawn under the mouse, or None."""
    if len(points) == 0:
        return None
    px, in_front = camera.project(points)
    d = np.hypot(px[:, 0] - mouse[0], px[:, 1] - mouse[1])
    ok = in_front & (d <= radius_px)
    if not ok.any():
        return None
    depth = np.linalg.norm(points - camera.eye, axis=1)
    # nearest on screen first; among markers overlapping the cursor, the one in front
    score = np.where(ok, d + 1e-3 * depth, np.inf)
    return int(np.argmin(score))


def ray_plane(origin, direction, point, normal) -> np.ndarray | None:
    """Where the ray meets the plane through `point` with `normal` (None if parallel/behind)."""
    denom = float(np.dot(direction, normal))
    if abs(denom) < 1e-9:
        return None
    t = float(np.dot(np.asarray(point) - origin, normal)) / denom
    if t <= 0:
        return None
    return np.asarray(origin) + t * np.asarray(direction)


def drag_on_ground(camera, mouse, anchor: np.ndarray, grab_offset: np.ndarray) -> np.ndarray | None:
    """New position for a point dragged on the horizontal plane through it (height kept)."""
    origin, direction = camera.screen_ray(*mouse)
    hit = ray_plane(origin, direction, anchor, np.array([0.0, 1.0, 0.0]))
    if hit is None:
        return None
    out = hit - grab_offset
    out[1] = anchor[1]
    return out


def drag_vertical(camera, mouse, anchor: np.ndarray, grab_offset: np.ndarray) -> np.ndarray | None:
    """New position for a point moved along y only (Shift+drag): a vertical plane facing us."""
    origin, direction = camera.screen_ray(*mouse)
    facing = np.asarray(camera.eye) - anchor
    facing[1] = 0.0
    n = np.linalg.norm(facing)
    if n < 1e-9:
        return None
    hit = ray_plane(origin, direction, anchor, facing / n)
    if hit is None:
        return None
    out = anchor.copy()
    out[1] = hit[1] - grab_offset[1]
    return out
