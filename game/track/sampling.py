"""Adaptive sampling of one segment by length and curvature.

Two passes. `plan_segment` measures the curve on a cached fine grid (length, curvature, roll
rate, curl rate) and places the sample parameters so that each interval covers at most 2 m, at
most a few degrees of turning of the frame and at most a few degrees of change of the curl (a
road curling into a tube gets its samples where it curls): cheap, and it gives the exact
length and sample count, which the geometry budget checks before anything else is done.
`evaluate_plan` then evaluates the curve exactly at those parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bezier import LATTICE, end_directions, evaluate_lattice, fine_basis
from .model import COL_CURL, COL_WALL_L, COL_WALL_R, DEFAULT_WALLS, MAX_CURL, MAX_WALL, TrackError
from .vec import cross, norm

MAX_SPACING = 1.8  # metres; samples may be 2 m apart, the margin absorbs the fine grid's error
TURN_STEP = np.radians(4.0)  # frame turning per interval
CURL_STEP = np.radians(6.0)  # change of the cross-section's curl per interval
MIN_SPACING = 0.05  # metres: at most 20 samples a metre, even at very tight spots
CUSP_SPEED = 1e-7  # |dP/dt| relative to the control polygon length


@dataclass
class SegmentSamples:
    t: np.ndarray  # (n,)
    position: np.ndarray  # (n, 3)
    tangent: np.ndarray  # (n, 3) unit
    roll: np.ndarray  # (n,) radians
    width: np.ndarray  # (n,)
    s: np.ndarray  # (n,) arc length from the segment start
    length: float
    curl: np.ndarray | None = None  # (n,) radians; None: a flat road at every sample
    walls: np.ndarray | None = None  # (n, 2) left, right wall heights; None with curl None


def curls(ctrl: np.ndarray) -> bool:
    """Does a segment's cross-section differ from the flat road with version-1 walls?"""
    if ctrl.shape[1] <= COL_WALL_R:
        return False
    return bool((ctrl[:, COL_CURL] != 0.0).any()
                or (ctrl[:, COL_WALL_L] != DEFAULT_WALLS[0]).any()
                or (ctrl[:, COL_WALL_R] != DEFAULT_WALLS[1]).any())  # fmt: skip


@dataclass
class SegmentPlan:
    """A measured segment, not evaluated yet: where its samples go and how long it is."""

    ctrl: np.ndarray  # (order, 5)
    where: str
    polygon: float  # control polygon length (an upper bound of the arc length)
    index: np.ndarray  # sample parameters on the lattice, t = index / LATTICE
    t_fine: np.ndarray
    s_fine: np.ndarray
    length: float
    chord: float = 0.0  # first to last control point, set by the budget's check

    @property
    def intervals(self) -> int:
        return len(self.index) - 1


def _fine_count(polygon_length: float) -> int:
    # Enough fine points that a fine interval spans a few metres at most.
    need = polygon_length / 3.0
    for count in (65, 129, 257, 513, 1025, 2049):
        if count >= need:
            return count
    return 4097


def sample_segment(ctrl: np.ndarray, where: str = "segment") -> SegmentSamples:
    """Samples of one segment; ctrl is (order, 5): x, y, z, roll (degrees), width, or (order, 8)
    with curl (degrees) and the wall heights too."""
    return evaluate_plan(plan_segment(ctrl, where))


