"""`gforce apply TRACK SCRIPT -o OUT` as a user meets it: each command does what the editor's
would, each mistake is one `SCRIPT:LINE: reason` line with exit 1 and no file written, and a
script's edits undo back to the very bytes it started from."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce import cli
from gforce.document import TrackDocument, new_track
from gforce.drive import run_drive
from gforce.editor import commands as c
from gforce.editor.pieces import InsertPiece
from gforce.editor.script import SPECS, ScriptError, ScriptRunner
from gforce.events import EventBus
from gforce.intents import Key
from gforce.state import Mode, Status
from gforce.track.trackfile import dumps_track, load_track, save_track
from gforce.track.validate import validate
from tests.ecs_world import HeadlessGame
from tests.fuzz import examples

END = (200.0, 0.0, 120.0)  # where the base track's second segment ends


def base_track():
    """The new track plus a second curve: 7 points, a joint at point 3, an open end at 6."""
    doc = TrackDocument(new_track(), None, EventBus(), Status())
    assert doc.apply(c.AppendSegment(END, order=4))
    return doc.track


@pytest.fixture
def base(tmp_path) -> Path:
    path = tmp_path / "base.trk"
    save_track(base_track(), path)
    return path


def apply(tmp_path, track, *lines, out="out.trk"):
    """Run `gforce apply` in this process on a script of these lines (dicts become JSON)."""
    script = tmp_path / "edit.jsonl"
    text = "\n".join(x if isinstance(x, str) else json.dumps(x) for x in lines)
    script.write_text(text + "\n", encoding="utf-8")
    target = tmp_path / out
    return cli.main(["apply", str(track), str(script), "-o", str(target)]), target, script


def applied(base_track_obj, command_for):
    """The track after one command made the editor's way (through a TrackDocument)."""
    doc = TrackDocument(base_track_obj, None, EventBus(), Status())
    assert doc.apply(command_for(doc.track))
    return doc.track


# --- every command ----------------------------------------------------------------------------
COMMANDS = {
    "move": ({"cmd": "move", "point": 5, "to": [190, 2, 100]},
             lambda t: c.MovePoints(t, {5: (190.0, 2.0, 100.0)})),
    "move across a joint": ({"cmd": "move", "point": 3, "to": [125, 0, 35]},
                            lambda t: c.MovePoints(t, {3: (125.0, 0.0, 35.0)})),
    "roll": ({"cmd": "roll", "point": 2, "deg": 25}, lambda t: c.SetRoll(t, 2, 25.0)),
    "width": ({"cmd": "width", "point": 4, "m": 18.5}, lambda t: c.SetWidth(t, 4, 18.5)),
    "insert in a segment": ({"cmd": "insert", "after": 1, "at": [60, 0, 2]},
                            lambda t: c.InsertPoint(1, (60.0, 0.0, 2.0))),
    "insert at the end": ({"cmd": "insert", "after": 6, "at": [260, 0, 260]},
                          lambda t: c.AppendSegment((260.0, 0.0, 260.0), order=4)),
    "delete": ({"cmd": "delete", "point": 5}, lambda t: c.DeletePoint(5)),
    "checkpoint": ({"cmd": "checkpoint", "joint": 3}, lambda t: c.ToggleCheckpoint(3)),
    "piece": ({"cmd": "piece", "kind": "hairpin", "at": -1, "radius": 30, "side": "left"},
              lambda t: InsertPiece("hairpin", 6, {"radius": 30}, "left")),
    "piece inside the track": ({"cmd": "piece", "kind": "s-bend", "at": 3},
                               lambda t: InsertPiece("s-bend", 3, {}, "right")),
    "curl": ({"cmd": "curl", "point": 2, "deg": 90}, lambda t: c.SetCurl(t, 2, 90.0)),
    "walls": ({"cmd": "walls", "point": 4, "m": [2, 0.5]},
              lambda t: c.SetWalls(t, 4, (2.0, 0.5))),
    "surface": ({"cmd": "surface", "segment": -1, "name": "ice"},
                lambda t: c.SetSurface(t, 1, "ice")),
}  # fmt: skip


