"""gforce.files: the one atomic writer, the user's folders, names safe to print and to save.

Every writer of the game is tried here against real faults (a full tmpfs, a read-only mount):
tracks through save_track, exports through export_track, and write_atomic itself. The
recovery, the records and the desktop entry have their own files (test_recovery,
test_records_io, test_cli).
"""

from __future__ import annotations

import os
import random
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import textwrap
import time
import unicodedata
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce import files, resources
from gforce.files import WriteError, display_name, safe_track_name, track_name_problem
from gforce.files import write_atomic as write
from gforce.track.build import TrackGeometry
from gforce.track.export import export_track
from gforce.track.model import TrackError
from gforce.track.trackfile import load_track, save_track
from tests import disk_faults
from tests.disk_faults import FAULTS, temp_files

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "tracks" / "default.trk"
POSIX = pytest.mark.skipif(os.name != "posix", reason="POSIX files")
disk = disk_faults.disk  # a fixture: a small tmpfs that can be filled or made read-only


def one_line(err: BaseException) -> str:
    text = str(err)
    assert "\n" not in text and "Traceback" not in text and text.isprintable(), text
    return text


def listing(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


# --- writing --------------------------------------------------------------------------------
def test_writes_new_files_with_their_folders_and_keeps_bak(tmp_path):
    target = tmp_path / "a" / "b" / "x.txt"
    assert write(target, "one", backup=True) == target
    assert target.read_text() == "one" and listing(target.parent) == {"x.txt"}
    write(target, b"two", backup=True)
    assert target.read_text() == "two" and (target.parent / "x.txt.bak").read_text() == "one"
    write(target, "three")  # without backup the .bak is left as it was
    assert (target.parent / "x.txt.bak").read_text() == "one"
    assert listing(target.parent) == {"x.txt", "x.txt.bak"}


@POSIX
def test_a_symlink_to_a_file_writes_the_file_and_keeps_the_link(tmp_path):
    real = tmp_path / "real.trk"
    real.write_text("old")
    link = tmp_path / "link.trk"
    link.symlink_to("real.trk")
    assert write(link, "new", backup=True) == real
    assert link.is_symlink() and real.read_text() == "new"
    assert (tmp_path / "real.trk.bak").read_text() == "old"


def not_regular(tmp: Path) -> dict[str, Path]:
    """Everything write_atomic must refuse, made in a short folder (socket paths are short)."""
    made = {}
    os.mkfifo(tmp / "fifo")
    made["a FIFO"] = tmp / "fifo"
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp / "sock"))
    sock.close()
    made["a socket"] = tmp / "sock"
    (tmp / "dir").mkdir()
    made["a directory"] = tmp / "dir"
    try:  # our own device node (never /dev/null: a bug here must not break the machine)
        os.mknod(tmp / "dev", stat.S_IFCHR | 0o600, os.makedev(1, 3))
        made["a device"] = tmp / "dev"
    except PermissionError:
        pass
    for kind, path in list(made.items()):
        link = tmp / f"link-to-{path.name}"
        link.symlink_to(path)
        made[f"a symlink to {kind}"] = link
    return made


@POSIX
def test_refuses_fifos_devices_sockets_directories_and_links_to_them():
    with tempfile.TemporaryDirectory(dir="/tmp") as name:
        tmp = Path(name)
        cases = not_regular(tmp)
        before = {p.name: p.lstat() for p in tmp.iterdir()}
        for kind, path in cases.items():
            with pytest.raises(WriteError) as info:
                write(path, "data", backup=True)
            msg = one_line(info.value)
            assert msg.startswith(f"{path}: cannot write: ") and kind in msg, msg
            assert msg.endswith("not a regular file") or msg.endswith("not to a regular file")
            with pytest.raises(TrackError, match=f"^{path}: cannot save: .*{kind}"):
                save_track(load_track(DEFAULT), path)
        after = {p.name: p.lstat() for p in tmp.iterdir()}
        assert after.keys() == before.keys()  # nothing created, no temp file
        for name_, info_ in before.items():  # and nothing replaced
            assert (after[name_].st_ino, after[name_].st_mode) == (info_.st_ino, info_.st_mode)


def test_dev_full_is_refused_and_stays_a_device():
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with pytest.raises(WriteError, match=r"^/dev/full: cannot write: is a device"):
        write("/dev/full", "x")
    assert stat.S_ISCHR(os.lstat("/dev/full").st_mode)


