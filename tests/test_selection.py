"""Selecting several points (Shift+click, box), moving, rotating, scaling and mirroring them, and
copying, pasting and duplicating runs of segments: every edit one command with exact undo."""

from __future__ import annotations

import math

import esper
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce.components.editor import SelectionBox
from gforce.components.track import ControlPoint, Selected
from gforce.document import TrackDocument
from gforce.editor.clipboard import DuplicateRun, PasteRun, copy_run
from gforce.editor.commands import EditRefused
from gforce.editor.selection import (
    MirrorPoints,
    RotatePoints,
    ScalePoints,
    centre_of,
    points_in_box,
    view_mirror_normal,
)
from gforce.editor.stack import CommandStack
from gforce.events import EventBus
from gforce.gfx.camera import Camera
from gforce.intents import Key, PointerDown, PointerMove, PointerUp
from gforce.state import Mode, Status
from gforce.track.model import Track, TrackPoint
from gforce.track.trackfile import save_track
from gforce.track.validate import validate
from tests.ecs_world import HeadlessGame
from tests.fuzz import examples


# --- small tracks ---------------------------------------------------------------------------
def circuit(segments: int = 4, radius: float = 60.0, roll: float = 0.0) -> Track:
    """A closed circle of cubics on the ground, points in driving order."""
    pts, segs = [], []
    arm = 4 / 3 * math.tan(math.pi / (2 * segments)) * radius
    for k in range(segments):
        a, b = 2 * math.pi * k / segments, 2 * math.pi * (k + 1) / segments
        c, s, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        pts += [(radius * c, 0.0, radius * s), (radius * c - arm * s, 0.0, radius * s + arm * c),
                (radius * cb + arm * sb, 0.0, radius * sb - arm * cb)]  # fmt: skip
        segs.append([3 * k, 3 * k + 1, 3 * k + 2, (3 * k + 3) % (3 * segments)])
    track = Track([TrackPoint(p, roll) for p in pts], segs, True, "Circle")
    validate(track)
    return track


def sprint() -> Track:
    """An open track: a straight, a bend to the left, a straight."""
    pts = [(0, 0, 0), (40, 0, 0), (60, 0, 0), (80, 0, 0), (100, 0, -20), (100, 0, -40),
           (100, 0, -80)]  # fmt: skip
    track = Track([TrackPoint(tuple(map(float, p)), 0.0, 12.0) for p in pts],
                  [[0, 1], [1, 2, 3, 4, 5], [5, 6]], False, "Bend")  # fmt: skip
    validate(track)
    return track


def document(track: Track) -> TrackDocument:
    return TrackDocument(track, None, EventBus(), Status())


def positions(track: Track, indices) -> np.ndarray:
    return np.array([track.points[i].pos for i in sorted(indices)])


def applied(doc: TrackDocument, cmd) -> bool:
    return doc.apply(cmd)


# --- the transforms as commands -------------------------------------------------------------
def test_rotating_a_whole_circuit_turns_it_rigidly_and_undo_restores_it_exactly():
    track = circuit()
    doc, before = document(track), track.copy()
    everything = set(range(len(track.points)))
    assert doc.apply(RotatePoints(track, everything, 30.0))
    old, new = positions(before, everything), positions(track, everything)
    assert not np.allclose(old, new)
    # the same shape, turned: every distance between points is kept, heights too
    dist = lambda p: np.linalg.norm(p[:, None] - p[None], axis=2)  # noqa: E731
    assert np.allclose(dist(old), dist(new))
    assert np.allclose(old[:, 1], new[:, 1])
    assert np.allclose(centre_of(track, everything), centre_of(before, everything))
    doc.undo()
    assert track == before


def test_rotation_direction_is_counter_clockwise_seen_from_above():
    track = sprint()
    doc = document(track)
    assert doc.apply(RotatePoints(track, set(range(len(track.points))), 90.0))
    # the first straight pointed +x; turned counter-clockwise seen from above, it points -z
    d = np.subtract(track.points[1].pos, track.points[0].pos)
    assert d[2] < -30.0 and abs(d[0]) < 1e-6


def test_scaling_a_circuit_changes_its_size_about_its_centre():
    track = circuit()
    doc, before = document(track), track.copy()
    everything = set(range(len(track.points)))
    assert doc.apply(ScalePoints(track, everything, 1.5))
    assert np.allclose(positions(track, everything), positions(before, everything) * 1.5)
    assert doc.geometry.centerline().length == pytest.approx(
        1.5 * TrackDocument(before, None, EventBus(), Status()).geometry.centerline().length,
        rel=1e-6)  # fmt: skip
    doc.undo()
    assert track == before


