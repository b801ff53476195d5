"""Authoring helpers: tracks from joints with tangents (cubic Hermite → Bezier) or from a
parametric curve. Used to make the shipped tracks and random tracks in tests; G1 holds by
construction because each joint's two handles lie on its tangent line."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .model import Track, TrackPoint


def from_hermite(
    positions: Sequence[Sequence[float]],
    tangents: Sequence[Sequence[float]],
    rolls: Sequence[float],
    widths: Sequence[float],
    closed: bool,
    name: str = "Untitled",
    checkpoint_joints: Sequence[int] = (),
) -> Track:
    """One cubic segment between consecutive joints; tangents are dP/du per segment."""
    pos = np.asarray(positions, dtype=float)
    tan = np.asarray(tangents, dtype=float)
    n = len(pos)
    count = n if closed else n - 1
    points: list[TrackPoint] = []
    segments: list[list[int]] = []
    joint_index: list[int] = []

    def add(p, roll, width) -> int:
        points.append(TrackPoint(tuple(float(v) for v in p), float(roll), float(width)))
        return len(points) - 1

    first = add(pos[0], rolls[0], widths[0])
    joint_index.append(first)
    prev = first
    for k in range(count):
        a, b = k, (k + 1) % n
        ra, rb, wa, wb = rolls[a], rolls[b], widths[a], widths[b]
        h1 = add(pos[a] + tan[a] / 3.0, (2 * ra + rb) / 3.0, (2 * wa + wb) / 3.0)
        h2 = add(pos[b] - tan[b] / 3.0, (ra + 2 * rb) / 3.0, (wa + 2 * wb) / 3.0)
        end = first if (closed and b == 0) else add(pos[b], rb, wb)
        segments.append([prev, h1, h2, end])
        if not (closed and b == 0):
            joint_index.append(end)
        prev = end
    checkpoints = [joint_index[j] for j in checkpoint_joints]
    return Track(points, segments, closed, name, checkpoints)


def from_parametric(
    curve: Callable[[np.ndarray], np.ndarray],
    joints: int,
    closed: bool,
    roll: Callable[[np.ndarray], np.ndarray] | float = 0.0,
    width: Callable[[np.ndarray], np.ndarray] | float = 12.0,
    name: str = "Untitled",
    span: tuple[float, float] = (0.0, 1.0),
    checkpoint_joints: Sequence[int] = (),
) -> Track:
    """Approximate curve(u) for u in span by cubic segments between evenly spaced joints.

    curve maps (m,) parameters to (m, 3) positions; derivatives are taken numerically.
    """
    u0, u1 = span
    count = joints if closed else joints - 1
    u = np.linspace(u0, u1, joints, endpoint=not closed)
    du = (u1 - u0) / count
    h = 1e-5 * (u1 - u0)
    pos = curve(u)
    deriv = (curve(u + h) - curve(u - h)) / (2 * h)
    rolls = roll(u) if callable(roll) else np.full(len(u), float(roll))
    widths = width(u) if callable(width) else np.full(len(u), float(width))
    return from_hermite(pos, deriv * du, rolls, widths, closed, name, checkpoint_joints)
