"""Sound benchmark: `python benchmarks/bench_sound.py [TRACK]`.

What sound costs a frame, each against a baseline measured in the same run:
- the sound system's own work (deciding what plays, setting loop volumes on the real mixer on
  SDL's dummy driver) per frame, against the whole headless world's frame (every system but
  input and render) on the autopilot's race;
- SDL's audio thread mixing every loop at once (all audible), in CPU seconds per second,
  against one whole core;
- the real game (`gforce play TRACK --offscreen --autopilot --frames 600`), median and 99th
  percentile frame time with the mixer playing (SDL_AUDIODRIVER=dummy: SDL mixes every loop
  in its audio thread, as with a sound card), against the same game with no audio device.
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
FRAMES = 600


def in_process(track: Path) -> tuple[float, float]:
    """(sound system ms per frame, whole world ms per frame) on the headless world."""
    os.environ.update(SDL_AUDIODRIVER="dummy")
    sys.path.insert(0, str(ROOT))
    from gforce.app import step_world
    from gforce.audio.mixer import MixerBackend
    from tests.ecs_world import HeadlessGame

    game = HeadlessGame(track, autopilot=True)
    sound = game.systems["sound"]
    sound.audio = MixerBackend()
    spent = []
    inner = sound.process

    def timed() -> None:
        t0 = time.perf_counter()
        inner()
        spent.append(time.perf_counter() - t0)

    sound.process = timed
    t0 = time.perf_counter()
    for _ in range(FRAMES):
        step_world(game.res, 1.0 / 60.0)
    total = time.perf_counter() - t0
    sound.audio.close()
    return 1e3 * sum(spent) / FRAMES, 1e3 * total / FRAMES


def mixer_cpu(seconds: float = 5.0) -> float:
    """CPU seconds per second the process spends while only the mixer plays (its thread)."""
    import resource

    from gforce.audio.mixer import MixerBackend

    def cpu() -> float:
        use = resource.getrusage(resource.RUSAGE_SELF)
        return use.ru_utime + use.ru_stime

    audio = MixerBackend()
    for name in audio._loops:
        audio.set_loop(name, 0.3)
    c0, t0 = cpu(), time.perf_counter()
    time.sleep(seconds)
    share = (cpu() - c0) / (time.perf_counter() - t0)
    audio.close()
    return share


def game_frames(track: str, driver: str, tmp: str) -> np.ndarray:
    stats = Path(tmp) / f"stats-{driver}.json"
    env = dict(ENV, SDL_AUDIODRIVER=driver, GFORCE_DATA_DIR=tmp)
    res = subprocess.run([sys.executable, "-m", "gforce", "play", track, "--offscreen",
                          "--autopilot", "--frames", str(FRAMES), "--stats", str(stats),
                          "--size", "1280x720"], env=env, cwd=ROOT, capture_output=True,
                         text=True, timeout=600)  # fmt: skip
    if res.returncode:
        raise SystemExit(res.stderr)
    return np.array(json.loads(stats.read_text())["frame_ms"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("track", nargs="?", default="tracks/default.trk")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["GFORCE_DATA_DIR"] = tmp
        sound_ms, world_ms = in_process(ROOT / args.track)
        rows.append(("sound system per frame (ms)", sound_ms, world_ms, "headless world frame"))
        rows.append(("mixer thread (CPU s per s)", mixer_cpu(), 1.0, "one core"))
        # Alternate the two runs so a busy machine slows both alike.
        on, off = [], []
        for _ in range(2):
            on.append(game_frames(args.track, "dummy", tmp))
            off.append(game_frames(args.track, "no-audio-device", tmp))
        on_ms, off_ms = np.concatenate(on), np.concatenate(off)
        for name, q in (("median", 50), ("99th percentile", 99)):
            ours, ref = float(np.percentile(on_ms, q)), float(np.percentile(off_ms, q))
            rows.append((f"game frame, {name} (ms)", ours, ref, "the game with no audio device"))
    print(f"{'measure':<32} {'ours':>8} {'baseline':>9} {'ratio':>7}  baseline")
    for name, ours, ref, label in rows:
        print(f"{name:<32} {ours:>8.3f} {ref:>9.3f} {ours / ref:>7.3f}  {label}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
