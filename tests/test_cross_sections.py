"""Curled cross-sections: the road as an arc of angle curl and length width, walls at its ends,
a deck skin under it; a solid mesh at every curl; sampling by curl rate; flat tracks unchanged."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.track import profile
from gforce.track.build import TrackGeometry
from gforce.track.design import from_parametric
from gforce.track.export import export_track
from gforce.track.model import Track, TrackPoint
from gforce.track.sampling import CURL_STEP, sample_segment
from gforce.track.sweep import ARC, FLAT, ROAD, WALL
from gforce.track.verify import check_solid, check_track, weld
from tests.fuzz import examples
from tests.track_strategies import any_tracks, with_cross_sections

ROOT = Path(__file__).resolve().parents[1]
CURLS = (0.0, 45.0, 90.0, 180.0, 270.0, 359.0, 360.0)
N = profile.ARC_EDGES
FEW = settings(max_examples=examples(4, 50), deadline=None,
               suppress_health_check=list(HealthCheck))  # fmt: skip


def straight(curls, walls=(1.0, 1.0), width=12.0) -> Track:
    """An open straight, 30 m between points, with the given curl at each point."""
    pts = [TrackPoint((30.0 * i, 0.0, 0.0), 0.0, width, curl=float(c), walls=walls)
           for i, c in enumerate(curls)]  # fmt: skip
    return Track(pts, [[i, i + 1] for i in range(len(pts) - 1)], False)


def circuit(curl=0.0, walls=(1.0, 1.0), width=12.0, joints=4) -> Track:
    """A flat circle of radius 60 m; curl and walls per point (constants or functions of i)."""
    tr = from_parametric(lambda u: np.stack((60 * np.cos(2 * np.pi * u), 0 * u,
                                             60 * np.sin(2 * np.pi * u)), 1),
                         joints, True, width=width)  # fmt: skip
    for i, p in enumerate(tr.points):
        p.curl = float(curl(i) if callable(curl) else curl)
        p.walls = walls(i) if callable(walls) else walls
    return tr


def profiles(seed: int, count: int = 48):
    """Random (width, curl radians, walls) rows, with every named curl and the extremes."""
    rng = np.random.default_rng(seed)
    width = rng.choice([1.0, 4.0, 12.0, 200.0, rng.uniform(1, 200)], count)
    curl = np.radians(np.concatenate((CURLS, rng.uniform(0, 360, count - len(CURLS)))))
    walls = rng.choice([0.0, 5.0, 1.0, rng.uniform(0, 5)], (count, 2))
    return width, curl, walls


# --- the profile ------------------------------------------------------------------------------
@FEW
@given(st.integers(0, 2**32 - 1))
def test_the_profile_is_one_simple_clockwise_polygon_at_every_curl(seed):
    width, curl, walls = profiles(seed)
    poly = profile.section(width, curl, walls)[0]  # (n, V, 2)
    a, b = poly, np.roll(poly, -1, axis=1)  # edge e: a[e] -> b[e]
    area = 0.5 * (a[..., 0] * b[..., 1] - b[..., 0] * a[..., 1]).sum(axis=1)
    assert (area < 0).all()  # clockwise in (right, up): the outward normal is the left normal
    lengths = np.linalg.norm(b - a, axis=2)
    assert lengths.min() >= 0.99 * profile.MIN_LIP  # never a zero-area face
    # No two edges that do not share a corner cross or touch.
    v = poly.shape[1]
    i, j = np.triu_indices(v, 2)
    keep = ~((i == 0) & (j == v - 1))
    i, j = i[keep], j[keep]

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - \
               (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])  # fmt: skip

    p1, p2, q1, q2 = a[:, i], b[:, i], a[:, j], b[:, j]
    crossing = ((orient(p1, p2, q1) * orient(p1, p2, q2) < 0)
                & (orient(q1, q2, p1) * orient(q1, q2, p2) < 0))  # fmt: skip
    assert not crossing.any()
    # ... and corners that are not neighbours stay apart (the lips of a tube: by the seam).
    d = np.linalg.norm(poly[:, :, None] - poly[:, None, :], axis=3)
    ii, jj = np.triu_indices(v, 2)
    apart = d[:, ii, jj][:, ~((ii == 0) & (jj == v - 1))]
    assert apart.min() >= 0.99 * profile.MIN_LIP


@FEW
@given(st.integers(0, 2**32 - 1))
def test_the_road_is_an_arc_of_angle_curl_and_length_width_bending_toward_up(seed):
    width, curl, walls = profiles(seed)
    arc = profile.section(width, curl, walls)[0][:, : N + 1]
    assert np.allclose(arc[:, N // 2], 0.0, atol=1e-12)  # the centre line at its middle
    assert (arc[:, :, 1] >= -1e-12).all()  # bending toward the road's up
    theta = profile.arc_angle(curl, width)
    flat = curl == 0.0
    assert np.allclose(arc[flat, :, 1], 0.0, atol=1e-9)
    assert np.allclose(arc[flat, -1, 0] - arc[flat, 0, 0], width[flat])
    radius = width / theta
    centre = np.stack((np.zeros_like(radius), radius), 1)[:, None]
    dist = np.linalg.norm(arc - centre, axis=2)
    curled = ~flat
    assert np.allclose(dist[curled], radius[curled, None], rtol=1e-9)
    # its angle is the curl, but for a tube's seam (a few centimetres of arc at most)
    gap = (radius * (curl - theta))[curled]  # metres of arc the seam takes off the curl
    assert (gap >= -1e-9).all() and (gap <= 0.045).all()
    room = radius * (2 * np.pi - curl) >= 0.05  # the curl leaves more than the seam open
    assert np.array_equal(theta[room & curled], curl[room & curled])


def wall_faces(width, curl_deg, walls):
    """(inner face length, top length) of the right wall, and the road end's direction."""
    poly = profile.section(np.array([width]), np.radians([curl_deg]), np.array([walls]))[0][0]
    end, inner, outer = poly[N], poly[N + 1], poly[N + 2]
    return np.linalg.norm(inner - end), np.linalg.norm(outer - inner)


