"""The player's settings: saved and loaded back, damaged files survived with one line, and every
change applied live in the running world (key bindings, speed units, the chase camera, the
window)."""

# ruff: noqa: E402 (the headless drivers are chosen before pygame and OpenGL load)
from __future__ import annotations

import ctypes
import json
import os
import re
import sys
from types import SimpleNamespace

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import esper
import numpy as np
import pytest
from hypothesis import given
from hypothesis import settings as hyp_settings
from hypothesis import strategies as st

from gforce import app, resources
from gforce import settings as saved
from gforce.components.car import Car
from gforce.gfx.camera import ChaseCamera
from gforce.gfx.hud import speed_text
from gforce.intents import Resize
from gforce.state import (
    DEFAULT_BINDINGS,
    Clock,
    HudFrame,
    Intents,
    Mode,
    Settings,
    SpeedUnit,
    Status,
    Ui,
    View,
)
from gforce.systems.settings import SAVE_AFTER, SettingsSystem

from .ecs_world import HeadlessGame

SPRINT = resources.shipped_tracks_dir() / "sprint.trk"


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.delenv("GFORCE_CONFIG_DIR", raising=False)
    return tmp_path / "data"


def custom() -> Settings:
    s = Settings(master_volume=0.25, engine_volume=0.5, effects_volume=0.0, muted=True,
                 window_size=(800, 450), fullscreen=True, vsync=False, antialias=False,
                 camera_distance=1.5, fov=90.0, units=SpeedUnit.MPH, ghost=False)  # fmt: skip
    assert saved.rebind(s, "throttle", "i") is None
    return s


# --- the file -----------------------------------------------------------------------------------
def test_settings_saved_load_back_the_same_in_the_user_config_folder(data_dir):
    s = custom()
    assert saved.save(s) is None
    assert saved.settings_path() == data_dir / "config" / "settings.json"
    got = saved.load()
    assert got.warning is None and got.settings == s


keys = st.sampled_from(["q", "e", "i", "j", "k", "l", "space", "left ctrl", "x", "c", "1"])


@st.composite
def any_settings(draw) -> Settings:
    unit = st.floats(0.0, 1.0)
    s = Settings(
        master_volume=draw(unit), engine_volume=draw(unit), effects_volume=draw(unit),
        muted=draw(st.booleans()),
        window_size=(draw(st.integers(*saved.WINDOW_WIDTH)),
                     draw(st.integers(*saved.WINDOW_HEIGHT))),
        fullscreen=draw(st.booleans()), vsync=draw(st.booleans()),
        antialias=draw(st.booleans()),
        camera_distance=draw(st.floats(*saved.CAMERA_DISTANCE)), fov=draw(st.floats(*saved.FOV)),
        units=draw(st.sampled_from(SpeedUnit)), ghost=draw(st.booleans()),
    )  # fmt: skip
    for action, key in draw(st.lists(st.tuples(st.sampled_from(list(DEFAULT_BINDINGS)), keys),
                                     max_size=5)):  # fmt: skip
        assert saved.rebind(s, action, key) is None
    return s


@hyp_settings(max_examples=40, deadline=None)
@given(any_settings())
def test_any_settings_survive_the_file_format_exactly(s):
    text = json.dumps(saved.to_dict(s))
    got, bad = saved.from_dict(json.loads(text))
    assert bad == [] and got == s


def write(path, data: bytes | str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data.encode() if isinstance(data, str) else data)


def good_doc() -> dict:
    return saved.to_dict(custom())


def with_field(**fields) -> str:
    return json.dumps({**good_doc(), **fields})


WHOLE_FILE_BAD = {
    "not JSON": "{volume: loud}",
    "cut short": with_field()[:57],
    "not UTF-8": b'{"fov": "\xff\xfe"}',
    "a list": "[1, 2, 3]",
    "another format": with_field(format="gforce-track"),
    "nested too deep": "[" * 60000 + "]" * 60000,
    "a number too long": '{"fov": ' + "9" * 5000 + "}",
    "too big": "{" + " " * (saved.MAX_BYTES + 1) + "}",
    "empty": "",
}


@pytest.mark.parametrize("case", list(WHOLE_FILE_BAD))
def test_a_damaged_file_gives_the_default_settings_and_one_line_naming_it(case):
    path = saved.settings_path()
    write(path, WHOLE_FILE_BAD[case])
    got = saved.load()
    assert got.settings == Settings()
    assert got.warning and "\n" not in got.warning and str(path) in got.warning
    assert "default" in got.warning


