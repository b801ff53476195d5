"""Track model → centre line, frames, mesh and chunks, with per-segment regeneration.

`TrackGeometry(track)` builds everything; `rebuild(dirty)` rebuilds only the given segments
(plus, where a joint is steeper than 45°, the neighbours whose carried frame runs through it),
so an edit costs the edited segments, not the whole track. A full build and any sequence of
incremental rebuilds give the same result: the frames are a function of the track alone.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from . import frames
from .chunks import Chunk, make_chunks
from .model import Track, TrackError
from .sampling import SegmentSamples, sample_segment
from .sweep import Mesh, sweep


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


class TrackGeometry:
    def __init__(self, track: Track):
        self.track = track
        self.segments: list[SegmentGeometry] = []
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
        """Rebuild the given segments (None: everything); returns the segments re-meshed."""
        n = len(self.track.segments)
        if dirty is None or n != len(self.segments):
            return self._build_all()
        dirty = {k % n for k in dirty}
        if not dirty:
            return set()
        old_steep = self._joint_steepness()
        fresh = {k: self._sample(k) for k in sorted(dirty)}  # all or nothing if one is refused
        for k, g in fresh.items():
            self.segments[k] = g
        frame_dirty = set(dirty)
        for k in dirty:
            for j in (k, k + 1):  # joint j sits between segment j-1 and segment j
                touched = self._fix_joint(j)
                frame_dirty.update(touched)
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
            self._sweep(k)
        self._update_offsets()
        return changed

    def centerline(self) -> Centerline:
        n = len(self.segments)
        keep_last = [not self.closed and k == n - 1 for k in range(n)]
        parts = []
        for k, g in enumerate(self.segments):
            end = None if keep_last[k] else -1
            sm = g.samples
            parts.append((sm.s[:end] + g.s_start, sm.position[:end], sm.tangent[:end],
                          g.up[:end], g.right[:end], np.degrees(sm.roll[:end]), sm.width[:end],
                          np.full(len(sm.s[:end]), k)))  # fmt: skip
        cols = [np.concatenate([p[i] for p in parts]) for i in range(8)]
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
    def _sample(self, k: int, ctrl: np.ndarray | None = None) -> SegmentGeometry:
        ctrl = self.track.segment_controls(k) if ctrl is None else ctrl
        samples = sample_segment(ctrl, f"segments[{k}]")
        return SegmentGeometry(samples, samples.tangent[0].copy(), samples.tangent[-1].copy(),
                               key=ctrl.tobytes())  # fmt: skip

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
            g.samples.tangent[end] = raw
            return {k}
        a, b = self.segments[pair[0]], self.segments[pair[1]]
        t = a.raw_end + b.raw_start
        t /= np.linalg.norm(t)
        touched = set()
        if not np.array_equal(a.samples.tangent[-1], t):
            touched.add(pair[0])
        if not np.array_equal(b.samples.tangent[0], t):
            touched.add(pair[1])
        a.samples.tangent[-1] = t
        b.samples.tangent[0] = t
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

    def _store(self, window: list[int], base_right, signs, tangent, roll) -> None:
        right, up = frames.apply_roll(tangent, base_right, roll)
        off = 0
        for k in window:
            g = self.segments[k]
            m = len(g.samples.t)
            g.right = right[off : off + m].copy()
            g.up = up[off : off + m].copy()
            g.base_sign = signs[off : off + m].copy()
            off += m - 1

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
        old = [(g.right, g.up) for g in self.segments]
        window = list(range(n))
        tangent, pos, roll = self._concat(window)
        if self.closed:  # the last sample is the seam again: solve without it, then copy
            base_right, signs = frames.base_frames_cyclic(tangent[:-1], pos[:-1])
            base_right = np.concatenate((base_right, base_right[:1]))
            signs = np.concatenate((signs, signs[:1]))
        else:
            base_right, signs, _ = frames.base_frames(tangent, pos, 1)
        self._store(window, base_right, signs, tangent, roll)
        changed = set(must_sweep)
        for k, g in enumerate(self.segments):
            r, u = old[k]
            if g.mesh is None or r is None or not (
                np.array_equal(r, g.right) and np.array_equal(u, g.up)
            ):
                changed.add(k)
        for k in sorted(changed):
            self._sweep(k)
        self._update_offsets()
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
        fresh: set[int] = set()
        segments = []
        for k in range(n):
            ctrl = self.track.segment_controls(k)
            pool = spare.get(ctrl.tobytes())
            if pool:
                segments.append(pool.pop())
            else:
                segments.append(self._sample(k, ctrl))
                fresh.add(k)
        self.segments = segments
        for j in range(n + 1):
            fresh |= self._fix_joint(j)
        for k, g in enumerate(self.segments):
            if g.caps != self._caps(k):
                fresh.add(k)
            for c in g.chunks or ():
                c.segment = k
        return self._solve_all(fresh)

    def _caps(self, k: int) -> tuple[bool, bool]:
        return (not self.closed and k == 0, not self.closed and k == len(self.segments) - 1)

    def _sweep(self, k: int) -> None:
        g = self.segments[k]
        sm = g.samples
        g.caps = self._caps(k)
        g.mesh, g.rings = sweep(sm.position, g.right, g.up, sm.width, sm.s, *g.caps)
        g.chunks = make_chunks(k, g.rings, sm.s, sm.width)

    def _update_offsets(self) -> None:
        lengths = np.array([g.samples.length for g in self.segments])
        starts = np.concatenate(([0.0], np.cumsum(lengths)[:-1]))
        for g, s0 in zip(self.segments, starts.tolist(), strict=True):
            g.s_start = s0


def build_track(track: Track) -> TrackGeometry:
    return TrackGeometry(track)