def test_scaling_a_circuit_too_small_is_refused_and_nothing_changes():
    track = circuit(radius=30.0)
    doc, before = document(track), track.copy()
    assert not doc.apply(ScalePoints(track, set(range(len(track.points))), 0.05))
    assert track == before
    assert doc.status.text and "\n" not in doc.status.text


def test_mirroring_turns_the_bank_and_swaps_the_walls():
    track = sprint()
    for p in track.points:
        p.roll, p.walls = 20.0, (0.5, 2.0)
    doc, before = document(track), track.copy()
    everything = set(range(len(track.points)))
    assert doc.apply(MirrorPoints(everything, (0.0, 0.0, 1.0)))  # across the plane z = centre
    c = centre_of(before, everything)
    for old, new in zip(before.points, track.points, strict=True):
        assert new.pos[2] == pytest.approx(2 * c[2] - old.pos[2])
        assert new.pos[0] == old.pos[0]
        assert new.roll == -20.0 and new.walls == (2.0, 0.5)
    # the bend went left; mirrored it goes right
    turn = lambda t: np.cross(np.subtract(t.points[1].pos, t.points[0].pos),  # noqa: E731
                              np.subtract(t.points[6].pos, t.points[5].pos))  # fmt: skip
    assert np.sign(turn(track)[1]) == -np.sign(turn(before)[1])
    doc.undo()
    assert track == before
    doc.redo()
    assert track.points[0].roll == -20.0


def test_m_mirrors_left_right_as_seen_and_shift_m_across_x(game):
    tool, track = game.res.tool, game.document.track
    looking_north = Camera(np.array([0.0, 50.0, 100.0]), np.zeros(3), np.array([0.0, 1.0, 0.0]))
    assert np.allclose(view_mirror_normal(looking_north), (1.0, 0.0, 0.0))  # x: left-right
    before = track.copy()
    tool.selection = set(range(len(track.points)))
    game.key("m", shift=True)  # the circle round the origin across x: point 0 goes to -x
    assert track.points[0].pos == pytest.approx((-60.0, 0.0, 0.0))
    game.key("z", ctrl=True)
    assert track == before
    x0 = screen(game, 0)[0] - screen(game, 6)[0]  # points 0 and 6 are opposite on the circle
    game.key("m")
    assert np.sign(screen(game, 0)[0] - screen(game, 6)[0]) == -np.sign(x0)  # sides swapped


@pytest.mark.parametrize("make", [
    lambda t: RotatePoints(t, set(), 5.0),
    lambda t: RotatePoints(t, {2}, 5.0),
    lambda t: ScalePoints(t, {1, 2}, 0.0),
    lambda t: ScalePoints(t, {1, 99}, 1.1),
    lambda t: MirrorPoints({1, 2, 3}, (0.0, 1.0, 0.0)),
])  # fmt: skip
def test_transforms_that_cannot_be_made_are_refused_with_one_line(make):
    track = sprint()
    before = track.copy()
    with pytest.raises(EditRefused) as err:
        CommandStack().push(make(track), track)
    assert track == before
    assert str(err.value) and "\n" not in str(err.value)


@settings(max_examples=examples(8, 60), deadline=None)
@given(st.data())
def test_random_transforms_of_random_selections_are_valid_or_cleanly_refused(data):
    track = data.draw(st.sampled_from([circuit, sprint]))()
    doc, before = document(track), track.copy()
    chosen = data.draw(st.sets(st.integers(0, len(track.points) - 1), min_size=2))
    kind = data.draw(st.sampled_from(["rotate", "scale", "mirror"]))
    if kind == "rotate":
        cmd = RotatePoints(track, chosen, data.draw(st.floats(-180.0, 180.0)))
    elif kind == "scale":
        cmd = ScalePoints(track, chosen, data.draw(st.floats(0.5, 2.0)))
    else:
        a = data.draw(st.floats(0.0, 2 * math.pi))
        cmd = MirrorPoints(chosen, (math.cos(a), 0.0, math.sin(a)))
    if doc.apply(cmd):
        validate(track)
        doc.undo()
    else:
        assert doc.status.text and "\n" not in doc.status.text
    assert track == before


