"""Crash recovery: every running game keeps its own autosave, and only a dead game's is offered.

A game claims an instance id in <user data>/recovery/ and holds a lock on `<id>.lock` for as
long as it runs (flock on POSIX, msvcrt on Windows; where neither works, the pid, host and
process start time written in the lock file tell a live owner from a dead one). Its autosave is
the pair `<id>.trk` (the track file itself, so it can also be opened by hand) and `<id>.json`
(the track's name, its original file, the time written, pid, host and id), each written through
gforce.files.write_atomic, the track first: a crash between the two leaves a track whose note is
missing or old, which is still recovered.

Another game offers an autosave only when it can take its owner's lock, i.e. the owner is dead;
while it offers one it keeps that lock, so a third game never offers the same autosave at the
same time. Anything broken in the folder (not JSON, `[]`, `null`, deep nesting, half a pair,
more than 16 MiB, a FIFO, a directory or a device, invalid UTF-8, a track that fails
validation) is reported in one line and set aside as `NAME.broken-<time>`; nothing is ever
opened that could block (lstat first, then O_NONBLOCK).

The autosave of the release before this one, `recovery.trk` + `recovery.json` in the data
folder, is offered as one more stale autosave (instance "legacy").
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import secrets
import socket
import stat
import time
from dataclasses import dataclass, field
from pathlib import Path

from gforce.files import (
    ReadError,
    WriteError,
    display_name,
    file_kind,
    os_reason,
    read_regular,
    user_recovery_dir,
    write_atomic,
)
from gforce.track.model import Track, TrackError
from gforce.track.trackfile import MAX_FILE_BYTES, dumps_track, loads_track

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]
try:
    import msvcrt
except ImportError:
    msvcrt = None  # type: ignore[assignment]

RECOVERY_FORMAT = "gforce-recovery"
RECOVERY_VERSION = 1
LEGACY = "legacy"  # the instance name of the previous release's single autosave
MAX_META_BYTES = 1024 * 1024  # a note is a few hundred bytes; more is not one of ours
_INSTANCE_FILE = re.compile(r"(g[0-9a-f]{16})\.(trk|json|lock)\Z")
_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_BINARY = getattr(os, "O_BINARY", 0)
_O_SAFE = _O_NOFOLLOW | _O_BINARY | getattr(os, "O_NONBLOCK", 0)  # never follow, never block


@dataclass(frozen=True)
class Recovered:
    """An autosave left by a game that is no longer running."""

    track: Track  # validated, as `gforce check` would
    original: Path | None  # the file it was opened from; None for a track never saved
    name: str  # the track's name (show it through display_name)
    written: float  # when it was autosaved, seconds since the epoch
    path: Path  # the autosaved track file
    instance: str  # the id of the game that wrote it ("legacy" for the old single file)
    host: str | None = None
    pid: int | None = None
    start: str | None = field(default=None, repr=False)  # its game's process start time
    files: tuple[Path, ...] = field(default=(), repr=False, compare=False)  # removed with it


class Stale(list):
    """The stale autosaves, newest first, with `.problems`: one line for each broken file
    that was found and set aside."""

    def __init__(self, found: list[Recovered], problems: list[str]):
        super().__init__(found)
        self.problems = problems


class RecoveryStore:
    """This game's autosave, and the autosaves that dead games left behind.

    `RecoveryStore(folder=None, legacy_folder=None)`: folder defaults to
    gforce.files.user_recovery_dir(); the old single autosave is looked for in legacy_folder
    (default: folder's parent, the data folder). Creating a store writes nothing; the first
    write() (or adopt()) claims the lock, which close() releases. Use it as a context manager,
    or call clear() then close() on a clean exit.
    """

    def __init__(self, folder: str | os.PathLike | None = None,
                 legacy_folder: str | os.PathLike | None = None):  # fmt: skip
        self.folder = Path(folder) if folder is not None else user_recovery_dir()
        self.legacy_folder = Path(legacy_folder) if legacy_folder else self.folder.parent
        self.instance_id = "g" + secrets.token_hex(8)
        self.path = self.folder / f"{self.instance_id}.trk"
        self.meta_path = self.folder / f"{self.instance_id}.json"
        self.lock_path = self.folder / f"{self.instance_id}.lock"
        self._lock: _Lock | None = None
        self._offered: dict[str, _Lock] = {}  # stale instances held while they are offered

    # --- this game's autosave -------------------------------------------------------------
    def write(self, track: Track, original: str | os.PathLike | None) -> None:
        """Autosave `track` (opened from `original`, or None) as this game's recovery.
        Raises WriteError (an OSError, one line); the previous autosave is then intact."""
        self._claim()
        try:
            text = dumps_track(track)
        except TrackError as err:
            raise WriteError(self.path, f"the track cannot be written: {err}") from None
        meta = {
            "format": RECOVERY_FORMAT,
            "version": RECOVERY_VERSION,
            "instance": self.instance_id,
            "name": track.name,
            "original": os.fsdecode(original) if original is not None else None,
            "time": time.time(),
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "start": _start_time(),
        }
        write_atomic(self.path, text)
        write_atomic(self.meta_path, json.dumps(meta, indent=1) + "\n")

    def clear(self) -> None:
        """Remove this game's autosave (the work was saved or dropped). Never raises: one that
        cannot be removed is offered again after this game ends, and nothing is lost."""
        for path in (self.path, self.meta_path):
            with contextlib.suppress(OSError):
                os.unlink(path)

    def close(self) -> None:
        """Release this game's lock (and the ones of autosaves it was offering). An autosave
        not cleared first stays behind, and the next game offers it."""
        for lock in self._offered.values():
            lock.release(remove=False)
        self._offered.clear()
        if self._lock is not None:
            self._lock.release(remove=True)
            self._lock = None

    def __enter__(self) -> RecoveryStore:
        return self

    def __exit__(self, *exc: object) -> None:
        if exc[0] is None:
            self.clear()
        self.close()

    # --- what dead games left -------------------------------------------------------------
    def stale(self) -> Stale:
        """The autosaves of games that are no longer running, newest first; never those of a
        live game. `.problems` has one line per broken file found (each is set aside)."""
        problems: list[str] = []
        found = [rec for rec in self._scan_instances(problems) if rec is not None]
        legacy = self._scan_legacy(problems)
        if legacy is not None:
            found.append(legacy)
        found.sort(key=lambda rec: rec.written, reverse=True)
        return Stale(found, problems)

    def adopt(self, rec: Recovered) -> None:
        """Take over a stale autosave (the player restored it): it becomes this game's own, so
        it stays recoverable if this game crashes too, and the old files go. Raises WriteError
        when it cannot be written; the stale autosave is then kept."""
        self._check_offered(rec)
        self.write(rec.track, rec.original)
        self._forget(rec)

    def discard(self, rec: Recovered) -> None:
        """Delete a stale autosave (the player declined it). Never raises: one that cannot be
        deleted (a read-only folder) is offered again next time."""
        self._check_offered(rec)
        self._forget(rec)

    # --- internals ------------------------------------------------------------------------
    def _claim(self) -> None:
        if self._lock is not None:
            return
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except FileExistsError:
            raise WriteError(self.folder, "is not a folder") from None
        except OSError as err:
            raise WriteError(self.folder, os_reason(err), err.errno) from None
        try:
            self._lock = _Lock.claim(self.lock_path)
        except WriteError as err:  # name the autosave, the file the player cares about
            raise WriteError(self.path, err.reason, err.errno) from None

    def _check_offered(self, rec: Recovered) -> None:
        if rec.instance not in self._offered:
            raise ValueError(f"{rec.instance}: not an autosave this store's stale() offered")

    def _forget(self, rec: Recovered) -> None:
        for path in rec.files:
            with contextlib.suppress(OSError):
                os.unlink(path)
        lock = self._offered.pop(rec.instance)
        lock.release(remove=True)

    def _hold(self, instance: str, lock_path: Path, problems: list[str]) -> _Lock | None:
        """The lock of a dead instance, now ours; None when its game is running."""
        if instance in self._offered:
            return self._offered[instance]
        return _Lock.hold(lock_path, problems)

    def _scan_instances(self, problems: list[str]) -> list[Recovered | None]:
        try:
            info = os.lstat(self.folder)
        except OSError:
            return []
        if not stat.S_ISDIR(info.st_mode):  # something else where our folder should be
            problems.append(_broken_line(self.folder, f"is {file_kind(info.st_mode)}, "
                                         "not a folder"))  # fmt: skip
            return []
        try:
            names = os.listdir(self.folder)
        except OSError as err:
            problems.append(f"{display_name(self.folder)}: cannot be read: {os_reason(err)}")
            return []
        instances = {m.group(1) for m in map(_INSTANCE_FILE.match, names) if m}
        instances.discard(self.instance_id)
        out = []
        for instance in sorted(instances):
            lock = self._hold(instance, self.folder / f"{instance}.lock", problems)
            if lock is None:
                continue  # a running game's: never offered, never touched
            rec = _read_pair(instance, self.folder / f"{instance}.trk",
                             self.folder / f"{instance}.json", lock.path, problems)  # fmt: skip
            if rec is not None and _still_running(rec):  # its lock file was deleted by hand
                self._offered.pop(instance, None)
                lock.release(remove=False)
                continue
            if rec is None:
                self._offered.pop(instance, None)
                lock.release(remove=True)  # nothing left to offer: the lock file goes too
            else:
                self._offered[instance] = lock
            out.append(rec)
        return out

    def _scan_legacy(self, problems: list[str]) -> Recovered | None:
        track = self.legacy_folder / "recovery.trk"
        meta = self.legacy_folder / "recovery.json"
        if not (os.path.lexists(track) or os.path.lexists(meta)):
            return None
        lock_path = self.folder / "legacy.lock"
        with contextlib.suppress(OSError):
            self.folder.mkdir(parents=True, exist_ok=True)
        lock = self._hold(LEGACY, lock_path, problems)
        if lock is None:
            return None  # another game of ours is offering it right now
        rec = _read_pair(LEGACY, track, meta, lock_path, problems)
        if rec is None:
            self._offered.pop(LEGACY, None)
            lock.release(remove=True)
        else:
            self._offered[LEGACY] = lock
        return rec


# --- reading an autosave --------------------------------------------------------------------
class _Broken(Exception):
    """A file that cannot be one of ours; the text is the reason, or the whole line."""


def _read_pair(instance: str, track_path: Path, meta_path: Path, lock_path: Path,
               problems: list[str]) -> Recovered | None:  # fmt: skip
    meta = _read_meta(meta_path, problems)
    try:
        data = _read_regular(track_path, MAX_FILE_BYTES)
        track, _warnings = loads_track(data, display_name(track_path))
    except FileNotFoundError:
        if meta is not None:  # a note without its track: nothing to recover
            problems.append(_broken_line(meta_path, f"the autosaved track it describes "
                                         f"({display_name(track_path.name)}) is missing"))
        return None
    except TrackError as err:
        problems.append(f"{err}; {_set_aside(track_path)}")
        _set_meta_aside(meta_path, meta)
        return None
    except _Broken as err:
        problems.append(_broken_line(track_path, str(err)))
        _set_meta_aside(meta_path, meta)
        return None
    meta = meta or {}
    written = meta.get("time")
    if written is None:
        with contextlib.suppress(OSError):
            written = os.lstat(track_path).st_mtime
    return Recovered(
        start=meta.get("start"),
        track=track,
        original=Path(meta["original"]) if meta.get("original") else None,
        name=track.name,
        written=written if written is not None else time.time(),
        path=track_path,
        instance=instance,
        host=meta.get("host"),
        pid=meta.get("pid"),
        files=(track_path, meta_path, lock_path),
    )


def _set_meta_aside(meta_path: Path, meta: dict | None) -> None:
    """A note whose track was broken is useless: it goes aside with the track."""
    if meta is not None:
        _set_aside(meta_path)


def _read_meta(path: Path, problems: list[str]) -> dict | None:
    """The note beside an autosave: None when missing; broken ones are reported and set aside
    (the track is still recovered, with what is known)."""
    try:
        doc = json.loads(_read_regular(path, MAX_META_BYTES).decode("utf-8"))
        if not isinstance(doc, dict):
            got = "null" if doc is None else f"a {type(doc).__name__}".replace("a int", "an int")
            raise _Broken(f"is not a JSON object (got {got})")
        if doc.get("format", RECOVERY_FORMAT) != RECOVERY_FORMAT:
            raise _Broken("is not a gforce recovery note")
        return _checked_meta(doc)
    except FileNotFoundError:
        return None
    except UnicodeDecodeError:
        problems.append(_broken_line(path, "is not UTF-8 text"))
    except RecursionError:
        problems.append(_broken_line(path, "is nested too deeply"))
    except ValueError:
        problems.append(_broken_line(path, "is not valid JSON"))
    except _Broken as err:
        problems.append(_broken_line(path, str(err)))
    return None


def _checked_meta(doc: dict) -> dict:
    """Only fields of the right type; a wrong type is a broken note."""
    out: dict = {}
    original = doc.get("original")
    if original is not None and not (isinstance(original, str) and original):
        raise _Broken("its original file is not a file name")
    out["original"] = original
    written = doc.get("time")
    if written is not None:
        if isinstance(written, bool) or not isinstance(written, (int, float)) \
                or not math.isfinite(written) or written < 0:  # fmt: skip
            raise _Broken("its time is not a time")
        out["time"] = float(written)
    for key, kind in (("host", str), ("pid", int), ("start", str)):
        if isinstance(doc.get(key), kind) and not isinstance(doc.get(key), bool):
            out[key] = doc[key]
    return out


def _read_regular(path: Path, limit: int) -> bytes:
    try:
        return read_regular(path, limit)
    except ReadError as err:
        raise _Broken(err.reason) from None


def _broken_line(path: Path, reason: str) -> str:
    return f"{display_name(path)}: {reason}; {_set_aside(path)}"


def _set_aside(path: Path) -> str:
    """Rename a broken file out of the way (the link or node itself, never what it points
    to); returns what happened, for the report."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for n in range(100):
        aside = path.with_name(f"{path.name}.broken-{stamp}" + (f"-{n}" if n else ""))
        if os.path.lexists(aside):
            continue
        try:
            os.rename(path, aside)
        except OSError as err:
            return f"it could not be set aside: {os_reason(err)}"
        return f"set aside as {display_name(aside.name)}"
    return "it could not be set aside: too many broken files of that name"


# --- locks: who owns an autosave ------------------------------------------------------------
class _Lock:
    """An open lock file. `locked`: we hold an OS lock on it; otherwise (no lock support) its
    content, pid, host and process start time, says who owns it."""

    def __init__(self, path: Path, fd: int | None, locked: bool):
        self.path, self.fd, self.locked = path, fd, locked

    @classmethod
    def claim(cls, path: Path) -> _Lock:
        """This game's own lock file, created and locked; raises WriteError."""
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL | _O_NOFOLLOW | _O_BINARY, 0o644)
        except OSError as err:
            raise WriteError(path, os_reason(err), err.errno) from None
        owner = {"pid": os.getpid(), "host": socket.gethostname(), "start": _start_time()}
        with contextlib.suppress(OSError):
            os.write(fd, json.dumps(owner).encode())
        return cls(path, fd, _try_lock(fd) is True)

    @classmethod
    def hold(cls, path: Path, problems: list[str]) -> _Lock | None:
        """The lock of another instance if its game is dead (we then hold it), else None."""
        try:
            info = os.lstat(path)
            if not stat.S_ISREG(info.st_mode):
                problems.append(_broken_line(path, f"is {file_kind(info.st_mode)}, "
                                             "not a lock file"))  # fmt: skip
        except FileNotFoundError:
            pass
        except OSError:
            return None
        try:  # a missing lock file is made again, so that this game can hold it
            fd = os.open(path, os.O_RDWR | os.O_CREAT | _O_SAFE, 0o644)
        except OSError:
            try:
                fd = os.open(path, os.O_RDONLY | _O_SAFE)
            except FileNotFoundError:  # a read-only folder without it: the owner is gone
                return cls(path, None, False)
            except OSError:
                return None
        got = _try_lock(fd)
        if got is True:
            return cls(path, fd, True)
        if got is None and not _owner_alive(fd):
            return cls(path, fd, False)
        os.close(fd)
        return None

    def release(self, remove: bool) -> None:
        """Let go; with remove, the lock file goes first (while still held, so no other game
        mistakes the moment between for a dead owner)."""
        if self.fd is None:
            return
        if remove and os.name != "nt":
            with contextlib.suppress(OSError):
                os.unlink(self.path)
        with contextlib.suppress(OSError):
            os.close(self.fd)
        if remove and os.name == "nt":  # pragma: no cover - an open file cannot go there
            with contextlib.suppress(OSError):
                os.unlink(self.path)
        self.fd = None


