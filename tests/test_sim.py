"""The race simulation the game and `gforce drive` share: the race rules through RaceSim, on
small tracks, with no window (countdown, go, checkpoints in order, splits and their differences,
laps, the sprint's finish and final time, resets, falls, records and a store that cannot write),
and the game's autopilot sprint timed exactly as `gforce drive --boost` times it."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest

from gforce.physics.car import Controls, place
from gforce.race import (
    CarReset,
    CheckpointPassed,
    CountdownTick,
    GatePassed,
    Go,
    LapCompleted,
    RacePhase,
    Records,
    RecordsNotSaved,
    RecordStore,
    SprintFinished,
)
from gforce.sim import DT, FINISH_STAND, MAX_STEPS_PER_FRAME, FixedSteps, RaceSim
from gforce.track.build import TrackGeometry
from gforce.track.design import from_hermite, from_parametric

SPRINT_TRK = Path(__file__).resolve().parent.parent / "tracks" / "sprint.trk"
ROOM = 20_000  # steps any race here takes at most


def small_ring():
    """A 126 m circle with three checkpoints: a lap takes a few hundred steps."""

    def curve(u):
        t = 2 * np.pi * u
        return np.stack((20.0 * np.cos(t), np.zeros_like(t), -20.0 * np.sin(t)), axis=1)

    return from_parametric(curve, 8, True, width=12.0, name="Small Ring",
                           checkpoint_joints=(2, 4, 6))  # fmt: skip


def short_sprint(length: float = 60.0):
    """Flat and straight, one checkpoint halfway."""
    x = [0.0, 0.5 * length, length]
    return from_hermite([(v, 0, 0) for v in x], [(0.5 * length, 0, 0)] * 3, [0.0] * 3,
                        [12.0] * 3, False, name="Short Sprint", checkpoint_joints=(1,))  # fmt: skip


def run(sim: RaceSim, controls: Controls | None = None, until=None) -> list:
    """Steps until the race is finished (or until(events of the step) is true)."""
    got = []
    for _ in range(ROOM):
        events = sim.step(controls)
        got += events
        if sim.finished or (until is not None and until(events)):
            return got
    raise AssertionError("the race did not end")


def of(events, kind) -> list:
    return [e for e in events if isinstance(e, kind)]


def car_bytes(sim: RaceSim) -> bytes:
    c = sim.car
    return np.concatenate((c.position, c.velocity, c.forward, c.up)).tobytes()


FULL_DISK = "records.json: cannot write: no space left on the disk"


class FailingStore:
    """A records store that cannot write: its save says so in one line, as RecordStore's does."""

    def __init__(self):
        self.saved = 0

    def load(self) -> Records:
        return Records()

    def save(self, records: Records) -> str:
        self.saved += 1
        return FULL_DISK


# --- the countdown --------------------------------------------------------------------------
def test_the_car_waits_through_the_countdown_then_goes():
    sim = RaceSim(TrackGeometry(short_sprint()), countdown=3.0, autopilot=True, boost=True)
    still = car_bytes(sim)
    shown, events = [], []
    while sim.race.phase is RacePhase.COUNTDOWN:
        shown.append(sim.race.countdown_number)
        assert sim.race.lap_time == 0.0 and not sim.race.running
        events += sim.step(Controls(throttle=1.0, reset=True))  # nothing moves it yet
        assert car_bytes(sim) == still and sim.steps == 0
    assert sorted(set(shown), reverse=True) == [3, 2, 1] and shown[0] == 3
    assert abs(len(shown) * DT - 3.0) <= DT  # three seconds of fixed steps
    assert events == [CountdownTick(2), CountdownTick(1), Go()]
    assert sim.resets == 0  # R during the countdown does nothing
    for _ in range(30):
        sim.step()
    assert sim.steps == 30 and car_bytes(sim) != still and sim.car.speed > 1.0
    assert sim.race.lap_time == pytest.approx(30 * DT, abs=1e-12)


def test_frames_of_any_length_run_the_same_steps():
    """The game's frames feed real time to the fixed steps: whatever their lengths (and stalls
    dropped), the same inputs give the same race, step for step."""
    geom = TrackGeometry(short_sprint())
    fixed = RaceSim(geom, countdown=0.0, autopilot=True)
    trace = []
    while not fixed.finished:
        fixed.step()
        trace.append(car_bytes(fixed))
    game = RaceSim(geom, countdown=1.0, autopilot=True)
    clock, rng, seen = FixedSteps(), random.Random(7), []
    while not game.finished:
        dt = rng.choice((1 / 240, 1 / 60, 1 / 30, 0.1, 0.5))  # 0.5 s: a stall, time dropped
        for _ in range(clock.take(dt)):
            game.step()
            if game.steps > len(seen):  # the car took a physics step
                seen.append(car_bytes(game))
        assert 0.0 <= clock.alpha <= 1.0
    assert game.steps == fixed.steps and game.race.laps == fixed.race.laps
    assert seen == trace
    assert FixedSteps().take(10.0) == MAX_STEPS_PER_FRAME


