"""The simulation: chunk queries, triangle tests, and the car on test tracks (headless)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce.physics import collision as col
from gforce.physics import spatial
from gforce.physics.autopilot import Autopilot
from gforce.physics.car import CarParams, CarState, Controls, new_car, place, step
from gforce.physics.spatial import ChunkIndex
from gforce.physics.world import World
from tests import physics_tracks as pt
from tests.fuzz import examples

DT = 1.0 / 120.0
TOP = CarParams().top_speed


def world_of(track) -> World:
    return World(pt.build(track))


@pytest.fixture(scope="module")
def ring_world() -> World:
    return world_of(pt.ring())


@pytest.fixture(scope="module")
def straight_world() -> World:
    return world_of(pt.straight())


@pytest.fixture(scope="module")
def sprint_world() -> World:
    return world_of(pt.sprint())


def drive(car: CarState, world: World, controls: Controls, steps: int, until=None):
    """Steps the car; returns [(step, event)] (stops early when until(car) is true)."""
    out = []
    for i in range(steps):
        out += [(i, e) for e in step(car, controls, world, DT)]
        if until is not None and until(car):
            break
    return out


def kinds(events) -> list[str]:
    return [e.kind for _, e in events]


def flying(pos, vel) -> CarState:
    return CarState(np.array(pos, float), np.array(vel, float), np.array((1.0, 0.0, 0.0)),
                    np.array((0.0, 1.0, 0.0)), on_track=False)  # fmt: skip


# --- triangle tests -------------------------------------------------------------------------
def random_triangles(rng, n=40):
    a = rng.normal(size=(n, 3)) * 3
    b = a + rng.normal(size=(n, 3)) * 2
    c = a + rng.normal(size=(n, 3)) * 2
    return a, b, c


def test_closest_points_match_dense_sampling():
    rng = np.random.default_rng(1)
    a, b, c = random_triangles(rng)
    tris = col.pack(a, b, c)
    w = np.linspace(0, 1, 121)
    u, v = np.meshgrid(w, w)
    keep = (u + v) <= 1
    u, v = u[keep], v[keep]
    for _ in range(20):
        x = rng.normal(size=3) * 4
        q, dist = col.closest_points(tris, x)
        for k in range(len(a)):
            pts = a[k] + u[:, None] * (b[k] - a[k]) + v[:, None] * (c[k] - a[k])
            sampled = np.linalg.norm(pts - x, axis=1).min()
            assert dist[k] <= sampled + 1e-9  # never farther than any point of the triangle
            assert dist[k] >= sampled - 0.06  # and as near as the sampling can tell
            assert abs(np.linalg.norm(q[k] - x) - dist[k]) < 1e-9


def test_sphere_contact_depth_and_normal():
    tri = col.pack(np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([[0.0, 0, -1]]))
    # counter-clockwise seen from +y: the face points up
    assert np.allclose(tri.normal[0], (0, 1, 0))
    c = col.sphere_contact(tri, np.array((0.2, 0.3, -0.2)), 0.5)
    assert c is not None and abs(c.depth - 0.2) < 1e-12 and np.allclose(c.normal, (0, 1, 0))
    edge = col.sphere_contact(tri, np.array((-0.3, 0.0, -0.5)), 0.5)  # beside edge a–c
    assert edge is not None and abs(edge.depth - 0.2) < 1e-12
    assert np.allclose(edge.normal, (-1, 0, 0))
    assert col.sphere_contact(tri, np.array((2.0, 0.0, 0.0)), 0.5) is None
    assert col.sphere_contact(tri, np.array((0.2, 0.3, -0.2)), 0.5, np.array([False])) is None


@given(st.floats(0.01, 0.98), st.floats(0.01, 0.98), st.floats(0.1, 50), st.floats(0.05, 0.95))
def test_segment_crosses_front_faces_only(u, v, length, where):
    if u + v > 0.99:
        u, v = u / 2, v / 2
    tri = col.pack(np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([[0.0, 0, -1]]))
    target = np.array((u, 0.0, -v))
    down = np.array((0.3, -1.0, 0.2))
    down = down / np.linalg.norm(down) * length
    start = target - where * down
    hit = col.segment_hits(tri, start[None], down[None])[0]
    assert hit is not None and abs(hit.t - where) < 1e-9
    assert np.allclose(hit.point, target) and abs(hit.bary.sum() - 1) < 1e-12
    assert np.allclose(hit.bary[1:], (u, v))
    back = col.segment_hits(tri, (target + where * down)[None], (-down)[None])[0]
    assert back is None  # from inside the solid out: not an obstacle
    short = col.segment_hits(tri, start[None], (down * where * 0.99)[None])[0]
    assert short is None


# --- the chunk index ------------------------------------------------------------------------
@pytest.mark.parametrize("grid", [False, True])
def test_chunk_queries_match_brute_force(grid, monkeypatch):
    if grid:  # the grid hash long tracks get, on a short one
        monkeypatch.setattr(spatial, "GRID_FROM", 1)
    geom = pt.build(pt.figure_eight())
    index = ChunkIndex(geom)
    assert (index.grid is not None) == grid
    rng = np.random.default_rng(3)
    for _ in range(200):
        p = rng.uniform(-130, 130, 3) * (1, 0.1, 1)
        r = rng.uniform(0.5, 20)
        dist = np.linalg.norm(index.centers - p, axis=1)
        assert index.query_sphere(p, r).tolist() == np.flatnonzero(dist <= index.radii + r).tolist()
        q = p + rng.normal(size=3) * 10
        got = index.query_capsule(p, q, r).tolist()
        for k in range(index.count):  # the capsule holds the segment's end spheres
            near = min(np.linalg.norm(index.centers[k] - p), np.linalg.norm(index.centers[k] - q))
            if near <= index.radii[k] + r:
                assert k in got
    ids = np.array([2, 3, 9])
    tris = index.triangles(ids)
    want = [index.all.tris.planes[index.all.starts[k] : index.all.starts[k + 1]] for k in ids]
    assert np.array_equal(tris.planes, np.concatenate(want))


def test_index_chunks_bound_their_triangles():
    geom = pt.build(pt.oval(a=300.0, b=150.0, width=60.0))  # wide: 60 m long chunks
    index = ChunkIndex(geom)
    chunks = geom.chunks()
    assert index.count > 2 * len(chunks)
    corners = index.all.tris.corners()
    assert np.allclose(corners[:, 0], np.concatenate([c.a for c in chunks]))
    for k in range(index.count):
        a, b = index.all.starts[k], index.all.starts[k + 1]
        assert 0 < (b - a) <= spatial.MAX_INTERVALS * 16
        d = np.linalg.norm(corners[a:b] - index.centers[k], axis=2)
        assert d.max() <= index.radii[k] + 1e-9
        assert set(index.all.tris.aux[col.CHUNK, a:b].tolist()) == {index.chunk_of[k]}


def test_index_rebuilds_after_an_edit():
    track = pt.oval()
    geom = pt.build(track)
    world = World(geom)
    old = world.index.centers.copy()
    j = track.segments[2][1]
    x, y, z = track.points[j].pos
    track.points[j].pos = (x, y + 6.0, z)
    geom.rebuild({2})
    world.rebuild()
    fresh = ChunkIndex(pt.build(track))
    assert np.array_equal(world.index.centers, fresh.centers)
    assert not np.array_equal(old, world.index.centers)
    assert np.array_equal(world.index.all.tris.planes, fresh.all.tris.planes)


# --- no tunnelling --------------------------------------------------------------------------
def crossed_deck(p0: np.ndarray, p1: np.ndarray) -> bool:
    """Did p0 → p1 pass through the ring's deck (the slab under the road, walls included)?"""
    mid = -0.3  # halfway between the road (0) and the underside (−0.6)
    if (p0[1] - mid) * (p1[1] - mid) >= 0:
        return False
    f = (mid - p0[1]) / (p1[1] - p0[1])
    x = p0 + f * (p1 - p0)
    return 89.5 < math.hypot(x[0], x[2]) < 110.5