@pytest.mark.parametrize("name", COMMANDS)
def test_each_command_writes_what_the_editor_command_makes(tmp_path, base, name):
    line, command_for = COMMANDS[name]
    code, out, _ = apply(tmp_path, base, line)
    assert code == 0
    expected = applied(load_track(base), command_for)
    assert out.read_text() == dumps_track(expected)
    assert out.read_text() != base.read_text()  # the command did change something


def test_negative_indices_count_from_the_end(tmp_path, base):
    _, by_end, _ = apply(tmp_path, base, {"cmd": "roll", "point": -2, "deg": 7}, out="a.trk")
    _, by_index, _ = apply(tmp_path, base, {"cmd": "roll", "point": 5, "deg": 7}, out="b.trk")
    assert by_end.read_bytes() == by_index.read_bytes()
    assert load_track(by_end).points[5].roll == 7.0


def test_indices_are_those_of_the_track_before_each_line(tmp_path, base):
    """After an insert after point 1 the old point 2 is point 3: the next line's 3 means it."""
    code, out, _ = apply(tmp_path, base, {"cmd": "insert", "after": 1, "at": [60, 0, 2]},
                         {"cmd": "width", "point": 3, "m": 20})  # fmt: skip
    assert code == 0
    track = load_track(out)
    assert track.points[3].pos == (80.0, 0.0, 10.0) and track.points[3].width == 20.0


def test_close_open_undo_redo_on_a_new_track(tmp_path):
    code, out, _ = apply(tmp_path, "new", {"cmd": "insert", "after": -1, "at": [200, 0, 120]},
                         {"cmd": "insert", "after": -1, "at": [150, 0, 250]},
                         {"cmd": "insert", "after": -1, "at": [0, 0, 200]},
                         {"cmd": "close"}, {"cmd": "open"}, {"cmd": "undo"},
                         {"cmd": "roll", "point": 1, "deg": 5}, {"cmd": "undo"},
                         {"cmd": "redo"}, out="loop.trk")  # fmt: skip
    assert code == 0
    track = load_track(out)
    assert track.closed and len(track.segments) == 5 and track.points[1].roll == 5.0
    assert track.name == "loop"  # a new track is named after its file, as save-as names it
    assert cli.main(["check", str(out)]) == 0


def test_an_empty_script_writes_the_track_as_it_was(tmp_path, base):
    code, out, _ = apply(tmp_path, base, "", "   ")
    assert code == 0 and out.read_bytes() == base.read_bytes()