# --- a circuit: laps, splits and their differences ------------------------------------------
@pytest.fixture(scope="module")
def circuit():
    """Three laps by the autopilot; on the third the player brakes for half a second."""
    sim = RaceSim(TrackGeometry(small_ring()), laps=3, countdown=0.0, autopilot=True)
    events = run(sim, until=lambda evs: len(of(evs, LapCompleted)) > 0)
    events += run(sim, until=lambda evs: len(of(evs, LapCompleted)) > 0)
    sim.autopilot = False
    for _ in range(60):
        events += sim.step(Controls(brake=1.0))
    sim.autopilot = True
    events += run(sim)
    return sim, events


def test_laps_count_their_checkpoints_in_order(circuit):
    sim, events = circuit
    kinds = [type(e) for e in events]
    assert kinds == ([CheckpointPassed] * 3 + [LapCompleted]) * 3  # the last lap is a lap too
    assert [e.gate for e in events] == [0, 1, 2, 3] * 3
    assert [e.lap for e in events] == [1] * 4 + [2] * 4 + [3] * 4
    for lap in sim.race.laps:
        assert 0.0 < lap.splits[0] < lap.splits[1] < lap.splits[2] < lap.time
    assert sim.finished and sim.race.lap_number == 3 and sim.falls == sim.resets == 0


def test_splits_show_the_difference_to_the_last_and_the_best_lap(circuit):
    sim, events = circuit
    laps = sim.race.laps
    first, second, third = (events[4 * k : 4 * k + 4] for k in range(3))
    assert all(e.diff_previous is None and e.diff_best is None for e in first)
    assert second[-1].time < first[-1].time  # a flying lap is faster: green
    for e in second:
        reference = laps[0].splits[e.gate] if e.gate < 3 else laps[0].time
        assert e.diff_previous == e.time - reference and e.diff_best == e.diff_previous
    best = laps[1]  # the fastest of the first two
    for e in third:
        assert e.diff_previous == e.diff_best  # the previous lap is the best one
        reference = best.splits[e.gate] if e.gate < 3 else best.time
        assert e.diff_best == e.time - reference
    assert third[-1].diff_previous > 0.5  # braking cost time: red
    assert sim.race.best == best


def test_after_the_last_lap_the_timer_shows_it_and_nothing_moves(circuit):
    sim, _ = circuit
    assert sim.race.lap_time == sim.race.laps[-1].time
    before, steps = car_bytes(sim), sim.steps
    assert [sim.step() for _ in range(10)] == [[]] * 10
    assert car_bytes(sim) == before and sim.steps == steps