@settings(max_examples=examples(100, 250), deadline=None)
@given(
    angle=st.floats(0, 2 * np.pi),
    radial=st.floats(-9.0, 9.0),
    height=st.floats(0.05, 6.0),
    below=st.booleans(),
    theta=st.floats(0, np.pi),
    phi=st.floats(0, 2 * np.pi),
    factor=st.floats(1.0, 10.0),
)
def test_nothing_tunnels_through_the_road(ring_world, angle, radial, height, below, theta, phi,
                                          factor):  # fmt: skip
    r = 100.0 + radial
    y = -0.6 - height if below else height
    pos = (r * math.cos(angle), y, r * math.sin(angle))
    d = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
    car = flying(pos, np.array(d) * TOP * factor)
    for _ in range(4):
        before = car.position.copy()
        events = step(car, Controls(throttle=1.0), ring_world, DT)
        if any(e.kind == "reset" for e in events):
            break
        assert not crossed_deck(before, car.position), (before, car.position)
    if car.on_track:  # it landed: on the road, between the walls
        assert abs(car.position[1]) < 1e-6
        assert 90.0 - 1e-6 < math.hypot(car.position[0], car.position[2]) < 110.0 + 1e-6


@settings(max_examples=examples(50, 100), deadline=None)
@given(s=st.floats(0, 600), lateral=st.floats(-8, 8), heading=st.floats(0, 2 * np.pi),
       factor=st.floats(1.0, 10.0))  # fmt: skip