@pytest.mark.parametrize("width", [4.0, 12.0, 60.0])
def test_walls_keep_their_shape_with_the_width_and_fade_where_the_ends_meet(width):
    for height in (0.3, 1.0, 2.0):
        for curl in (0.0, 90.0):  # room to stand: the block is the flat road's, not stretched
            face, top = wall_faces(width, curl, (height, height))
            assert face == pytest.approx(height) and top == pytest.approx(profile.WALL_THICKNESS)
        face, top = wall_faces(width, 360.0, (height, height))
        assert face < 0.2 * height and top < 0.2 * profile.WALL_THICKNESS  # faded out
    face, _ = wall_faces(width, 0.0, (0.0, 0.0))
    assert face == pytest.approx(profile.MIN_LIP)  # no wall: a lip, never a zero-area face


# --- the mesh ---------------------------------------------------------------------------------
@pytest.mark.parametrize("curl", CURLS)
def test_the_mesh_is_a_watertight_outward_solid_at_every_curl(curl):
    for walls in ((1.0, 1.0), (0.0, 5.0)):
        geom = TrackGeometry(straight([curl, curl, curl], walls))
        assert check_solid(geom.mesh(), closed=False) == []
    geom = TrackGeometry(circuit(curl))
    assert geom.segments[0].layout is (FLAT if curl == 0 else ARC)
    assert check_solid(geom.mesh(), closed=True) == []


def test_transitions_road_half_pipe_tube_and_back_are_one_solid():
    geom = TrackGeometry(straight([0, 180, 360, 360, 90, 0], walls=(2.0, 0.0)))
    assert check_track(geom) == []
    tube = circuit(lambda i: (0.0, 360.0, 180.0)[i % 3], walls=lambda i: (i % 2 * 5.0, 1.0))
    assert check_track(TrackGeometry(tube)) == []


@FEW
@given(any_tracks, st.integers(0, 2**32 - 1))
def test_random_curled_tracks_keep_the_geometry_promises(track, seed):
    """SPEC-style promises 1 (level), 3 (smooth), 4 (closed tracks weld at the seam) and 6 (a
    watertight, outward solid) on random tracks with random curl, walls and surfaces."""
    geom = TrackGeometry(with_cross_sections(track, seed))
    assert check_track(geom) == []


