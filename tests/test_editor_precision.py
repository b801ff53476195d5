"""Precision in the editor: a tap is one step, holding repeats and then speeds up, grid and
angle snapping, typed values in the property panel (each one command with exact undo), the
cross-section and surface keys, and the top view. All on the headless world with a small
track, driven by the same intents the window sends."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce.document import new_track
from gforce.editor import stepping
from gforce.editor.property_panel import FIELDS, PropertyPanel, command_for
from gforce.editor.snapping import ANGLE_STEP, Snapping, snap_heading, snap_to_grid
from gforce.gfx.editor_overlay import panel_layout
from gforce.intents import Key, PointerDown, PointerMove, PointerUp

from .ecs_world import HeadlessGame
from .fuzz import examples

DT = 1.0 / 60.0
HANDLE, END = 2, 3  # new_track(): points 0 and 3 are its ends, 1 and 2 the handles


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    return HeadlessGame.editing_new_track(tmp_path_factory.mktemp("precision"))


@pytest.fixture
def game(world):
    """The headless editor on a fresh small track with point 3 (the open end) selected."""
    world.document.replace(new_track(), None)
    tool = world.res.tool
    tool.selected, tool.drag = END, None
    tool.snapping = Snapping()
    tool.panel.cancel()
    if tool.orbit.top_view:
        tool.orbit.toggle_top()
    world.frame()
    return world


def point(game, i=END):
    return game.document.track.points[i]


def undo_all(game) -> int:
    """Undo everything; the number of undo steps there were."""
    n = game.document.stack.index
    for _ in range(n):
        game.document.undo()
    return n


def hold(game, key: str, seconds: float, dt: float = DT, ctrl: bool = False) -> list[float]:
    """Hold a key for `seconds` of frames of dt; the selected point's roll after each frame."""
    game.res.input.held.add(key)
    game.res.input.ctrl = ctrl
    rolls = []
    game.frame(Key(key, ctrl), dt=dt)
    rolls.append(point(game).roll)
    for _ in range(round(seconds / dt) - 1):
        game.frame(dt=dt)
        rolls.append(point(game).roll)
    game.res.input.held.discard(key)
    game.res.input.ctrl = False
    game.frame(dt=dt)
    return rolls


# --- taps and holds ---------------------------------------------------------------------------
def test_a_tap_changes_roll_and_width_by_exactly_one_step_each(game):
    before = game.document.track.copy()
    game.key("d")
    assert point(game).roll == stepping.ROLL_STEP
    game.key("a")
    game.key("a")
    assert point(game).roll == -stepping.ROLL_STEP
    game.key("w")
    assert point(game).width == before.points[END].width + stepping.WIDTH_STEP
    game.key("s")
    game.key("s")
    assert point(game).width == before.points[END].width - stepping.WIDTH_STEP
    assert undo_all(game) == 6  # one undo step per tap
    assert game.document.track == before


def test_ctrl_taps_make_bigger_steps_and_ctrl_s_never_shrinks(game):
    w0 = point(game).width
    game.key("a", ctrl=True)
    assert point(game).roll == -stepping.ROLL_STEP * stepping.BIG
    game.key("w", ctrl=True)
    assert point(game).width == w0 + stepping.WIDTH_STEP * stepping.BIG
    game.key("s", ctrl=True)  # saves (here: asks for a name), never shrinks
    assert point(game).width == w0 + stepping.WIDTH_STEP * stepping.BIG
    game.res.ui.dialog = None


def test_holding_repeats_after_a_delay_then_accelerates_in_one_undo_step(game):
    dt = 0.05
    rolls = np.array(hold(game, "d", 2.0, dt=dt))
    steps = np.round(rolls / stepping.ROLL_STEP).astype(int)
    t = (np.arange(len(steps)) + 1) * dt  # held time at the end of each frame
    assert steps[0] == 1  # the press itself
    assert (steps[t < stepping.REPEAT_DELAY - 1e-9] == 1).all()  # no repeat before the delay
    assert steps[-1] == stepping.steps_by(t[-1])
    per_half_second = np.diff(steps[:: round(0.5 / dt)])
    assert per_half_second[0] < per_half_second[1] < per_half_second[2]  # it speeds up
    before = new_track()
    assert undo_all(game) == 1
    assert game.document.track == before


@settings(max_examples=examples(30, 300), deadline=None)
@given(st.floats(0.0, 30.0), st.floats(0.0, 5.0))
def test_steps_never_run_backwards_nor_faster_than_the_top_rate(t, more):
    a, b = stepping.steps_by(t), stepping.steps_by(t + more)
    assert 1 <= a <= b <= a + math.ceil(stepping.MAX_RATE * more) + 1