def test_walls_hold_at_ten_times_top_speed(ring_world, s, lateral, heading, factor):
    car = new_car(ring_world, s)
    pos, t, u, r, _ = ring_world.line.frame(s)
    car.position = pos + lateral * r
    f = math.cos(heading) * t + math.sin(heading) * r
    car.forward = f
    car.velocity = f * TOP * factor
    for _ in range(30):  # up to 170 m along and across the walls
        step(car, Controls(), ring_world, DT)
        radius = math.hypot(car.position[0], car.position[2])
        assert car.on_track
        assert 90.0 - 1e-6 < radius < 110.0 + 1e-6
        assert abs(car.position[1]) < 1e-6


# --- sticking to the road -------------------------------------------------------------------
def test_loop_the_loop_upside_down_at_the_top_and_out_upright():
    geom = pt.build(pt.loop())
    world = World(geom)
    pilot = Autopilot(geom)
    car = new_car(world, 0.0)
    lowest_up, top = 1.0, None
    for _ in range(120 * 30):
        events = step(car, pilot.controls(car), world, DT)
        assert car.on_track and not events, events
        if car.up[1] < lowest_up:
            lowest_up, top = car.up[1], car.position.copy()
        if car.s > geom.length - 20:
            break
    assert lowest_up < -0.9
    assert top[1] > 29.0  # at the top of the loop (radius 15), on its road
    assert car.up[1] > 0.99 and car.speed > 10


def test_crest_at_top_speed_and_beyond_keeps_contact(sprint_world):
    for factor in (1.0, 3.0, 10.0):
        car = new_car(sprint_world, 60.0)
        car.velocity = car.forward * TOP * factor
        events = drive(car, sprint_world, Controls(throttle=1.0), 120 * 20,
                       until=lambda c: c.s > sprint_world.line.length - 40)  # fmt: skip
        assert "leave" not in kinds(events) and car.on_track
        assert car.s > sprint_world.line.length - 40  # over the hill and down the other side


def test_crest_contact_through_the_hill(sprint_world):
    car = new_car(sprint_world, 60.0)
    car.velocity = car.forward * TOP
    heights = []
    for _ in range(120 * 6):
        step(car, Controls(throttle=1.0), sprint_world, DT)
        assert car.on_track
        pos, *_ = sprint_world.line.frame(car.s)
        heights.append(car.position[1] - pos[1])  # the road's own height under the car
        if car.s > 330:
            break
    assert np.abs(heights).max() < 0.05


