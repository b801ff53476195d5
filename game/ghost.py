"""Ghosts: the best lap of a track kept as the controls of each of its physics steps, with the
car as it was when the lap began. The physics is deterministic, so stepping a second car with
those controls on the same world drives the same lap again, to the same time.

A ghost file is UTF-8 JSON, format `gforce-ghost` version 1, in the user's data folder as
ghosts/<content hash>.json. It names the content hash of the track it was driven on: a ghost
whose hash is not the track's is refused (the road changed, so the lap would not be the same).
The controls are run-length coded: a row [count, throttle, brake, steer, flags] stands for
`count` equal steps (flags: 1 boost, 2 reset); floats are written so they read back bit for
bit. Loading never shows a traceback: every problem is one `GhostError` line naming the file.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from gforce.files import WriteError, display_name, read_regular, user_data_dir, write_atomic
from gforce.physics.car import CarParams, CarState, Controls, step
from gforce.physics.world import World
from gforce.race import LapCompleted, Race, SprintFinished
from gforce.sim import DT, LapRecording
from gforce.track.model import Track
from gforce.track.trackfile import content_hash

FORMAT = "gforce-ghost"
VERSION = 1
MAX_STEPS = 120 * 3600  # an hour of driving; a longer lap is not kept
MAX_FILE_BYTES = 48 * 1024 * 1024  # an hour of pad inputs, one row a step
BOOST, RESET = 1, 2  # flag bits of a controls row
VECTORS = ("position", "velocity", "forward", "up")
SCALARS = ("speed", "engine_temp", "s", "air_time", "steer_angle", "checkpoint_s")
FLAGS = ("overheated", "boosting", "on_track", "sliding", "wall_contact")


class GhostError(ValueError):
    """A ghost that cannot be read, or that belongs to another track; one line."""


@dataclass
class Ghost:
    """A lap to race against: its controls (steps, 5) float64 (throttle, brake, steer, boost,
    reset), the car and race progress at its start (see gforce.sim.LapRecording), its time,
    and the content hash of the track it was driven on."""

    track_hash: str
    track_name: str
    lap_time: float
    start: CarState
    start_s: float
    elapsed: float
    controls: np.ndarray

    @property
    def steps(self) -> int:
        return len(self.controls)

    @classmethod
    def from_lap(cls, lap: LapRecording, track: Track, track_hash: str | None = None) -> Ghost:
        """The ghost of a recorded lap on `track` (whose content hash the caller may know)."""
        controls = np.array(lap.controls, dtype=np.float64).reshape(-1, 5)
        return cls(track_hash or content_hash(track), track.name, float(lap.time), lap.start.copy(),
                   float(lap.start_s), float(lap.elapsed), controls)  # fmt: skip

    def step_controls(self, i: int) -> Controls:
        t, b, s, boost, reset = self.controls[i].tolist()
        return Controls(t, b, s, boost != 0.0, reset != 0.0)

    def belongs_to(self, track: Track) -> bool:
        return self.track_hash == content_hash(track)

    # --- the file ------------------------------------------------------------------------------
    def dumps(self) -> str:
        car = self.start
        start = {k: getattr(car, k).tolist() for k in VECTORS}
        start.update({k: float(getattr(car, k)) for k in SCALARS})
        start.update({k: bool(getattr(car, k)) for k in FLAGS})
        start["last_checkpoint"] = int(car.last_checkpoint)
        doc = {"format": FORMAT, "version": VERSION, "track_hash": self.track_hash,
               "track": self.track_name, "lap_time": self.lap_time, "steps": self.steps,
               "start": start, "start_s": self.start_s, "elapsed": self.elapsed,
               "params": {f.name: getattr(car.params, f.name) for f in fields(CarParams)},
               "controls": _run_lengths(self.controls)}  # fmt: skip
        return json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n"

    @classmethod
    def loads(cls, text: str | bytes, source: str = "<string>") -> Ghost:
        """Parse a ghost file's text; GhostError (one line naming `source`) when it is not
        a ghost this game can replay."""
        name = display_name(source)
        try:
            doc = json.loads(text)
        except (ValueError, RecursionError) as err:
            raise GhostError(f"{name}: not a ghost file: {_json_reason(err)}") from None
        try:
            return _build(doc)
        except (KeyError, TypeError, ValueError, IndexError) as err:
            raise GhostError(f"{name}: not a usable ghost: {_reason(err)}") from None


def ghosts_dir() -> Path:
    return user_data_dir() / "ghosts"


def ghost_path(track: Track) -> Path:
    """Where the best lap's ghost of a track is kept: named by the track's content hash."""
    return ghosts_dir() / f"{content_hash(track)}.json"


def read_ghost(path: str | os.PathLike) -> Ghost:
    """A ghost file; FileNotFoundError when there is none, GhostError (one line) when it
    cannot be read or is not a ghost."""
    try:
        data = read_regular(path, MAX_FILE_BYTES)
    except FileNotFoundError:
        raise
    except OSError as err:  # a ReadError is one line naming the file already
        raise GhostError(display_name(str(err))) from None
    return Ghost.loads(data, os.fspath(path))


def load_for(track: Track, path: str | os.PathLike) -> Ghost:
    """The ghost in `path`, checked to belong to `track` (GhostError otherwise)."""
    ghost = read_ghost(path)
    if not ghost.belongs_to(track):
        raise GhostError(f"{display_name(path)}: this ghost was driven on another track or on "
                         f"another version of {display_name(track.name)!r}")  # fmt: skip
    return ghost


def save_ghost(ghost: Ghost, path: str | os.PathLike | None = None) -> str | None:
    """Write the ghost (by default to its track's place); None when saved, else one line
    saying what was not saved and why (a race never stops for a file)."""
    target = Path(path) if path is not None else ghosts_dir() / f"{ghost.track_hash}.json"
    try:
        write_atomic(target, ghost.dumps())
    except WriteError as err:
        return f"ghost not saved: {display_name(target.name)}: {err.reason}"
    except ValueError as err:  # a number JSON cannot hold
        return f"ghost not saved: {display_name(str(err))}"
    return None


# --- replaying -------------------------------------------------------------------------------
class GhostRun:
    """A ghost's lap driven again on `world`, one physics step at a time, under the same race
    rules as the race (so a reset goes back to the same checkpoint). `lap_time` is set by the
    step that crosses the finish; `done` after it or when the controls run out."""

    def __init__(self, ghost: Ghost, world: World):
        self.ghost = ghost
        self.world = world
        self.car = ghost.start.copy()
        self.previous = self.car.copy()
        self.race = Race(world.geom, laps=None, countdown=0.0, line=world.line)
        self.race.s = ghost.start_s
        self.race.lap_start = -ghost.elapsed  # the race clock starts at the first step
        self.index = 0
        self.lap_time: float | None = None

    @property
    def done(self) -> bool:
        return self.lap_time is not None or self.index >= self.ghost.steps

    def step(self) -> None:
        if self.done:
            return
        car = self.car
        self.previous = car.copy()
        events = step(car, self.ghost.step_controls(self.index), self.world, DT)
        self.index += 1
        for ev in self.race.update(car, events, DT):
            if isinstance(ev, (LapCompleted, SprintFinished)):
                self.lap_time = ev.time


def replay_lap(ghost: Ghost, world: World) -> float | None:
    """The lap time the ghost's controls drive on `world` (None: no finish within them)."""
    run = GhostRun(ghost, world)
    while not run.done:
        run.step()
    return run.lap_time


# --- the file's parts ------------------------------------------------------------------------
def _run_lengths(controls: np.ndarray) -> list[list[float | int]]:
    """Rows [count, throttle, brake, steer, flags], one per run of equal steps."""
    if len(controls) == 0:
        return []
    flags = controls[:, 3] * BOOST + controls[:, 4] * RESET
    values = np.column_stack((controls[:, :3], flags))
    starts = np.flatnonzero(np.r_[True, np.any(values[1:] != values[:-1], axis=1)])
    counts = np.diff(np.r_[starts, len(values)])
    return [[int(n), *map(float, row[:3]), int(row[3])]
            for n, row in zip(counts.tolist(), values[starts], strict=True)]  # fmt: skip


def _controls(rows: object, steps: int) -> np.ndarray:
    if not isinstance(rows, list):
        raise ValueError("controls: not a list")
    counts = np.empty(len(rows), dtype=np.int64)
    values = np.empty((len(rows), 5), dtype=np.float64)
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != 5:
            raise ValueError(f"controls row {i}: not [count, throttle, brake, steer, flags]")
        n, t, b, s, f = row
        if type(n) is not int or not 1 <= n <= MAX_STEPS or type(f) is not int or not 0 <= f <= 3:
            raise ValueError(f"controls row {i}: a bad count or flags")
        values[i] = (_finite(t, "throttle"), _finite(b, "brake"), _finite(s, "steer"),
                     f & BOOST, (f & RESET) >> 1)  # fmt: skip
        counts[i] = n
    if int(counts.sum()) != steps:
        raise ValueError(f"controls: {int(counts.sum())} steps, the header says {steps}")
    return np.repeat(values, counts, axis=0)


def _build(doc: object) -> Ghost:
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ValueError(f"not a {FORMAT} file")
    if doc.get("version") != VERSION:
        raise ValueError(f"version {doc.get('version')!r}, this game reads version {VERSION}")
    track_hash = doc["track_hash"]
    if not isinstance(track_hash, str) or not track_hash.isalnum():
        raise ValueError("track_hash: not a hash")
    steps = doc["steps"]
    if type(steps) is not int or not 1 <= steps <= MAX_STEPS:
        raise ValueError(f"steps: not a count from 1 to {MAX_STEPS}")
    lap_time = _finite(doc["lap_time"], "lap_time")
    if lap_time <= 0.0:
        raise ValueError("lap_time: not a time")
    start = doc["start"]
    if not isinstance(start, dict):
        raise ValueError("start: not an object")
    params_doc = doc["params"]
    if not isinstance(params_doc, dict):
        raise ValueError("params: not an object")
    params = CarParams(**{f.name: _finite(params_doc[f.name], f.name) for f in fields(CarParams)})
    car = CarState(*(_vector(start[k], k) for k in VECTORS), params=params)
    for k in SCALARS:
        setattr(car, k, _finite(start[k], k))
    for k in FLAGS:
        if not isinstance(start[k], bool):
            raise ValueError(f"{k}: not true or false")
        setattr(car, k, start[k])
    if type(start["last_checkpoint"]) is not int:
        raise ValueError("last_checkpoint: not an integer")
    car.last_checkpoint = start["last_checkpoint"]
    name = doc.get("track", "")
    return Ghost(track_hash, name if isinstance(name, str) else "", lap_time, car,
                 _finite(doc["start_s"], "start_s"), _finite(doc["elapsed"], "elapsed"),
                 _controls(doc["controls"], steps))  # fmt: skip


def _finite(value: object, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{what}: not a finite number")
    return float(value)


def _vector(value: object, what: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{what}: not three numbers")
    return np.array([_finite(v, what) for v in value], dtype=np.float64)


def _reason(err: Exception) -> str:
    if isinstance(err, KeyError):
        return f"{err.args[0]} is missing"
    return display_name(str(err)) or type(err).__name__


def _json_reason(err: Exception) -> str:
    if isinstance(err, RecursionError):
        return "nested too deeply"
    if isinstance(err, UnicodeDecodeError):
        return "not UTF-8 text"
    return display_name(str(err).split(":")[0])