def _try_lock(fd: int) -> bool | None:
    """True: locked; False: another open file holds it; None: no locks on this system."""
    if fcntl is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            return False
        except OSError:  # e.g. ENOLCK on a network file system
            return None
    if msvcrt is not None:  # pragma: no cover - Windows
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False
    return None  # pragma: no cover


def _owner_alive(fd: int) -> bool:
    """Without OS locks: the pid in the lock file runs on this host with the same start time.
    Another host's game cannot be checked, so it counts as alive (its work is never taken)."""
    try:
        owner = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        pid, host, start = int(owner["pid"]), str(owner["host"]), owner.get("start")
    except (OSError, ValueError, KeyError, TypeError, AttributeError, RecursionError):
        return False  # no readable owner: a game that died while claiming
    if host != socket.gethostname():
        return True
    if not _pid_alive(pid):
        return False
    return start is None or _start_time(pid) in (None, start)


def _still_running(rec: Recovered) -> bool:
    """The note names another process of this host that still runs (the same pid with the same
    start time): its game is alive even though its lock could be taken."""
    if rec.pid is None or rec.pid == os.getpid() or rec.host != socket.gethostname():
        return False
    return rec.start is not None and _pid_alive(rec.pid) and _start_time(rec.pid) == rec.start


def _pid_alive(pid: int) -> bool:
    if os.name == "nt":  # pragma: no cover - os.kill would end the process there
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it exists, owned by someone else
        return True
    return True


def _start_time(pid: int | str = "self") -> str | None:
    """A process's start time in clock ticks since boot (Linux), which tells a reused pid."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        return fields[19].decode()
    except (OSError, IndexError):
        return None
