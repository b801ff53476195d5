"""The race's smaller fixes and the gamepad around it: F1 help pauses the race, an unplugged pad
pauses it, wall hits rumble by impact, the wrong-way warning, the minimap, the HEAT bar, an
upside-down road lit as clearly as an upright one, and the desktop's *.trk file type.

The rules run on the headless world and small tracks; the lighting is checked on one rendered
frame at each place; the desktop files are written into a temporary XDG_DATA_HOME.
"""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from types import SimpleNamespace  # noqa: E402

import esper  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from gforce.components.car import Car  # noqa: E402
from gforce.events import EventBus  # noqa: E402
from gforce.intents import Key, PadDisconnected  # noqa: E402
from gforce.physics.car import Event  # noqa: E402
from gforce.state import Clock, Mode, Status, Ui  # noqa: E402
from gforce.systems.gamepad import PadSystem, rumble_for  # noqa: E402

from .ecs_world import HeadlessGame  # noqa: E402
from .fuzz import examples  # noqa: E402


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path / "data"


def car_state():
    return next(iter(esper.get_component(Car)))[1].state


@pytest.fixture(scope="module")
def oval_file(tmp_path_factory):
    """A small circuit: a game on it starts in a tenth of the time of a shipped track."""
    from gforce.track.trackfile import save_track

    from .physics_tracks import oval

    return save_track(oval(), tmp_path_factory.mktemp("tracks") / "oval.trk")


@pytest.fixture
def game(oval_file) -> HeadlessGame:
    """The player's race on the oval, past the countdown."""
    game = HeadlessGame(oval_file)
    game.frames(32, dt=0.1)
    return game


@pytest.fixture
def racing(oval_file) -> HeadlessGame:
    """The autopilot on its way round the oval, past the countdown."""
    game = HeadlessGame(oval_file, autopilot=True)
    game.frames(40, dt=0.1)
    return game


# --- pausing ----------------------------------------------------------------------------------
def test_f1_help_holds_the_race_still_and_closing_it_lets_it_go_on(racing):
    game = racing
    game.key("f1")
    assert game.res.ui.show_help and game.res.hud.hud.help
    held_at, clock = car_state().position.copy(), game.res.race.sim.race.clock
    game.frames(30, dt=0.1)
    assert (car_state().position == held_at).all() and game.res.race.sim.race.clock == clock
    game.key("f1")
    game.frames(5, dt=0.1)
    assert not game.res.ui.show_help and game.res.race.sim.race.clock > clock
    assert np.linalg.norm(car_state().position - held_at) > 1.0


def test_escape_closes_the_help_and_the_race_goes_on(racing):
    game = racing
    game.key("f1")
    game.key("escape")
    clock = game.res.race.sim.race.clock
    game.frames(3, dt=0.1)
    assert not game.res.ui.modal and game.res.race.sim.race.clock > clock


def test_unplugging_the_pad_mid_race_opens_the_pause_menu(racing):
    game = racing
    game.frame(PadDisconnected("Test Pad"))
    ui = game.res.ui
    assert ui.paused and ui.dialog is not None and ui.dialog.title == "Paused"
    assert "unplugged" in game.res.hud.hud.status
    clock = game.res.race.sim.race.clock
    game.frames(10, dt=0.1)
    assert game.res.race.sim.race.clock == clock
    game.frame(Key("return"))  # "Resume", the first row
    game.frames(3, dt=0.1)
    assert not ui.modal and game.res.race.sim.race.clock > clock


def test_unplugging_the_pad_in_the_editor_pauses_nothing(oval_file):
    game = HeadlessGame(oval_file, mode=Mode.EDITOR)
    game.frame(PadDisconnected("Test Pad"))
    assert not game.res.ui.paused and game.res.ui.dialog is None


