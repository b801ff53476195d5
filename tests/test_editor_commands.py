"""The editor's editing core: G1 rules, commands, the undo stack, and random edit sequences."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from gforce.editor.commands import (
    AppendSegment,
    DeletePoint,
    EditRefused,
    InsertPoint,
    MovePoints,
    ReplaceTrack,
    SetRoll,
    SetWidth,
    ToggleCheckpoint,
    ToggleClosed,
    insert_after,
)
from gforce.editor.continuity import MIN_HANDLE, bend_deg
from gforce.editor.stack import CommandStack
from gforce.track.model import MAX_ORDER, Track, TrackPoint
from gforce.track.validate import validate
from tests.fuzz import examples
from tests.track_strategies import any_tracks


# --- helpers --------------------------------------------------------------------------------
def make(points, segments, closed=False, checkpoints=()) -> Track:
    track = Track([TrackPoint(tuple(map(float, p))) for p in points], segments, closed)
    track.checkpoints = list(checkpoints)
    validate(track)
    return track


def pos(track: Track, i: int) -> np.ndarray:
    return np.array(track.points[i].pos)


def bends(track: Track) -> list[float]:
    """Bend at every joint, read the way validate reads it."""
    segs = track.segments
    out = []
    for k in range(0 if track.closed else 1, len(segs)):
        before, after = segs[k - 1], segs[k]
        p = pos(track, after[0])
        a = next(pos(track, i) for i in reversed(before) if not np.array_equal(pos(track, i), p))
        b = next(pos(track, i) for i in after if not np.array_equal(pos(track, i), p))
        out.append(bend_deg(p - a, b - p))
    return out


def assert_smooth(track: Track) -> None:
    validate(track)
    assert max(bends(track), default=0.0) <= 0.5


def parallel(u: np.ndarray, v: np.ndarray) -> bool:
    return bend_deg(u, v) < 1e-6


def cubic_pair() -> Track:
    """Two cubics on the XZ plane meeting at point 3 heading +x."""
    pts = [(0, 0, 0), (10, 0, 0), (20, 0, 10), (30, 0, 10), (40, 0, 10), (50, 0, 0), (60, 0, 0)]
    return make(pts, [[0, 1, 2, 3], [3, 4, 5, 6]])


def cubic_straight_cubic() -> Track:
    pts = [(0, 0, 0), (10, 0, 0), (20, 0, 10), (30, 0, 10), (50, 0, 10), (60, 0, 10)]
    pts += [(70, 0, 0), (80, 0, 0)]
    return make(pts, [[0, 1, 2, 3], [3, 4], [4, 5, 6, 7]])


def two_straights_then_cubic() -> Track:
    pts = [(0, 0, 0), (20, 0, 0), (40, 0, 0), (50, 0, 0), (60, 0, 10), (70, 0, 10)]
    return make(pts, [[0, 1], [1, 2], [2, 3, 4, 5]], checkpoints=[1, 2])


def quadratic_chain() -> Track:
    pts = [(0, 0, 0), (10, 0, 0), (20, 0, 5), (30, 0, 10), (40, 0, 10), (50, 0, 10), (60, 0, 0)]
    return make(pts, [[0, 1, 2], [2, 3, 4], [4, 5, 6]])


def loop(segments=4, checkpoints=()) -> Track:
    """A closed circuit of cubics, radius 50, points in driving order."""
    pts, segs = [], []
    arm = 4 / 3 * math.tan(math.pi / (2 * segments)) * 50
    for k in range(segments):
        a = 2 * math.pi * k / segments
        c, s = math.cos(a), math.sin(a)
        b = 2 * math.pi * (k + 1) / segments
        cb, sb = math.cos(b), math.sin(b)
        pts += [(50 * c, 0, 50 * s), (50 * c - arm * s, 0, 50 * s + arm * c)]
        pts += [(50 * cb + arm * sb, 0, 50 * sb - arm * cb)]
        segs.append([3 * k, 3 * k + 1, 3 * k + 2, (3 * k + 3) % (3 * segments)])
    return make(pts, segs, closed=True, checkpoints=checkpoints)


def refused(cmd, track: Track) -> str:
    before = track.copy()
    stack = CommandStack()
    with pytest.raises(EditRefused) as err:
        stack.push(cmd, track)
    assert track == before
    assert len(stack) == 0
    message = str(err.value)
    assert message and "\n" not in message
    return message


# --- continuity rules -----------------------------------------------------------------------
def test_moving_a_handle_turns_the_opposite_handle_keeping_its_length():
    track = cubic_pair()
    before = track.copy()
    length = np.linalg.norm(pos(track, 4) - pos(track, 3))
    dirty = CommandStack().push(MovePoints(track, {2: (22, 3, 4)}), track)
    assert track.points[2].pos == (22.0, 3.0, 4.0)
    assert track.points[3].pos == before.points[3].pos  # the joint stays
    assert np.linalg.norm(pos(track, 4) - pos(track, 3)) == pytest.approx(length, abs=1e-12)
    assert parallel(pos(track, 3) - pos(track, 2), pos(track, 4) - pos(track, 3))
    for i in (0, 1, 5, 6):
        assert track.points[i].pos == before.points[i].pos
    assert dirty == {0, 1}
    assert_smooth(track)


def test_moving_a_joint_carries_its_handles():
    track = cubic_pair()
    before = track.copy()
    MovePoints(track, {3: (31, 2, 13)}).do(track)
    offset = pos(track, 3) - pos(before, 3)
    assert np.allclose(offset, (1, 2, 3))
    for i in (2, 4):
        assert np.allclose(pos(track, i) - pos(before, i), offset, atol=1e-12)
    for i in (0, 1, 5, 6):
        assert track.points[i].pos == before.points[i].pos
    assert_smooth(track)


def test_open_end_handle_has_no_opposite():
    track = cubic_pair()
    before = track.copy()
    MovePoints(track, {1: (5, 7, -3)}).do(track)
    changed = [i for i in range(7) if track.points[i].pos != before.points[i].pos]
    assert changed == [1]


def test_handle_against_a_straight_slides_along_its_line():
    track = cubic_straight_cubic()  # straight 3 -> 4 heading +x
    MovePoints(track, {5: (65, 4, 17)}).do(track)
    assert track.points[5].pos == (65.0, 0.0, 10.0)
    MovePoints(track, {5: (20, 0, 3)}).do(track)  # dragged behind the joint: stays in front
    assert np.allclose(pos(track, 5), (50 + MIN_HANDLE, 0, 10))
    assert track.points[4].pos == (50.0, 0.0, 10.0)
    assert_smooth(track)


def test_moving_a_straight_end_turns_the_handles_at_both_ends():
    track = cubic_straight_cubic()
    before = track.copy()
    MovePoints(track, {4: (50, 6, 20)}).do(track)
    direction = pos(track, 4) - pos(track, 3)
    for joint, handle in ((3, 2), (4, 5)):
        length = np.linalg.norm(pos(before, handle) - pos(before, joint))
        arm = pos(track, handle) - pos(track, joint)
        assert np.linalg.norm(arm) == pytest.approx(length)
        assert parallel(direction, -arm if handle == 2 else arm)
    assert track.points[3].pos == before.points[3].pos
    assert_smooth(track)


def test_joint_between_two_straights_stays_on_their_line():
    track = two_straights_then_cubic()
    MovePoints(track, {1: (25, 8, -5)}).do(track)
    assert track.points[1].pos == (25.0, 0.0, 0.0)
    assert_smooth(track)


def test_end_of_a_straight_against_a_straight_slides_along_the_line():
    track = two_straights_then_cubic()
    MovePoints(track, {0: (-10, 5, 5)}).do(track)
    assert track.points[0].pos == (-10.0, 0.0, 0.0)
    assert_smooth(track)


def test_middle_of_a_quadratic_turns_both_neighbours():
    track = quadratic_chain()
    before = track.copy()
    MovePoints(track, {3: (30, 4, 12)}).do(track)
    for joint, handle in ((2, 1), (4, 5)):
        length = np.linalg.norm(pos(before, handle) - pos(before, joint))
        assert np.linalg.norm(pos(track, handle) - pos(track, joint)) == pytest.approx(length)
    assert_smooth(track)


def test_closed_seam_is_a_joint():
    track = loop()
    before = track.copy()
    last_handle, first_handle = track.segments[-1][-2], track.segments[0][1]
    length = np.linalg.norm(pos(track, first_handle) - pos(track, 0))
    MovePoints(track, {last_handle: pos(track, last_handle) + (3, 5, -2)}).do(track)
    assert track.points[first_handle].pos != before.points[first_handle].pos
    assert np.linalg.norm(pos(track, first_handle) - pos(track, 0)) == pytest.approx(length)
    assert_smooth(track)


def straight_quadratic_straight() -> Track:
    """The quadratic's one handle has to sit where the two straights' lines cross."""
    pts = [(0, 0, 0), (10, 0, 0), (20, 0, 0), (20, 0, 10), (20, 0, 20)]
    return make(pts, [[0, 1], [1, 2, 3], [3, 4]])


def test_unsolvable_move_is_refused_with_the_track_unchanged():
    track = straight_quadratic_straight()
    assert "smooth" in refused(MovePoints(track, {3: (20, 5, 10)}), track)


def test_two_straights_in_a_row_must_be_collinear():
    track = straight_quadratic_straight()
    assert "smooth" in refused(DeletePoint(2), track)  # would leave [0,1] and [1,3] in a row


def test_move_out_of_limits_is_refused():
    track = cubic_pair()
    assert "pos" in refused(MovePoints(track, {6: (60, 2e5, 0)}), track)


# --- point value commands -------------------------------------------------------------------
def test_move_undo_restores_exactly_and_redo_replays():
    track = cubic_pair()
    original = track.copy()
    stack = CommandStack()
    stack.push(MovePoints(track, {2: (21.1, 0.3, 9.7)}), track)
    moved = track.copy()
    assert stack.undo(track) == {0, 1}
    assert track == original
    stack.redo(track)
    assert track == moved


def test_moves_with_a_merge_id_are_one_step():
    track = cubic_pair()
    original = track.copy()
    stack = CommandStack()
    for x in (21, 22, 23):
        stack.push(MovePoints(track, {2: (x, 1, 10)}, merge_id="drag"), track)
    assert len(stack) == 1 and stack.undo_text() == "Move point"
    stack.undo(track)
    assert track == original


def test_width_outside_limits_is_refused():
    track = cubic_pair()
    for bad in (0.5, 200.5, math.nan):
        assert "width" in refused(SetWidth(track, 3, bad), track)
    SetWidth(track, 3, 200).do(track)
    assert track.points[3].width == 200.0


def test_roll_key_held_is_one_step():
    track = cubic_pair()
    stack = CommandStack()
    for r in range(1, 6):
        stack.push(SetRoll(track, 3, float(r), merge_id=("roll", 3)), track)
    assert len(stack) == 1 and track.points[3].roll == 5.0
    assert stack.undo(track) == {0, 1}
    assert track.points[3].roll == 0.0
    assert "roll" in refused(SetRoll(track, 3, math.inf), track)


def test_bad_index_is_refused():
    track = cubic_pair()
    refused(MovePoints(track, {99: (0, 0, 0)}), track)
    refused(MovePoints(track, {2: (math.nan, 0, 0)}), track)
    refused(DeletePoint(-1), track)


# --- structural commands ----------------------------------------------------------------------
def test_insert_point_raises_the_order_and_renumbers():
    track = two_straights_then_cubic()  # checkpoints [1, 2]
    stack = CommandStack()
    cmd = InsertPoint(0)
    assert stack.push(cmd, track) == {0}  # only the segment it went into changes shape
    assert cmd.new_index == 1
    assert track.segments == [[0, 1, 2], [2, 3], [3, 4, 5, 6]]
    assert track.checkpoints == [2, 3]
    assert track.points[1].pos == (10.0, 0.0, 0.0)  # halfway: the joints stay smooth
    assert_smooth(track)


def test_insert_point_at_a_position_keeps_g1():
    track = cubic_pair()
    before = track.copy()
    InsertPoint(3, (35, 5, 15)).do(track)  # becomes the handle after joint 3
    assert track.segments == [[0, 1, 2, 3], [3, 4, 5, 6, 7]]
    assert track.points[4].pos == (35.0, 5.0, 15.0)
    assert track.points[2].pos != before.points[2].pos  # the opposite handle turned
    assert_smooth(track)


def test_insert_point_refused_at_the_highest_order():
    pts = [(float(i), 0.0, 0.0) for i in range(MAX_ORDER)]
    track = make(pts, [list(range(MAX_ORDER))])
    assert str(MAX_ORDER) in refused(InsertPoint(3), track)


def test_insert_after_the_end_appends_a_segment():
    track = cubic_pair()
    assert isinstance(insert_after(track, 6), AppendSegment)
    assert isinstance(insert_after(track, 3), InsertPoint)
    refused(InsertPoint(6), track)


def test_append_segment_leaves_along_the_tangent():
    track = cubic_pair()
    stack = CommandStack()
    cmd = AppendSegment((80, 7, 3))
    stack.push(cmd, track)
    assert track.segments[-1] == [6, 7] and cmd.new_index == 7
    assert track.points[7].pos == (80.0, 0.0, 0.0)  # projected onto the tangent line
    assert_smooth(track)
    stack.push(AppendSegment((100, 0, 30), order=4), track)
    assert track.segments[-1] == [7, 8, 9, 10]
    assert track.points[10].pos == (100.0, 0.0, 30.0)
    assert track.points[8].pos[1:] == (0.0, 0.0)  # first handle on the tangent line
    assert_smooth(track)
    stack.push(AppendSegment(order=3), track)
    assert len(track.segments[-1]) == 3
    assert_smooth(track)
    assert "closed" in refused(AppendSegment(), loop())


def test_delete_inner_point_lowers_the_order():
    track = cubic_pair()
    DeletePoint(4).do(track)  # the handle after joint 3: point 5 becomes the handle
    assert track.segments == [[0, 1, 2, 3], [3, 4, 5]]
    assert_smooth(track)


def test_delete_point_of_a_straight_removes_the_segment():
    track = two_straights_then_cubic()  # checkpoints [1, 2]
    DeletePoint(1).do(track)
    assert track.segments == [[0, 1], [1, 2, 3, 4]]
    assert track.checkpoints == [1]
    assert_smooth(track)
    track = cubic_straight_cubic()
    DeletePoint(4).do(track)
    assert track.segments == [[0, 1, 2, 3], [3, 4, 5, 6]]
    assert_smooth(track)


def test_delete_refuses_the_last_segment():
    track = make([(0, 0, 0), (10, 0, 0)], [[0, 1]])
    assert "last segment" in refused(DeletePoint(1), track)


def test_delete_joint_between_curves_joins_them():
    track = cubic_pair()
    DeletePoint(3).do(track)
    assert track.segments == [[0, 1, 2, 3, 4, 5]]
    assert_smooth(track)


def test_delete_open_end_point():
    track = cubic_pair()
    DeletePoint(6).do(track)
    assert track.segments == [[0, 1, 2, 3], [3, 4, 5]]
    DeletePoint(0).do(track)
    assert track.segments == [[0, 1, 2], [2, 3, 4]]
    assert_smooth(track)


def test_delete_start_of_a_loop_keeps_point_zero_the_start():
    track = loop(4, checkpoints=[3, 6, 9])
    original = track.copy()
    stack = CommandStack()
    stack.push(DeletePoint(0), track)
    assert track.segments[0][0] == 0 and track.segments[-1][-1] == 0
    assert len(track.segments) == 3 and len(track.segments[0]) == 6
    assert len(track.points) == 11
    # The new start was the last joint (9): its gate goes, the others keep their order.
    assert track.checkpoints == [5, 8]
    assert_smooth(track)
    stack.undo(track)
    assert track == original


def test_toggle_checkpoint_keeps_driving_order():
    track = loop(4, checkpoints=[9])
    stack = CommandStack()
    assert stack.push(ToggleCheckpoint(3), track) == set()
    assert track.checkpoints == [3, 9]
    assert stack.undo_text() == "Add checkpoint"
    stack.push(ToggleCheckpoint(9), track)
    assert track.checkpoints == [3]
    assert "start" in refused(ToggleCheckpoint(0), track)
    assert "joint" in refused(ToggleCheckpoint(4), track)
    assert "end" in refused(ToggleCheckpoint(6), cubic_pair())


def test_toggle_closed_closes_smoothly_and_opens_back():
    track = cubic_pair()
    original = track.copy()
    stack = CommandStack()
    stack.push(ToggleClosed(), track)
    assert track.closed and track.segments[-1] == [6, 7, 8, 0]
    assert stack.undo_text() == "Close loop"
    assert_smooth(track)
    closed = track.copy()
    stack.push(ToggleClosed(), track)
    assert track == original
    stack.undo(track)
    assert track == closed
    stack.undo(track)
    assert track == original


def test_open_a_loop_removes_the_closing_segment():
    track = loop(4, checkpoints=[3, 9])
    ToggleClosed().do(track)
    assert not track.closed and track.segments[-1][-1] == 9
    assert track.checkpoints == [3]  # a gate on the new end goes
    assert len(track.points) == 10
    assert_smooth(track)


def test_open_a_one_segment_loop_cuts_it():
    track = make(
        [(0, 0, 0), (10, 0, 0), (10, 0, 10), (-10, 0, 10), (-10, 0, 0)],
        [[0, 1, 2, 3, 4, 0]],
        closed=True,
    )
    original = track.copy()
    cmd = ToggleClosed()
    cmd.do(track)
    assert not track.closed and track.segments == [[0, 1, 2, 3, 4, 5]]
    assert track.points[5].pos == track.points[0].pos
    cmd.undo(track)
    assert track == original


def test_replace_track_swaps_and_undoes():
    track = cubic_pair()
    original = track.copy()
    other = loop()
    stack = CommandStack()
    assert stack.push(ReplaceTrack(other, "New track"), track) is None
    assert track == other
    assert stack.undo_text() == "New track"
    stack.undo(track)
    assert track == original
    stack.redo(track)
    assert track == other
    broken = cubic_pair()
    broken.points[1].width = 0.0
    assert "width" in refused(ReplaceTrack(broken), track)


# --- the stack --------------------------------------------------------------------------------
def drag(stack, track, x, merge_id="drag"):
    return stack.push(MovePoints(track, {2: (x, 0, 10)}, merge_id=merge_id), track)


def test_close_merge_and_ids_decide_merging():
    track = cubic_pair()
    stack = CommandStack()
    drag(stack, track, 21)
    drag(stack, track, 22)
    stack.close_merge()
    drag(stack, track, 23)
    drag(stack, track, 24, merge_id="other")
    drag(stack, track, 25, merge_id=None)
    drag(stack, track, 26, merge_id=None)
    assert len(stack) == 5


def test_no_merge_into_the_saved_state():
    track = cubic_pair()
    stack = CommandStack()
    drag(stack, track, 21)
    stack.set_clean()
    drag(stack, track, 22)
    assert len(stack) == 2 and not stack.is_clean()
    stack.undo(track)
    assert stack.is_clean()


def test_drag_back_to_the_start_is_no_step():
    track = cubic_pair()
    original = track.copy()
    stack = CommandStack()
    drag(stack, track, 25)
    drag(stack, track, 20)
    assert len(stack) == 0 and track == original
    stack.push(MovePoints(track, {2: (20, 0, 10)}), track)  # a click without a drag
    assert len(stack) == 0


def test_clean_index():
    track = cubic_pair()
    stack = CommandStack()
    assert stack.is_clean()
    drag(stack, track, 21, None)
    drag(stack, track, 22, None)
    stack.set_clean()
    drag(stack, track, 23, None)
    assert not stack.is_clean()
    stack.undo(track)
    assert stack.is_clean()
    stack.undo(track)
    assert not stack.is_clean()
    stack.redo(track)
    assert stack.is_clean()
    stack.undo(track)
    drag(stack, track, 30, None)  # the saved state was in the discarded redo steps
    assert stack.clean_index == -1
    while stack.can_undo():
        stack.undo(track)
        assert not stack.is_clean()


def test_macro_is_one_step():
    track = cubic_pair()
    original = track.copy()
    stack = CommandStack()
    stack.begin_macro("Insert point")
    stack.push(InsertPoint(2), track)
    stack.push(MovePoints(track, {3: (25, 2, 12)}, merge_id="drag"), track)
    stack.push(MovePoints(track, {3: (26, 2, 12)}, merge_id="drag"), track)
    assert not stack.can_undo() and not stack.is_clean()
    with pytest.raises(RuntimeError):
        stack.undo(track)
    stack.begin_macro("nested")
    stack.push(SetRoll(track, 3, 20.0), track)
    stack.end_macro()
    stack.end_macro()
    done = track.copy()
    assert len(stack) == 1 and stack.undo_text() == "Insert point"
    assert stack.undo(track) == {0, 1}  # the segments either side of the moved joint
    assert track == original
    assert stack.redo_text() == "Insert point"
    stack.redo(track)
    assert track == done


def test_empty_and_aborted_macros_add_nothing():
    track = cubic_pair()
    original = track.copy()
    stack = CommandStack()
    drag(stack, track, 21)
    stack.undo(track)
    stack.begin_macro("nothing")
    stack.end_macro()
    assert stack.can_redo()
    stack.begin_macro("half")
    stack.push(InsertPoint(0), track)
    with pytest.raises(EditRefused):
        stack.push(SetWidth(track, 0, -1.0), track)
    assert stack.abort_macro(track) == {0}
    assert track == original and len(stack) == 1 and stack.can_redo()


def test_undo_limit_drops_the_oldest():
    track = cubic_pair()
    stack = CommandStack(limit=3)
    drag(stack, track, 21, None)
    stack.set_clean()
    drag(stack, track, 22, None)
    drag(stack, track, 23, None)
    assert stack.clean_index == 1
    drag(stack, track, 24, None)
    assert len(stack) == 3 and stack.clean_index == 0
    drag(stack, track, 25, None)
    assert len(stack) == 3 and stack.clean_index == -1
    for _ in range(3):
        stack.undo(track)
    assert not stack.can_undo()
    assert track.points[2].pos == (22.0, 0.0, 10.0)
    stack.limit = 1
    assert len(stack) == 3 and stack.can_redo()


def test_refused_push_keeps_the_redo_steps():
    track = cubic_pair()
    stack = CommandStack()
    drag(stack, track, 21)
    stack.undo(track)
    with pytest.raises(EditRefused):
        stack.push(SetWidth(track, 0, 500.0), track)
    assert stack.can_redo() and stack.redo_text() == "Move point"


# --- property tests -------------------------------------------------------------------------
coord = st.floats(-1.0, 1.0, allow_nan=False)
lengths = st.floats(2.0, 40.0)


@st.composite
def directions(draw) -> np.ndarray:
    v = np.array(draw(st.tuples(coord, coord, coord)))
    n = np.linalg.norm(v)
    return v / n if n > 0.3 else np.array([1.0, 0.0, 0.0])


@st.composite
def tracks(draw) -> Track:
    """A chain of G1 segments of orders 2..6 from the origin; a loop closes with a cubic or
    higher whose handles lie on the two end tangents. Unlike the shared strategies these put
    straights and quadratics anywhere, loops included, and make tight, crooked shapes."""
    closed = draw(st.booleans())
    count = draw(st.integers(2 if closed else 1, 10))
    p = np.zeros(3)
    d = draw(directions())
    start_dir = d
    ctrl: list[np.ndarray] = [p]
    segments = []
    for k in range(count):
        closing = closed and k == count - 1
        order = draw(st.integers(4 if closing else 2, 6))
        first = len(ctrl) - 1
        if closing:
            pts = [p + d * draw(lengths)]
            pts += [pts[0] + draw(directions()) * draw(lengths) for _ in range(order - 4)]
            pts += [-start_dir * draw(lengths)]
        elif order == 2:
            pts = [p + d * draw(lengths)]
        else:
            pts = [p + d * draw(lengths)]
            pts += [pts[-1] + draw(directions()) * draw(lengths) for _ in range(order - 3)]
            d = draw(directions())
            pts.append(pts[-1] + d * draw(lengths))
        ctrl += pts
        segments.append(list(range(first, len(ctrl))))
        p = ctrl[-1]
    if closed:
        segments[-1].append(0)
    rolls = st.sampled_from([0.0, 15.0, -30.0, 360.0])
    points = [
        TrackPoint(tuple(float(c) for c in q), draw(rolls), draw(st.floats(4.0, 30.0)))
        for q in ctrl
    ]
    track = Track(points, segments, closed)
    inner = [s[-1] for s in segments[:-1]]
    track.checkpoints = [i for i in inner if draw(st.booleans())]
    validate(track)
    return track


@settings(max_examples=examples(30, 60), deadline=None)
@given(tracks())
def test_random_tracks_are_valid(track):
    assert_smooth(track)


def cubic_joints(track: Track) -> list[tuple[int, int, int]]:
    """(handle before, joint, handle after) of joints between two segments of order 4 or more,
    whose handles belong to no other joint."""
    segs, out = track.segments, []
    for k in range(0 if track.closed else 1, len(segs)):
        before, after = segs[k - 1], segs[k]
        if len(before) >= 4 and len(after) >= 4:
            out.append((before[-2], after[0], after[1]))
    return out


offsets = st.tuples(*[st.floats(-15.0, 15.0)] * 3)


@settings(max_examples=examples(30, 80), deadline=None)
@given(tracks(), st.data())
def test_handle_moves_turn_the_opposite_handle(track, data):
    joints = cubic_joints(track)
    if not joints:
        return
    a, j, b = data.draw(st.sampled_from(joints))
    moved, other = (a, b) if data.draw(st.booleans()) else (b, a)
    before = track.copy()
    target = pos(track, moved) + data.draw(offsets)
    MovePoints(track, {moved: target}).do(track)
    assert track.points[moved].pos == tuple(target)
    length = np.linalg.norm(pos(before, other) - pos(before, j))
    assert np.linalg.norm(pos(track, other) - pos(track, j)) == pytest.approx(length)
    changed = {i for i in range(len(track.points)) if track.points[i] != before.points[i]}
    assert changed <= {moved, other}
    assert_smooth(track)


@settings(max_examples=examples(30, 80), deadline=None)
@given(tracks(), st.data())
def test_joint_moves_carry_both_handles(track, data):
    joints = cubic_joints(track)
    if not joints:
        return
    a, j, b = data.draw(st.sampled_from(joints))
    before = track.copy()
    offset = np.array(data.draw(offsets))
    MovePoints(track, {j: pos(track, j) + offset}).do(track)
    for i in (a, j, b):
        assert np.allclose(pos(track, i) - pos(before, i), offset, atol=1e-9)
    changed = {i for i in range(len(track.points)) if track.points[i] != before.points[i]}
    assert changed <= {a, j, b}
    assert_smooth(track)


KINDS = [
    "move",
    "move",
    "drag",
    "roll",
    "width",
    "insert",
    "append",
    "delete",
    "checkpoint",
    "closed",
    "undo",
    "undo",
    "redo",
    "close_merge",
]


def random_command(data, track: Track):
    kind = data.draw(st.sampled_from(KINDS))
    index = data.draw(st.integers(0, len(track.points) - 1))
    offset = data.draw(st.tuples(*[st.floats(-15.0, 15.0)] * 3))
    if kind in ("move", "drag"):
        picked = data.draw(st.sets(st.integers(0, len(track.points) - 1), min_size=1, max_size=3))
        moves = {i: pos(track, i) + offset for i in picked | {index}}
        return kind, MovePoints(track, moves, merge_id="drag" if kind == "drag" else None)
    if kind == "roll":
        return kind, SetRoll(track, index, data.draw(st.floats(-720.0, 720.0)), merge_id="roll")
    if kind == "width":
        width = data.draw(st.one_of(st.floats(1.0, 200.0), st.floats(-10.0, 260.0)))
        return kind, SetWidth(track, index, width, merge_id="w")
    if kind == "insert":
        at = None if data.draw(st.booleans()) else pos(track, index) + offset
        return kind, insert_after(track, index, at)
    if kind == "append":
        order = data.draw(st.integers(2, 5))
        return kind, AppendSegment(pos(track, track.segments[-1][-1]) + offset, order)
    if kind == "delete":
        return kind, DeletePoint(index)
    if kind == "checkpoint":
        joint = data.draw(st.sampled_from(track.joints()))
        return kind, ToggleCheckpoint(joint if data.draw(st.booleans()) else index)
    if kind == "closed":
        return kind, ToggleClosed()
    return kind, None


@settings(max_examples=examples(30, 250), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(tracks(), any_tracks), st.data())
def test_random_edits_keep_the_track_valid_and_undo_exactly(track, data):
    original = track.copy()
    stack = CommandStack()
    states = [original]  # states[i]: the track at stack index i
    for _ in range(data.draw(st.integers(1, 25))):
        kind, cmd = random_command(data, track)
        if kind == "undo":
            stack.undo(track)
            assert track == states[stack.index]
        elif kind == "redo":
            stack.redo(track)
            assert track == states[stack.index]
        elif kind == "close_merge":
            stack.close_merge()
        else:
            before = track.copy()
            try:
                stack.push(cmd, track)
            except EditRefused:
                assert track == before
            else:
                # A no-op push keeps the redo steps; any other drops them.
                i = stack.index
                states[i:] = [track.copy()] + states[i + 1 : len(stack) + 1]
        assert_smooth(track)
        assert len(states) == len(stack) + 1
    final_index, final = stack.index, track.copy()
    while stack.can_undo():
        stack.undo(track)
    assert track == original
    while stack.can_redo():
        stack.redo(track)
    assert track == states[-1]
    while stack.index > final_index:
        stack.undo(track)
    assert track == final


@settings(max_examples=examples(40, 150), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(tracks(), any_tracks), st.data())
def test_the_quick_check_of_point_edits_agrees_with_validate(track, data):
    """check_points() (every drag frame) accepts exactly what validate() accepts."""
    from gforce.editor.commands import check_points
    from gforce.track.model import TrackError

    picked = data.draw(st.sets(st.integers(0, len(track.points) - 1), min_size=1, max_size=3))
    for i in picked:
        p = track.points[i]
        step = data.draw(st.sampled_from([0.0, 1e-9, 0.01, 3.0, 200000.0]))
        p.pos = tuple(float(c) + step * data.draw(st.sampled_from([-1.0, 1.0])) for c in p.pos)
        p.width = data.draw(st.sampled_from([p.width, 0.5, 1.0, 200.0, 201.0]))
    try:
        validate(track)
        valid = True
    except TrackError:
        valid = False
    try:
        check_points(track, picked)
        quick = True
    except EditRefused:
        quick = False
    event("valid" if valid else "invalid")
    assert quick == valid


@settings(max_examples=examples(20, 60), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(tracks(), any_tracks), st.data())
def test_rebuilding_what_commands_dirty_gives_the_full_build(track, data):
    """The dirty segments a command (or its undo) reports are all the geometry needs."""
    from gforce.track.build import TrackGeometry
    from gforce.track.model import TrackError

    try:
        geom = TrackGeometry(track)
    except TrackError:
        return
    stack = CommandStack()
    for _ in range(data.draw(st.integers(1, 8))):
        kind, cmd = random_command(data, track)
        try:
            if kind == "undo":
                dirty = stack.undo(track)
            elif kind == "redo":
                dirty = stack.redo(track)
            elif kind == "close_merge":
                stack.close_merge()
                continue
            else:
                dirty = stack.push(cmd, track)
        except EditRefused:
            continue
        try:
            full = TrackGeometry(track)
            geom.rebuild(dirty)
        except TrackError:
            return  # the generator refuses this track: the session takes the edit back
        event(f"compared after {kind}")
        a, b = geom.mesh(), full.mesh()
        for field in ("positions", "normals", "uv", "material", "indices"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), (kind, field)
