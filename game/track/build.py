"""Track model → centre line, frames, mesh and chunks, with per-segment regeneration.

`TrackGeometry(track)` builds everything; `rebuild(dirty)` rebuilds only the given segments
(plus, where a joint is steeper than 45°, the neighbours whose carried frame runs through it),
so an edit costs the edited segments, not the whole track. A full build and any sequence of
incremental rebuilds give the same result: the frames are a function of the track alone.

The cross-section is the flat road while every point of the track keeps the flat road and the
version-1 walls (the version-1 mesh, exactly), and the curled profile (profile.py) at every
sample of every segment as soon as one point curls or changes a wall: rings of one track all
share one layout so they connect. The first such edit (and the last one undone) re-sweeps every
segment once; the frames do not change.

Both refuse a track they cannot build with a one-line `TrackError`: over the geometry budget
(budget.py, checked before any heavy work), breaking a geometry rule (rules.py, checked on
every segment that was rebuilt), a cusp, or a circuit that comes back upside down. A refused
rebuild changes nothing: the work happens on copies of the segments it touches (copy on
write), and only a rebuild that passed every check replaces them.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from . import budget, frames, rules
from .chunks import Chunk, make_chunks
from .model import DEFAULT_WALLS, Track, TrackError
from .profile import Layout
from .sampling import SegmentPlan, SegmentSamples, curls, evaluate_plan, plan_segment
from .sweep import ARC, FLAT, Mesh, sweep


@dataclass
class SegmentGeometry:
    samples: SegmentSamples  # joint tangents are the average of both segments' end tangents
    raw_start: np.ndarray  # the segment's own end tangents, before averaging
    raw_end: np.ndarray
    right: np.ndarray | None = None  # (n, 3) final frame, roll applied
    up: np.ndarray | None = None
    base_sign: np.ndarray | None = None  # (n,) +1 upright, -1 inverted, 0 steep
    mesh: Mesh | None = None
    rings: np.ndarray | None = None  # (n, RING, 3) float64
    chunks: list[Chunk] | None = None
    s_start: float = 0.0
    key: bytes = b""  # the exact control values it was built from (reused after structure edits)
    caps: tuple[bool, bool] = (False, False)  # end caps in its mesh: (start, end)
    chord: float = 0.0  # first to last control point: the budget's lower bound of its length
    intervals: int = 0  # sample intervals, for the budget
    curled: bool = False  # its control values leave the flat road or the version-1 walls
    layout: Layout | None = None  # the cross-section its mesh was swept with


@dataclass
class Centerline:
    closed: bool
    length: float
    s: np.ndarray
    position: np.ndarray
    tangent: np.ndarray
    up: np.ndarray
    right: np.ndarray
    roll: np.ndarray  # degrees
    width: np.ndarray
    segment: np.ndarray
    curl: np.ndarray  # degrees
    walls: np.ndarray  # (n, 2) left, right wall heights, metres


class TrackGeometry:
    def __init__(self, track: Track):
        self.track = track
        self.segments: list[SegmentGeometry] = []
        self._originals: set[int] = set()  # ids of the segments a rebuild must not modify
        self.rebuild(None)

    # --- public -----------------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        return self.track.closed

    @property
    def length(self) -> float:
        last = self.segments[-1]
        return last.s_start + last.samples.length

    def chunks(self) -> list[Chunk]:
        return [c for g in self.segments for c in g.chunks]

    def rebuild(self, dirty: Iterable[int] | None) -> set[int]:
        """Rebuild the given segments (None: everything); returns the segments re-meshed.

        All or nothing: on a TrackError (or any other exception) the geometry is exactly what
        it was before the call, the same segment objects with the same arrays.
        """
        before = self.segments
        self._originals = {id(g) for g in before}
        self.segments = list(before)
        try:
            with np.errstate(all="ignore"):  # absurd values are refused, never warned about
                changed = self._rebuild(dirty)
        except MemoryError:
            self.segments = before
            raise TrackError("track: too big to build: out of memory") from None
        except BaseException:
            self.segments = before
            raise
        finally:
            self._originals = set()
        self._update_offsets()
        if dirty is None or len(self.segments) != len(before):
            for k, g in enumerate(self.segments):
                for c in g.chunks:  # a kept segment may have moved in a structural edit
                    c.segment = k
        return changed

    def _rebuild(self, dirty: Iterable[int] | None) -> set[int]:
        n = len(self.track.segments)
        if dirty is None or n != len(self.segments):
            return self._build_all()
        dirty = {k % n for k in dirty}
        if not dirty:
            return set()
        old_steep = self._joint_steepness()
        plans = self._plan(sorted(dirty), {})
        for k, plan in plans.items():  # every dirty segment was measured and fits the budget
            self.segments[k] = self._evaluate(plan)
        frame_dirty = set(dirty)
        for k in dirty:
            for j in (k, k + 1):  # joint j sits between segment j-1 and segment j
                touched = self._fix_joint(j)
                frame_dirty.update(touched)
        layout = self._layout()
        stale = {k for k, g in enumerate(self.segments)
                 if g.layout is not None and g.layout is not layout}  # fmt: skip
        if stale:  # the track started or stopped curling: every segment gets the other profile
            return self._solve_all(frame_dirty | stale)
        new_steep = self._joint_steepness()
        steep = old_steep | new_steep
        windows = self._windows(frame_dirty, steep)
        if windows is None:
            return self._solve_all(frame_dirty)
        changed: set[int] = set()
        for window in windows:
            if not self._solve_window(window):
                return self._solve_all(frame_dirty | changed)
            changed.update(window)
        for k in sorted(changed):
            self._sweep(k, layout)
        self._check_rules(changed)
        return changed

    def centerline(self) -> Centerline:
        n = len(self.segments)
        keep_last = [not self.closed and k == n - 1 for k in range(n)]
        parts = []
        for k, g in enumerate(self.segments):
            end = None if keep_last[k] else -1
            sm = g.samples
            curl, walls = _cross_section(sm)
            parts.append((sm.s[:end] + g.s_start, sm.position[:end], sm.tangent[:end],
                          g.up[:end], g.right[:end], np.degrees(sm.roll[:end]), sm.width[:end],
                          np.full(len(sm.s[:end]), k), np.degrees(curl[:end]),
                          walls[:end]))  # fmt: skip
        cols = [np.concatenate([p[i] for p in parts]) for i in range(10)]
        return Centerline(self.closed, self.length, *cols)

    def mesh(self) -> Mesh:
        """The whole track as one mesh; v is the arc length in metres from the start line."""
        meshes = []
        for g in self.segments:
            m = g.mesh
            uv = m.uv.copy()
            uv[:, 1] += np.float32(g.s_start)
            meshes.append(Mesh(m.positions, m.normals, uv, m.material, m.indices))
        return Mesh.concatenate(meshes)

    # --- stages -----------------------------------------------------------------------------
    def _plan(self, todo: list[int], ctrls: dict[int, np.ndarray]) -> dict[int, SegmentPlan]:
        """Measure the segments in `todo` and check the whole track against the budget before
        anything is evaluated: first from the control polygons, then from the measured
        lengths and sample counts (the other segments' figures are those already built)."""
        track = self.track
        for k in todo:
            ctrl = ctrls.get(k)
            if ctrl is None:
                ctrl = ctrls[k] = track.segment_controls(k)
            budget.check_roll(track, k, ctrl)
        chords = [g.chord for g in self.segments]
        for k in todo:
            chords[k] = budget.segment_chord(ctrls[k])
        budget.check_controls(track, chords, todo)
        lengths = [g.samples.length for g in self.segments]
        counts = [g.intervals for g in self.segments]
        tally = budget.Tally(lengths, counts)
        plans = {}
        for k in todo:
            plan = plans[k] = plan_segment(ctrls[k], f"segments[{k}]")
            plan.chord = chords[k]
            tally.check_segment(k, plan.length)
            lengths[k], counts[k] = plan.length, plan.intervals
        fresh = set(todo)  # the others' flags are those already built
        curled = (any(curls(ctrls[k]) for k in todo)
                  or any(g.curled for k, g in enumerate(self.segments)
                         if k not in fresh))  # fmt: skip
        tally.check_totals(curled)
        return plans

    def _evaluate(self, plan: SegmentPlan) -> SegmentGeometry:
        samples = evaluate_plan(plan)
        return SegmentGeometry(samples, samples.tangent[0].copy(), samples.tangent[-1].copy(),
                               key=plan.ctrl.tobytes(), chord=plan.chord,
                               intervals=plan.intervals, curled=curls(plan.ctrl))  # fmt: skip

    def _layout(self) -> Layout:
        """The track's cross-section layout: curled as soon as one segment curls."""
        return ARC if any(g.curled for g in self.segments) else FLAT

    def _own(self, k: int) -> SegmentGeometry:
        """Segment k, safe to modify: a segment the geometry had before this rebuild is
        copied first (its tangents too, the one array modified in place), so a refused
        rebuild can put the originals back untouched."""
        g = self.segments[k]
        if id(g) in self._originals:
            g = replace(g, samples=replace(g.samples, tangent=g.samples.tangent.copy()))
            self.segments[k] = g
        return g

    def _check_rules(self, swept: set[int]) -> None:
        """The geometry rules on every segment swept in this rebuild (the others did not
        change), with arc lengths measured from the start as the track now stands."""
        if not swept:
            return
        ks = sorted(swept)
        # each profile corner once: an edge's second vertex is the next edge's first
        parts = [(g.samples, g.up, g.right, g.rings[:, 0::2])
                 for g in (self.segments[k] for k in ks)]  # fmt: skip
        bad = rules.first_broken(parts)
        if bad is None:
            return
        k = ks[bad]
        s0 = float(sum(g.samples.length for g in self.segments[:k]))
        problem = rules.segment_problem(k, s0, *parts[bad])
        raise TrackError(problem or f"segments[{k}]: breaks a geometry rule")

    def _joint_pair(self, j: int) -> tuple[int, int] | None:
        """(segment before, segment after) joint j, or None at an open end."""
        n = len(self.segments)
        if self.closed:
            return (j - 1) % n, j % n
        if j <= 0 or j >= n:
            return None
        return j - 1, j

    def _fix_joint(self, j: int) -> set[int]:
        """Give both sides of joint j one tangent; return segments whose end tangent changed."""
        pair = self._joint_pair(j)
        if pair is None:  # an open end keeps the segment's own tangent (it may have been a joint)
            k = 0 if j <= 0 else len(self.segments) - 1
            g = self.segments[k]
            end, raw = (0, g.raw_start) if j <= 0 else (-1, g.raw_end)
            if np.array_equal(g.samples.tangent[end], raw):
                return set()
            self._own(k).samples.tangent[end] = raw
            return {k}
        ka, kb = pair
        t = self.segments[ka].raw_end + self.segments[kb].raw_start
        t /= np.linalg.norm(t)
        touched = set()
        if not np.array_equal(self.segments[ka].samples.tangent[-1], t):
            self._own(ka).samples.tangent[-1] = t
            touched.add(ka)
        if not np.array_equal(self.segments[kb].samples.tangent[0], t):
            self._own(kb).samples.tangent[0] = t
            touched.add(kb)
        return touched

    def _joint_steepness(self) -> np.ndarray:
        """steep[j] for joint j at the start of segment j (open ends count as level)."""
        ty = np.fromiter((g.samples.tangent[0, 1] for g in self.segments), float)
        out = np.abs(ty) > frames.SIN45
        if not self.closed:
            out[0] = False
        return out

    def _windows(self, frame_dirty: set[int], steep: np.ndarray) -> list[list[int]] | None:
        """Runs of segments joined by steep joints around the dirty ones; None: solve all.

        A window ends at level joints (or the open ends), where the frame is known from the
        neighbours. A window through a steep seam of a circuit touches the point where the
        circuit's inversion state is anchored, so the whole track is solved instead.
        """
        n = len(self.segments)
        covered: set[int] = set()
        windows = []
        for k in sorted(frame_dirty):
            if k in covered:
                continue
            lo, hi = k, k
            while steep[lo % n] and (self.closed or lo > 0) and hi - lo < n:
                lo -= 1
            while steep[(hi + 1) % n] and (self.closed or hi + 1 < n) and hi - lo < n:
                hi += 1
            if self.closed and (lo < 0 or hi >= n or hi - lo >= n):
                return None
            window = list(range(lo, hi + 1))
            covered.update(window)
            windows.append(window)
        return windows

    def _concat(self, window: list[int]):
        segs = [self.segments[k] for k in window]
        parts_t = [g.samples.tangent[:-1] for g in segs] + [segs[-1].samples.tangent[-1:]]
        parts_p = [g.samples.position[:-1] for g in segs] + [segs[-1].samples.position[-1:]]
        parts_r = [g.samples.roll[:-1] for g in segs] + [segs[-1].samples.roll[-1:]]
        return np.concatenate(parts_t), np.concatenate(parts_p), np.concatenate(parts_r)

    def _store(self, window: list[int], base_right, signs, tangent, roll) -> set[int]:
        """The window's frames into its segments; returns the segments whose frames changed
        (the others are kept as they are, objects and all)."""
        right, up = frames.apply_roll(tangent, base_right, roll)
        segs = [self.segments[k] for k in window]
        counts = np.array([len(g.samples.t) for g in segs])
        offsets = np.concatenate(([0], np.cumsum(counts[:-1] - 1)))  # joints are shared
        same = self._same_frames(segs, counts, offsets, right, up, signs)
        changed = set()
        for k, off, m, keep in zip(window, offsets.tolist(), counts.tolist(), same, strict=True):
            if keep:
                continue  # the same frames: keep the segment as it is
            g = self._own(k)
            g.right = right[off : off + m].copy()
            g.up = up[off : off + m].copy()
            g.base_sign = signs[off : off + m].copy()
            changed.add(k)
        return changed

    @staticmethod
    def _same_frames(segs, counts, offsets, right, up, signs) -> list[bool]:
        """Per segment: are its stored frames exactly these? One pass over the window (a
        structural rebuild asks this of every segment of the track)."""
        known = [g.right is not None for g in segs]
        if not any(known):
            return known
        have = [g for g, ok in zip(segs, known, strict=True) if ok]
        spans = zip(offsets.tolist(), counts.tolist(), known, strict=True)
        idx = np.concatenate([np.arange(o, o + m) for o, m, ok in spans if ok])
        eq = ((np.concatenate([g.right for g in have]) == right[idx]).all(axis=1)
              & (np.concatenate([g.up for g in have]) == up[idx]).all(axis=1)
              & (np.concatenate([g.base_sign for g in have]) == signs[idx]))  # fmt: skip
        starts = np.concatenate(([0], np.cumsum([len(g.samples.t) for g in have])[:-1]))
        same_known = iter(np.logical_and.reduceat(eq, starts).tolist())
        return [next(same_known) if ok else False for ok in known]

    def _solve_window(self, window: list[int]) -> bool:
        """Frames for one window; False when the inversion state after it changed."""
        n = len(self.segments)
        first, last = window[0], window[-1]
        before = self._joint_pair(first)
        if before is None:
            start_sign = 1
        else:
            prev = self.segments[before[0]]
            start_sign = int(prev.base_sign[-1]) if prev.base_sign is not None else 1
            if self.closed and first == 0:
                start_sign = 1  # the seam is level here: the circuit starts upright
        tangent, pos, roll = self._concat(window)
        base_right, signs, end_sign = frames.base_frames(tangent, pos, start_sign)
        after = self._joint_pair(last + 1)
        if after is not None:
            if self.closed and (last + 1) % n == 0:
                expected = 1  # back at a level seam: the circuit must end upright
            else:
                nxt = self.segments[after[1]].base_sign
                expected = int(nxt[0]) if nxt is not None else end_sign
            if expected != end_sign:
                return False
        self._store(window, base_right, signs, tangent, roll)
        return True

    def _solve_all(self, must_sweep: set[int]) -> set[int]:
        n = len(self.segments)
        window = list(range(n))
        tangent, pos, roll = self._concat(window)
        if self.closed:  # the last sample is the seam again: solve without it, then copy
            base_right, signs = frames.base_frames_cyclic(tangent[:-1], pos[:-1])
            base_right = np.concatenate((base_right, base_right[:1]))
            signs = np.concatenate((signs, signs[:1]))
        else:
            base_right, signs, _ = frames.base_frames(tangent, pos, 1)
        changed = set(must_sweep) | self._store(window, base_right, signs, tangent, roll)
        layout = self._layout()
        changed |= {k for k, g in enumerate(self.segments)
                    if g.mesh is None or g.layout is not layout}  # fmt: skip
        for k in sorted(changed):
            self._sweep(k, layout)
        self._check_rules(changed)
        return changed

    def _build_all(self) -> set[int]:
        """Everything, after a structural edit: segments whose control values did not change
        keep their samples, and keep their mesh and chunks when their frames did not change,
        so inserting or deleting a segment costs about what an edit of one segment costs."""
        n = len(self.track.segments)
        if n == 0:
            raise TrackError("segments: a track needs at least one segment")
        spare: dict[bytes, list[SegmentGeometry]] = {}
        for g in self.segments:
            spare.setdefault(g.key, []).append(g)
        ctrls = {k: self.track.segment_controls(k) for k in range(n)}
        segments: list[SegmentGeometry | None] = []
        for k in range(n):
            pool = spare.get(ctrls[k].tobytes())
            segments.append(pool.pop() if pool else None)
        fresh = {k for k, g in enumerate(segments) if g is None}
        # Stand-ins with no length for the new segments while the budget is checked.
        self.segments = [g or _EMPTY for g in segments]
        plans = self._plan(sorted(fresh), ctrls)
        for k, plan in plans.items():
            self.segments[k] = self._evaluate(plan)
        for j in range(n + 1):
            fresh |= self._fix_joint(j)
        for k, g in enumerate(self.segments):
            if g.caps != self._caps(k):
                fresh.add(k)
        return self._solve_all(fresh)

    def _caps(self, k: int) -> tuple[bool, bool]:
        return (not self.closed and k == 0, not self.closed and k == len(self.segments) - 1)

    def _sweep(self, k: int, layout: Layout) -> None:
        g = self._own(k)
        sm = g.samples
        g.caps = self._caps(k)
        section = _cross_section(sm) if layout is ARC else (None, None)
        g.mesh, g.rings = sweep(sm.position, g.right, g.up, sm.width, sm.s, *g.caps, *section)
        g.layout = layout
        g.chunks = make_chunks(k, g.rings, sm.s, sm.width, layout)

    def _update_offsets(self) -> None:
        lengths = np.array([g.samples.length for g in self.segments])
        starts = np.concatenate(([0.0], np.cumsum(lengths)[:-1]))
        for g, s0 in zip(self.segments, starts.tolist(), strict=True):
            g.s_start = s0


def _cross_section(sm: SegmentSamples) -> tuple[np.ndarray, np.ndarray]:
    """(curl radians (n,), walls (n, 2)) of the samples; a flat segment's are the defaults."""
    if sm.curl is not None:
        return sm.curl, sm.walls
    n = len(sm.t)
    return np.zeros(n), np.broadcast_to(np.array(DEFAULT_WALLS, dtype=float), (n, 2))


_NO_SAMPLES = SegmentSamples(*(np.zeros((0, 3)) for _ in range(6)), length=0.0)
_EMPTY = SegmentGeometry(_NO_SAMPLES, np.zeros(3), np.zeros(3))


def measure(track: Track) -> tuple[float, int]:
    """(length in metres, sample intervals) of the track, after checking it against the
    geometry budget, without building it: the budget's first steps alone (TrackError)."""
    probe = TrackGeometry.__new__(TrackGeometry)
    probe.track = track
    probe.segments = [_EMPTY] * len(track.segments)
    if not probe.segments:
        raise TrackError("segments: a track needs at least one segment")
    plans = probe._plan(list(range(len(track.segments))), {})
    return sum(p.length for p in plans.values()), sum(p.intervals for p in plans.values())


def build_track(track: Track) -> TrackGeometry:
    return TrackGeometry(track)
