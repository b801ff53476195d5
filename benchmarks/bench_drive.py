"""Simulation benchmark: `python benchmarks/bench_drive.py [TRACK] [--laps N] [--boost]`.

The autopilot races the track headless through the race simulation, as `gforce drive` and the
game do, and the time of every step is split into physics, autopilot, race rules and the
simulation's own bookkeeping. Prints simulated seconds per wall second (the ratio to real
time; target ≥ 30×, i.e. ≤ 0.28 ms per 120 Hz step) against a baseline measured in the same
run: the cost of one small numpy operation on this machine, so the step's cost can also be
read as "so many numpy calls".

`--curled` instead times the shipped version-2 tracks (pipe.trk: half-pipe and tube;
surfaces.trk) against default.trk, a version-1 track, in the same run: each drives the same
number of steps, in turns, a few rounds, and the fastest round of each counts. Prints each
track's milliseconds per step and the time to build its physics world (at a race's start), each
with its ratio to the version-1 track's.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from gforce import sim as sim_module  # noqa: E402
from gforce.physics.autopilot import Autopilot  # noqa: E402
from gforce.physics.world import World  # noqa: E402
from gforce.race import Race  # noqa: E402
from gforce.sim import DT, RaceSim  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.trackfile import load_track  # noqa: E402

TARGET_RATIO = 30.0


def numpy_op_cost(repeats: int = 20000) -> float:
    """Seconds per small numpy operation (a (200, 3) array minus a 3-vector)."""
    a = np.random.default_rng(0).normal(size=(200, 3))
    v = np.ones(3)
    start = time.perf_counter()
    for _ in range(repeats):
        a - v  # noqa: B018
    return (time.perf_counter() - start) / repeats


@contextmanager
def timed(owner, name: str, totals: dict[str, float], key: str):
    """Adds the time of every call of owner.name to totals[key] while the block runs."""
    inner = getattr(owner, name)
    clock = time.perf_counter

    def wrapper(*args, **kwargs):
        start = clock()
        try:
            return inner(*args, **kwargs)
        finally:
            totals[key] += clock() - start

    setattr(owner, name, wrapper)
    try:
        yield
    finally:
        setattr(owner, name, inner)


def run(path: str, laps: int, boost: bool) -> dict:
    track = load_track(path)
    geom = TrackGeometry(track)
    sim = RaceSim(geom, laps=laps, countdown=0.0, autopilot=True, boost=boost)
    parts = {"physics": 0.0, "autopilot": 0.0, "race": 0.0}
    clock = time.perf_counter
    wall = 0.0
    limit = 120 * (60 + laps * max(120.0, geom.length / 4.0))
    with (timed(sim_module, "step", parts, "physics"),
          timed(Autopilot, "controls", parts, "autopilot"),
          timed(Race, "update", parts, "race")):  # fmt: skip
        while not sim.finished and sim.steps < limit:
            start = clock()
            sim.step()
            wall += clock() - start
    steps = sim.steps
    own = wall - sum(parts.values())
    return {
        "track": track.name, "length_m": geom.length, "chunks": sim.world.index.count,
        "completed": sim.finished, "laps": [lap.time for lap in sim.race.laps], "steps": steps,
        "sim_seconds": steps * DT, "wall_seconds": wall, "ratio": steps * DT / wall,
        "ms_per_step": 1e3 * wall / steps, "physics_ms": 1e3 * parts["physics"] / steps,
        "autopilot_ms": 1e3 * parts["autopilot"] / steps,
        "race_ms": 1e3 * parts["race"] / steps, "sim_ms": 1e3 * own / steps,
    }  # fmt: skip


CURLED = ("default.trk", "pipe.trk", "surfaces.trk")  # the first is the baseline


def step_cost(path: Path, steps: int) -> tuple[float, float]:
    """(ms per step of the autopilot's race on the track over its first steps, ms to build
    the physics world)."""
    geom = TrackGeometry(load_track(path))
    start = time.perf_counter()
    world = World(geom)
    build = time.perf_counter() - start
    sim = RaceSim(geom, laps=None, countdown=0.0, autopilot=True, world=world)
    sim.step()  # the autopilot plans on its first step: not part of the cost of a step
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return 1e3 * (time.perf_counter() - start) / steps, 1e3 * build


def compare(names: tuple[str, ...], steps: int, rounds: int) -> dict[str, tuple[float, float]]:
    """Fastest (ms per step, world build ms) of each track over `rounds` rounds, the tracks
    taking turns."""
    best = {name: (float("inf"), float("inf")) for name in names}
    for _ in range(rounds):
        for name in names:
            cost = step_cost(ROOT / "tracks" / name, steps)
            best[name] = (min(best[name][0], cost[0]), min(best[name][1], cost[1]))
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("track", nargs="?", default=str(ROOT / "tracks" / "default.trk"))
    ap.add_argument("--laps", type=int, default=2)
    ap.add_argument("--boost", action="store_true")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    ap.add_argument("--curled", action="store_true",
                    help="time the version-2 tracks against default.trk (same run)")
    ap.add_argument("--steps", type=int, default=3000, help="steps per track and round")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    if args.curled:
        best = compare(CURLED, args.steps, args.rounds)
        step0, build0 = best[CURLED[0]]
        if args.json:
            print(json.dumps({name: {"ms_per_step": ms, "step_ratio": ms / step0,
                                     "world_ms": wm, "world_ratio": wm / build0}
                              for name, (ms, wm) in best.items()}))  # fmt: skip
        else:
            for name, (ms, wm) in best.items():
                print(f"{name:14} {ms:.3f} ms per step ({ms / step0:.2f}×), world built in "
                      f"{wm:.0f} ms ({wm / build0:.2f}×) against {CURLED[0]}")  # fmt: skip
        return 0
    op = numpy_op_cost()
    r = run(args.track, args.laps, args.boost)
    r["numpy_op_us"] = op * 1e6
    r["numpy_ops_per_step"] = r["ms_per_step"] * 1e-3 / op
    r["target_met"] = r["ratio"] >= TARGET_RATIO
    if args.json:
        print(json.dumps(r))
    else:
        print(f"{r['track']}: {r['length_m']:.0f} m, {r['chunks']} chunks, {len(r['laps'])} "
              f"lap(s) {'with' if args.boost else 'without'} boost, completed: "
              f"{r['completed']}")  # fmt: skip
        print(
            f"{r['steps']} steps: {r['sim_seconds']:.1f} s simulated in "
            f"{r['wall_seconds']:.2f} s → {r['ratio']:.0f}× real time "
            f"(target ≥ {TARGET_RATIO:.0f}×: {'met' if r['target_met'] else 'NOT met'})"
        )
        print(f"per step {r['ms_per_step']:.3f} ms: physics {r['physics_ms']:.3f}, autopilot "
              f"{r['autopilot_ms']:.3f}, race {r['race_ms']:.3f}, simulation "
              f"{r['sim_ms']:.3f}")  # fmt: skip
        print(f"baseline: a small numpy operation costs {r['numpy_op_us']:.2f} µs here, so a "
              f"step costs as much as {r['numpy_ops_per_step']:.0f} of them")  # fmt: skip
    return 0 if r["completed"] else 1


if __name__ == "__main__":
    sys.exit(main())
