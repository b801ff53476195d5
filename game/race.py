"""Time trial rules (pure): countdown, checkpoint gates in order, laps or a sprint, splits and
their differences to the previous and the best lap, and best times kept per track.

Progress is the car's arc length on the centre line, found by projecting the car onto the line
near its previous value (a window of arc length), so the road above or below a bridge and the
other side of a loop are never confused with the road the car is on. A gate is passed when
that progress moves forward across it, and only the next gate in order counts; a lap counts
when its finish gate is reached with every checkpoint passed in order.

What happens is reported as typed events (one frozen dataclass per kind, dispatched by type);
each has a `name`, its kind in JSON output.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import ClassVar

import numpy as np

from gforce.files import (
    WriteError,
    display_name,
    read_regular,
    user_records_dir,
    write_atomic,
)
from gforce.physics.car import CarState, Event
from gforce.physics.trackline import TrackLine, joint_s
from gforce.track.build import TrackGeometry
from gforce.track.model import Track, TrackError
from gforce.track.trackfile import dumps_track

COUNTDOWN = 3.0  # seconds of 3-2-1 before the start
MAX_STEP = 50.0  # m of progress in one update; more is a jump (a reset, a fall), not driving
RECORDS_FORMAT = "gforce-records"
RECORDS_VERSION = 1
MAX_RECORDS_BYTES = 1024 * 1024  # a few hundred bytes per track; more is not ours


class RacePhase(Enum):
    COUNTDOWN = "countdown"  # the car waits for the start signal
    RACING = "racing"
    FINISHED = "finished"  # the last lap or the sprint is done: the clock has stopped


@dataclass
class Gate:
    index: int  # checkpoints 0..n-1 in driving order; the finish line is gate n
    s: float  # arc length (the finish of a circuit: 0, its start line)
    position: np.ndarray
    tangent: np.ndarray
    up: np.ndarray
    right: np.ndarray
    width: float
    finish: bool = False


@dataclass
class Lap:
    time: float
    splits: list[float]  # lap time at each checkpoint


# --- what the race announces ----------------------------------------------------------------
@dataclass(frozen=True)
class RaceEvent:
    """Base of every race event; `name` is the event's kind in JSON and stats output."""

    name: ClassVar[str] = "event"

    def as_dict(self) -> dict[str, object]:
        """{"kind": name, **fields}: the event as JSON output shows it."""
        return {"kind": self.name, **asdict(self)}


@dataclass(frozen=True)
class CountdownTick(RaceEvent):
    """The countdown shows a new number (2, then 1; 3 is shown from the start)."""

    name: ClassVar[str] = "countdown"
    number: int


@dataclass(frozen=True)
class Go(RaceEvent):
    """The start signal: the clock starts and the car may move."""

    name: ClassVar[str] = "go"
    lap: int = 1


@dataclass(frozen=True)
class GatePassed(RaceEvent):
    """Base of the three gate events: the lap time there and the differences to the same
    point of the previous lap and of the best lap (None when there is none yet)."""

    time: float  # lap time at the gate, interpolated inside the step that crossed it
    lap: int  # 1-based lap the gate belongs to
    gate: int  # the gate's index (the finish line is the last gate)
    diff_previous: float | None = None
    diff_best: float | None = None


@dataclass(frozen=True)
class CheckpointPassed(GatePassed):
    name: ClassVar[str] = "checkpoint"


@dataclass(frozen=True)
class LapCompleted(GatePassed):
    """A circuit's lap, the last one included."""

    name: ClassVar[str] = "lap"


@dataclass(frozen=True)
class SprintFinished(GatePassed):
    """An open track's finish line: the race is over."""

    name: ClassVar[str] = "finish"


@dataclass(frozen=True)
class CarReset(RaceEvent):
    """The car was put back at its last checkpoint (the R key, or after a fall)."""

    name: ClassVar[str] = "reset"
    time: float  # lap time when it happened
    lap: int


@dataclass(frozen=True)
class RecordsNotSaved(RaceEvent):
    """The best times could not be written; the race goes on. `message` is one line."""

    name: ClassVar[str] = "records-not-saved"
    message: str


@dataclass
class Records:
    best_lap: Lap | None = None
    best_splits: list[float | None] = field(default_factory=list)  # best time at each checkpoint


