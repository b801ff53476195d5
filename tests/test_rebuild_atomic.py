"""A refused rebuild leaves the geometry exactly as it was: the same segment objects, the same
arrays, the same centre line, mesh, chunks and length, equal to a fresh build of the track."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.track.build import TrackGeometry
from gforce.track.model import TrackError
from gforce.track.trackfile import load_track
from tests.fuzz import examples

TRACKS = sorted((Path(__file__).resolve().parent.parent / "tracks").glob("*.trk"))
SEGMENT_ARRAYS = ("right", "up", "base_sign", "rings")
SAMPLE_ARRAYS = ("t", "position", "tangent", "roll", "width", "s")


def snapshot(geom: TrackGeometry) -> dict:
    """Copies of everything the geometry shows, and the identity of its segment objects."""
    cl = geom.centerline()
    mesh = geom.mesh()
    return {
        "objects": list(geom.segments),
        "segments": [
            {name: getattr(g, name).copy() for name in SEGMENT_ARRAYS}
            | {name: getattr(g.samples, name).copy() for name in SAMPLE_ARRAYS}
            | {"s_start": g.s_start, "positions": g.mesh.positions.copy()}
            for g in geom.segments
        ],
        "centerline": {k: np.copy(v) for k, v in vars(cl).items()},
        "mesh": {k: v.copy() for k, v in vars(mesh).items()},
        "chunks": [(c.segment, c.center.copy(), c.radius, c.s0, c.s1) for c in geom.chunks()],
        "length": geom.length,
    }


def assert_same(geom: TrackGeometry, snap: dict, objects: bool = True) -> None:
    if objects:
        assert all(a is b for a, b in zip(geom.segments, snap["objects"], strict=True))
    for g, want in zip(geom.segments, snap["segments"], strict=True):
        for name in SEGMENT_ARRAYS:
            assert np.array_equal(getattr(g, name), want[name]), name
        for name in SAMPLE_ARRAYS:
            assert np.array_equal(getattr(g.samples, name), want[name]), name
        assert g.s_start == want["s_start"]
        assert np.array_equal(g.mesh.positions, want["positions"])
    cl = geom.centerline()
    for k, v in snap["centerline"].items():
        assert np.array_equal(getattr(cl, k), v), k
    mesh = geom.mesh()
    for k, v in snap["mesh"].items():
        assert np.array_equal(getattr(mesh, k), v), k
    chunks = [(c.segment, c.center, c.radius, c.s0, c.s1) for c in geom.chunks()]
    assert len(chunks) == len(snap["chunks"])
    for got, want in zip(chunks, snap["chunks"], strict=True):
        assert got[0] == want[0] and np.array_equal(got[1], want[1]) and got[2:] == want[2:]
    assert geom.length == snap["length"]


@pytest.fixture(scope="module")
def shipped():
    return {p.name: load_track(p) for p in TRACKS}


far_move = st.tuples(
    st.floats(0.0, 1.0),  # which point, as a share of the point list
    st.tuples(*[st.floats(-1.0, 1.0)] * 3),  # direction
    st.floats(30.0, 600.0),  # metres
)


@pytest.mark.parametrize("name", [p.name for p in TRACKS])
@settings(max_examples=examples(3, 12), deadline=None, suppress_health_check=list(HealthCheck))
@given(moves=st.lists(far_move, min_size=1, max_size=4))
def test_refused_far_moves_leave_the_geometry_as_it_was(shipped, name, moves):
    track = shipped[name].copy()
    geom = TrackGeometry(track)
    for share, direction, distance in moves:
        i = min(int(share * len(track.points)), len(track.points) - 1)
        d = np.array(direction)
        d = d / max(np.linalg.norm(d), 1e-9) * distance
        old = track.points[i].pos
        track.points[i].pos = tuple(float(v) for v in np.array(old) + d)
        snap = snapshot(geom)
        try:
            geom.rebuild(set(track.segments_of_point(i)))
        except TrackError as err:
            assert "\n" not in str(err)
            track.points[i].pos = old
            assert_same(geom, snap)
            assert_same(TrackGeometry(track), snap, objects=False)
            geom.centerline()  # still usable: no segment without frames


def test_a_circuit_that_comes_back_upside_down_is_refused_and_nothing_changes(shipped):
    """The case of the bug report: a far move on the loop flips the frame solver's answer."""
    track = shipped["loop.trk"].copy()
    geom = TrackGeometry(track)
    refused = 0
    rng = np.random.default_rng(7)
    for _ in range(40):
        i = int(rng.integers(len(track.points)))
        old = track.points[i].pos
        track.points[i].pos = tuple(float(v) for v in np.array(old) + rng.normal(0, 150, 3))
        snap = snapshot(geom)
        try:
            geom.rebuild(set(track.segments_of_point(i)))
        except TrackError:
            refused += 1
            track.points[i].pos = old
            assert_same(geom, snap)
        else:
            track.points[i].pos = old
            geom.rebuild(set(track.segments_of_point(i)))
    assert refused >= 10


def test_a_refused_structural_rebuild_keeps_every_segment(shipped):
    track = shipped["default.trk"].copy()
    geom = TrackGeometry(track)
    snap = snapshot(geom)
    before = track.copy()
    last = track.segments[-1]
    track.points[last[1]].pos = (1e5, 0.0, 1e5)  # the closing segment now runs 100 km away
    with pytest.raises(TrackError, match=r"^segments\[\d+\]: .* km"):
        geom.rebuild(None)
    track.points[last[1]] = before.points[last[1]]
    assert_same(geom, snap)