def test_what_is_not_a_regular_file_is_refused_without_opening_it(tmp_path):
    path = saved.settings_path()
    path.parent.mkdir(parents=True)
    os.mkfifo(path)  # opening a FIFO for reading would block the launch forever
    got = saved.load()
    assert got.settings == Settings() and "FIFO" in got.warning and "\n" not in got.warning
    path.unlink()
    path.mkdir()
    got = saved.load()
    assert got.settings == Settings() and "directory" in got.warning
    path.rmdir()
    path.symlink_to(tmp_path / "elsewhere.json")
    assert "symlink" in saved.load().warning


BAD_VALUES = {
    "fov": "wide", "master_volume": 1.5, "engine_volume": True, "effects_volume": None,
    "muted": 1, "window_size": [800], "fullscreen": "yes", "vsync": [], "antialias": 0,
    "camera_distance": 99.0, "units": "furlongs", "ghost": {}, "bindings": {"throttle": ["w"],
    "brake": ["w"]},
}  # fmt: skip


@pytest.mark.parametrize("field", list(BAD_VALUES))
def test_a_bad_value_gets_its_default_and_the_rest_of_the_file_is_kept(field):
    write(saved.settings_path(), with_field(**{field: BAD_VALUES[field]}))
    got = saved.load()
    want = custom()
    setattr(want, field, getattr(Settings(), field))
    assert got.settings == want
    assert got.warning.endswith(f"bad {field}; using the defaults for it")


def test_several_bad_values_are_named_in_one_line():
    doc = {**good_doc(), "fov": float("nan"), "window_size": [10, 10], "units": 3,
           "bindings": {"throttle": ["escape"]}}  # fmt: skip
    write(saved.settings_path(), json.dumps(doc))  # NaN: json writes it, strict readers refuse
    got = saved.load()
    assert got.warning.count("\n") == 0
    assert "bad window_size, fov, units, bindings; using the defaults for them" in got.warning
    assert got.settings.master_volume == 0.25 and got.settings.bindings == DEFAULT_BINDINGS


def test_fields_of_another_version_are_no_problem():
    """An older file lacks the newer settings, a newer one has settings this one lacks."""
    write(saved.settings_path(), json.dumps({"fov": 80, "horn": "loud",
                                             "bindings": {"jump": ["j"], "boost": ["b"]}}))
    got = saved.load()
    assert got.warning is None and got.settings.fov == 80.0
    assert got.settings.bindings == {**DEFAULT_BINDINGS, "boost": ("b",)}


def test_a_missing_file_is_the_defaults_in_silence():
    assert saved.load() == saved.Loaded(Settings(), None)


def test_a_failed_save_is_one_line_and_leaves_the_file_as_it_was(tmp_path):
    blocker = tmp_path / "not a folder"
    blocker.write_text("x")
    problem = saved.save(custom(), blocker / "settings.json")
    assert problem.startswith("settings not saved: ") and "\n" not in problem


# --- key bindings -------------------------------------------------------------------------------
def test_rebinding_takes_the_key_from_the_action_that_had_it():
    s = Settings()
    assert saved.rebind(s, "throttle", "s") is None
    assert s.bindings["throttle"] == ("s",) and s.bindings["brake"] == ("down",)
    assert saved.rebind(s, "throttle", "r") is None  # reset's only key: reset gets "s" (a swap)
    assert s.bindings["throttle"] == ("r",) and s.bindings["reset"] == ("s",)
    assert saved.rebind(s, "brake", "r") is None  # throttle's "w" is free again: its default
    assert s.bindings["brake"] == ("r",) and s.bindings["throttle"] == ("w", "up")
    used = [k for keys in s.bindings.values() for k in keys]
    assert len(used) == len(set(used)) and all(s.bindings.values())
    assert saved.rebind(s, "throttle", "escape") == "Escape is the game's own key"
    assert saved.rebind(s, "fly", "f") == "fly is not a race action"
    assert saved.rebind(s, "boost", "Left Shift") == "not a key name"
    assert saved.binding_label(DEFAULT_BINDINGS["boost"]) == "Left Shift / Right Shift"


def drive_until_go(game: HeadlessGame) -> Car:
    game.frames(31, dt=0.1)  # the 3 s countdown
    assert game.res.hud.hud.countdown is None
    return next(iter(esper.get_component(Car)))[1]


