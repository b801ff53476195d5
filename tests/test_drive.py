"""`gforce drive`: the autopilot completes closed and open tracks headless (SPEC §4)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from gforce.drive import DT, TRACE_HEADER, default_time_limit, run_drive
from gforce.physics.autopilot import Autopilot
from gforce.physics.car import new_car, step
from gforce.physics.world import World
from gforce.race import Race
from gforce.track.build import TrackGeometry
from gforce.track.trackfile import load_track, save_track
from gforce.track.verify import check_track
from tests import physics_tracks as pt
from tests.track_strategies import any_tracks

SHIPPED = sorted((Path(__file__).resolve().parent.parent / "tracks").glob("*.trk"))


@pytest.fixture(scope="module")
def tracks(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tracks")
    out = {}
    for name in ("oval", "sprint", "loop", "figure_eight"):
        path = folder / f"{name}.trk"
        save_track(getattr(pt, name)(), path)
        out[name] = path
    return out


def drive_json(path, **kw):
    out, err = io.StringIO(), io.StringIO()
    code = run_drive(path, json_out=True, out=out, err=err, **kw)
    return code, json.loads(out.getvalue()), err.getvalue()


@pytest.mark.parametrize("name,laps", [("oval", 2), ("sprint", 1), ("loop", 1),
                                        ("figure_eight", 1)])  # fmt: skip
def test_completes_cleanly(tracks, name, laps):
    code, doc, err = drive_json(tracks[name], laps=laps)
    assert code == 0 and err == ""
    assert list(doc) == ["track", "completed", "laps", "falls", "resets", "steps",
                         "sim_seconds", "wall_seconds"]  # fmt: skip
    assert doc["completed"] and doc["falls"] == 0 and doc["resets"] == 0
    assert len(doc["laps"]) == laps
    for lap in doc["laps"]:
        assert set(lap) == {"time", "splits"} and len(lap["splits"]) in (2, 3)
        assert 0 < lap["splits"][0] < lap["splits"][-1] < lap["time"]
    assert doc["sim_seconds"] == pytest.approx(doc["steps"] / 120.0)
    assert doc["sim_seconds"] >= sum(lap["time"] for lap in doc["laps"])
    assert doc["wall_seconds"] > 0


def test_boost_is_faster(tracks):
    _, plain, _ = drive_json(tracks["oval"])
    code, boosted, _ = drive_json(tracks["oval"], boost=True)
    assert code == 0 and boosted["completed"] and boosted["falls"] == 0
    assert boosted["laps"][0]["time"] < plain["laps"][0]["time"]


def test_trace_has_one_row_per_step(tracks, tmp_path):
    trace = tmp_path / "trace.csv"
    code, doc, _ = drive_json(tracks["sprint"], trace_path=trace)
    assert code == 0
    text = trace.read_text()
    assert text.startswith(TRACE_HEADER)
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == doc["steps"]
    assert [int(r["step"]) for r in rows[:3]] == [1, 2, 3]
    assert {r["state"] for r in rows} <= {"track", "air", "reset"}
    assert float(rows[-1]["t"]) == pytest.approx(doc["sim_seconds"])
    assert all(abs(float(r["uy"]) - 1.0) < 0.05 for r in rows)  # a sprint with no loops
    again = tmp_path / "again.csv"
    drive_json(tracks["sprint"], trace_path=again)
    assert again.read_text() == text  # deterministic, bit for bit


def test_loop_trace_goes_upside_down(tracks, tmp_path):
    trace = tmp_path / "loop.csv"
    code, _, _ = drive_json(tracks["loop"], trace_path=trace)
    rows = list(csv.DictReader(trace.open()))
    assert code == 0 and min(float(r["uy"]) for r in rows) < -0.9
    assert all(r["state"] == "track" for r in rows[:-1])  # the last crosses the open end


def test_human_readable_output(tracks):
    out, err = io.StringIO(), io.StringIO()
    assert run_drive(tracks["oval"], laps=2, out=out, err=err) == 0
    text = out.getvalue()
    assert text.startswith("Test Oval: circuit, ")
    assert "lap 1: " in text and "lap 2: " in text and "to the previous lap" in text
    assert "completed: " in text and "falls 0, resets 0" in text


def test_bad_input_is_one_line(tmp_path):
    bad = tmp_path / "bad.trk"
    bad.write_text('{"format": "gforce-track", "version": 1}')
    for path in (tmp_path / "missing.trk", bad):
        out, err = io.StringIO(), io.StringIO()
        assert run_drive(path, out=out, err=err) == 1
        assert out.getvalue() == "" and len(err.getvalue().splitlines()) == 1


def test_not_finished_in_time_is_a_failure(tracks):
    code, doc, err = drive_json(tracks["oval"], max_sim_seconds=2.0)
    assert code == 1 and not doc["completed"] and doc["laps"] == []
    assert len(err.splitlines()) == 1 and "did not finish" in err


def autopilot_run(geom: TrackGeometry, boost: bool) -> dict:
    """One lap (or the sprint) with everything the car met counted."""
    world = World(geom)
    race = Race(geom, laps=1, countdown=0.0, line=world.line)
    car = new_car(world)
    pilot = Autopilot(geom, boost=boost)
    seen: dict[str, int] = {}
    steps, limit = 0, default_time_limit(geom.length, 1) / DT
    while not race.finished and steps < limit:
        events = step(car, pilot.controls(car), world, DT)
        race.update(car, events, DT)
        steps += 1
        for e in events:
            seen[e.kind] = seen.get(e.kind, 0) + 1
    if not geom.closed and seen.get("leave") == 1 and not car.on_track:
        del seen["leave"]  # the sprint's finish is its open end: the last step crosses it
    for k in ("overheat", "cooled"):
        seen.pop(k, None)
    return {"finished": race.finished, "events": seen}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
@pytest.mark.parametrize("boost", [False, True])
def test_shipped_tracks_clean(path, boost):
    """No falls, no resets, no wall hits, not even leaving the road."""
    got = autopilot_run(TrackGeometry(load_track(path)), boost)
    assert got == {"finished": True, "events": {}}


@pytest.mark.parametrize("make", [pt.oval, pt.figure_eight], ids=["oval", "eight"])
def test_narrow_tracks_clean(make):
    """2.5 m between the walls for a car 1.8 m wide: the autopilot keeps to the line."""
    assert autopilot_run(pt.build(make(width=2.5)), boost=True) == {"finished": True,
                                                                   "events": {}}  # fmt: skip


@settings(max_examples=6, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
@given(any_tracks)
def test_random_valid_tracks_clean(track):
    geom = TrackGeometry(track)
    if check_track(geom):  # the strategy's rare track that breaks a SPEC §3 promise
        return
    assert autopilot_run(geom, boost=True) == {"finished": True, "events": {}}