# --- the pad's layout ------------------------------------------------------------------------
def test_the_pad_drives_with_triggers_boosts_with_a_and_its_buttons_send_the_race_keys():
    from gforce.intents import PadState
    from gforce.window.gamepad import Pads

    pads, state = Pads(), PadState()
    pads.add(1, "Test Pad")
    pads.axis(1, "righttrigger", 0.7)
    pads.axis(1, "leftx", -1.0)
    assert pads.button(1, "a", True, menu_open=False) == []  # A boosts: no key
    pads.write(state)
    assert state.boost and state.steer == -1.0 and 0.6 < state.throttle < 0.7
    assert state.brake == 0.0
    pressed = {b: pads.button(1, b, True, menu_open=False) for b in ("y", "start", "back")}
    assert pressed == {"y": [Key("r", action="reset")], "start": [Key("escape")],
                       "back": [Key("backspace", action="restart")]}
    assert pads.button(1, "b", True, menu_open=True) == [Key("escape")]  # in a menu: back
    pads.write(state)
    assert state.brake == 1.0  # and while driving B brakes


# --- rumble -----------------------------------------------------------------------------------
class FakeWindow:
    def __init__(self, motors: bool = True):
        self.motors = motors
        self.calls: list[tuple[float, int]] = []

    def rumble(self, strength: float, ms: int) -> bool:
        self.calls.append((strength, ms))
        return self.motors


def pad_system(window) -> tuple[PadSystem, EventBus, Clock]:
    bus, clock = EventBus(), Clock()
    ui = Ui(Mode.RACE)
    return PadSystem(ui, [], clock, Status(), bus, lambda: None, window), bus, clock


@settings(max_examples=examples(40, 500))
@given(st.floats(0.0, 60.0), st.floats(0.0, 60.0))
def test_a_harder_wall_hit_rumbles_at_least_as_hard_and_as_long(a, b):
    soft, hard = sorted((a, b))
    s, h = rumble_for(Event("wall", soft)), rumble_for(Event("wall", hard))
    if s is not None:
        assert h is not None and h[0] >= s[0] and h[1] >= s[1]
        assert 0.0 < s[0] <= 1.0


def test_scrapes_and_other_events_do_not_rumble_but_hits_and_hard_landings_do():
    assert rumble_for(Event("wall", 0.5)) is None  # scraping along the wall
    assert rumble_for(Event("land", 1.0)) is None  # an ordinary crest
    assert rumble_for(Event("overheat")) is None and rumble_for(Event("leave")) is None
    assert rumble_for(Event("wall", 8.0)) is not None and rumble_for(Event("land", 12.0))


def test_wall_hits_reach_the_pad_and_a_weaker_one_during_a_rumble_adds_nothing():
    window = FakeWindow()
    system, bus, clock = pad_system(window)
    bus.send(Event("wall", 10.0))
    bus.send(Event("wall", 3.0))  # in the same instant, weaker: the pad is already shaking
    assert len(window.calls) == 1 and window.calls[0] == rumble_for(Event("wall", 10.0))
    bus.send(Event("wall", 30.0))  # harder: felt at once
    assert len(window.calls) == 2 and window.calls[1][0] > window.calls[0][0]
    clock.time += 1.0  # long after: a light tap is felt again
    bus.send(Event("wall", 3.0))
    assert len(window.calls) == 3


def test_a_pad_without_motors_is_asked_again_at_the_next_hit():
    window = FakeWindow(motors=False)
    _, bus, _ = pad_system(window)
    bus.send(Event("wall", 10.0))
    bus.send(Event("wall", 5.0))
    assert len(window.calls) == 2  # nothing shook, so nothing was "already shaking"


def test_without_a_window_the_hits_are_judged_and_nothing_fails():
    system, bus, _ = pad_system(None)
    bus.send(Event("wall", 10.0))
    system.process()


# --- the HUD: heat, wrong way, minimap -----------------------------------------------------------
def fake_car(**kw):
    state = dict(speed=30.0, engine_temp=0.5, boosting=False, overheated=False)
    state.update(kw)
    return SimpleNamespace(state=SimpleNamespace(**state))


