"""`gforce drive`: the autopilot races a track headless, as fast as the CPU allows.

A thin loop over the game's own race simulation (`gforce.sim.RaceSim`), with no countdown:
the times are the ones the game's autopilot gets.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import TextIO

from gforce.files import display_name, os_reason
from gforce.race import (
    CarReset,
    CheckpointPassed,
    GatePassed,
    LapCompleted,
    RaceEvent,
    RecordsNotSaved,
    SprintFinished,
)
from gforce.sim import DT, RaceSim
from gforce.track.build import TrackGeometry
from gforce.track.model import TrackError
from gforce.track.trackfile import load_track

TRACE_HEADER = "step,t,x,y,z,vx,vy,vz,ux,uy,uz,state\n"
TRACE_BATCH = 4096  # rows kept in memory between writes


def default_time_limit(length: float, laps: int) -> float:
    """Simulated seconds after which a drive gives up: an average below 4 m/s is stuck."""
    return 60.0 + laps * max(120.0, length / 4.0)


class _TraceFailed(Exception):
    """The trace file could not be written: carries the one line to print."""


def run_drive(track_path: str | os.PathLike, laps: int = 1, boost: bool = False,
              json_out: bool = False, trace_path: str | os.PathLike | None = None,
              max_sim_seconds: float | None = None, out: TextIO | None = None,
              err: TextIO | None = None) -> int:  # fmt: skip
    """Drive the track; returns the exit code: 0 completed, 1 bad input, a trace that could
    not be written or not completed (one line on stderr)."""
    out = out or sys.stdout
    err = err or sys.stderr
    try:
        track = load_track(track_path)
    except TrackError as e:  # names the file already
        print(e, file=err)
        return 1
    if laps < 1:
        print(f"drive: --laps must be at least 1, got {laps}", file=err)
        return 1
    try:
        geom = TrackGeometry(track)
        sim = RaceSim(geom, laps=laps, countdown=0.0, autopilot=True, boost=boost)
    except TrackError as e:  # a shape the generator refuses, or a road too short to race on
        print(f"{display_name(track_path)}: {e}", file=err)
        return 1
    laps_wanted = laps if geom.closed else 1
    limit = (
        max_sim_seconds
        if max_sim_seconds is not None
        else default_time_limit(geom.length, laps_wanted)
    )
    try:
        trace = _Trace(trace_path) if trace_path is not None else None
    except _TraceFailed as e:
        print(e, file=err)
        return 1
    if not json_out:
        kind = "circuit" if geom.closed else "sprint"
        gates = sim.race.checkpoints
        print(f"{track.name}: {kind}, {geom.length:.1f} m, {gates} checkpoint"
              f"{'' if gates == 1 else 's'}", file=out)  # fmt: skip
    started = time.perf_counter()
    try:
        while not sim.finished and sim.steps * DT < limit:
            events = sim.step()
            if trace is not None:
                trace.row(sim, any(isinstance(ev, CarReset) for ev in events))
            if not json_out:
                for ev in events:
                    _report(ev, out)
        if trace is not None:
            trace.close()
    except _TraceFailed as e:
        trace.abandon()
        print(e, file=err)
        return 1
    wall = time.perf_counter() - started
    steps = sim.steps
    simulated = steps * DT
    completed = sim.finished
    if json_out:
        doc = {"track": track.name, "completed": completed,
               "laps": [{"time": lap.time, "splits": lap.splits} for lap in sim.race.laps],
               "falls": sim.falls, "resets": sim.resets, "steps": steps,
               "sim_seconds": simulated, "wall_seconds": wall}  # fmt: skip
        print(json.dumps(doc), file=out)
    else:
        ratio = f", {simulated / wall:.0f}× real time" if wall > 0 else ""
        print(f"{'completed' if completed else 'not completed'}: {steps} steps, "
              f"{simulated:.2f} s simulated in {wall:.2f} s{ratio}; falls {sim.falls}, "
              f"resets {sim.resets}", file=out)  # fmt: skip
    if not completed:
        print(f"{display_name(track_path)}: the autopilot did not finish within {limit:.0f} s "
              "of simulated time", file=err)  # fmt: skip
        return 1
    return 0


def run_ghost(track_path: str | os.PathLike, ghost_path: str | os.PathLike,
              json_out: bool = False, out: TextIO | None = None,
              err: TextIO | None = None) -> int:  # fmt: skip
    """Drive a ghost's lap again on the track (`gforce drive TRACK --ghost FILE`) and print
    its time; returns 0 when it is the ghost's own time to the millisecond, 1 (one line on
    stderr) when the ghost cannot be read, belongs to another track or does not match."""
    from gforce.ghost import GhostError, load_for, replay_lap
    from gforce.physics.world import World

    out = out or sys.stdout
    err = err or sys.stderr
    try:
        track = load_track(track_path)
        ghost = load_for(track, ghost_path)
        geom = TrackGeometry(track)
    except (TrackError, GhostError) as e:  # each names its file
        print(display_name(str(e)), file=err)
        return 1
    except FileNotFoundError:
        print(f"{display_name(ghost_path)}: no such file", file=err)
        return 1
    started = time.perf_counter()
    lap_time = replay_lap(ghost, World(geom))
    wall = time.perf_counter() - started
    same = lap_time is not None and clock(lap_time) == clock(ghost.lap_time)
    if json_out:
        doc = {"track": track.name, "lap_time": lap_time, "ghost_lap_time": ghost.lap_time,
               "same": same, "steps": ghost.steps, "wall_seconds": wall}  # fmt: skip
        print(json.dumps(doc), file=out)
    else:
        shown = "no finish" if lap_time is None else clock(lap_time)
        print(f"{track.name}: ghost lap {shown} ({ghost.steps} steps in {wall:.2f} s)", file=out)
    if lap_time is None:
        print(f"{display_name(ghost_path)}: the ghost's lap does not reach the finish",
              file=err)  # fmt: skip
        return 1
    if not same:
        print(f"{display_name(ghost_path)}: the lap took {clock(lap_time)} again, the ghost "
              f"was {clock(ghost.lap_time)}", file=err)  # fmt: skip
        return 1
    return 0


class _Trace:
    """The per-step CSV trace, written in batches; every OSError becomes one line naming
    the file."""

    def __init__(self, path: str | os.PathLike):
        self.name = display_name(path)
        try:
            self.file = open(path, "w", encoding="utf-8", newline="")  # noqa: SIM115
        except OSError as e:
            raise self._failed("cannot write the trace", e) from None
        self.rows: list[str] = [TRACE_HEADER]

    def row(self, sim: RaceSim, reset: bool) -> None:
        car = sim.car
        n = sim.steps
        values = [n * DT, *car.position.tolist(), *car.velocity.tolist(), *car.up.tolist()]
        state = "reset" if reset else car.mode
        self.rows.append(f"{n}," + ",".join(map(repr, values)) + f",{state}\n")
        if len(self.rows) >= TRACE_BATCH:
            self._flush()

    def close(self) -> None:
        self._flush()
        try:
            self.file.close()
        except OSError as e:
            raise self._failed("cannot write the trace", e) from None

    def abandon(self) -> None:
        """After a failure: close without another error (the data is lost anyway)."""
        try:
            self.file.close()
        except OSError:
            pass

    def _flush(self) -> None:
        try:
            self.file.write("".join(self.rows))
        except OSError as e:
            raise self._failed("cannot write the trace", e) from None
        self.rows.clear()

    def _failed(self, what: str, e: OSError) -> _TraceFailed:
        return _TraceFailed(f"{self.name}: {what}: {os_reason(e)}")


def _report(ev: RaceEvent, out: TextIO) -> None:
    match ev:
        case CheckpointPassed():
            print(f"  lap {ev.lap} checkpoint {ev.gate + 1}: {clock(ev.time)}{_diffs(ev)}",
                  file=out)  # fmt: skip
        case LapCompleted():
            print(f"lap {ev.lap}: {clock(ev.time)}{_diffs(ev)}", file=out)
        case SprintFinished():
            print(f"finish: {clock(ev.time)}{_diffs(ev)}", file=out)
        case CarReset():
            print(f"  lap {ev.lap}: reset to the last checkpoint at {clock(ev.time)}", file=out)
        case RecordsNotSaved():
            print(f"  {ev.message}", file=out)


def _diffs(ev: GatePassed) -> str:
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