# --- through the tool, with pointer events --------------------------------------------------
@pytest.fixture
def game(tmp_path):
    path = tmp_path / "circle.trk"
    save_track(circuit(), path)
    g = HeadlessGame(path, mode=Mode.EDITOR)
    g.frames(2)
    return g


def screen(game, i: int) -> tuple[float, float]:
    px, _ = game.res.view.camera.project(game.res.tool.points_array()[i : i + 1])
    return float(px[0, 0]), float(px[0, 1])


def click(game, pos, shift=False, ctrl=False) -> None:
    game.frame(PointerDown(1, pos, shift=shift, ctrl=ctrl))
    game.frame(PointerUp(1, pos))


def marked() -> set[int]:
    return {esper.component_for_entity(e, ControlPoint).index
            for e, _ in esper.get_component(Selected)}  # fmt: skip


def test_shift_click_adds_and_removes_points_and_each_is_highlighted(game):
    tool = game.res.tool
    click(game, screen(game, 0))
    click(game, screen(game, 3), shift=True)
    click(game, screen(game, 6), shift=True)
    assert tool.selection == {0, 3, 6} and tool.selected == 6
    assert marked() == {0, 3, 6}
    assert game.res.hud.hud.status.startswith("3 points selected")
    click(game, screen(game, 3), shift=True)
    assert tool.selection == {0, 6} and marked() == {0, 6}
    assert game.document.track == circuit()  # selecting edits nothing


def test_box_select_chooses_the_points_inside_and_draws_the_box_while_dragging(game):
    tool, cam = game.res.tool, game.res.view.camera
    w, h = game.res.view.size
    a, b = (0.0, 0.0), (w / 2, h)  # the left half of the window
    game.frame(PointerDown(1, a, ctrl=True))
    game.frame(PointerMove(b, (b[0] - a[0], b[1] - a[1]), (True, False, False)))
    assert len(esper.get_component(SelectionBox)) == 1
    game.frame(PointerUp(1, b))
    expected = points_in_box(cam, tool.points_array(), a, b)
    assert 0 < len(expected) < len(game.document.track.points)
    assert tool.selection == expected and marked() == expected
    assert not esper.get_component(SelectionBox)
    # Ctrl+Shift+drag round the right half adds it
    game.frame(PointerDown(1, (w / 2, 0.0), shift=True, ctrl=True))
    game.frame(PointerMove((w, h), (w / 2, h), (True, False, False)))
    game.frame(PointerUp(1, (w, h)))
    right = points_in_box(cam, tool.points_array(), (w / 2, 0.0), (w, h))
    assert right and tool.selection == expected | right
    assert game.document.track == circuit()


def test_a_click_on_empty_space_and_esc_drop_all_but_the_primary(game):
    tool = game.res.tool
    click(game, screen(game, 0))
    click(game, screen(game, 3), shift=True)
    game.key("escape")
    assert tool.selection == {3} and not game.res.ui.paused  # no menu yet
    click(game, screen(game, 0), shift=True)
    w, h = game.res.view.size
    empty = next((x, y) for x in range(10, w, 37) for y in range(10, h, 37)
                 if np.min(np.hypot(*(game.res.view.camera.project(tool.points_array())[0]
                                      - (x, y)).T)) > 60)  # fmt: skip
    click(game, empty)
    assert tool.selection == {0} and tool.selected == 0 and marked() == {0}
    game.key("escape")
    assert game.res.ui.paused  # one point selected: now Esc opens the menu


def test_dragging_a_selected_point_moves_the_whole_selection_in_one_undo_step(game):
    track = game.document.track
    click(game, screen(game, 0))
    click(game, screen(game, 1), shift=True)
    click(game, screen(game, 11), shift=True)
    before = track.copy()
    start = screen(game, 0)
    game.frame(PointerDown(1, start))
    for step in range(1, 6):
        game.frame(PointerMove((start[0] + 8 * step, start[1]), (8, 0), (True, False, False)))
    game.frame(PointerUp(1, (start[0] + 40, start[1])))
    moved = positions(track, {0, 1, 11}) - positions(before, {0, 1, 11})
    assert np.linalg.norm(moved[0]) > 1.0
    assert np.allclose(moved, moved[0])  # the same offset for all three
    validate(track)
    game.key("z", ctrl=True)
    assert track == before


