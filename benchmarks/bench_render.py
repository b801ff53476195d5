"""Render benchmark: `python benchmarks/bench_render.py [TRACK] [--frames N] [--size WxH]`.

Drives a chase camera round the track (the car on the centre line at 50 m/s, the race HUD
with changing numbers, the gates) offscreen and times whole frames with glFinish, so the
time is the renderer's, not the driver's queue. Prints the median and 99th percentile frame
time against a baseline measured in the same run on the same window (an empty frame: clear
and finish), and whether the target holds (median <= 16.7 ms, p99 <= 25 ms).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from gforce.window import open_window  # noqa: E402

TARGET_MEDIAN, TARGET_P99 = 16.7, 25.0
SPEED = 50.0  # m/s along the centre line


def percentile(values, q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def cpu_jiffies() -> tuple[int, int] | None:
    """(busy jiffies of the whole machine, jiffies of this process and its threads), Linux."""
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]
        user, nice, system, _idle, _iowait, irq, softirq, steal = map(int, fields[:8])
        mine = Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()
        return user + nice + system + irq + softirq + steal, int(mine[11]) + int(mine[12])
    except (OSError, ValueError, IndexError):
        return None


def race_hud(scene, t: float, speed: float):
    return scene.Hud(
        speed=speed * 3.6 + 7.0 * np.sin(t), lap=1, laps=3, lap_time=t, best_lap=83.512,
        last_lap=85.004, splits=[scene.Split("CP 1", 21.337, -0.214),
                                 scene.Split("CP 2", 44.09, 0.388)],
        engine_temp=0.5 + 0.4 * np.sin(t * 0.7), boosting=bool(int(t) % 2),
        title=None, status="",
    )  # fmt: skip


def gates_of(scene, geom, cl):
    out = []
    joints = [0] + [int(np.searchsorted(cl.s, geom.segments[k].s_start)) for k in (3, 7, 11)
                    if k < len(geom.segments)]  # fmt: skip
    for n, i in enumerate(joints):
        kind = scene.START if n == 0 else scene.CHECKPOINT
        state = scene.NEXT if n == 1 else scene.IDLE
        out.append(scene.Gate(cl.position[i], cl.tangent[i], cl.up[i], float(cl.width[i]),
                              kind, state))  # fmt: skip
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("track", nargs="?", default=str(ROOT / "tracks" / "default.trk"))
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--samples", type=int, default=None, help="MSAA samples (default: auto)")
    ap.add_argument("--no-hud", action="store_true")
    ap.add_argument("--screenshot", help="save the last frame as PNG")
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))

    win = open_window((w, h), offscreen=True, samples=args.samples)
    from OpenGL import GL

    from gforce.gfx import mat, scene
    from gforce.gfx.camera import ChaseCamera
    from gforce.gfx.renderer import Renderer
    from gforce.track.build import TrackGeometry
    from gforce.track.trackfile import load_track

    track = load_track(args.track)
    geom = TrackGeometry(track)
    cl = geom.centerline()
    renderer = Renderer(win)
    renderer.set_track(geom)
    gates = gates_of(scene, geom, cl)
    chase = ChaseCamera()
    dt = 1.0 / 60.0

    def baseline_frame():
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)

    def frame(i: int):
        t = i * dt
        s = (t * SPEED) % cl.length
        k = min(int(np.searchsorted(cl.s, s)), len(cl.s) - 1)
        pos, fwd, up = cl.position[k], cl.tangent[k], cl.up[k]
        cam = chase.update(pos, fwd, up, dt, win.size, speed=SPEED)
        hud = None if args.no_hud else race_hud(scene, t, SPEED)
        renderer.draw_frame(cam, mat.from_frame(pos, fwd, up), gates, (), hud)

    def timed(fn, n: int) -> list[float]:
        out = []
        for i in range(n):
            GL.glFinish()
            t0 = time.perf_counter()
            fn(i)
            GL.glFinish()
            out.append((time.perf_counter() - t0) * 1e3)
            win.swap()
        return out

    timed(frame, 20)  # warm up: shader variants, text textures
    base = timed(lambda i: baseline_frame(), 60)
    j0, w0 = cpu_jiffies(), time.perf_counter()
    times = timed(frame, args.frames)
    j1, wall = cpu_jiffies(), time.perf_counter() - w0
    if args.screenshot:
        frame(args.frames)
        win.save_screenshot(args.screenshot)
    med, p99 = statistics.median(times), percentile(times, 99)
    tris = len(geom.mesh().indices)
    print(f"render {w}x{h} on {win.renderer_name}, MSAA {win.samples}x, "
          f"{Path(args.track).name}: {tris} triangles, {args.frames} frames")  # fmt: skip
    print(f"frame ms      median {med:6.2f}   p99 {p99:6.2f}   mean {statistics.fmean(times):6.2f}"
          f"   max {max(times):6.2f}")  # fmt: skip
    print(f"baseline ms   median {statistics.median(base):6.2f}   (clear + finish, same window)")
    if j0 and j1:
        # Other programs on the machine slow a software renderer down directly: say so.
        hz, cpus = os.sysconf("SC_CLK_TCK"), os.cpu_count() or 1
        other = ((j1[0] - j0[0]) - (j1[1] - j0[1])) / hz / (wall * cpus)
        print(f"other processes used {max(other, 0.0) * 100:.0f}% of the {cpus} CPUs meanwhile")
    ok = med <= TARGET_MEDIAN and p99 <= TARGET_P99
    print(f"target median <= {TARGET_MEDIAN} ms, p99 <= {TARGET_P99} ms: "
          f"{'met' if ok else 'NOT met'}")  # fmt: skip
    win.close()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