# --- desktop: the *.trk file type -------------------------------------------------------------
@pytest.fixture
def xdg(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "share"))
    return tmp_path / "share"


def test_install_desktop_registers_trk_files_and_uninstall_removes_every_trace(xdg, capsys):
    import shutil
    import xml.etree.ElementTree as ET

    from gforce import desktop
    from gforce.cli import build_parser, with_default_command

    from .test_cli import exec_argv, validate_entry

    assert desktop.install() == 0
    entry = xdg / "applications" / "gforce.desktop"
    package = xdg / "mime" / "packages" / "gforce-track.xml"
    icon = xdg / "icons" / "hicolor" / "256x256" / "mimetypes" / "application-x-gforce-track.png"
    assert icon.read_bytes().startswith(b"\x89PNG")
    ns = {"m": "http://www.freedesktop.org/standards/shared-mime-info"}
    kind = ET.parse(package).getroot().find("m:mime-type", ns)
    assert kind.get("type") == "application/x-gforce-track"
    assert kind.find("m:glob", ns).get("pattern") == "*.trk"
    assert "MimeType=application/x-gforce-track;" in entry.read_text("utf-8")
    validate_entry(entry)
    # Opened from the file manager, a track is raced; the entry's action edits it.
    track = "/home/me/tracks/my loop.trk"
    opened, edited = exec_argv(entry, track), exec_argv(entry, track, "Desktop Action edit")
    assert opened[-1] == edited[-1] == track and edited[-2] == "edit"
    parser = build_parser()
    race = parser.parse_args(with_default_command(opened[1:]))
    edit = parser.parse_args(with_default_command(edited[1:]))
    assert (race.command, race.track) == ("play", track)
    assert (edit.command, edit.track) == ("edit", track)
    assert exec_argv(entry) == opened[:-1]  # from the menu, with no file: the game alone
    refreshed = shutil.which("update-mime-database") is not None
    globs = xdg / "mime" / "globs2"
    if refreshed:
        assert "application/x-gforce-track:*.trk" in globs.read_text()

    assert desktop.uninstall() == 0
    assert not any(p.exists() for p in (entry, package, icon, desktop.icon_path()))
    if refreshed:  # the caches were rebuilt without the type
        assert "gforce" not in globs.read_text()
    menu_cache = xdg / "applications" / "mimeinfo.cache"
    if shutil.which("update-desktop-database"):
        assert "gforce" not in menu_cache.read_text()
    assert "nothing" not in capsys.readouterr().out
    assert desktop.uninstall() == 0 and "nothing" in capsys.readouterr().out


# --- wrong way --------------------------------------------------------------------------------
def turn_around(game: HeadlessGame, speed: float = 25.0) -> None:
    """The car facing back down the road at speed, as after a spin."""
    st = game.res.race.sim.car
    st.forward = -st.forward
    st.velocity = st.forward * speed


def test_driving_backwards_for_a_second_warns_and_the_warning_goes_once_turned_back(game):
    assert not game.res.hud.hud.wrong_way
    game.res.input.held.add("w")
    turn_around(game)
    game.frames(5, dt=0.1)  # half a second: a spin, perhaps, not yet a wrong way
    assert not game.res.hud.hud.wrong_way
    game.frames(8, dt=0.1)
    assert game.res.hud.hud.wrong_way
    game.res.input.held.discard("w")
    turn_around(game)  # facing the right way again
    game.frames(2, dt=0.1)
    assert not game.res.hud.hud.wrong_way


def test_the_wrong_way_count_waits_while_the_race_is_paused(game):
    turn_around(game)
    game.frames(6, dt=0.1)
    held = game.res.race.wrong_way_for
    assert held > 0.4
    game.key("f1")
    game.frames(20, dt=0.1)
    assert game.res.race.wrong_way_for == held and not game.res.hud.hud.wrong_way


