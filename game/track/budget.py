"""The geometry budget: how much road a track may ask the generator for.

A file of a few hundred bytes can describe a road of thousands of kilometres, or one that is
sampled twenty times a metre for its whole length; without a bound, building it would take
minutes and gigabytes. The budget is checked in two steps, both before the expensive work:

1. from the control polygons alone (`check_controls`): a segment's chord (first to last point)
   is a lower bound of its arc length, so a track whose chords already add up to more than
   the limit is refused without evaluating a single curve;
2. where sampling happens (`Tally`): each segment's exact length and sample count come from
   the sampler's cheap measuring pass, and the running totals are checked before any curve
   is evaluated at its samples, framed, swept or cut into chunks.

The limits fit every sensible track: a 100 km circuit (the ceiling) fits at 1 sample a metre,
more than one and a half times the density of the shipped tracks (about 0.6 a metre; a road is
sampled more densely only in turns tighter than about 25 m or where it rolls faster than about
2° a metre), and so does any segment up to 10 km. Messages name the segment and the figure,
one line each.
"""

from __future__ import annotations

import numpy as np

from .model import MAX_ROLL, Track, TrackError
from .sweep import ARC, TRIS_PER_INTERVAL

MAX_LENGTH = 100_000.0  # metres: the longest track, circuit or sprint
MIN_LENGTH = 4.5  # metres: one car length (the car model is 4.3 m long)
MAX_SEGMENT_LENGTH = 10_000.0  # metres: the sample lattice keeps spacing under 2 m up to here
MAX_SAMPLES = 100_000  # centre-line samples of the whole track
MAX_TRIANGLES = MAX_SAMPLES * TRIS_PER_INTERVAL  # the mesh: one strip of triangles per interval
# A curled cross-section has four times the flat road's triangles a sample: the same mesh budget
MAX_CURLED_SAMPLES = MAX_TRIANGLES // ARC.tris_per_interval


def _km(metres: float) -> str:
    return f"{metres / 1000:.1f}".removesuffix(".0") + " km"  # 280 km, 100.4 km, 0.5 km


def segment_chord(ctrl: np.ndarray) -> float:
    """Distance between a segment's end points: no curve between them is shorter."""
    return float(np.linalg.norm(ctrl[-1, :3] - ctrl[0, :3]))


def check_roll(track: Track, k: int, ctrl: np.ndarray) -> None:
    """Roll within ±MAX_ROLL on segment k: beyond it the angles lose their precision."""
    bad = np.flatnonzero(~(np.abs(ctrl[:, 3]) <= MAX_ROLL))
    if len(bad):
        i = track.segments[k][int(bad[0])]
        raise TrackError(f"points[{i}].roll: must be between {-MAX_ROLL:.0f} and "
                         f"{MAX_ROLL:.0f}, got {ctrl[bad[0], 3]:g}")  # fmt: skip


def check_controls(track: Track, chords: list[float], dirty: list[int]) -> None:
    """Step 1, from the control polygons: refuses a track that is surely over the budget.

    `chords` holds every segment's chord (those of `dirty` just measured); a segment is surely
    too long if its chord is, and the track if the chords already add up to too much.
    """
    for k in dirty:
        if chords[k] > MAX_SEGMENT_LENGTH:
            raise TrackError(f"segments[{k}]: at least {_km(chords[k])} long; a segment may be "
                             f"at most {_km(MAX_SEGMENT_LENGTH)} (split it)")  # fmt: skip
    total = np.cumsum(chords)
    if total[-1] > MAX_LENGTH:
        k = int(np.searchsorted(total, MAX_LENGTH, side="right"))
        raise TrackError(f"segments[{k}]: the track is at least {_km(total[k])} long up to here; "
                         f"a track may be at most {_km(MAX_LENGTH)}")  # fmt: skip


class Tally:
    """Step 2, exact: every segment's length and sample count from the sampler's measuring
    pass, checked against the limits before any segment is evaluated at its samples."""

    def __init__(self, lengths: list[float], counts: list[int]):
        self.lengths = lengths
        self.counts = counts

    def check_segment(self, k: int, length: float) -> None:
        if length > MAX_SEGMENT_LENGTH:
            raise TrackError(f"segments[{k}]: {_km(length)} long; a segment may be at most "
                             f"{_km(MAX_SEGMENT_LENGTH)} (split it)")  # fmt: skip

    def check_totals(self, curled: bool = False) -> None:
        """`curled`: the track has curled cross-sections (a mesh four times as dense)."""
        lengths = np.asarray(self.lengths)
        total = np.cumsum(lengths)
        if total[-1] > MAX_LENGTH:
            k = int(np.searchsorted(total, MAX_LENGTH, side="right"))
            raise TrackError(f"segments[{k}]: the track is {_km(total[k])} long up to here; "
                             f"a track may be at most {_km(MAX_LENGTH)}")  # fmt: skip
        samples = np.cumsum(self.counts)
        most = MAX_CURLED_SAMPLES if curled else MAX_SAMPLES
        if samples[-1] > most:
            k = int(np.searchsorted(samples, most, side="right"))
            which = "a track with curled cross-sections" if curled else "a track"
            raise TrackError(
                f"segments[{k}]: the track needs {samples[k]:,} samples up to here "
                f"({samples[k] / max(total[k], 1e-9):.1f} a metre); {which} may have at most "
                f"{most:,} (fewer tight turns and fast rolls, or a shorter track)"
            )
        if total[-1] < MIN_LENGTH:
            raise TrackError(f"track: {total[-1]:.2f} m long; a track must be at least "
                             f"{MIN_LENGTH} m, one car length")  # fmt: skip
