"""The game's rules on a headless ECS world (every system but input and render): the race in
the game loop, files from both modes, refused edits, and the world's entities. Milliseconds
per test instead of hundreds of rendered frames."""

from __future__ import annotations

import json
from types import SimpleNamespace

import esper
import numpy as np
import pytest

from gforce import resources
from gforce.components.car import Car
from gforce.components.race import Checkpoint
from gforce.components.track import ControlPoint, Segment, TrackChunk
from gforce.drive import run_drive
from gforce.editor.commands import MovePoints, SetWidth
from gforce.events import ApplyCommand, EditRefused, Request, Requested, TrackChanged
from gforce.gfx.scene import GateState, Hud
from gforce.race import Lap
from gforce.state import Mode
from gforce.systems.race import RaceState, race_hud
from gforce.track.build import TrackGeometry
from gforce.track.trackfile import dumps_track, load_track
from gforce.track.verify import check_track

from .ecs_world import HeadlessGame
from .test_sim import short_sprint

TRACKS = resources.shipped_tracks_dir()


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path / "data"


def car():
    return next(iter(esper.get_component(Car)))[1]


def race(game):
    return game.res.race.sim.race


# --- the race in the game loop -------------------------------------------------------------------
def test_countdown_holds_the_car_then_the_autopilot_passes_the_first_checkpoint_in_order():
    game = HeadlessGame(TRACKS / "loop.trk", autopilot=True)
    start = car().state.position.copy()
    game.frames(20, dt=0.1)  # 2 s of the 3 s countdown
    assert (car().state.position == start).all()
    assert game.res.hud.hud.countdown in (1, 2, 3)
    gates = sorted((cp for _, cp in esper.get_component(Checkpoint)), key=lambda c: c.order)
    assert gates[0].state is GateState.NEXT and all(g.state is GateState.IDLE for g in gates[1:])
    for _ in range(400):
        game.frame(dt=0.1)
        if any(e["kind"] == "checkpoint" for e in game.res.stats.events):
            break
    hud = game.res.hud.hud
    assert hud.message is not None and hud.message.startswith("CP 1")
    assert hud.splits and hud.splits[0].label == "CP 1" and hud.splits[0].diff is None
    assert hud.speed > 50  # km/h: the car is racing
    states = {g.order: g.state for _, g in esper.get_component(Checkpoint)}
    assert states[0] is GateState.PASSED and states[1] is GateState.NEXT


def test_the_game_and_gforce_drive_give_the_same_sprint_which_ends_standing_at_its_finish(
        capsys):  # fmt: skip
    """The game: a 3-2-1 countdown, uneven frames into the accumulator, the race system and the
    physics system of the real world. `gforce drive --boost`: one fixed step after another.
    The same steps, the same time to the millisecond; then the car stands on its finish line
    and the results (and the main timer) show the final time."""
    game = HeadlessGame(TRACKS / "sprint.trk", autopilot=True)
    dts = [0.1, 1 / 15, 1 / 30, 0.15]  # uneven frames: the fixed steps are the same
    for i in range(2000):
        game.frame(dt=dts[i % len(dts)])
        if race(game).finished:
            break
    assert race(game).finished, "the autopilot did not finish the sprint"
    assert run_drive(TRACKS / "sprint.trk", boost=True, json_out=True) == 0
    driven = json.loads(capsys.readouterr().out)
    lap = race(game).laps[0]
    assert game.res.race.sim.steps == driven["steps"]
    assert [lap.time, *lap.splits] == [driven["laps"][0]["time"], *driven["laps"][0]["splits"]]
    assert driven["falls"] == driven["resets"] == 0 and game.res.race.sim.falls == 0
    hits = [e for e in game.res.stats.events if e["kind"] in ("fall", "reset")]
    assert hits == []
    final = game.res.stats.laps[-1]["time"]
    assert round(final, 3) == round(driven["laps"][0]["time"], 3) and final > 10.0
    game.frames(30, dt=0.1)  # three more seconds: nothing moves, nothing falls
    st = car().state
    assert st.on_track and st.speed == 0.0
    assert [e["kind"] for e in game.res.stats.events].count("finish") == 1
    hud = game.res.hud.hud
    assert hud.message is None and hud.results.title == "FINISH"  # the results replace the banner
    assert abs(hud.results.time - final) < 1e-9 and abs(hud.lap_time - final) < 1e-9


