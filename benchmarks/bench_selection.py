"""Selection benchmark: `python benchmarks/bench_selection.py [--repeat N] [TRACK]`.

Headless, through the track document the editor uses (each edit validated and its geometry
rebuilt), on the default circuit unless a track is named:

- one step of a drag of a handle (the baseline a user feels while dragging);
- the same step dragging a selection of two whole segments (7 points), and one tap of rotate
  and of scale on that selection;
- duplicating one segment and undoing it, against a full build of the track (a paste changes
  the segment list, so the whole track is rebuilt, as for an insert).

Each pair is timed alternately in the same run; it prints medians in ms and the ratios to the
baselines. Exit 0 always: the figures are for reading, the editor's targets are checked by
bench_editor.py.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.bench_generator import paired_ms  # noqa: E402  (alternate timing)
from gforce import resources  # noqa: E402
from gforce.document import TrackDocument  # noqa: E402
from gforce.editor.clipboard import DuplicateRun  # noqa: E402
from gforce.editor.commands import MovePoints  # noqa: E402
from gforce.editor.selection import RotatePoints, ScalePoints  # noqa: E402
from gforce.events import EventBus  # noqa: E402
from gforce.state import Status  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.trackfile import load_track  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("track", nargs="?", default=str(resources.default_track()))
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args()
    doc = TrackDocument(load_track(args.track), None, EventBus(), Status())
    track = doc.track
    k = next(k for k in range(1, len(track.segments) - 1)
             if len(track.segments[k]) == 4 and len(track.segments[k + 1]) == 4)  # fmt: skip
    handle = track.segments[k][1]
    group = set(track.segments[k]) | set(track.segments[k + 1])
    sign = [1.0]

    def nudge(points):
        """One drag step: the points 0.2 m along x and back, alternately (accepted)."""
        sign[0] = -sign[0]
        moves = {i: (p[0] + 0.2 * sign[0], p[1], p[2])
                 for i in points for p in [track.points[i].pos]}  # fmt: skip
        assert doc.apply(MovePoints(track, moves, merge_id=("bench", len(points))))

    turn = [1.0]  # each transform goes one way, then back

    def rotate():
        turn[0] = -turn[0]
        assert doc.apply(RotatePoints(track, group, 5.0 * turn[0]))

    def scale():
        turn[0] = -turn[0]
        assert doc.apply(ScalePoints(track, group, 1.05 ** turn[0]))

    def duplicate():
        assert doc.apply(DuplicateRun(track, set(track.segments[k])))
        doc.undo()

    rows = []
    one, many = paired_ms(lambda: nudge({handle}), lambda: nudge(group), args.repeat)
    rows.append(("drag step, 1 handle (baseline)", one, 1.0))
    rows.append((f"drag step, a selection of {len(group)} points", many, many / one))
    for name, fn in (("rotate tap (5°)", rotate), ("scale tap (5 %)", scale)):
        _, t = paired_ms(lambda: nudge({handle}), fn, args.repeat)
        rows.append((f"{name}, {len(group)} points", t, t / one))
    build, dup = paired_ms(lambda: TrackGeometry(track), duplicate, max(5, args.repeat // 3))
    rows.append(("full build of the track (baseline)", build, 1.0))
    rows.append(("duplicate a segment + undo", dup, dup / build))
    print(f"{Path(args.track).name}: {len(track.points)} points, {len(track.segments)} segments")
    print(f"{'what':48} {'median ms':>10} {'ratio':>7}")
    for name, ms, ratio in rows:
        print(f"{name:48} {ms:10.2f} {ratio:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