@POSIX
def test_a_dangling_symlink_is_refused_and_makes_no_folders(tmp_path):
    link = tmp_path / "link.trk"
    link.symlink_to(tmp_path / "nowhere" / "deep" / "x.trk")
    with pytest.raises(WriteError) as info:
        write(link, "data")
    assert one_line(info.value) == (
        f"{link}: cannot write: is a symlink to a missing file ({tmp_path}/nowhere/deep/x.trk)")
    with pytest.raises(TrackError, match="cannot save: is a symlink to a missing file"):
        save_track(load_track(DEFAULT), link)
    assert listing(tmp_path) == {"link.trk"}


@POSIX
def test_a_bak_that_is_not_a_regular_file_is_named_and_blocks_nothing_else(tmp_path):
    target = tmp_path / "oval.trk"
    target.write_text("old")
    (tmp_path / "oval.trk.bak").mkdir()
    with pytest.raises(WriteError) as info:
        write(target, "new", backup=True)
    assert one_line(info.value) == (f"{target}: cannot write: its backup oval.trk.bak is a "
                                    "directory, not a regular file (move it away to save)")
    with pytest.raises(TrackError, match="cannot save: its backup oval.trk.bak is a directory"):
        save_track(load_track(DEFAULT), target)
    assert target.read_text() == "old" and listing(tmp_path) == {"oval.trk", "oval.trk.bak"}
    write(target, "new")  # without a backup it saves
    assert target.read_text() == "new"


def test_a_file_where_a_folder_should_be(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(WriteError) as info:
        write(tmp_path / "file" / "x.trk", "data")
    assert one_line(info.value).endswith("a part of the folder path is a file, not a folder")
    assert listing(tmp_path) == {"file"}


@POSIX
@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="needs root")
def test_a_file_root_saves_for_a_user_stays_the_users(tmp_path):
    target = tmp_path / "theirs.trk"
    target.write_text("old")
    os.chown(target, 4321, 4321)
    target.chmod(0o640)
    save_track(load_track(DEFAULT), target)
    info = target.stat()
    assert (info.st_uid, info.st_gid, stat.S_IMODE(info.st_mode)) == (4321, 4321, 0o640)
    assert load_track(target) == load_track(DEFAULT)


def test_new_files_get_the_usual_mode(tmp_path):
    umask = os.umask(0o022)
    try:
        write(tmp_path / "x", "data")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "x").stat().st_mode) == 0o644


@POSIX
@pytest.mark.parametrize("fault", FAULTS)
def test_every_writer_survives_a_full_disk_and_a_read_only_folder(disk, fault):
    """save_track, export_track and write_atomic: one line, target unchanged, no temp left."""
    track = load_track(DEFAULT)
    geom = TrackGeometry(track)
    saved, exported, plain = disk.folder / "t.trk", disk.folder / "t.json", disk.folder / "p"
    save_track(track, saved)
    export_track(geom, exported)
    write(plain, "old")
    before = {p: p.read_bytes() for p in (saved, exported, plain)}
    changed = load_track(DEFAULT)
    changed.name = "Changed " * 500  # bigger than what is left
    disk.fail(fault)
    reason = "no space left on the disk" if fault == "full disk" else "the folder is read-only"
    with pytest.raises(TrackError) as info:
        save_track(changed, saved)
    assert one_line(info.value) == f"{saved}: cannot save: {reason}"
    with pytest.raises(WriteError) as info:
        export_track(TrackGeometry(changed), exported)
    assert one_line(info.value) == f"{exported}: cannot write: {reason}"
    with pytest.raises(WriteError) as info:
        write(plain, "new " * 100000, backup=True)
    assert one_line(info.value) == f"{plain}: cannot write: {reason}"
    assert {p: p.read_bytes() for p in before} == before
    assert temp_files(disk.folder) == []


def test_a_read_only_folder_fails_for_root_too(tmp_path):
    """Without a mount: a folder that cannot be made (a file is in its place) fails for anyone."""
    (tmp_path / "data").write_text("a file, not the data folder")
    with pytest.raises(TrackError, match="cannot save: a part of the folder path is a file"):
        save_track(load_track(DEFAULT), tmp_path / "data" / "tracks" / "x.trk")