def test_normals_are_smooth_across_the_road_and_hard_at_its_corners():
    geom = TrackGeometry(straight([180.0, 180.0]))
    g = geom.segments[0]
    ring = ARC.ring
    nrm = g.mesh.normals[:ring].astype(np.float64)  # the first ring
    pos = g.rings[0]
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-6)
    road_end, road_start = nrm[1 : 2 * N - 1 : 2], nrm[2 : 2 * N : 2]
    assert np.allclose(road_end, road_start, atol=1e-6)  # one normal where two facets meet
    centre = g.samples.position[0] + g.up[0] * (12.0 / np.pi)  # the half-pipe's axis
    to_axis = centre - pos[: 2 * N]
    to_axis /= np.linalg.norm(to_axis, axis=1)[:, None]
    assert np.allclose(nrm[: 2 * N], to_axis, atol=1e-6)  # the arc's own normal, inward
    # the road's last vertex and the wall's inner face meet at a corner: two normals there
    assert np.dot(nrm[2 * N - 1], nrm[2 * N]) < 0.1


def test_texture_v_runs_with_arc_length_continuous_across_joints():
    geom = TrackGeometry(circuit(lambda i: (0.0, 120.0, 360.0)[i % 3], joints=5))
    mesh = geom.mesh()
    ids = weld(mesh.positions)
    v = mesh.uv[:, 1].astype(np.float64)
    low, high = np.full(ids.max() + 1, np.inf), np.full(ids.max() + 1, -np.inf)
    np.minimum.at(low, ids, v)
    np.maximum.at(high, ids, v)
    jump = high - low
    assert np.all((jump < 1e-3) | (np.abs(jump - geom.length) < 1e-2))  # the start line: a lap
    g = geom.segments[1]
    ring_v = mesh.uv[len(geom.segments[0].mesh.positions):][:: ARC.ring, 1][: len(g.samples.s)]
    assert np.allclose(ring_v, g.s_start + g.samples.s, atol=1e-3)


# --- sampling ----------------------------------------------------------------------------------
def controls(curls, length=60.0):
    """A straight of order len(curls) along x with the given curl control values."""
    m = len(curls)
    x = np.linspace(0.0, length, m)
    return np.column_stack((x, 0 * x, 0 * x, 0 * x, 0 * x + 12, curls, 0 * x + 1, 0 * x + 1))


def test_sampling_follows_how_fast_the_curl_changes():
    flat = sample_segment(controls([0.0, 0.0]))
    assert len(sample_segment(controls([180.0, 180.0])).t) == len(flat.t)  # constant: as flat
    fast = sample_segment(controls([0.0, 360.0]))
    assert len(fast.t) > 1.5 * len(flat.t)
    assert np.abs(np.diff(fast.curl)).max() <= CURL_STEP * 1.01
    # a curl that changes in the middle only gets its extra samples there
    mid = sample_segment(controls([0.0, 0.0, 360.0, 360.0]))
    gaps = np.diff(mid.s)
    middle = (mid.s[1:] > 20) & (mid.s[:-1] < 40)
    assert gaps[middle].mean() < 0.75 * gaps[~middle].mean()
    assert np.abs(np.diff(mid.curl)).max() <= CURL_STEP * 1.05


# --- flat tracks, incremental rebuilds and chunks -----------------------------------------------
def same_mesh(a, b) -> bool:
    ma, mb = a.mesh(), b.mesh()
    return all(np.array_equal(x, y) for x, y in zip(
        (ma.positions, ma.normals, ma.uv, ma.material, ma.indices),
        (mb.positions, mb.normals, mb.uv, mb.material, mb.indices), strict=True))  # fmt: skip


