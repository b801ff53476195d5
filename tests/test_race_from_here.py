"""Race from here: Shift+Tab in the editor starts a test run at the selected joint, keeps no
records, and Tab comes back to the same editor view; plain Tab still races the whole track."""

from __future__ import annotations

import esper
import numpy as np
import pytest

from gforce import resources
from gforce.components.car import Car
from gforce.physics.trackline import joint_s
from gforce.state import Mode

from .ecs_world import HeadlessGame

TRACKS = resources.shipped_tracks_dir()


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path / "data"


def car_state():
    return next(iter(esper.get_component(Car)))[1].state


def test_shift_tab_races_from_the_selected_joint_and_tab_returns_to_the_same_view():
    game = HeadlessGame(TRACKS / "default.trk", mode=Mode.EDITOR, autopilot=True)
    track, geom = game.document.track, game.document.geometry
    seg = track.segments[2]
    game.res.tool.selected = seg[1]  # a handle: the run starts at its segment's joint
    orbit = game.res.view.orbit
    orbit.yaw, orbit.pitch, orbit.distance = 123.0, 33.0, 222.0
    view = (orbit.target.copy(), orbit.distance, orbit.yaw, orbit.pitch)
    game.key("tab", shift=True)
    assert game.res.ui.mode is Mode.RACE
    sim = game.res.race.sim
    s0 = joint_s(geom, seg[0])
    assert sim.test_run and sim.race.s == pytest.approx(s0)
    start = np.asarray(geom.centerline().position)[np.argmin(abs(geom.centerline().s - s0))]
    assert np.linalg.norm(car_state().position - start) < 3.0
    assert all(g.finish or g.s > s0 for g in sim.race.gates[sim.race.next_gate:])
    game.frames(120, dt=0.1)  # countdown, then the autopilot drives on from the joint
    assert sim.race.s > s0 + 20.0
    game.key("tab")
    assert game.res.ui.mode is Mode.EDITOR
    assert (orbit.target == view[0]).all() and (orbit.distance, orbit.yaw, orbit.pitch) == view[1:]
    game.key("tab")  # Tab: the whole track again, from the start line
    assert not game.res.race.sim.test_run and game.res.race.sim.race.s == 0.0


def test_a_test_run_keeps_no_records_and_its_partial_lap_is_no_ghost(data_dir):
    game = HeadlessGame(TRACKS / "default.trk", mode=Mode.EDITOR, autopilot=True)
    track = game.document.track
    game.res.tool.selected = track.segments[-1][0]  # the last joint: the finish is near
    game.key("tab", shift=True)
    sim = game.res.race.sim
    for _ in range(600):
        game.frame(dt=0.1)
        if sim.race.laps:
            break
    assert sim.race.laps, "the test run never reached the finish line"
    assert sim.store is None and game.res.race.medal is None
    assert not (data_dir / "ghosts").exists() or not any((data_dir / "ghosts").iterdir())


def test_race_from_here_needs_a_selected_point_and_road_ahead():
    game = HeadlessGame(TRACKS / "sprint.trk", mode=Mode.EDITOR)
    game.res.tool.selected = None
    game.key("tab", shift=True)
    assert game.res.ui.mode is Mode.EDITOR and "select a point" in game.document.status.text
    game.res.tool.selected = game.document.track.segments[-1][-1]  # the finish of a sprint
    game.key("tab", shift=True)
    assert game.res.ui.mode is Mode.EDITOR and "track ends here" in game.document.status.text