# --- a sprint: the finish, its time, the records --------------------------------------------
@pytest.fixture
def records(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    return tmp_path / "records"


def test_a_sprint_finishes_standing_on_its_line_and_keeps_its_time(records):
    track = short_sprint()
    geom = TrackGeometry(track)
    sim = RaceSim(geom, countdown=0.0, autopilot=True, store=RecordStore(track, records))
    events = run(sim)
    assert [type(e) for e in events] == [CheckpointPassed, SprintFinished]
    finish = events[-1]
    assert finish.time == sim.race.laps[0].time and 0.0 < events[0].time < finish.time
    assert sim.race.lap_time == finish.time  # the main timer shows the final time
    end = sim.world.pose(geom.length - FINISH_STAND)[0]
    assert np.allclose(sim.car.position, end) and sim.car.speed == 0.0 and sim.car.on_track
    assert sim.previous.position.tobytes() == sim.car.position.tobytes()  # no blur back
    still = car_bytes(sim)
    assert all(sim.step() == [] for _ in range(120))  # a second later: nothing moves
    assert car_bytes(sim) == still and sim.race.lap_time == finish.time
    saved = json.loads(next(records.glob("*.json")).read_text())
    assert saved["best_lap"] == {"time": finish.time, "splits": [events[0].time]}
    again = RaceSim(geom, countdown=0.0, autopilot=True, store=RecordStore(track, records))
    assert again.race.best.time == finish.time
    rerun = run(again)
    assert rerun[-1].time == finish.time and rerun[-1].diff_best == 0.0  # same race, same time
    assert rerun[-1].diff_previous is None


def test_a_store_that_cannot_write_is_reported_once_and_the_race_goes_on(tmp_path):
    track = short_sprint()
    store = FailingStore()
    sim = RaceSim(TrackGeometry(track), countdown=0.0, autopilot=True, store=store)
    events = run(sim)
    assert [type(e) for e in events] == [CheckpointPassed, SprintFinished, RecordsNotSaved]
    assert events[-1].message == sim.records_error == FULL_DISK and store.saved == 1
    assert sim.finished and len(sim.race.laps) == 1
    blocked = tmp_path / "a file"
    blocked.write_text("not a folder")
    real = RaceSim(TrackGeometry(track), countdown=0.0, autopilot=True,
                   store=RecordStore(track, blocked / "records"))  # fmt: skip
    got = run(real)
    assert isinstance(got[-1], RecordsNotSaved) and len(got[-1].message.splitlines()) == 1
    assert real.race.lap_time == got[-2].time


# --- resets and falls -----------------------------------------------------------------------
def test_reset_puts_the_car_back_at_the_last_checkpoint():
    geom = TrackGeometry(short_sprint(120.0))
    sim = RaceSim(geom, countdown=0.0, autopilot=True)  # the player's R still counts
    run(sim, until=lambda evs: len(of(evs, CheckpointPassed)) > 0)
    gate = sim.race.gates[0]
    for _ in range(30):
        sim.step()
    got = sim.step(Controls(reset=True))
    assert len(got) == 1 and isinstance(got[0], CarReset) and got[0].lap == 1
    assert np.allclose(sim.car.position, gate.position) and sim.car.speed == 0.0
    assert np.allclose(sim.car.forward, gate.tangent) and sim.resets == 1 and sim.falls == 0
    rest = run(sim)
    assert [type(e) for e in rest] == [SprintFinished]  # the checkpoint is not counted twice
    assert rest[0].time > got[0].time


def test_a_fall_is_counted_and_the_car_comes_back():
    sim = RaceSim(TrackGeometry(short_sprint()), countdown=0.0)
    sim.car.position = np.array((0.0, 5.0, 500.0))  # thrown far off the road
    sim.car.on_track = False
    got = run(sim, until=lambda evs: len(evs) > 0)
    assert [type(e) for e in got] == [CarReset] and sim.falls == 1 and sim.resets == 1
    assert np.allclose(sim.car.position, sim.world.pose(0.0)[0]) and sim.car.on_track


def test_checkpoints_jumped_over_do_not_count():
    geom = TrackGeometry(short_sprint(120.0))
    sim = RaceSim(geom, countdown=0.0)
    place(sim.car, sim.world, 100.0)  # past the checkpoint in one jump
    sim.car.velocity = sim.car.forward * 20.0
    got = run(sim, Controls(throttle=1.0), until=lambda evs: sim.car.s >= geom.length - 1.0)
    assert got == [] and not sim.finished  # the finish needs the checkpoint first


# --- the world after an edit ----------------------------------------------------------------
def test_after_an_edit_the_race_restarts_on_the_new_road():
    track = short_sprint()
    geom = TrackGeometry(track)
    sim = RaceSim(geom, countdown=0.5, autopilot=True)
    first = run(sim)[-1].time
    geom_before = geom.length
    for point in track.points[-2:]:  # the end and its handle 40 m further
        point.pos = (point.pos[0] + 40.0, *point.pos[1:])
    geom.rebuild(None)
    sim.rebuild_world()
    assert sim.race.phase is RacePhase.COUNTDOWN and sim.steps == 0
    assert sim.world.line.length == TrackGeometry(track).length > geom_before + 39.0
    assert np.allclose(sim.car.position, (0.0, 0.0, 0.0))
    got = run(sim)
    assert isinstance(got[-1], SprintFinished) and got[-1].time > first + 1.0
    assert np.allclose(sim.car.position, sim.world.pose(geom.length - FINISH_STAND)[0])


def test_events_keep_their_json_names():
    cp = CheckpointPassed(1.5, 1, 0, None, -0.25)
    assert cp.as_dict() == {"kind": "checkpoint", "time": 1.5, "lap": 1, "gate": 0,
                            "diff_previous": None, "diff_best": -0.25}  # fmt: skip
    names = {c.name for c in (CountdownTick, Go, CheckpointPassed, LapCompleted,
                              SprintFinished, CarReset, RecordsNotSaved)}  # fmt: skip
    assert names == {"countdown", "go", "checkpoint", "lap", "finish", "reset",
                     "records-not-saved"}  # fmt: skip
    assert isinstance(cp, GatePassed) and Go().as_dict() == {"kind": "go", "lap": 1}


