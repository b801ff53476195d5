"""Best times on disk: written atomically in the user's data folder, and a write that fails is
one line returned to the race (never an exception at the end of a lap)."""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import pytest

from gforce.race import Lap, Records, RecordStore
from gforce.track.trackfile import load_track
from tests import disk_faults
from tests.disk_faults import FAULTS, temp_files

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "tracks" / "default.trk"
disk = disk_faults.disk  # a fixture: a small tmpfs that can be filled or made read-only


def records(lap: float) -> Records:
    return Records(Lap(lap, [lap / 3, 2 * lap / 3]), [lap / 3, 2 * lap / 3])


@pytest.fixture
def track():
    return load_track(DEFAULT)


def test_records_go_to_the_data_folder_and_come_back(tmp_path, monkeypatch, track):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    store = RecordStore(track)
    assert store.path.parent == tmp_path / "records"
    assert store.save(records(61.5)) is None
    assert RecordStore(track).load() == records(61.5)
    doc = json.loads(store.path.read_text())
    assert doc["format"] == "gforce-records" and doc["track"] == "Default Circuit"
    assert os.listdir(store.path.parent) == [store.path.name]  # no temp file left


@pytest.mark.skipif(os.name != "posix", reason="tmpfs")
@pytest.mark.parametrize("fault", FAULTS)
def test_a_records_write_that_fails_is_one_line_and_keeps_the_old_times(disk, fault, track):
    store = RecordStore(track, disk.folder / "records")
    assert store.save(records(70.0)) is None
    before = store.path.read_bytes()
    disk.fail(fault)
    message = store.save(records(60.0))
    reason = "no space left on the disk" if fault == "full disk" else "the folder is read-only"
    assert message == f"best times not saved: {store.path.name}: {reason}"
    assert store.path.read_bytes() == before and temp_files(disk.folder) == []
    assert RecordStore(track, disk.folder / "records").load() == records(70.0)


def test_a_directory_where_the_records_file_should_be(tmp_path, track):
    store = RecordStore(track, tmp_path)
    store.path.mkdir()
    message = store.save(records(60.0))
    assert message == (f"best times not saved: {store.path.name}: "
                       "is a directory, not a regular file")  # fmt: skip
    assert store.load() == Records()


def test_a_records_folder_that_cannot_exist(tmp_path, track):
    """Root ignores modes, so the unwritable folder is one under a regular file."""
    (tmp_path / "data").write_text("a file, not a folder")
    store = RecordStore(track, tmp_path / "data" / "records")
    message = store.save(records(60.0))
    assert message.startswith("best times not saved: ") and "\n" not in message
    assert message.endswith("a part of the folder path is a file, not a folder")


@pytest.mark.skipif(os.name != "posix", reason="FIFOs")
def test_a_fifo_at_the_records_path_is_neither_read_nor_replaced(tmp_path, track):
    store = RecordStore(track, tmp_path)
    os.mkfifo(store.path)
    loaded = []
    reader = threading.Thread(target=lambda: loaded.append(store.load()), daemon=True)
    reader.start()
    reader.join(10.0)  # reading a FIFO would wait for a writer forever
    assert loaded == [Records()]
    assert store.save(records(60.0)).endswith("is a FIFO, not a regular file")
    assert Path(store.path).is_fifo()
