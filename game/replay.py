"""Replays: a run kept as the controls of every physics step from the race start (the
countdown included), so playing it back is re-simulating it (the physics is deterministic).

A replay file is UTF-8 JSON, format `gforce-replay` version 1. It carries the track it was
raced on (the track file's own text) and that track's content hash, so it plays on its own
and a damaged or edited copy is refused. The inputs are run-length coded: a row
[count, throttle, brake, steer, flags] stands for `count` equal steps (flags: 1 boost,
2 reset); floats are written so they read back bit for bit.

Loading never shows a traceback: every problem is one `ReplayError` line naming the file and
the place.
"""

from __future__ import annotations

import json
import math
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gforce.files import WriteError, display_name, read_regular, user_data_dir, write_atomic
from gforce.physics.car import Controls
from gforce.race import COUNTDOWN
from gforce.sim import DT
from gforce.track.model import Track, TrackError
from gforce.track.trackfile import content_hash, dumps_track, loads_track

FORMAT = "gforce-replay"
VERSION = 1
SUFFIX = ".replay"
MAX_STEPS = 120 * 3600  # one hour of driving: a longer run keeps its first hour
MAX_FILE_BYTES = 48 * 1024 * 1024  # the largest track file and an hour of pad inputs
FINISH_TAIL = 240  # steps kept after the finish (2 s: the car standing on its line)
BOOST, RESET = 1, 2  # flag bits of an input row
KEYS = {"format", "version", "track_hash", "track", "countdown", "laps", "autopilot", "boost",
        "steps", "inputs"}  # fmt: skip


class ReplayError(ValueError):
    """A replay that cannot be read or played; `str(err)` is one line."""


@dataclass(frozen=True)
class WatchReplay:
    """Event: watch a replay (None: the run just raced, from the recorder)."""

    replay: Replay | None = None


@dataclass(frozen=True)
class SaveReplay:
    """Event: save the run just raced into the user's replay folder."""


@dataclass
class Replay:
    track: Track  # the track raced
    track_hash: str  # its content_hash: the key that says the inputs belong to it
    inputs: np.ndarray  # (steps, 5) float64: throttle, brake, steer, boost, reset
    countdown: float = COUNTDOWN
    laps: int | None = None  # None: laps until the player stopped
    autopilot: bool = False  # the autopilot drove (only resets are in the inputs)
    boost: bool = False  # ... and boosted

    @property
    def steps(self) -> int:
        return len(self.inputs)

    @property
    def duration(self) -> float:
        """Seconds from the race start (the countdown's first step) to the last step."""
        return self.steps * DT

    def controls(self, i: int) -> Controls:
        t, b, s, boost, reset = self.inputs[i].tolist()
        return Controls(t, b, s, bool(boost), bool(reset))

    # --- the file -----------------------------------------------------------------------------
    def dumps(self) -> str:
        doc = {"format": FORMAT, "version": VERSION, "track_hash": self.track_hash,
               "countdown": self.countdown, "laps": self.laps, "autopilot": self.autopilot,
               "boost": self.boost, "steps": self.steps, "inputs": _encode(self.inputs),
               "track": dumps_track(self.track)}  # fmt: skip
        return json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n"

    def save(self, path: str | os.PathLike) -> Path:
        """Write the file atomically; raises WriteError (one line)."""
        return write_atomic(Path(path), self.dumps())


def load_replay(path: str | os.PathLike) -> Replay:
    name = display_name(os.fspath(path))
    try:
        data = read_regular(path, MAX_FILE_BYTES)
    except FileNotFoundError:
        raise ReplayError(f"{name}: no such file") from None
    except OSError as err:
        raise ReplayError(display_name(str(err))) from None
    return loads_replay(data, name)


