"""Replays: a run raced in the headless game plays back the same car, step by step, bit for
bit (from memory and from its saved file); seeking lands on the state playing straight
through had there; a damaged file is one line; `gforce replay FILE --offscreen` renders.

One short run (the countdown and a few seconds of driving on the smallest shipped track) is
raced once for the module; the seeking property runs on a short synthetic replay."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import esper
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce import cli, resources
from gforce.components.car import Car
from gforce.intents import Key
from gforce.playback import Playback
from gforce.replay import (
    Replay,
    ReplayError,
    SaveReplay,
    WatchReplay,
    load_replay,
    loads_replay,
    user_replays_dir,
)
from gforce.sim import DT
from gforce.state import Mode
from gforce.track.build import TrackGeometry
from gforce.track.trackfile import content_hash, load_track

from .ecs_world import HeadlessGame

ROOT = Path(__file__).resolve().parent.parent
TRACK = resources.shipped_tracks_dir() / "sprint.trk"
COUNTDOWN_STEPS = 360
DRIVE_STEPS = 360  # 3 s of driving after the start


def same_car(a, b) -> bool:
    return all(np.array_equal(getattr(a, k), getattr(b, k))
               for k in a.__dataclass_fields__ if k != "params")  # fmt: skip


def the_car():
    return next(iter(esper.get_component(Car)))[1]


def held_keys(step: int) -> set[str]:
    """Full throttle, a weave left and right, a boost: inputs that change now and then."""
    keys = {"w"}
    if step % 120 < 40:
        keys.add("a" if step // 120 % 2 else "d")
    if 500 <= step < 560:
        keys.add("left shift")
    return keys


@pytest.fixture(scope="module")
def raced(tmp_path_factory):
    """The headless game raced one run; every step's car state, and the game itself."""
    data = tmp_path_factory.mktemp("data")
    old = os.environ.get("GFORCE_DATA_DIR")
    os.environ["GFORCE_DATA_DIR"] = str(data)
    game = HeadlessGame(TRACK)
    states = []
    for i in range(COUNTDOWN_STEPS + DRIVE_STEPS):
        game.res.input.held = held_keys(i)
        intents = [Key("r")] if i == COUNTDOWN_STEPS + 300 else []  # back to the start line
        game.frame(*intents, dt=DT)  # one physics step a frame
        states.append(the_car().state.copy())
    yield game, states, data
    if old is None:
        os.environ.pop("GFORCE_DATA_DIR", None)
    else:
        os.environ["GFORCE_DATA_DIR"] = old


def test_a_run_plays_back_the_same_car_every_step_from_memory_and_from_its_file(raced):
    game, states, data = raced
    replay = game.systems["replay"].last_run()
    assert replay is not None and replay.steps == len(states)
    assert replay.inputs[COUNTDOWN_STEPS + 300, 4] == 1.0  # the R press was recorded
    game.res.bus.send(SaveReplay())
    saved = sorted(user_replays_dir().glob("*.replay"))
    assert len(saved) == 1 and game.document.status.current().startswith("replay saved")
    from_file = load_replay(saved[0])
    assert np.array_equal(from_file.inputs, replay.inputs)
    # The file plays on a track of its own, with a physics world of its own.
    pb = Playback(from_file, TrackGeometry(from_file.track))
    for i, want in enumerate(states):
        pb.advance(1)
        assert same_car(pb.sim.car, want), f"step {i}: the replay left the run"
    assert pb.at_end


def test_watching_in_the_game_shows_the_run_and_pause_and_seek_hold_to_it(raced):
    game, states, _ = raced
    game.res.bus.send(WatchReplay())
    assert game.res.ui.mode is Mode.REPLAY
    for _ in range(COUNTDOWN_STEPS + 100):
        game.frame(dt=DT)
    assert same_car(the_car().state, states[COUNTDOWN_STEPS + 100 - 1])
    bar = game.res.hud.hud.replay
    assert bar.time == pytest.approx((COUNTDOWN_STEPS + 100) * DT) and not bar.paused
    assert bar.duration == pytest.approx(len(states) * DT)
    game.frame(Key("space"), dt=DT)  # pause: the car holds still
    held = the_car().state.copy()
    game.frames(10, dt=DT)
    assert same_car(the_car().state, held) and game.res.hud.hud.replay.paused
    game.frame(Key("left", shift=True), dt=DT)  # 1 s back: the car of 1 s before
    assert same_car(the_car().state, states[COUNTDOWN_STEPS + 100 - 120 - 1])
    assert game.res.hud.hud.replay.time == pytest.approx((COUNTDOWN_STEPS - 20) * DT)
    game.frame(Key("left"), dt=DT)  # 5 s back: the start, the car on its start line
    assert game.res.hud.hud.replay.time == 0.0 and same_car(the_car().state, states[0])
    game.frame(Key("c"), dt=DT)
    game.frame(Key("c"), dt=DT)  # chase, orbit, then the free camera flies on W
    assert game.res.hud.hud.replay.camera == "free"
    eye = game.res.view.camera.eye.copy()
    game.res.input.held = {"w"}
    game.frames(10, dt=0.05)
    game.res.input.held = set()
    assert np.linalg.norm(game.res.view.camera.eye - eye) > 5.0
    game.frame(Key("tab"), dt=DT)  # back to the race, from its start line
    game.frame(dt=DT)
    assert game.res.ui.mode is Mode.RACE and game.res.race.sim.steps == 0


