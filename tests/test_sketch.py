"""Sketching: strokes drawn by a shaky hand become few smooth, legal cubic segments; corners
stay corners (as tight legal turns); the sketch command extends, closes and replaces tracks
with exact undo; and K+drag in the editor does it all from pointer events."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import math  # noqa: E402

import esper  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from gforce.components.sketch import SketchStroke  # noqa: E402
from gforce.document import TrackDocument, new_track  # noqa: E402
from gforce.editor.commands import _direction_in, _direction_out  # noqa: E402
from gforce.editor.continuity import bend_deg  # noqa: E402
from gforce.editor.sketch import (  # noqa: E402
    End,
    SketchError,
    bezier,
    corner_radius,
    fit_stroke,
    fold_radius,
    max_curvature,
    resample,
)
from gforce.editor.sketch_command import Sketch  # noqa: E402
from gforce.events import EventBus  # noqa: E402
from gforce.intents import PointerDown, PointerMove, PointerUp  # noqa: E402
from gforce.state import Status  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.model import Track, TrackPoint  # noqa: E402
from gforce.track.validate import validate  # noqa: E402
from tests.ecs_world import HeadlessGame  # noqa: E402
from tests.fuzz import examples  # noqa: E402

WIDTH = 12.0
TOL = 1.5
TREMOR, JITTER = 1.0, 0.3  # metres: a slow wobble of the hand and mouse-step noise


# --- strokes --------------------------------------------------------------------------------
def shape(name: str) -> np.ndarray:
    """A closed outline as points a hand would trace, 2 m apart."""
    t = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    zero = np.zeros_like(t)
    if name == "circle":
        pts = np.column_stack((60 * np.cos(t), zero, 60 * np.sin(t)))
    elif name == "ellipse":
        pts = np.column_stack((90 * np.cos(t), zero, 50 * np.sin(t)))
    elif name == "figure of eight":
        pts = np.column_stack((100 * np.sin(t), zero, 50 * np.sin(2 * t)))
    elif name == "rounded rectangle":
        w, h, r = 180.0, 110.0, 25.0
        centres = [(w / 2 - r, h / 2 - r), (-w / 2 + r, h / 2 - r), (-w / 2 + r, -h / 2 + r),
                   (w / 2 - r, -h / 2 + r)]  # fmt: skip
        pts = np.array([(cx + r * math.cos(a), 0.0, cz + r * math.sin(a))
                        for k, (cx, cz) in enumerate(centres)
                        for a in np.linspace(k * np.pi / 2, (k + 1) * np.pi / 2, 10)])  # fmt: skip
    else:
        raise ValueError(name)
    return resample(pts, 2.0, closed=True)


def shaky(points: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))))
    phase = rng.uniform(0, 2 * np.pi, 2)
    wobble = np.column_stack((np.sin(2 * np.pi * s / 15 + phase[0]), np.zeros(len(s)),
                              np.sin(2 * np.pi * s / 11 + phase[1])))  # fmt: skip
    return points + TREMOR * wobble + rng.normal(0.0, JITTER, points.shape) * [1, 0, 1]


def polygon(corners, step: float = 2.0, closed: bool = True) -> np.ndarray:
    return resample(np.array(corners, dtype=float), step, closed=closed)


# --- checks ---------------------------------------------------------------------------------
def curve_points(cubics: np.ndarray) -> np.ndarray:
    u = np.linspace(0.0, 1.0, 40)
    return np.concatenate([bezier(c, u) for c in cubics])


def nearest(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each point of a, its distance to the nearest point of b."""
    return np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)).min(axis=1)


def joint_bends(cubics: np.ndarray, closed: bool) -> np.ndarray:
    """Degrees between the arriving and leaving handle at every joint (closed: the seam too)."""
    pairs = range(len(cubics)) if closed else range(len(cubics) - 1)
    out = []
    for k in pairs:
        a, b = cubics[k], cubics[(k + 1) % len(cubics)]
        assert np.allclose(a[3], b[0], atol=1e-9), "consecutive segments share their joint"
        out.append(bend_deg(a[3] - a[2], b[1] - b[0]))
    return np.array(out)