def test_r_puts_the_car_back_at_the_last_checkpoint():
    game = HeadlessGame(TRACKS / "default.trk")
    game.frames(40, dt=0.1)  # countdown over
    game.res.input.held.add("w")
    game.frames(60, dt=0.1)
    moved = car().state.position.copy()
    game.res.input.held.discard("w")
    game.key("r")
    assert np.linalg.norm(car().state.position - moved) > 10.0
    assert any(e["kind"] == "reset" for e in game.res.stats.events)


def test_hud_splits_compare_with_the_last_and_the_best_lap():
    from gforce.race import RacePhase

    fake_race = SimpleNamespace(
        closed=True, lap_number=3, phase=RacePhase.RACING, lap_time=25.0, countdown_number=0,
        best=Lap(39.0, [9.5, 21.0]), laps=[Lap(41.0, [10.0, 20.0]), Lap(40.0, [10.2, 20.5])],
        splits=[10.0, 20.9],
    )  # fmt: skip
    state = SimpleNamespace(speed=30.0, engine_temp=0.2, boosting=False, overheated=False)
    hud = Hud()
    race_state = RaceState(sim=SimpleNamespace(race=fake_race))  # the rest as a race has it
    race_hud(race_state, SimpleNamespace(state=state), hud, 0.0)
    assert [(s.label, s.time) for s in hud.splits] == [("CP 1", 10.0), ("CP 2", 20.9)]
    assert [round(s.diff, 6) for s in hud.splits] == [0.5, -0.1]  # against the best lap
    assert [round(s.diff_previous, 6) for s in hud.splits] == [-0.2, 0.4]  # the last lap
    assert hud.best_lap == 39.0 and hud.last_lap == 40.0 and round(hud.speed, 6) == 108.0


# --- files from both modes -----------------------------------------------------------------------
def test_ctrl_s_in_the_race_saves_a_shipped_track_under_a_new_name(data_dir):
    game = HeadlessGame(TRACKS / "sprint.trk")
    game.key("s", ctrl=True)
    dialog = game.res.ui.dialog
    assert dialog is not None and dialog.title == "Save track as"
    assert "into" in dialog.hint and str(data_dir) in dialog.hint  # names the folder
    dialog.text = ""
    game.type_text("Mon circuit été")
    game.key("return")
    target = data_dir / "tracks" / "Mon circuit été.trk"
    assert target.is_file() and load_track(target) == game.document.track
    assert game.res.ui.mode is Mode.RACE
    assert f"in {data_dir / 'tracks'}" in game.document.status.current()


def test_ctrl_o_and_ctrl_n_work_in_the_race_and_ask_before_dropping_unsaved_work():
    game = HeadlessGame(TRACKS / "default.trk")
    game.res.ui.switch(Mode.EDITOR)
    first = game.document.track.points[3].width
    game.res.bus.send(ApplyCommand(SetWidth(game.document.track, 3, first + 1.0, None)))
    assert game.document.dirty
    game.res.ui.switch(Mode.RACE)
    game.key("n", ctrl=True)
    assert game.res.ui.dialog.title == "Unsaved changes"
    game.key("escape")
    assert game.document.dirty and game.document.track.points[3].width == first + 1.0
    game.key("n", ctrl=True)
    game.res.ui.dialog.selected = 1  # "Discard them"
    game.key("return")
    assert game.document.track.name == "New Track" and game.res.ui.mode is Mode.RACE
    assert race(game).line.length == pytest.approx(game.document.geometry.length)
    game.key("o", ctrl=True)
    rows = game.res.ui.dialog.rows()
    game.res.ui.dialog.selected = next(i for i, r in enumerate(rows) if r.startswith("loop"))
    game.key("return")
    assert game.document.path == TRACKS / "loop.trk" and race(game).closed


