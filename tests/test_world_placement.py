"""The world stays put while the track is edited: ground height and trees are placed when a
track is opened (or on request), edits never move them, pillars follow the track down to
that fixed ground, and a road lowered under the ground is still seen.

Headless: one offscreen window for the module; the GPU buffers are read back.
"""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from gforce.gfx import renderer as renderer_module  # noqa: E402
from gforce.gfx.camera import Camera  # noqa: E402
from gforce.gfx.scenery import CROWN, on_road  # noqa: E402
from gforce.gfx.world import GROUND_SINK, lowest_road, place_world  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.design import from_parametric  # noqa: E402
from gforce.track.model import Track, TrackPoint  # noqa: E402

SIZE = (640, 360)
JOINT = 12  # the oval's joint at the top of its long side, at (0, 0, 150)


def oval() -> Track:
    """A flat 600 m x 300 m ellipse, 14 m wide, on y = 0."""

    def curve(u):
        a = 2 * np.pi * u
        return np.stack((300 * np.cos(a), np.zeros_like(a), 150 * np.sin(a)), -1)

    return from_parametric(curve, 16, True, width=14.0)


@pytest.fixture(scope="module")
def window():
    from gforce.window import open_window

    win = open_window(SIZE, offscreen=True)
    yield win
    win.close()


@pytest.fixture
def gfx(window, monkeypatch):
    """A renderer with the oval set; pillars and tree clearance follow at the next frame."""
    monkeypatch.setattr(renderer_module, "PROPS_WAIT", 0.0)
    renderer = renderer_module.Renderer(window)
    geom = TrackGeometry(oval())
    renderer.set_track(geom)
    yield renderer, geom
    renderer.delete()


def read_floats(gpu, stride_floats: int) -> np.ndarray:
    """The vertex buffer as (vertices, floats per vertex) float32 (positions first)."""
    from OpenGL import GL

    GL.glBindBuffer(GL.GL_ARRAY_BUFFER, gpu.vbo)
    nbytes = gpu.vertex_count * stride_floats * 4
    raw = GL.glGetBufferSubData(GL.GL_ARRAY_BUFFER, 0, nbytes) if nbytes else b""
    return np.frombuffer(raw, np.float32).reshape(-1, stride_floats).copy()


def tree_rows(renderer) -> np.ndarray:
    return read_floats(renderer.scenery.gpu, 7)  # pos 3, normal 3, rgba 4 bytes


def pillar_positions(renderer) -> np.ndarray:
    return read_floats(renderer.track.pillars, 9)[:, :3]


def move_joint(geom, delta, roll: float = 0.0) -> set[int]:
    """Move the joint and both its handles by delta (so it stays smooth), roll it; rebuild."""
    track = geom.track
    for i in (JOINT - 1, JOINT, JOINT + 1):
        p = track.points[i]
        p.pos = tuple(float(c) for c in np.add(p.pos, delta))
    track.points[JOINT].roll += roll
    dirty = set(track.segments_of_point(JOINT - 1)) | set(track.segments_of_point(JOINT + 1))
    return geom.rebuild(dirty)


def settle(renderer, window) -> np.ndarray:
    """One frame (the pause is over at once here): pillars and trees follow; the pixels."""
    cam = Camera(np.array([0.0, 300.0, -400.0]), np.zeros(3), np.array([0.0, 1.0, 0.0]),
                 window.size)  # fmt: skip
    renderer.draw_frame(cam)
    return window.read_pixels()


def test_rolling_and_lowering_a_point_moves_neither_ground_nor_trees(gfx, window):
    renderer, geom = gfx
    ground, world = renderer.ground.height, renderer.world
    trees, pillars = tree_rows(renderer), pillar_positions(renderer)
    assert len(trees) and ground == pytest.approx(-GROUND_SINK)

    renderer.update_track(geom, move_joint(geom, (0.0, 0.0, 0.0), roll=40.0))
    settle(renderer, window)
    renderer.update_track(geom, move_joint(geom, (0.0, -30.0, 0.0)))
    settle(renderer, window)
    assert lowest_road(geom) < ground - 20.0  # the road now dips far under the ground
    assert renderer.ground.height == ground and renderer.world is world
    assert renderer.scenery.ground_y == ground
    assert np.array_equal(tree_rows(renderer), trees)  # same trees, bit for bit
    assert np.array_equal(pillar_positions(renderer), pillars)  # flat oval: still none

    geom.rebuild(None)  # a structural edit of the same track keeps the world too
    renderer.update_track(geom, None)
    settle(renderer, window)
    assert renderer.ground.height == ground and np.array_equal(tree_rows(renderer), trees)