def as_track(cubics: np.ndarray, closed: bool) -> Track:
    track = Track([TrackPoint((0.0, 0.0, 0.0)), TrackPoint((10.0, 0.0, 0.0))], [[0, 1]])
    cmd = Sketch(cubics, WIDTH, extend=False, close=closed)
    cmd.do(track)
    return track


# --- fitting --------------------------------------------------------------------------------
LIMITS = {"circle": 8, "ellipse": 8, "figure of eight": 12, "rounded rectangle": 16}


@pytest.mark.parametrize("name", list(LIMITS))
@settings(max_examples=examples(1, 25), deadline=None)
@given(seed=st.integers(0, 2**16))
def test_a_shaky_closed_stroke_gives_few_smooth_legal_segments_close_to_it(name, seed):
    true = shape(name)
    cubics = fit_stroke(shaky(true, seed), WIDTH, TOL, closed=True)
    assert len(cubics) <= LIMITS[name]
    assert joint_bends(cubics, closed=True).max() < 0.01
    curve, outline = curve_points(cubics), resample(true, 1.0, closed=True)
    off = TOL + TREMOR + 3 * JITTER  # the hand's wobble is within this of the true outline
    assert nearest(curve, outline).max() <= off
    assert nearest(outline, curve).max() <= off
    assert max(max_curvature(c) for c in cubics) < 1.0 / fold_radius(WIDTH)
    TrackGeometry(as_track(cubics, closed=True))  # builds: no fold, no turn too fast


@pytest.mark.parametrize("turn_deg", [90.0, 120.0])
def test_drawn_corners_stay_corners_as_tight_legal_turns(turn_deg):
    # An equilateral triangle turns 120° at each corner, a square 90°.
    sides = round(360.0 / turn_deg)
    angles = 2 * np.pi * np.arange(sides) / sides
    corners = np.column_stack((150 * np.cos(angles), 0 * angles, 150 * np.sin(angles)))
    cubics = fit_stroke(shaky(polygon(corners), 7), WIDTH, TOL, closed=True)
    curve = curve_points(cubics)
    radius = corner_radius(WIDTH)
    arcs = [c for c in cubics if abs(1.0 / max_curvature(c) - radius) < 0.02 * radius]
    assert len(arcs) >= sides  # one arc (or more) of the corner radius per drawn corner
    for corner in np.array(corners):
        # The arc tangent to both sides passes R(1/cos(turn/2) - 1) inside the corner.
        inside = radius * (1.0 / math.cos(math.radians(turn_deg) / 2) - 1.0)
        assert nearest(corner[None], curve)[0] <= inside + TOL + TREMOR + 1.0
    assert joint_bends(cubics, closed=True).max() < 0.01
    TrackGeometry(as_track(cubics, closed=True))


def test_a_round_stroke_has_no_corners():
    cubics = fit_stroke(shaky(shape("circle"), 3), WIDTH, TOL, closed=True)
    assert min(1.0 / max_curvature(c) for c in cubics) > 20.0  # the circle's radius is 60


def test_an_open_stroke_keeps_its_ends_and_its_corner():
    stroke = shaky(polygon([(0, 0, 0), (120, 0, 0), (120, 0, 90)], closed=False), 1)
    cubics = fit_stroke(stroke, WIDTH, TOL)
    assert np.allclose(cubics[0, 0], stroke[0]) and np.allclose(cubics[-1, -1], stroke[-1])
    radius = corner_radius(WIDTH)
    assert any(abs(1.0 / max_curvature(c) - radius) < 0.02 * radius for c in cubics)
    assert joint_bends(cubics, closed=False).max() < 0.01


def test_a_hairpin_spike_is_refused_with_where_and_why():
    stroke = polygon([(0, 0, 0), (100, 0, 0), (0, 0, 3)], closed=False)
    with pytest.raises(SketchError, match=r"corner at \(100, 0\) is too sharp"):
        fit_stroke(stroke, WIDTH, TOL)


def test_a_stroke_shorter_than_two_road_widths_is_refused():
    with pytest.raises(SketchError, match="draw at least 24 m"):
        fit_stroke(np.array([[0.0, 0, 0], [10.0, 0, 0]]), WIDTH, TOL)


# --- the command ----------------------------------------------------------------------------
def document(track: Track) -> TrackDocument:
    return TrackDocument(track, None, EventBus(), Status())


