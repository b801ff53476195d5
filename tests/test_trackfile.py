"""The gforce-track v1 file format: loading, refusing, canonical saving, atomic writes."""

from __future__ import annotations

import copy
import json
import os
import stat

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.track import trackfile
from gforce.track.model import MAX_POINTS, Track, TrackError, TrackPoint
from gforce.track.trackfile import (
    MAX_FILE_BYTES,
    dumps_track,
    load_track,
    load_track_with_warnings,
    loads_track,
    save_track,
)
from gforce.track.validate import clean_text, validate
from tests.fuzz import examples

SRC = "t.trk"


def oval() -> Track:
    """Closed: two cubic segments, G1 at the joint and across the seam, a gate at the joint."""
    pts = [(0, 0, 0), (20, 0, 0), (20, 0, 40), (0, 0, 40), (-20, 0, 40), (-20, 0, 0)]
    points = [TrackPoint(tuple(float(c) for c in p)) for p in pts]
    return Track(points, [[0, 1, 2, 3], [3, 4, 5, 0]], True, "Oval", [3])


def oval_doc() -> dict:
    return json.loads(dumps_track(oval()))


def text_of(doc: dict) -> str:
    return json.dumps(doc, indent=1)


def refused(data: bytes | str, source: str = SRC) -> str:
    """The one-line message for a refused file; it names the source first."""
    with pytest.raises(TrackError) as info:
        loads_track(data, source)
    msg = str(info.value)
    assert "\n" not in msg and len(msg.splitlines()) == 1, msg
    assert msg.startswith(f"{source}: "), msg
    return msg[len(source) + 2 :]


def refused_doc(change) -> str:
    doc = oval_doc()
    change(doc)
    return refused(text_of(doc))


# --- loading a good file ------------------------------------------------------------------
def test_load_the_canonical_text():
    track, warnings = loads_track(dumps_track(oval()), SRC)
    assert track == oval()
    assert warnings == []


def test_bytes_bytearray_and_bom_are_accepted():
    text = dumps_track(oval())
    assert loads_track(text.encode())[0] == oval()
    assert loads_track(bytearray(text.encode()))[0] == oval()
    assert loads_track(b"\xef\xbb\xbf" + text.encode())[0] == oval()


def test_integers_are_numbers_and_loaded_as_floats():
    doc = oval_doc()
    doc["points"][1] = {"pos": [20, 0, 0], "roll": 0, "width": 12}
    track, _ = loads_track(text_of(doc))
    assert track == oval()
    assert all(type(c) is float for c in track.points[1].pos)


def test_spec_example_layout_loads():
    text = """{
      "format": "gforce-track", "version": 1, "name": "Default Circuit", "closed": false,
      "points": [ {"pos": [0.0, 0.0, 0.0], "roll": 0.0, "width": 12.0},
                  {"pos": [10.0, 0.0, 0.0], "roll": 0.0, "width": 12.0},
                  {"pos": [20.0, 0.0, 0.0], "roll": 15.0, "width": 14.0} ],
      "segments": [ [0, 1], [1, 2] ],
      "checkpoints": [1]
    }"""
    track, warnings = loads_track(text)
    assert track.name == "Default Circuit" and track.checkpoints == [1] and warnings == []


# --- header, keys and types ---------------------------------------------------------------
@pytest.mark.parametrize(
    "text, expected",
    [
        ("[1]", "top level: must be a JSON object {...}, got [1]"),
        ('"track"', 'top level: must be a JSON object {...}, got "track"'),
        ("{}", "format: required key missing: not a GForce track file"),
        ('{"format": "obj"}', 'format: must be "gforce-track", got "obj"'),
        ('{"format": 1}', 'format: must be "gforce-track", got 1'),
        ('{"format": "gforce-track"}', "version: required key missing"),
        ('{"format": "gforce-track", "version": 3}', "version 3 is newer than this GForce"),
        ('{"format": "gforce-track", "version": 0}', "version: must be 1 or 2, got 0"),
        ('{"format": "gforce-track", "version": "1"}',
         'version: must be the integer 1 or 2, got "1"'),
        ('{"format": "gforce-track", "version": true}',
         "version: must be the integer 1 or 2, got true"),
        ('{"format": "gforce-track", "version": 1.0}',
         "version: must be the integer 1 or 2, got 1"),
    ],
)
def test_header(text, expected):
    assert refused(text).startswith(expected)