def loads_replay(data: bytes | str, source: str = "<replay>") -> Replay:
    def fail(what: str) -> ReplayError:
        return ReplayError(f"{source}: {what}")

    try:
        doc = json.loads(data, parse_constant=_no_constant)
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        raise fail(f"not a replay file (bad JSON: {_short(err)})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise fail(f"not a replay file (no \"format\": \"{FORMAT}\")")
    if doc.get("version") != VERSION:
        raise fail(f"replay version {_short(doc.get('version'))} is not supported "
                   f"(this game reads version {VERSION})")  # fmt: skip
    missing = sorted(KEYS - doc.keys())
    if missing:
        raise fail(f"missing {', '.join(missing)}")
    if not isinstance(doc["track"], str):
        raise fail("track: not a track file's text")
    try:
        track, _ = loads_track(doc["track"], f"{source}: track")
    except TrackError as err:
        raise ReplayError(str(err)) from None
    if doc["track_hash"] != content_hash(track):
        raise fail("track_hash: does not match its track (the file was damaged or edited)")
    countdown = doc["countdown"]
    if not _number(countdown) or not 0.0 <= countdown <= 60.0:
        raise fail(f"countdown: {_short(countdown)} is not 0 to 60 seconds")
    laps = doc["laps"]
    if laps is not None and (type(laps) is not int or not 1 <= laps <= 10_000):
        raise fail(f"laps: {_short(laps)} is not a number of laps")
    for key in ("autopilot", "boost"):
        if type(doc[key]) is not bool:
            raise fail(f"{key}: {_short(doc[key])} is not true or false")
    steps = doc["steps"]
    if type(steps) is not int or not 0 < steps <= MAX_STEPS:
        raise fail(f"steps: {_short(steps)} is not 1 to {MAX_STEPS}")
    inputs = _decode(doc["inputs"], steps, fail)
    return Replay(track, doc["track_hash"], inputs, float(countdown), laps, doc["autopilot"],
                  doc["boost"])  # fmt: skip


def _encode(inputs: np.ndarray) -> list[list]:
    """Run-length rows [count, throttle, brake, steer, flags]."""
    if not len(inputs):
        return []
    change = np.any(inputs[1:] != inputs[:-1], axis=1)
    starts = np.concatenate(([0], np.flatnonzero(change) + 1))
    counts = np.diff(np.append(starts, len(inputs)))
    rows = inputs[starts]
    flags = (rows[:, 3] > 0).astype(int) * BOOST + (rows[:, 4] > 0).astype(int) * RESET
    return [[int(n), t, b, s, int(f)] for n, (t, b, s), f in
            zip(counts.tolist(), rows[:, :3].tolist(), flags.tolist(), strict=True)]  # fmt: skip


def _decode(rows: object, steps: int, fail) -> np.ndarray:
    if not isinstance(rows, list) or not rows:
        raise fail("inputs: not a list of input rows")
    counts, values = [], []
    for i, row in enumerate(rows):
        place = f"inputs[{i}]"
        if not isinstance(row, list) or len(row) != 5:
            raise fail(f"{place}: not [count, throttle, brake, steer, flags]")
        n, t, b, s, f = row
        if type(n) is not int or n < 1 or n > steps:
            raise fail(f"{place}: count {_short(n)} is not 1 to {steps}")
        if not (_number(t) and 0.0 <= t <= 1.0 and _number(b) and 0.0 <= b <= 1.0):
            raise fail(f"{place}: throttle and brake must be 0 to 1")
        if not (_number(s) and -1.0 <= s <= 1.0):
            raise fail(f"{place}: steer {_short(s)} is not -1 to 1")
        if type(f) is not int or not 0 <= f <= BOOST | RESET:
            raise fail(f"{place}: flags {_short(f)} is not 0 to 3")
        counts.append(n)
        values.append((float(t), float(b), float(s), float(f & BOOST), float((f & RESET) // 2)))
    if sum(counts) != steps:
        raise fail(f"inputs: {sum(counts)} steps, but steps says {steps}")
    return np.repeat(np.array(values, dtype=np.float64), counts, axis=0)


def _number(v: object) -> bool:
    return type(v) in (int, float) and math.isfinite(v)


def _no_constant(text: str):
    raise ValueError(f"{text} is not a number")


def _short(v: object) -> str:
    text = display_name(repr(v) if not isinstance(v, BaseException) else str(v))
    return text if len(text) <= 40 else text[:37] + "..."


# --- recording in the race ----------------------------------------------------------------------
class RunRecorder:
    """The controls of the run being raced, one row per RaceSim step, from its race start.

    The physics system calls `record(sim, controls)` before each `sim.step(controls)`; a new
    race (a new RaceSim or a restart) starts a new run. Recording stops FINISH_TAIL steps
    after the finish and at MAX_STEPS. The rows are run-length coded as they come, so a run
    held on the keyboard costs a few rows a second.
    """

    def __init__(self) -> None:
        self._race = None
        self._runs: list[list] = []  # [count, throttle, brake, steer, boost, reset]
        self.steps = 0
        self.track_hash: str | None = None
        self.autopilot = self.boost = False
        self.laps: int | None = None
        self.countdown = COUNTDOWN
        self._tail = FINISH_TAIL

    def record(self, sim, controls: Controls) -> None:
        if sim.race is not self._race:
            self._start(sim)
        if self.steps >= MAX_STEPS or self._tail <= 0:
            return
        if sim.finished:
            self._tail -= 1
        row = (float(controls.throttle), float(controls.brake), float(controls.steer),
               float(bool(controls.boost)), float(bool(controls.reset)))  # fmt: skip
        last = self._runs[-1] if self._runs else None
        if last is not None and tuple(last[1:]) == row:
            last[0] += 1
        else:
            self._runs.append([1, *row])
        self.steps += 1

    def _start(self, sim) -> None:
        self._race = sim.race
        self._runs = []
        self.steps = 0
        self._tail = FINISH_TAIL
        self.track_hash = content_hash(sim.geom.track)
        self.autopilot, self.boost = bool(sim.autopilot), bool(sim.boost)
        self.laps, self.countdown = sim.target_laps, sim.countdown

    def replay(self, track: Track) -> Replay | None:
        """The run so far as a replay of `track`; None when nothing was recorded on it."""
        if not self.steps or self.track_hash != content_hash(track):
            return None
        runs = np.array(self._runs, dtype=np.float64)
        inputs = np.repeat(runs[:, 1:], runs[:, 0].astype(np.int64), axis=0)
        return Replay(track, self.track_hash, inputs, self.countdown, self.laps, self.autopilot,
                      self.boost)  # fmt: skip


# --- where saved replays go ---------------------------------------------------------------------
def user_replays_dir() -> Path:
    return user_data_dir() / "replays"


def replay_path(track: Track, when: float | None = None) -> Path:
    """A new file name in the replay folder: the track's name and the time of saving."""
    slug = re.sub(r"[^\w-]+", "-", track.name, flags=re.UNICODE).strip("-")[:40] or "track"
    stamp = time.strftime("%Y-%m-%d %H.%M.%S", time.localtime(when))
    return user_replays_dir() / f"{slug} {stamp}{SUFFIX}"


def save_run(replay: Replay, path: Path | None = None) -> tuple[Path | None, str]:
    """Save a replay; never raises. (path written or None, one line for the status line)."""
    target = path or replay_path(replay.track)
    try:
        written = replay.save(target)
    except WriteError as err:
        return None, f"replay not saved: {display_name(str(err))}"
    return written, f"replay saved: {display_name(str(written))}"
