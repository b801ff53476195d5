"""The menus around the race: a plain `gforce` opens the main menu; the browser lists every
shipped track with its kind and length; thumbnails are rendered once and then read from the
cache; the results restart the race with one key; the whole menu works with Key intents alone
(what the keyboard and a gamepad send) and with clicks."""

from __future__ import annotations

import os

import numpy as np
import pytest

from gforce import catalog, cli, resources
from gforce.document import new_track
from gforce.gfx.menu_layout import menu_layout
from gforce.intents import Key, PointerDown
from gforce.race import RacePhase
from gforce.state import Mode
from gforce.systems.menu import SETTINGS_ROWS, Screen
from gforce.track.trackfile import content_hash, load_track

from .ecs_world import HeadlessGame

SHIPPED = resources.shipped_tracks()


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setenv("GFORCE_CACHE_DIR", str(tmp_path / "data" / "cache"))  # its own
    return tmp_path / "data"


def press(game: HeadlessGame, *names: str) -> None:
    for name in names:
        game.frame(Key(name))


def hud(game: HeadlessGame):
    return game.res.hud.hud


def test_plain_gforce_opens_the_main_menu(tmp_path, monkeypatch):
    for name, value in (("SDL_VIDEODRIVER", "offscreen"), ("PYOPENGL_PLATFORM", "egl"),
                        ("SDL_AUDIODRIVER", "dummy")):  # fmt: skip
        monkeypatch.setenv(name, value)
    shot = tmp_path / "menu.png"
    assert cli.main(["--offscreen", "--frames", "2", "--size", "480x270",
                     "--screenshot", str(shot)]) == 0  # fmt: skip
    import pygame

    img = pygame.surfarray.array3d(pygame.image.load(str(shot))).transpose(1, 0, 2).astype(int)
    row = menu_layout((480, 270), 5).row_y(0)  # "Race", highlighted in amber
    band = img[int(row) - 3 : int(row) + 3, 200:280].reshape(-1, 3)
    amber = (band[:, 0] > 180) & (band[:, 1] > 130) & (band[:, 2] < 90)
    assert amber.mean() > 0.3


def test_the_browser_lists_every_shipped_track_with_kind_and_length(data_dir):
    game = HeadlessGame(mode=Mode.MENU)
    press(game, "down", "down", "return")  # Tracks
    browser = hud(game).browser
    assert browser is not None
    assert [r.name for r in browser.rows] == [load_track(p).name for p in SHIPPED]
    kinds = {r.name: r.kind for r in browser.rows}
    assert kinds["Default Circuit"] == "circuit" and kinds["Sprint"] == "sprint"
    assert all(500 < r.length < 10_000 for r in browser.rows)  # metres, as built
    assert all(r.thumbnail == content_hash(r.track) for r in browser.rows)
    # lengths are kept by content: a second catalog builds nothing and agrees
    cached = data_dir / "cache" / catalog.LENGTHS_FOLDER
    assert len(list(cached.glob("*.json"))) == len(SHIPPED)
    again = catalog.load_catalog()
    assert [e.length for e in again.entries] == [r.length for r in browser.rows]


def test_a_best_time_shows_in_the_browser():
    from gforce.race import Lap, Records, RecordStore

    track = load_track(SHIPPED[0])
    assert RecordStore(track).save(Records(Lap(61.5, []), [])) is None
    entry = catalog.load_catalog().entries[0]
    assert entry.best == pytest.approx(61.5)


def test_thumbnails_are_rendered_once_then_read_from_the_cache(tmp_path):
    os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    from gforce.gfx.thumbnails import BACKGROUND, Thumbnails
    from gforce.window import open_window

    track = new_track()
    key = content_hash(track)
    win = open_window((64, 36), offscreen=True)
    try:
        first = Thumbnails(tmp_path / "thumbs")
        assert first.pump([(key, track)]) == 1 and first.renders == 1
        assert first.pump([(key, track)]) == 0  # made: not again this game
        png = first.path(key)
        assert png.is_file()
        second = Thumbnails(tmp_path / "thumbs")  # the next game
        assert second.make(key, track) is not None
        assert (second.renders, second.loads) == (0, 1)
        pixels = second._load(key)
        grass = np.round(np.array(BACKGROUND) * 255)
        road = np.abs(pixels[..., :3].astype(int) - grass).sum(axis=-1) > 60
        assert 0.005 < road.mean() < 0.5  # the road is drawn, on grass
        first.delete()
        second.delete()
    finally:
        win.close()


def test_results_restart_the_race_with_one_key():
    game = HeadlessGame(mode=Mode.RACE)
    game.frames(3)
    menu = game.systems["menu"]
    for key in ("return", "backspace"):
        old = game.res.race.sim
        menu.show_results()
        game.frame()
        assert game.res.menu.screen is Screen.RESULTS and game.res.ui.paused
        assert hud(game).results is not None and hud(game).results.items[0] == "Resume"
        press(game, key)
        assert game.res.menu.screen is None and not game.res.ui.paused
        game.frame()
        assert game.res.race.sim is not old and game.res.race.sim.race.phase is RacePhase.COUNTDOWN


def test_the_restart_key_restarts_from_the_race():
    game = HeadlessGame(mode=Mode.RACE)
    game.frames(3)
    old = game.res.race.sim
    game.res.settings.bindings["restart"] = ("f9",)  # rebound: the new key, not Backspace
    press(game, "backspace")
    assert game.res.race.sim is old
    press(game, "f9")
    game.frame()
    assert game.res.race.sim is not old


def test_the_menu_works_with_key_intents_alone():
    game = HeadlessGame(mode=Mode.MENU)
    game.frame()
    assert hud(game).menu.title == "GForce" and game.res.input.menu_open
    press(game, "down", "down", "return")
    assert game.res.menu.screen is Screen.TRACKS
    press(game, "escape")
    assert game.res.menu.screen is Screen.MAIN and game.res.menu.selected == 2
    press(game, "down", "return")  # Settings
    assert game.res.menu.screen is Screen.SETTINGS and hud(game).settings is not None
    settings = game.res.settings
    volume = settings.master_volume
    press(game, "left")  # master volume, the first row
    assert settings.master_volume == pytest.approx(volume - 0.1)
    mute = [s.field for s in SETTINGS_ROWS].index("muted")
    press(game, *["down"] * mute, "return")
    assert settings.muted
    throttle = [s.field for s in SETTINGS_ROWS].index("throttle")
    press(game, *["down"] * (throttle - mute), "return")
    assert hud(game).settings.rows[throttle].waiting
    press(game, "i")
    assert settings.bindings["throttle"][0] == "i"
    press(game, "escape", "up", "up", "up", "return")  # back, then Race
    assert game.res.ui.mode is Mode.RACE and not game.res.input.menu_open


def test_a_click_on_a_main_menu_row_picks_it():
    game = HeadlessGame(mode=Mode.MENU)
    lay = menu_layout(game.res.view.size, 5)
    game.frame(PointerDown(1, (game.res.view.size[0] / 2, lay.row_y(2))))  # Tracks
    assert game.res.menu.screen is Screen.TRACKS


def test_escape_in_the_main_menu_quits():
    game = HeadlessGame(mode=Mode.MENU)
    press(game, "escape")
    assert game.res.ui.quit
