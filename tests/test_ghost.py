"""Ghosts: a recorded lap driven again gives the same time to the millisecond, in the game and
through `gforce drive --ghost`; the game keeps its best lap as the ghost and shows it; a
changed track drops its ghost with a message; a damaged ghost file is one line."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce import cli
from gforce.drive import clock
from gforce.editor.commands import SetWidth
from gforce.ghost import Ghost, GhostError, ghost_path, load_for, read_ghost
from gforce.state import Mode
from gforce.track.trackfile import save_track

from .ecs_world import HeadlessGame
from .physics_tracks import oval

FAST_FRAME = 0.1  # s: twelve physics steps a frame, so a lap takes few frames


def small_oval():
    return oval(30.0, 16.0, 10.0)


@dataclass
class Raced:
    track_file: Path
    laps: list  # gforce.sim.LapRecording of each lap, as the game's RaceSim recorded them
    ghost_after_lap_1: Ghost
    shown_in_lap_2: list  # (ghost position, car position, the ghost's lap time) a frame
    ghost_file: Path


@pytest.fixture(scope="module")
def raced(tmp_path_factory):
    """Two laps of the autopilot in the headless game on a small oval: the standing lap
    leaves a ghost, which drives beside the car in the flying lap, which beats it."""
    data = tmp_path_factory.mktemp("raced")
    track_file = data / "oval.trk"
    save_track(small_oval(), track_file)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GFORCE_DATA_DIR", str(data / "data"))
        game = HeadlessGame(track_file, autopilot=True)
        sim, view = game.res.race.sim, game.res.ghost
        laps, shown, first = [], [], None
        for _ in range(400):
            game.frame(dt=FAST_FRAME)
            if sim.last_lap is not None and (not laps or laps[-1] is not sim.last_lap):
                laps.append(sim.last_lap)
                if len(laps) == 1:
                    first = read_ghost(ghost_path(game.document.track))
            if len(laps) == 1 and view.visible:
                shown.append((view.state.position.copy(), sim.car.position.copy(),
                              view.lap_time))  # fmt: skip
            if len(laps) == 2:
                break
        return Raced(track_file, laps, first, shown, ghost_path(game.document.track))


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path / "data"


def test_the_game_keeps_its_best_lap_as_ghost_and_shows_it_beside_the_car(raced):
    assert len(raced.laps) == 2, "the autopilot did not finish two laps"
    lap1, lap2 = raced.laps
    assert lap2.time < lap1.time and lap2.elapsed > 0.0  # the flying lap starts mid-step
    assert raced.ghost_after_lap_1.lap_time == lap1.time
    assert len(raced.shown_in_lap_2) > 10  # the ghost drove the second lap ...
    assert all(t == lap1.time for _, _, t in raced.shown_in_lap_2)
    gaps = [np.linalg.norm(g - c) for g, c, _ in raced.shown_in_lap_2]
    assert max(gaps) > 1.0  # ... on its own line: its standing start is behind the flying car
    assert read_ghost(raced.ghost_file).lap_time == lap2.time  # and the faster lap replaced it


def test_drive_ghost_reproduces_the_games_lap_and_refuses_another_tracks_ghost(
        raced, tmp_path, capsys):  # fmt: skip
    best = raced.laps[1]
    assert cli.main(["drive", str(raced.track_file), "--ghost", str(raced.ghost_file),
                     "--json"]) == 0  # fmt: skip
    doc = json.loads(capsys.readouterr().out)
    assert doc["same"] and doc["lap_time"] == pytest.approx(best.time, abs=1e-9)
    assert clock(doc["lap_time"]) == clock(best.time)

    wider = small_oval()
    wider.points[2].width += 1.0
    other_file = tmp_path / "wider.trk"
    save_track(wider, other_file)
    assert cli.main(["drive", str(other_file), "--ghost", str(raced.ghost_file)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another version" in err and raced.ghost_file.name in err


def test_a_changed_track_drops_its_ghost_with_a_message(raced, tmp_path):
    track, laps = small_oval(), raced.laps
    track_file = tmp_path / "oval.trk"
    save_track(track, track_file)
    ghost_path(track).parent.mkdir(parents=True)
    ghost_path(track).write_text(Ghost.from_lap(laps[0], track).dumps(), encoding="utf-8")
    game = HeadlessGame(track_file)
    game.frame()
    assert game.systems["ghost"].ghost is not None and game.res.ghost.visible
    doc = game.document
    game.res.ui.switch(Mode.EDITOR)
    assert doc.apply(SetWidth(doc.track, 2, doc.track.points[2].width + 1.0))
    game.frame()
    game.res.ui.switch(Mode.RACE)
    game.frames(2)
    assert game.systems["ghost"].ghost is None and not game.res.ghost.visible
    assert "ghost was dropped" in doc.status.current()


def test_a_ghost_file_of_another_shape_under_this_tracks_name_is_dropped(raced, tmp_path):
    track, laps = small_oval(), raced.laps
    wider = track.copy()
    wider.points[2].width += 1.0
    track_file = tmp_path / "oval.trk"
    save_track(track, track_file)
    ghost_path(track).parent.mkdir(parents=True)
    ghost_path(track).write_text(Ghost.from_lap(laps[0], wider).dumps(), encoding="utf-8")
    game = HeadlessGame(track_file)
    game.frame()
    assert game.systems["ghost"].ghost is None and not game.res.ghost.visible
    assert "ghost dropped" in game.document.status.current()
    with pytest.raises(GhostError, match="another version"):
        load_for(track, ghost_path(track))


def damaged(text: str) -> list[str]:
    doc = json.loads(text)
    cases = [text[: len(text) // 2], "[]", "\xff not json"]
    for key, value in (("version", 2), ("steps", 0), ("lap_time", -1.0), ("track_hash", "../x"),
                       ("controls", [[1, 0.0, 0.0, 0.0, 9]]), ("start", {"position": [0, 0]})):
        cases.append(json.dumps({**doc, key: value}))
    cases.append(json.dumps({k: v for k, v in doc.items() if k != "params"}))
    cases.append(json.dumps({**doc, "steps": doc["steps"] + 1}))
    return cases


def test_every_damaged_ghost_file_is_one_line_naming_it(raced, tmp_path):
    track, laps = small_oval(), raced.laps
    good = Ghost.from_lap(laps[0], track).dumps()
    for i, text in enumerate(damaged(good)):
        path = tmp_path / f"bad\n{i}.json"
        path.write_text(text, encoding="utf-8", errors="surrogateescape")
        with pytest.raises(GhostError) as caught:
            read_ghost(path)
        message = str(caught.value)
        assert "\n" not in message and f"bad\\n{i}.json" in message


finite = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=25, deadline=None)
@given(runs=st.lists(st.tuples(st.integers(1, 20), finite, finite, finite, st.booleans(),
                               st.booleans()), min_size=1, max_size=30))  # fmt: skip
def test_controls_read_back_bit_for_bit(runs, raced):
    track, laps = small_oval(), raced.laps
    rows = [(t, b, s, float(boost), float(reset)) for n, t, b, s, boost, reset in runs
            for _ in range(n)]  # fmt: skip
    ghost = Ghost.from_lap(laps[0], track)
    ghost.controls = np.array(rows, dtype=np.float64)
    again = Ghost.loads(ghost.dumps())
    assert again.controls.tobytes() == ghost.controls.tobytes()
    assert again.start.position.tobytes() == ghost.start.position.tobytes()
