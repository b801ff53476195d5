"""The geometry budget: small files that ask for too much road are refused in one line naming
the segment and the figure, before the heavy work; every sensible track fits.

The fuzz test at the end runs a few examples in the suite. For a long run:
    GFORCE_FUZZ=1 python -m pytest -n0 tests/test_budget.py -k fuzz
(GFORCE_FUZZ=N runs N hundred examples over the full range of lengths.)
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.cli import cmd_check
from gforce.gfx.car_model import LENGTH as CAR_LENGTH
from gforce.track import budget, build
from gforce.track.build import TrackGeometry
from gforce.track.design import from_parametric
from gforce.track.model import MAX_COORD, Track, TrackError, TrackPoint
from gforce.track.trackfile import dumps_track, load_track, loads_track
from tests.track_strategies import elevate

TRACKS = sorted((Path(__file__).resolve().parent.parent / "tracks").glob("*.trk"))
FUZZ = int(os.environ.get("GFORCE_FUZZ", "0") or 0)


def refusal(track: Track) -> str:
    with pytest.raises(TrackError) as info:
        TrackGeometry(track)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def straight(length: float, segments: int = 1, roll_end: float = 0.0) -> Track:
    """Straight segments along x (order 2), rolling from 0 to roll_end."""
    xs = np.linspace(0.0, length, segments + 1)
    rolls = np.linspace(0.0, roll_end, segments + 1)
    points = [TrackPoint((float(x), 0.0, 0.0), float(r), 12.0) for x, r in zip(xs, rolls,
                                                                               strict=True)]
    return Track(points, [[k, k + 1] for k in range(segments)], False, "straight")


def circle(radius: float, joints: int, roll: float = 0.0, width: float = 12.0) -> Track:
    def curve(u):
        a = 2 * np.pi * u
        return np.stack((radius * np.cos(a), 0.0 * a, radius * np.sin(a)), 1)

    return from_parametric(curve, joints, True, roll=roll, width=width, name="circle")


def test_a_199_byte_track_of_280_km_is_refused_before_sampling(monkeypatch):
    track = straight(280_000.0)
    monkeypatch.setattr(build, "plan_segment", lambda *a: pytest.fail("sampled"))
    assert refusal(track) == ("segments[0]: at least 280 km long; a segment may be at most "
                              "10 km (split it)")  # fmt: skip


def test_many_long_segments_are_refused_where_the_track_passes_100_km(monkeypatch):
    track = straight(110_000.0, segments=11)  # 10 km each: every segment fits, the track not
    monkeypatch.setattr(build, "plan_segment", lambda *a: pytest.fail("sampled"))
    assert refusal(track) == ("segments[10]: the track is at least 110 km long up to here; "
                              "a track may be at most 100 km")  # fmt: skip


def test_a_segment_whose_handles_make_it_long_is_refused_by_its_measured_length():
    """The chord is short, the curve is not: measured by the sampler's cheap pass."""
    ctrl = np.array([[0, 0, 0], [40_000, 0, 0], [40_000, 0, 100], [0, 0, 100.0]])
    points = [TrackPoint(tuple(map(float, p))) for p in ctrl]
    msg = refusal(Track(points, [[0, 1, 2, 3]], False, "hook"))
    assert msg.startswith("segments[0]: ") and "km long; a segment may be at most 10 km" in msg


def test_too_many_samples_are_refused_before_any_is_evaluated(monkeypatch):
    """Fast roll on a long straight needs many samples a metre."""
    track = straight(60_000.0, segments=60, roll_end=900_000.0)
    monkeypatch.setattr(build, "evaluate_plan", lambda *a: pytest.fail("evaluated"))
    msg = refusal(track)
    assert msg.startswith("segments[") and "samples up to here" in msg
    assert f"at most {budget.MAX_SAMPLES:,}" in msg


def test_a_track_shorter_than_a_car_is_refused():
    assert CAR_LENGTH <= budget.MIN_LENGTH  # the limit is one car of the game
    assert refusal(straight(3.0)) == ("track: 3.00 m long; a track must be at least 4.5 m, "
                                      "one car length")  # fmt: skip
    assert TrackGeometry(straight(5.0)).length == pytest.approx(5.0)


def test_roll_beyond_a_million_degrees_is_refused_by_the_build_too():
    track = straight(100.0)
    track.points[1].roll = 1e300
    assert refusal(track) == "points[1].roll: must be between -1000000 and 1000000, got 1e+300"