def hold(game: HeadlessGame, key: str, frames: int = 30) -> None:
    game.res.input.held.add(key)
    game.frames(frames)
    game.res.input.held.discard(key)


def test_throttle_rebound_to_i_drives_on_i_and_not_on_w():
    game = HeadlessGame(SPRINT)
    assert saved.rebind(game.res.settings, "throttle", "i") is None
    car = drive_until_go(game)
    hold(game, "w")
    assert abs(car.state.speed) < 0.01
    hold(game, "i")
    assert car.state.speed > 3.0
    game.key("f1")  # the help shows the keys as bound
    assert game.res.hud.hud.help[0] == ("I", "accelerate")
    assert game.res.hud.hud.help[1] == ("S / Down", "brake, reverse")


def test_reset_follows_its_binding():
    game = HeadlessGame(SPRINT)
    game.res.settings.bindings = {**DEFAULT_BINDINGS, "reset": ("home",)}
    car = drive_until_go(game)
    hold(game, "w", 60)
    game.key("r")  # no longer reset
    assert car.state.speed > 3.0
    game.key("home")
    assert abs(car.state.speed) < 0.5


# --- units and camera, live -------------------------------------------------------------------
def test_units_switch_the_speed_the_hud_shows():
    game = HeadlessGame(SPRINT)
    drive_until_go(game)
    hold(game, "w", 90)
    hud = game.res.hud.hud
    assert hud.speed > 20.0 and speed_text(hud.speed, hud.speed_unit) == (f"{hud.speed:.0f}",
                                                                          "km/h")  # fmt: skip
    game.res.settings.units = SpeedUnit.MPH
    game.frame()
    hud = game.res.hud.hud
    number, unit = speed_text(hud.speed, hud.speed_unit)
    assert unit == "mph" and int(number) == round(hud.speed / 1.609344)
    assert int(number) < hud.speed * 0.7


def test_camera_distance_and_field_of_view_change_the_chase_camera():
    game = HeadlessGame(SPRINT)
    drive_until_go(game)
    view, car = game.res.view, next(iter(esper.get_component(Car)))[1]
    near = np.linalg.norm(view.camera.eye - car.state.position)
    game.res.settings.camera_distance, game.res.settings.fov = 1.8, 95.0
    game.frames(2)
    assert view.chase.fov_y == 95.0 and view.camera.fov_y >= 95.0
    far = np.linalg.norm(view.camera.eye - car.state.position)
    assert far > near * 1.6


# --- saving: a moment after the last change -----------------------------------------------------
def test_changes_are_saved_once_they_settle_and_a_failure_is_said_once(tmp_path):
    game = HeadlessGame(SPRINT)
    system = game.systems["settings"]
    system.path = path = tmp_path / "settings.json"
    for step in range(10):  # a slider held down: a change every frame, nothing written
        game.res.settings.master_volume = step / 10
        game.frame(dt=SAVE_AFTER / 4)
        assert not path.exists()
    game.frames(5, dt=SAVE_AFTER / 4)
    assert saved.load(path).settings.master_volume == 0.9
    status = game.document.status
    for folder, volume, said in [(path, 0.1, True), (path, 0.2, False), (tmp_path, 0.3, False),
                                 (path, 0.4, True)]:  # fmt: skip
        system.path = folder / "settings.json"  # under a file: cannot be written
        game.res.settings.master_volume = volume
        game.frames(5, dt=SAVE_AFTER / 4)
        assert status.current().startswith("settings not saved: ") is said
        status.show("")  # said once until a save works again
    assert saved.load(path).settings.master_volume == 0.3


def test_quitting_saves_at_once(tmp_path):
    game = HeadlessGame(SPRINT)
    game.systems["settings"].path = path = tmp_path / "settings.json"
    game.res.settings.fov = 77.0
    game.res.ui.quit = True
    game.frame()
    assert saved.load(path).settings.fov == 77.0


def test_a_game_whose_settings_were_not_loaded_never_writes(data_dir):
    game = HeadlessGame(SPRINT)
    game.res.settings.fov = 77.0
    game.frames(60)
    assert not saved.settings_path().exists()


