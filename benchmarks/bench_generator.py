"""Generator benchmark: `python benchmarks/bench_generator.py [TRACK]`.

Measures, in the same run and on the same data:
- rebuilding one segment of order 4 and of order 8 inside the default track,
- building the whole default track,
against the original 2012 algorithm (benchmarks/original.py: recursive De Casteljau per sample
and the per-sample quaternion nudge) with the same number of samples, and curve evaluation
against the `bezier` library's `evaluate_multi`. Prints a table of medians and ratios, and
whether the targets of issue 2 hold.

Cross-sections (issue 10): the same segment rebuild and whole build on the same track with every
point curled (a half-pipe, and curl running 0 → 360 → 0 round the track), against the flat road,
measured interleaved in the same run; target: a curled segment within 1.5× of a flat one.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.original import original_segment_mesh  # noqa: E402
from gforce.track import bezier  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.model import TrackPoint  # noqa: E402
from gforce.track.trackfile import load_track  # noqa: E402
from tests.track_strategies import elevate  # noqa: E402


def median_ms(fn, repeat: int, warmup: int = 3) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def with_order(track, k: int, order: int):
    """A copy of track whose segment k is degree-elevated to `order` (the same curve)."""
    tr = track.copy()
    seg = tr.segments[k]
    ctrl = elevate(tr.segment_controls(k), order)
    new_ids = []
    for row in ctrl[1:-1]:
        tr.points.append(TrackPoint(tuple(float(v) for v in row[:3]), float(row[3]),
                                    float(row[4])))  # fmt: skip
        new_ids.append(len(tr.points) - 1)
    tr.segments[k] = [seg[0], *new_ids, seg[-1]]
    # the old interior points are no longer used: keep the track valid by reusing them last
    unused = set(seg[1:-1])
    remap, points = {}, []
    for i, p in enumerate(tr.points):
        if i not in unused:
            remap[i] = len(points)
            points.append(p)
    tr.points = points
    tr.segments = [[remap[i] for i in s] for s in tr.segments]
    tr.checkpoints = [remap[i] for i in tr.checkpoints]
    return tr


def pick_cubic(track) -> int:
    return next(k for k, s in enumerate(track.segments) if len(s) == 4)


def paired_ms(fn_a, fn_b, repeat: int, warmup: int = 3) -> tuple[float, float]:
    """Medians of two functions timed alternately, so both see the same machine load."""
    for _ in range(warmup):
        fn_a()
        fn_b()
    times_a, times_b = [], []
    for _ in range(repeat):
        for fn, times in ((fn_a, times_a), (fn_b, times_b)):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
    return statistics.median(times_a) * 1e3, statistics.median(times_b) * 1e3


def curled(track, curl_of):
    """A copy of track whose point i has curl curl_of(i / points) degrees (walls as they are)."""
    tr = track.copy()
    for i, p in enumerate(tr.points):
        p.curl = float(curl_of(i / len(tr.points)))
    return tr


def cross_section_rows(track, repeat: int) -> list[tuple[str, float, float, bool]]:
    """(case, curled ms, flat ms, target met) for the curled variants of track."""
    k = pick_cubic(track)
    flat = TrackGeometry(track)
    rows = []
    for name, curl_of in (("half-pipe (curl 180)", lambda u: 180.0),
                          ("road → tube → road", lambda u: 180.0 - 180.0 * np.cos(2 * np.pi * u))):
        tr = curled(track, curl_of)
        geom = TrackGeometry(tr)
        ours, base = paired_ms(lambda geom=geom: geom.rebuild({k}), lambda: flat.rebuild({k}),
                               repeat)  # fmt: skip
        samples = len(geom.segments[k].samples.t)
        rows.append((f"one segment, {name} ({samples} samples)", ours, base, ours <= 1.5 * base))
        ours, base = paired_ms(lambda tr=tr: TrackGeometry(tr), lambda: TrackGeometry(track),
                               max(5, repeat // 20))  # fmt: skip
        rows.append((f"whole track, {name}", ours, base, True))
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("track", nargs="?", default=str(ROOT / "tracks" / "default.trk"))
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args()
    track = load_track(args.track)
    rows = []

    k = pick_cubic(track)
    for order in (4, 8):
        tr = track if order == 4 else with_order(track, k, order)
        geom = TrackGeometry(tr)
        ours = median_ms(lambda geom=geom: geom.rebuild({k}), args.repeat)
        ctrl = tr.segment_controls(k)
        samples = len(geom.segments[k].samples.t) - 1
        base = median_ms(lambda ctrl=ctrl, n=samples: original_segment_mesh(ctrl, n), 5, 1)
        rows.append((f"one segment, order {order} ({samples + 1} samples)", ours, base,
                     "original", ours <= 0.5))  # fmt: skip

    geom = TrackGeometry(track)
    ours = median_ms(lambda: TrackGeometry(track), max(10, args.repeat // 10))
    counts = [len(g.samples.t) - 1 for g in geom.segments]
    ctrls = [track.segment_controls(i) for i in range(len(track.segments))]

    def original_all():
        for c, n in zip(ctrls, counts, strict=True):
            original_segment_mesh(c, n)

    base = median_ms(original_all, 3, 0)
    rows.append((f"whole track ({geom.length:.0f} m, {sum(counts)} samples)", ours, base,
                 "original", ours <= 50.0))  # fmt: skip

    import bezier as bezier_lib

    t = np.arange(0, bezier.LATTICE + 1, 32)  # 257 lattice parameters
    for order in (4, 8):
        ctrl = np.random.default_rng(order).uniform(-100, 100, (order, 5))
        curve = bezier_lib.Curve(np.asfortranarray(ctrl.T), degree=order - 1)
        params = t / bezier.LATTICE
        assert np.allclose(bezier.values_at(ctrl, t).T, curve.evaluate_multi(params))
        ours = median_ms(lambda ctrl=ctrl: bezier.values_at(ctrl, t), args.repeat * 5)
        base = median_ms(lambda c=curve, p=params: c.evaluate_multi(p), args.repeat * 5)
        rows.append((f"curve evaluation, order {order}, 257 params", ours, base,
                     "bezier.evaluate_multi", ours <= base))  # fmt: skip

    print(f"{'case':<44} {'ours ms':>10} {'baseline ms':>12} {'speed-up':>9}  baseline")
    ok = True
    for name, ours, base, label, target in rows:
        speed = base / ours
        if label == "original":
            target = target and speed >= 100
        ok &= target
        print(f"{name:<44} {ours:>10.4f} {base:>12.4f} {speed:>8.1f}x  {label}"
              f"  {'ok' if target else 'MISSES TARGET'}")  # fmt: skip
    print("targets: one segment <= 0.5 ms, whole track <= 50 ms, >= 100x the original, "
          "curve evaluation no slower than bezier:", "all met" if ok else "NOT met")

    print(f"\n{'cross-sections, same run, interleaved':<44} {'curled ms':>10} {'flat ms':>12} "
          f"{'ratio':>9}")  # fmt: skip
    curl_ok = True
    for name, ours, base, target in cross_section_rows(track, args.repeat):
        curl_ok &= target
        print(f"{name:<44} {ours:>10.4f} {base:>12.4f} {ours / base:>8.2f}x"
              f"  {'' if 'whole' in name else 'ok' if target else 'MISSES TARGET'}")  # fmt: skip
    print("target: a curled segment rebuilds within 1.5x of a flat one:",
          "met" if curl_ok else "NOT met")
    return 0 if ok and curl_ok else 1


if __name__ == "__main__":
    sys.exit(main())
