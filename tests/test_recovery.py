"""gforce.recovery: each game its own autosave; only a dead game's is offered, once; anything
broken in the recovery folder is one line and set aside, never a crash or a hang."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from gforce.files import WriteError
from gforce.recovery import RecoveryStore
from gforce.track.trackfile import dumps_track, load_track
from tests import disk_faults
from tests.disk_faults import temp_files

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "tracks" / "default.trk"
LOOP = ROOT / "tracks" / "loop.trk"
POSIX = pytest.mark.skipif(os.name != "posix", reason="POSIX locks and FIFOs")
disk = disk_faults.disk  # a fixture: a small tmpfs that can be filled or made read-only


@pytest.fixture
def folder(tmp_path):
    return tmp_path / "recovery"


@pytest.fixture
def track():
    return load_track(DEFAULT)


def names(stale) -> list[str]:
    return [rec.instance for rec in stale]


def test_a_live_games_autosave_is_never_offered(folder, track):
    first, second = RecoveryStore(folder), RecoveryStore(folder)
    first.write(track, "/home/me/tracks/mine.trk")
    second.write(load_track(LOOP), None)
    assert list(second.stale()) == [] and list(first.stale()) == []
    first.close()  # the first game ends without clearing: its work is offered
    stale = second.stale()
    assert names(stale) == [first.instance_id] and stale.problems == []
    rec = stale[0]
    assert (rec.track, rec.name, rec.original) == (track, "Default Circuit",
                                                   Path("/home/me/tracks/mine.trk"))
    assert rec.pid == os.getpid() and rec.written > 0
    # while the second game offers it, a third does not
    assert list(RecoveryStore(folder).stale()) == []
    second.discard(rec)
    assert list(RecoveryStore(folder).stale()) == []  # offered once
    assert list(second.stale()) == []
    second.clear()
    second.close()
    assert sorted(os.listdir(folder)) == []


def test_adopting_makes_the_restored_work_this_games_own(folder, track):
    dead = RecoveryStore(folder)
    dead.write(track, None)
    dead.close()
    game = RecoveryStore(folder)
    (rec,) = game.stale()
    game.adopt(rec)
    assert not rec.path.exists()
    assert load_track(game.path) == track
    game.close()  # this game crashes too: the restored work is still recoverable
    again = RecoveryStore(folder)
    (rec2,) = again.stale()
    assert rec2.track == track and rec2.instance == game.instance_id


def test_clear_and_close_on_a_clean_exit_leave_nothing(folder, track):
    with RecoveryStore(folder) as game:
        game.write(track, None)
        assert game.path.exists() and game.meta_path.exists() and game.lock_path.exists()
    assert os.listdir(folder) == []
    assert list(RecoveryStore(folder).stale()) == []


OTHER_GAME = textwrap.dedent("""
    import json, sys
    from gforce.recovery import RecoveryStore
    from gforce.track.trackfile import load_track
    store = RecoveryStore(sys.argv[1])
    store.write(load_track(sys.argv[2]), None)
    print(json.dumps([store.instance_id, [r.instance for r in store.stale()]]), flush=True)
    sys.stdin.readline()  # runs until killed
