"""Geometry budget benchmark: `python benchmarks/bench_budget.py [--repeat N]`.

Builds the worst tracks the budget lets through (100 km circuits, a circuit winding in tight
banked turns all the way, fast roll up to the sample limit, an order-16 helix of 9,999 points
at the far corner of the coordinate range, 9,999 straight segments) and times what `gforce
check` does with them (load, build, check), each in a fresh process so its peak memory is its
own; then the same for files the budget refuses. Every figure is also given as a ratio to
tracks/default.trk measured in the same run. Targets: an accepted track within a few seconds
and a few hundred MB (here: 10 s, 1 GB); a refusal within 1 s. Exit code 0 when all hold.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

TARGET_S, TARGET_MB, TARGET_REFUSAL_S = 10.0, 1024.0, 1.0


def _circle(radius, joints, roll=0.0, centre=(0.0, 0.0, 0.0), climb=0.0, turns=1.0,
            closed=True, roll_fn=None):  # fmt: skip
    from gforce.track.design import from_parametric

    def curve(u):
        a = 2 * np.pi * turns * u
        return np.stack((centre[0] + radius * np.cos(a), centre[1] + climb * turns * u + 0 * a,
                         centre[2] + radius * np.sin(a)), 1)  # fmt: skip

    return from_parametric(curve, joints, closed, roll=roll_fn or roll, width=12.0)


def _reorder(track, order):
    from gforce.track.model import Track, TrackPoint
    from tests.track_strategies import elevate

    points, segments = [], []
    for k in range(len(track.segments)):
        ctrl = elevate(track.segment_controls(k), order)
        seg = [] if k == 0 else [segments[-1][-1]]
        for row in ctrl[0 if k == 0 else 1 :]:
            points.append(TrackPoint(tuple(map(float, row[:3])), float(row[3]), float(row[4])))
            seg.append(len(points) - 1)
        segments.append(seg)
    return Track(points, segments, False, "helix")


def _winding(radius):
    from gforce.track.design import from_parametric

    big = 14_500.0
    waves = int(2 * big / radius)
    amplitude = 0.5 * big / waves

    def curve(u):
        a = 2 * np.pi * u
        r = big + amplitude * np.sin(waves * a)
        return np.stack((r * np.cos(a), 0 * a, r * np.sin(a)), 1)

    return from_parametric(curve, 3 * waves, True, width=12.0,
                           roll=lambda u: 20 * np.sin(waves * 2 * np.pi * u))  # fmt: skip


def _straights(count, length, roll_end=0.0):
    from gforce.track.model import Track, TrackPoint

    xs = np.linspace(-length / 2, length / 2, count + 1)
    rolls = np.linspace(0.0, roll_end, count + 1)
    points = [TrackPoint((float(x), 0.0, 0.0), float(r)) for x, r in zip(xs, rolls, strict=True)]
    return Track(points, [[k, k + 1] for k in range(count)], False, "straights")


CASES = {  # name: (track maker, refused?)
    "100 km circuit": (lambda: _circle(15_900.0, 400, roll=5.0), False),
    "96 km of 30 m banked turns": (lambda: _winding(30.0), False),
    "100 km, fast roll, ~90k samples": (
        lambda: _circle(15_900.0, 3000, roll_fn=lambda u: 27_000 * np.sin(6 * np.pi * u)), False),
    "order-16 helix, 9,999 pts, far": (lambda: _reorder(_circle(
        40.0, 667, centre=(90_000.0, 90_000.0, -90_000.0), climb=8.0, turns=300,
        closed=False), 16), False),
    "9,999 straight segments, 100 km": (lambda: _straights(9_999, 99_990.0), False),
    "refused: 2 points, 99 km": (lambda: _straights(1, 99_000.0), True),
    "refused: 100 km of fast roll": (lambda: _straights(99, 99_000.0, 1e6), True),
}


def run_case(name: str, path: str) -> dict:
    """In a fresh process: what `gforce check` does, timed, and this process's peak memory."""
    from gforce.track.build import TrackGeometry
    from gforce.track.model import TrackError
    from gforce.track.trackfile import load_track
    from gforce.track.verify import check_track

    t0 = time.perf_counter()
    try:
        geom = TrackGeometry(load_track(path))
        t1 = time.perf_counter()
        problems = check_track(geom)
        result = "ok" if not problems else problems[0]
        samples = sum(g.intervals for g in geom.segments)
    except TrackError as err:
        t1, result, samples = time.perf_counter(), f"refused: {err}", 0
    t2 = time.perf_counter()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"build": t1 - t0, "total": t2 - t0, "peak_mb": peak, "result": result,
            "samples": samples}  # fmt: skip


def measure(name: str, path: str, repeat: int) -> dict:
    runs = []
    for _ in range(repeat):
        out = subprocess.run([sys.executable, __file__, "--case", name, path], check=True,
                             capture_output=True, text=True, cwd=ROOT).stdout  # fmt: skip
        runs.append(json.loads(out))
    best = min(runs, key=lambda r: r["total"])
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="runs per case (the fastest counts)")
    ap.add_argument("--case", nargs=2, metavar=("NAME", "FILE"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.case:
        print(json.dumps(run_case(*args.case)))
        return 0

    from gforce.track.trackfile import dumps_track

    with tempfile.TemporaryDirectory() as tmp:
        files = {"tracks/default.trk (baseline)": str(ROOT / "tracks" / "default.trk")}
        for name, (make, _) in CASES.items():
            path = Path(tmp) / f"{len(files)}.trk"
            path.write_text(dumps_track(make()), encoding="utf-8")
            files[name] = str(path)
        results = {name: measure(name, path, args.repeat) for name, path in files.items()}

    base = results["tracks/default.trk (baseline)"]
    print(f"{'track':34} {'samples':>8} {'load+build s':>13} {'check s':>8} {'peak MB':>8}"
          f" {'time x':>7} {'mem x':>6}  result")  # fmt: skip
    print("-" * 108)
    ok = True
    for name, r in results.items():
        refused = CASES.get(name, (None, False))[1]
        good = (r["total"] <= TARGET_REFUSAL_S) if refused else (
            r["total"] <= TARGET_S and r["peak_mb"] <= TARGET_MB and r["result"] == "ok")
        ok &= good and (r["result"].startswith("refused") == refused)
        print(f"{name:34} {r['samples']:>8} {r['build']:>13.2f} {r['total'] - r['build']:>8.2f}"
              f" {r['peak_mb']:>8.0f} {r['total'] / base['total']:>6.1f}x"
              f" {r['peak_mb'] / base['peak_mb']:>5.1f}x  {r['result'][:60]}")  # fmt: skip
    print(f"\ntargets: accepted <= {TARGET_S:.0f} s and <= {TARGET_MB:.0f} MB, refused <= "
          f"{TARGET_REFUSAL_S:.0f} s: {'all hold' if ok else 'MISSED'}")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