@pytest.mark.parametrize("radius", [30.0, 80.0])
def test_a_100_km_circuit_winding_all_the_way_fits(radius):
    """A circuit of over 90 km that winds all the way, left and right, in turns of `radius`
    banked up to 20°: measured by the budget's own passes (bench_budget.py builds one)."""
    big = 14_500.0
    waves = int(2 * big / radius)  # a wobble of slope 1/2 whose tightest radius is `radius`
    amplitude = 0.5 * big / waves

    def curve(u):
        a = 2 * np.pi * u
        r = big + amplitude * np.sin(waves * a)
        return np.stack((r * np.cos(a), 0 * a, r * np.sin(a)), 1)

    track = from_parametric(curve, 3 * waves, True, width=12.0,
                            roll=lambda u: 20 * np.sin(waves * 2 * np.pi * u))  # fmt: skip
    length, samples = build.measure(track)
    assert 90_000 < length <= budget.MAX_LENGTH and samples <= budget.MAX_SAMPLES


def test_measure_agrees_with_the_build():
    track = circle(400.0, 8, roll=10.0)
    geom = TrackGeometry(track)
    assert build.measure(track) == (geom.length, sum(g.intervals for g in geom.segments))


@pytest.mark.parametrize("path", TRACKS, ids=[p.name for p in TRACKS])
def test_every_shipped_track_is_far_inside_the_budget(path):
    geom = TrackGeometry(load_track(path))
    samples = sum(g.intervals for g in geom.segments)
    assert samples < budget.MAX_SAMPLES / 20 and geom.length < budget.MAX_LENGTH / 20


def test_out_of_memory_is_one_line(monkeypatch, tmp_path, capsys):
    def no_memory(*args):
        raise MemoryError

    monkeypatch.setattr(build, "sweep", no_memory)
    track = circle(100.0, 6)
    assert refusal(track) == "track: too big to build: out of memory"
    path = tmp_path / "c.trk"
    path.write_text(dumps_track(track), encoding="utf-8")
    assert cmd_check([str(path)]) == 1
    assert capsys.readouterr().err == f"{path}: track: too big to build: out of memory\n"


def test_out_of_memory_while_loading_is_one_line(monkeypatch):
    from gforce.track import trackfile

    def no_memory(*args):
        raise MemoryError

    monkeypatch.setattr(trackfile, "_build", no_memory)
    with pytest.raises(TrackError, match=r"^big\.trk: too big to load: out of memory$"):
        loads_track(dumps_track(circle(100.0, 6)), "big.trk")


# --- fuzzing the loader through the budget ---------------------------------------------------
@st.composite
def helices(draw):
    """Valid by construction: a helix (or a flat circle, or nearly a straight line) anywhere
    inside the coordinate limits, any size, any number of turns, rolling fast or not, cut
    into joints and re-expressed with random orders."""
    longest = 400_000.0 if FUZZ else 4_000.0  # metres of helix
    radius = draw(st.floats(5.0, 20_000.0))
    turns = draw(st.floats(0.05, 60.0))
    climb = draw(st.floats(0.0, 60.0))  # metres per turn
    while 2 * np.pi * radius * turns > longest:
        turns /= 2
    joints = draw(st.integers(2, 400 if FUZZ else 30))
    roll_turns = draw(st.floats(0.0, 2_000.0))  # full rolls over the whole track
    width = draw(st.floats(1.0, 200.0))
    reach = MAX_COORD - radius - 200.0 - climb * turns
    centre = [draw(st.floats(-reach, reach)) if reach > 0 else 0.0 for _ in range(3)]
    order = draw(st.integers(4, 16))

    def curve(u):
        a = 2 * np.pi * turns * u
        return np.stack((centre[0] + radius * np.cos(a), centre[1] + climb * turns * u,
                         centre[2] + radius * np.sin(a)), 1)  # fmt: skip

    base = from_parametric(curve, joints, False, roll=lambda u: 360.0 * roll_turns * u,
                           width=width, name="helix")  # fmt: skip
    if order == 4:
        return base
    points, segments = [], []
    for k in range(len(base.segments)):
        ctrl = elevate(base.segment_controls(k), order)
        start = 0 if k == 0 else 1
        seg = [] if k == 0 else [segments[-1][-1]]
        for row in ctrl[start:]:
            points.append(TrackPoint(tuple(float(v) for v in row[:3]), float(row[3]),
                                     float(np.clip(row[4], 1.0, 200.0))))  # fmt: skip
            seg.append(len(points) - 1)
        segments.append(seg)
    return Track(points, segments, False, "helix")


@settings(max_examples=100 * FUZZ if FUZZ else 6, deadline=None,
          suppress_health_check=list(HealthCheck))  # fmt: skip
@given(helices())
def test_fuzz_any_valid_file_builds_within_the_budget_or_is_refused_in_one_line(track):
    text = dumps_track(track)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy RuntimeWarning would fail here
        try:
            loaded, _ = loads_track(text, "fuzz.trk")
            geom = TrackGeometry(loaded)
        except TrackError as err:
            assert "\n" not in str(err)
            return
    assert budget.MIN_LENGTH <= geom.length <= budget.MAX_LENGTH
    assert sum(g.intervals for g in geom.segments) <= budget.MAX_SAMPLES
    assert len(geom.mesh().indices) <= budget.MAX_TRIANGLES + 24  # + the two end caps