# --- edits: validated at once, refused ones never reach the stack --------------------------------
def hairpin(path):
    """A sprint with one tight U-turn: its apex is point 3 (a joint), 12 m wide."""
    from gforce.track.model import Track, TrackPoint
    from gforce.track.trackfile import save_track

    r = 20.0
    pts = [(0.0, 0.0, 0.0), (40.0, 0.0, 0.0), (80.0, 0.0, 0.0), (100.0 + r, 0.0, r),
           (80.0, 0.0, 2 * r), (40.0, 0.0, 2 * r), (0.0, 0.0, 2 * r)]  # fmt: skip
    # cubic segments 0-1-2-3 and 3-4-5-6 with the apex handles in line through point 3
    pts[2], pts[4] = (100.0 + r, 0.0, 0.0), (100.0 + r, 0.0, 2 * r)
    track = Track([TrackPoint(q, 0.0, 12.0) for q in pts], [[0, 1, 2, 3], [3, 4, 5, 6]], False,
                  "Hairpin")  # fmt: skip
    save_track(track, path)
    return path


def test_a_refused_edit_never_reaches_the_stack_and_leaves_the_geometry_as_it_was(tmp_path):
    game = HeadlessGame(hairpin(tmp_path / "hairpin.trk"), mode=Mode.EDITOR)
    doc = game.document
    before = doc.track.copy()
    line = doc.geometry.centerline().position.copy()
    mesh = doc.geometry.mesh().positions.copy()
    refusals = []
    game.res.bus.subscribe(EditRefused, refusals.append)
    for width in (500.0, 150.0):  # over the width limit; wider than the turn (a fold)
        assert not doc.apply(SetWidth(doc.track, 3, width, None))
        assert doc.track == before and len(doc.stack) == 0 and not doc.dirty
        assert np.array_equal(doc.geometry.centerline().position, line)
        assert np.array_equal(doc.geometry.mesh().positions, mesh)
    assert len(refusals) == 2 and doc.status.current() == refusals[-1].reason
    assert "fold" in refusals[-1].reason or "tight" in refusals[-1].reason, refusals[-1].reason


def test_holding_w_on_a_hairpin_apex_stops_before_the_fold_and_the_saved_file_passes_check(
        tmp_path):  # fmt: skip
    from gforce.track.trackfile import save_track

    game = HeadlessGame(hairpin(tmp_path / "hairpin.trk"), mode=Mode.EDITOR)
    doc = game.document
    accepted = 0
    for _ in range(300):  # hold W: one merged width step per frame
        width = doc.track.points[3].width + 0.5
        accepted += doc.apply(SetWidth(doc.track, 3, width, ("width", 1, 3)))
    assert 0 < accepted < 300  # it widened, then the generator refused the fold
    save_track(doc.track, tmp_path / "wide.trk")
    assert check_track(TrackGeometry(load_track(tmp_path / "wide.trk"))) == []


# --- entities follow the document ----------------------------------------------------------------
def test_entities_follow_edits_and_structural_changes():
    game = HeadlessGame(TRACKS / "default.trk", mode=Mode.EDITOR)
    doc = game.document
    changes = []
    game.res.bus.subscribe(TrackChanged, changes.append)

    def counts():
        return (len(list(esper.get_component(ControlPoint))),
                len(list(esper.get_component(Segment))),
                len(list(esper.get_component(TrackChunk))))  # fmt: skip

    assert counts() == (len(doc.track.points), len(doc.track.segments),
                        len(doc.geometry.chunks()))  # fmt: skip
    p = np.array(doc.track.points[4].pos) + (0.0, 3.0, 0.0)
    game.res.bus.send(ApplyCommand(MovePoints(doc.track, {4: tuple(p)}, None)))
    game.frame()
    assert changes and changes[-1].segments is not None
    cps = {cp.index: cp for _, cp in esper.get_component(ControlPoint)}
    assert np.array_equal(cps[4].position, p)
    chunks = {id(tc.data) for _, tc in esper.get_component(TrackChunk)}
    assert chunks == {id(c) for c in doc.geometry.chunks()}
    game.res.bus.send(Requested(Request.NEW))
    assert game.res.ui.dialog.title == "Unsaved changes"
    game.res.ui.dialog.selected = 1  # "Discard them"
    game.key("return")
    assert changes[-1].segments is None and changes[-1].opened
    assert counts() == (len(doc.track.points), len(doc.track.segments),
                        len(doc.geometry.chunks()))  # fmt: skip