def test_reversing_slowly_is_not_a_wrong_way(game):
    game.res.input.held.add("s")  # brake, then reverse: the car tops out at 14 m/s backwards
    game.frames(6, dt=0.1)  # ...but slowly at first
    assert not game.res.hud.hud.wrong_way


# --- minimap ----------------------------------------------------------------------------------
def test_the_minimap_shows_the_track_and_the_car_where_it_is(racing):
    from gforce.systems.minimap import MinimapFit

    game = racing
    m = game.res.hud.hud.minimap
    assert m is not None and m.ghost is None  # no ghost raced yet
    assert m.outline.min() >= 0.0 and m.outline.max() <= 1.0 and len(m.outline) >= 64
    gaps = np.hypot(*np.diff(m.outline, axis=0).T)
    assert gaps.max() < 0.02  # close enough to read as a line
    # the car sits on the outline, at the place the fit puts its world position
    car_xy = np.array(m.car)
    assert np.hypot(*(m.outline - car_xy).T).min() < 0.02
    fit = MinimapFit(game.document.geometry.centerline().position, True)
    assert np.allclose(fit.place(car_state().position), m.car)
    game.frames(20, dt=0.1)
    assert game.res.hud.hud.minimap.car != m.car  # it follows the car
    assert game.res.hud.hud.minimap.outline is m.outline  # made once, shared by every frame


def test_the_minimap_places_the_ghost_when_one_is_shown(game):
    from gforce.systems.minimap import MinimapSystem

    ghost = SimpleNamespace(visible=True, position=car_state().position + (20.0, 0.0, 0.0))
    system = MinimapSystem(game.res.ui, game.document, game.res.race, game.res.hud,
                           EventBus(), ghost)  # fmt: skip
    system.process()
    m = game.res.hud.hud.minimap
    assert m.ghost is not None and m.ghost[0] > m.car[0]  # 20 m further along +x
    ghost.visible = False
    system.process()
    assert game.res.hud.hud.minimap.ghost is None


def test_no_minimap_in_the_editor(oval_file):
    game = HeadlessGame(oval_file, mode=Mode.EDITOR)
    game.frames(2)
    assert game.res.hud.hud.minimap is None


@settings(max_examples=examples(30, 400))
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=2, max_size=30),
       st.booleans())  # fmt: skip
def test_outline_points_are_evenly_spaced_inside_the_unit_square(points, closed):
    from gforce.systems.minimap import MAX_DOTS, MinimapFit, evenly_spaced

    pos = np.array([(x, 5.0, z) for x, z in points])
    fit = MinimapFit(pos, closed)
    assert fit.outline.min() >= -1e-9 and fit.outline.max() <= 1 + 1e-9
    assert 1 <= len(fit.outline) <= MAX_DOTS
    xz = pos[:, (0, 2)] * fit.scale + fit.offset
    out = evenly_spaced(xz, closed)
    gaps = np.hypot(*np.diff(out, axis=0).T)
    path = np.concatenate((xz, xz[:1])) if closed else xz
    drawn = np.hypot(*np.diff(path, axis=0).T).sum()
    if drawn > 1e-6:  # a chord is never longer than the equal step along the path
        assert gaps.max() <= drawn / (len(out) - (0 if closed else 1)) + 1e-9


def test_a_road_above_a_road_is_drawn_once_on_the_minimap():
    from gforce.systems.minimap import MinimapFit

    turns = np.linspace(0, 6 * 2 * np.pi, 3000)  # a helix of six turns: one circle from above
    helix = np.stack((50 * np.cos(turns), turns * 3.0, 50 * np.sin(turns)), -1)
    one = MinimapFit(helix[:500], False)
    six = MinimapFit(helix, False)
    assert len(six.outline) < 2 * len(one.outline)


# --- drawn: the road upside down, the HUD's heat bar, wrong way and minimap --------------------
@pytest.fixture(scope="module")
def gfx():
    from gforce.gfx.renderer import Renderer
    from gforce.track.build import TrackGeometry
    from gforce.window import open_window

    from .physics_tracks import loop

    win = open_window((320, 180), offscreen=True, samples=0)
    renderer = Renderer(win)
    geom = TrackGeometry(loop())
    renderer.set_track(geom)
    yield win, renderer, geom
    renderer.delete()
    win.close()


