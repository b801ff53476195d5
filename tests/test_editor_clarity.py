"""Clarity in the editor: markers shrink with distance and handles thin out in the overview,
a legend names every marker colour, selecting a point off-screen brings it into view, and a
drag that would fold the road shows where, in red, while the button is still down. Headless
world, small track."""

from __future__ import annotations

import esper
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce.components.track import PointKind
from gforce.document import new_track
from gforce.editor.view_follow import needs_view
from gforce.gfx.camera import OrbitCamera
from gforce.gfx.editor_overlay import SMALLEST, marker_scale
from gforce.gfx.scene import Lines, Markers
from gforce.intents import PointerDown, PointerMove, PointerUp
from gforce.systems.editor_clarity import WARNING_COLOR, DragWarning, marker_sizes
from gforce.systems.render import KIND_COLORS, SELECTED_COLOR, editor_overlays
from gforce.track.validate import validate

from .ecs_world import HeadlessGame
from .fuzz import examples

HANDLE, END = 2, 3  # new_track(): points 0 and 3 its ends, 1 and 2 its handles
KINDS = [PointKind.END, PointKind.HANDLE, PointKind.HANDLE, PointKind.END]


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    return HeadlessGame.editing_new_track(tmp_path_factory.mktemp("clarity"))


@pytest.fixture
def game(world):
    world.document.replace(new_track(), None)
    tool = world.res.tool
    tool.selected, tool.drag = None, None
    tool.frame_all()
    world.frame()
    return world


# --- markers ----------------------------------------------------------------------------------
@settings(max_examples=examples(25, 250), deadline=None)
@given(st.floats(0.1, 1e5), st.floats(0.0, 1e5))
def test_markers_never_grow_with_distance_and_never_vanish(d, more):
    near, far = marker_scale(d), marker_scale(d + more)
    assert SMALLEST <= far <= near <= 1.0


def test_far_markers_are_smaller_and_far_handles_hide_while_joints_stay():
    pos = np.array([p.pos for p in new_track().points], dtype=np.float64)
    segments = [[0, 1, 2, 3]]
    sizes = np.full(4, 16.0)
    orbit = OrbitCamera(target=pos.mean(axis=0), distance=60.0)
    near, shown_near = marker_sizes(pos, KINDS, sizes, orbit.camera(), segments)
    orbit.distance = 3000.0
    far, shown_far = marker_sizes(pos, KINDS, sizes, orbit.camera(), segments)
    assert (far < near).all()
    assert shown_near.all()
    assert list(shown_far) == [True, False, False, True]  # joints stay, handles go


def test_the_overview_draws_fewer_markers_than_the_close_view(game):
    orbit = game.res.tool.orbit
    orbit.distance = 3000.0
    game.frame()
    far = [o for o in editor_overlays([], game.res.view.camera) if isinstance(o, Markers)]
    orbit.distance = 60.0
    game.frame()
    near = [o for o in editor_overlays([], game.res.view.camera) if isinstance(o, Markers)]
    assert len(far[-1].positions) == 2 and len(near[-1].positions) == 4


def test_a_click_in_the_overview_takes_the_joint_drawn_never_a_hidden_handle(game):
    orbit = game.res.tool.orbit
    orbit.distance = 3000.0
    game.frame()
    handle = np.array(game.document.track.points[1].pos)
    at = tuple(game.res.view.camera.project(handle[None])[0][0])
    game.frame(PointerDown(1, at))
    game.frame(PointerUp(1, at))
    assert game.res.tool.selected == 0  # the joint beside it, the marker that shows


def test_the_legend_names_every_marker_colour(game):
    game.frame()
    legend = game.res.hud.hud.editor.legend
    colours = {tuple(c) for c, _ in legend}
    for colour in [*KIND_COLORS.values(), SELECTED_COLOR, WARNING_COLOR]:
        assert tuple(colour) in colours
    assert all(text and "\n" not in text for _, text in legend)


# --- selection keeps the point in view --------------------------------------------------------
def test_selecting_an_off_screen_point_glides_the_camera_to_it(game):
    tool, orbit = game.res.tool, game.res.tool.orbit
    orbit.target = np.array([-400.0, 0.0, -400.0])
    orbit.distance = 80.0
    game.frame()
    tool.selected = 2
    game.key("]")  # point 3, far off-screen
    p = np.array(game.document.track.points[3].pos)
    start = orbit.target.copy()
    game.frame()
    moved_once = np.linalg.norm(orbit.target - start)
    assert 0.0 < moved_once < np.linalg.norm(p - start) * 0.5  # smoothly, not a jump
    game.frames(90)
    assert not needs_view(game.res.view.camera, p)


def test_selecting_a_point_well_in_view_moves_nothing(game):
    tool, orbit = game.res.tool, game.res.tool.orbit
    orbit.target = np.array(game.document.track.points[1].pos, dtype=np.float64)
    orbit.distance = 200.0
    game.frame()
    tool.selected = 0
    target = orbit.target.copy()
    game.key("]")
    game.frames(5)
    assert np.array_equal(orbit.target, target)


# --- where a drag would break the track -------------------------------------------------------
def screen(game, world_point):
    return tuple(game.res.view.camera.project(np.asarray(world_point, float)[None])[0][0])


def move_to(game, world_point):
    game.frame(PointerMove(screen(game, world_point), (1.0, 1.0), (True, False, False)))


def red_lines(game):
    return [o for o in editor_overlays([], game.res.view.camera)
            if isinstance(o, Lines) and o.color[:3] == WARNING_COLOR]  # fmt: skip


def test_a_drag_that_would_fold_shows_where_in_red_and_clears_when_it_would_not(game):
    orbit = game.res.tool.orbit
    orbit.target, orbit.distance, orbit.pitch = np.array([100.0, 0.0, 30.0]), 160.0, 60.0
    game.frame()
    track, tool = game.document.track, game.res.tool
    fine, folding = (100.0, 0.0, 35.0), (150.0, 0.0, 60.0)
    game.frame(PointerDown(1, screen(game, track.points[HANDLE].pos)))
    move_to(game, fine)
    assert not tool.warnings and not red_lines(game)
    at_fine = track.points[HANDLE].pos
    for f in np.linspace(0.0, 1.0, 6)[1:]:
        move_to(game, np.add(fine, np.subtract(folding, fine) * f))
    assert tool.warnings and len(esper.get_component(DragWarning)) == 1
    lines = red_lines(game)
    assert lines and len(lines[0].points) >= 2
    stopped = track.points[HANDLE].pos
    assert np.linalg.norm(np.subtract(stopped, folding)) > 5.0  # stopped where it built
    validate(track)  # the track itself never folded
    move_to(game, fine)  # back where it builds: the marks go, the point follows again
    assert not tool.warnings and not red_lines(game)
    assert np.allclose(track.points[HANDLE].pos, at_fine, atol=1.0)
    move_to(game, folding)
    assert tool.warnings
    game.frame(PointerUp(1, screen(game, folding)))
    assert not tool.warnings and not esper.get_component(DragWarning)
    assert game.document.stack.index == 1  # the whole drag is one undo step
    game.document.undo()
    assert track == new_track()