def test_newer_version_message():
    msg = refused('{"format": "gforce-track", "version": 3, "whatever": []}')
    assert msg == "version 3 is newer than this GForce understands (2)"


@pytest.mark.parametrize("key", ["name", "closed", "points", "segments", "checkpoints"])
def test_missing_required_key(key):
    assert refused_doc(lambda d: d.pop(key)) == f"{key}: required key missing"


@pytest.mark.parametrize(
    "key, value, expected",
    [
        ("name", 3, "name: must be a string, got 3"),
        ("closed", 1, "closed: must be true or false, got 1"),
        ("closed", "true", 'closed: must be true or false, got "true"'),
        ("points", {}, "points: must be a list of points, got an object"),
        ("segments", "0123", 'segments: must be a list of segments, got "0123"'),
        ("checkpoints", None, "checkpoints: must be a list of point indices, got null"),
    ],
)
def test_wrong_top_level_types(key, value, expected):
    assert refused_doc(lambda d: d.__setitem__(key, value)) == expected


@pytest.mark.parametrize(
    "point, expected",
    [
        ([0, 0, 0], "points[2]: must be an object"),
        ({"roll": 0, "width": 12}, "points[2].pos: required key missing"),
        ({"pos": [20, 0, 40], "width": 12}, "points[2].roll: required key missing"),
        ({"pos": [20, 0, 40], "roll": 0}, "points[2].width: required key missing"),
        ({"pos": [20, 0], "roll": 0, "width": 12}, "points[2].pos: must be a list of 3 numbers"),
        ({"pos": "20,0,40", "roll": 0, "width": 12}, "points[2].pos: must be a list of 3 numb"),
        (
            {"pos": [20, "0", 40], "roll": 0, "width": 12},
            'points[2].pos[1]: must be a number, got "',
        ),
        (
            {"pos": [20, 0, 40], "roll": True, "width": 12},
            "points[2].roll: must be a number, got t",
        ),
        (
            {"pos": [20, 0, 40], "roll": 0, "width": None},
            "points[2].width: must be a number, got n",
        ),
        (
            {"pos": [20, 0, 40], "roll": 0, "width": -3},
            "points[2].width: must be between 1 and 200",
        ),
    ],
)
def test_bad_points(point, expected):
    assert refused_doc(lambda d: d["points"].__setitem__(2, point)).startswith(expected)


def test_spec_width_message_names_the_file():
    doc = oval_doc()
    doc["points"][4]["width"] = -3
    with pytest.raises(
        TrackError, match=r"^t\.trk: points\[4\]\.width: must be between 1 and 200, got -3$"
    ):
        loads_track(text_of(doc), SRC)


@pytest.mark.parametrize(
    "change, expected",
    [
        (lambda d: d["segments"][1].__setitem__(1, "4"), "segments[1][1]: must be a point index"),
        (
            lambda d: d["segments"][1].__setitem__(1, 40),
            "segments[1][1]: points[40] does not exist",
        ),
        (lambda d: d["segments"][1].__setitem__(0, 2), "segments[1]: must start on the end of"),
        (lambda d: d["segments"][1].pop(), "segments[1]: must end on the start of segments[0]"),
        (lambda d: d["points"].append(d["points"][0]), "points[6]: not used by any segment"),
        (lambda d: d.__setitem__("checkpoints", [2]), "checkpoints[0]: points[2] is not a joint"),
        (lambda d: d["points"][4].__setitem__("pos", [-20, 3, 40]), "joint points[3] (segments[0]"),
    ],
)
def test_validation_errors_name_the_file_and_place(change, expected):
    assert refused_doc(change).startswith(expected)


