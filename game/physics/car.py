"""The car: tunables, state, controls and one fixed physics step.

On the track the car sticks to the driving surface and ignores gravity except along its forward
direction (uphill slows), so it drives banked turns, loops and inversions. Each step's motion is
cut into pieces of at most `max_piece` metres, and each piece uses three probes, all tested
against the chunk spheres first (one sphere query around the piece) and then against all the
candidate chunks' triangles at once (one matrix product for all three):
- the road probe: the motion of the car's body point is a segment tested against the faces of
  the road and the walls (continuous detection), so no speed passes through either;
- the crest probe: a ray along −up finds the road below within a snap distance, so the car
  follows the road over a crest at any speed; the car's up is the normal of the surface under
  it, smooth across the faceted mesh: on a flat road the centre line's up interpolated at the
  contact, on a curled one the mesh's vertex normals interpolated across the triangle, so the
  car rides up a half-pipe's side and round the inside of a tube (a ray that finds no road,
  as through the hairline seam at a tube's top, is retried a few centimetres aside);
- the wall sphere: the deepest wall triangle it touches pushes the car back and costs speed
  (a wall lower than a kerb, such as one of height 0, is rolled over).
Off the track (past an open end) the car flies under world gravity, lands on any road it meets
from its driving side (a bridge's lower road) and is put back at its last checkpoint below the
kill height (or when airborne for longer than any fall takes: stuck on a wall top).
Everything is a function of the inputs: same inputs, same trace, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gforce.track.profile import TUBE_GAP
from gforce.track.sweep import ROAD, WALL

from . import collision as col
from .surfaces import Surface
from .world import World

WALL_EVENT_SPEED = 0.3  # m/s into a wall: slower contacts are scraping, not hits
SEAM_STEP = 1.5 * TUBE_GAP  # m aside that a crest probe finding no road is retried: past a seam


@dataclass
class CarParams:
    accel: float = 16.0  # m/s² of engine thrust at standstill, fading to 0 at top_speed
    top_speed: float = 68.0  # with drag the car tops out near 64 m/s
    boost_accel: float = 14.0  # extra thrust while boosting, fading to 0 at boost_top_speed
    boost_top_speed: float = 110.0
    brake: float = 30.0  # m/s²
    reverse_accel: float = 8.0
    reverse_top_speed: float = 14.0
    drag: float = 0.0002  # a = drag·v² (air resistance, 1/m)
    rolling: float = 0.3  # m/s² rolling resistance
    wheelbase: float = 2.6  # m
    max_steer: float = 0.55  # rad of wheel angle at standstill
    steer_speed: float = 18.0  # m/s at which the steering angle has halved
    grip: float = 24.0  # m/s² of lateral grip: faster than this through a turn slides
    turn_slack: float = 1.15  # the heading may turn this much faster than grip (understeer)
    slide_drag: float = 0.05  # per (m/s of sideways slide) per second, taken from the speed
    heat_rate: float = 0.22  # engine temperature per second while boosting (0..1)
    cool_rate: float = 0.12  # per second
    cool_threshold: float = 0.4  # after overheating, boost returns below this temperature
    air_drag: float = 0.0002
    body_height: float = 0.35  # the moving point tested against the faces, above the road
    probe_up: float = 1.0  # the crest probe starts this far above the road ...
    snap_down: float = 1.0  # ... and reaches this far below it
    wall_height: float = 0.5  # centre of the wall sphere above the road
    wall_radius: float = 0.9  # half the car's width
    wall_bounce: float = 0.1
    wall_friction: float = 0.8  # speed lost per unit of speed into the wall
    wall_drag: float = 0.6  # per second of scraping along a wall
    landing_loss: float = 0.2  # share of the landing's normal speed also taken from the speed
    max_piece: float = 1.0  # m of motion per collision pass


@dataclass
class Controls:
    throttle: float = 0.0  # 0..1
    brake: float = 0.0  # 0..1; reverses when slow
    steer: float = 0.0  # -1 (left) .. 1 (right)
    boost: bool = False
    reset: bool = False  # back to the last checkpoint


@dataclass(frozen=True)
class Event:
    """wall (value: speed into it), leave (the road), land (value: speed into the road),
    fall (below the kill height, or airborne too long: stuck on a wall top), reset (put back
    at the last checkpoint), overheat (boost cut), cooled (boost back)."""

    kind: str
    value: float = 0.0


@dataclass
class CarState:
    position: np.ndarray  # the car's contact point with the road (bottom centre), world
    velocity: np.ndarray
    forward: np.ndarray  # unit, tangent to the road on the track
    up: np.ndarray  # unit, the road's up on the track
    speed: float = 0.0  # signed speed along forward
    engine_temp: float = 0.0  # 0 cold .. 1 overheated
    overheated: bool = False
    boosting: bool = False
    on_track: bool = True
    s: float = 0.0  # arc length of the road under the car (last known while in the air)
    air_time: float = 0.0
    sliding: bool = False
    wall_contact: bool = False
    steer_angle: float = 0.0  # rad, for drawing the wheels
    surface: str = "asphalt"  # the road surface under the car (its last, in the air)
    last_checkpoint: int = -1  # gate passed last (-1: the start line)
    checkpoint_s: float = 0.0  # where a reset puts the car
    params: CarParams = field(default_factory=CarParams)

    @property
    def mode(self) -> str:
        return "track" if self.on_track else "air"

    @property
    def right(self) -> np.ndarray:
        return _cross(self.forward, self.up)

    def copy(self) -> CarState:
        out = CarState(**{k: getattr(self, k) for k in self.__dataclass_fields__})
        for k in ("position", "velocity", "forward", "up"):
            setattr(out, k, getattr(self, k).copy())
        return out


def new_car(world: World, s: float = 0.0, params: CarParams | None = None) -> CarState:
    """A car standing on the centre line at arc length s, facing forward."""
    pos, t, u = world.pose(s)
    st = CarState(pos, np.zeros(3), t, u, params=params or CarParams())
    st.s = st.checkpoint_s = world.line.wrap(s)
    return st


def place(state: CarState, world: World, s: float) -> None:
    """Put the car on the centre line at s, facing forward, standing still, on the track."""
    state.position, state.forward, state.up = world.pose(s)
    state.velocity = np.zeros(3)
    state.speed = 0.0
    state.on_track = True
    state.s = world.line.wrap(s)
    state.air_time = 0.0
    state.sliding = state.wall_contact = False


def step(state: CarState, controls: Controls, world: World, dt: float) -> list[Event]:
    """Advance the car by dt seconds; returns what happened."""
    events: list[Event] = []
    if controls.reset:
        place(state, world, state.checkpoint_s)
        events.append(Event("reset"))
        return events
    _engine(state, controls, dt, events)
    if state.on_track:
        _drive(state, controls, world, dt, events)
    else:
        _fly(state, world, dt, events)
    if state.position[1] < world.kill_height or state.air_time > world.air_timeout:
        events.append(Event("fall"))
        place(state, world, state.checkpoint_s)
        events.append(Event("reset"))
    state.speed = float(state.velocity @ state.forward)
    return events


# --- engine and tyres -----------------------------------------------------------------------
def _engine(st: CarState, ctl: Controls, dt: float, events: list[Event]) -> None:
    p = st.params
    st.boosting = bool(ctl.boost) and not st.overheated
    if st.boosting:
        st.engine_temp = min(1.0, st.engine_temp + p.heat_rate * dt)
        if st.engine_temp >= 1.0:
            st.overheated, st.boosting = True, False
            events.append(Event("overheat"))
    else:
        st.engine_temp = max(0.0, st.engine_temp - p.cool_rate * dt)
        if st.overheated and st.engine_temp < p.cool_threshold:
            st.overheated = False
            events.append(Event("cooled"))


def _drive(st: CarState, ctl: Controls, world: World, dt: float, events: list[Event]) -> None:
    p = st.params
    srf = world.surface_at(st.s)
    st.surface = srf.name
    f, u, v = st.forward, st.up, st.velocity
    r = _cross(f, u)
    vf = float(v @ f)
    # Steering: less wheel angle at speed; the heading turns no faster than grip allows.
    speed = abs(vf)
    st.steer_angle = _clamp(ctl.steer, -1.0, 1.0) * p.max_steer / (1.0 + speed / p.steer_speed)
    yaw = vf * math.tan(st.steer_angle) / p.wheelbase
    cap = p.grip * srf.turn * p.turn_slack / max(speed, 1.0)
    phi = _clamp(yaw, -cap, cap) * dt
    c, s = math.cos(phi), math.sin(phi)
    f, r = f * c + r * s, r * c - f * s
    # The velocity in the turned frame: forward speed from the engine, sideways from the tyres.
    vf, vl = float(v @ f), float(v @ r)
    vf = _longitudinal(st, ctl, srf, vf, float(f[1]) * world.gravity[1], dt)
    grip = p.grip * srf.grip * dt
    vl = vl - grip if vl > grip else vl + grip if vl < -grip else 0.0
    st.sliding = abs(vl) > 0.5
    if st.sliding:
        vf *= max(0.0, 1.0 - p.slide_drag * srf.slide_drag * abs(vl) * dt)
    st.forward, st.velocity = f, f * vf + r * vl
    st.wall_contact = False
    dist = math.sqrt(float(st.velocity @ st.velocity)) * dt
    pieces = max(1, math.ceil(dist / p.max_piece))
    for _ in range(pieces):
        if not _move_on_track(st, st.velocity * (dt / pieces), world, events):
            break
    if st.wall_contact:
        st.velocity = st.velocity * max(0.0, 1.0 - p.wall_drag * dt)


def _longitudinal(st: CarState, ctl: Controls, srf: Surface, vf: float, g_along: float,
                  dt: float) -> float:  # fmt: skip
    """New forward speed: engine, boost (and a boost pad's push), brakes (as the surface lets
    them) and reverse, gravity along the slope, drag."""
    p = st.params
    throttle = _clamp(ctl.throttle, 0.0, 1.0)
    brake = _clamp(ctl.brake, 0.0, 1.0)
    if vf > 0.5 or (vf >= -0.5 and brake == 0.0):  # forward gear
        push = throttle * p.accel * max(0.0, 1.0 - vf / p.top_speed)
        stop = brake * p.brake * srf.brake if vf > 0.5 else 0.0
    else:  # reverse gear: the brake pedal drives backwards, the throttle brakes
        push = -brake * p.reverse_accel * max(0.0, 1.0 + vf / p.reverse_top_speed)
        stop = throttle * p.brake * srf.brake
    if st.boosting:
        push += p.boost_accel * max(0.0, 1.0 - vf / p.boost_top_speed)
    if srf.push:
        push += srf.push * max(0.0, 1.0 - vf / p.boost_top_speed)
    v = vf + (push + g_along) * dt
    # Brakes and resistance pull the speed towards zero but never through it.
    stop = (stop + p.rolling + srf.rolling + p.drag * v * v) * dt
    return max(0.0, v - stop) if v > 0.0 else min(0.0, v + stop)


# --- moving on the track --------------------------------------------------------------------
def _move_on_track(st: CarState, d: np.ndarray, world: World, events: list[Event]) -> bool:
    """One piece of motion along the road; False when the car left the track."""
    p = st.params
    pos, up = st.position, st.up
    reach = max(p.probe_up, p.snap_down, p.wall_height + p.wall_radius) + 0.5
    # Pieces are short: the sphere around the piece's middle is as good as a capsule.
    half = 0.5 * math.sqrt(float(d @ d))
    ids = world.index.query_sphere(pos + 0.5 * d, half + reach)
    tris = world.index.triangles(ids, drive=True)
    if not len(tris):
        _leave(st, pos + d, events)
        return False
    kind = tris.kind
    road = kind == ROAD
    new = pos + d
    body = pos + up * p.body_height
    probe_from = new + up * p.probe_up
    probe = up * -(p.probe_up + p.snap_down)
    wall_center = new + up * p.wall_height  # the probe moves the car by millimetres at most
    # One matrix product evaluates every plane of every candidate triangle for all probes.
    proj = tris.project(np.array((body, probe_from, d, probe, wall_center)).T)
    allow = np.ones((2, len(tris)), dtype=bool)
    allow[1] = road
    move, ground = col.segment_hits(tris, np.array((body, probe_from)), np.array((d, probe)),
                                    allow, proj)  # fmt: skip
    if move is not None:
        if int(kind[move.row]) == ROAD:  # a road rises in front: drive onto it
            _stick(st, world, tris, move)
            _conform(st, keep_speed=True)
            return True
        # A wall, an underside or a cap: stop just short of it.
        back = min(move.t, 0.02 / max(math.sqrt(float(d @ d)), 1e-9))
        new = pos + d * (move.t - back)
        _hit_wall(st, tris.normal[move.row], events)
        ground = col.segment_hits(tris, (new + up * p.probe_up)[None], probe[None],
                                  road[None])[0]  # fmt: skip
        wall_center = new + up * p.wall_height
        proj = None
    if ground is None:
        ground = _probe_aside(st, tris, new, probe, road)
    if ground is None:
        _leave(st, new, events)
        return False
    _stick(st, world, tris, ground)
    if proj is None:
        proj = tris.project(wall_center[:, None])
    walls = (kind == WALL) & (tris.aux[col.LIP] == 0.0)
    wall = col.sphere_contact(tris, wall_center, p.wall_radius, walls, proj)
    if wall is not None:
        n = wall.normal - (wall.normal @ st.up) * st.up
        n_len = math.sqrt(float(n @ n))
        if n_len > 1e-6:
            n = n / n_len
            st.position = st.position + n * (wall.depth / n_len)
            _hit_wall(st, n, events)
    _conform(st, keep_speed=True)
    return True


def _probe_aside(st: CarState, tris: col.Triangles, new: np.ndarray, probe: np.ndarray,
                 road: np.ndarray) -> col.Hit | None:  # fmt: skip
    """The crest probe again, SEAM_STEP to each side and ahead and behind: the road a probe
    missed through a hairline gap (a tube's seam), or None off an edge or an end."""
    p = st.params
    start = new + st.up * p.probe_up
    r = _cross(st.forward, st.up) * SEAM_STEP
    f = st.forward * SEAM_STEP
    origins = np.array((start + r, start - r, start + f, start - f))
    deltas = np.broadcast_to(probe, origins.shape)
    allow = np.broadcast_to(road, (len(origins), len(road)))
    for hit in col.segment_hits(tris, origins, deltas, allow):
        if hit is not None:
            return hit
    return None


def _stick(st: CarState, world: World, tris: col.Triangles, hit: col.Hit) -> None:
    """Put the car on the road triangle it hit; its up is the surface's normal there: the
    centre line's up on a road flat across, the interpolated vertex normals on a curled one."""
    aux = tris.aux[:, hit.row]
    b = hit.bary
    ahead = float(b[2]) if aux[col.TYPE] == 0.0 else float(b[1] + b[2])
    i = int(aux[col.SAMPLE])
    st.position = hit.point
    if aux[col.CURVED]:
        n = b[0] * aux[col.NORMAL_A] + b[1] * aux[col.NORMAL_B] + b[2] * aux[col.NORMAL_C]
        st.up = n / math.sqrt(float(n @ n))
    else:
        st.up = world.line.up_at(i, ahead)
    st.s = world.line.s_at(i, ahead)


def _conform(st: CarState, keep_speed: bool) -> None:
    """Forward and velocity tangent to the road again (after the up turned)."""
    u = st.up
    f = st.forward - (st.forward @ u) * u
    n = math.sqrt(float(f @ f))
    if n < 1e-6:  # pointing straight into the road: take the direction of motion
        f = st.velocity - (st.velocity @ u) * u
        n = math.sqrt(float(f @ f))
        if n < 1e-9:
            f, n = _any_perpendicular(u), 1.0
    st.forward = f / n
    v = st.velocity
    speed2 = float(v @ v)
    v = v - (v @ u) * u
    if keep_speed:  # the road turned under the car: keep its speed, not just the projection
        m2 = float(v @ v)
        if m2 > 1e-18:
            v = v * math.sqrt(speed2 / m2)
    st.velocity = v


def _hit_wall(st: CarState, n: np.ndarray, events: list[Event]) -> None:
    """Deflect off a surface of normal n: bounce a little, lose speed, turn along the wall."""
    p = st.params
    v = st.velocity
    vn = float(v @ n)
    st.wall_contact = True
    if vn >= 0.0:
        return
    v = v - (1.0 + p.wall_bounce) * vn * n
    speed = math.sqrt(float(v @ v))
    if speed > 1e-9:
        v = v * (max(0.0, speed + p.wall_friction * vn) / speed)
    st.velocity = v
    fn = float(st.forward @ n)
    if fn < 0.0:
        f = st.forward - fn * n
        length = math.sqrt(float(f @ f))
        if length > 1e-6:
            st.forward = f / length
    if -vn > WALL_EVENT_SPEED:
        events.append(Event("wall", -vn))


def _leave(st: CarState, pos: np.ndarray, events: list[Event]) -> None:
    st.position = pos
    st.on_track = False
    st.air_time = 0.0
    st.sliding = False
    events.append(Event("leave"))


# --- flying ---------------------------------------------------------------------------------
def _fly(st: CarState, world: World, dt: float, events: list[Event]) -> None:
    p = st.params
    v = st.velocity + world.gravity * dt
    v = v * max(0.0, 1.0 - p.air_drag * math.sqrt(float(v @ v)) * dt)
    st.velocity = v
    st.air_time += dt
    st.wall_contact = False
    pos = st.position
    d = v * dt
    tris = world.index.triangles(world.index.query_capsule(pos, pos + d, 0.5))
    hit = col.segment_hits(tris, pos[None], d[None])[0] if len(tris) else None
    if hit is None:
        st.position = pos + d
        return
    n = tris.normal[hit.row]
    if int(tris.kind[hit.row]) == ROAD:  # landed on a road, from its driving side
        _stick(st, world, tris, hit)
        vn = float(st.velocity @ st.up)
        st.on_track = True
        _conform(st, keep_speed=False)
        speed = math.sqrt(float(st.velocity @ st.velocity))
        if speed > 1e-9 and vn < 0.0:
            st.velocity = st.velocity * (max(0.0, speed + p.landing_loss * vn) / speed)
        events.append(Event("land", -vn))
        return
    st.position = hit.point + n * 0.02
    _hit_wall(st, n, events)


# --- small vector helpers (plain floats: cheaper than numpy calls on 3-vectors) -------------
def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


def _any_perpendicular(u: np.ndarray) -> np.ndarray:
    axis = np.array((1.0, 0.0, 0.0)) if abs(float(u[0])) < 0.9 else np.array((0.0, 0.0, 1.0))
    v = _cross(u, axis)
    return v / math.sqrt(float(v @ v))


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else float(x)