def test_a_hold_counts_frames_of_any_length_the_same(game):
    """The steps depend on the time held, not on the frame rate."""
    coarse = hold(game, "d", 1.2, dt=0.1)[-1]
    undo_all(game)
    fine = hold(game, "d", 1.2, dt=0.02)[-1]
    assert abs(coarse - fine) <= stepping.ROLL_STEP  # a frame's worth at most


# --- snapping ---------------------------------------------------------------------------------
def drag(game, i: int, to_world, shift=False):
    """Drag point i so the cursor ends over the world point `to_world` (on its ground plane)."""
    cam = game.res.view.camera
    start = cam.project(np.array(game.document.track.points[i].pos)[None])[0][0]
    end = cam.project(np.asarray(to_world, dtype=np.float64)[None])[0][0]
    game.frame(PointerDown(1, tuple(start), shift))
    for f in np.linspace(0.0, 1.0, 6)[1:]:
        p = tuple(start + (end - start) * f)
        game.frame(PointerMove(p, (1.0, 1.0), (True, False, False), shift))
    game.frame(PointerUp(1, tuple(end)))


def test_grid_snapping_puts_dragged_points_on_the_grid(game):
    game.key("g")
    game.key("g")
    assert game.res.tool.snapping.grid == 5.0
    drag(game, END, (133.4, 0.0, 38.2))
    x, y, z = point(game).pos
    assert (x % 5.0, z % 5.0, y) == (0.0, 0.0, 0.0)
    assert abs(x - 133.4) <= 2.5 and abs(z - 38.2) <= 2.5
    game.key("g")
    assert game.res.tool.snapping.grid == 0.0


def test_angle_snapping_steps_roll_onto_15_degrees(game):
    game.key("d")  # 5 degrees, off the angle grid
    game.key("h")
    game.key("d")
    assert point(game).roll == ANGLE_STEP
    game.key("d")
    assert point(game).roll == 2 * ANGLE_STEP
    game.key("a")
    game.key("a")
    game.key("a")
    assert point(game).roll == -ANGLE_STEP


def test_angle_snapping_turns_a_dragged_handle_to_15_degrees_about_its_joint(game):
    game.key("h")
    drag(game, HANDLE, (95.0, 0.0, 22.0))
    h = np.array(point(game, HANDLE).pos) - np.array(point(game, END).pos)
    heading = math.degrees(math.atan2(h[0], h[2]))
    assert heading % ANGLE_STEP == pytest.approx(0.0, abs=1e-6) or \
        heading % ANGLE_STEP == pytest.approx(ANGLE_STEP, abs=1e-6)  # fmt: skip
    assert not np.allclose(point(game, HANDLE).pos, new_track().points[HANDLE].pos)


@settings(max_examples=examples(25, 250), deadline=None)
@given(st.tuples(*[st.floats(-500, 500)] * 3), st.sampled_from([1.0, 5.0]), st.booleans())
def test_grid_snap_moves_only_the_drag_plane_coordinates_by_at_most_half_a_cell(p, grid, vert):
    q = snap_to_grid(p, grid, vert)
    moved = [1] if vert else [0, 2]
    kept = [a for a in range(3) if a not in moved]
    assert np.array_equal(q[kept], np.array(p)[kept])
    assert (np.abs(q[moved] - np.array(p)[moved]) <= grid / 2 + 1e-9).all()
    assert np.allclose(q[moved] / grid, np.round(q[moved] / grid))


def test_snap_heading_keeps_reach_and_height():
    joint, handle = np.array([3.0, 1.0, -2.0]), np.array([10.0, 4.0, 5.5])
    q = snap_heading(joint, handle)
    d0, d1 = handle - joint, q - joint
    assert d1[1] == d0[1]
    assert math.hypot(d1[0], d1[2]) == pytest.approx(math.hypot(d0[0], d0[2]))
    assert math.degrees(math.atan2(d1[0], d1[2])) == pytest.approx(45.0)


# --- the property panel -----------------------------------------------------------------------
def type_into(game, field: str, text: str) -> None:
    """Enter opens the panel on x; Down walks to the field; type; Enter applies."""
    game.key("return")
    for _ in range(FIELDS.index(field)):
        game.key("down")
    game.type_text(text)
    game.key("return")


