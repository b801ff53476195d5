"""The track generator: Bezier evaluation, sampling, frames, sweep, chunks, local rebuilds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.track import bezier
from gforce.track.build import TrackGeometry
from gforce.track.design import from_hermite, from_parametric
from gforce.track.model import Track, TrackError, TrackPoint
from gforce.track.sampling import sample_segment
from gforce.track.sweep import RING
from gforce.track.verify import check_folds, check_level, check_smooth, check_solid, check_track
from tests.track_strategies import any_tracks, closed_tracks, loop_tracks, open_tracks

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))


def de_casteljau(ctrl: np.ndarray, t: float) -> np.ndarray:
    pts = ctrl.copy()
    while len(pts) > 1:
        pts = (1 - t) * pts[:-1] + t * pts[1:]
    return pts[0]


def straight(length=100.0, width=12.0, roll=0.0) -> Track:
    pts = [TrackPoint((0.0, 0.0, 0.0), roll, width), TrackPoint((length, 0.0, 0.0), roll, width)]
    return Track(pts, [[0, 1]], False, "straight")


def loop_track(r=20.0, shift=24.0, joints=6) -> Track:
    """Straight in, a loop shifted sideways, straight out (open)."""
    pos, tan = [[-60.0, 0.0, 0.0]], [[60.0, 0.0, 0.0]]
    for i in range(joints + 1):
        a = 2 * np.pi * i / joints
        pos.append([r * np.sin(a), r * (1 - np.cos(a)), shift * (a - np.sin(a)) / (2 * np.pi)])
        d = np.array([r * np.cos(a), r * np.sin(a), shift * (1 - np.cos(a)) / (2 * np.pi)])
        tan.append(d * 2 * np.pi / joints)
    pos.append([60.0, 0.0, shift])
    tan.append([60.0, 0.0, 0.0])
    n = len(pos)
    return from_hermite(pos, tan, [0.0] * n, [10.0] * n, False, "loop")


def spiral_track(turns=3) -> Track:
    def curve(u):
        a = 2 * np.pi * turns * u
        return np.stack((50 * np.cos(a), 12 * turns * u, 50 * np.sin(a)), 1)

    return from_parametric(curve, 4 * turns + 1, False, width=12.0)


# --- Bezier ----------------------------------------------------------------------------------
@given(st.integers(2, 16), st.integers(0, 2**31))
@settings(max_examples=40, deadline=None)
def test_bernstein_evaluation_matches_de_casteljau(order, seed):
    rng = np.random.default_rng(seed)
    ctrl = rng.uniform(-100, 100, (order, 5))
    t = rng.uniform(0, 1, 17)
    fast = bezier.evaluate(ctrl, t)
    slow = np.array([de_casteljau(ctrl, x) for x in t])
    assert np.allclose(fast, slow, atol=1e-8)


@given(st.integers(2, 16), st.integers(0, 2**31))
@settings(max_examples=40, deadline=None)
def test_derivative_matches_finite_difference(order, seed):
    rng = np.random.default_rng(seed)
    ctrl = rng.uniform(-10, 10, (order, 3))
    t = rng.uniform(0.01, 0.99, 9)
    h = 1e-6
    fd = (bezier.evaluate(ctrl, t + h) - bezier.evaluate(ctrl, t - h)) / (2 * h)
    assert np.allclose(bezier.derivative(ctrl, t), fd, atol=1e-4)


def test_curve_passes_exactly_through_its_end_points():
    ctrl = np.random.default_rng(1).uniform(-50, 50, (7, 5))
    ends = bezier.evaluate(ctrl, np.array([0.0, 1.0]))
    assert np.array_equal(ends[0], ctrl[0]) and np.array_equal(ends[1], ctrl[-1])


def test_handle_on_top_of_its_joint_gives_a_direction_not_nan():
    ctrl = np.array([[0, 0, 0, 0, 10], [0, 0, 0, 0, 10], [30, 0, 10, 0, 10], [60, 0, 0, 0, 10]],
                    dtype=float)  # fmt: skip
    sm = sample_segment(ctrl)
    assert np.isfinite(sm.tangent).all()
    expected = np.array([30.0, 0, 10]) / np.linalg.norm([30.0, 0, 10])
    assert np.allclose(sm.tangent[0], expected)


def test_zero_length_segment_is_a_clear_error():
    ctrl = np.zeros((4, 5))
    ctrl[:, 4] = 10
    with pytest.raises(TrackError, match="zero length"):
        sample_segment(ctrl, "segments[2]")


def test_cusp_is_a_clear_error():
    ctrl = np.array([[0, 0, 0, 0, 10], [50, 0, 0, 0, 10], [0, 0, 0, 0, 10]], dtype=float)
    with pytest.raises(TrackError, match="cusp"):
        sample_segment(ctrl)


# --- sampling --------------------------------------------------------------------------------
def test_spacing_is_at_most_two_metres_and_adapts():
    short = sample_segment(np.array([[0, 0, 0, 0, 10], [5, 0, 0, 0, 10]], dtype=float))
    long = sample_segment(np.array([[0, 0, 0, 0, 10], [500, 0, 0, 0, 10]], dtype=float))
    assert len(short.t) <= 5 < len(long.t)
    assert np.diff(long.s).max() <= 2.0
    flat = sample_segment(np.array([[0, 0, 0, 0, 10], [50, 0, 0, 0, 10], [100, 0, 0, 0, 10]],
                                   dtype=float))  # fmt: skip
    tight = sample_segment(np.array([[0, 0, 0, 0, 10], [10, 0, 0, 0, 10], [10, 0, 10, 0, 10]],
                                    dtype=float))  # fmt: skip
    assert len(tight.t) / tight.length > 1.5 * len(flat.t) / flat.length


# --- frames ----------------------------------------------------------------------------------
def test_flat_spiral_is_level_on_every_turn():
    cl = TrackGeometry(spiral_track()).centerline()
    assert np.abs(cl.right[:, 1]).max() < 1e-9
    assert cl.position[:, 1].max() > 30


def test_bank_equals_roll_on_a_slope():
    tr = straight(roll=20.0)
    tr.points[1].pos = (100.0, 30.0, 0.0)
    cl = TrackGeometry(tr).centerline()
    slope = np.arcsin(cl.tangent[:, 1])
    assert np.allclose(cl.right[:, 1], -np.sin(np.radians(20)) * np.cos(slope))
    assert check_level(cl) == []


def test_positive_roll_lowers_the_right_edge():
    cl = TrackGeometry(straight(roll=15.0)).centerline()
    assert (cl.right[:, 1] < 0).all()


def test_loop_is_upside_down_at_its_top_and_comes_out_upright():
    cl = TrackGeometry(loop_track()).centerline()
    top = int(np.argmax(cl.position[:, 1]))
    assert cl.up[top, 1] <= -0.99
    assert cl.up[0, 1] > 0.99 and cl.up[-1, 1] > 0.99
    assert check_smooth(cl) == []


def test_full_corkscrew_turns_the_road_once_around():
    tr = straight(length=120.0)
    tr.points[1].roll = 360.0
    cl = TrackGeometry(tr).centerline()
    assert cl.up[len(cl.s) // 2, 1] < -0.99  # half way round: upside down
    assert np.allclose(cl.up[-1], [0, 1, 0], atol=1e-9)
    assert check_smooth(cl) == []


def test_closed_circuit_is_seamless():
    def circle(u):
        a = 2 * np.pi * u
        return np.stack((100 * np.cos(a), 10 * np.sin(2 * a), 100 * np.sin(a)), 1)

    geom = TrackGeometry(from_parametric(circle, 5, True, roll=12.0))
    first, last = geom.segments[0], geom.segments[-1]
    assert np.array_equal(first.rings[0], last.rings[-1])
    assert check_solid(geom.mesh(), closed=True) == []


def test_frames_do_not_depend_on_edit_history():
    tr = loop_track()
    geom = TrackGeometry(tr)
    original = geom.centerline()
    p = tr.points[5]
    moved = (p.pos[0], p.pos[1] + 3.0, p.pos[2])  # 5 m would turn the frame too fast
    old = p.pos
    for pos in (moved, old):
        p.pos = pos
        geom.rebuild(set(tr.segments_of_point(5)))
    again = geom.centerline()
    assert np.array_equal(original.up, again.up) and np.array_equal(original.right, again.right)


# --- mesh and chunks -------------------------------------------------------------------------
def test_open_track_mesh_is_a_capped_solid():
    geom = TrackGeometry(loop_track())
    assert check_solid(geom.mesh(), closed=False) == []


def test_walls_keep_their_shape_when_the_width_changes():
    narrow, wide = TrackGeometry(straight(width=8.0)), TrackGeometry(straight(width=30.0))
    rn, rw = narrow.segments[0].rings[0], wide.segments[0].rings[0]
    # wall thickness and height: differences between wall corners are the same
    assert np.allclose(np.diff(rn[2:8], axis=0), np.diff(rw[2:8], axis=0))
    road_n = np.linalg.norm(rn[1] - rn[0])
    road_w = np.linalg.norm(rw[1] - rw[0])
    assert road_n == pytest.approx(8.0) and road_w == pytest.approx(30.0)


def test_texture_v_runs_with_arc_length_across_joints():
    geom = TrackGeometry(spiral_track())
    mesh = geom.mesh()
    for a, b in zip(geom.segments[:-1], geom.segments[1:], strict=True):
        assert a.s_start + a.samples.s[-1] == pytest.approx(b.s_start)
    assert mesh.uv[:, 1].max() == pytest.approx(geom.length, rel=1e-5)


def test_chunks_are_about_one_width_long_and_bound_their_vertices():
    geom = TrackGeometry(spiral_track())
    for g in geom.segments:
        tris = sum(c.tri_count for c in g.chunks)
        assert tris == (len(g.samples.t) - 1) * 16
        for c in g.chunks:
            verts = g.rings[c.first_ring : c.last_ring + 1].reshape(-1, 3)
            assert (np.linalg.norm(verts - c.center, axis=1) <= c.radius + 1e-9).all()
            assert 0.5 * 12 <= c.s1 - c.s0 <= 2.0 * 12
            assert len(c.a) == c.tri_count and np.allclose(np.linalg.norm(c.normal, axis=1), 1)
            tris = g.mesh.indices[c.tri_start : c.tri_start + c.tri_count]
            for corner, arr in zip(tris.T, (c.a, c.b, c.c), strict=True):
                assert np.allclose(g.mesh.positions[corner], arr, atol=1e-3)


def test_road_triangles_face_the_driving_side():
    geom = TrackGeometry(loop_track())
    for c in geom.chunks():
        road = c.kind == 0
        seg = geom.segments[c.segment]
        up = seg.up[c.first_ring : c.last_ring].mean(axis=0)
        assert (c.normal[road] @ up > 0.9).all()


# --- local edits -----------------------------------------------------------------------------
def test_moving_a_point_rebuilds_only_its_segments():
    def oval(u):
        a = 2 * np.pi * u
        return np.stack((200 * np.cos(a), 5 * np.sin(a), 120 * np.sin(a)), 1)

    tr = from_parametric(oval, 8, True, roll=10.0)
    geom = TrackGeometry(tr)
    before = [g.mesh.positions.copy() for g in geom.segments]
    inner = tr.segments[3][1]  # a handle of segment 3 whose opposite handle stays put
    p = tr.points[inner]
    p.pos = (p.pos[0], p.pos[1] + 0.0, p.pos[2])
    p.roll += 3.0
    changed = geom.rebuild({3})
    assert changed == {3}
    for k, g in enumerate(geom.segments):
        same = np.array_equal(before[k], g.mesh.positions)
        assert same == (k != 3)


@given(any_tracks, st.data())
@SETTINGS
def test_incremental_rebuild_equals_a_fresh_build(tr, data):
    geom = TrackGeometry(tr)
    for _ in range(3):
        k = data.draw(st.integers(0, len(tr.segments) - 1))
        seg = tr.segments[k]
        i = seg[data.draw(st.integers(0, len(seg) - 1))]
        p = tr.points[i]
        old = (p.pos, p.roll, p.width)
        p.roll += data.draw(st.floats(-20, 20))
        p.width = min(200.0, max(1.0, p.width + data.draw(st.floats(-2, 2))))
        j = seg.index(i)
        if len(seg) >= 5 and 2 <= j <= len(seg) - 3:  # interior, not a handle: G1 stays
            dy = data.draw(st.floats(-3, 3))
            p.pos = (p.pos[0], p.pos[1] + dy, p.pos[2])
        try:
            geom.rebuild(set(tr.segments_of_point(i)))
        except TrackError:  # a rule refused the edit (a fold...): the geometry is unchanged
            p.pos, p.roll, p.width = old
    fresh = TrackGeometry(tr)
    a, b = geom.centerline(), fresh.centerline()
    for name in ("position", "tangent", "up", "right", "s"):
        assert np.allclose(getattr(a, name), getattr(b, name), atol=1e-9), name
    assert np.allclose(geom.mesh().positions, fresh.mesh().positions, atol=1e-4)


# --- geometry promises on random tracks ------------------------------------------------------
@given(open_tracks())
@SETTINGS
def test_random_open_tracks_keep_the_geometry_promises(tr):
    assert check_track(TrackGeometry(tr)) == []


@given(closed_tracks())
@SETTINGS
def test_random_circuits_keep_the_geometry_promises(tr):
    geom = TrackGeometry(tr)
    assert check_track(geom) == []
    assert np.array_equal(geom.segments[0].rings[0], geom.segments[-1].rings[-1])


@given(loop_tracks())
@SETTINGS
def test_random_loop_circuits_invert_and_keep_the_promises(tr):
    geom = TrackGeometry(tr)
    assert check_track(geom) == []
    cl = geom.centerline()
    assert cl.up[int(np.argmax(cl.position[:, 1])), 1] <= -0.99
    assert check_folds(geom) == []


def test_every_sample_has_a_ring_of_the_profile():
    geom = TrackGeometry(loop_track())
    for g in geom.segments:
        assert g.rings.shape == (len(g.samples.t), RING, 3)


@given(any_tracks, st.data())
@SETTINGS
def test_structural_rebuild_reuses_segments_and_equals_a_fresh_build(tr, data):
    """Adding and removing whole segments keeps the untouched ones and matches a new build."""
    geom = TrackGeometry(tr)
    kept = list(geom.segments)
    if not tr.closed:  # extend the open end straight ahead by one more segment
        last = tr.points[tr.segments[-1][-1]]
        prev = np.array(tr.points[tr.segments[-1][-2]].pos)
        d = np.array(last.pos) - prev
        d /= np.linalg.norm(d)
        tr.points.append(TrackPoint(tuple(np.array(last.pos) + 30 * d), last.roll, last.width))
        tr.segments.append([tr.segments[-1][-1], len(tr.points) - 1])
    else:  # open the circuit: the closing segment goes
        seg = tr.segments.pop()
        for i in sorted(set(seg[1:-1]), reverse=True):
            del tr.points[i]
        tr.closed = False
        tr.checkpoints = [c for c in tr.checkpoints if c < len(tr.points)]
    changed = geom.rebuild(None)
    fresh = TrackGeometry(tr)
    assert np.array_equal(geom.mesh().positions, fresh.mesh().positions)
    assert np.array_equal(geom.centerline().up, fresh.centerline().up)
    reused = sum(a is b for a, b in zip(kept, geom.segments, strict=False))
    assert reused >= len(geom.segments) - 2 - len(changed)
    for k, g in enumerate(geom.segments):
        assert all(c.segment == k for c in g.chunks)
