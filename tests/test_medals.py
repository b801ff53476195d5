"""Medals: thresholds over the author time, the author time computed in the background once
per track content and then read from the cache, every shipped track's time shipped with it,
and the medal times at the start of a race."""

from __future__ import annotations

import json
import threading

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce import medals, resources
from gforce.medals import Medal, medal_for_time
from gforce.track.design import from_hermite
from gforce.track.trackfile import content_hash, load_track, save_track

from .ecs_world import HeadlessGame
from .physics_tracks import oval


@pytest.fixture(autouse=True)
def fresh(tmp_path, monkeypatch):
    """An empty user folder, no times remembered, and the background allowed."""
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setenv("GFORCE_CACHE_DIR", str(tmp_path / "data" / "cache"))  # its own
    medals._times.reset()
    monkeypatch.setattr(medals._computer, "enabled", True)
    yield
    medals._computer.wait(60)
    medals._times.reset()


def test_medal_thresholds_are_fixed_margins_over_the_author_time():
    assert medal_for_time(40.0, 40.0) is Medal.GOLD
    assert medal_for_time(40.0, 42.0) is Medal.GOLD  # +5 %
    assert medal_for_time(40.0, 42.01) is Medal.SILVER
    assert medal_for_time(40.0, 46.0) is Medal.SILVER  # +15 %
    assert medal_for_time(40.0, 52.0) is Medal.BRONZE  # +30 %
    assert medal_for_time(40.0, 52.01) is None
    assert medal_for_time(None, 30.0) is None and medal_for_time(40.0, None) is None


@settings(max_examples=50)
@given(st.floats(1.0, 1000.0), st.floats(0.5, 2000.0), st.floats(0.5, 2000.0))
def test_a_faster_time_never_earns_a_lesser_medal(author, a, b):
    rank = {Medal.GOLD: 3, Medal.SILVER: 2, Medal.BRONZE: 1, None: 0}
    fast, slow = sorted((a, b))
    assert rank[medal_for_time(author, fast)] >= rank[medal_for_time(author, slow)]


def test_author_time_is_computed_once_in_the_background_then_read_from_the_cache(monkeypatch):
    track = oval(30.0, 16.0, 10.0)
    calls, release = [], threading.Event()

    def fake(t):
        calls.append(content_hash(t))
        release.wait(10)
        return 7.5

    monkeypatch.setattr(medals._computer, "run", fake)
    assert medals.ensure_author_time(track) is None
    assert medals.computing(track) and medals.author_time(track) is None
    medals.ensure_author_time(track)  # asked again while computing: still one job
    release.set()
    assert medals._computer.wait(10)
    assert medals.author_time(track) == 7.5 and not medals.computing(track)
    assert medals.medal_for(track, 7.8) is Medal.GOLD
    cached = json.loads(medals.cache_path(content_hash(track)).read_text())
    assert cached["author_time"] == 7.5

    medals._times.reset()  # a new session: the cache answers, nothing is driven
    assert medals.ensure_author_time(track) == 7.5
    wider = oval(30.0, 16.0, 11.0)  # another shape: its own time
    assert medals.author_time(wider) is None
    medals.ensure_author_time(wider)
    medals._computer.wait(10)
    assert calls == [content_hash(track), content_hash(wider)]


def test_a_damaged_cache_file_is_computed_again(monkeypatch):
    track = oval(30.0, 16.0, 10.0)
    path = medals.cache_path(content_hash(track))
    path.parent.mkdir(parents=True)
    path.write_text('{"format": "gforce-author-time", "version": 1, "author_time": "x"')
    monkeypatch.setattr(medals._computer, "run", lambda t: 9.0)
    assert medals.ensure_author_time(track) is None
    medals._computer.wait(10)
    assert medals.author_time(track) == 9.0


def test_the_background_process_drives_the_autopilot():
    straight = from_hermite([(0, 0, 0), (40, 0, 0)], [(40, 0, 0), (40, 0, 0)], [0.0, 0.0],
                            [12.0, 12.0], False, name="Straight")  # fmt: skip
    assert medals.ensure_author_time(straight) is None
    assert medals._computer.wait(60)
    author = medals.author_time(straight)
    assert author is not None and 1.5 < author < 3.0  # 40 m from standing, boosting


def test_every_shipped_track_has_an_author_time_and_medals_without_driving():
    medals.set_background(False)
    try:
        for path in resources.shipped_tracks():
            track = load_track(path)
            author = medals.author_time(track)
            assert author is not None and author > 10.0, f"{path.name}: run tools/author_times.py"
            assert medals.medal_for(track, author * 1.1) is Medal.SILVER
    finally:
        medals.set_background(True)


def test_the_race_start_shows_the_medal_times(tmp_path):
    track = oval(30.0, 16.0, 10.0)
    track_file = tmp_path / "oval.trk"
    save_track(track, track_file)
    path = medals.cache_path(content_hash(track))
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"format": "gforce-author-time", "version": 1,
                                "track_hash": content_hash(track), "author_time": 8.0}))
    game = HeadlessGame(track_file)
    game.frame()
    hud = game.res.hud.hud
    assert hud.countdown is not None
    assert hud.medals == [("AUTHOR", 8.0), ("GOLD", 8.4), ("SILVER", 8.0 * 1.15),
                          ("BRONZE", 8.0 * 1.3)]  # fmt: skip
    game.frames(240)  # after the start the row is gone
    assert game.res.hud.hud.medals is None
