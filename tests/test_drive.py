"""`gforce drive`: the autopilot completes closed and open tracks headless, through the race
simulation the game steps; its output, JSON and trace, and one-line errors."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from gforce.drive import TRACE_HEADER, clock, default_time_limit, run_drive
from gforce.files import display_name
from gforce.physics.car import Event
from gforce.sim import DT, RaceSim
from gforce.track.build import TrackGeometry
from gforce.track.trackfile import load_track, save_track
from gforce.track.verify import check_track
from tests import physics_tracks as pt
from tests.fuzz import examples
from tests.track_strategies import any_tracks

SHIPPED = sorted((Path(__file__).resolve().parent.parent / "tracks").glob("*.trk"))


@pytest.fixture(scope="module")
def tracks(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tracks")
    out = {}
    makers = {"oval": lambda: pt.oval(a=70.0, b=35.0), "sprint": pt.sprint, "loop": pt.loop,
              "figure_eight": pt.figure_eight}  # fmt: skip
    for name, make in makers.items():
        path = folder / f"{name}.trk"
        save_track(make(), path)
        out[name] = path
    return out


@pytest.fixture(scope="module")
def drives(tracks, tmp_path_factory):
    """drives(name, laps=1, boost=False) -> (code, JSON document, stderr, trace text): each
    drive runs once for the whole module (the same inputs give the same drive)."""
    folder = tmp_path_factory.mktemp("traces")
    done: dict = {}

    def get(name: str, laps: int = 1, boost: bool = False):
        key = (name, laps, boost)
        if key not in done:
            trace = folder / f"{name}-{laps}-{boost}.csv"
            code, doc, err = drive_json(tracks[name], laps=laps, boost=boost, trace_path=trace)
            done[key] = (code, doc, err, trace.read_text())
        return done[key]

    return get


def drive_json(path, **kw):
    out, err = io.StringIO(), io.StringIO()
    code = run_drive(path, json_out=True, out=out, err=err, **kw)
    return code, json.loads(out.getvalue()), err.getvalue()


def drive_text(path, **kw):
    out, err = io.StringIO(), io.StringIO()
    code = run_drive(path, out=out, err=err, **kw)
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("name,laps", [("oval", 2), ("sprint", 1), ("loop", 1),
                                        ("figure_eight", 1)])  # fmt: skip
def test_completes_cleanly(drives, name, laps):
    code, doc, err, _ = drives(name, laps)
    assert code == 0 and err == ""
    assert list(doc) == ["track", "completed", "laps", "falls", "resets", "steps",
                         "sim_seconds", "wall_seconds"]  # fmt: skip
    assert doc["completed"] and doc["falls"] == 0 and doc["resets"] == 0
    assert len(doc["laps"]) == laps
    for lap in doc["laps"]:
        assert set(lap) == {"time", "splits"} and len(lap["splits"]) in (2, 3)
        assert 0 < lap["splits"][0] < lap["splits"][-1] < lap["time"]
    assert doc["sim_seconds"] == doc["steps"] * DT
    assert doc["sim_seconds"] >= sum(lap["time"] for lap in doc["laps"])
    assert isinstance(doc["wall_seconds"], float)


def test_boost_is_faster(drives):
    plain = drives("oval", 2)[1]  # its first lap is the one-lap drive: the same steps
    code, boosted, _, _ = drives("oval", 1, True)
    assert code == 0 and boosted["completed"] and boosted["falls"] == 0
    assert boosted["laps"][0]["time"] < plain["laps"][0]["time"]


def test_trace_has_one_row_per_step(drives, tracks, tmp_path):
    code, doc, _, text = drives("sprint")
    assert code == 0
    assert text.startswith(TRACE_HEADER)
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == doc["steps"]
    assert [int(r["step"]) for r in rows[:3]] == [1, 2, 3]
    assert {r["state"] for r in rows} <= {"track", "air", "reset"}
    assert float(rows[-1]["t"]) == pytest.approx(doc["sim_seconds"])
    assert all(abs(float(r["uy"]) - 1.0) < 0.05 for r in rows)  # a sprint with no loops
    again = tmp_path / "again.csv"
    drive_json(tracks["sprint"], trace_path=again, max_sim_seconds=3.0)  # stopped early
    first = again.read_text().splitlines(keepends=True)
    assert len(first) == 1 + 360  # the header and 3 s of steps
    assert first == text.splitlines(keepends=True)[:361]  # deterministic, bit for bit


def test_loop_trace_goes_upside_down(drives):
    code, _, _, text = drives("loop")
    rows = list(csv.DictReader(io.StringIO(text)))
    assert code == 0 and min(float(r["uy"]) for r in rows) < -0.9
    assert all(r["state"] == "track" for r in rows)  # a sprint ends on its line now


def test_human_readable_output(tracks, drives):
    code, text, err = drive_text(tracks["oval"], laps=2)
    assert code == 0 and err == ""
    assert text.startswith("Test Oval: circuit, ")
    lines = text.splitlines()
    assert [ln.split(":")[0] for ln in lines[1:]] == (
        [f"  lap 1 checkpoint {i}" for i in (1, 2, 3)] + ["lap 1"]
        + [f"  lap 2 checkpoint {i}" for i in (1, 2, 3)] + ["lap 2", "completed"])  # fmt: skip
    assert "to the previous lap" in lines[8] and "to the best" in lines[8]
    assert "falls 0, resets 0" in lines[-1]
    sprint = drive_text(tracks["sprint"], max_sim_seconds=60.0)[1].splitlines()
    finish = drives("sprint")[1]["laps"][0]["time"]
    assert sprint[-2] == f"finish: {clock(finish)}"


def test_bad_input_is_one_line(tmp_path):
    bad = tmp_path / "bad.trk"
    bad.write_text('{"format": "gforce-track", "version": 1}')
    tiny = tmp_path / "tiny.trk"  # 1 mm of road: nothing to race, not a finish in one step
    points = [{"pos": [x, 0, 0], "roll": 0, "width": 12} for x in (0, 0.0003, 0.0007, 0.001)]
    tiny.write_text(json.dumps({"format": "gforce-track", "version": 1, "name": "Tiny",
                                "closed": False, "points": points,
                                "segments": [[0, 1, 2, 3]], "checkpoints": []}))  # fmt: skip
    for path in (tmp_path / "missing.trk", bad, tiny):
        out, err = io.StringIO(), io.StringIO()
        assert run_drive(path, out=out, err=err) == 1
        assert out.getvalue() == "" and len(err.getvalue().splitlines()) == 1
        assert path.name in err.getvalue()


def test_a_trace_that_cannot_be_written_is_one_line(tracks, tmp_path):
    """A full disk, a missing folder whose name holds an escape sequence, a folder: one line
    naming the file, safe to print, and exit 1."""
    targets = [tmp_path / "new\x1b[31mfolder" / "trace.csv", tmp_path]
    if Path("/dev/full").exists():
        targets.append(Path("/dev/full"))
    for target in targets:
        code, _, err = drive_text(tracks["sprint"], trace_path=target, max_sim_seconds=1.0)
        assert code == 1 and len(err.splitlines()) == 1, err
        assert err.startswith(display_name(target) + ": cannot write the trace: ")
        assert "\x1b" not in err  # the escape is shown, not sent to the terminal


def test_not_finished_in_time_is_a_failure(tracks):
    code, doc, err = drive_json(tracks["oval"], max_sim_seconds=2.0)
    assert code == 1 and not doc["completed"] and doc["laps"] == []
    assert len(err.splitlines()) == 1 and "did not finish" in err


def autopilot_run(geom: TrackGeometry, boost: bool) -> dict:
    """One lap (or the sprint) of the race simulation, with everything the car met counted."""
    sim = RaceSim(geom, laps=1, countdown=0.0, autopilot=True, boost=boost)
    seen: dict[str, int] = {}
    limit = default_time_limit(geom.length, 1) / DT
    while not sim.finished and sim.steps < limit:
        sim.step()
        for e in sim.car_events:
            seen[e.kind] = seen.get(e.kind, 0) + 1
    if not geom.closed and seen.get("leave") == 1 and sim.car_events == [Event("leave")]:
        del seen["leave"]  # the sprint's finish is its open end: the last step crosses it
    for k in ("overheat", "cooled"):
        seen.pop(k, None)
    return {"finished": sim.finished, "events": seen}


# Boost: the game's autopilot, the fastest. The sprint is driven, hit-free, by
# tests/test_game_rules.py's game-versus-drive test.
SHIPPED_DRIVES = [(p, True) for p in SHIPPED if p.stem != "sprint"]


@pytest.mark.parametrize("path,boost", SHIPPED_DRIVES,
                         ids=[f"{p.stem}-{'boost' if b else 'plain'}" for p, b in SHIPPED_DRIVES])
def test_shipped_tracks_clean(path, boost):
    """No falls, no resets, no wall hits, not even leaving the road: every shipped track with
    boost (the game's autopilot, the fastest driving)."""
    got = autopilot_run(TrackGeometry(load_track(path)), boost)
    assert got == {"finished": True, "events": {}}


def test_narrow_tracks_clean():
    """2.5 m between the walls for a car 1.8 m wide: the autopilot keeps to the line (a figure
    of eight turns both ways)."""
    assert autopilot_run(pt.build(pt.figure_eight(width=2.5)), boost=True) == {
        "finished": True, "events": {}}  # fmt: skip


@settings(max_examples=examples(1, 20), deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
@given(any_tracks)
def test_random_valid_tracks_clean(track):
    geom = TrackGeometry(track)
    if check_track(geom):  # the strategy's rare track that breaks a geometry promise
        return
    assert autopilot_run(geom, boost=True) == {"finished": True, "events": {}}