def road_ahead_brightness(gfx, i: int) -> float:
    """Mean brightness of the road just ahead of a car at centre-line sample i, seen by the
    chase camera (no car drawn: only the road fills that part of the frame)."""
    from gforce.gfx.camera import ChaseCamera

    win, renderer, geom = gfx
    cl = geom.centerline()
    chase = ChaseCamera()
    for _ in range(30):  # settled behind the car
        cam = chase.update(cl.position[i], cl.tangent[i], cl.up[i], 1 / 30, win.size)
    renderer.draw_frame(cam, None, [], [], None)
    px = win.read_pixels().astype(float)
    h, w = px.shape[:2]
    return float(px[int(h * 0.62):int(h * 0.8), int(w * 0.4):int(w * 0.6)].mean())


def test_the_road_upside_down_at_the_top_of_a_loop_is_as_clear_as_upright(gfx):
    cl = gfx[2].centerline()
    top = int(np.argmin(cl.up[:, 1]))
    assert cl.up[top, 1] < -0.99  # truly upside down
    upright = road_ahead_brightness(gfx, int(np.searchsorted(cl.s, 30.0)))
    inverted = road_ahead_brightness(gfx, top)
    assert upright > 40  # a lit road, not the clear colour
    assert inverted > 0.85 * upright, (inverted, upright)


def drawn_text(gfx, monkeypatch, hud) -> list[str]:
    win, renderer, _ = gfx
    drawn, text = [], renderer.hud.text
    monkeypatch.setattr(renderer.hud, "text", lambda s, *a, **kw: (drawn.append(s),
                                                                    text(s, *a, **kw))[1])
    renderer.hud.draw(hud, win.size, 0.0)
    monkeypatch.undo()
    return drawn


def test_the_heat_bar_says_heat_and_the_wrong_way_warning_shows(gfx, monkeypatch):
    from gforce.gfx.scene import Hud

    drawn = drawn_text(gfx, monkeypatch, Hud(speed=100.0, engine_temp=0.3))
    assert "HEAT" in drawn and not any("ENGINE" in s for s in drawn)
    assert "WRONG WAY" not in drawn
    drawn = drawn_text(gfx, monkeypatch, Hud(speed=100.0, engine_temp=0.6, boosting=True,
                                             wrong_way=True))  # fmt: skip
    assert "HEAT · BOOST" in drawn and "WRONG WAY" in drawn


def test_the_minimap_draws_the_car_where_the_scene_puts_it(gfx):
    from gforce.gfx.camera import Camera
    from gforce.gfx.menu_layout import ui_scale
    from gforce.gfx.scene import Hud, Minimap

    win, renderer, _ = gfx
    ring = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    outline = np.stack((0.5 + 0.4 * np.cos(ring), 0.5 + 0.4 * np.sin(ring)), -1)
    w, h = win.size
    k = ui_scale(h)
    side, pad = 190 * k, 12 * k
    cam = Camera(np.array((0.0, 30.0, -40.0)), np.zeros(3), np.array((0.0, 1.0, 0.0)), (w, h))

    def pixel(car):
        renderer.draw_frame(cam, None, [], [], Hud(minimap=Minimap(outline, car)))
        px = win.read_pixels().astype(int)
        x = w - 20 * k - side + pad + car[0] * (side - 2 * pad)
        y = 20 * k + pad + car[1] * (side - 2 * pad)
        return px[int(round(y)), int(round(x))]

    r, g, b = pixel((0.9, 0.5))  # on the ring's right-hand side
    assert r > 200 and 120 < g < 230 and b < 120  # the car's amber dot
    r, g, b = pixel((0.1, 0.5))  # moved: the dot follows
    assert r > 200 and b < 120
