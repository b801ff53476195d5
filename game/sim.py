"""One race simulation: the car's physics, the race rules and the autopilot, advanced in fixed
steps of 1/120 s. The game's physics system and `gforce drive` both step it, so the same
inputs give the same race, bit for bit, in either.

During the countdown the car waits (its state does not change and no physics step is taken),
so a race with a countdown is the same race as one without, started later. After the finish a
sprint's car stands on its finish line instead of rolling off the end of the road.
"""

from __future__ import annotations

from dataclasses import dataclass

from gforce.physics.autopilot import Autopilot
from gforce.physics.car import CarParams, CarState, Controls, Event, new_car, place, step
from gforce.physics.world import World
from gforce.race import (
    COUNTDOWN,
    CarReset,
    LapCompleted,
    Race,
    RaceEvent,
    RecordsNotSaved,
    RecordStore,
    SprintFinished,
)
from gforce.track.build import TrackGeometry
from gforce.track.model import TrackError

DT = 1.0 / 120.0  # the fixed physics step, in seconds
CAR_LENGTH = 4.3  # m, bumper to bumper: a shorter road has nothing to race on
FINISH_STAND = 0.5  # m before its finish line where a finished sprint's car stands
MAX_STEPS_PER_FRAME = 24  # after a stall, drop time rather than spiral


class FixedSteps:
    """The accumulator of "Fix Your Timestep!": real frame time in, whole fixed steps out.

    `take(frame_dt)` says how many steps of DT this frame runs; after a stall longer than
    MAX_STEPS_PER_FRAME steps the rest of the time is dropped (the game slows down instead of
    spiralling). `alpha` is how far the frame is between the last two steps, for rendering.
    Dropping or spreading time changes when steps run, never what a step does.
    """

    def __init__(self, max_steps: int = MAX_STEPS_PER_FRAME):
        self.max_steps = max_steps
        self.accumulator = 0.0

    def take(self, frame_dt: float) -> int:
        self.accumulator += frame_dt
        n = 0
        while self.accumulator >= DT and n < self.max_steps:
            self.accumulator -= DT
            n += 1
        if n == self.max_steps:
            self.accumulator = 0.0
        return n

    @property
    def alpha(self) -> float:
        return min(1.0, self.accumulator / DT)

    def reset(self) -> None:
        self.accumulator = 0.0


# One step's controls as recorded: (throttle, brake, steer, boost, reset).
StepControls = tuple[float, float, float, bool, bool]


@dataclass
class LapRecording:
    """One lap as a ghost replays it: the car and the race's progress when its recording began
    (the start line before the first step, or just after the previous lap's finish), the lap
    time already run then (the part of the crossing step past the line), the controls of every
    physics step to the one that crossed the finish, and the lap time the race gave."""

    start: CarState
    start_s: float
    elapsed: float
    controls: list[StepControls]
    time: float