# --- writes that fail never stop the game --------------------------------------------------------
def test_a_race_finishes_and_the_editor_saves_in_vain_on_an_unwritable_data_folder(
        tmp_path, monkeypatch):  # fmt: skip
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the data folder should be")
    monkeypatch.setenv("GFORCE_DATA_DIR", str(blocker / "data"))  # every write: ENOTDIR
    short = tmp_path / "short.trk"  # a shipped-like sprint, short: the race is not the point
    (short).write_text(dumps_track(short_sprint(120.0)), encoding="utf-8")
    monkeypatch.setattr(resources, "shipped_tracks_dir", lambda: tmp_path)  # save asks a name
    game = HeadlessGame(short, autopilot=True)
    for _ in range(900):
        game.frame(dt=0.1)
        if race(game).finished:
            break
    assert race(game).finished  # the records could not be written: the race went on
    messages = [e for e in game.res.stats.events if e["kind"] == "records-not-saved"]
    assert len(messages) == 1
    assert game.document.status.current().startswith("best times not saved")
    game.res.ui.switch(Mode.EDITOR)
    track = game.document.track
    assert game.document.apply(SetWidth(track, 2, track.points[2].width + 1.0, None))
    edited = track.copy()
    game.key("s", ctrl=True)  # a shipped track: asks for a name, then cannot write it
    game.key("return")
    assert game.document.dirty and game.document.track == edited  # the work is still there
    status = game.document.status.current()
    assert "not saved" in status or "cannot" in status, status
    assert "\n" not in status


def test_a_failing_autosave_is_said_once_and_the_game_goes_on(tmp_path):
    class FullDisk:
        writes = 0

        def write(self, track, original):
            FullDisk.writes += 1
            raise OSError(28, "No space left on device")

        def clear(self):
            pass

    game = HeadlessGame(TRACKS / "default.trk", mode=Mode.EDITOR, recovery=FullDisk())
    doc = game.document
    assert doc.apply(SetWidth(doc.track, 2, doc.track.points[2].width + 1.0, None))
    shown = []
    for _ in range(3):  # three autosaves due, every one failing
        doc.last_autosave -= 31.0
        game.frame()
        shown.append(doc.status.text)
        doc.status.show("", 0.0)
    assert FullDisk.writes == 3 and doc.dirty
    assert shown[0].startswith("autosave failed") and shown[1:] == ["", ""]


def test_the_pads_reset_button_resets_whatever_key_reset_is_bound_to():
    from gforce.intents import Key

    game = HeadlessGame(TRACKS / "default.trk")
    game.res.settings.bindings["reset"] = ("k",)  # the player moved reset off R
    game.frames(40, dt=0.1)  # countdown over
    game.res.input.held.add("w")
    game.frames(40, dt=0.1)
    game.res.input.held.discard("w")
    game.frame(Key("r", action="reset"))  # the pad's Y
    game.frame()
    assert any(e["kind"] == "reset" for e in game.res.stats.events)


@pytest.mark.parametrize("mode", [Mode.RACE, Mode.EDITOR])
def test_the_pause_menu_leads_back_to_the_main_menu_keeping_the_track(mode):
    game = HeadlessGame(TRACKS / "loop.trk", mode=mode)
    doc = game.document
    if mode is Mode.EDITOR:  # unsaved work comes along: nothing is dropped on the way
        assert doc.apply(SetWidth(doc.track, 2, doc.track.points[2].width + 1.0, None))
    game.key("escape")
    rows = game.res.ui.dialog.rows()
    game.res.ui.dialog.selected = rows.index("Main menu")
    game.key("return")
    assert game.res.ui.mode is Mode.MENU and game.res.ui.dialog is None
    assert doc.path == TRACKS / "loop.trk" and doc.dirty is (mode is Mode.EDITOR)