# --- the race -------------------------------------------------------------------------------
class Race:
    def __init__(self, geom: TrackGeometry, laps: int | None = None,
                 countdown: float = COUNTDOWN, store: RecordStore | None = None,
                 line: TrackLine | None = None, start_s: float = 0.0):  # fmt: skip
        """start_s > 0: a test run from there (the editor's "race from here"): the gates
        behind it are not asked for, and the first lap ends at the finish line."""
        self.closed = geom.closed
        self.line = line or TrackLine(geom.centerline())
        self.gates = make_gates(geom, self.line)
        self.checkpoints = len(self.gates) - 1
        self.target_laps = laps if self.closed else 1  # None: laps until the player stops
        self._far = max(15.0, 1.5 * float(self.line.width.max()))
        self.store = store
        self.records = store.load() if store else Records()
        self.phase = RacePhase.COUNTDOWN if countdown > 0 else RacePhase.RACING
        self.countdown_left = float(countdown)
        self.clock = 0.0  # race time since the start signal
        self.lap_start = 0.0
        self.next_gate = 0
        self.splits: list[float] = []
        self.laps: list[Lap] = []
        self.s = float(start_s)  # the car's progress
        if start_s > 0.0:
            self.next_gate = next(i for i, g in enumerate(self.gates)
                                  if g.finish or g.s > start_s)  # fmt: skip

    # --- what the game shows ------------------------------------------------------------------
    @property
    def running(self) -> bool:
        """True while the car may move: not during the countdown, not after the finish."""
        return self.phase is RacePhase.RACING

    @property
    def countdown_number(self) -> int:
        """3, 2, 1 during the countdown; 0 otherwise."""
        if self.phase is not RacePhase.COUNTDOWN:
            return 0
        return max(0, math.ceil(self.countdown_left))

    @property
    def lap_time(self) -> float:
        """The main timer: 0 during the countdown, the running lap's time while racing, and
        the final lap's (or the sprint's) time once finished."""
        if self.phase is RacePhase.FINISHED and self.laps:
            return self.laps[-1].time
        return self.clock - self.lap_start

    @property
    def lap_number(self) -> int:
        return len(self.laps) + (0 if self.phase is RacePhase.FINISHED else 1)

    @property
    def best(self) -> Lap | None:
        return self.records.best_lap

    @property
    def finished(self) -> bool:
        return self.phase is RacePhase.FINISHED

    # --- updates ------------------------------------------------------------------------------
    def update(self, car: CarState, events: list[Event], dt: float) -> list[RaceEvent]:
        """After each physics step (or each step of the countdown): what happened."""
        if self.phase is RacePhase.COUNTDOWN:
            return self._count_down(dt)
        if self.phase is RacePhase.FINISHED:
            return []
        start = self.clock
        self.clock += dt
        if any(e.kind == "reset" for e in events):
            self.s = car.checkpoint_s
            return [CarReset(self.lap_time, self.lap_number)]
        s_new, dist = self.line.project(car.position, self.s, beyond_ends=True)
        if dist > self._far and car.on_track:  # on another part of the track (fell off a bridge)
            self.s = car.s
            return []
        frac = self._crossing(self.s, s_new, self.gates[self.next_gate])
        self.s = s_new
        if frac is None:
            return []
        return self._pass(car, start + frac * dt)

    def _count_down(self, dt: float) -> list[RaceEvent]:
        shown = self.countdown_number
        self.countdown_left -= dt
        if self.countdown_left <= 0.0:
            self.phase = RacePhase.RACING  # the clock starts at the signal, with the car
            return [Go()]
        if self.countdown_number < shown:
            return [CountdownTick(self.countdown_number)]
        return []

    # --- rules --------------------------------------------------------------------------------
    def _crossing(self, s_old: float, s_new: float, gate: Gate) -> float | None:
        """Fraction of this update at which the progress crossed the gate going forward."""
        if self.closed:
            length = self.line.length
            ds = (s_new - s_old + 0.5 * length) % length - 0.5 * length
            ahead = (gate.s - s_old) % length
        else:
            ds = s_new - s_old
            ahead = gate.s - s_old
        if ds <= 0.0 or ds > MAX_STEP or not 0.0 < ahead <= ds:
            return None
        return ahead / ds

    def _pass(self, car: CarState, when: float) -> list[RaceEvent]:
        gate = self.gates[self.next_gate]
        lap_time = when - self.lap_start
        number = len(self.laps) + 1
        car.last_checkpoint = gate.index
        car.checkpoint_s = gate.s
        previous = self.laps[-1] if self.laps else None
        best = self.records.best_lap
        if not gate.finish:
            i = gate.index
            self.splits.append(lap_time)
            self.next_gate += 1
            to_previous = _diff(lap_time, previous.splits, i) if previous else None
            to_best = _diff(lap_time, best.splits, i) if best else None
            return [CheckpointPassed(lap_time, number, i, to_previous, to_best)]
        kind = LapCompleted if self.closed else SprintFinished
        out: list[RaceEvent] = [kind(lap_time, number, gate.index,
                                     lap_time - previous.time if previous else None,
                                     lap_time - best.time if best else None)]  # fmt: skip
        lap = Lap(lap_time, list(self.splits))
        self.laps.append(lap)
        self.splits = []
        self.next_gate = 0
        self.lap_start = when
        if self.target_laps is not None and len(self.laps) >= self.target_laps:
            self.phase = RacePhase.FINISHED
        failure = self._remember(lap)
        if failure is not None:
            out.append(RecordsNotSaved(failure))
        return out

    def _remember(self, lap: Lap) -> str | None:
        """Keep a new best lap and best splits; the store's one-line message when they could
        not be written (a race never stops for a file)."""
        rec = self.records
        changed = False
        if rec.best_lap is None or lap.time < rec.best_lap.time:
            rec.best_lap = Lap(lap.time, list(lap.splits))
            changed = True
        best = list(rec.best_splits) + [None] * (len(lap.splits) - len(rec.best_splits))
        for i, t in enumerate(lap.splits):
            if best[i] is None or t < best[i]:
                best[i] = t
                changed = True
        rec.best_splits = best
        return self.store.save(rec) if changed and self.store else None