class RaceSim:
    """A race on one track geometry.

    `step(controls)` advances one fixed step and returns the race events of that step.
    With `autopilot`, the autopilot drives (boosting if `boost`) and only the player's reset
    (R) is taken from `controls`. `laps=None` races laps until the player stops (a sprint is
    always one run). Best times are loaded from and saved to `store`; a store that cannot
    write gives a `RecordsNotSaved` event (and `records_error`), never an exception.
    Every lap's controls are recorded (`last_lap`), for the ghost.
    """

    def __init__(self, geom: TrackGeometry, *, laps: int | None = 1,
                 countdown: float = COUNTDOWN, autopilot: bool = False, boost: bool = False,
                 store: RecordStore | None = None, world: World | None = None,
                 params: CarParams | None = None, start_s: float = 0.0):  # fmt: skip
        if geom.length < CAR_LENGTH:
            raise TrackError(f"the track is {geom.length:.3g} m long, shorter than one car "
                             f"({CAR_LENGTH} m): nothing to race")  # fmt: skip
        if laps is not None and laps < 1:
            raise ValueError(f"laps must be at least 1 (or None), got {laps}")
        self.geom = geom
        self.target_laps = laps
        self.countdown = float(countdown)
        self.autopilot = autopilot
        self.boost = boost
        self.store = store
        self.params = params or CarParams()
        self.start_s = float(start_s)  # > 0: a test run from there (see Race)
        self._world = world if world is not None else World(geom)
        self._pilot: Autopilot | None = None
        self.restart()

    # --- state ---------------------------------------------------------------------------------
    @property
    def car(self) -> CarState:
        """The car now (updated in place by every step)."""
        return self._car

    @property
    def previous(self) -> CarState:
        """The car one fixed step earlier: rendering interpolates from it to `car`."""
        return self._previous

    @property
    def race(self) -> Race:
        return self._race

    @property
    def world(self) -> World:
        return self._world

    @property
    def steps(self) -> int:
        """Physics steps the car has taken (the countdown and the time after the finish take
        none), so `steps * DT` is the simulated driving time."""
        return self._steps

    @property
    def finished(self) -> bool:
        return self._race.finished

    @property
    def test_run(self) -> bool:
        """A run from the middle of the track (the editor's "race from here"): its times are
        not records, not ghosts and earn no medals."""
        return self.start_s > 0.0

    @property
    def falls(self) -> int:
        """Times the car fell off the track (and was put back)."""
        return self._falls

    @property
    def resets(self) -> int:
        """Times the car was put back at its last checkpoint: R, and after every fall."""
        return self._resets

    @property
    def car_events(self) -> list[Event]:
        """What the car met in the last step (walls, leaving the road, landings, falls...):
        for sounds and effects; empty when the car did not move."""
        return self._car_events

    @property
    def last_lap(self) -> LapRecording | None:
        """The recording of the last lap completed (a sprint: the run), or None."""
        return self._last_lap

    @property
    def lap_steps(self) -> int:
        """Physics steps taken in the current lap's recording so far (a ghost keeps in step
        with the car by taking as many)."""
        return len(self._lap_controls)

    @property
    def records_error(self) -> str | None:
        """The last message of a failed records save, or None."""
        return self._records_error

    # --- lifecycle -----------------------------------------------------------------------------
    def restart(self) -> None:
        """A new race on the same track: the car back on the start line, the countdown again,
        the best times kept."""
        self._race = Race(self.geom, laps=self.target_laps, countdown=self.countdown,
                          store=self.store, line=self._world.line,
                          start_s=self.start_s)  # fmt: skip
        self._car = new_car(self._world, self.start_s, self.params)
        self._previous = self._car.copy()
        self._steps = self._falls = self._resets = 0
        self._records_error: str | None = None
        self._car_events: list[Event] = []
        self._last_lap: LapRecording | None = None
        self._begin_lap_recording()

    def _begin_lap_recording(self) -> None:
        race = self._race
        self._lap_start = self._car.copy()
        self._lap_start_s = race.s
        self._lap_elapsed = race.clock - race.lap_start
        self._lap_controls: list[StepControls] = []

    def rebuild_world(self, store: RecordStore | None = None) -> None:
        """After the geometry was re-meshed in place (an edit): the world's chunk index and
        centre line and the autopilot's plan follow it, and the race restarts. An edited track
        is a new track for the best times: `store` holds its records (None: none kept)."""
        self._world.rebuild()
        self._pilot = None
        self.store = store
        self.restart()

    # --- one fixed step ------------------------------------------------------------------------
    def step(self, controls: Controls | None = None) -> list[RaceEvent]:
        """Advance one fixed step of DT seconds; returns what the race announced."""
        car = self._car
        self._previous = car.copy()
        car_events: list[Event] = []
        if self._race.running:  # the car waits for the start signal, and stops at the finish
            used = self._controls_for(controls)
            self._lap_controls.append((float(used.throttle), float(used.brake),
                                       float(used.steer), bool(used.boost), bool(used.reset)))
            car_events = step(car, used, self._world, DT)
            self._steps += 1
            self._falls += sum(1 for e in car_events if e.kind == "fall")
        self._car_events = car_events
        events = self._race.update(car, car_events, DT)
        for ev in events:
            if isinstance(ev, CarReset):
                self._resets += 1
            elif isinstance(ev, SprintFinished):
                place(car, self._world, max(0.0, self._race.gates[-1].s - FINISH_STAND))
                self._previous = car.copy()
            elif isinstance(ev, RecordsNotSaved):
                self._records_error = ev.message
            if isinstance(ev, (LapCompleted, SprintFinished)):
                self._last_lap = LapRecording(self._lap_start, self._lap_start_s,
                                              self._lap_elapsed, self._lap_controls, ev.time)
                self._begin_lap_recording()
        return events

    def _controls_for(self, controls: Controls | None) -> Controls:
        if not self.autopilot:
            return controls if controls is not None else Controls()
        reset = controls is not None and controls.reset
        if self._pilot is None:
            self._pilot = Autopilot(self.geom, boost=self.boost, params=self.params)
        self._pilot.boost = self.boost
        c = self._pilot.controls(self._car)
        c.reset = reset
        return c
