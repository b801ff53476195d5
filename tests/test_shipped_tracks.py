"""The shipped tracks (tracks/*.trk): valid, geometry promises kept, drivable, and each has the
feature it is shipped for. tools/make_tracks.py designs them; this also checks that it still
reproduces the files byte for byte."""

from __future__ import annotations

import importlib.util
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from gforce.track.build import TrackGeometry
from gforce.track.frames import SIN45
from gforce.track.trackfile import dumps_track, load_track
from gforce.track.verify import check_track

ROOT = Path(__file__).resolve().parent.parent
TRACKS = ROOT / "tracks"
NAMES = ["default.trk", "loop.trk", "spiral.trk", "corkscrew.trk", "sprint.trk", "pipe.trk",
         "surfaces.trk"]
DECK = 0.6  # road surface to underside (game/track/sweep.py)
WALL_T = 0.6


@cache
def built(name: str) -> TrackGeometry:
    return TrackGeometry(load_track(TRACKS / name))


@cache
def centerline(name: str):
    return built(name).centerline()


def intervals(cl):
    idx = np.arange(len(cl.s))
    nxt = (idx + 1) % len(idx) if cl.closed else idx[1:]
    return idx[: len(nxt)], nxt


def curvature_vectors(cl) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dT/ds per interval, and the interval's mean right and up vectors."""
    i, j = intervals(cl)
    ds = np.linalg.norm(cl.position[j] - cl.position[i], axis=1)
    k = (cl.tangent[j] - cl.tangent[i]) / ds[:, None]
    r = cl.right[i] + cl.right[j]
    u = cl.up[i] + cl.up[j]
    return k, r / np.linalg.norm(r, axis=1)[:, None], u / np.linalg.norm(u, axis=1)[:, None]


def crossings(cl):
    """(lower, upper) sample pairs of two different parts of the track overlapping in plan."""
    p = cl.position
    plan = p[:, [0, 2]]
    d2 = ((plan[:, None] - plan[None, :]) ** 2).sum(axis=2)
    reach = (cl.width[:, None] + cl.width[None, :]) / 2 + 2 * WALL_T
    ds = np.abs(cl.s[:, None] - cl.s[None, :])
    if cl.closed:
        ds = np.minimum(ds, cl.length - ds)
    dist = np.sqrt(((p[:, None] - p[None, :]) ** 2).sum(axis=2))
    i, j = np.nonzero(np.triu((d2 < reach**2) & (ds > 2 * dist + 30.0), 1))
    swap = p[i, 1] > p[j, 1]
    return np.where(swap, j, i), np.where(swap, i, j)


# --- every shipped track ------------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_builds_and_keeps_every_geometry_promise(name):
    assert check_track(built(name)) == []


@pytest.mark.parametrize("name", NAMES)
def test_is_drivable(name):
    geom, cl = built(name), centerline(name)
    track = geom.track
    assert all(12.0 <= p.width <= 16.0 for p in track.points)
    assert min(g.samples.length for g in geom.segments) >= 20.0
    k, right, up = curvature_vectors(cl)
    assert 1.0 / np.abs(np.einsum("ij,ij->i", k, right)).max() >= 55.0  # no tight steering
    # banked into every turn: on the level, upright parts the road never leans out of a turn
    # (it leans in, or it is flat across)
    turn = k.copy()
    turn[:, 1] = 0.0  # towards the centre of the turn in plan
    size = np.linalg.norm(turn, axis=1)
    i, _ = intervals(cl)
    judged = (size > 1.0 / 500.0) & (np.abs(cl.tangent[i, 1]) < SIN45) & (cl.up[i, 1] > 0.5)
    lean = np.einsum("ij,ij->i", turn[judged], up[judged]) / size[judged]
    assert lean.min() > -0.01
    # crests gentle enough to keep the wheels down at 65 m/s: v²/R under g
    crest = -np.einsum("ij,ij->i", k, up).min()
    assert crest < 9.81 / 65.0**2
    # nothing passes through another part of the track
    lo, hi = crossings(cl)
    if len(lo):
        assert (cl.position[hi, 1] - cl.position[lo, 1]).min() >= 9.0
    # joints keep away from the 45° where the frame switches rules
    slopes = np.degrees(np.arcsin(np.abs([g.samples.tangent[0, 1] for g in geom.segments])))
    assert np.abs(slopes - 45.0).min() >= 10.0


@pytest.mark.parametrize("name", NAMES)
def test_checkpoints_are_joints_in_driving_order_spread_along_the_lap(name):
    geom = built(name)
    track = geom.track
    first_of = {seg[0]: k for k, seg in enumerate(track.segments)}
    assert 2 <= len(track.checkpoints) <= 6
    order = [first_of[i] for i in track.checkpoints]  # KeyError: not a joint
    assert order == sorted(order) and order[0] > 0
    s = [0.0] + [geom.segments[k].s_start for k in order] + [geom.length]
    assert max(np.diff(s)) < 0.45 * geom.length