def _diff(t: float, splits: list[float], i: int) -> float | None:
    return t - splits[i] if i < len(splits) else None


def make_gates(geom: TrackGeometry, line: TrackLine) -> list[Gate]:
    """Checkpoint gates at the track's checkpoint joints in driving order, then the finish.

    A checkpoint on the start line (or, on an open track, on either end) is the start or the
    finish itself, so it is not a gate of its own; a joint listed twice is one gate."""
    found: set[float] = set()
    for point in geom.track.checkpoints:
        s = joint_s(geom, point)
        if s is None or s <= 0.0 or s >= line.length:
            continue
        found.add(s)
    spots = sorted(found) + [0.0 if geom.closed else line.length]
    gates = []
    for i, s in enumerate(spots):
        pos, t, u, r, w = line.frame(s)
        gates.append(Gate(i, s, pos, t, u, r, w, finish=i == len(spots) - 1))
    return gates


# --- best times on disk ---------------------------------------------------------------------
def track_key(track: Track) -> str:
    """A file name for a track's records: its name, and a hash of its canonical content and
    its name (so an edited track starts with fresh records)."""
    try:
        content = dumps_track(track)
    except TrackError:  # extras that cannot be written: the geometry still names the track
        content = repr((track.control_array().tolist(), track.segments, track.closed,
                        track.checkpoints))  # fmt: skip
    digest = hashlib.sha256(f"{track.name}\n{content}".encode()).hexdigest()[:16]
    slug = re.sub(r"[^a-z0-9]+", "-", track.name.lower()).strip("-")[:40] or "track"
    return f"{slug}-{digest}"


class RecordStore:
    """Best lap and best splits of one track, as JSON in the user's records folder
    (gforce.files.user_records_dir), one file per track."""

    def __init__(self, track: Track, folder: Path | None = None):
        self.track_name = track.name
        self.path = (folder or user_records_dir()) / f"{track_key(track)}.json"

    def load(self) -> Records:
        """The stored records; a missing or unreadable file is no records, never an error."""
        try:
            doc = json.loads(read_regular(self.path, MAX_RECORDS_BYTES).decode("utf-8"))
            if doc.get("format") != RECORDS_FORMAT or doc.get("version") != RECORDS_VERSION:
                return Records()
            best = doc.get("best_lap")
            lap = None
            if best is not None:
                lap = Lap(_time(best["time"]), [_time(t) for t in best["splits"]])
            splits = [None if t is None else _time(t) for t in doc.get("best_splits", [])]
            return Records(lap, splits)
        except (OSError, ValueError, TypeError, KeyError, AttributeError, RecursionError):
            return Records()

    def save(self, records: Records) -> str | None:
        """Write the records atomically (a crash leaves the old file or the new one). Never
        raises: returns None when saved, else one line saying what was not saved and why, for
        the status line (a race never stops because a file could not be written)."""
        doc = {
            "format": RECORDS_FORMAT,
            "version": RECORDS_VERSION,
            "track": self.track_name,
            "best_lap": None if records.best_lap is None else
            {"time": records.best_lap.time, "splits": records.best_lap.splits},
            "best_splits": records.best_splits,
        }  # fmt: skip
        try:
            write_atomic(self.path, json.dumps(doc, indent=1, allow_nan=False) + "\n")
        except WriteError as err:
            return f"best times not saved: {display_name(self.path.name)}: {err.reason}"
        except (ValueError, TypeError) as err:  # a time that is not a number cannot be stored
            return f"best times not saved: {display_name(str(err))}"
        return None


def _time(value: object) -> float:
    t = float(value)  # type: ignore[arg-type]
    if not math.isfinite(t) or t < 0.0:
        raise ValueError("not a time")
    return t
