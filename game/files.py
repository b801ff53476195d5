"""The game's files on disk: one atomic writer, the user's folders, and names safe to show.

Every file the game writes (tracks, autosaves, best laps, exports, the desktop entry) goes
through `write_atomic`, so each has the same guarantees: a reader, a crash or a full disk leaves
the old content or the new one, never half; what must not be replaced (a FIFO, a device, a
directory, a dangling link) is refused before anything is written; every failure is a
`WriteError` whose text is one terminal-safe line naming the file and the reason.

The user's data lives in one folder, named by `user_data_dir()` alone (GFORCE_DATA_DIR
overrides it, for tests); shipped tracks and shaders are package data (see `resources`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import shutil
import stat
import time
import unicodedata
from pathlib import Path

try:  # advisory locks mark a temp file as being written (POSIX); Windows refuses to delete
    import fcntl  # an open file, which protects it the same way
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

APP_NAME = "gforce"
TEMP_PREFIX = ".gforce-"  # every temp file of ours: .gforce-<12 hex>-<target name>.tmp
TEMP_SUFFIX = ".tmp"
_TEMP_NAME = re.compile(r"\.gforce-[0-9a-f]{12}-.*\.tmp\Z", re.DOTALL)
STALE_TEMP_SECONDS = 5.0  # an unlocked, still empty temp file younger than this may be starting
NAME_MAX_BYTES = 255  # the usual limit of one path component
MAX_NAME_BYTES = 200  # a track's file stem: room left for ".trk.bak" and the temp prefix

# errno -> the reason a user reads
_REASONS = {
    errno.ENOSPC: "no space left on the disk",
    errno.EROFS: "the folder is read-only",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENOTDIR: "a part of the folder path is a file, not a folder",
    errno.EISDIR: "is a directory, not a regular file",
    errno.ENAMETOOLONG: "the name is too long",
    errno.ELOOP: "too many levels of symbolic links",
    errno.EIO: "the disk reported an input/output error",
    errno.EMFILE: "too many open files",
}
if hasattr(errno, "EDQUOT"):
    _REASONS[errno.EDQUOT] = "the disk quota is exceeded"


class WriteError(OSError):
    """A file was not written, and nothing at its name changed.

    A subclass of OSError, so `except OSError` still catches it. `str(err)` is one
    terminal-safe line, "<file>: cannot write: <reason>"; `.reason` is the reason alone (e.g.
    "no space left on the disk", "the folder is read-only", "permission denied", "is a FIFO,
    not a regular file"), `.path` the file, `.errno` the OS error number or None for a refusal.
    """

    def __init__(self, path: str | os.PathLike, reason: str, code: int | None = None):
        super().__init__(code, reason, os.fspath(path))

    def __reduce__(self):  # OSError's own would drop the file name
        return type(self), (self.filename, self.strerror, self.errno)

    @property
    def path(self) -> Path:
        return Path(self.filename)

    @property
    def reason(self) -> str:
        return self.strerror

    def __str__(self) -> str:
        return f"{display_name(self.filename)}: cannot write: {display_name(self.strerror)}"


def os_reason(err: OSError) -> str:
    """The reason of an OS error in words a user reads, lower case, one line."""
    if err.errno in _REASONS:
        return _REASONS[err.errno]
    text = err.strerror or str(err) or type(err).__name__
    return display_name(text[:1].lower() + text[1:])


# --- the user's folders ---------------------------------------------------------------------
def user_data_dir() -> Path:
    """The one folder of the user's data (tracks, best laps, autosaves).

    GFORCE_DATA_DIR overrides it (tests); otherwise the platform's folder for "gforce", with
    no app author, so every platform has a single "gforce" folder.
    """
    override = os.environ.get("GFORCE_DATA_DIR")
    if override:
        return Path(override)
    import platformdirs  # only when needed: it costs a few ms at start-up

    return Path(platformdirs.user_data_dir(APP_NAME, appauthor=False))


def _derived_dir(env: str, sub: str, platform_dir: str) -> Path:
    """A user folder beside the data: `env` overrides it; with GFORCE_DATA_DIR set it is
    <data>/<sub> (so tests never touch the user's real folders); else platformdirs'
    `platform_dir` for "gforce"."""
    override = os.environ.get(env)
    if override:
        return Path(override)
    if os.environ.get("GFORCE_DATA_DIR"):
        return user_data_dir() / sub
    import platformdirs

    return Path(getattr(platformdirs, platform_dir)(APP_NAME, appauthor=False))


def user_config_dir() -> Path:
    """The user's settings folder: GFORCE_CONFIG_DIR, else <GFORCE_DATA_DIR>/config."""
    return _derived_dir("GFORCE_CONFIG_DIR", "config", "user_config_dir")


def user_cache_dir() -> Path:
    """Things the game can make again (thumbnails, author times, textures): GFORCE_CACHE_DIR,
    else <GFORCE_DATA_DIR>/cache."""
    return _derived_dir("GFORCE_CACHE_DIR", "cache", "user_cache_dir")


def user_tracks_dir() -> Path:
    """Where save-as puts the user's tracks."""
    return user_data_dir() / "tracks"


def user_records_dir() -> Path:
    """Best laps and splits, one JSON file per track."""
    return user_data_dir() / "records"


def user_recovery_dir() -> Path:
    """The autosaves of running games (see gforce.recovery)."""
    return user_data_dir() / "recovery"


# --- names ----------------------------------------------------------------------------------
_NAMED_ESCAPES = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def display_name(name: str | bytes | os.PathLike) -> str:
    """A file name (or any text) as one line safe to print or show: control characters,
    escape sequences and other unprintable characters become backslash escapes, and bytes that
    were not UTF-8 (surrogateescape) become \\xNN. Printable text, Unicode letters included, is
    unchanged."""
    text = os.fsdecode(name) if isinstance(name, (bytes, os.PathLike)) else str(name)
    if text.isprintable():
        return text
    return "".join(_escape(c) for c in text)


def _escape(c: str) -> str:
    if c.isprintable():
        return c
    if c in _NAMED_ESCAPES:
        return _NAMED_ESCAPES[c]
    code = ord(c)
    if 0xDC80 <= code <= 0xDCFF:  # a byte that was not UTF-8, kept by surrogateescape
        return f"\\x{code - 0xDC00:02x}"
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


_RESERVED_DEVICES = frozenset(
    ["con", "prn", "aux", "nul", "conin$", "conout$"]
    + [f"{kind}{n}" for kind in ("com", "lpt") for n in "0123456789¹²³"]
)
_CONTROL_CATEGORIES = frozenset({"Cc", "Cs", "Zl", "Zp"})  # control, lone surrogate, line breaks


def _check_track_name(name: str) -> tuple[str | None, str | None]:
    """(stem, None) for a usable name, (None, reason) otherwise."""
    stem = unicodedata.normalize("NFC", str(name)).strip()
    if stem[-4:].lower() == ".trk":
        stem = stem[:-4].rstrip()
    if not stem:
        return None, "the name is empty"
    if "/" in stem or "\\" in stem:
        return None, "a name cannot contain / or \\"
    if any(unicodedata.category(c) in _CONTROL_CATEGORIES for c in stem):
        return None, "a name cannot contain control characters"
    if stem.startswith("."):
        return None, "a name cannot start with a dot"
    device = stem.split(".", 1)[0].rstrip(" ").lower()
    if device in _RESERVED_DEVICES:
        return None, f"{display_name(device.upper())} is a reserved device name on Windows"
    size = len(stem.encode("utf-8"))
    if size > MAX_NAME_BYTES:
        return None, f"the name is too long ({size} bytes in UTF-8, at most {MAX_NAME_BYTES})"
    return stem, None


def safe_track_name(name: str) -> str | None:
    """The file stem save-as uses for a name the player typed (save to f"{stem}.trk"), or None
    when the name cannot be a file name (`track_name_problem` says why).

    Unicode letters are kept, NFC-normalized; surrounding spaces and a ".trk" suffix are
    trimmed. Refused: path separators, control characters, a leading dot ("..", hidden
    files), Windows device names (con, prn, aux, nul, com0-9, lpt0-9, with any extension, in
    any case) and stems over 200 bytes of UTF-8.
    """
    return _check_track_name(name)[0]


def track_name_problem(name: str) -> str | None:
    """Why `safe_track_name(name)` is None, in one line; None when the name is usable."""
    return _check_track_name(name)[1]


# --- kinds of files -------------------------------------------------------------------------
def file_kind(mode: int) -> str:
    """What an `lstat` mode is, as a noun phrase: "a regular file", "a FIFO", "a device"..."""
    if stat.S_ISREG(mode):
        return "a regular file"
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISLNK(mode):
        return "a symlink"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


# --- reading without surprises ---------------------------------------------------------------
class ReadError(OSError):
    """A file that is there but cannot be read as a small regular file. `str(err)` is one
    line, "<file>: cannot read: <reason>"; `.reason` the reason alone."""

    def __init__(self, path: str | os.PathLike, reason: str, code: int | None = None):
        super().__init__(code, reason, os.fspath(path))

    def __reduce__(self):
        return type(self), (self.filename, self.strerror, self.errno)

    @property
    def reason(self) -> str:
        return self.strerror

    def __str__(self) -> str:
        return f"{display_name(self.filename)}: cannot read: {display_name(self.strerror)}"


def read_regular(path: str | os.PathLike, limit: int) -> bytes:
    """The content of a regular file of at most `limit` bytes. Never opens what could block or
    never end: a FIFO, a device or a socket is refused after an lstat, the file is opened with
    O_NONBLOCK and O_NOFOLLOW (a symlink is refused too). Raises FileNotFoundError when there
    is nothing, ReadError (one line) for anything else."""
    info = os.lstat(path)
    if not stat.S_ISREG(info.st_mode):
        raise ReadError(path, f"is {file_kind(info.st_mode)}, not a regular file")
    too_big = f"is larger than {_size_text(limit)}"
    if info.st_size > limit:
        raise ReadError(path, too_big)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(path, flags | getattr(os, "O_BINARY", 0))
    except FileNotFoundError:
        raise
    except OSError as err:
        raise ReadError(path, os_reason(err), err.errno) from None
    with open(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):  # swapped after the lstat
            raise ReadError(path, "is not a regular file")
        try:
            data = f.read(limit + 1)
        except OSError as err:
            raise ReadError(path, os_reason(err), err.errno) from None
    if len(data) > limit:
        raise ReadError(path, too_big)
    return data


def _size_text(n: int) -> str:
    mib = n / (1024 * 1024)
    return f"{mib:g} MiB" if mib >= 1 else f"{n} bytes"


# --- the atomic writer ----------------------------------------------------------------------
def write_atomic(path: str | bytes | os.PathLike, data: bytes | str, *,
                 backup: bool = False) -> Path:  # fmt: skip
    """Write `data` (str: as UTF-8) to `path` so that no reader or crash ever sees half a file.

    The data goes to a temp file beside the target (".gforce-<hex>-<name>.tmp"), is synced,
    and is renamed over the target; the folder is synced after. With backup=True the previous
    file is kept as "<name>.bak". Missing folders are created. A file being replaced keeps
    its mode, and its owner where the OS allows (root saving a user's file). A symlink to a
    regular file is followed: the file it points to is written and the link is kept.

    Refused with nothing written: a FIFO, a device, a socket, a directory, a symlink to any of
    these, a dangling symlink (no folder is created at its target), and a `.bak` that is not a
    regular file. Our own temp files left by a killed save in that folder are removed.

    Returns the path written (the link's target for a symlink). Raises WriteError, whose text
    is one line; on any failure the target is unchanged and no temp file is left.
    """
    target = _resolve_target(Path(os.fsdecode(path)))
    if isinstance(data, str):
        try:
            data = data.encode("utf-8")
        except UnicodeEncodeError:
            raise WriteError(target, "text with an unpaired surrogate cannot be UTF-8") from None
    _make_folder(target)
    try:
        old = os.stat(target)
    except FileNotFoundError:
        old = None
    except OSError as err:
        raise WriteError(target, os_reason(err), err.errno) from None
    if old is not None and not stat.S_ISREG(old.st_mode):  # swapped since _resolve_target
        raise WriteError(target, f"is {file_kind(old.st_mode)}, not a regular file")
    bak = target.with_name(target.name + ".bak")
    if backup and old is not None:
        _check_backup(target, bak)
    remove_stale_temp_files(target.parent)
    _replace(target, data, old, bak if backup and old is not None else None)
    return target


def _resolve_target(path: Path) -> Path:
    """The regular file (or free name) to write for `path`, or a refusal."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return path
    except ValueError:  # a NUL character
        raise WriteError(path, "the name contains a NUL character") from None
    except OSError as err:
        raise WriteError(path, os_reason(err), err.errno) from None
    if stat.S_ISREG(info.st_mode):
        return path
    if not stat.S_ISLNK(info.st_mode):
        raise WriteError(path, f"is {file_kind(info.st_mode)}, not a regular file")
    real = Path(os.path.realpath(path))
    try:
        target_info = os.stat(path)
    except FileNotFoundError:
        raise WriteError(path, f"is a symlink to a missing file ({display_name(real)})") from None
    except OSError as err:
        raise WriteError(path, f"is a symlink that cannot be followed: {os_reason(err)}") from None
    if not stat.S_ISREG(target_info.st_mode):
        what = f"{file_kind(target_info.st_mode)} ({display_name(real)})"
        raise WriteError(path, f"is a symlink to {what}, not to a regular file")
    return real


def _make_folder(target: Path) -> None:
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except FileExistsError:  # a file, or a dangling link, where a folder should be
        raise WriteError(target, _REASONS[errno.ENOTDIR], errno.ENOTDIR) from None
    except OSError as err:
        raise WriteError(target, os_reason(err), err.errno) from None


def _check_backup(target: Path, bak: Path) -> None:
    try:
        info = os.lstat(bak)
    except FileNotFoundError:
        return
    except OSError as err:
        raise WriteError(target, f"its backup {display_name(bak.name)}: {os_reason(err)}") from None
    if not stat.S_ISREG(info.st_mode):
        what = f"its backup {display_name(bak.name)} is {file_kind(info.st_mode)}"
        raise WriteError(target, f"{what}, not a regular file (move it away to save)")


def _temp_path(target: Path) -> Path:
    """A fresh temp name beside the target, within the length limit of one name."""
    head = f"{TEMP_PREFIX}{secrets.token_hex(6)}-"
    room = NAME_MAX_BYTES - len(head) - len(TEMP_SUFFIX)
    name = os.fsencode(target.name)[:room]
    return target.with_name(head + os.fsdecode(name) + TEMP_SUFFIX)


def _replace(target: Path, data: bytes, old: os.stat_result | None, bak: Path | None) -> None:
    tmp = _temp_path(target)
    leftovers: list[Path] = []
    fds: list[int] = []
    try:
        # 0o666 and the umask give the usual mode of a new file (mkstemp would give 0600)
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
        fd = os.open(tmp, flags, 0o666)
        fds.append(fd)
        leftovers.append(tmp)
        _mark_busy(fd)
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
        if old is not None:
            _keep_owner_and_mode(fd, tmp, old)
        os.fsync(fd)
        if bak is not None:
            bak_tmp = _temp_path(bak)
            leftovers.append(bak_tmp)
            fds.extend(_copy_for_backup(target, bak_tmp))
            # the old content stays at the target until the final rename, and is at .bak after
            os.replace(bak_tmp, bak)
        os.replace(tmp, target)
        _fsync_folder(target.parent)
    except OSError as err:
        raise WriteError(target, os_reason(err), err.errno) from None
    finally:
        for leftover in leftovers:  # already renamed away when all went well
            with contextlib.suppress(OSError):
                os.unlink(leftover)
        for fd in fds:
            os.close(fd)


def _mark_busy(fd: int) -> None:
    """Lock an open temp file so a save in another process never sweeps it away."""
    if fcntl is not None:
        with contextlib.suppress(OSError):
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)


def _keep_owner_and_mode(fd: int, tmp: Path, old: os.stat_result) -> None:
    if hasattr(os, "fchown"):
        new = os.fstat(fd)
        if (new.st_uid, new.st_gid) != (old.st_uid, old.st_gid):
            with contextlib.suppress(OSError):  # only root may give a file away
                os.fchown(fd, old.st_uid, old.st_gid)
    mode = stat.S_IMODE(old.st_mode)
    if hasattr(os, "fchmod"):
        os.fchmod(fd, mode)  # after chown, which may clear set-id bits
    else:  # pragma: no cover - Windows: only the read-only flag exists
        os.chmod(tmp, mode)


def _copy_for_backup(target: Path, bak_tmp: Path) -> list[int]:
    """Put the previous file at bak_tmp; returns the fds to close once it is renamed."""
    try:
        os.link(target, bak_tmp)  # instant, needs no space, and the old inode is never modified
    except OSError:  # file systems without hard links: a real copy
        shutil.copyfile(target, bak_tmp)
    fd = os.open(bak_tmp, os.O_RDONLY | getattr(os, "O_BINARY", 0))
    _mark_busy(fd)
    try:
        os.fsync(fd)
    except OSError:
        os.close(fd)
        raise
    return [fd]


def _fsync_folder(folder: Path) -> None:
    """Make the rename durable; the file is in place already, so this never fails a save."""
    if os.name == "nt":  # pragma: no cover - a folder cannot be opened there; renames are durable
        return
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def remove_stale_temp_files(folder: str | os.PathLike) -> list[Path]:
    """Remove our temp files that a killed save left in `folder`; returns what was removed.

    Only names of ours (".gforce-<12 hex>-....tmp"), only regular files, and never one that is
    being written: a writer holds a lock on its temp file while writing, so an unlocked temp
    file that has data is an orphan; an empty one may be a save that is just starting, so it
    must also be older than STALE_TEMP_SECONDS. Errors are ignored (a read-only folder).
    """
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    now = time.time()
    for entry in entries:
        if not _TEMP_NAME.match(entry.name):
            continue
        try:
            info = entry.stat(follow_symlinks=False)
            if not stat.S_ISREG(info.st_mode):
                continue
            young = now - max(info.st_mtime, info.st_ctime) < STALE_TEMP_SECONDS
            if _is_busy(entry.path) or (young and (info.st_size == 0 or fcntl is None)):
                continue
            os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


def _is_busy(path: str) -> bool:
    """True when another open file holds the temp file's lock (its save is running)."""
    if fcntl is None:  # pragma: no cover - Windows: deleting an open file fails instead
        return False
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:
        return True
    finally:
        os.close(fd)  # closing releases the lock we may have taken
