"""Track file format version 2: curl and walls per point, a surface per segment.

Version-1 files load and save exactly as before; a track that uses no version-2 field is
written as version 1; every bad version-2 value is one line naming the place.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce.editor.commands import (
    AppendSegment,
    DeletePoint,
    EditRefused,
    SetCurl,
    SetSurface,
    SetWalls,
)
from gforce.track.model import SURFACES, Track, TrackError, TrackPoint, uses_version2
from gforce.track.trackfile import content_hash, dumps_track, loads_track
from gforce.track.validate import validate
from tests.fuzz import examples

TRACKS = Path(__file__).resolve().parents[1] / "tracks"
SRC = "t.trk"


def oval() -> Track:
    pts = [(0, 0, 0), (20, 0, 0), (20, 0, 40), (0, 0, 40), (-20, 0, 40), (-20, 0, 0)]
    points = [TrackPoint(tuple(float(c) for c in p)) for p in pts]
    return Track(points, [[0, 1, 2, 3], [3, 4, 5, 0]], True, "Oval", [3])


def tube_oval() -> Track:
    track = oval()
    track.points[1].curl = 180.0
    track.points[2].curl = 360.0
    track.points[4].walls = (0.0, 2.5)
    track.surfaces = ["asphalt", "ice"]
    return track


def refused(text: str) -> str:
    with pytest.raises(TrackError) as info:
        loads_track(text, SRC)
    msg = str(info.value)
    assert len(msg.splitlines()) == 1, msg
    assert msg.startswith(f"{SRC}: "), msg
    return msg[len(SRC) + 2 :]


def v2_doc() -> dict:
    return json.loads(dumps_track(tube_oval()))


@pytest.mark.parametrize("path", sorted(TRACKS.glob("*.trk")), ids=lambda p: p.name)
def test_shipped_version1_tracks_save_byte_for_byte(path):
    text = path.read_text(encoding="utf-8")
    if json.loads(text)["version"] != 1:
        pytest.skip("a version-2 track")
    track, _ = loads_track(text, path.name)
    assert not uses_version2(track)
    assert dumps_track(track) == text


def test_version2_round_trip_keeps_every_field():
    track = tube_oval()
    text = dumps_track(track)
    doc = json.loads(text)
    assert doc["version"] == 2
    assert doc["points"][2]["curl"] == 360.0
    assert doc["points"][4]["walls"] == [0.0, 2.5]
    assert "curl" not in doc["points"][0] and "walls" not in doc["points"][0]  # defaults omitted
    assert doc["segments"] == [[0, 1, 2, 3], {"points": [3, 4, 5, 0], "surface": "ice"}]
    again, warnings = loads_track(text, SRC)
    assert warnings == []
    assert again == track and dumps_track(again) == text


def test_a_version2_file_that_uses_only_defaults_is_saved_as_version1():
    doc = json.loads(dumps_track(oval()))
    doc["version"] = 2
    doc["points"][0]["curl"] = 0
    doc["points"][1]["walls"] = [1, 1]
    doc["segments"][1] = {"points": doc["segments"][1], "surface": "asphalt"}
    track, _ = loads_track(json.dumps(doc), SRC)
    assert json.loads(dumps_track(track))["version"] == 1
    assert dumps_track(track) == dumps_track(oval())


def test_version2_keys_in_a_version1_file_are_refused_with_the_reason():
    doc = json.loads(dumps_track(oval()))
    doc["points"][1]["curl"] = 90
    assert refused(json.dumps(doc)) == (
        'points[1].curl: a version-2 field in a version-1 file (it needs "version": 2)'
    )


def test_content_hash_of_version1_tracks_is_unchanged_and_sections_count():
    plain, tube = oval(), tube_oval()
    assert content_hash(plain) == "1946e556d0f82dbeac63b4fb"  # as before version 2
    assert content_hash(tube) != content_hash(plain)
    ice = oval()
    ice.surfaces = ["asphalt", "ice"]
    assert content_hash(ice) != content_hash(plain)


@pytest.mark.parametrize(
    "change, expected",
    [
        (lambda d: d["points"][1].update(curl=400),
         "points[1].curl: must be between 0 and 360, got 400"),
        (lambda d: d["points"][1].update(curl=-1),
         "points[1].curl: must be between 0 and 360, got -1"),
        (lambda d: d["points"][1].update(curl="x"), 'points[1].curl: must be a number, got "x"'),
        (lambda d: d["points"][1].update(walls=[1]),
         "points[1].walls: must be a list of 2 heights"),
        (lambda d: d["points"][1].update(walls=3), "points[1].walls: must be a list of 2 heights"),
        (lambda d: d["points"][1].update(walls=[1, 9]),
         "points[1].walls[1]: must be between 0 and 5, got 9"),
        (lambda d: d["points"][1].update(walls=[-0.5, 1]),
         "points[1].walls[0]: must be between 0 and 5, got -0.5"),
        (lambda d: d["points"][1].update(walls=[True, 1]), "points[1].walls[0]: must be a number"),
        (lambda d: d["segments"][1].update(surface="lava"),
         'segments[1].surface: must be one of asphalt, concrete, dirt, ice, boost, got "lava"'),
        (lambda d: d["segments"][1].update(surface=3), "segments[1].surface: must be one of"),
        (lambda d: d["segments"][1].pop("points"), "segments[1].points: required key missing"),
        (lambda d: d["segments"][1].update(grip=2), 'segments[1]: unknown key "grip"'),
        (lambda d: d["segments"][1].update(points="abc"),
         'segments[1]: must be a list of point indices, got "abc"'),
        (lambda d: d["segments"][1].update(points=[3, 4, 99, 0]),
         "segments[1][2]: points[99] does not exist"),
        (lambda d: d["points"][2].update(curl=float("nan")), "points[2].curl: NaN is not allowed"),
    ],
)  # fmt: skip
def test_bad_version2_values_are_one_line_naming_the_place(change, expected):
    doc = v2_doc()
    change(doc)
    assert refused(json.dumps(doc)).startswith(expected)


def test_a_segment_object_in_a_version1_file_is_refused():
    doc = json.loads(dumps_track(oval()))
    doc["segments"][1] = {"points": doc["segments"][1], "surface": "ice"}
    assert refused(json.dumps(doc)).startswith("segments[1]: must be a list of point indices")


@settings(max_examples=examples(25, 200), deadline=None)
@given(
    curls=st.lists(st.floats(0, 360), min_size=6, max_size=6),
    walls=st.lists(st.tuples(st.floats(0, 5), st.floats(0, 5)), min_size=6, max_size=6),
    surfaces=st.lists(st.sampled_from(SURFACES), min_size=2, max_size=2),
)
def test_version2_round_trip_property(curls, walls, surfaces):
    track = oval()
    for p, c, w in zip(track.points, curls, walls, strict=True):
        p.curl, p.walls = c, w
    track.surfaces = surfaces
    validate(track)
    text = dumps_track(track)
    again, _ = loads_track(text, SRC)
    assert again == track and dumps_track(again) == text
    assert (json.loads(text)["version"] == 2) == uses_version2(track)


# --- editing commands ---------------------------------------------------------------------
def test_curl_walls_and_surface_commands_undo_exactly():
    track = oval()
    before = dumps_track(track)
    cmds = [SetCurl(track, 1, 180.0), SetWalls(track, 2, (0.0, 3.0)), SetSurface(track, 1, "dirt")]
    for cmd in cmds:
        cmd.do(track)
    assert track.points[1].curl == 180.0 and track.points[2].walls == (0.0, 3.0)
    assert track.surface(1) == "dirt" and json.loads(dumps_track(track))["version"] == 2
    assert cmds[2].dirty(track) == {1}
    for cmd in reversed(cmds):
        cmd.undo(track)
    assert dumps_track(track) == before


@pytest.mark.parametrize(
    "make, reason",
    [
        (lambda t: SetCurl(t, 1, 361.0), "the curl must be 0 to 360"),
        (lambda t: SetCurl(t, 1, float("nan")), "the curl must be"),
        (lambda t: SetCurl(t, 9, 10.0), "9"),
        (lambda t: SetWalls(t, 1, (1.0, 6.0)), "wall heights must be 0 to 5"),
        (lambda t: SetWalls(t, 1, (1.0,)), "wall heights"),
        (lambda t: SetSurface(t, 1, "lava"), "unknown surface"),
        (lambda t: SetSurface(t, 5, "ice"), "segment 5 does not exist"),
    ],
)
def test_bad_section_edits_are_refused_and_change_nothing(make, reason):
    track = oval()
    before = dumps_track(track)
    with pytest.raises(EditRefused, match=reason.replace("(", r"\(")):
        make(track).do(track)
    assert dumps_track(track) == before


def test_segments_keep_their_surfaces_through_structural_edits():
    track = oval()
    track.closed = False
    track.segments = [[0, 1, 2, 3], [3, 4, 5]]
    track.checkpoints = [3]
    track.surfaces = ["ice"]
    validate(track)
    before = dumps_track(track)
    append = AppendSegment()
    append.do(track)
    assert track.surface_list() == ["ice", "asphalt", "asphalt"]  # continues its neighbour
    boost = SetSurface(track, 2, "boost")
    boost.do(track)
    delete = DeletePoint(3)  # removes the joint: the two segments become one
    delete.do(track)
    assert len(track.surfaces) == len(track.segments) == 2
    delete.undo(track)
    assert track.surface_list() == ["ice", "asphalt", "boost"]
    boost.undo(track)
    append.undo(track)
    assert dumps_track(track) == before