def test_curling_one_point_switches_every_segment_and_uncurling_gives_the_flat_mesh_back():
    track = circuit(joints=5)
    geom = TrackGeometry(track)
    before = geom.mesh()
    track.points[0].curl = 90.0
    geom.rebuild(track.segments_of_point(0))
    assert {g.layout for g in geom.segments} == {ARC}
    assert same_mesh(geom, TrackGeometry(track))  # as a fresh build
    track.points[0].curl = 0.0
    geom.rebuild(track.segments_of_point(0))
    assert {g.layout for g in geom.segments} == {FLAT}
    after = geom.mesh()
    assert all(np.array_equal(getattr(before, f), getattr(after, f))
               for f in ("positions", "normals", "uv", "material", "indices"))  # fmt: skip


def test_an_edit_on_a_curled_track_remeshes_only_its_segments():
    track = circuit(curl=180.0, joints=6)
    geom = TrackGeometry(track)
    joint = track.segments[2][0]
    track.points[joint].curl = 300.0
    track.points[joint].walls = (3.0, 0.0)
    assert geom.rebuild(track.segments_of_point(joint)) == {1, 2}
    assert same_mesh(geom, TrackGeometry(track))


def test_chunks_carry_the_arc_as_road_facing_the_tube_axis():
    geom = TrackGeometry(straight([360.0, 360.0], walls=(1.0, 1.0)))
    chunk = geom.segments[0].chunks[0]
    assert chunk.tris_per_interval == ARC.tris_per_interval
    intervals = chunk.last_ring - chunk.first_ring
    road = chunk.kind == ROAD
    assert road.sum() == 2 * N * intervals
    centroid = (chunk.a + chunk.b + chunk.c)[road] / 3.0
    axis_y = 12.0 / (2 * np.pi)  # the tube's axis: a radius above the centre line
    to_axis = np.array([0.0, axis_y, 0.0]) - centroid
    to_axis[:, 0] = 0.0  # the straight runs along x
    assert (np.einsum("ij,ij->i", chunk.normal[road], to_axis) > 0).all()  # the driving side
    wall = chunk.kind == WALL
    assert chunk.drive[road].all() and not chunk.drive[~(road | wall)].any()
    assert 0 < chunk.drive[wall].sum() < wall.sum()  # the walls' inner faces only


# --- exports -----------------------------------------------------------------------------------
def run_checker(*paths: Path) -> tuple[int, str]:
    spec = importlib.util.spec_from_file_location("check_exports",
                                                  ROOT / "tools" / "check_exports.py")  # fmt: skip
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = module.main([str(p) for p in paths])
    return code, out.getvalue()


def test_exports_of_curled_tracks_pass_the_independent_checker(tmp_path):
    tracks = {"pipe": circuit(lambda i: (0.0, 180.0, 360.0, 90.0)[i % 4], joints=4),
              "ramp": straight([0.0, 270.0, 360.0], walls=(0.0, 3.0))}  # fmt: skip
    files = []
    for name, track in tracks.items():
        geom = TrackGeometry(track)
        # (the checker reads OBJ text line by line: only the short track's, to stay quick)
        for ext in ("obj", "glb", "json") if name == "ramp" else ("glb", "json"):
            files.append(tmp_path / f"{name}.{ext}")
            export_track(geom, files[-1])
    code, out = run_checker(*files)
    assert code == 0, out
    # A centre line whose curl the mesh does not have is caught.
    doc = json.loads((tmp_path / "ramp.json").read_text())
    doc["curl"] = [min(360.0, c + 30.0) for c in doc["curl"]]
    (tmp_path / "ramp.json").write_text(json.dumps(doc))
    code, out = run_checker(tmp_path / "ramp.glb", tmp_path / "ramp.json")
    assert code == 1 and "no mesh vertex at the road's left edge" in out


def test_the_budget_counts_a_curled_mesh_four_times_denser():
    """A curled ring has four times the triangles: the same mesh budget allows a quarter of the
    samples, refused before anything is built, in one line."""
    from gforce.track import budget
    from gforce.track.build import measure
    from gforce.track.model import TrackError

    long = circuit(joints=60)
    for p in long.points:
        p.pos = tuple(120.0 * np.asarray(p.pos))  # a 45 km circle
    length, samples = measure(long)
    assert budget.MAX_CURLED_SAMPLES < samples < budget.MAX_SAMPLES
    long.points[7].curl = 90.0
    with pytest.raises(TrackError, match=r"curled cross-sections may have at most 25,000"):
        measure(long)
