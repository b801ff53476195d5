"""Game benchmark: `python benchmarks/bench_game.py [TRACK]`.

Runs the real game the way issue 3 measures it and prints a table:
- `gforce play TRACK --offscreen --autopilot --frames 600 --stats` at 1280×720: median and
  99th-percentile frame time (targets 16.7 ms and 25 ms), against a bare window that only
  clears and swaps, measured in the same run;
- launch to first frame (target 2 s): a `--frames 1` run, against starting Python and
  importing pygame and OpenGL;
- `gforce drive TRACK --boost`: simulated seconds per wall second (target 30×), against
  real time.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
ENV = dict(os.environ, SDL_VIDEODRIVER="offscreen", PYOPENGL_PLATFORM="egl",
           SDL_AUDIODRIVER="dummy", PYTHONPATH=str(ROOT))  # fmt: skip

BARE_WINDOW = """
import sys, time, json
sys.path.insert(0, %r)
from gforce.window import open_window
from OpenGL import GL
w = open_window((1280, 720), offscreen=True)
times = []
last = time.perf_counter()
for i in range(600):
    GL.glClearColor(0.5, 0.6, 0.8, 1.0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    w.swap()
    GL.glFinish()
    now = time.perf_counter()
    times.append((now - last) * 1e3)
    last = now
print(json.dumps(times[1:]))
"""


def gforce(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "gforce", *args], env=ENV, cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)  # fmt: skip


def wall(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, env=ENV, cwd=ROOT, capture_output=True, check=True, timeout=120)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("track", nargs="?", default="tracks/default.trk")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        ENV["GFORCE_DATA_DIR"] = tmp
        stats = Path(tmp) / "stats.json"
        res = gforce("play", args.track, "--offscreen", "--autopilot", "--frames", "600",
                     "--stats", str(stats), "--size", "1280x720")  # fmt: skip
        if res.returncode:
            print(res.stderr, file=sys.stderr)
            return 1
        frames = np.array(json.loads(stats.read_text())["frame_ms"])
        bare = subprocess.run([sys.executable, "-c", BARE_WINDOW % str(ROOT)], env=ENV,
                              capture_output=True, text=True, check=True, timeout=300)  # fmt: skip
        base = np.array(json.loads(bare.stdout))
        for name, q, target in (("median", 50, 16.7), ("99th percentile", 99, 25.0)):
            ours, ref = float(np.percentile(frames, q)), float(np.percentile(base, q))
            rows.append((f"frame time, {name} (ms)", ours, ref, "bare clear+swap window",
                         ours <= target, f"<= {target}"))  # fmt: skip

        launch = min(wall([sys.executable, "-m", "gforce", "play", args.track, "--offscreen",
                           "--frames", "1"]) for _ in range(3))  # fmt: skip
        bare_start = min(wall([sys.executable, "-c", "import pygame, OpenGL.GL"])
                         for _ in range(3))  # fmt: skip
        rows.append(("launch to first frame (s)", launch, bare_start,
                     "python + import pygame, OpenGL", launch <= 2.0, "<= 2"))  # fmt: skip

        res = gforce("drive", args.track, "--boost", "--json")
        doc = json.loads(res.stdout)
        speed = doc["sim_seconds"] / doc["wall_seconds"]
        rows.append(("drive: simulated s per wall s", speed, 1.0, "real time", speed >= 30.0,
                     ">= 30"))  # fmt: skip
    print(f"{'measure':<34} {'ours':>9} {'baseline':>9} {'ratio':>7}  target   baseline")
    ok = True
    for name, ours, ref, label, met, target in rows:
        ok &= met
        print(f"{name:<34} {ours:>9.3f} {ref:>9.3f} {ours / ref:>7.2f}  {target:<7}  {label}"
              f"  {'ok' if met else 'MISSES TARGET'}")  # fmt: skip
    print("all targets met" if ok else "targets NOT met")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
