"""`gforce drive`: the autopilot races a track headless, as fast as the CPU allows (SPEC §4)."""

from __future__ import annotations

import json
import os
import sys
import time
from typing import TextIO

from gforce.physics.autopilot import Autopilot
from gforce.physics.car import new_car, step
from gforce.physics.world import World
from gforce.race import Race, RaceEvent
from gforce.track.build import TrackGeometry
from gforce.track.model import TrackError
from gforce.track.trackfile import load_track

DT = 1.0 / 120.0  # the game's physics rate
TRACE_HEADER = "step,t,x,y,z,vx,vy,vz,ux,uy,uz,state\n"


def default_time_limit(length: float, laps: int) -> float:
    """Simulated seconds after which a drive gives up: an average below 4 m/s is stuck."""
    return 60.0 + laps * max(120.0, length / 4.0)


def run_drive(track_path: str | os.PathLike, laps: int = 1, boost: bool = False,
              json_out: bool = False, trace_path: str | os.PathLike | None = None,
              max_sim_seconds: float | None = None, out: TextIO | None = None,
              err: TextIO | None = None) -> int:  # fmt: skip
    """Drive the track; returns the exit code: 0 completed, 1 bad input or not completed
    (one line on stderr)."""
    out = out or sys.stdout
    err = err or sys.stderr
    try:
        track = load_track(track_path)
        geom = TrackGeometry(track)
    except TrackError as e:
        print(e, file=err)
        return 1
    if laps < 1:
        print(f"drive: --laps must be at least 1, got {laps}", file=err)
        return 1
    world = World(geom)
    race = Race(geom, laps=laps, countdown=0.0, line=world.line)
    car = new_car(world, 0.0)
    pilot = Autopilot(geom, boost=boost, params=car.params)
    laps_wanted = laps if geom.closed else 1
    limit = (
        max_sim_seconds
        if max_sim_seconds is not None
        else default_time_limit(geom.length, laps_wanted)
    )
    try:
        trace = open(trace_path, "w", encoding="utf-8", newline="") if trace_path else None
    except OSError as e:
        print(f"{os.fsdecode(trace_path)}: cannot write the trace: {e.strerror or e}", file=err)
        return 1
    if not json_out:
        kind = "circuit" if geom.closed else "sprint"
        gates = race.checkpoints
        print(f"{track.name}: {kind}, {geom.length:.1f} m, {gates} checkpoint"
              f"{'' if gates == 1 else 's'}", file=out)  # fmt: skip
    steps = falls = resets = 0
    rows: list[str] = [TRACE_HEADER]
    started = time.perf_counter()
    try:
        while not race.finished and steps * DT < limit:
            events = step(car, pilot.controls(car), world, DT)
            steps += 1
            reset = False
            for e in events:
                if e.kind == "fall":
                    falls += 1
                elif e.kind == "reset":
                    resets += 1
                    reset = True
            happened = race.update(car, events, DT)
            if trace:
                rows.append(_trace_row(steps, car, reset))
                if len(rows) >= 4096:
                    trace.write("".join(rows))
                    rows.clear()
            if not json_out:
                for ev in happened:
                    _report(ev, race, out)
        if trace:
            trace.write("".join(rows))
    finally:
        if trace:
            trace.close()
    wall = time.perf_counter() - started
    sim = steps * DT
    completed = race.finished
    if json_out:
        doc = {"track": track.name, "completed": completed,
               "laps": [{"time": lap.time, "splits": lap.splits} for lap in race.laps],
               "falls": falls, "resets": resets, "steps": steps, "sim_seconds": sim,
               "wall_seconds": wall}  # fmt: skip
        print(json.dumps(doc), file=out)
    else:
        ratio = f", {sim / wall:.0f}× real time" if wall > 0 else ""
        print(f"{'completed' if completed else 'not completed'}: {steps} steps, {sim:.2f} s "
              f"simulated in {wall:.2f} s{ratio}; falls {falls}, resets {resets}",
              file=out)  # fmt: skip
    if not completed:
        print(f"{os.fsdecode(track_path)}: the autopilot did not finish within {limit:.0f} s "
              "of simulated time", file=err)  # fmt: skip
        return 1
    return 0


def _trace_row(n: int, car, reset: bool) -> str:
    values = [n * DT, *car.position.tolist(), *car.velocity.tolist(), *car.up.tolist()]
    state = "reset" if reset else car.mode
    return f"{n}," + ",".join(map(repr, values)) + f",{state}\n"


def _report(ev: RaceEvent, race: Race, out: TextIO) -> None:
    if ev.kind == "checkpoint":
        print(f"  lap {ev.lap} checkpoint {ev.gate + 1}: {clock(ev.time)}"
              f"{_diffs(ev)}", file=out)  # fmt: skip
    elif ev.kind in ("lap", "finish"):
        what = f"lap {ev.lap}" if ev.kind == "lap" else "finish"
        print(f"{what}: {clock(ev.time)}{_diffs(ev)}", file=out)
    elif ev.kind == "reset":
        print(f"  lap {ev.lap}: reset to the last checkpoint at {clock(ev.time)}", file=out)


def _diffs(ev: RaceEvent) -> str:
    parts = []
    if ev.diff_previous is not None:
        parts.append(f"{ev.diff_previous:+.3f} to the previous lap")
    if ev.diff_best is not None:
        parts.append(f"{ev.diff_best:+.3f} to the best")
    return f"  ({', '.join(parts)})" if parts else ""


def clock(t: float) -> str:
    """m:ss.mmm, or s.mmm under a minute."""
    minutes, seconds = divmod(t, 60.0)
    return f"{int(minutes)}:{seconds:06.3f}" if minutes else f"{seconds:.3f}"