def test_a_tap_of_comma_rotates_the_selection_one_step_and_a_hold_is_one_undo_step(game):
    tool, track, res = game.res.tool, game.document.track, game.res
    tool.selection = set(range(len(track.points)))
    before = track.copy()
    game.key(",")
    d0 = np.subtract(before.points[3].pos, before.points[0].pos)
    d1 = np.subtract(track.points[3].pos, track.points[0].pos)
    turned = math.degrees(math.atan2(-d1[2], d1[0]) - math.atan2(-d0[2], d0[0]))
    assert turned == pytest.approx(5.0)
    game.key("z", ctrl=True)
    assert track == before
    res.input.held.add(".")  # held for a second: repeats, then one undo undoes it all
    game.frame(Key("."))
    game.frames(60)
    res.input.held.discard(".")
    game.frames(2)
    d2 = np.subtract(track.points[3].pos, track.points[0].pos)
    assert math.degrees(math.atan2(-d0[2], d0[0]) - math.atan2(-d2[2], d2[0])) > 20.0
    game.key("z", ctrl=True)
    assert track == before


# --- copy, paste, duplicate -----------------------------------------------------------------
def stadium() -> Track:
    """A closed circuit: two 100 m straights joined by half circles of radius 50 (two cubics
    each), points in driving order."""
    r, arm = 50.0, 4 / 3 * math.tan(math.pi / 8) * 50.0
    pts = [(0, 0, 0), (100, 0, 0)]  # straight, then the far turn round +x
    pts += [(100 + arm, 0, 0), (150, 0, -r + arm), (150, 0, -r), (150, 0, -r - arm),
            (100 + arm, 0, -2 * r), (100, 0, -2 * r), (0, 0, -2 * r)]  # fmt: skip
    pts += [(-arm, 0, -2 * r), (-50, 0, -r - arm), (-50, 0, -r), (-50, 0, -r + arm), (-arm, 0, 0)]
    segs = [[0, 1], [1, 2, 3, 4], [4, 5, 6, 7], [7, 8], [8, 9, 10, 11], [11, 12, 13, 0]]
    track = Track([TrackPoint(tuple(map(float, p))) for p in pts], segs, True, "Stadium")
    track.checkpoints = [7]
    validate(track)
    return track


def heading(track: Track, a: int, b: int) -> float:
    """Degrees from +x, counter-clockwise seen from above (-z is 90: a left turn from +x)."""
    d = np.subtract(track.points[b].pos, track.points[a].pos)
    return math.degrees(math.atan2(-d[2], d[0])) % 360.0


def test_duplicate_repeats_the_run_at_its_end_and_the_rest_of_the_track_follows():
    track = sprint()  # straight, bend left by 90°, straight
    doc, before = document(track), track.copy()
    assert doc.apply(DuplicateRun(track, set(track.segments[1])))
    assert len(track.segments) == 4
    first, second = track.segments[1], track.segments[2]
    shape = lambda seg: np.linalg.norm(np.diff(positions_in(track, seg), axis=0), axis=1)  # noqa: E731
    assert np.allclose(shape(first), shape(second))  # the same bend again
    # two left bends of 90°: the last straight now heads back along -x, as long as before
    last = track.segments[-1]
    assert heading(track, *last) == pytest.approx(180.0)
    assert np.linalg.norm(np.subtract(track.points[last[1]].pos, track.points[last[0]].pos)) \
        == pytest.approx(40.0)  # fmt: skip
    validate(track)
    doc.undo()
    assert track == before


def positions_in(track: Track, seg) -> np.ndarray:
    return np.array([track.points[i].pos for i in seg])


def test_paste_turns_the_run_to_leave_the_joint_in_the_tracks_direction():
    track = sprint()
    doc, before = document(track), track.copy()
    run = copy_run(track, set(track.segments[1]))  # the left bend, entered heading +x
    assert doc.apply(PasteRun(run, track.segments[-1][-1]))  # at the end: heading -z
    pasted = track.segments[-1]
    assert heading(track, pasted[0], pasted[1]) == pytest.approx(90.0)
    assert heading(track, pasted[-2], pasted[-1]) == pytest.approx(180.0)  # and bent left
    doc.undo()
    assert track == before


