"""Real disk faults for the writers' tests: a full disk and a read-only folder.

Both use a small tmpfs mounted for the test (root in a container may mount; elsewhere the
variant is skipped). Root ignores file modes, so a chmod'ed folder would not fail for root:
the read-only folder is a read-only mount, which fails for everyone.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
from pathlib import Path

import pytest

FAULTS = ["full disk", "read-only folder"]


class Disk:
    """A fresh tmpfs at `folder`; `fail(kind)` makes the next writes into it fail."""

    def __init__(self, folder: Path):
        self.folder = folder

    def fail(self, kind: str) -> None:
        if kind == "full disk":
            self._fill()
        else:
            _mount(["-o", "remount,ro", self.folder])

    def _fill(self) -> None:
        """Take every free byte (not the inodes: a temp file is created, then cannot grow)."""
        block = b"\0" * 65536
        with contextlib.suppress(OSError):
            with open(self.folder / "filler", "wb") as f:
                while True:
                    f.write(block)
                    f.flush()
        # a few bytes at a time: the last partial block
        with contextlib.suppress(OSError):
            fd = os.open(self.folder / "filler", os.O_WRONLY | os.O_APPEND)
            try:
                while os.write(fd, b"\0" * 512):
                    pass
            finally:
                os.close(fd)

    def listing(self) -> set[str]:
        return {p.name for p in self.folder.iterdir()
                if p.name != "filler"}


def _mount(args: list) -> None:
    res = subprocess.run(["mount", *map(str, args)], capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount here: {res.stderr.strip() or res.returncode}")


@pytest.fixture
def disk(tmp_path):
    """A 1 MiB tmpfs with 64 inodes (skipped where mounting is not permitted)."""
    folder = tmp_path / "disk"
    folder.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    _mount(["-t", "tmpfs", "-o", "size=1m,nr_inodes=64", "tmpfs", folder])
    try:
        yield Disk(folder)
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def temp_files(folder: Path) -> list[str]:
    """Temp files of ours, or of the old writers (".name.tmp", ".records-..."), left behind."""
    return [p.name for p in Path(folder).rglob(".*") if p.name.endswith(".tmp")
            or p.name.startswith(".records-")]  # fmt: skip