def test_uphill_slows_and_downhill_speeds_up(sprint_world):
    def coast(s0, s1):
        car = new_car(sprint_world, s0)
        car.velocity = car.forward * 30.0
        drive(car, sprint_world, Controls(), 120 * 10, until=lambda c: c.s >= s1)
        return float(car.speed)

    flat = coast(10.0, 90.0)
    up = coast(110.0, 190.0)  # the hill's top is at 200 m
    down = coast(210.0, 290.0)
    assert up < flat - 3.0
    assert down > 30.0


def test_falls_off_the_end_and_is_put_back(sprint_world):
    length = sprint_world.line.length
    car = new_car(sprint_world, length - 30.0)
    car.checkpoint_s = 150.0
    car.velocity = car.forward * 25.0
    events = drive(car, sprint_world, Controls(throttle=0.5), 120 * 20,
                   until=lambda c: c.on_track and c.s < length - 40.0)  # fmt: skip
    assert kinds(events) == ["leave", "fall", "reset"]
    fell = dict((e.kind, i) for i, e in events)
    assert fell["fall"] - fell["leave"] > 120  # it really fell, 30 m, for seconds
    assert fell["reset"] == fell["fall"]  # put back in the same step
    fresh = new_car(sprint_world, 150.0)
    assert np.allclose(car.position, fresh.position) and car.speed == 0.0
    assert np.allclose(car.forward, fresh.forward) and car.on_track


def test_lands_on_the_lower_road_under_a_bridge():
    world = world_of(pt.figure_eight())
    car = new_car(world, 0.0)  # the upper deck crosses over the lower road here
    pos, _, u, r, _ = world.line.frame(0.0)
    assert pos[1] > 4.9
    car.position = pos + 3.0 * u
    car.velocity = 15.0 * r  # over the wall and off the deck
    car.on_track = False
    events = drive(car, world, Controls(), 600, until=lambda c: c.on_track)
    assert kinds(events) == ["land"]
    assert car.on_track and car.position[1] < -4.5  # the lower road is 10 m below
    assert abs(car.s - world.line.length / 2) < 40  # on the other branch of the eight


def test_a_car_stuck_on_a_wall_top_is_put_back(straight_world):
    car = new_car(straight_world, 300.0)
    car.checkpoint_s = 250.0
    _, _, u, r, w = straight_world.line.frame(300.0)
    car.position = car.position + (0.5 * w + 0.3) * r + 2.0 * u  # above the right wall's top
    car.on_track = False
    events = drive(car, straight_world, Controls(), 120 * 20, until=lambda c: c.on_track)
    assert kinds(events)[-2:] == ["fall", "reset"]
    assert abs(car.position[0] - 250.0) < 1e-9 and car.on_track
    fell_at = events[-1][0] * DT
    assert straight_world.air_timeout - 0.1 < fell_at < straight_world.air_timeout + 0.1


def test_reset_control_puts_the_car_at_its_checkpoint(straight_world):
    car = new_car(straight_world, 10.0)
    car.checkpoint_s = 500.0
    car.velocity = car.forward * 30
    events = step(car, Controls(reset=True), straight_world, DT)
    assert [e.kind for e in events] == ["reset"]
    assert abs(car.position[0] - 500.0) < 1e-9 and car.speed == 0.0


# --- feel -----------------------------------------------------------------------------------
def test_top_speed_brakes_and_reverse(straight_world):
    car = new_car(straight_world, 0.0)
    drive(car, straight_world, Controls(throttle=1.0), 120 * 20)  # 20 s: within 1 m/s of top
    assert 60.0 <= car.speed <= 70.0
    top = car.speed
    before = car.s
    drive(car, straight_world, Controls(brake=1.0), 1, until=None)
    stops = drive(car, straight_world, Controls(brake=1.0), 120 * 10,
                  until=lambda c: c.speed <= 0.5)  # fmt: skip
    braking = car.s - before
    assert braking < top * top / (2 * 20.0)  # brakes harder than 20 m/s²
    assert stops == []
    drive(car, straight_world, Controls(brake=1.0), 120 * 6)
    assert -car.params.reverse_top_speed - 0.1 < car.speed < -5.0  # reversing


