"""The car on curled roads and on each surface (headless): a half-pipe's side, round the inside of
a tube at any speed, ice and dirt against asphalt, boost pads, and the autopilot on random
version-2 tracks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.physics.autopilot import Autopilot
from gforce.physics.car import CarParams, Controls, Event, new_car, step
from gforce.physics.trackline import arc_offset
from gforce.physics.world import World
from gforce.sim import RaceSim
from gforce.track.build import TrackGeometry
from gforce.track.design import from_hermite
from gforce.track.profile import arc_angle
from gforce.track.trackfile import load_track
from tests import physics_tracks as pt
from tests.fuzz import examples
from tests.track_strategies import with_cross_sections

DT = 1.0 / 120.0
TOP = CarParams().top_speed
WIDTH = 12.0
TUBE_LENGTH = 200.0


def curled(track, curl: float, surfaces: list[str] | None = None):
    for p in track.points:
        p.curl = curl
    track.surfaces = list(surfaces or [])
    return track


@pytest.fixture(scope="module")
def tube() -> World:
    """A straight tube along +x (curl 360 everywhere)."""
    return World(TrackGeometry(curled(pt.straight(TUBE_LENGTH, WIDTH), 360.0)))


def tube_radius() -> float:
    return WIDTH / float(arc_angle(np.array([2.0 * math.pi]), np.array([WIDTH]))[0])


def around_axis(world: World, position: np.ndarray) -> tuple[float, float]:
    """(distance from the tube's axis, angle round it) of a point in the straight tube."""
    r = tube_radius()
    pos, _, up, right, _ = world.line.frame(float(position[0]))
    rel = position - (pos + up * r)
    return math.hypot(float(rel @ right), float(rel @ up)), math.atan2(float(rel @ right),
                                                                       -float(rel @ up))


def aim(car, heading: float, speed: float) -> None:
    """Point the car `heading` radians right of the track's direction, moving at `speed`."""
    d = car.forward * math.cos(heading) + car.right * math.sin(heading)
    car.forward, car.velocity = d, d * speed


def drive(car, world, controls: Controls, steps: int, each=None) -> list[Event]:
    events = []
    for _ in range(steps):
        events += step(car, controls, world, DT)
        if each is not None:
            each(car)
    return events


# --- tubes and half-pipes -------------------------------------------------------------------
@settings(max_examples=examples(3, 40), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(heading=st.floats(-math.pi, math.pi), steer=st.floats(-1.0, 1.0),
       factor=st.floats(1.0, 10.0))  # fmt: skip
def test_at_ten_times_top_speed_the_car_never_leaves_the_inside_of_a_tube(tube, heading,
                                                                          steer, factor):
    car = new_car(tube, 0.5 * TUBE_LENGTH)
    aim(car, heading, factor * TOP)
    worst = [0.0]

    def check(c):
        assert c.on_track, "left the road inside the tube"
        worst[0] = max(worst[0], around_axis(tube, c.position)[0])

    events = drive(car, tube, Controls(throttle=1.0, steer=steer), 10, check)
    assert not {"leave", "fall", "reset"} & {e.kind for e in events}
    assert worst[0] <= tube_radius() + 0.02  # on the inner surface (its facets lie inside)


def test_the_car_drives_all_the_way_round_the_inside_of_a_tube(tube):
    car = new_car(tube, 20.0)
    aim(car, math.radians(80.0), 15.0)  # mostly round the tube, a little along it
    angles, ups = [], []

    def record(c):
        angles.append(around_axis(tube, c.position)[1])
        ups.append(float(c.up[1]))

    events = drive(car, tube, Controls(throttle=0.3), 150, record)
    assert not {"leave", "fall", "reset", "wall"} & {e.kind for e in events}
    turned = np.unwrap(np.array(angles))
    assert abs(turned[-1] - turned[0]) >= 2.0 * math.pi  # a full turn round the axis
    assert min(ups) < -0.99 and max(ups) > 0.99  # upside down at the top, upright again


def test_a_car_on_a_half_pipe_rides_up_the_side_and_stays_on_it():
    world = World(TrackGeometry(curled(pt.straight(150.0, WIDTH), 180.0)))
    car = new_car(world, 10.0)
    aim(car, 0.0, 25.0)
    events = drive(car, world, Controls(throttle=0.4, steer=0.6), 45)
    events += drive(car, world, Controls(throttle=0.4), 60)
    assert car.on_track and "leave" not in {e.kind for e in events}
    assert car.position[1] > 2.0  # up the side: the road's middle is at y = 0
    assert car.up[1] < 0.5  # the car leans with the surface (the centre line's up is +y)
    assert world.pose(car.s)[2][1] > 0.999


def test_flat_roads_keep_the_centre_lines_up():
    """On a road flat across, the up is the centre line's, interpolated: smooth where the mesh's
    faces are not (a straight that rolls a quarter turn)."""
    track = from_hermite([(0, 0, 0), (150, 0, 0)], [(150, 0, 0), (150, 0, 0)], [0.0, 90.0],
                         [WIDTH, WIDTH], False)  # fmt: skip
    world = World(TrackGeometry(track))
    car = new_car(world, 10.0)
    aim(car, 0.0, 25.0)
    for _ in range(60):
        step(car, Controls(throttle=0.4, steer=0.6), world, DT)
        assert np.allclose(car.up, world.line.up_at(*world.line.interval(car.s)), atol=1e-9)


# --- surfaces -------------------------------------------------------------------------------
def skid(surface: str) -> tuple[float, float, float]:
    """(slide, sideways distance m, speed m/s) of a car entering a wide straight at 25 m/s and
    steering right for ¾ s, on one surface. slide: the share of the car's turn that its
    path did not follow (the nose turned, the car kept going)."""
    world = World(TrackGeometry(curled(pt.straight(200.0, 60.0), 0.0, [surface])))
    car = new_car(world, 10.0)
    aim(car, 0.0, 25.0)
    for _ in range(90):
        step(car, Controls(throttle=0.5, steer=0.5), world, DT)
        assert car.surface == surface
    nose = math.atan2(float(car.forward[2]), float(car.forward[0]))
    path = math.atan2(float(car.velocity[2]), float(car.velocity[0]))
    return (nose - path) / nose, float(car.position[2]), car.speed


def test_ice_slides_more_than_dirt_and_dirt_more_than_asphalt():
    asphalt, dirt, ice = skid("asphalt"), skid("dirt"), skid("ice")
    assert asphalt[0] < dirt[0] < ice[0]
    assert ice[0] > 0.5  # on ice the path follows less than half of the turn
    assert asphalt[1] > dirt[1] > ice[1]  # how far the turn took it: ice barely turns
    assert dirt[2] < asphalt[2]  # the loose ground drags
    assert skid("concrete")[1] == pytest.approx(asphalt[1], rel=0.1)  # grips about as well


def coast(surface: str) -> float:
    """Speed after ¾ s rolling at 20 m/s without throttle."""
    world = World(TrackGeometry(curled(pt.straight(200.0, WIDTH), 0.0, [surface])))
    car = new_car(world, 10.0)
    aim(car, 0.0, 20.0)
    drive(car, world, Controls(), 90)
    return car.speed


def test_boost_pads_push_the_car_forward():
    assert coast("asphalt") < 20.0 < coast("boost") - 8.0


# --- the autopilot --------------------------------------------------------------------------
def small_course():
    """An open, gently winding course of three segments, about 120 m."""
    pos = [(0, 0, 0), (40, 0, 6), (80, 0, -6), (120, 0, 0)]
    tan = [(40, 0, 0), (40, 0, 0), (40, 0, 0), (40, 0, 0)]
    return from_hermite(pos, tan, [0.0] * 4, [WIDTH] * 4, False, name="Course",
                        checkpoint_joints=(1,))  # fmt: skip


@settings(max_examples=examples(1, 20), deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_the_autopilot_completes_random_version2_tracks_without_falls(seed):
    track = with_cross_sections(small_course(), seed)
    sim = RaceSim(TrackGeometry(track), laps=1, countdown=0.0, autopilot=True)
    limit = int(120 / DT)
    while not sim.finished and sim.steps < limit:
        sim.step()
    assert sim.finished and sim.falls == 0, f"seed {seed}: {sim.steps} steps, {sim.falls} falls"


@pytest.mark.parametrize("lane", [0.0, 4.0])
def test_the_autopilot_keeps_to_the_bottom_of_a_half_pipe_unless_told(lane):
    world = World(TrackGeometry(curled(pt.straight(150.0, WIDTH), 180.0)))
    pilot = Autopilot(world.geom, lane=lane)
    car = new_car(world, 5.0)
    aim(car, -0.6, 20.0)  # thrown up the left side
    for _ in range(240):
        step(car, pilot.controls(car), world, DT)
    pos, _, up, right, _ = world.line.frame(car.s)
    rel = car.position - pos
    along, _ = arc_offset(float(rel @ right), float(rel @ up), math.pi / WIDTH)
    assert along == pytest.approx(lane, abs=0.5)  # metres along the arc, right of its bottom


def test_the_shipped_curled_tracks_have_what_they_are_for():
    pipe = load_track(pt_path("pipe.trk"))
    curls = [p.curl for p in pipe.points]
    assert pipe.closed and 0.0 in curls and 180.0 in curls and 360.0 in curls
    surfaces = load_track(pt_path("surfaces.trk"))
    assert {"asphalt", "dirt", "ice", "boost"} <= set(surfaces.surface_list())


def pt_path(name: str):
    from gforce import resources

    return resources.shipped_tracks_dir() / name