def test_a_road_lowered_under_the_ground_is_still_seen(gfx, window):
    renderer, geom = gfx
    renderer.update_track(geom, move_joint(geom, (0.0, -30.0, 0.0)))
    settle(renderer, window)
    bottom = geom.track.points[JOINT].pos
    side = (bottom[0], renderer.ground.height, bottom[2] + 60.0)  # grass beside the straight
    cam = Camera(np.array([bottom[0] - 40.0, 80.0, bottom[2] + 90.0]), np.array(bottom),
                 np.array([0.0, 1.0, 0.0]), window.size)  # fmt: skip
    renderer.draw_frame(cam)
    px = window.read_pixels().astype(int)
    (road_xy, grass_xy), in_front = cam.project(np.array([bottom, side]))
    assert in_front.all()

    def patch(xy):
        x, y = int(xy[0]), int(xy[1])
        return np.median(px[y - 2 : y + 3, x - 2 : x + 3].reshape(-1, 3), axis=0)

    road, grass = patch(road_xy), patch(grass_xy)
    assert grass[1] > grass[0] + 15, f"the side patch is not grass: {grass}"
    assert road[1] < road[0] + 8, f"grass hides the lowered road: {road}"


def test_pillars_follow_an_edit_down_to_the_fixed_ground(gfx, window):
    renderer, geom = gfx
    ground = renderer.ground.height
    assert not len(pillar_positions(renderer))  # a flat oval needs none
    renderer.update_track(geom, move_joint(geom, (0.0, 25.0, 0.0)))
    settle(renderer, window)
    pillars = pillar_positions(renderer)
    assert len(pillars) >= 8  # at least two pillars under the raised stretch
    assert pillars[:, 1].min() == np.float32(ground)  # every one stands on the ground
    assert renderer.ground.height == ground
    top = geom.track.points[JOINT].pos
    near = np.linalg.norm(pillars[:, [0, 2]] - (top[0], top[2]), axis=1) < 40.0
    assert near.any() and pillars[near, 1].max() > ground + 20.0  # reaching up to the deck


def test_trees_in_the_roads_way_hide_and_come_back_without_moving_the_others(gfx, window):
    renderer, geom = gfx
    scenery = renderer.scenery
    trees = tree_rows(renderer)
    outward = (0.0, 0.0, 70.0)  # the straight bends out into the trees behind it
    renderer.update_track(geom, move_joint(geom, outward))
    settle(renderer, window)
    hidden = ~scenery.shown
    assert hidden.any() and scenery.shown.sum() > 0.8 * len(scenery.shown)
    assert np.array_equal(hidden, on_road(scenery.forest, geom.centerline()))
    kept = tree_rows(renderer)
    assert len(kept) < len(trees)
    as_bytes = np.dtype((np.void, trees.shape[1] * 4))
    assert np.isin(kept.view(as_bytes), trees.view(as_bytes)).all()  # none of them moved

    renderer.update_track(geom, move_joint(geom, np.negative(outward)))  # undo
    settle(renderer, window)
    assert scenery.shown.all() and np.array_equal(tree_rows(renderer), trees)


def test_place_world_puts_ground_trees_and_pillars_under_the_track_as_it_is(gfx, window):
    renderer, geom = gfx
    before = renderer.world
    renderer.update_track(geom, move_joint(geom, (0.0, -30.0, 0.0)))
    settle(renderer, window)
    renderer.place_world(geom)
    low = lowest_road(geom)
    assert renderer.world is not before
    assert renderer.ground.height == renderer.scenery.ground_y == low - GROUND_SINK
    assert tree_rows(renderer)[:, 1].min() == np.float32(low - GROUND_SINK)
    pillars = pillar_positions(renderer)
    assert len(pillars) and pillars[:, 1].min() == np.float32(low - GROUND_SINK)


def test_set_track_places_a_new_world_unless_asked_not_to(gfx):
    renderer, geom = gfx
    world = renderer.world
    renderer.set_track(geom, place_world=False)
    assert renderer.world is world
    hill = oval()
    for p in hill.points:
        p.pos = (p.pos[0], p.pos[1] + 12.0, p.pos[2])
    renderer.set_track(TrackGeometry(hill))
    assert renderer.ground.height == pytest.approx(12.0 - GROUND_SINK)


# --- placement, pure numpy ------------------------------------------------------------------
def test_placement_is_a_function_of_the_track():
    a, b = place_world(TrackGeometry(oval())), place_world(TrackGeometry(oval()))
    assert a.ground_y == b.ground_y == pytest.approx(-GROUND_SINK)
    assert np.array_equal(a.trees, b.trees) and not a.trees.flags.writeable
    assert not on_road(a.trees, TrackGeometry(oval()).centerline()).any()


@settings(max_examples=60, deadline=None)
@given(st.floats(5.0, 195.0), st.floats(-40.0, 40.0), st.floats(4.0, 30.0))
def test_a_tree_is_on_the_road_when_its_crown_reaches_the_road(x, z, width):
    ends = [TrackPoint((0.0, 0.0, 0.0), 0.0, width), TrackPoint((200.0, 3.0, 0.0), 0.0, width)]
    track = Track(ends, [[0, 1]])  # a straight road along x
    reach = width / 2 + CROWN
    if abs(abs(z) - reach) < 1e-6:
        return
    tree = np.array([[x, z, 10.0, 0.0, 0.5]])
    assert on_road(tree, TrackGeometry(track).centerline())[0] == (abs(z) < reach)