# --- the window -------------------------------------------------------------------------------
def swap_interval() -> int | None:
    maps = open("/proc/self/maps", encoding="utf-8").read()  # noqa: SIM115
    found = re.search(r"(/\S*libSDL2-2\.0\S*\.so\S*|/\S*libSDL2-2-\S*\.so\S*)", maps)
    return ctypes.CDLL(found.group(1)).SDL_GL_GetSwapInterval() if found else None


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="finds SDL through /proc")
def test_window_size_full_screen_and_vsync_apply_live_and_f11_is_kept():
    from gforce.window import open_window

    window = open_window((320, 200), offscreen=False, samples=0)  # a real window, SDL offscreen
    try:
        s = Settings(window_size=(320, 200))
        ui = Ui(Mode.RACE)
        view, intents, clock = View(size=window.size, chase=ChaseCamera()), Intents(), Clock()
        system = SettingsSystem(s, view, ui, intents, clock, Status(), HudFrame(), window)
        s.window_size = (400, 240)
        system.process()
        assert window.size == view.size == (400, 240)
        s.vsync = False
        system.process()
        assert not window.vsync and swap_interval() in (0, None)
        s.fullscreen = True
        system.process()
        assert window.fullscreen
        window.toggle_fullscreen()  # F11
        system.process()
        assert not s.fullscreen and window.size == (400, 240)
        intents[:] = [Resize((500, 300))]  # the player drags the window's corner
        system.process()
        assert s.window_size == (500, 300)
        intents[:] = [Resize((20, 20))]
        system.process()
        assert s.window_size == (160, 120)  # kept within what a settings file may hold
        s.antialias = False
        system.process()
        s.antialias = True
        status = system.status
        system.process()
        assert "anti-aliasing" in status.current() and "\n" not in status.current()
    finally:
        window.close()


def test_antialiasing_switches_live_where_the_context_has_samples():
    from gforce.window import open_window

    window = open_window((64, 64), offscreen=True, samples=4)
    try:
        if not window.samples:
            pytest.skip("no multisampled context on this driver")
        from gforce.gfx.gl import load_gl

        GL = load_gl()
        s = Settings()
        system = SettingsSystem(s, View(chase=ChaseCamera()), Ui(Mode.RACE),
                                Intents(), Clock(), Status(), HudFrame(), window)  # fmt: skip
        assert GL.glIsEnabled(GL.GL_MULTISAMPLE)
        s.antialias = False
        system.process()
        assert not GL.glIsEnabled(GL.GL_MULTISAMPLE) and system.status.current() == ""
    finally:
        window.close()


# --- at launch ----------------------------------------------------------------------------------
class LaunchedGame:
    """Stands in for app.Game: what run_app opened the window with, and no window."""

    launched: list[LaunchedGame] = []

    def __init__(self, document, mode, size, fullscreen, offscreen, autopilot, settings,
                 settings_file):  # fmt: skip
        self.document, self.size, self.fullscreen = document, size, fullscreen
        self.settings, self.settings_file = settings, settings_file
        self.res = SimpleNamespace(ui=SimpleNamespace(quit=True), stats=None)
        self.frames, self.frame_ms, self._last = 0, [], 0.0
        LaunchedGame.launched.append(self)

    def close(self) -> None:
        pass


def launch(monkeypatch, **options) -> LaunchedGame:
    monkeypatch.setattr(app, "Game", LaunchedGame)
    assert app.run_app(str(SPRINT), frames=1, **options) == 0
    return LaunchedGame.launched[-1]


def test_launch_survives_a_damaged_file_with_one_line_on_stderr_and_the_status_line(
        capsys, monkeypatch):  # fmt: skip
    write(saved.settings_path(), with_field(window_size=[640, 360], fullscreen=False, fov=[]))
    game = launch(monkeypatch)
    warning = capsys.readouterr().err.strip()
    assert "\n" not in warning and warning.endswith("bad fov; using the defaults for it")
    assert game.document.status.current() == warning
    assert game.settings.fov == Settings().fov and game.settings.units is SpeedUnit.MPH
    assert game.settings_file == saved.settings_path()  # changes are saved where they came from
    assert (game.size, game.fullscreen) == ((640, 360), False)


def test_the_command_line_wins_over_the_saved_window_and_offscreen_ignores_it(monkeypatch):
    write(saved.settings_path(), with_field(window_size=[640, 360], fullscreen=True))
    assert (launch(monkeypatch).size, LaunchedGame.launched[-1].fullscreen) == ((640, 360), True)
    assert launch(monkeypatch, size=(480, 270)).size == (480, 270)
    offscreen = launch(monkeypatch, offscreen=True)
    assert (offscreen.size, offscreen.fullscreen) == ((1280, 720), False)
