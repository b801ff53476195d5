"""Small tracks for the physics, race and drive tests, made with the generator's authoring helpers.

Each shows one thing the car must handle: a banked oval, a loop-the-loop, a figure-eight whose
crossing is a bridge, and an open sprint over a hill that ends in the air.
"""

from __future__ import annotations

import numpy as np

from gforce.track.build import TrackGeometry
from gforce.track.design import from_hermite, from_parametric
from gforce.track.model import Track

# A cubic Bezier quarter circle has handles 0.5523·r long; as a Hermite tangent that is ×3.
QUARTER = 3 * 0.5523


def oval(a: float = 150.0, b: float = 60.0, width: float = 14.0) -> Track:
    """A flat ellipse driven clockwise seen from above, banked 12° in the turns (positive roll:
    they turn right)."""

    def curve(u):
        t = 2 * np.pi * u
        return np.stack((a * np.cos(t), np.zeros_like(t), b * np.sin(t)), axis=1)

    def roll(u):
        return 12.0 * np.cos(2 * np.pi * u) ** 2

    # Start on the side of the ellipse, where it is straightest.
    return from_parametric(curve, 12, True, roll=roll, width=width, name="Test Oval",
                           span=(0.25, 1.25), checkpoint_joints=(3, 6, 9))  # fmt: skip


def loop(radius: float = 15.0, shift: float = 16.0, width: float = 10.0) -> Track:
    """Open: a straight, a loop-the-loop that moves sideways by `shift` so it clears itself, and
    a straight out."""
    r, q = radius, QUARTER * radius
    x0 = 60.0
    pos = [(0, 0, 0), (x0, 0, 0), (x0 + r, r, shift / 4), (x0, 2 * r, shift / 2),
           (x0 - r, r, 3 * shift / 4), (x0, 0, shift), (x0 + 80, 0, shift)]  # fmt: skip
    dz = shift / 4 * 1.0
    tan = [(x0, 0, 0), (q, 0, dz), (0, q, dz), (-q, 0, dz), (0, -q, dz), (q, 0, dz), (80, 0, 0)]
    n = len(pos)
    return from_hermite(pos, tan, [0.0] * n, [width] * n, False, name="Test Loop",
                        checkpoint_joints=(1, 5))  # fmt: skip


def figure_eight(a: float = 110.0, height: float = 5.0, width: float = 12.0) -> Track:
    """Closed: x = a·sin t, z = a/2·sin 2t, so the two branches cross at right angles at the
    origin; y = height·cos t puts one branch `2·height` above the other (a bridge)."""

    def curve(u):
        t = 2 * np.pi * u
        return np.stack((a * np.sin(t), height * np.cos(t), 0.5 * a * np.sin(2 * t)), axis=1)

    return from_parametric(curve, 16, True, width=width, name="Test Eight",
                           checkpoint_joints=(4, 8, 12))  # fmt: skip


def sprint(length: float = 400.0, hill: float = 12.0, width: float = 12.0) -> Track:
    """Open: flat, then a smooth hill (a climb, a crest and a descent), then flat to the end."""

    def curve(u):
        x = length * u
        y = hill * np.exp(-(((x - 0.5 * length) / (0.12 * length)) ** 2))
        return np.stack((x, y, 0.0 * x), axis=1)

    return from_parametric(curve, 9, False, width=width, name="Test Sprint",
                           checkpoint_joints=(3, 6))  # fmt: skip


def build(track: Track) -> TrackGeometry:
    return TrackGeometry(track)


def ring(radius: float = 100.0, width: float = 20.0) -> Track:
    """A flat circle at y = 0: where its deck is can be said without the mesh."""

    def curve(u):
        t = 2 * np.pi * u
        return np.stack((radius * np.cos(t), np.zeros_like(t), radius * np.sin(t)), axis=1)

    return from_parametric(curve, 16, True, width=width, name="Test Ring")


def straight(length: float = 3000.0, width: float = 12.0) -> Track:
    """Open, flat and straight along +x: for top speed, steering and walls."""
    return from_hermite([(0, 0, 0), (length, 0, 0)], [(length, 0, 0), (length, 0, 0)],
                        [0.0, 0.0], [width, width], False, name="Test Straight")  # fmt: skip