# --- reading ------------------------------------------------------------------------------
@POSIX
def test_read_regular_never_opens_what_could_block(tmp_path):
    from gforce.files import ReadError, read_regular

    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "link").symlink_to(tmp_path / "big")
    (tmp_path / "big").write_bytes(b"x" * 101)
    (tmp_path / "ok").write_bytes(b"x" * 100)
    assert read_regular(tmp_path / "ok", 100) == b"x" * 100
    for name, reason in (("fifo", "is a FIFO, not a regular file"),
                         ("link", "is a symlink, not a regular file"),
                         ("big", "is larger than 100 bytes")):  # fmt: skip
        with pytest.raises(ReadError) as info:
            read_regular(tmp_path / name, 100)
        assert one_line(info.value) == f"{tmp_path / name}: cannot read: {reason}"
    with pytest.raises(FileNotFoundError):
        read_regular(tmp_path / "missing", 100)


# --- killed saves ---------------------------------------------------------------------------
SAVER = textwrap.dedent("""
    import sys
    from gforce.files import write_atomic
    target, filler = sys.argv[1], "x" * 400_000
    for i in range(10**9):
        write_atomic(target, f"version {i}\\n{filler}\\nend {i}\\n", backup=True)
        if i == 0:
            print("ready", flush=True)
""")


def whole_version(text: str) -> int:
    """The version number of a complete file; fails for half of one."""
    first, filler, last = text.split("\n")[:3]
    n = int(first.removeprefix("version "))
    assert filler == "x" * 400_000 and last == f"end {n}", "half a file"
    return n


@POSIX
def test_a_save_killed_at_any_moment_leaves_the_old_or_the_new_file(tmp_path, monkeypatch):
    target = tmp_path / "t.trk"
    rng = random.Random(8)
    versions = set()
    for _ in range(12):
        saver = subprocess.Popen([sys.executable, "-c", SAVER, str(target)],
                                 stdout=subprocess.PIPE, text=True)  # fmt: skip
        assert saver.stdout.readline() == "ready\n"
        time.sleep(rng.uniform(0.0, 0.05))
        saver.send_signal(signal.SIGKILL)
        saver.wait()
        versions.add(whole_version(target.read_text()))
        bak = tmp_path / "t.trk.bak"  # there after the second save, a whole version too
        if bak.exists():
            whole_version(bak.read_text())
    assert len(versions) > 1  # the kills did land in different saves
    # the dead savers hold no lock: their temp files go with the next save (the age rule only
    # spares an empty temp file of a save that is just starting in another process)
    monkeypatch.setattr(files, "STALE_TEMP_SECONDS", 0.0)
    write(target, "version 0\n" + "x" * 400_000 + "\nend 0\n", backup=True)
    assert listing(tmp_path) == {"t.trk", "t.trk.bak"}


@POSIX
def test_the_sweep_spares_a_save_in_progress(tmp_path):
    import fcntl

    busy = tmp_path / ".gforce-0123456789ab-t.trk.tmp"
    busy.write_text("being written")
    starting = tmp_path / ".gforce-ba9876543210-t.trk.tmp"
    starting.touch()  # just created by another process, not yet locked
    orphan = tmp_path / ".gforce-aaaaaaaaaaaa-t.trk.tmp"
    orphan.write_text("left by a killed save")
    stranger = tmp_path / ".t.trk.tmp"  # not one of our names
    stranger.write_text("someone else's")
    with open(busy, "rb") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        write(tmp_path / "t.trk", "saved")
        assert busy.exists() and starting.exists() and stranger.exists()
    assert not orphan.exists()


# --- the user's folders ---------------------------------------------------------------------
def test_one_function_names_the_user_data_folder(monkeypatch, tmp_path):
    """Tracks, records and autosaves live in one folder on every platform: platformdirs is
    asked once, the same way (with an app author, Windows would add a second folder level)."""
    import platformdirs

    from gforce.race import RecordStore

    monkeypatch.delenv("GFORCE_DATA_DIR", raising=False)
    monkeypatch.delenv("GFORCE_CONFIG_DIR", raising=False)

    def fake(appname=None, appauthor=None, *args, **kwargs):
        author = appname if appauthor is None else appauthor  # what Windows does
        return str(tmp_path / (author or "") / appname) if author else str(tmp_path / appname)

    monkeypatch.setattr(platformdirs, "user_data_dir", fake)
    monkeypatch.setattr(platformdirs, "user_config_dir", lambda *a, **k: str(tmp_path / "cfg"))
    data = tmp_path / "gforce"
    assert files.user_data_dir() == data
    assert resources.user_tracks_dir() == files.user_tracks_dir() == data / "tracks"
    assert RecordStore(load_track(DEFAULT)).path.parent == data / "records"
    assert files.user_recovery_dir() == data / "recovery"
    assert files.user_config_dir() == tmp_path / "cfg"


