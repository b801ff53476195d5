"""Road surfaces as the player meets them: the look (a real frame read back headless), the
tyre sound under the car, the ice warning, and the exports (materials, centre-line arrays).

The track is a 90 m straight of three segments, asphalt, ice and dirt, seen from straight
above, so each pixel's surface is known from where it projects.
"""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import importlib.util  # noqa: E402
import json  # noqa: E402
from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import esper  # noqa: E402
import numpy as np  # noqa: E402
import pygltflib  # noqa: E402
import pytest  # noqa: E402

from gforce.audio import synth  # noqa: E402
from gforce.audio.mixer import RecordingBackend  # noqa: E402
from gforce.events import EventBus  # noqa: E402
from gforce.gfx import scene  # noqa: E402
from gforce.gfx.camera import Camera  # noqa: E402
from gforce.race import RacePhase  # noqa: E402
from gforce.state import Clock, Mode, Settings, Ui  # noqa: E402
from gforce.systems.race import RaceState  # noqa: E402
from gforce.systems.sound import SoundSystem  # noqa: E402
from gforce.systems.surface_warning import WARNING_SECONDS, SurfaceWarning  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.export import export_arrays, export_track  # noqa: E402
from gforce.track.model import Track, TrackPoint  # noqa: E402

SIZE = (480, 360)
SIDE = 2.5  # metres off the centre line where the road is sampled (clear of its painted lines)
ROOT = Path(__file__).resolve().parent.parent


def straight(surfaces=("asphalt", "ice", "dirt")) -> Track:
    points = [TrackPoint((10.0 * i, 0.0, 0.0)) for i in range(10)]
    return Track(points, [[0, 1, 2, 3], [3, 4, 5, 6], [6, 7, 8, 9]], surfaces=list(surfaces))


@pytest.fixture(scope="module")
def gfx():
    from gforce.gfx.renderer import Renderer
    from gforce.window import open_window

    win = open_window(SIZE, offscreen=True)
    renderer = Renderer(win)
    geom = TrackGeometry(straight())
    renderer.set_track(geom)
    yield win, renderer, geom
    renderer.delete()
    win.close()


def top_view(x: float) -> Camera:
    """Straight down onto the road at x, the driving direction up the screen."""
    return Camera(np.array([x, 22.0, 0.0]), np.array([x, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]),
                  size=SIZE)  # fmt: skip


def road_colours(win, renderer, x0: float, xs: np.ndarray) -> np.ndarray:
    """(len(xs), 3) mean colour of the road at each x, both sides of the centre line, seen
    from above x0."""
    cam = top_view(x0)
    renderer.draw_frame(cam, None, [], [], None)
    px = win.read_pixels().astype(float)
    out = []
    for z in (-SIDE, SIDE):
        pts = np.stack([xs, np.zeros_like(xs), np.full_like(xs, z)], axis=1)
        screen, in_front = cam.project(pts)
        assert in_front.all()
        ij = np.rint(screen).astype(int)
        out.append(px[ij[:, 1], ij[:, 0]])
    return np.mean(out, axis=0)


def blueness(rgb: np.ndarray) -> np.ndarray:
    return rgb[..., 2] - rgb[..., 0]


# --- the look ----------------------------------------------------------------------------------
def test_ice_looks_pale_blue_and_asphalt_dark_grey(gfx):
    win, renderer, _ = gfx
    asphalt = road_colours(win, renderer, 15.0, np.linspace(10.0, 20.0, 21)).mean(axis=0)
    ice = road_colours(win, renderer, 45.0, np.linspace(40.0, 50.0, 21)).mean(axis=0)
    dirt = road_colours(win, renderer, 75.0, np.linspace(70.0, 80.0, 21)).mean(axis=0)
    assert asphalt.mean() < 110 and abs(blueness(asphalt)) < 15, asphalt
    assert ice.mean() > 170 and blueness(ice) > 25, ice
    assert dirt[0] > dirt[2] + 25 and dirt.mean() < ice.mean() - 50, dirt  # brown


def test_a_change_of_surface_blends_over_about_two_metres(gfx):
    win, renderer, _ = gfx
    xs = np.linspace(26.0, 34.0, 81)  # the asphalt → ice joint is at x = 30
    b = blueness(road_colours(win, renderer, 30.0, xs))
    before, after = b[xs <= 28.5].mean(), b[xs >= 31.5].mean()
    assert after > before + 25
    mix = (b - before) / (after - before)
    at = np.interp([29.2, 30.0, 30.8], xs, mix)
    assert 0.05 < at[0] < 0.45 and 0.3 < at[1] < 0.7 and 0.55 < at[2] < 0.95, at
    assert (np.abs(mix[(xs <= 28.8) | (xs >= 31.2)] - (xs[(xs <= 28.8) | (xs >= 31.2)] > 30))
            < 0.15).all(), "plain surface more than 1.2 m from the joint"  # fmt: skip