def open_track() -> Track:
    """A straight start and a curve, ending at (120, 0, 30) heading away from the start."""
    return new_track()


def test_extending_continues_the_end_smoothly_and_undo_is_exact():
    doc = document(open_track())
    track = doc.track
    before = track.copy()
    end = track.segments[-1][-1]
    p0 = np.array(track.points[end].pos)
    direction = _direction_in(track, track.segments[-1])
    heading = math.atan2(direction[2], direction[0])
    ahead = [p0 + [s * math.cos(heading - s / 150), 0, s * math.sin(heading - s / 150)]
             for s in np.linspace(0.0, 150.0, 60)]  # fmt: skip
    cubics = fit_stroke(np.array(ahead), WIDTH, TOL, start=End(p0, direction))
    assert doc.apply(Sketch(cubics, track.points[end].width, extend=True, close=False))
    for i, p in enumerate(before.points):  # the old track stays as it was
        assert track.points[i] == p
    first = track.segments[len(before.segments)]
    assert first[0] == end
    assert bend_deg(p0 - np.array(track.points[before.segments[-1][-2]].pos),
                    np.array(track.points[first[1]].pos) - p0) < 0.01  # fmt: skip
    assert all(track.points[i].roll == 0.0 and track.points[i].width == 14.0
               for i in range(len(before.points), len(track.points)))  # fmt: skip
    after = track.copy()
    doc.undo()
    assert doc.track == before
    doc.redo()
    assert doc.track == after


def test_extending_to_near_the_start_closes_the_circuit():
    doc = document(open_track())
    track = doc.track
    end = np.array(track.points[track.segments[-1][-1]].pos)
    start = np.array(track.points[0].pos)
    # Round the far side and back to the start line from behind it.
    way = [end, end + [60, 0, 40], end + [40, 0, 120], start + [-80, 0, 110],
           start + [-110, 0, 30], start + [-40, 0, 0], start + [-5, 0, 0]]  # fmt: skip
    stroke = resample(np.array(way), 2.0)
    leave = _direction_in(track, track.segments[-1])
    arrive = _direction_out(track, track.segments[0])
    cubics = fit_stroke(stroke, WIDTH, TOL, start=End(end, leave), finish=End(start, arrive))
    assert doc.apply(Sketch(cubics, 14.0, extend=True, close=True))
    assert track.closed and track.segments[-1][-1] == 0 and track.points[0].pos == (0.0, 0.0, 0.0)
    validate(track)


@pytest.mark.parametrize("way", [[(0, 0, 70), (-60, 0, 130)], [(-60, 0, 0), (-120, 0, 30)],
                                 [(10, 0, -90), (-60, 0, -190)]])  # fmt: skip
def test_a_stroke_leaving_the_end_askew_turns_onto_it_with_a_legal_arc(way):
    # Sideways to the left, straight back, and off to the right of the end's direction.
    doc = document(open_track())
    track = doc.track
    end = np.array(track.points[track.segments[-1][-1]].pos)
    leave = _direction_in(track, track.segments[-1])
    stroke = resample(np.array([end, *(end + np.array(way, dtype=float))]), 2.0)
    cubics = fit_stroke(stroke, 14.0, TOL, start=End(end, leave))
    assert doc.apply(Sketch(cubics, 14.0, extend=True, close=False)), doc.status.current()
    assert bend_deg(leave, cubics[0, 1] - cubics[0, 0]) < 0.01
    assert nearest(stroke[-1:], curve_points(cubics))[0] < 1.0  # it still ends where drawn


def test_a_sketch_from_a_climbing_end_back_to_a_lower_start_ramps_smoothly():
    pts = [(0, 0, 0), (40, 0, 0), (80, 4, 10), (120, 12, 30)]
    track = Track([TrackPoint(tuple(map(float, p)), 0.0, 14.0) for p in pts], [[0, 1, 2, 3]])
    doc = document(track)
    end, start = np.array(pts[-1], dtype=float), np.zeros(3)
    way = [end, end + [60, 0, 40], end + [40, 0, 120], (-60, 12, 130), (-100, 12, 60),
           (-40, 12, 0), (-5, 12, 0)]  # fmt: skip
    leave = _direction_in(track, track.segments[-1])
    arrive = _direction_out(track, track.segments[0])
    cubics = fit_stroke(resample(np.array(way, dtype=float), 2.0), 14.0, TOL,
                        start=End(end, leave), finish=End(start, arrive))  # fmt: skip
    assert cubics[0, 0, 1] == 12.0 and cubics[-1, -1, 1] == 0.0
    assert bend_deg(leave, cubics[0, 1] - cubics[0, 0]) < 0.01  # climbing on as it was
    assert bend_deg(cubics[-1, 3] - cubics[-1, 2], arrive) < 0.01  # level onto the start
    assert doc.apply(Sketch(cubics, 14.0, extend=True, close=True)), doc.status.current()
    validate(track)  # every joint G1 in 3D


