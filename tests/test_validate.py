"""validate(): every rule of the file format for a track in memory, one line naming the place."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gforce.track.model import MAX_POINTS, Track, TrackError, TrackPoint
from gforce.track.validate import clean_text, show, validate


def make(points, segments, closed=False, checkpoints=(), name="Test") -> Track:
    pts = [TrackPoint(tuple(float(c) for c in p)) for p in points]
    return Track(pts, [list(s) for s in segments], closed, name, list(checkpoints))


def oval() -> Track:
    """Closed: two cubic segments, G1 at the joint and across the seam, a gate at the joint."""
    pts = [(0, 0, 0), (20, 0, 0), (20, 0, 40), (0, 0, 40), (-20, 0, 40), (-20, 0, 0)]
    return make(pts, [[0, 1, 2, 3], [3, 4, 5, 0]], closed=True, checkpoints=[3])


def run() -> Track:
    """Open: a straight line, a cubic turn, a quadratic; gates at both inner joints."""
    pts = [(0, 0, 0), (10, 0, 0), (20, 0, 0), (30, 0, 10), (30, 0, 20), (30, 0, 30), (20, 0, 40)]
    return make(pts, [[0, 1], [1, 2, 3, 4], [4, 5, 6]], checkpoints=[1, 4])


def refused(track: Track) -> str:
    """The error message for an invalid track, checked to be a single line."""
    with pytest.raises(TrackError) as info:
        validate(track)
    msg = str(info.value)
    assert "\n" not in msg and len(msg.splitlines()) == 1, msg
    return msg


def test_valid_tracks_pass_without_warnings():
    assert validate(oval()) == []
    assert validate(run()) == []


def test_empty_name_is_a_warning():
    t = oval()
    t.name = "  "
    assert validate(t) == ["name: empty"]


# --- points -------------------------------------------------------------------------------
def test_points_empty():
    t = oval()
    t.points = []
    assert refused(t).startswith("points: empty")


def test_too_many_points():
    t = oval()
    t.points += [TrackPoint((0.0, 0.0, 0.0)) for _ in range(MAX_POINTS + 1 - len(t.points))]
    assert refused(t) == f"points: {MAX_POINTS + 1} points, at most {MAX_POINTS}"


def test_point_must_be_a_trackpoint():
    t = oval()
    t.points[2] = (20.0, 0.0, 40.0)
    assert refused(t).startswith("points[2]: must be a TrackPoint")


@pytest.mark.parametrize(
    "pos, expected",
    [
        ((1.0, 2.0), "points[1].pos: must be 3 numbers [x, y, z], got [1, 2]"),
        ("abc", 'points[1].pos: must be 3 numbers [x, y, z], got "abc"'),
        ((math.nan, 0.0, 0.0), "points[1].pos[0]: must be a finite number, got NaN"),
        ((0.0, math.inf, 0.0), "points[1].pos[1]: must be a finite number, got Infinity"),
        ((0.0, 0.0, "1"), 'points[1].pos[2]: must be a finite number, got "1"'),
        ((True, 0.0, 0.0), "points[1].pos[0]: must be a finite number, got true"),
        ((0.0, 0.0, 100_000.5), "points[1].pos[2]: must be between -100000 and 100000, got "),
        ((-(10**400), 0.0, 0.0), "points[1].pos[0]: must be between -100000 and 100000, got "),
    ],
)
def test_bad_positions(pos, expected):
    t = oval()
    t.points[1].pos = pos
    assert refused(t).startswith(expected)


def test_coordinates_at_the_limit_are_allowed():
    t = oval()
    for p in t.points:
        p.pos = (p.pos[0] + 99_980.0, p.pos[1] - 100_000.0, p.pos[2])
    assert validate(t) == []


def test_integer_list_and_array_positions_are_accepted():
    t = oval()
    t.points[1].pos = [20, 0, 0]
    t.points[2].pos = np.array([20.0, 0.0, 40.0])
    assert validate(t) == []


@pytest.mark.parametrize("roll", [0.0, 360.0, -720, 1e6, -1e6, -0.0, 5e-324])
def test_any_roll_within_a_million_degrees_is_allowed(roll):
    t = oval()
    t.points[4].roll = roll
    assert validate(t) == []


@pytest.mark.parametrize("roll, got", [(1e300, "1e+300"), (-1000000.5, "-1000000.5"),
                                       (10**7, "10000000")])  # fmt: skip
def test_absurd_roll_is_refused_with_its_range(roll, got):
    t = oval()
    t.points[4].roll = roll
    assert refused(t) == f"points[4].roll: must be between -1000000 and 1000000, got {got}"


@pytest.mark.parametrize("roll, got", [(math.nan, "NaN"), (-math.inf, "-Infinity"), ("0", '"0"')])
def test_bad_roll(roll, got):
    t = oval()
    t.points[4].roll = roll
    assert refused(t) == f"points[4].roll: must be a finite number (degrees), got {got}"


@pytest.mark.parametrize("width", [1.0, 1, 200.0, 12.5])
def test_width_in_range(width):
    t = oval()
    t.points[0].width = width
    assert validate(t) == []


@pytest.mark.parametrize(
    "width, got",
    [
        (-3.0, "-3"),
        (0.999, "0.999"),
        (200.001, "200.001"),
        (math.nan, "NaN"),
        (True, "true"),
        (None, "null"),
    ],
)
def test_bad_width(width, got):
    t = oval()
    t.points[0].width = width
    assert refused(t) == f"points[0].width: must be between 1 and 200, got {got}"


def test_spec_example_message():
    t = make([(i, 0, 0) for i in range(13)], [[i, i + 1] for i in range(12)])
    t.points[12].width = -3
    assert refused(t) == "points[12].width: must be between 1 and 200, got -3"


def test_point_extra_must_not_shadow_format_keys():
    t = oval()
    t.points[3].extra = {"roll": 5}
    assert refused(t) == 'points[3].extra: key "roll" is a key of the format itself'


# --- header -------------------------------------------------------------------------------
def test_name_and_closed_types():
    t = oval()
    t.name = None
    assert refused(t) == "name: must be a string, got null"
    t = oval()
    t.closed = 1
    assert refused(t) == "closed: must be true or false, got 1"
    t = oval()
    t.name = "bad \ud800"
    assert refused(t).startswith("name: contains an unpaired surrogate")


def test_track_extra_must_be_a_dict_of_new_keys():
    t = oval()
    t.extra = {"name": "x"}
    assert refused(t) == 'extra: key "name" is a key of the format itself'
    t.extra = {1: "x"}
    assert refused(t) == "extra: keys must be strings, got 1"


# --- segments -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "segments, expected",
    [
        ([], "segments: empty: a track needs at least one segment"),
        ("01", 'segments: must be a list of segments, got "01"'),
        ([[0, 1, 2, 3], (3, 4, 5, 0)], "segments[1]: must be a list of point indices, got [3,"),
        ([[0]], "segments[0]: has 1 point, a segment has 2 to 16"),
        ([[0, 1, 2, 3, 4, 5] * 3], "segments[0]: has 18 points, a segment has 2 to 16"),
        ([[0, 1, 2, 3], [3, 4.0, 5, 0]], "segments[1][1]: must be a point index (integer), got 4"),
        ([[0, True, 2, 3], [3, 4, 5, 0]], "segments[0][1]: must be a point index (integer), got t"),
        ([[0, 1, 2, 3], [3, 4, 5, 6]], "segments[1][3]: points[6] does not exist (the track has 6"),
        ([[-1, 1, 2, 3], [3, 4, 5, 0]], "segments[0][0]: points[-1] does not exist"),
        ([[0, 1]] * 7, "segments: 7 segments for only 6 points"),
    ],
)
def test_bad_segment_lists(segments, expected):
    t = oval()
    t.segments = segments
    assert refused(t).startswith(expected)


def test_a_16th_order_segment_is_allowed():
    t = make([(i, 0, 0) for i in range(16)], [list(range(16))])
    assert validate(t) == []


def test_consecutive_segments_share_the_joint():
    t = run()
    t.segments[2] = [3, 5, 6]
    assert refused(t) == (
        "segments[2]: must start on the end of segments[1] (points[4]), starts on points[3]"
    )


def test_closed_track_must_close():
    t = oval()
    t.segments[1] = [3, 4, 5]
    assert refused(t) == (
        "segments[1]: must end on the start of segments[0] (points[0]) to close the track, "
        "ends on points[5]"
    )


def test_unused_point():
    t = oval()
    t.points.append(TrackPoint((5.0, 5.0, 5.0)))
    assert refused(t) == "points[6]: not used by any segment"


def test_point_in_two_segments():
    t = run()
    t.segments[2] = [4, 2, 6]
    assert refused(t).startswith("points[2]: belongs to segments[1] and segments[2]")


def test_point_twice_in_one_segment():
    t = run()
    t.segments[1] = [1, 2, 2, 4]
    assert refused(t) == "segments[1]: uses points[2] twice"


def test_open_track_must_not_end_on_its_start():
    t = oval()
    t.closed = False
    t.checkpoints = []
    assert refused(t) == "segments[1]: ends on the start (points[0]) but the track is not closed"


def test_zero_length_segment():
    t = run()
    t.points[0].pos = t.points[1].pos
    assert refused(t) == "segments[0]: has zero length: all its points are at [10, 0, 0]"


def test_zero_length_cubic_with_its_handles():
    t = make([(5, 5, 5)] * 4 + [(9, 5, 5)], [[0, 1, 2, 3], [3, 4]])
    assert refused(t).startswith("segments[0]: has zero length")


def test_single_segment_closed_loop():
    pts = [(0, 0, 0), (10, 0, 0), (10, 0, 20), (-10, 0, 20), (-10, 0, 0)]
    t = make(pts, [[0, 1, 2, 3, 4, 0]], closed=True)
    assert validate(t) == []


# --- G1 continuity ------------------------------------------------------------------------
def test_g1_violation_message():
    t = run()
    t.points[5].pos = (31.0, 0.0, 30.0)
    bend = math.degrees(math.atan2(1, 10))
    assert refused(t) == (
        f"joint points[4] (segments[1]→segments[2]): not smooth, bends {bend:.1f}° (at most 0.5°)"
    )


def test_g1_across_the_seam_of_a_closed_track():
    t = oval()
    t.points[5].pos = (-20.0, 0.0, 1.0)
    assert refused(t).startswith("joint points[0] (segments[1]→segments[0]): not smooth, bends")


def test_open_track_has_no_seam():
    t = run()
    t.points[6].pos = (20.0, 5.0, 40.0)  # the free end can point anywhere
    assert validate(t) == []


def test_cusp_is_refused():
    t = run()
    t.points[2].pos = (5.0, 0.0, 0.0)  # handle behind the joint: the curve turns back
    t.points[3].pos = (5.0, 0.0, 10.0)
    assert "bends 180.0°" in refused(t)


@pytest.mark.parametrize("angle, ok", [(0.0, True), (0.4, True), (0.5, True), (0.6, False)])
def test_g1_tolerance(angle, ok):
    t = run()
    r = math.radians(angle)
    t.points[2].pos = (10.0 + 10.0 * math.cos(r), 10.0 * math.sin(r), 0.0)
    if ok:
        assert validate(t) == []
    else:
        assert "bends 0.600° (at most 0.5°)" in refused(t)


def test_handle_on_the_joint_uses_the_next_distinct_point():
    t = run()
    t.points[2].pos = (10.0, 0.0, 0.0)  # outgoing handle on joint 1
    t.points[3].pos = (30.0, 0.0, 0.0)  # next one keeps the direction +x; joint 4 still +z
    assert validate(t) == []


def test_incoming_handle_on_the_joint_uses_the_previous_distinct_point():
    t = run()
    t.points[3].pos = (30.0, 0.0, 20.0)  # on joint 4: the direction comes from points[2]
    bend = math.degrees(math.atan2(10, 20))
    assert f"joint points[4] (segments[1]→segments[2]): not smooth, bends {bend:.1f}°" in refused(t)


def test_two_straight_segments_must_be_collinear():
    t = make([(0, 0, 0), (10, 0, 0), (20, 0, 0)], [[0, 1], [1, 2]])
    assert validate(t) == []
    t.points[2].pos = (20.0, 0.0, 1.0)
    assert refused(t).startswith("joint points[1] (segments[0]→segments[1]): not smooth")


def test_tiny_distinct_handles_still_give_a_direction():
    t = run()
    t.points[2].pos = (10.0 + 1e-9, 0.0, 1e-9)  # a 45° direction, however short
    assert "bends 45.0°" in refused(t)


# --- checkpoints --------------------------------------------------------------------------
@pytest.mark.parametrize(
    "checkpoints, expected",
    [
        ((1, 4), "checkpoints: must be a list of point indices, got [1, 4]"),
        ([1, "4"], 'checkpoints[1]: must be a point index (integer), got "4"'),
        ([True], "checkpoints[0]: must be a point index (integer), got true"),
        ([1, 4.0], "checkpoints[1]: must be a point index (integer), got 4"),
        ([99], "checkpoints[0]: points[99] does not exist (the track has 7 points)"),
        ([0], "checkpoints[0]: points[0] is the start/finish line, not a checkpoint joint"),
        ([1, 6], "checkpoints[1]: points[6] is the end of the track, not a checkpoint joint"),
        ([1, 5], "checkpoints[1]: points[5] is not a joint"),
        ([1, 1], "checkpoints[1]: points[1] is listed twice"),
        ([4, 1], "checkpoints[1]: points[1] comes before points[4] (checkpoints[0]) in driving"),
    ],
)
def test_bad_checkpoints(checkpoints, expected):
    t = run()
    t.checkpoints = checkpoints
    assert refused(t).startswith(expected)


def test_checkpoints_in_order_and_none_are_fine():
    for cps in ([], [1], [4], [1, 4]):
        t = run()
        t.checkpoints = cps
        assert validate(t) == []


def test_closed_track_start_is_not_a_checkpoint():
    t = oval()
    t.checkpoints = [3, 0]
    assert refused(t).startswith("checkpoints[1]: points[0] is the start/finish line")


# --- speed and helpers --------------------------------------------------------------------
def test_ten_thousand_points_validate():
    n = MAX_POINTS  # how fast: benchmarks/bench_budget.py
    pts = [(float(i), 0.0, 0.0) for i in range(n)]
    segs = [[3 * k, 3 * k + 1, 3 * k + 2, 3 * k + 3] for k in range((n - 1) // 3)]
    t = make(pts, segs, checkpoints=[s[-1] for s in segs[:-1]])
    assert validate(t) == []


def test_show_and_clean_text_stay_on_one_line():
    assert clean_text("a\nb\u2028c") == "a\\nb\\u2028c"
    assert "\n" not in show("x\n" * 100)
    assert show(list(range(10))) == "a list of 10 items"
    assert show({"a": 1}) == "an object"
    assert show(10**100) == "a very large integer"