def test_boost_heats_and_is_cut_when_overheated(straight_world):
    plain = new_car(straight_world, 0.0)
    boosted = new_car(straight_world, 0.0)
    drive(plain, straight_world, Controls(throttle=1.0), 120 * 4)
    events = drive(boosted, straight_world, Controls(throttle=1.0, boost=True), 120 * 4)
    assert boosted.speed > plain.speed + 3.0 and boosted.engine_temp > 0.8
    events = drive(boosted, straight_world, Controls(throttle=1.0, boost=True), 120 * 2)
    assert "overheat" in kinds(events)
    assert boosted.overheated and not boosted.boosting
    events = drive(boosted, straight_world, Controls(throttle=1.0, boost=True), 120,
                   until=lambda c: not c.overheated)  # fmt: skip
    assert boosted.overheated  # still cut: it needs to cool down first
    events = drive(boosted, straight_world, Controls(throttle=1.0), 120 * 10,
                   until=lambda c: not c.overheated)  # fmt: skip
    assert "cooled" in kinds(events)
    assert boosted.engine_temp < boosted.params.cool_threshold


def test_less_steering_at_speed_and_understeer(ring_world):
    slow = new_car(ring_world, 0.0)
    slow.velocity = slow.forward * 5.0
    step(slow, Controls(steer=1.0), ring_world, DT)
    fast = new_car(ring_world, 0.0)
    fast.velocity = fast.forward * 60.0
    step(fast, Controls(steer=1.0), ring_world, DT)
    assert fast.steer_angle < 0.4 * slow.steer_angle
    # Full lock at 40 m/s asks for far more than the grip gives: the car slides wide.
    car = new_car(ring_world, 0.0)
    car.velocity = car.forward * 40.0
    turned = 0.0
    f0 = car.forward.copy()
    for _ in range(30):
        step(car, Controls(steer=1.0), ring_world, DT)
        turned = math.acos(max(-1.0, min(1.0, float(f0 @ car.forward))))
    assert car.sliding
    heading_rate = turned / (30 * DT)
    assert heading_rate * 40.0 < car.params.grip * car.params.turn_slack * 1.05


def test_walls_stop_or_deflect_and_cost_speed(straight_world):
    def run(angle_deg):
        car = new_car(straight_world, 100.0)
        a = math.radians(angle_deg)
        _, t, u, r, _ = straight_world.line.frame(100.0)
        car.forward = math.cos(a) * t + math.sin(a) * r
        car.velocity = car.forward * 40.0
        events = drive(car, straight_world, Controls(throttle=1.0), 120 * 2)
        return car, events

    free, none = run(0.0)
    glance, hits = run(12.0)
    assert none == [] and "wall" in kinds(hits)
    assert glance.speed < free.speed - 5.0
    lateral = (glance.position - straight_world.line.frame(glance.s)[0]) @ glance.right
    assert abs(lateral) < 6.0  # still between the walls
    head_on, hits = run(90.0)
    assert "wall" in kinds(hits) and abs(head_on.speed) < 5.0


def test_same_inputs_same_trace_bit_for_bit():
    def trace():
        geom = pt.build(pt.figure_eight())
        world = World(geom)
        pilot = Autopilot(geom, boost=True)
        car = new_car(world, 0.0)
        rows = []
        for _ in range(900):
            step(car, pilot.controls(car), world, DT)
            rows.append(np.concatenate((car.position, car.velocity, car.up)))
        return np.array(rows)

    a, b = trace(), trace()
    assert a.tobytes() == b.tobytes()


def test_place_faces_forward_standing(straight_world):
    car = new_car(straight_world, 0.0)
    car.velocity = np.array((5.0, 0.0, 0.0))
    place(car, straight_world, 42.0)
    assert car.speed == 0.0 and np.allclose(car.position, (42.0, 0.0, 0.0))
    assert np.allclose(car.forward, (1, 0, 0)) and np.allclose(car.up, (0, 1, 0))