def test_replacing_drops_checkpoints_and_surfaces_and_undo_brings_them_back():
    track = Track([TrackPoint((float(x), 0.0, 0.0)) for x in range(0, 91, 10)],
                  [[0, 1, 2, 3], [3, 4, 5, 6], [6, 7, 8, 9]], checkpoints=[3])  # fmt: skip
    track.surfaces = ["dirt", "ice", "boost"]
    doc = document(track)
    before = track.copy()
    cubics = fit_stroke(shaky(shape("circle"), 5), WIDTH, TOL, closed=True)
    assert doc.apply(Sketch(cubics, WIDTH, extend=False, close=True))
    assert track.closed and track.checkpoints == [] and track.surface_list() == ["asphalt"] * len(
        cubics)
    assert len(track.points) == 3 * len(cubics)
    doc.undo()
    assert doc.track == before and doc.track.surfaces == ["dirt", "ice", "boost"]


# --- the interaction ------------------------------------------------------------------------
def drag(game: HeadlessGame, world_points, end_with_up: bool = True) -> None:
    """K held, the left button down at the first point, moves through the others, up."""
    camera = game.res.view.camera
    pixels = [tuple(p) for p in camera.project(np.array(world_points, dtype=float))[0]]
    game.res.input.held.add("k")
    game.frame(PointerDown(1, pixels[0]))
    for a, b in zip(pixels, pixels[1:], strict=False):
        game.frame(PointerMove(b, (b[0] - a[0], b[1] - a[1]), (True, False, False)))
    drawn = [stroke.points for _, stroke in esper.get_component(SketchStroke)]
    if end_with_up:
        game.frame(PointerUp(1, pixels[-1]))
    else:  # the release happened outside the window: the next move has no button down
        game.frame(PointerMove(pixels[-1], (0.0, 0.0), (False, False, False)))
    game.res.input.held.discard("k")
    game.frame()
    return drawn


@pytest.fixture
def editor(tmp_path):
    game = HeadlessGame.editing_new_track(tmp_path)
    game.key("n", ctrl=True)  # the new track's placeholder curve
    game.frame()
    return game


def test_k_drag_on_a_new_track_sketches_a_circuit_and_ctrl_z_brings_the_placeholder_back(editor):
    placeholder = editor.document.track.copy()
    a = np.linspace(0.0, 2 * np.pi * 0.97, 60)
    drawn = drag(editor, np.column_stack((50 * np.cos(a), 0 * a, 50 * np.sin(a))))
    assert len(drawn) == 1 and len(drawn[0]) > 30  # the stroke showed while drawing
    assert not esper.get_component(SketchStroke)  # and went with the release
    track = editor.document.track
    assert track.closed and 3 <= len(track.segments) <= 8
    assert "closed into a circuit" in editor.res.status.current()
    editor.key("z", ctrl=True)
    assert editor.document.track == placeholder


def test_k_drag_from_the_end_of_the_track_extends_it(editor):
    drag(editor, [(0, 0, 0), (60, 0, 5), (120, 0, 0), (160, 0, -20)], end_with_up=False)
    first = editor.document.track.copy()
    assert not first.closed and first != new_track()
    end = np.array(first.points[first.segments[-1][-1]].pos)
    drag(editor, [end, end + (30, 0, -5), end + (70, 0, -30), end + (90, 0, -70)])
    track = editor.document.track
    assert len(track.segments) > len(first.segments)
    assert all(track.points[i] == p for i, p in enumerate(first.points))
    assert editor.res.tool.selected == track.segments[-1][-1]
