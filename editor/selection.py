"""Several points at once: box picking, and the commands that rotate, scale and mirror them.

The transforms work about the selection's centre (the middle of its bounding box) and keep
heights: rotating turns about the vertical axis, scaling moves the points towards or away from
the centre in all three axes, mirroring reflects them across a vertical plane. Unselected
handles next to them follow by the G1 rules (continuity.resolve_moves), as they do for a drag;
a transform those rules cannot keep smooth, or that folds the road, is refused.

Rotating and scaling only move points, so they are MovePoints (a held key merges into one undo
step). A mirror also turns the road's bank the other way and swaps the walls (a reflection
swaps left and right), so it is a structural command with its own log.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .commands import EditRefused, MovePoints, _Log, _Structural
from .continuity import Pos

ROTATE_STEP_DEG = 5.0  # one tap of , or .
SCALE_STEP = 1.05  # one tap of = (larger) or - (smaller)
BOX_MIN_PX = 4.0  # a Ctrl+drag shorter than this is a click, not a box
# The keys of the transforms, each tap one step: (what, sign).
TRANSFORM_KEYS = {",": ("rotate", 1), ".": ("rotate", -1), "=": ("scale", 1), "-": ("scale", -1),
                  "[+]": ("scale", 1), "[-]": ("scale", -1)}  # fmt: skip
NOTHING_SELECTED = "select points first (Shift+click or Ctrl+drag a box)"


def centre_of(track, indices: Iterable[int]) -> np.ndarray:
    """The middle of the bounding box of the points."""
    pos = np.array([track.points[i].pos for i in indices], dtype=np.float64).reshape(-1, 3)
    return 0.5 * (pos.min(axis=0) + pos.max(axis=0))


def rotated_about_y(pos: np.ndarray, centre: np.ndarray, deg: float) -> np.ndarray:
    """Positions turned by deg about the vertical axis through centre (positive: counter-
    clockwise seen from above, +x towards -z)."""
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    d = pos - centre
    out = pos.copy()
    out[:, 0] = centre[0] + c * d[:, 0] + s * d[:, 2]
    out[:, 2] = centre[2] - s * d[:, 0] + c * d[:, 2]
    return out


def scaled_about(pos: np.ndarray, centre: np.ndarray, factor: float) -> np.ndarray:
    return centre + (pos - centre) * factor


def mirrored(pos: np.ndarray, centre: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Positions reflected across the plane through centre with this (unit) normal."""
    return pos - 2.0 * np.outer((pos - centre) @ normal, normal)


def view_mirror_normal(camera) -> np.ndarray:
    """The normal of the vertical plane that contains the view direction: mirroring across it
    swaps left and right as seen on screen (straight down, it is the screen's left-right)."""
    fwd = np.asarray(camera.target, dtype=np.float64) - np.asarray(camera.eye, dtype=np.float64)
    fwd[1] = 0.0
    if np.linalg.norm(fwd) < 1e-9:  # looking straight down: the screen's up is the view
        fwd = np.asarray(camera.up, dtype=np.float64).copy()
        fwd[1] = 0.0
    if np.linalg.norm(fwd) < 1e-9:
        return np.array([1.0, 0.0, 0.0])
    fwd /= np.linalg.norm(fwd)
    return np.array([-fwd[2], 0.0, fwd[0]])


def points_in_box(camera, points: np.ndarray, a, b) -> set[int]:
    """Indices of the points drawn inside the screen rectangle with corners a and b."""
    if len(points) == 0:
        return set()
    px, in_front = camera.project(points)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    inside = in_front & np.all((px[:, :2] >= lo) & (px[:, :2] <= hi), axis=1)
    return {int(i) for i in np.flatnonzero(inside)}


def _as_pos(row: np.ndarray) -> Pos:
    return (float(row[0]), float(row[1]), float(row[2]))


def _chosen(track, indices: Iterable[int], what: str) -> list[int]:
    chosen = sorted(set(indices))
    if not chosen:
        raise EditRefused(NOTHING_SELECTED)
    missing = [i for i in chosen if not (isinstance(i, int) and 0 <= i < len(track.points))]
    if missing:
        raise EditRefused(f"there is no point {missing[0]}")
    if len(chosen) < 2:
        raise EditRefused(f"select two or more points to {what} them")
    return chosen


def _transform_moves(track, chosen: list[int], transform) -> dict[int, Pos]:
    pos = np.array([track.points[i].pos for i in chosen], dtype=np.float64)
    new = transform(pos, centre_of(track, chosen))
    return {i: _as_pos(row) for i, row in zip(chosen, new, strict=True)}


class _Transform(MovePoints):
    """Moves the chosen points by a transform about their centre (a MovePoints: the G1 rules
    adjust the handles around them, and a held key's steps merge into one undo step)."""

    what = ""

    def __init__(self, track, indices, merge_id, transform, problem: str | None) -> None:
        try:
            chosen = _chosen(track, indices, self.what)
            _refuse(problem)
        except EditRefused as err:
            super().__init__(track, {}, merge_id)
            self._refusal = str(err)
        else:
            super().__init__(track, _transform_moves(track, chosen, transform), merge_id)
        self.text = f"{self.what.capitalize()} points"


def _refuse(problem: str | None) -> None:
    if problem:
        raise EditRefused(problem)


class RotatePoints(_Transform):
    """Turns the points about the vertical axis through their centre by deg."""

    what = "rotate"

    def __init__(self, track, indices: Iterable[int], deg: float, merge_id: object = None):
        bad = None if math.isfinite(deg) else "an angle is a finite number of degrees"
        super().__init__(track, indices, merge_id, lambda p, c: rotated_about_y(p, c, deg), bad)


class ScalePoints(_Transform):
    """Scales the points' distances from their centre by factor."""

    what = "scale"

    def __init__(self, track, indices: Iterable[int], factor: float, merge_id: object = None):
        ok = math.isfinite(factor) and factor > 0.0
        bad = None if ok else f"a scale is a positive number, not {factor:g}"
        super().__init__(track, indices, merge_id, lambda p, c: scaled_about(p, c, factor), bad)


class MirrorPoints(_Structural):
    """Reflects the points across the vertical plane through their centre with the given
    horizontal normal; their roll changes sign and their walls swap sides, so a banked turn
    mirrored still leans into the turn."""

    text = "Mirror points"

    def __init__(self, indices: Iterable[int], normal) -> None:
        super().__init__()
        self.indices = set(indices)
        self.normal = np.array(normal, dtype=np.float64)

    def _edit(self, track, log: _Log) -> None:
        chosen = _chosen(track, self.indices, "mirror")
        n = self.normal.copy()
        n[1] = 0.0
        if not np.isfinite(n).all() or np.linalg.norm(n) < 1e-9:
            raise EditRefused("a mirror needs a horizontal direction to mirror across")
        n = n / np.linalg.norm(n)
        log.move(track, _transform_moves(track, chosen, lambda p, c: mirrored(p, c, n)))
        for i in chosen:
            p = track.points[i]
            if p.roll:
                log.set_attr(track, i, "roll", -p.roll)
            left, right = p.walls
            if left != right:
                log.set_attr(track, i, "walls", (right, left))
