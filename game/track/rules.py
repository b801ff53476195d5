"""The geometry rules a built track must keep, decided here and nowhere else.

`TrackGeometry` applies them to every segment it builds or rebuilds (an edit is checked only
where it changed the geometry) and refuses the track with a `TrackError` naming the segment,
the place and the figure; `gforce check` reports through the same functions (verify.py), so
the editor, the loader and `check` refuse exactly the same tracks. The rules:

- turning: the frame's up and right vectors turn by at most 30° per metre, joints and the
  closing seam included (consecutive segments share their joint sample, so checking each
  segment's own intervals covers every interval of the track);
- folds: every corner of the cross-section moves forward from one sample to the next (a turn
  tighter than half the width folds the inner edge back over itself);
- spacing: consecutive samples are at most 2 m apart;
- numbers: every vertex is finite.
Cusps, zero-length segments and an odd number of inversions on a circuit are refused where
they are found (sampling and frames); the budget is in budget.py.
"""

from __future__ import annotations

import numpy as np

MAX_TURN_DEG_PER_M = 30.0
MAX_SPACING = 2.0


def turn_rates(position, up, right, closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Degrees per metre that U and R turn between consecutive samples (closed: and back to
    the first)."""
    if closed:
        position, up, right = (np.concatenate((a, a[:1])) for a in (position, up, right))
    dist = np.maximum(np.linalg.norm(np.diff(position, axis=0), axis=1), 1e-9)
    rates = []
    for v in (up, right):
        dots = np.clip(np.einsum("ij,ij->i", v[:-1], v[1:]), -1.0, 1.0)
        rates.append(np.degrees(np.arccos(dots)) / dist)
    return rates[0], rates[1]


def turn_problem(where, s, position, up, right, closed: bool = False) -> str | None:
    """Turning faster than 30°/m anywhere; `where(i)` names sample i, `s` its arc length."""
    ru, rr = turn_rates(position, up, right, closed)
    worst = np.maximum(ru, rr)
    i = int(np.argmax(worst))
    if worst[i] > MAX_TURN_DEG_PER_M:
        return (f"{where(i)} at {s[i]:.1f} m: the track turns {worst[i]:.0f}°/m there "
                f"(at most {MAX_TURN_DEG_PER_M:.0f}°/m): make the turn wider or the roll "
                "change longer")  # fmt: skip
    return None


def spacing_problem(where, s, position, closed: bool = False) -> str | None:
    """Samples more than 2 m apart."""
    pos = np.concatenate((position, position[:1])) if closed else position
    gaps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    i = int(np.argmax(gaps))
    if gaps[i] > MAX_SPACING:
        i = min(i, len(s) - 1)
        return (f"{where(i)} at {s[i]:.1f} m: samples {gaps[i]:.2f} m apart "
                f"(at most {MAX_SPACING:.0f})")  # fmt: skip
    return None


def fold_problem(k: int, s0: float, rings, tangent, s) -> str | None:
    """A cross-section corner that moves backwards from one sample to the next."""
    step = rings[1:] - rings[:-1]  # (n-1, RING, 3)
    ahead = np.einsum("ijk,ik->ij", step, tangent[1:] + tangent[:-1])
    bad = np.flatnonzero((ahead <= 0.0).any(axis=1))
    if len(bad):
        i = int(bad[0])
        return (f"segments[{k}] at {s0 + s[i]:.1f} m: the track folds over itself "
                "(a turn tighter than half its width)")  # fmt: skip
    return None


def finite_problem(k: int, rings) -> str | None:
    if not np.isfinite(rings).all():
        return f"segments[{k}]: its numbers overflow, the geometry cannot be built"
    return None


def segment_problem(k: int, s0: float, samples, up, right, rings) -> str | None:
    """The first rule segment k breaks, or None. `s0` is its arc length from the start."""
    s = samples.s + s0

    def where(_i: int) -> str:
        return f"segments[{k}]"

    return (finite_problem(k, rings)
            or turn_problem(where, s, samples.position, up, right)
            or spacing_problem(where, s, samples.position)
            or fold_problem(k, s0, rings, samples.tangent, samples.s))  # fmt: skip


def first_broken(parts) -> int | None:
    """Index into `parts` of the first segment that breaks a rule, or None; the same tests as
    segment_problem, on all the segments at once (one numpy pass instead of one per segment,
    which matters for tracks of thousands of short segments).

    parts: (samples, up, right, rings) per segment.
    """
    counts = np.array([len(p[0].t) for p in parts])
    ends = np.cumsum(counts)
    pos = np.concatenate([p[0].position for p in parts])
    tangent = np.concatenate([p[0].tangent for p in parts])
    up = np.concatenate([p[1] for p in parts])
    right = np.concatenate([p[2] for p in parts])
    rings = np.concatenate([p[3] for p in parts])
    bad_sample = ~np.isfinite(rings).all(axis=(1, 2))
    seg_of_sample = np.repeat(np.arange(len(parts)), counts)
    inside = np.ones(len(pos) - 1, dtype=bool)  # intervals within one segment
    inside[ends[:-1] - 1] = False
    ru, rr = turn_rates(pos, up, right)
    gaps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    step = rings[1:] - rings[:-1]
    ahead = np.einsum("ijk,ik->ij", step, tangent[1:] + tangent[:-1])
    bad_interval = inside & ((np.maximum(ru, rr) > MAX_TURN_DEG_PER_M) | (gaps > MAX_SPACING)
                             | (ahead <= 0.0).any(axis=1))  # fmt: skip
    first = [seg_of_sample[i] for i in (np.flatnonzero(bad_sample)[:1].tolist()
                                        + np.flatnonzero(bad_interval)[:1].tolist())]  # fmt: skip
    return int(min(first)) if first else None
