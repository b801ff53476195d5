"""Where a drag would break the track, shown while the button is still down.

The document refuses a move that would fold the road or turn it faster than a car can follow
(the rules of gforce.track.rules), and the dragged point stops at the last place that built.
While the cursor stays beyond that place, `would_break` builds the would-be track on the side
(only the segments the move touches, sharing everything else with the real geometry, which it
never changes) and returns the stretches that break a rule, for the renderer to draw in red.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gforce.track import rules
from gforce.track.build import TrackGeometry
from gforce.track.model import TrackError

from .commands import EditRefused

LIFT = 0.4  # metres above the road, so the marks are not buried in it
MARK_EVERY = 4.0  # metres between the red markers along a broken stretch


def broken_intervals(samples, up, right, rings) -> np.ndarray:
    """(n-1,) True where the interval from sample i to i+1 breaks a rule: turning faster than
    the car can follow, a cross-section corner moving backwards (a fold), or no numbers."""
    ru, rr = rules.turn_rates(samples.position, up, right)
    step = rings[1:] - rings[:-1]
    ahead = np.einsum("ijk,ik->ij", step, samples.tangent[1:] + samples.tangent[:-1])
    finite = np.isfinite(rings).all(axis=(1, 2))
    return ((np.maximum(ru, rr) > rules.MAX_TURN_DEG_PER_M) | (ahead <= 0.0).any(axis=1)
            | ~(finite[1:] & finite[:-1]))  # fmt: skip


@dataclass
class Warnings:
    """The broken stretches of a would-be track: line pairs (a0, b0, a1, b1, ...) along them
    and markers spaced along them, all just above the road."""

    pairs: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    marks: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def __bool__(self) -> bool:
        return len(self.pairs) > 0


class _Trial(TrackGeometry):
    """A rebuild on the side: it starts from the real geometry's segments (a rebuild copies
    before it writes), records the broken stretches instead of refusing them, and leaves the
    segments' arc-length offsets, which belong to the real geometry, alone."""

    def __init__(self, geometry: TrackGeometry):  # no build: it borrows the built segments
        self.track = geometry.track
        self.segments = list(geometry.segments)
        self._originals = set()
        self.pairs: list[np.ndarray] = []
        self.marks: list[np.ndarray] = []

    def _check_rules(self, swept: set[int]) -> None:
        for k in sorted(swept):
            g = self.segments[k]
            bad = broken_intervals(g.samples, g.up, g.right, g.rings)
            if not bad.any():
                continue
            i = np.flatnonzero(bad)
            lifted = g.samples.position + g.up * LIFT
            self.pairs.append(np.stack((lifted[i], lifted[i + 1]), axis=1).reshape(-1, 3))
            s = g.samples.s[i]
            keep = np.concatenate(([True], np.diff(np.floor(s / MARK_EVERY)) > 0))
            self.marks.append(lifted[i[keep]])

    def _update_offsets(self) -> None:
        pass

    def warnings(self) -> Warnings:
        if not self.pairs:
            return Warnings()
        return Warnings(np.concatenate(self.pairs), np.concatenate(self.marks))


def would_break(geometry: TrackGeometry, command) -> Warnings | None:
    """What `command` (a move) would break: empty Warnings when the track would build, None
    when it is refused for a reason with no place on the track (a joint that cannot stay
    smooth, the geometry budget). The track and the geometry are left as they were."""
    track = geometry.track
    try:
        command.do(track)
    except EditRefused:
        return None
    try:
        trial = _Trial(geometry)
        trial.rebuild(command.dirty(track))
    except (TrackError, MemoryError):
        return None
    finally:
        command.undo(track)
    return trial.warnings()