# --- numbers ------------------------------------------------------------------------------
@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e999", "-1e999", "1E400"])
@pytest.mark.parametrize(
    "old, place",
    [
        ('"roll": 0.0', "points[0].roll"),
        ('"width": 12.0', "points[0].width"),
        ("[0.0, 0.0, 0.0]", "points[0].pos[0]"),
    ],
)
def test_non_finite_numbers_are_refused(token, old, place):
    text = dumps_track(oval())
    new = old.replace("0.0", token, 1) if old.startswith("[") else old.split(": ")[0] + ": " + token
    msg = refused(text.replace(old, new, 1))
    assert msg.startswith(f"{place}: {token} is not allowed")


def test_non_finite_number_in_an_extra_is_refused():
    text = dumps_track(oval()).replace('"checkpoints": [3]', '"checkpoints": [3], "x": [1, NaN]')
    assert refused(text) == "x[1]: NaN is not allowed (numbers must be finite)"


def test_huge_integers_are_refused():
    text = dumps_track(oval())
    msg = refused(text.replace('"roll": 0.0', '"roll": ' + "1" * 30, 1))
    assert msg == "points[0].roll: " + "1" * 20 + "… is not allowed (too large)"
    msg = refused(text.replace('"checkpoints": [3]', '"checkpoints": [' + "9" * 5000 + "]"))
    assert msg.startswith("checkpoints[0]:") and "too large" in msg


def test_underflow_to_zero_is_fine():
    text = dumps_track(oval()).replace('"roll": 0.0', '"roll": 1e-999', 1)
    assert loads_track(text)[0].points[0].roll == 0.0


# --- JSON syntax, encoding, duplicates ----------------------------------------------------
def test_syntax_error_has_line_and_column():
    text = dumps_track(oval()).replace(
        '"roll": 0.0, "width": 12.0}', '"roll": 0.0 "width": 12.0}', 1
    )
    line = next(i for i, s in enumerate(text.splitlines(), 1) if '0.0 "width"' in s)
    msg = refused(text)
    assert (
        msg.startswith(f"line {line} column ") and "not valid JSON: Expecting ',' delimiter" in msg
    )


@pytest.mark.parametrize("text", ["", "  \n", "{", '{"format": "gforce-track",', "{} {}", "nul"])
def test_broken_json_is_one_line(text):
    refused(text)


def test_empty_file():
    assert refused(b"") == "empty file, not a track"


def test_invalid_utf8_names_the_byte():
    data = dumps_track(oval()).encode()
    at = data.index(b"Oval")
    msg = refused(data[:at] + b"\xff\xfe" + data[at:])
    assert msg == f"byte {at} (line 4): not valid UTF-8"


def test_unpaired_surrogates_are_refused():
    text = dumps_track(oval())
    assert refused(text.replace("Oval", "O\\ud800val")) == (
        "name: contains an unpaired surrogate, not valid text"
    )
    assert refused(text.replace("Oval", "O\ud800val")).startswith("character ")
    track, _ = loads_track(text.replace("Oval", "O\\ud83d\\ude00val"))  # a proper pair
    assert track.name == "O\U0001f600val"


@pytest.mark.parametrize(
    "old, new, expected",
    [
        ('"name": "Oval"', '"name": "Oval", "name": "Other"', 'top level: duplicate key "name"'),
        ('"roll": 0.0', '"roll": 0.0, "roll": 1.0', 'points[0]: duplicate key "roll"'),
        ('"checkpoints": [3]', '"checkpoints": [3], "x": {"a": 1, "a": 2}', 'x: duplicate key "a"'),
    ],
)
def test_duplicate_keys_are_refused(old, new, expected):
    assert refused(dumps_track(oval()).replace(old, new, 1)) == expected


def test_not_text_at_all():
    assert refused(None).startswith("track data must be text or bytes")  # type: ignore[arg-type]


def test_source_with_a_line_break_stays_one_line():
    with pytest.raises(TrackError) as info:
        loads_track("[]", "bad\nname.trk")
    assert "\n" not in str(info.value)