def plan_segment(ctrl: np.ndarray, where: str = "segment") -> SegmentPlan:
    """The measuring pass: length and sample parameters from the fine grid only."""
    pos = ctrl[:, :3]
    legs = pos[1:] - pos[:-1]
    polygon = float(np.sqrt(np.einsum("ij,ij->i", legs, legs)).sum())
    if polygon <= 1e-9:
        raise TrackError(f"{where}: zero length (all its points coincide)")
    order = len(ctrl)
    if order == 2:
        return _plan_straight(ctrl, where, polygon)
    t_f, b0, b1, b2 = fine_basis(order, _fine_count(polygon))
    d1 = b1 @ ctrl
    dp = d1[:, :3]
    speed = np.sqrt(np.einsum("ij,ij->i", dp, dp))
    interior_min = speed[1:-1].min() if len(speed) > 2 else speed.min()
    if interior_min < CUSP_SPEED * polygon:
        raise TrackError(f"{where}: the curve stops and folds back on itself (a cusp)")

    # Arc length on the fine grid (trapezoid rule).
    dt = t_f[1] - t_f[0]
    s_f = np.zeros(len(t_f))
    np.cumsum((speed[1:] + speed[:-1]) * (0.5 * dt), out=s_f[1:])
    length = float(s_f[-1])

    # Turning of the frame per metre: curvature plus roll rate.
    safe = np.maximum(speed, CUSP_SPEED * polygon)
    turning = np.abs(np.radians(d1[:, 3])) / safe  # roll rate
    if order > 2:  # a straight segment has no curvature
        turning += norm(cross(dp, b2 @ pos)) / safe**3
    curling = None
    if ctrl.shape[1] > COL_CURL and (ctrl[:, COL_CURL] != ctrl[0, COL_CURL]).any():
        curling = np.abs(np.radians(d1[:, COL_CURL])) / safe  # curl rate, per metre
    # Samples snap to the parameter lattice afterwards, which can stretch an interval by one
    # lattice step (speed / LATTICE metres): plan that much closer where the curve is fast.
    # (A curve so long and uneven that a lattice step is most of 2 m is left to the spacing
    # rule and the length budget, which say so in their words.)
    lattice_step = np.minimum(speed / LATTICE, MAX_SPACING / 2)
    density = np.maximum(1.0 / (MAX_SPACING - lattice_step), turning / TURN_STEP)
    if curling is not None:
        density = np.maximum(density, curling / CURL_STEP)
    density = np.minimum(density, 1.0 / MIN_SPACING)
    phi = np.concatenate(([0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(s_f))))
    n_int = max(1, int(np.ceil(phi[-1])))
    n_int = min(n_int, LATTICE)  # more would only snap onto the same lattice points
    t = np.interp(np.linspace(0.0, phi[-1], n_int + 1), phi, t_f)
    t[0], t[-1] = 0.0, 1.0

    # Snap to the parameter lattice (1/8192 of the segment): exact curve points from a cached
    # basis. A very long segment with a tight spot could snap two samples together: drop those.
    index = np.rint(t * LATTICE).astype(np.intp)  # t increases: duplicates are neighbours
    keep = np.empty(len(index), dtype=bool)
    keep[0] = True
    np.greater(index[1:], index[:-1], out=keep[1:])
    index = index[keep]
    return SegmentPlan(ctrl, where, polygon, index, t_f, s_f, length)


def _plan_straight(ctrl: np.ndarray, where: str, length: float) -> SegmentPlan:
    """A straight segment: constant speed and roll rate, so the fine grid's measurements are
    known exactly without it (tracks of thousands of straights plan in microseconds each)."""
    turning = abs(np.radians(ctrl[1, 3] - ctrl[0, 3])) / length  # roll rate, per metre
    lattice_step = min(length / LATTICE, MAX_SPACING / 2)
    density = max(1.0 / (MAX_SPACING - lattice_step), turning / TURN_STEP)
    if ctrl.shape[1] > COL_CURL:
        curling = abs(np.radians(ctrl[1, COL_CURL] - ctrl[0, COL_CURL])) / length
        density = max(density, curling / CURL_STEP)
    density = min(density, 1.0 / MIN_SPACING)
    n_int = min(max(1, int(np.ceil(density * length))), LATTICE)
    index = np.unique(np.rint(np.linspace(0.0, 1.0, n_int + 1) * LATTICE).astype(np.intp))
    t_f = np.array([0.0, 1.0])
    return SegmentPlan(ctrl, where, length, index, t_f, t_f * length, length)


def evaluate_plan(plan: SegmentPlan) -> SegmentSamples:
    """The evaluating pass: the curve's values and tangents at the planned samples."""
    ctrl, where, polygon, index = plan.ctrl, plan.where, plan.polygon, plan.index
    pos = ctrl[:, :3]
    t = index / LATTICE
    values, deriv_all = evaluate_lattice(ctrl, index)
    deriv = deriv_all[:, :3]
    norms = np.sqrt(np.einsum("ij,ij->i", deriv, deriv))
    tangent = np.empty_like(deriv)
    ok = norms > CUSP_SPEED * polygon
    tangent[ok] = deriv[ok] / norms[ok, None]
    if not ok[1:-1].all():
        raise TrackError(f"{where}: the curve stops and folds back on itself (a cusp)")
    if not ok.all():  # a handle on top of its joint: the derivative vanishes at that end
        first, last = end_directions(pos)
        if not ok[0]:
            tangent[0] = first
        if not ok[-1]:
            tangent[-1] = last
    s = np.interp(t, plan.t_fine, plan.s_fine)
    curl = walls = None
    if curls(ctrl):  # the Bezier weights keep them in range; clipped against rounding
        curl = np.radians(np.clip(values[:, COL_CURL], 0.0, MAX_CURL))
        walls = np.clip(values[:, COL_WALL_L : COL_WALL_R + 1], 0.0, MAX_WALL)
    return SegmentSamples(
        t=t,
        position=values[:, :3],
        tangent=tangent,
        roll=np.radians(values[:, 3]),
        width=values[:, 4],
        s=s,
        length=plan.length,
        curl=curl,
        walls=walls,
    )
