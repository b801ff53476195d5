"""Time trial rules: countdown, gates in order, laps, splits, differences, records, resets."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gforce.physics.car import Event, new_car, place
from gforce.physics.world import World
from gforce.race import (
    MAX_STEP,
    CarReset,
    CheckpointPassed,
    CountdownTick,
    Go,
    LapCompleted,
    Race,
    RacePhase,
    RecordStore,
    SprintFinished,
    track_key,
)
from tests import physics_tracks as pt

DT = 1.0 / 120.0


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="module")
def oval():
    track = pt.oval()
    geom = pt.build(track)
    return track, geom, World(geom)


class Driver:
    """Moves a car along the centre line at a given speed, as the physics would."""

    def __init__(self, race: Race, world: World, s: float = 0.0):
        self.race, self.world = race, world
        self.car = new_car(world, s)
        self.u = s  # unwrapped arc length
        self.events = []

    def to(self, s: float, speed: float) -> list:
        """Drive at `speed` m/s, in steps of the physics, until unwrapped arc length s is
        reached or passed (forwards or backwards)."""
        got = []
        direction = 1.0 if s >= self.u else -1.0
        while (s - self.u) * direction > 1e-12:
            self.u += direction * speed * DT
            self.put(self.u)
            got += self.race.update(self.car, [], DT)
        self.events += got
        return got

    def put(self, u: float) -> None:
        line = self.world.line
        pos, t, up, _, _ = line.frame(u)
        if not line.closed and u > line.length:  # off the end: straight on (and falling)
            pos = pos + (u - line.length) * t
        self.car.position, self.car.forward, self.car.up = pos, t, up
        self.car.s = line.wrap(u)


def kinds(events) -> list[type]:
    return [type(e) for e in events]


def test_countdown_then_go(oval):
    _, geom, world = oval
    race = Race(geom, countdown=3.0)
    car = new_car(world)
    shown, t, events = [], 0.0, []
    while race.phase is RacePhase.COUNTDOWN:
        shown.append(race.countdown_number)
        assert not race.running
        events += race.update(car, [], DT)
        t += DT
    assert shown[0] == 3 and sorted(set(shown), reverse=True) == [3, 2, 1]
    assert events == [CountdownTick(2), CountdownTick(1), Go()]
    assert race.running and abs(t - 3.0) < 1.5 * DT and race.lap_time == 0.0


def test_gates_stand_at_the_checkpoint_joints(oval):
    track, geom, world = oval
    race = Race(geom, countdown=0)
    assert race.checkpoints == 3 and race.gates[-1].finish and race.gates[-1].s == 0.0
    for gate, point in zip(race.gates, track.checkpoints, strict=False):
        assert np.allclose(gate.position, track.points[point].pos, atol=1e-6)
    assert [g.s for g in race.gates[:-1]] == sorted(g.s for g in race.gates[:-1])


def test_laps_splits_and_differences(oval):
    _, geom, world = oval
    race = Race(geom, laps=3, countdown=0)
    d = Driver(race, world)
    length = geom.length
    gates = [g.s for g in race.gates[:-1]]
    lap1 = d.to(length, 120.0)
    assert kinds(lap1) == [CheckpointPassed] * 3 + [LapCompleted]
    for e, s in zip(lap1, gates, strict=False):
        assert abs(e.time - s / 120.0) < 1e-6 and e.diff_previous is None and e.diff_best is None
    assert abs(lap1[-1].time - length / 120.0) < 1e-6
    # Later laps change speed inside the step that crosses the line: exact within a step.
    lap2 = d.to(2 * length, 150.0)
    for e, s in zip(lap2, gates, strict=False):
        assert abs(e.time - s / 150.0) < DT
        assert abs(e.diff_previous - (e.time - lap1[e.gate].time)) < 1e-12
        assert e.diff_best == e.diff_previous  # lap 1 was the best so far
    lap3 = d.to(3 * length, 135.0)
    for e in lap3:
        assert abs(e.diff_previous - e.diff_best) < 1e-12  # lap 2 is the best now
        assert e.diff_previous > 0.0
    assert race.finished and [lap.time for lap in race.laps] == pytest.approx(
        [length / 120.0, length / 150.0, length / 135.0], abs=DT
    )
    assert race.laps[1].splits == pytest.approx([s / 150.0 for s in gates], abs=DT)
    assert race.best is not None and race.best.time == race.laps[1].time
    assert race.lap_time == race.laps[-1].time  # the main timer keeps the final lap's time


def test_checkpoints_count_only_in_order(oval):
    _, geom, world = oval
    race = Race(geom, countdown=0)
    d = Driver(race, world)
    g = [gate.s for gate in race.gates[:-1]]
    d.to(g[0] - 5.0, 90.0)
    # Jump past the first two gates (as if teleported): nothing is credited.
    d.u = g[1] + 5.0
    d.put(d.u)
    assert race.update(d.car, [], DT) == []
    assert race.next_gate == 0
    assert d.to(geom.length + 1.0, 90.0) == []  # the finish does not count a lap
    got = d.to(geom.length + g[0] + 1.0, 90.0)  # the missed checkpoint, a lap later
    assert kinds(got) == [CheckpointPassed] and got[0].gate == 0
    # Backwards over it and forwards again: it counted once.
    assert d.to(geom.length + g[0] - 10.0, 60.0) == []
    got = d.to(2 * geom.length + 1.0, 90.0)
    assert kinds(got) == [CheckpointPassed, CheckpointPassed, LapCompleted]
    assert race.laps[0].time > geom.length / 90.0  # the lap took the long way round


def test_sprint_is_timed_start_to_finish():
    geom = pt.build(pt.sprint())
    world = World(geom)
    race = Race(geom, laps=5, countdown=0)  # laps mean nothing on a sprint
    d = Driver(race, world)
    got = d.to(geom.length + 20.0, 75.0)  # past the end: the projection stays at the end
    assert kinds(got) == [CheckpointPassed, CheckpointPassed, SprintFinished]
    assert got[-1].time == pytest.approx(geom.length / 75.0, abs=1e-6)  # between steps
    assert race.finished and len(race.laps) == 1 and len(race.laps[0].splits) == 2
    assert d.to(geom.length + 40.0, 75.0) == []
    assert race.lap_time == got[-1].time  # the main timer shows the sprint's time, not 0


def test_best_lap_saved_and_reloaded(oval, data_dir):
    track, geom, world = oval
    race = Race(geom, laps=2, countdown=0, store=RecordStore(track))
    d = Driver(race, world)
    d.to(geom.length, 120.0)
    d.to(2 * geom.length, 132.0)
    path = data_dir / "records" / f"{track_key(track)}.json"
    doc = json.loads(path.read_text())
    assert doc["format"] == "gforce-records" and doc["track"] == track.name
    assert doc["best_lap"]["time"] == race.laps[1].time
    assert doc["best_splits"] == race.laps[1].splits
    again = Race(geom, countdown=0, store=RecordStore(track))
    assert again.best.time == race.best.time and again.best.splits == race.best.splits
    d2 = Driver(again, world)
    first = d2.to(geom.length, 150.0)
    assert first[-1].diff_best == pytest.approx(geom.length / 150.0 - race.laps[1].time)
    assert first[-1].diff_previous is None  # no previous lap in this session
    assert json.loads(path.read_text())["best_lap"]["time"] == pytest.approx(geom.length / 150.0)


def test_records_are_per_track_and_survive_bad_files(oval, data_dir):
    track, _, _ = oval
    other = track.copy()
    other.name = "Another Name"
    moved = track.copy()
    moved.points[1].pos = (moved.points[1].pos[0] + 1.0, *moved.points[1].pos[1:])
    keys = {track_key(track), track_key(other), track_key(moved)}
    assert len(keys) == 3 and track_key(track) == track_key(track.copy())
    store = RecordStore(track)
    store.path.parent.mkdir(parents=True, exist_ok=True)
    store.path.write_text("{not json")
    assert store.load().best_lap is None
    store.path.write_text(json.dumps({"format": "gforce-records", "version": 1,
                                      "best_lap": {"time": "NaN", "splits": []}}))  # fmt: skip
    assert store.load().best_lap is None


def test_reset_to_last_checkpoint(oval):
    _, geom, world = oval
    race = Race(geom, countdown=0)
    d = Driver(race, world)
    g = race.gates
    d.to(g[1].s + 30.0, 90.0)
    assert d.car.last_checkpoint == 1 and d.car.checkpoint_s == g[1].s
    place(d.car, world, d.car.checkpoint_s)  # what the physics does on R
    event = race.update(d.car, [Event("reset")], DT)
    assert event == [CarReset(race.lap_time, 1)] and np.allclose(d.car.position, g[1].position)
    assert d.car.speed == 0.0 and np.allclose(d.car.forward, g[1].tangent)
    d.u = g[1].s
    got = d.to(g[2].s + 1.0, 90.0)
    assert kinds(got) == [CheckpointPassed] and got[0].gate == 2


def test_physics_reset_event_resyncs_progress(oval):
    _, geom, world = oval
    race = Race(geom, countdown=0)
    d = Driver(race, world)
    d.to(race.gates[0].s + 40.0, 90.0)
    d.put(race.gates[0].s)  # the physics put the car back at its checkpoint
    got = race.update(d.car, [Event("fall"), Event("reset")], DT)
    assert kinds(got) == [CarReset] and race.s == race.gates[0].s
    d.u = race.gates[0].s
    assert kinds(d.to(race.gates[1].s + 1, 90.0)) == [CheckpointPassed]


def test_progress_follows_the_road_over_a_bridge_and_a_loop():
    for track in (pt.figure_eight(), pt.loop()):
        geom = pt.build(track)
        world = World(geom)
        race = Race(geom, countdown=0)
        d = Driver(race, world)
        last = 0.0
        for k in range(1, int(geom.length // 3)):
            d.to(3.0 * k, 60.0)
            if geom.closed and race.s < 1.0:
                break
            assert race.s >= last - 1e-9  # never jumps to the other deck or loop side
            assert abs(race.s - world.line.wrap(3.0 * k)) < 1e-6
            last = race.s
    assert MAX_STEP > 60.0 / 120.0 * 10  # a car at 10× top speed still counts its gates