""")


@POSIX
def test_two_games_keep_separate_recoveries_and_a_killed_ones_is_offered_once(folder, track):
    game = RecoveryStore(folder)
    game.write(track, None)
    other = subprocess.Popen([sys.executable, "-c", OTHER_GAME, str(folder), str(LOOP)],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        other_id, other_saw = json.loads(other.stdout.readline())
        assert other_saw == []  # the other game does not offer ours
        assert list(game.stale()) == []  # nor we theirs, while it runs
        other.send_signal(signal.SIGKILL)
        other.wait()
    finally:
        other.kill()
    stale = game.stale()
    assert names(stale) == [other_id] and stale[0].name == "Loop"
    assert list(RecoveryStore(folder).stale()) == []  # a third window: already offered
    game.discard(stale[0])
    assert list(game.stale()) == [] and list(RecoveryStore(folder).stale()) == []
    assert load_track(game.path) == track  # ours untouched throughout


# --- broken files ---------------------------------------------------------------------------
ID = "g00000000000000aa"


def dead_pair(folder: Path, track_bytes: bytes | None, meta: bytes | None) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    if track_bytes is not None:
        (folder / f"{ID}.trk").write_bytes(track_bytes)
    if meta is not None:
        (folder / f"{ID}.json").write_bytes(meta)


def meta_of(original=None, time=1_700_000_000.0) -> bytes:
    return json.dumps({"format": "gforce-recovery", "version": 1, "name": "x",
                       "original": original, "time": time}).encode()  # fmt: skip


@pytest.mark.parametrize("meta, reason", [
    (b"[]", "is not a JSON object (got a list)"),
    (b"null", "is not a JSON object (got null)"),
    (b"[" * 50000 + b"]" * 50000, "is nested too deeply"),
    (b"{\"time\": \xff}", "is not UTF-8 text"),
    (b"{not json", "is not valid JSON"),
    (b'{"time": "yesterday"}', "its time is not a time"),
    (b'{"original": 3}', "its original file is not a file name"),
])  # fmt: skip
def test_a_broken_note_is_set_aside_and_its_track_still_recovered(folder, track, meta, reason):
    dead_pair(folder, dumps_track(track).encode(), meta)
    stale = RecoveryStore(folder).stale()
    assert [rec.track for rec in stale] == [track] and stale[0].original is None
    (line,) = stale.problems
    assert line.startswith(f"{folder / ID}.json: {reason}; set aside as {ID}.json.broken-")
    assert "\n" not in line
    assert any(n.startswith(f"{ID}.json.broken-") for n in os.listdir(folder))


def test_a_missing_note_does_not_hide_the_track(folder, track):
    dead_pair(folder, dumps_track(track).encode(), None)
    stale = RecoveryStore(folder).stale()
    assert [rec.track for rec in stale] == [track] and stale.problems == []
    assert stale[0].written == pytest.approx((folder / f"{ID}.trk").stat().st_mtime)


def test_a_note_without_its_track_is_set_aside(folder):
    dead_pair(folder, None, meta_of())
    stale = RecoveryStore(folder).stale()
    assert list(stale) == []
    (line,) = stale.problems
    assert line.startswith(f"{folder / ID}.json: the autosaved track it describes ({ID}.trk) "
                           f"is missing; set aside as {ID}.json.broken-")  # fmt: skip
    assert list(RecoveryStore(folder).stale().problems) == []  # reported once


@pytest.mark.parametrize("content, reason", [
    (b"\xff\xfe not utf-8", "not valid UTF-8"),
    (b"[]", "top level"),
    (b'{"format": "gforce-track", "version": 1, "name": "t", "closed": false, "points": [], '
     b'"segments": [], "checkpoints": []}', ""),
])  # fmt: skip
def test_a_track_that_fails_validation_is_set_aside(folder, content, reason):
    dead_pair(folder, content, meta_of())
    stale = RecoveryStore(folder).stale()
    assert list(stale) == []
    (line,) = stale.problems
    assert line.startswith(f"{folder / ID}.trk: ") and reason in line
    assert f"; set aside as {ID}.trk.broken-" in line
    left = os.listdir(folder)
    assert f"{ID}.trk" not in left and f"{ID}.json" not in left  # the note went with it


def test_an_oversized_autosave_is_set_aside_unread(folder):
    dead_pair(folder, None, meta_of())
    with open(folder / f"{ID}.trk", "wb") as f:
        f.truncate(16 * 1024 * 1024 + 1)  # sparse: no 16 MiB written
    stale = RecoveryStore(folder).stale()
    assert list(stale) == [] and "is larger than 16 MiB; set aside" in stale.problems[0]


@POSIX
@pytest.mark.parametrize("kind", ["fifo", "directory", "device", "symlink"])
def test_a_non_regular_file_at_the_recovery_path_is_set_aside_without_opening(folder, kind):
    """A FIFO is never opened (it would hang start-up); a link is renamed, not followed."""
    dead_pair(folder, None, meta_of())
    path = folder / f"{ID}.trk"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    elif kind == "device":
        try:
            os.mknod(path, 0o600 | 0o020000, os.makedev(1, 3))
        except PermissionError:
            pytest.skip("making a device node needs root")
    else:
        (folder.parent / "real.trk").write_text(dumps_track(load_track(DEFAULT)))
        path.symlink_to(folder.parent / "real.trk")
    stale = RecoveryStore(folder).stale()
    assert list(stale) == []
    (line,) = stale.problems
    expected = {"fifo": "a FIFO", "directory": "a directory", "device": "a device",
                "symlink": "a symlink"}[kind]  # fmt: skip
    assert line.startswith(f"{path}: is {expected}, not a regular file; set aside as ")
    if kind == "symlink":
        assert (folder.parent / "real.trk").exists()


@POSIX
def test_a_fifo_in_the_old_single_recovery_does_not_hang(tmp_path, folder):
    os.mkfifo(tmp_path / "recovery.trk")
    stale = RecoveryStore(folder).stale()
    assert list(stale) == [] and "is a FIFO, not a regular file" in stale.problems[0]


def test_a_file_where_the_recovery_folder_should_be(tmp_path, track):
    folder = tmp_path / "recovery"
    folder.write_text("not a folder")
    store = RecoveryStore(folder)
    stale = store.stale()
    assert "is a regular file, not a folder; set aside as recovery.broken-" in stale.problems[0]
    store.write(track, None)  # and now autosaving works
    assert load_track(store.path) == track


# --- the old single recovery ----------------------------------------------------------------
@pytest.mark.parametrize("meta", [None, b"[]", b"null", json.dumps({"original": "/t/x.trk",
                                                                     "time": 1e9}).encode()])
def test_the_old_recovery_is_offered_as_one_stale_autosave(tmp_path, folder, track, meta):
    (tmp_path / "recovery.trk").write_text(dumps_track(track))
    if meta is not None:
        (tmp_path / "recovery.json").write_bytes(meta)
    game = RecoveryStore(folder)
    stale = game.stale()
    assert names(stale) == ["legacy"] and stale[0].track == track
    good = meta is not None and meta.startswith(b"{")
    assert stale[0].original == (Path("/t/x.trk") if good else None)
    assert len(stale.problems) == (1 if meta in (b"[]", b"null") else 0)
    assert list(RecoveryStore(folder).stale()) == []  # offered by one game at a time
    game.adopt(stale[0])
    assert not (tmp_path / "recovery.trk").exists() and not (tmp_path / "recovery.json").exists()
    assert names(RecoveryStore(folder).stale()) == []


# --- writes that fail -----------------------------------------------------------------------
@POSIX
def test_an_autosave_on_a_full_disk_is_one_line_and_keeps_the_last(disk, track):
    game = RecoveryStore(disk.folder / "recovery")
    game.write(track, None)
    before = game.path.read_bytes()
    changed = load_track(DEFAULT)
    changed.name = "Changed " * 2000
    disk.fail("full disk")
    with pytest.raises(WriteError) as info:
        game.write(changed, None)
    assert str(info.value) == f"{game.path}: cannot write: no space left on the disk"
    assert game.path.read_bytes() == before and temp_files(disk.folder) == []
    game.clear()  # never raises, even here
    game.close()


@POSIX
def test_a_read_only_recovery_folder_still_offers_and_fails_in_one_line(disk, track):
    """A read-only mount (root ignores modes): what a crash left is still offered."""
    folder = disk.folder / "recovery"
    dead = RecoveryStore(folder)
    dead.write(track, None)
    dead.close()
    disk.fail("read-only folder")
    game = RecoveryStore(folder)
    stale = game.stale()
    assert [rec.track for rec in stale] == [track] and stale.problems == []
    with pytest.raises(WriteError) as info:
        game.write(track, None)
    assert str(info.value) == f"{game.path}: cannot write: the folder is read-only"
    game.discard(stale[0])  # cannot delete here: it will be offered again, never an error
    game.close()
    assert [rec.track for rec in RecoveryStore(folder).stale()] == [track]


def test_a_game_that_cannot_create_its_folder_gets_one_line(tmp_path, track):
    (tmp_path / "data").write_text("a file")
    game = RecoveryStore(tmp_path / "data" / "recovery")
    assert list(game.stale()) == []
    with pytest.raises(WriteError, match=r"recovery: cannot write: a part of the folder path"):
        game.write(track, None)
