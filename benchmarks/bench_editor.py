"""Editor benchmark: `python benchmarks/bench_editor.py [--frames N] [--size WxH]`.

Runs the real game window offscreen in the editor on the default track and drives it with
injected pygame events, as a user would:

- frame time while dragging a handle of a turn round a small circle, one mouse motion per
  frame (every frame is timed up to a glFinish), against the frame time of the same view
  with nothing happening;
- latency from the moment the drag event is handled to the rebuilt mesh on the GPU (after
  the renderer's upload and a glFinish), against a full TrackGeometry build of the track;
- the same drag with grid snapping on, against the plain drag; and the check a drag stopped
  at a fold makes once a frame (where the track would break, drawn in red), against the
  drag's latency;
- undo and redo of every kind of command: the track document's `undo()` / `redo()` (which
  rebuild the geometry they touch) plus the entity and GPU update they trigger (up to a
  glFinish), against the same full build.

Prints one table with the targets (frame p99 <= 25 ms, drag -> GPU p99 <= 4 ms, undo / redo
<= 5 ms) and the ratios to the baselines measured in the same run; exit code 0 when every
target holds, 1 otherwise.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

TARGET_FRAME_P99, TARGET_DRAG_P99, TARGET_UNDO = 25.0, 4.0, 5.0
DT = 1.0 / 60.0
TURN_VIEW_DISTANCE = 150.0  # metres from the turn being reshaped
LAP_FRAMES = 60  # frames per lap of the circle the dragged handle follows


def pct(values, q: float) -> float:
    return float(np.percentile(np.asarray(values, dtype=np.float64), q))


class Bench:
    def __init__(self, size):
        import pygame
        from OpenGL import GL

        from gforce import resources
        from gforce.app import Game
        from gforce.document import TrackDocument
        from gforce.events import EditRefused, EventBus
        from gforce.state import Mode, Status

        self.pg, self.GL = pygame, GL
        document = TrackDocument.open(resources.default_track(), EventBus(), Status())
        self.game = Game(document, Mode.EDITOR, size, offscreen=True)
        self.stats = self.game.res.stats
        self.regen = self.game.systems["regen"]
        self.regen.finish_gpu = True
        self.refusals: list = []
        self.game.res.bus.subscribe(EditRefused, self.refusals.append)
        self.frame_ms: list[float] = []
        for _ in range(10):
            self.frame()

    @property
    def document(self):
        return self.game.res.document

    def frame(self) -> float:
        t0 = time.perf_counter()
        self.game.frame(dt=DT)
        self.GL.glFinish()
        ms = (time.perf_counter() - t0) * 1e3
        self.frame_ms.append(ms)
        return ms

    def post(self, kind, **attrs) -> None:
        self.pg.event.post(self.pg.event.Event(kind, **attrs))

    def screen(self, i: int) -> np.ndarray:
        px, _ = self.game.res.view.camera.project(np.array([self.document.track.points[i].pos]))
        return px[0]

    def look_at_a_turn(self) -> int:
        """Zoom in on the track's sharpest turn, as a user about to reshape it would, and
        return the handle of that turn drawn nearest to the camera."""
        track, geom = self.document.track, self.document.geometry
        turns = []
        for g in geom.segments:
            t = g.samples.tangent
            turns.append(float(np.dot(t[0], t[-1])))
        k = int(np.argmin(turns))
        seg = track.segments[k]
        orbit = self.game.res.view.orbit
        orbit.target = np.mean([track.points[i].pos for i in seg], axis=0)
        orbit.distance = TURN_VIEW_DISTANCE
        for _ in range(3):
            self.frame()
        eye = self.game.res.view.camera.eye
        return min(seg[1:-1], key=lambda i: np.linalg.norm(np.subtract(track.points[i].pos, eye)))

    def joint_of(self, handle: int) -> int:
        seg = next(s for s in self.document.track.segments if handle in s[1:-1])
        return seg[0] if seg.index(handle) == 1 else seg[-1]

    # --- measurements -----------------------------------------------------------------------
    def idle(self, frames: int) -> list[float]:
        return [self.frame() for _ in range(frames)]

    def drag(self, i: int, frames: int) -> tuple[list[float], list[float]]:
        pg = self.pg
        start = self.screen(i)
        pos = (int(round(start[0])), int(round(start[1])))
        self.post(pg.MOUSEMOTION, pos=pos, rel=(0, 0), buttons=(0, 0, 0), touch=False)
        self.frame()
        self.post(pg.MOUSEBUTTONDOWN, pos=pos, button=1, touch=False)
        self.frame()
        assert self.game.res.tool.selected == i, "the drag did not pick the handle"
        del self.stats.latency_ms[:]
        out = []
        last = pos
        refusals = len(self.refusals)
        track = self.document.track
        p0 = np.array(track.points[i].pos)
        away = p0 - np.array(track.points[self.joint_of(i)].pos)  # along the arm, off the joint
        away[1] = 0.0
        away /= np.linalg.norm(away)
        side = np.array([-away[2], 0.0, away[0]])
        camera = self.game.res.view.camera
        px_per_m = float(np.linalg.norm(camera.project((p0 + side)[None])[0][0] - start))
        # Round and round a circle beside the handle, one lap a second at about 2 px a frame:
        # the turn tightens and opens, the handle is never pulled past its joint, and the
        # circle stays small enough for every state to build however long the drag lasts.
        radius = 2.0 * LAP_FRAMES / (2.0 * np.pi) / px_per_m
        for f in range(1, frames + 1):
            a = 2.0 * np.pi * f / LAP_FRAMES
            q = p0 + radius * (side * np.sin(a) + away * (1.0 - np.cos(a)))
            px = camera.project(q[None])[0][0]
            p = (int(round(px[0])), int(round(px[1])))
            rel = (p[0] - last[0], p[1] - last[1])
            self.post(pg.MOUSEMOTION, pos=p, rel=rel, buttons=(1, 0, 0), touch=False)
            last = p
            out.append(self.frame())
        self.post(pg.MOUSEBUTTONUP, pos=last, button=1, touch=False)
        self.frame()
        assert self.document.stack.index >= 1, self.document.status.current()
        refused = [ev.reason for ev in self.refusals[refusals:]]
        assert not refused, f"the drag was refused: {refused[0] if refused else ''}"
        return out, list(self.stats.latency_ms)

    def stopped_drag(self, handle: int, repeats: int) -> list[float]:
        """A drag stopped where the track last built, the cursor past it: the once-a-frame
        check of where the move would break the track (the red marks), in ms."""
        from gforce.editor.commands import MovePoints
        from gforce.editor.drag_warnings import would_break

        track, geom = self.document.track, self.document.geometry
        p0 = np.array(track.points[handle].pos)
        joint = np.array(track.points[self.joint_of(handle)].pos)
        for reach in (1.5, 2.0, 3.0, 4.0):  # past the joint: the turn folds
            move = MovePoints(track, {handle: tuple(joint + (joint - p0) * reach)})
            if would_break(geom, move):
                break
        else:
            raise AssertionError("no move past the joint breaks the track")
        out = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            would_break(geom, move)
            out.append((time.perf_counter() - t0) * 1e3)
        return out

    def settle(self) -> float:
        """The rebuild (and upload) of whatever changed, as the next frame would run it."""
        t0 = time.perf_counter()
        self.regen.process()
        self.GL.glFinish()
        return (time.perf_counter() - t0) * 1e3

    def undo_redo(self, name: str, make, repeats: int) -> tuple[list[float], list[float]]:
        """Apply the command once, then time undo + rebuild and redo + rebuild, `repeats`
        times each."""
        doc = self.document
        cmd = make(doc.track)
        assert doc.apply(cmd), f"{name}: {doc.status.current()}"
        doc.end_gesture()
        self.settle()
        undo, redo = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            doc.undo()
            self.settle()
            undo.append((time.perf_counter() - t0) * 1e3)
            t0 = time.perf_counter()
            doc.redo()
            self.settle()
            redo.append((time.perf_counter() - t0) * 1e3)
        doc.undo()
        self.settle()
        return undo, redo


def commands(track):
    """(name, factory) for one command of every kind, on points of the default track."""
    from gforce.editor.commands import (
        AppendSegment,
        DeletePoint,
        InsertPoint,
        MovePoints,
        SetRoll,
        SetWidth,
        ToggleCheckpoint,
        ToggleClosed,
    )
    from gforce.editor.stack import Macro

    seg = track.segments[5]
    handle, joint = seg[1], seg[-1]
    inner = track.segments[8][2]
    moved = tuple(np.add(track.points[handle].pos, (6.0, 0.0, -4.0)))

    def e_drag(t):
        """An E-drag: the insert and the drag that follows, one step (a macro)."""
        macro = Macro("insert point")
        ins = InsertPoint(inner, tuple(np.add(t.points[inner].pos, (3.0, 0.0, 3.0))))
        ins.do(t)
        macro.children.append(ins)
        mv = MovePoints(t, {ins.new_index: tuple(np.add(t.points[ins.new_index].pos,
                                                       (2.0, 0.0, 1.0)))})  # fmt: skip
        mv.do(t)
        macro.children.append(mv)
        macro.undo(t)
        return macro

    def append(t):
        return AppendSegment((0.0, 0.0, -60.0), order=4)

    out = [
        ("move a handle (drag)", lambda t: MovePoints(t, {handle: moved})),
        ("move a joint", lambda t: MovePoints(t, {joint: tuple(np.add(t.points[joint].pos,
                                                                      (0, 2.0, 3.0)))})),
        ("roll", lambda t: SetRoll(t, joint, 20.0)),
        ("width", lambda t: SetWidth(t, joint, 20.0)),
        ("insert point", lambda t: InsertPoint(handle)),
        ("E-drag insert (macro)", e_drag),
        ("delete a handle", lambda t: DeletePoint(inner)),
        ("delete a joint", lambda t: DeletePoint(joint)),
        ("toggle checkpoint", lambda t: ToggleCheckpoint(joint)),
        ("open / close loop", lambda t: ToggleClosed()),
    ]
    return out, append


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300, help="frames of dragging")
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--repeats", type=int, default=15, help="undo/redo pairs per command")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.lower().split("x"))

    with tempfile.TemporaryDirectory() as data:
        os.environ["GFORCE_DATA_DIR"] = data
        return run(size, args.frames, args.repeats)


def run(size, frames: int, repeats: int) -> int:
    from gforce.editor.commands import ToggleClosed
    from gforce.track.build import TrackGeometry

    bench = Bench(size)
    track = bench.document.track
    shape = f"{len(track.points)} points, {len(track.segments)} segments"
    full = []
    for _ in range(7):
        t0 = time.perf_counter()
        TrackGeometry(track)
        full.append((time.perf_counter() - t0) * 1e3)
    full_ms = float(np.median(full))

    handle = bench.look_at_a_turn()
    idle = bench.idle(frames)
    drag_frames, latency = bench.drag(handle, frames)
    bench.document.undo()
    bench.settle()
    bench.game.res.tool.snapping.grid = 1.0  # the same drag with grid snapping on
    _, snapped = bench.drag(handle, frames)
    bench.game.res.tool.snapping.grid = 0.0
    bench.document.undo()
    bench.settle()
    stopped = bench.stopped_drag(handle, repeats)

    rows = []
    made, append = commands(track)
    for name, make in made:
        rows.append((name, *bench.undo_redo(name, make, repeats)))
    bench.document.apply(ToggleClosed())  # an open track for a new segment at its end
    bench.settle()
    rows.append(("add a segment", *bench.undo_redo("add a segment", append, repeats)))

    idle_med, idle_p99 = float(np.median(idle)), pct(idle, 99)
    drag_med, drag_p99 = float(np.median(drag_frames)), pct(drag_frames, 99)
    lat_med, lat_p99 = float(np.median(latency)), pct(latency, 99)
    ok = drag_p99 <= TARGET_FRAME_P99 and lat_p99 <= TARGET_DRAG_P99

    game = bench.game
    print(f"editor benchmark: tracks/default.trk at {size[0]}x{size[1]}, "
          f"{game.window.renderer_name}; {shape}; dragging point {handle} for {frames} "
          "frames")  # fmt: skip
    print()
    head = f"{'measure':38} {'median':>8} {'p99':>8} {'max':>8}  {'target':>9}  {'baseline':>18}"
    print(head)
    print("-" * len(head))

    def line(name, values, target, base, base_name, check="p99"):
        med, p99, top = float(np.median(values)), pct(values, 99), float(np.max(values))
        judged = p99 if check == "p99" else top
        verdict = "" if target is None else ("ok" if judged <= target else "MISSED")
        tgt = "" if target is None else f"{check} <= {target:g}"
        ratio = f"{judged / base:5.2f}x {base_name}" if base else ""
        print(f"{name:38} {med:8.2f} {p99:8.2f} {top:8.2f}  {tgt:>9}  {ratio:>18} {verdict}")

    line("frame, idle editor (ms)", idle, None, None, "")
    line("frame, dragging a handle (ms)", drag_frames, TARGET_FRAME_P99, idle_p99, "idle p99")
    line("drag event -> mesh on GPU (ms)", latency, TARGET_DRAG_P99, full_ms, "full build")
    ok &= pct(snapped, 99) <= TARGET_DRAG_P99
    line("  the same, grid snap 1 m (ms)", snapped, TARGET_DRAG_P99, lat_p99, "plain p99")
    line("stopped drag: where it breaks (ms)", stopped, None, lat_p99, "drag p99")
    line("full TrackGeometry build (ms)", full, None, None, "")
    for name, undo, redo in rows:
        both = undo + redo
        ok &= max(both) <= TARGET_UNDO
        line(f"undo {name} (ms)", undo, TARGET_UNDO, full_ms, "full build", check="max")
        line(f"redo {name} (ms)", redo, TARGET_UNDO, full_ms, "full build", check="max")
    print()
    print(f"frames dragging: median {drag_med:.2f} ms = {drag_med / idle_med:.2f}x idle median; "
          f"drag latency median {lat_med:.2f} ms = {lat_med / full_ms:.2f}x a full build "
          f"({full_ms:.1f} ms); {len(latency)} rebuilds for {frames} motion events")  # fmt: skip
    print("all targets hold" if ok else "some target MISSED")
    game.close()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