# --- every refusal ----------------------------------------------------------------------------
GOOD = {"cmd": "roll", "point": 1, "deg": 3}
REFUSALS = {
    "bad JSON": ('{"cmd": "roll", "point": 1,', "not JSON: "),
    "NaN": ('{"cmd": "roll", "point": 1, "deg": NaN}', "NaN is not a number JSON allows"),
    "not an object": ("[1, 2]", "a line is one JSON object, not [1, 2]"),
    "no cmd": ({"point": 1}, 'no "cmd" field'),
    "unknown cmd": ({"cmd": "spin"}, 'unknown command "spin" (the commands: move, roll'),
    "cmd not a string": ({"cmd": ["roll"]}, 'unknown command ["roll"]'),
    "missing field": ({"cmd": "move", "point": 1}, '"move" needs the field "to"'),
    "unknown field": ({"cmd": "roll", "point": 1, "deg": 3, "dge": 3},
                      '"roll" has no field "dge"'),
    "duplicate field": ('{"cmd": "roll", "point": 1, "point": 2, "deg": 1}',
                        '"point" is given twice'),
    "index not whole": ({"cmd": "roll", "point": 1.5, "deg": 3},
                        '"point" must be a whole number, got 1.5'),
    "index a bool": ({"cmd": "delete", "point": True},
                     '"point" must be a whole number, got true'),
    "number a string": ({"cmd": "width", "point": 1, "m": "wide"},
                        '"m" must be a number, got "wide"'),
    "short position": ({"cmd": "move", "point": 1, "to": [1, 2]},
                       '"to" must be a list of 3 numbers'),
    "point out of range": ({"cmd": "roll", "point": 7, "deg": 3},
                           "there is no point 7: the track has 7 points (0 to 6, or -7 to -1)"),
    "negative out of range": ({"cmd": "delete", "point": -8}, "there is no point -8"),
    "not a joint": ({"cmd": "checkpoint", "joint": 2}, "point 2 is not a joint"),
    "start line": ({"cmd": "checkpoint", "joint": 0}, "point 0 is the start/finish line"),
    "width out of range": ({"cmd": "width", "point": 1, "m": 500}, "the width must be 1 to 200 m"),
    "refused geometry": ({"cmd": "move", "point": 5, "to": [100, 0, -20]}, "refused: segments[1]"),
    "refused close": ({"cmd": "close"}, "refused: "),
    "unknown piece": ({"cmd": "piece", "kind": "ramp", "at": -1}, "there is no piece 'ramp'"),
    "piece parameter out of range": ({"cmd": "piece", "kind": "loop", "at": -1, "radius": 2},
                                     "a loop's radius must be 8 to 100"),
    "piece parameter unknown": ({"cmd": "piece", "kind": "loop", "at": -1, "turns": 2},
                                "a loop has no 'turns'"),
    "piece side": ({"cmd": "piece", "kind": "loop", "at": -1, "side": "up"},
                   'the side of a piece is "right" or "left"'),
    "piece kind not a string": ({"cmd": "piece", "kind": ["loop"], "at": -1},
                                '"kind" must be a string, got ["loop"]'),
    "piece not at a joint": ({"cmd": "piece", "kind": "loop", "at": 2}, "not a joint"),
    "curl out of range": ({"cmd": "curl", "point": 1, "deg": 400},
                          "the curl must be 0 to 360 degrees"),
    "walls not a pair": ({"cmd": "walls", "point": 1, "m": [1, 2, 3]},
                         '"m" must be a list of 2 numbers'),
    "unknown surface": ({"cmd": "surface", "segment": 0, "name": "lava"},
                        "unknown surface 'lava' (one of asphalt"),
    "segment out of range": ({"cmd": "surface", "segment": 2, "name": "ice"},
                             "there is no segment 2: the track has 2 segments"),
    "open an open track": ({"cmd": "open"}, "the track is already open"),
    "undo with no history": ({"cmd": "undo"}, "nothing to undo"),
    "redo with nothing undone": ({"cmd": "redo"}, "nothing to redo"),
}  # fmt: skip


@pytest.mark.parametrize("name", REFUSALS)
def test_each_refusal_is_one_line_exit_1_and_nothing_written(tmp_path, base, capsys, name):
    bad, reason = REFUSALS[name]
    first = {"cmd": "roll", "point": 2, "deg": 1}
    if name.startswith("undo") or name.startswith("redo"):
        first = "   "  # a blank line: the bad one is still line 3, with no history before it
    code, out, script = apply(tmp_path, base, first, "", bad, GOOD)
    lines = capsys.readouterr().err.splitlines()
    assert code == 1 and not out.exists()
    assert len(lines) == 1 and lines[0].startswith(f"{script}:3: "), lines
    assert reason in lines[0]


def test_windows_line_ends_and_a_byte_order_mark_keep_the_line_numbers(tmp_path, base, capsys):
    script = tmp_path / "dos.jsonl"
    script.write_bytes(b"\xef\xbb\xbf" + json.dumps(GOOD).encode() + b"\r\n\r\n"
                       + b'{"cmd": "roll", "point": 70, "deg": 1}\r\n')  # fmt: skip
    assert cli.main(["apply", str(base), str(script), "-o", str(tmp_path / "o.trk")]) == 1
    assert capsys.readouterr().err.startswith(f"{script}:3: there is no point 70")


def test_a_refused_script_leaves_an_existing_output_untouched(tmp_path, base, capsys):
    out = tmp_path / "out.trk"
    out.write_bytes(b"what was there")
    code, _, _ = apply(tmp_path, base, GOOD, {"cmd": "delete", "point": 99})
    assert code == 1 and out.read_bytes() == b"what was there"
    assert not (tmp_path / "out.trk.bak").exists()