@pytest.mark.parametrize("name", NAMES)
def test_the_start_is_on_a_flat_level_straight(name):
    cl = centerline(name)
    near = cl.s < 30.0
    assert np.abs(cl.tangent[near, 1]).max() < 1e-6
    assert np.abs(cl.roll[near]).max() < 1e-9
    assert np.abs(cl.tangent[near] - cl.tangent[0]).max() < 1e-6


def _make_tracks():
    spec = importlib.util.spec_from_file_location("make_tracks", ROOT / "tools" / "make_tracks.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("make_tracks", module)  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_make_tracks_reproduces_the_files_byte_for_byte():
    tool = _make_tracks()
    assert sorted(tool.TRACKS) == sorted(NAMES)
    for name, design in tool.TRACKS.items():
        assert dumps_track(design().track()).encode("utf-8") == (TRACKS / name).read_bytes(), name


# --- what each track is for ---------------------------------------------------------------------
def test_default_circuit_is_a_long_banked_figure_eight_with_a_hill_and_a_bridge():
    geom, cl = built("default.trk"), centerline("default.trk")
    assert geom.track.name == "Default Circuit" and geom.closed
    assert geom.length >= 1500.0
    assert 10.0 <= np.abs(cl.roll).max() <= 25.0
    assert np.ptp(cl.position[:, 1]) >= 10.0
    lo, hi = crossings(cl)
    assert len(lo), "no bridge: the track never crosses over itself"
    clearance = cl.position[hi, 1] - DECK * cl.up[hi, 1] - cl.position[lo, 1]
    assert clearance.min() >= 9.0
    both = np.concatenate((lo, hi))
    assert np.abs(cl.tangent[both, 1]).max() < np.sin(np.radians(8.0))  # a drivable slope
    assert np.abs(cl.roll[both]).max() < 1e-9  # and level across
    # banked both ways: a figure eight turns left and right
    assert cl.roll.min() <= -10.0 and cl.roll.max() >= 10.0


def test_loop_is_upside_down_at_the_top_and_comes_out_upright():
    geom, cl = built("loop.trk"), centerline("loop.trk")
    assert geom.closed
    top = int(np.argmax(cl.position[:, 1]))
    assert cl.position[top, 1] >= 30.0
    assert cl.up[top, 1] <= -0.99
    back = top + int(np.argmax(cl.position[top:, 1] < 0.01))  # first sample back on the ground
    assert back > top and cl.up[back, 1] >= 0.99
    ground = cl.position[:, 1] < 0.5
    assert cl.up[ground, 1].min() > np.cos(np.radians(25.0)) - 1e-6  # upright all the way round
    # the exit runs beside the entry, not into it
    below = np.flatnonzero(np.abs(cl.position[:, [0]] - cl.position[top, [0]]).ravel() < 1.0)
    lateral = cl.position[below][cl.position[below, 1] < 0.5][:, 2]
    assert np.ptp(lateral) >= 2 * cl.width.max() - 1e-6
    # the return is flat and banked
    assert np.abs(cl.roll).max() >= 10.0


def test_spiral_is_three_flat_storeys_at_least():
    cl = centerline("spiral.trk")
    ang = np.unwrap(np.arctan2(cl.tangent[:, 2], cl.tangent[:, 0]))
    assert np.abs(ang[-1] - ang[0]) >= 3 * 2 * np.pi
    assert np.abs(cl.right[:, 1]).max() < 0.01  # flat across everywhere
    assert np.abs(cl.roll).max() == 0.0
    k, right, _ = curvature_vectors(cl)
    assert 1.0 / np.abs(np.einsum("ij,ij->i", k, right)).max() >= 40.0
    lo, hi = crossings(cl)
    assert len(lo)
    assert (cl.position[hi, 1] - cl.position[lo, 1]).min() >= 9.0  # storey gap, road to road


def test_corkscrew_rolls_a_full_turn_and_back():
    geom, cl = built("corkscrew.trk"), centerline("corkscrew.trk")
    assert geom.closed
    assert cl.roll.max() - cl.roll.min() >= 360.0
    # the full turns happen on straights, not faster than 8°/m
    i, j = intervals(cl)
    rate = np.abs(cl.roll[j] - cl.roll[i]) / np.linalg.norm(cl.position[j] - cl.position[i], axis=1)
    assert rate.max() <= 8.0
    k, _, _ = curvature_vectors(cl)
    rolled = np.abs(np.abs(cl.roll[i]) - 180.0) < 90.0  # upside down-ish
    assert np.linalg.norm(k[rolled], axis=1).max() < 1e-4
    assert (cl.up[:, 1] < -0.99).any()


def test_sprint_is_an_open_run_with_bends_a_climb_and_a_descent():
    geom, cl = built("sprint.trk"), centerline("sprint.trk")
    assert not geom.closed
    assert 1000.0 <= geom.length <= 1600.0
    assert np.ptp(cl.position[:, 1]) >= 10.0
    assert cl.tangent[:, 1].max() > 0.05 and cl.tangent[:, 1].min() < -0.05
    assert cl.roll.min() <= -10.0 and cl.roll.max() >= 10.0  # banked left and right turns
