"""Ghost benchmark: `python benchmarks/bench_ghost.py [--frames N] [--rounds R]`.

The frame time of the race with the ghost shown (a second physics car stepped in step with
the player's, drawn translucent) against the same race with the ghost off, in the same run:
the game offscreen at 1280x720 on the default circuit, the autopilot driving, the ghost being
the autopilot's own lap. Rounds alternate off / on so a busy machine weighs on both alike.
Also times the ghost's stepping alone against the race simulation's own step.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

for _name, _value in {"SDL_VIDEODRIVER": "offscreen", "PYOPENGL_PLATFORM": "egl",
                      "SDL_AUDIODRIVER": "dummy", "PYGAME_HIDE_SUPPORT_PROMPT": "1"}.items():
    os.environ.setdefault(_name, _value)  # fmt: skip
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

COUNTDOWN_FRAMES = 190  # 3 s of countdown at 60 Hz, then the race frames are measured


def make_ghost(track):
    from gforce.ghost import Ghost, save_ghost
    from gforce.sim import RaceSim
    from gforce.track.build import TrackGeometry

    sim = RaceSim(TrackGeometry(track), countdown=0.0, autopilot=True, boost=True)
    t0 = time.perf_counter()
    while not sim.finished:
        sim.step()
    sim_step_ms = (time.perf_counter() - t0) * 1e3 / sim.steps
    ghost = Ghost.from_lap(sim.last_lap, track)
    assert save_ghost(ghost) is None
    return ghost, sim, sim_step_ms


def ghost_step_ms(ghost, world) -> float:
    from gforce.ghost import GhostRun

    run = GhostRun(ghost, world)
    t0 = time.perf_counter()
    while not run.done:
        run.step()
    return (time.perf_counter() - t0) * 1e3 / run.index


def race_frames(ghost_on: bool, frames: int) -> list[float]:
    from gforce import resources
    from gforce.app import Game
    from gforce.document import TrackDocument
    from gforce.events import EventBus
    from gforce.state import Mode, Status

    doc = TrackDocument.open(resources.default_track(), EventBus(), Status())
    game = Game(doc, Mode.RACE, (1280, 720), offscreen=True, autopilot=True)
    game.res.settings.ghost = ghost_on
    try:
        for _ in range(COUNTDOWN_FRAMES):
            game.frame(1.0 / 60.0)
        shown = game.res.ghost.visible
        assert shown == ghost_on, "the ghost is not shown" if ghost_on else "a ghost is shown"
        times = []
        for _ in range(frames):
            t0 = time.perf_counter()
            game.frame(1.0 / 60.0)
            from OpenGL import GL

            GL.glFinish()
            times.append((time.perf_counter() - t0) * 1e3)
        return times
    finally:
        game.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        os.environ["GFORCE_DATA_DIR"] = scratch
        from gforce import resources
        from gforce.track.trackfile import load_track

        ghost, sim, sim_ms = make_ghost(load_track(resources.default_track()))
        one_ghost_ms = ghost_step_ms(ghost, sim.world)
        off: list[float] = []
        on: list[float] = []
        for _ in range(args.rounds):
            off += race_frames(False, args.frames)
            on += race_frames(True, args.frames)
    med_off, med_on = statistics.median(off), statistics.median(on)
    p99 = lambda xs: sorted(xs)[int(0.99 * (len(xs) - 1))]  # noqa: E731
    print(f"{'':28}{'ghost off':>12}{'ghost on':>12}{'ratio':>8}")
    print(f"{'frame time, median (ms)':28}{med_off:12.2f}{med_on:12.2f}{med_on / med_off:8.3f}")
    print(f"{'frame time, 99th pct (ms)':28}{p99(off):12.2f}{p99(on):12.2f}"
          f"{p99(on) / p99(off):8.3f}")  # fmt: skip
    print(f"{'one step (ms): race sim':28}{sim_ms:12.3f}{'ghost':>12}{one_ghost_ms:8.3f}"
          f"  ratio {one_ghost_ms / sim_ms:.2f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