def test_the_data_folder_override_covers_settings_too(monkeypatch, tmp_path):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    monkeypatch.delenv("GFORCE_CONFIG_DIR", raising=False)
    assert files.user_data_dir() == tmp_path
    assert files.user_config_dir() == tmp_path / "config"
    monkeypatch.setenv("GFORCE_CONFIG_DIR", str(tmp_path / "elsewhere"))
    assert files.user_config_dir() == tmp_path / "elsewhere"


# --- names ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name, shown", [
    ("plain.trk", "plain.trk"),
    ("東京 é.trk", "東京 é.trk"),
    ("two\nlines", "two\\nlines"),
    ("\x1b[31mred\x1b[0m", "\\x1b[31mred\\x1b[0m"),
    ("bell\x07", "bell\\x07"),
    (b"caf\xe9.trk", "caf\\xe9.trk"),
    (Path("a\tb"), "a\\tb"),
    ("rtl\u202eevil", "rtl\\u202eevil"),
])  # fmt: skip
def test_display_name_is_one_safe_line(name, shown):
    assert display_name(name) == shown


@given(st.text(alphabet=st.characters(exclude_categories=())) | st.binary().map(os.fsdecode))
@settings(max_examples=300, deadline=None)
def test_any_name_displays_as_printable_utf8(text):
    shown = display_name(text)
    assert shown.isprintable()
    shown.encode("utf-8")  # no lone surrogate: printing never raises UnicodeEncodeError
    if text.isprintable():
        assert shown == text


@pytest.mark.parametrize("typed, stem", [
    ("Hill Climb", "Hill Climb"),
    ("  café.trk ", "café"),
    ("cafe\u0301", "café"),  # NFC
    ("東京", "東京"),
    ("🏎 race", "🏎 race"),
    ("console", "console"),
    ("a.b", "a.b"),
])  # fmt: skip
def test_save_as_keeps_unicode_names(typed, stem):
    assert safe_track_name(typed) == stem and track_name_problem(typed) is None
    assert unicodedata.is_normalized("NFC", safe_track_name(typed))


@pytest.mark.parametrize("typed, reason", [
    ("con", "CON is a reserved device name on Windows"),
    ("nul.trk", "NUL is a reserved device name on Windows"),
    ("Aux.txt", "AUX is a reserved device name on Windows"),
    ("COM1", "COM1 is a reserved device name on Windows"),
    ("lpt9.tar.gz", "LPT9 is a reserved device name on Windows"),
    ("a/b", "a name cannot contain / or \\"),
    ("a\\b", "a name cannot contain / or \\"),
    ("..", "a name cannot start with a dot"),
    (".hidden", "a name cannot start with a dot"),
    ("new\nline", "a name cannot contain control characters"),
    ("esc\x1b", "a name cannot contain control characters"),
    ("   ", "the name is empty"),
    (".trk", "the name is empty"),
    ("é" * 101, "the name is too long (202 bytes in UTF-8, at most 200)"),
])  # fmt: skip
def test_save_as_refuses_names_that_cannot_be_files(typed, reason):
    assert safe_track_name(typed) is None
    assert track_name_problem(typed) == reason


@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=120))
@settings(max_examples=80, deadline=None)
def test_every_accepted_name_is_one_file_in_the_folder(typed):
    stem = safe_track_name(typed)
    if stem is None:
        assert track_name_problem(typed)
        return
    assert unicodedata.is_normalized("NFC", stem) and stem == stem.strip()
    with tempfile.TemporaryDirectory() as folder:
        written = write(Path(folder) / f"{stem}.trk", "x", backup=True)
        write(written, "y", backup=True)
        assert sorted(os.listdir(folder)) == sorted([f"{stem}.trk", f"{stem}.trk.bak"])


def test_write_errors_keep_their_words_through_pickling(tmp_path):
    import pickle

    err = WriteError(tmp_path / "x\n", "no space left on the disk", 28)
    back = pickle.loads(pickle.dumps(err))
    assert isinstance(back, OSError) and str(back) == str(err) and back.errno == 28
    assert str(err) == f"{tmp_path}/x\\n: cannot write: no space left on the disk"