def test_a_surface_edit_shows_at_once_without_uploading_the_mesh(gfx):
    win, renderer, geom = gfx
    uploads = [s.uploads for s in renderer.track.segments]
    xs = np.linspace(40.0, 50.0, 41)
    ice = road_colours(win, renderer, 45.0, xs)
    geom.track.surfaces[1] = "boost"
    try:
        boost = road_colours(win, renderer, 45.0, xs)
    finally:
        geom.track.surfaces[1] = "ice"
    amber = (boost[:, 0] > 150) & (boost[:, 2] < 90)  # the pad's chevrons
    dark = boost.mean(axis=1) < 70  # the pad between them
    assert amber.any() and dark.any() and not (blueness(boost) > 25).any(), boost
    assert (blueness(ice) > 25).all()
    assert [s.uploads for s in renderer.track.segments] == uploads


def test_the_ice_warning_is_a_pale_blue_banner(gfx):
    win, renderer, _ = gfx
    renderer.draw_frame(top_view(15.0), None, [], [], scene.Hud())
    plain = win.read_pixels().astype(int)
    warned = scene.Hud(surface_warning="ICE  ·  LOW GRIP")
    renderer.draw_frame(top_view(15.0), None, [], [], warned)
    px = win.read_pixels().astype(int)
    h = px.shape[0]
    changed = np.any(px != plain, axis=2)
    band = slice(int(h * 0.22), int(h * 0.38))
    assert changed[band].mean() > 0.02 and not changed[: int(h * 0.15)].any()
    pale_blue = (px[..., 2] > 220) & (px[..., 1] > 190) & (px[..., 0] < 200)
    assert (pale_blue & changed)[band].sum() > 100


# --- the ice warning ---------------------------------------------------------------------------
def test_the_warning_shows_on_entering_ice_for_a_while_and_ends_off_it():
    warning = SurfaceWarning()
    race = SimpleNamespace(running=True)
    sim = SimpleNamespace(race=race)
    car = SimpleNamespace(surface="asphalt", on_track=True)
    assert warning.follow(sim, car, 0.0) is None
    car.surface = "ice"
    assert "ICE" in warning.follow(sim, car, 1.0)
    car.on_track = False  # a jump on the ice: the banner runs on, no second warning
    assert "ICE" in warning.follow(sim, car, 1.5)
    car.on_track = True
    assert "ICE" in warning.follow(sim, car, 1.0 + WARNING_SECONDS - 0.1)
    assert warning.follow(sim, car, 1.0 + WARNING_SECONDS + 0.1) is None
    car.surface = "dirt"
    assert warning.follow(sim, car, 10.0) is None
    car.surface = "ice"
    assert "ICE" in warning.follow(sim, car, 11.0)
    car.surface = "asphalt"  # off the ice: at once
    assert warning.follow(sim, car, 11.2) is None
    car.surface = "ice"  # a new race starting on ice warns when it sets off, not before
    new = SimpleNamespace(race=SimpleNamespace(running=False))
    assert warning.follow(new, car, 20.0) is None
    new.race.running = True
    assert "ICE" in warning.follow(new, car, 23.0)


def test_the_game_warns_as_the_car_sets_off_on_ice_and_stops_off_it(tmp_path):
    from gforce.track.trackfile import save_track

    from .ecs_world import HeadlessGame

    save_track(straight(("ice", "asphalt", "asphalt")), tmp_path / "ice.trk")
    game = HeadlessGame(tmp_path / "ice.trk", autopilot=True)
    seen = []  # (the car's surface, the banner) each frame of the race
    for _ in range(240):
        game.frame(dt=0.05)
        sim = game.res.race.sim
        if sim.race.running:
            seen.append((sim.car.surface, game.res.hud.hud.surface_warning))
        if seen and seen[-1][0] == "asphalt":
            break
    assert seen and seen[0] == ("ice", "ICE  ·  LOW GRIP")
    assert seen[-1] == ("asphalt", None)


# --- the tyres' sound --------------------------------------------------------------------------
def tyre_levels(audio: RecordingBackend) -> dict[str, float]:
    return {name: audio.loops.get(loop, 0.0) for name, loop in synth.TYRE_LOOPS.items()}


def test_the_tyres_sound_of_the_surface_under_the_car():
    esper.switch_world("surface-sound-test")
    esper.clear_database()
    clock, audio = Clock(), RecordingBackend()
    car = SimpleNamespace(speed=30.0, boosting=False, wall_contact=False, on_track=True,
                          surface="asphalt")  # fmt: skip
    sim = SimpleNamespace(car=car, race=SimpleNamespace(phase=RacePhase.RACING, best=None))
    sound = SoundSystem(Ui(Mode.RACE), clock, RaceState(sim=sim), Settings(), EventBus(), audio)

    def drive(seconds: float) -> dict[str, float]:
        for _ in range(int(seconds * 60)):
            clock.dt, clock.time = 1 / 60, clock.time + 1 / 60
            sound.process()
        return tyre_levels(audio)

    on_asphalt = drive(0.5)
    assert on_asphalt["asphalt"] > 0.1 and sum(on_asphalt.values()) == on_asphalt["asphalt"]
    for name in ("ice", "dirt", "boost", "concrete"):
        car.surface = name
        now = drive(0.5)
        assert now[name] > 0.1 and sum(now.values()) == pytest.approx(now[name], abs=1e-3), now
    car.speed = 60.0
    assert drive(0.5)["concrete"] > now["concrete"]  # louder faster
    car.on_track = False
    assert max(drive(0.5).values()) == 0.0  # flying: no tyres


