"""Bezier evaluation of all samples at once: one matrix product with a cached Bernstein basis.

Position, roll and width are interpolated by the same curve (as extra dimensions, like the
original system); the derivative and second derivative come from the degree-lowered bases.
"""

from __future__ import annotations

from functools import lru_cache
from math import comb

import numpy as np


def bernstein(degree: int, t: np.ndarray) -> np.ndarray:
    """(len(t), degree+1) Bernstein basis. Exact at t=0 and t=1 (0**0 == 1)."""
    j = np.arange(degree + 1)
    binom = np.array([comb(degree, i) for i in j], dtype=float)
    t = np.asarray(t, dtype=float)[:, None]
    return binom * t**j * (1.0 - t) ** (degree - j)


def evaluate(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Curve values (len(t), dims) for control values ctrl (order, dims)."""
    return bernstein(len(ctrl) - 1, t) @ ctrl


def derivative(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """First derivative with respect to t, (len(t), dims)."""
    n = len(ctrl) - 1
    return n * (bernstein(n - 1, t) @ np.diff(ctrl, axis=0))


def _difference(points: int) -> np.ndarray:
    """(points-1, points) matrix D with D @ P = diff(P): derivatives as matrices on P."""
    d = np.zeros((points - 1, points))
    i = np.arange(points - 1)
    d[i, i] = -1.0
    d[i, i + 1] = 1.0
    return d


@lru_cache(maxsize=256)
def fine_basis(order: int, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """t grid and the bases of value, first and second derivative on it, cached per order.

    The sampler evaluates every segment on such a grid to measure length and curvature, so
    caching turns the evaluation into three small matrix products.
    """
    t = np.linspace(0.0, 1.0, count)
    n = order - 1
    b0 = bernstein(n, t)
    # d/dt of the curve = n * B_{n-1} @ diff(P); write it as a matrix on P directly.
    d1 = _difference(order)
    b1 = n * bernstein(n - 1, t) @ d1
    if n >= 2:
        b2 = n * (n - 1) * bernstein(n - 2, t) @ _difference(n) @ d1
    else:
        b2 = np.zeros((count, order))
    for arr in (t, b0, b1, b2):
        arr.setflags(write=False)
    return t, b0, b1, b2


LATTICE = 8192  # parameter lattice: t = i / LATTICE


@lru_cache(maxsize=32)
def lattice_basis(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Bases of value and first derivative at every lattice parameter, cached per order.

    Evaluating the curve at lattice parameters is then a row gather and one matrix product,
    for any set of parameters: the sampler places its samples on this lattice.
    """
    t = np.arange(LATTICE + 1) / LATTICE
    n = order - 1
    b0 = bernstein(n, t)
    b1 = n * bernstein(n - 1, t) @ _difference(order)
    b0.setflags(write=False)
    b1.setflags(write=False)
    return b0, b1


def evaluate_lattice(ctrl: np.ndarray, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values and first derivatives at t = index / LATTICE."""
    b0, b1 = lattice_basis(len(ctrl))
    return np.take(b0, index, axis=0) @ ctrl, np.take(b1, index, axis=0) @ ctrl


def values_at(ctrl: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Curve values only at t = index / LATTICE (np.take: the fastest row gather)."""
    return np.take(lattice_basis(len(ctrl))[0], index, axis=0) @ ctrl


def end_directions(pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions leaving the first and arriving at the last control point.

    A handle lying on top of its joint has a zero derivative there; the curve still leaves
    towards the first control point that is not on top of the joint, so use that one.
    """
    scale = max(float(np.abs(pos).max()), 1.0) * 1e-12
    start = pos[1:] - pos[0]
    end = pos[-1] - pos[:-1][::-1]
    out = []
    for diffs in (start, end):
        norms = np.linalg.norm(diffs, axis=1)
        idx = np.flatnonzero(norms > scale)
        if len(idx) == 0:
            out.append(None)
        else:
            out.append(diffs[idx[0]] / norms[idx[0]])
    return out[0], out[1]