def synthetic_replay(steps: int, seed: int = 3) -> Replay:
    track = load_track(TRACK)
    rng = np.random.default_rng(seed)
    inputs = np.zeros((steps, 5))
    inputs[:, 0] = 1.0
    inputs[:, 2] = np.repeat(rng.uniform(-1.0, 1.0, steps // 30 + 1), 30)[:steps]
    inputs[:, 3] = np.repeat(rng.integers(0, 2, steps // 60 + 1), 60)[:steps]
    return Replay(track, content_hash(track), inputs, countdown=0.5)


SYNTHETIC_STEPS = 300


@pytest.fixture(scope="module")
def straight():
    """A synthetic run played straight through (every step's car), and a second playback of
    it with keyframes every 50 steps that the examples seek about in (each from where the
    last left it), played half way first so that its later keyframes are not made yet."""
    replay = synthetic_replay(SYNTHETIC_STEPS)
    geom = TrackGeometry(replay.track)
    pb = Playback(replay, geom)
    states = [pb.sim.car.copy()]
    while not pb.at_end:
        pb.advance(1)
        states.append(pb.sim.car.copy())
    seeker = Playback(replay, geom, world=pb.sim.world, keyframe_steps=50)
    seeker.advance(SYNTHETIC_STEPS // 2)
    return seeker, states


@settings(max_examples=5, deadline=None)
@given(targets=st.lists(st.integers(0, SYNTHETIC_STEPS), min_size=1, max_size=4))
def test_seeking_anywhere_gives_the_state_straight_play_had_there(straight, targets):
    pb, states = straight
    for step in targets:
        pb.seek(step)
        assert pb.position == step and same_car(pb.sim.car, states[step])


def test_a_long_seek_forward_runs_over_several_frames_and_lands_on_the_same_state(straight):
    """Seeking past what was played simulates a bounded number of steps a frame (the game
    never freezes on End in a long replay) and ends exactly where straight play was."""
    _, states = straight
    replay = synthetic_replay(SYNTHETIC_STEPS)
    pb = Playback(replay, TrackGeometry(replay.track), keyframe_steps=50)
    calls = 0
    while not pb.seek_toward(SYNTHETIC_STEPS, 40):
        calls += 1
        assert pb.position == 40 * calls  # 40 steps a call, no more
    assert pb.position == SYNTHETIC_STEPS and same_car(pb.sim.car, states[-1])
    assert calls == SYNTHETIC_STEPS // 40


def test_a_saved_replay_reads_back_bit_for_bit():
    replay = synthetic_replay(200)
    back = loads_replay(replay.dumps())
    assert np.array_equal(back.inputs, replay.inputs) and back.track_hash == replay.track_hash
    assert (back.countdown, back.laps, back.autopilot) == (0.5, None, False)


def damaged(text: str) -> dict[str, str]:
    doc = json.loads(text)

    def variant(**changes) -> str:
        return json.dumps({**doc, **changes})

    other = load_track(resources.shipped_tracks_dir() / "loop.trk")
    return {
        "cut short": text[: len(text) // 2],
        "not JSON": "\x00\xff garbage",
        "another format": variant(format="gforce-track"),
        "a future version": variant(version=99),
        "a track edited": variant(track=doc["track"].replace("13.0", "15.5", 1)),
        "another track": variant(track_hash=content_hash(other)),
        "a steer out of range": variant(inputs=[[doc["steps"], 1.0, 0.0, 7.0, 0]]),
        "steps that do not add up": variant(steps=doc["steps"] + 1),
        "a NaN": text.replace('"countdown":0.5', '"countdown":NaN'),
        "a missing key": json.dumps({k: v for k, v in doc.items() if k != "inputs"}),
    }


def test_a_damaged_replay_file_is_one_line_naming_the_file(tmp_path, capsys):
    good = synthetic_replay(120).dumps()
    for what, text in damaged(good).items():
        path = tmp_path / "run.replay"
        path.write_bytes(text.encode("utf-8", "surrogateescape"))
        with pytest.raises(ReplayError) as err:
            load_replay(path)
            pytest.fail(f"{what}: read without a complaint")
        message = str(err.value)
        assert "\n" not in message and message.startswith(str(path)), (what, message)
    assert cli.main(["replay", str(tmp_path / "none.replay"), "--offscreen"]) == 1
    out = capsys.readouterr()
    assert out.err.count("\n") == 1 and "none.replay: no such file" in out.err


def test_gforce_replay_offscreen_renders_the_run_to_a_png(tmp_path):
    path, shot = tmp_path / "run.replay", tmp_path / "shot.png"
    synthetic_replay(240).save(path)
    env = dict(os.environ, SDL_VIDEODRIVER="offscreen", PYOPENGL_PLATFORM="egl",
               SDL_AUDIODRIVER="dummy", GFORCE_DATA_DIR=str(tmp_path / "data"))  # fmt: skip
    res = subprocess.run([sys.executable, "-m", "gforce", "replay", str(path), "--offscreen",
                          "--size", "320x180", "--frames", "5", "--screenshot", str(shot)],
                         env=env, cwd=ROOT, capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stderr
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1000