def test_duplicating_a_straight_of_a_circuit_keeps_it_closed_with_the_start_where_it_was():
    track = stadium()
    doc, before = document(track), track.copy()
    assert doc.apply(DuplicateRun(track, {0, 1}))
    validate(track)
    assert track.closed and track.points[0].pos == before.points[0].pos
    assert track.segments[0] == [0, 1] and track.segments[-1][-1] == 0
    assert len(track.segments) == 7
    assert track.checkpoints and doc.geometry.centerline().length > \
        document(before).geometry.centerline().length + 50.0  # fmt: skip
    doc.undo()
    assert track == before


@pytest.mark.parametrize("chosen, message", [
    ({2, 3}, "select every point"),  # no whole segment
    ({0, 1, 7, 8}, "follow one another"),  # two straights apart
])  # fmt: skip
def test_copying_what_is_not_one_run_of_segments_says_why(chosen, message):
    with pytest.raises(EditRefused, match=message):
        copy_run(stadium(), chosen)


def test_paste_is_refused_off_a_joint_and_a_run_round_a_circuits_start_pastes():
    track = stadium()
    before = track.copy()
    run = copy_run(track, {11, 12, 13, 0, 1})  # the turn into the start and the straight out
    assert len(run.segments) == 2
    with pytest.raises(EditRefused, match="not a joint"):
        CommandStack().push(PasteRun(run, 2), track)
    assert track == before
    doc = document(track)
    assert doc.apply(PasteRun(run, 1))  # after the first straight: a quarter turn, then straight
    validate(track)
    assert len(track.segments) == 8 and track.points[0].pos == before.points[0].pos


def test_ctrl_c_and_ctrl_v_through_the_tool_paste_and_select_the_pasted_run(tmp_path):
    path = tmp_path / "bend.trk"
    save_track(sprint(), path)
    game = HeadlessGame(path, mode=Mode.EDITOR)
    game.frames(2)
    tool, track = game.res.tool, game.document.track
    before = track.copy()
    game.key("v", ctrl=True)
    assert "nothing copied" in game.document.status.text
    tool.selection = set(track.segments[1])
    game.key("c", ctrl=True)
    assert "copied 1 segment" in game.document.status.text
    tool.selection = {6}
    game.key("v", ctrl=True)
    assert len(track.segments) == 4 and tool.selected == track.segments[-1][-1]
    assert tool.selection == set(track.segments[-1]) and marked() == tool.selection
    game.key("d", ctrl=True)  # the pasted bend again: a U-turn now
    assert len(track.segments) == 5
    assert track.points[0].roll == before.points[0].roll  # Ctrl+D did not roll the point
    game.key("z", ctrl=True)
    game.key("z", ctrl=True)
    assert track == before


@settings(max_examples=examples(8, 60), deadline=None)
@given(st.sampled_from([sprint, stadium]), st.data())
def test_random_pastes_give_valid_tracks_or_clean_refusals_and_undo_exactly(make, data):
    track = make()
    doc, before = document(track), track.copy()
    n = len(track.segments)
    first = data.draw(st.integers(0, n - 1))
    count = data.draw(st.integers(1, n if track.closed else n - first))
    ks = [(first + m) % n for m in range(count)]
    run = copy_run(track, {i for k in ks for i in track.segments[k]})
    joints = sorted({s[0] for s in track.segments} | {s[-1] for s in track.segments})
    if doc.apply(PasteRun(run, data.draw(st.sampled_from(joints)))):
        validate(track)
        assert len(track.segments) == n + len(run.segments)  # (a straight between two
        # chosen segments has all its points chosen too: it comes along)
        doc.undo()
    else:
        assert doc.status.text and "\n" not in doc.status.text
    assert track == before


def test_a_duplicated_corkscrew_rolls_on_and_the_track_after_it_keeps_its_frames():
    pts = [(0, 0, 0), (40, 0, 0), (60, 0, 0), (80, 0, 0), (100, 0, 0), (140, 0, 0)]
    rolls = [0.0, 0.0, 120.0, 240.0, 360.0, 360.0]
    track = Track([TrackPoint(tuple(map(float, p)), r) for p, r in zip(pts, rolls, strict=True)],
                  [[0, 1], [1, 2, 3, 4], [4, 5]], False, "Corkscrew")  # fmt: skip
    validate(track)
    doc, before = document(track), track.copy()
    assert doc.apply(DuplicateRun(track, {1, 2, 3, 4}))
    assert [track.points[i].roll for i in track.segments[2]] == [360.0, 480.0, 600.0, 720.0]
    assert track.points[track.segments[-1][-1]].roll == 720.0  # two whole turns: upright again
    doc.undo()
    assert track == before