# --- unknown keys -------------------------------------------------------------------------
def test_unknown_keys_are_kept_with_warnings():
    doc = oval_doc()
    doc["author"] = {"who": "me", "n": [1, 2.5, None]}
    doc["a\nb"] = True
    for p in doc["points"][1:4]:
        p["tag"] = "x"
    doc["points"][5]["note"] = 1
    track, warnings = loads_track(text_of(doc), SRC)
    assert warnings == [
        't.trk: unknown key "author" kept',
        't.trk: unknown key "a\\nb" kept',
        't.trk: points[1]: unknown key "tag" kept (and in 2 more points)',
        't.trk: points[5]: unknown key "note" kept',
    ]
    assert list(track.extra) == ["author", "a\nb"]
    assert track.points[2].extra == {"tag": "x"}
    again, _ = loads_track(dumps_track(track))
    assert again == track and list(again.extra) == ["author", "a\nb"]


# --- canonical text and round trips -------------------------------------------------------
def test_dumps_layout():
    track = oval()
    track.extra = {"author": "me"}
    track.points[1].extra = {"tag": [1]}
    lines = dumps_track(track).split("\n")
    assert lines[:6] == [
        "{",
        '  "format": "gforce-track",',
        '  "version": 1,',
        '  "name": "Oval",',
        '  "closed": true,',
        '  "points": [',
    ]
    assert lines[6] == '    {"pos": [0.0, 0.0, 0.0], "roll": 0.0, "width": 12.0},'
    assert lines[7] == '    {"pos": [20.0, 0.0, 0.0], "roll": 0.0, "width": 12.0, "tag": [1]},'
    assert lines[13:17] == ['  "segments": [', "    [0, 1, 2, 3],", "    [3, 4, 5, 0]", "  ],"]
    assert lines[17:] == ['  "checkpoints": [3],', '  "author": "me"', "}", ""]


def test_awkward_floats_round_trip_exactly():
    track = oval()
    rolls = [0.1, 1 / 3, 1e-300, -0.0, 5e-324, 1.2345678901234567e5]
    for p, r in zip(track.points, rolls, strict=True):
        p.roll = r
        p.width = 12.345678901234567
    text = dumps_track(track)
    again, _ = loads_track(text)
    assert again == track and dumps_track(again) == text
    assert [p.roll for p in again.points] == rolls


def test_dumps_refuses_what_json_cannot_hold():
    track = oval()
    track.extra = {"x": {1, 2}}
    with pytest.raises(TrackError, match=r"^x: cannot be written as JSON"):
        dumps_track(track)
    track.extra = {"name": "x"}
    with pytest.raises(TrackError, match="key of the format itself"):
        dumps_track(track)


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**12), 10**12)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=6),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=6,
)
extra_keys = st.text(max_size=6).filter(
    lambda k: k not in trackfile.TRACK_KEYS + trackfile.POINT_KEYS
)


@settings(max_examples=60, deadline=None)
@given(
    rolls=st.lists(st.floats(-1e6, 1e6), min_size=6, max_size=6),
    widths=st.lists(st.floats(1.0, 200.0), min_size=6, max_size=6),
    extra=st.dictionaries(extra_keys, json_values, max_size=3),
    point_extra=st.dictionaries(extra_keys, json_values, max_size=2),
    name=st.text(st.characters(exclude_categories=("Cs",)), max_size=12),
)
def test_round_trip_property(rolls, widths, extra, point_extra, name):
    track = oval()
    track.name, track.extra = name, extra
    for p, r, w in zip(track.points, rolls, widths, strict=True):
        p.roll, p.width = r, w
    track.points[3].extra = point_extra
    text = dumps_track(track)
    again, _ = loads_track(text)
    assert again == track
    assert dumps_track(again) == text