def test_each_surface_sounds_different():
    bank = synth.sound_bank()

    def centroid(name: str) -> float:
        spectrum = np.abs(np.fft.rfft(bank[synth.TYRE_LOOPS[name]].samples))
        freqs = np.fft.rfftfreq(len(bank[synth.TYRE_LOOPS[name]].samples), 1 / synth.RATE)
        return float((spectrum * freqs).sum() / spectrum.sum())

    c = {name: centroid(name) for name in synth.TYRE_LOOPS}
    assert c["asphalt"] < c["concrete"] < c["dirt"] < c["ice"], c  # a roar ... a thin hiss
    assert len({round(v, -1) for v in c.values()}) == len(c)


# --- exports -----------------------------------------------------------------------------------
def load_checker():
    spec = importlib.util.spec_from_file_location("check_exports", ROOT / "tools/check_exports.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def v2_exports(tmp_path_factory):
    track = straight(("boost", "asphalt", "ice"))
    track.points[3].curl, track.points[3].walls = 40.0, (2.0, 0.5)
    geom = TrackGeometry(track)
    out = tmp_path_factory.mktemp("v2")
    for suffix in (".obj", ".glb", ".json"):
        export_track(geom, out / f"straight{suffix}")
    return geom, out


def test_glb_has_one_material_and_primitive_per_surface_used(v2_exports):
    geom, out = v2_exports
    gltf = pygltflib.GLTF2().load(str(out / "straight.glb"))
    assert [m.name for m in gltf.materials] == ["asphalt", "ice", "boost"]
    prims = gltf.meshes[0].primitives
    assert sorted(p.material for p in prims) == [0, 1, 2]
    arrays = export_arrays(geom)
    triangles = [gltf.accessors[p.indices].count // 3 for p in prims]
    per_segment = [len(g.mesh.indices) for g in geom.segments]
    assert triangles == [per_segment[1], per_segment[2], per_segment[0]]
    assert sum(triangles) == len(arrays["indices"])
    ice = gltf.materials[1].pbrMetallicRoughness
    assert ice.roughnessFactor < gltf.materials[0].pbrMetallicRoughness.roughnessFactor
    usemtl = [line for line in (out / "straight.obj").read_text().splitlines()
              if line.startswith("usemtl")]  # fmt: skip
    assert usemtl == ["usemtl asphalt", "usemtl ice", "usemtl boost"]


def test_centre_line_json_has_curl_walls_and_surface_per_sample(v2_exports):
    geom, out = v2_exports
    doc = json.loads((out / "straight.json").read_text())
    n = len(doc["s"])
    assert len(doc["curl"]) == len(doc["walls"]) == len(doc["surface"]) == n
    seg, s = np.array(doc["segment"]), np.array(doc["s"])
    assert [doc["surface"][i] for i in np.searchsorted(seg, [0, 1, 2])] == ["boost", "asphalt",
                                                                            "ice"]  # fmt: skip
    curl, walls = np.array(doc["curl"]), np.array(doc["walls"])
    joint = int(np.argmin(np.abs(s - 30.0)))  # point 3, where curl and walls were set
    assert curl[joint] == pytest.approx(40.0) and walls[joint] == pytest.approx([2.0, 0.5])
    assert curl[0] == 0.0 and curl[-1] == 0.0 and (walls[-1] == 1.0).all()
    assert (np.diff(curl[: joint + 1]) >= -1e-9).all() and (np.diff(curl[joint:]) <= 1e-9).all()


def test_v2_exports_pass_the_independent_checker_with_their_materials(v2_exports, tmp_path):
    _, out = v2_exports
    checker = load_checker()
    paths = [str(out / f"straight{suffix}") for suffix in (".obj", ".glb", ".json")]
    docs = checker.centerlines_by_stem(paths)
    closed, surfaces = checker.closed_by_stem(docs), checker.surfaces_by_stem(docs)
    assert surfaces == {str(out / "straight"): {"asphalt", "ice", "boost"}}
    for path in paths:
        assert checker.check_file(path, closed, surfaces)[0] == [], path
    # A glb whose surfaces are not its centre line's is caught.
    assert any("surfaces" in p for p in checker.check_file(
        paths[1], closed, {str(out / "straight"): {"asphalt"}})[0])  # fmt: skip