@pytest.mark.parametrize("problem", ["no such track", "no such script", "not UTF-8", "bad track"])
def test_unreadable_inputs_are_one_line_and_exit_1(tmp_path, base, capsys, problem):
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps(GOOD) + "\n")
    track = base
    if problem == "no such track":
        track = tmp_path / "missing.trk"
    elif problem == "no such script":
        script = tmp_path / "missing.jsonl"
    elif problem == "not UTF-8":
        script.write_bytes(json.dumps(GOOD).encode() + b"\n\xff\xfe\n")
    else:
        track = tmp_path / "broken.trk"
        track.write_text("{}")
    out = tmp_path / "out.trk"
    assert cli.main(["apply", str(track), str(script), "-o", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and not out.exists()
    named = script if problem in ("no such script", "not UTF-8") else track
    assert err[0].startswith(str(named)), err
    if problem == "not UTF-8":
        assert err[0] == f"{script}:2: not UTF-8 text"


def test_an_output_that_cannot_be_written_is_one_line_and_exit_1(tmp_path, base, capsys):
    folder = tmp_path / "taken"
    folder.mkdir()
    code, _, _ = apply(tmp_path, base, GOOD, out="taken")
    err = capsys.readouterr().err.splitlines()
    assert code == 1 and len(err) == 1 and err[0].startswith(f"{folder}: cannot save: ")
    assert folder.is_dir() and not any(folder.iterdir())


@pytest.mark.parametrize("argv", [["apply"], ["apply", "new", "s.jsonl"],
                                  ["apply", "new", "-o", "x.trk"]])  # fmt: skip
def test_usage_errors_exit_2(argv, capsys):
    assert cli.main(argv) == 2
    assert capsys.readouterr().err.startswith("usage: gforce")


# --- the README's example ----------------------------------------------------------------------
ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "docs" / "examples" / "circuit.jsonl"


def test_the_readme_example_builds_a_circuit_the_autopilot_completes(tmp_path, capsys):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    shown = readme.split("### Scripted edits")[1].split("```jsonl\n")[1].split("```")[0]
    assert shown == EXAMPLE.read_text(encoding="utf-8")  # the README shows the file tested
    out = tmp_path / "circuit.trk"
    assert cli.main(["apply", "new", str(EXAMPLE), "-o", str(out)]) == 0
    assert cli.main(["check", str(out)]) == 0
    track = load_track(out)
    assert track.closed and track.name == "circuit" and len(track.checkpoints) == 1
    assert max(p.pos[1] for p in track.points) > 30.0  # over the top of the loop
    assert max(p.roll for p in track.points) >= 360.0  # a whole turn of the corkscrew
    capsys.readouterr()
    assert run_drive(out, boost=True) == 0  # the game's autopilot: it boosts
    assert "completed" in capsys.readouterr().out


# --- a script and the keys give the same file -------------------------------------------------
def hold(game: HeadlessGame, key: str, frames: int) -> None:
    """Press a key, keep it down for some frames, let go (as a player holds A/D or W/S)."""
    game.res.input.held.add(key)
    game.frame(Key(key))
    game.frames(frames)
    game.res.input.held.discard(key)
    game.frames(2)


def test_the_keys_and_a_script_make_the_same_file(tmp_path, base):
    game = HeadlessGame(base, mode=Mode.EDITOR)
    for _ in range(4):
        game.key("]")  # select point 3, the joint
    game.key("c")  # a checkpoint on it
    game.key("]")  # point 4
    hold(game, "d", 40)  # roll
    game.key("]")  # point 5
    game.key("delete")
    for _ in range(3):
        game.key("[")  # back to point 2
    hold(game, "w", 40)  # wider
    track = game.document.track
    assert track.checkpoints == [3] and len(track.points) == 6
    roll, width = track.points[4].roll, track.points[2].width
    assert roll > 0.0 and width > 14.0
    code, out, _ = apply(tmp_path, base, {"cmd": "checkpoint", "joint": 3},
                         {"cmd": "roll", "point": 4, "deg": roll},
                         {"cmd": "delete", "point": 5},
                         {"cmd": "width", "point": 2, "m": width})  # fmt: skip
    assert code == 0
    assert out.read_text() == dumps_track(track)


# --- undoing a random script gives back the original file -------------------------------------
def _lines(draw) -> list[dict]:
    idx = st.integers(-9, 9)
    coord = st.floats(-60, 60, allow_nan=False).map(lambda v: round(v, 2))
    pos = st.tuples(coord, st.just(0.0), coord)
    def shifted(p):  # noqa: E306
        return [p[0] + 100.0, p[1], p[2] + 40.0]
    one = st.one_of(
        st.builds(lambda i, p: {"cmd": "move", "point": i, "to": shifted(p)}, idx, pos),
        st.builds(lambda i, r: {"cmd": "roll", "point": i, "deg": r}, idx, st.integers(-90, 90)),
        st.builds(lambda i, w: {"cmd": "width", "point": i, "m": w}, idx, st.integers(6, 30)),
        st.builds(lambda i, p: {"cmd": "insert", "after": i, "at": shifted(p)}, idx, pos),
        st.builds(lambda i: {"cmd": "delete", "point": i}, idx),
        st.builds(lambda i: {"cmd": "checkpoint", "joint": i}, idx),
        st.just({"cmd": "close"}),
        st.just({"cmd": "open"}),
    )
    return draw(st.lists(one, min_size=1, max_size=8))


@settings(max_examples=examples(4, 100), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(data=st.data())
def test_undoing_every_line_of_a_random_script_gives_back_the_file(tmp_path, base, data):
    """Random edits, the refused ones dropped (as a user would fix them), then one undo per
    step the history holds: the output is the input, byte for byte; redoing them all gives
    the edited file again."""
    lines = _lines(data.draw)
    doc = TrackDocument(load_track(base), None, EventBus(), Status())
    runner = ScriptRunner(doc)
    kept = []
    for n, line in enumerate(lines, 1):
        try:
            runner.run_line(json.dumps(line), n)
        except ScriptError:
            continue
        kept.append(line)
    edited = dumps_track(doc.track)
    steps = 0
    while doc.stack.can_undo():
        doc.undo()
        steps += 1
    assert steps <= len(kept)
    code, out, _ = apply(tmp_path, base, *kept, *[{"cmd": "undo"}] * steps, out="undone.trk")
    assert code == 0 and out.read_bytes() == base.read_bytes()
    code, out, _ = apply(tmp_path, base, *kept, *[{"cmd": "undo"}] * steps,
                         *[{"cmd": "redo"}] * steps, out="redone.trk")  # fmt: skip
    assert code == 0 and out.read_text() == edited


# --- any line at all: run, or refused in one line ---------------------------------------------
ANY_VALUE = st.one_of(
    st.integers(-10, 10), st.floats(-500, 500), st.booleans(), st.none(),
    st.lists(st.floats(-300, 300), min_size=2, max_size=3),
    st.sampled_from(["loop", "corkscrew", "helix", "hairpin", "jump", "s-bend", "left", "ice"]),
    st.lists(st.integers(), max_size=2), st.dictionaries(st.text(max_size=2), st.integers()),
)  # fmt: skip
FIELDS = ("point", "to", "deg", "m", "after", "at", "joint", "kind", "side", "segment", "name",
          "radius", "turns", "length", "bank")  # fmt: skip


@st.composite
def any_line(draw) -> dict:
    """A command with every field it needs (any JSON value in each), sometimes more."""
    name = draw(st.sampled_from(list(SPECS)))
    line = {"cmd": name, **{f: draw(ANY_VALUE) for f in SPECS[name].required}}
    line.update(draw(st.dictionaries(st.sampled_from(FIELDS), ANY_VALUE, max_size=2)))
    return line


@settings(max_examples=examples(12, 500), deadline=None)
@given(st.lists(any_line(), min_size=1, max_size=4))
def test_any_line_runs_or_is_refused_in_one_line_and_the_track_stays_valid(lines):
    doc = TrackDocument(base_track(), None, EventBus(), Status())
    runner = ScriptRunner(doc, "s.jsonl")
    for n, line in enumerate(lines, 1):
        before = doc.track.copy()
        try:
            runner.run_line(json.dumps(line), n)
        except ScriptError as err:
            assert str(err).startswith(f"s.jsonl:{n}: ") and "\n" not in str(err)
            assert doc.track == before  # a refused line changes nothing
        validate(doc.track)