# --- limits -------------------------------------------------------------------------------
def quick(call) -> str:
    """The one-line refusal of call(); how fast it comes: benchmarks/bench_budget.py."""
    with pytest.raises(TrackError) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_file_over_16_mib_is_refused_quickly(tmp_path):
    path = tmp_path / "big.trk"
    path.write_bytes(b"\x00garbage" * (MAX_FILE_BYTES // 8 + 1))
    assert "larger than the limit of 16 MiB" in quick(lambda: load_track(path))
    assert "larger than the limit" in quick(lambda: loads_track("x" * (MAX_FILE_BYTES + 1)))


def test_ten_million_points_are_refused_quickly(tmp_path):
    path = tmp_path / "many.trk"
    with open(path, "w") as f:
        f.write('{"format": "gforce-track", "version": 1, "points": [')
        chunk = '{"pos":0},' * 100_000  # 10 million points in 100 MB
        for _ in range(100):
            f.write(chunk)
        f.write("{}]}")
    assert "larger than the limit" in quick(lambda: load_track(path))


def test_too_many_points_within_the_size_limit_are_refused_before_parsing(tmp_path):
    path = tmp_path / "many.trk"
    count = MAX_FILE_BYTES // 11 - 10  # just under the size limit
    path.write_text('{"points": [' + '{"pos": 0},' * count + "{}]}")
    assert quick(lambda: load_track(path)).endswith(
        f"points: more than {MAX_POINTS} points, not loaded"
    )


def test_escaped_pos_keys_are_counted_while_parsing(monkeypatch):
    """"p\\u006fs" is "pos" once decoded: the byte count before parsing misses it, the parser's
    own count refuses the file at the first point over the limit, before the list is built."""
    doc = oval_doc()
    point = '{"p\\u006fs": [0.0, 0.0, 0.0], "roll": 0.0, "width": 12.0}'
    text = text_of(doc).replace('"points": [', '"points": [' + (point + ",") * (MAX_POINTS + 1))
    assert text.count('"pos"') <= MAX_POINTS
    built = []
    monkeypatch.setattr(trackfile, "_build", lambda *a: built.append(a))
    assert refused(text) == f"points: more than {MAX_POINTS} points, not loaded"
    assert built == []


def test_exactly_the_point_limit_is_allowed():
    n = MAX_POINTS
    points = [TrackPoint((float(i), 0.0, 0.0)) for i in range(n)]
    segments = [[3 * k, 3 * k + 1, 3 * k + 2, 3 * k + 3] for k in range((n - 1) // 3)]
    track = Track(points, segments, False, "Long", [s[-1] for s in segments[:-1]])
    assert loads_track(dumps_track(track))[0] == track


@pytest.mark.parametrize(
    "opening", ["[", '{"a":', '{"format": "gforce-track", "version": 1, "x": [']
)
def test_deep_nesting_is_refused_quickly(tmp_path, opening):
    path = tmp_path / "deep.trk"
    path.write_text(opening * 100_000)
    assert "nested too deeply" in quick(lambda: load_track(path))


def test_moderate_nesting_in_an_extra_names_the_place():
    text = dumps_track(oval()).replace(
        '"checkpoints": [3]', '"checkpoints": [3], "x": ' + "[" * 40 + "]" * 40
    )
    assert refused(text).startswith("x" + "[0]" * 31 + ": nested too deeply (more than 32 levels)")


# --- load_track on the file system --------------------------------------------------------
def test_load_track_from_disk(tmp_path):
    path = tmp_path / "oval.trk"
    path.write_text(dumps_track(oval()).replace('"checkpoints": [3]', '"checkpoints": [3], "x": 1'))
    track, warnings = load_track_with_warnings(path)
    assert track.extra == {"x": 1}
    assert warnings == [f'{path}: unknown key "x" kept']
    assert load_track(str(path)) == track


def test_load_errors_name_the_path(tmp_path):
    missing = tmp_path / "nope.trk"
    assert quick(lambda: load_track(missing)) == f"{missing}: no such file"
    assert quick(lambda: load_track(tmp_path)) == f"{tmp_path}: is a directory, not a track file"
    bad = tmp_path / "bad.trk"
    bad.write_text("[]")
    assert quick(lambda: load_track(bad)).startswith(f"{bad}: top level:")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_is_not_read(tmp_path):
    fifo = tmp_path / "pipe.trk"
    os.mkfifo(fifo)
    assert quick(lambda: load_track(fifo)) == f"{fifo}: not a regular file"


def test_unreadable_file(tmp_path, monkeypatch):
    path = tmp_path / "secret.trk"
    path.write_text(dumps_track(oval()))

    def denied(*args, **kwargs):  # chmod 0 would not stop a test run as root
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(trackfile, "open", denied, raising=False)
    assert quick(lambda: load_track(path)) == f"{path}: permission denied"


def test_other_read_errors_name_the_path(tmp_path):
    path = str(tmp_path / "nul\0.trk")
    assert quick(lambda: load_track(path)).startswith(f"{clean_text(path)}: cannot read: ")


# --- saving -------------------------------------------------------------------------------
def listing(directory) -> set[str]:
    return {p.name for p in directory.iterdir()}


def test_save_and_load_back(tmp_path):
    path = tmp_path / "sub" / "dir" / "oval.trk"
    save_track(oval(), path)
    assert path.read_text(encoding="utf-8") == dumps_track(oval())
    assert load_track(path) == oval()
    assert listing(path.parent) == {"oval.trk"}


def test_save_keeps_the_previous_file_as_bak(tmp_path):
    path = tmp_path / "oval.trk"
    save_track(oval(), path)
    first = path.read_bytes()
    changed = oval()
    changed.name = "Changed"
    save_track(changed, path)
    assert (tmp_path / "oval.trk.bak").read_bytes() == first
    assert load_track(path) == changed
    again = oval()
    again.name = "Third"
    save_track(again, path)
    assert load_track(tmp_path / "oval.trk.bak") == changed
    assert listing(tmp_path) == {"oval.trk", "oval.trk.bak"}


def test_save_refuses_an_invalid_track_and_leaves_the_file(tmp_path):
    path = tmp_path / "oval.trk"
    save_track(oval(), path)
    before = path.read_bytes()
    bad = oval()
    bad.points[2].width = 0.5
    with pytest.raises(TrackError) as info:
        save_track(bad, path)
    assert str(info.value) == (
        f"{path}: not saved: points[2].width: must be between 1 and 200, got 0.5"
    )
    assert path.read_bytes() == before
    assert listing(tmp_path) == {"oval.trk"}


def test_save_onto_a_directory_or_under_a_file_fails_cleanly(tmp_path):
    (tmp_path / "dir.trk").mkdir()
    msg = quick(lambda: save_track(oval(), tmp_path / "dir.trk"))
    assert msg.startswith(f"{tmp_path / 'dir.trk'}: cannot save:")
    (tmp_path / "file").write_text("x")
    msg = quick(lambda: save_track(oval(), tmp_path / "file" / "oval.trk"))
    assert msg.startswith(f"{tmp_path / 'file' / 'oval.trk'}: cannot save:")
    assert listing(tmp_path) == {"dir.trk", "file"}
    assert listing(tmp_path / "dir.trk") == set()


def test_failed_replace_keeps_the_old_file_and_no_temp_files(tmp_path, monkeypatch):
    path = tmp_path / "oval.trk"
    save_track(oval(), path)
    before = path.read_bytes()
    real_replace = os.replace

    def replace(src, dst):
        if os.fspath(dst) == os.fspath(path):
            raise OSError(28, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    changed = oval()
    changed.name = "Changed"
    with pytest.raises(TrackError, match=r": cannot save: no space left on the disk$"):
        save_track(changed, path)
    assert path.read_bytes() == before
    assert (tmp_path / "oval.trk.bak").read_bytes() == before
    assert listing(tmp_path) == {"oval.trk", "oval.trk.bak"}


def test_backup_by_copy_without_hard_links(tmp_path, monkeypatch):
    path = tmp_path / "oval.trk"
    save_track(oval(), path)
    before = path.read_bytes()

    def no_links(src, dst):
        raise OSError(1, "Operation not permitted")

    monkeypatch.setattr(os, "link", no_links)
    changed = oval()
    changed.name = "Changed"
    save_track(changed, path)
    assert (tmp_path / "oval.trk.bak").read_bytes() == before
    assert load_track(path) == changed
    assert listing(tmp_path) == {"oval.trk", "oval.trk.bak"}


@pytest.mark.skipif(os.name != "posix", reason="POSIX modes and links")
def test_save_keeps_mode_and_symlink(tmp_path):
    real = tmp_path / "real.trk"
    save_track(oval(), real)
    real.chmod(0o640)
    link = tmp_path / "link.trk"
    link.symlink_to(real)
    changed = oval()
    changed.name = "Changed"
    save_track(changed, link)
    assert link.is_symlink() and load_track(real) == changed
    assert stat.S_IMODE(real.stat().st_mode) == 0o640
    assert listing(tmp_path) == {"real.trk", "real.trk.bak", "link.trk"}


def test_new_file_gets_normal_permissions(tmp_path):
    path = tmp_path / "oval.trk"
    save_track(oval(), path)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


# --- robustness property ------------------------------------------------------------------
RAW = "@@RAW@@"
RAW_TOKENS = ["NaN", "Infinity", "-Infinity", "1e999", "-1e400", "1" * 40, "9" * 5000, "1e-999"]
BASE_DOC = oval_doc()
BASE_DOC["author"] = {"who": "me"}
BASE_DOC["points"][1]["tag"] = [1, 2]


def locations(value, out=None) -> list[tuple[object, object]]:
    """Every (container, key) pair in a parsed JSON document."""
    out = [] if out is None else out
    items = value.items() if isinstance(value, dict) else enumerate(value)
    for key, item in items:
        out.append((value, key))
        if isinstance(item, (dict, list)):
            locations(item, out)
    return out


def mutate_doc(data, doc: dict) -> str:
    kind = data.draw(st.sampled_from(["delete", "replace", "raw", "dup_point", "index", "dup_key"]))
    if kind == "delete":
        dicts = [doc] + [c[k] for c, k in locations(doc) if isinstance(c[k], dict)]
        target = data.draw(st.sampled_from(dicts))
        if target:
            del target[data.draw(st.sampled_from(sorted(target)))]
    elif kind in ("replace", "raw"):
        container, key = data.draw(st.sampled_from(locations(doc)))
        container[key] = data.draw(json_values) if kind == "replace" else RAW
    elif kind == "dup_point":
        points = doc["points"]
        i = data.draw(st.integers(0, len(points) - 1))
        points.insert(data.draw(st.integers(0, len(points))), copy.deepcopy(points[i]))
    elif kind == "index":
        places = [(s, j) for s in doc["segments"] for j in range(len(s))]
        places += [(doc["checkpoints"], j) for j in range(len(doc["checkpoints"]))]
        container, j = data.draw(st.sampled_from(places))
        container[j] = data.draw(st.integers(-2, 9))
    text = json.dumps(doc, indent=data.draw(st.sampled_from([None, 2])))
    if kind == "raw":
        text = text.replace(json.dumps(RAW), data.draw(st.sampled_from(RAW_TOKENS)))
    if kind == "dup_key":
        at = data.draw(st.sampled_from([i for i, c in enumerate(text) if c == "{"]))
        key = data.draw(st.sampled_from(["format", "name", "pos", "roll", "width", "tag"]))
        text = text[: at + 1] + f'"{key}": 1, ' + text[at + 1 :]
    return text


def mutate_bytes(data, raw: bytes) -> bytes:
    kind = data.draw(st.sampled_from(["flip", "truncate", "insert"]))
    at = data.draw(st.integers(0, len(raw) - 1))
    if kind == "flip":
        return raw[:at] + bytes([raw[at] ^ data.draw(st.integers(1, 255))]) + raw[at + 1 :]
    if kind == "truncate":
        return raw[:at]
    return raw[:at] + bytes([data.draw(st.integers(0, 255))]) + raw[at:]


@settings(max_examples=examples(150, 400), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_any_single_mutation_loads_or_gives_one_line(data):
    if data.draw(st.booleans()):
        payload: bytes | str = mutate_doc(data, copy.deepcopy(BASE_DOC))
    else:
        payload = mutate_bytes(data, dumps_track(loads_track(text_of(BASE_DOC))[0]).encode())
    try:
        track, warnings = loads_track(payload, "m.trk")
    except TrackError as e:
        msg = str(e)
        assert len(msg.splitlines()) == 1 and msg.startswith("m.trk: "), msg
        assert "cannot be read (" not in msg, msg  # the catch-all means a check is missing
        return
    validate(track)
    assert all("\n" not in w for w in warnings)
    assert loads_track(dumps_track(track))[0] == track