@pytest.mark.parametrize("field, text, read", [
    ("x", "131.5", lambda t: t.points[END].pos[0]),
    ("y", "6", lambda t: t.points[END].pos[1]),
    ("z", "-4.25 m", lambda t: t.points[END].pos[2]),
    ("roll", "12°", lambda t: t.points[END].roll),
    ("width", "17.5", lambda t: t.points[END].width),
    ("curl", "180", lambda t: t.points[END].curl),
    ("wall left", "2.5", lambda t: t.points[END].walls[0]),
    ("wall right", "0", lambda t: t.points[END].walls[1]),
    ("surface", "ice", lambda t: t.surface(0)),
])  # fmt: skip
def test_a_typed_value_is_one_command_that_undoes_exactly(game, field, text, read):
    before = game.document.track.copy()
    type_into(game, field, text)
    value = read(game.document.track)
    expected = text if field == "surface" else float(text.split()[0].rstrip("°"))
    assert value == expected, game.document.status.current()
    assert not game.res.tool.panel.typing
    assert undo_all(game) == 1
    assert game.document.track == before


def test_bad_text_is_one_line_on_the_status_bar_and_changes_nothing(game):
    before = game.document.track.copy()
    type_into(game, "width", "wide")
    status = game.document.status.current()
    assert status.startswith("width:") and "wide" in status and "\n" not in status
    type_into(game, "surface", "lava")
    assert "surface" in game.document.status.current()
    assert game.document.track == before and game.document.stack.index == 0


def test_esc_cancels_typing_without_opening_the_menu_and_keys_type_not_edit(game):
    before = game.document.track.copy()
    game.key("return")
    game.type_text("ad")  # letters go into the field, not to roll
    game.key("escape")
    assert game.res.ui.dialog is None and not game.res.tool.panel.typing
    assert game.document.track == before


def test_clicking_a_value_row_gives_it_the_keyboard(game):
    lay = panel_layout(game.res.view.size, len(FIELDS))
    row = FIELDS.index("roll")
    game.frame(PointerDown(1, (lay.left + 20, lay.top + (row + 0.5) * lay.row_h)))
    game.frame(PointerUp(1, (lay.left + 20, lay.top + (row + 0.5) * lay.row_h)))
    assert game.res.tool.panel.focus == row
    game.type_text("-30")
    game.key("return")
    assert point(game).roll == -30.0


def test_panel_rows_show_every_value_of_the_selected_point():
    track = new_track()
    rows = PropertyPanel().rows(track, END)
    assert [r.name for r in rows] == list(FIELDS)
    assert rows[0].value == "120.00" and rows[-1].value == "asphalt"
    cmd = command_for(track, END, "x", "7")
    assert cmd.changes[END][1] == (7.0, 0.0, 30.0)


# --- cross-section, surface and view keys ----------------------------------------------------
def test_u_j_v_set_curl_walls_and_surface_with_exact_undo(game):
    before = game.document.track.copy()
    curls = []
    for _ in range(3):
        game.key("u")
        curls.append(point(game).curl)
    assert curls == [180.0, 360.0, 0.0]
    game.key("u", shift=True)
    assert point(game).curl == 360.0
    game.key("j")
    assert point(game).walls == (2.0, 2.0)
    game.key("j", shift=True)
    game.key("j", shift=True)
    assert point(game).walls == (0.0, 0.0)
    game.res.tool.selected = 0
    game.key("v")
    assert game.document.track.surface(0) == "concrete"
    game.key("v", shift=True)
    game.key("v", shift=True)
    assert game.document.track.surface(0) == "boost"
    undo_all(game)
    assert game.document.track == before


def choose(game, label: str) -> None:
    """Pick the open menu's row with this label, as Down presses and Enter would."""
    rows = [text for text, _ in game.res.ui.dialog.items]
    for _ in range(rows.index(label)):
        game.key("down")
    game.key("return")


def test_the_pause_menu_sets_curl_walls_and_surface_with_exact_undo(game):
    before = game.document.track.copy()
    game.key("escape")
    choose(game, "Cross-section and surface...")
    choose(game, "Curl 360° (tube)")
    assert point(game).curl == 360.0 and game.res.ui.dialog is None
    assert not game.res.ui.paused
    game.key("escape")
    choose(game, "Cross-section and surface...")
    choose(game, "Walls 5 m")
    game.key("escape")
    choose(game, "Cross-section and surface...")
    choose(game, "Surface dirt")
    assert point(game).walls == (5.0, 5.0) and game.document.track.surface(0) == "dirt"
    assert undo_all(game) == 3
    assert game.document.track == before


def test_top_view_looks_straight_down_and_toggling_back_restores_the_view(game):
    orbit = game.res.tool.orbit
    view = (orbit.target.copy(), orbit.yaw, orbit.pitch, orbit.distance)
    game.key("t")
    assert orbit.top_view
    forward = game.res.view.camera.forward
    assert forward[1] < -0.999  # straight down
    orbit.pan(40, 10)
    game.key("t")
    assert not orbit.top_view
    assert np.array_equal(orbit.target, view[0]) and (orbit.yaw, orbit.pitch,
                                                       orbit.distance) == view[1:]  # fmt: skip
    assert "grid off" in game.res.hud.hud.editor.modes
