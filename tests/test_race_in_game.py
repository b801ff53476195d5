"""The time trial inside the real game loop: the countdown holds the car at the start, then
passing a checkpoint shows its banner and its split."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


@pytest.fixture
def game(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    from gforce.app import Game
    from gforce.session import Session

    g = Game(Session.open("tracks/loop.trk"), "race", (480, 270), offscreen=True,
             autopilot=True)  # fmt: skip
    yield g
    g.close()


def car_state(g):
    import esper

    from gforce.components.car import Car

    return next(iter(esper.get_component(Car)))[1].state


def test_countdown_holds_the_car_then_the_autopilot_reaches_a_checkpoint(game):
    start = car_state(game).position.copy()
    for _ in range(20):  # 2 s of countdown
        game.frame(dt=0.1)
    assert (car_state(game).position == start).all()
    assert game.systems["hud"].hud.countdown in (1, 2, 3)
    shown = None
    for _ in range(400):
        game.frame(dt=0.1)
        if any(e["kind"] == "checkpoint" for e in game.ctx.events):
            shown = game.systems["hud"].hud
            break
    assert shown is not None, "no checkpoint within 40 s"
    assert shown.message is not None and shown.message.startswith("CP 1")
    assert shown.splits and shown.splits[0].label == "CP 1"
    assert shown.splits[0].diff is None and shown.splits[0].diff_previous is None  # first lap
    assert shown.speed > 50  # km/h: the car is racing


def test_a_sprint_ends_standing_at_the_finish(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    from gforce.app import Game
    from gforce.session import Session

    g = Game(Session.open("tracks/sprint.trk"), "race", (480, 270), offscreen=True,
             autopilot=True)  # fmt: skip
    try:
        for _ in range(900):
            g.frame(dt=0.1)
            if g.ctx.race.finished:
                break
        assert g.ctx.race.finished, "the autopilot did not finish the sprint in 90 s"
        for _ in range(30):  # three more seconds: nothing moves, nothing falls
            g.frame(dt=0.1)
        st = car_state(g)
        assert st.on_track and st.speed == 0.0
        assert [e["kind"] for e in g.ctx.events].count("finish") == 1
        assert g.systems["hud"].hud.message.startswith("FINISH")
    finally:
        g.close()


def test_hud_splits_compare_with_the_last_and_the_best_lap():
    from types import SimpleNamespace

    import numpy as np

    from gforce.gfx.scene import Hud
    from gforce.race import Lap
    from gforce.systems.race import race_hud

    race = SimpleNamespace(
        closed=True, lap_number=3, phase="racing", lap_time=25.0, countdown_number=0,
        best=Lap(39.0, [9.5, 21.0]), laps=[Lap(41.0, [10.0, 20.0]), Lap(40.0, [10.2, 20.5])],
        splits=[10.0, 20.9],
    )  # fmt: skip
    state = SimpleNamespace(speed=30.0, engine_temp=0.2, boosting=False, overheated=False,
                            position=np.zeros(3))  # fmt: skip
    hud = Hud()
    race_hud(SimpleNamespace(race=race, time=0.0), SimpleNamespace(state=state), hud)
    assert [(s.label, s.time) for s in hud.splits] == [("CP 1", 10.0), ("CP 2", 20.9)]
    assert [round(s.diff, 6) for s in hud.splits] == [0.5, -0.1]  # against the best lap
    assert [round(s.diff_previous, 6) for s in hud.splits] == [-0.2, 0.4]  # the last lap
    assert hud.best_lap == 39.0 and hud.last_lap == 40.0 and round(hud.speed, 6) == 108.0
