"""`gforce install-desktop`: a freedesktop menu entry, the *.trk file type and icons the
project draws itself.

Opening a track from the file manager races it (`Exec=gforce %f`); the entry's "Edit track"
action opens it in the editor. The file type is a shared-MIME-info package
(application/x-gforce-track, glob *.trk); the MIME and menu caches are refreshed by their own
tools where they are installed, after installing and after uninstalling.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np

from .files import WriteError, display_name, os_reason, write_atomic

ENTRY_NAME = "gforce.desktop"
ICON_NAME = "gforce"
ICON_SIZE = 256
MIME_TYPE = "application/x-gforce-track"
MIME_ICON = MIME_TYPE.replace("/", "-")  # the icon name the MIME spec derives from the type
MIME_PACKAGE = "gforce-track.xml"


def data_home() -> Path:
    """$XDG_DATA_HOME when it is an absolute path (the XDG base directory spec says to ignore
    a relative one), else ~/.local/share."""
    configured = os.environ.get("XDG_DATA_HOME", "")
    if configured and os.path.isabs(configured):
        return Path(configured)
    return Path.home() / ".local" / "share"


def entry_path() -> Path:
    return data_home() / "applications" / ENTRY_NAME


def icon_path() -> Path:
    return data_home() / "icons" / "hicolor" / f"{ICON_SIZE}x{ICON_SIZE}" / "apps" / "gforce.png"


def mime_package_path() -> Path:
    return data_home() / "mime" / "packages" / MIME_PACKAGE


def mime_icon_path() -> Path:
    size = f"{ICON_SIZE}x{ICON_SIZE}"
    return data_home() / "icons" / "hicolor" / size / "mimetypes" / f"{MIME_ICON}.png"


def installed_paths() -> list[Path]:
    """Everything install() writes, in the order it writes them (the entry last)."""
    return [icon_path(), mime_icon_path(), mime_package_path(), entry_path()]


def launch_command() -> list[str]:
    """The command that starts the installed game: the `gforce` script beside this Python."""
    script = Path(sys.executable).parent / "gforce"
    if script.exists():
        return [str(script)]
    found = shutil.which("gforce")
    if found:
        return [str(Path(found).resolve())]
    return [sys.executable, "-m", "gforce"]


# Desktop Entry spec, "The Exec key": an argument holding one of these must be quoted.
_RESERVED = frozenset(" \t\n\"'\\><~|&;$*?#()`")
_ESCAPED_IN_QUOTES = frozenset('"`$\\')


def exec_argument(arg: str) -> str:
    """One Exec argument: quoted in double quotes when it holds a reserved character, with
    `"`, backquote, `$` and backslash escaped inside; literal `%` doubled."""
    if arg and not _RESERVED.intersection(arg):
        return arg.replace("%", "%%")
    inner = "".join("\\" + c if c in _ESCAPED_IN_QUOTES else c for c in arg)
    return '"' + inner.replace("%", "%%") + '"'


def string_value(text: str) -> str:
    """A value of type string: backslash, newline, tab and carriage return escaped (the spec
    applies this before the Exec quoting, so a quoted backslash is written as four)."""
    return (text.replace("\\", "\\\\").replace("\n", "\\n").replace("\t", "\\t")
            .replace("\r", "\\r"))  # fmt: skip


def exec_line(command: list[str], *extra: str) -> str:
    """An Exec value: the command's arguments quoted, then `extra` words and the field code
    %f (a file the entry was asked to open; with none, it expands to nothing)."""
    words = [exec_argument(c) for c in (*command, *extra)]
    return string_value(" ".join(words)) + " %f"


def desktop_entry(command: list[str]) -> str:
    """The menu entry's text for a launcher command (argv): started from the menu it opens the
    game; given a track (the file manager's Open) it races it; its action edits it."""
    return "\n".join([
        "[Desktop Entry]",
        "Type=Application",
        "Version=1.4",
        "Name=GForce",
        "GenericName=Racing Game",
        "Comment=Build race tracks with loops and corkscrews, then race them against the clock",
        f"Exec={exec_line(command)}",
        f"Icon={ICON_NAME}",
        "Terminal=false",
        "Categories=Game;ActionGame;",
        "Keywords=racing;race;track;editor;loop;",
        f"MimeType={MIME_TYPE};",
        "Actions=edit;",
        "StartupNotify=true",
        "",
        "[Desktop Action edit]",
        "Name=Edit track",
        f"Exec={exec_line(command, 'edit')}",
        "",
    ])  # fmt: skip


def mime_package() -> str:
    """The shared-MIME-info package that names *.trk files (they are JSON underneath)."""
    return "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">',
        f'  <mime-type type="{MIME_TYPE}">',
        "    <comment>GForce race track</comment>",
        '    <sub-class-of type="application/json"/>',
        f'    <icon name="{MIME_ICON}"/>',
        '    <glob pattern="*.trk"/>',
        "  </mime-type>",
        "</mime-info>",
        "",
    ])  # fmt: skip


def icon_pixels(size: int = ICON_SIZE) -> np.ndarray:
    """(size, size, 4) uint8: a banked loop of road with a checkered band on a night-blue tile."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size * 2 - 1
    img = np.zeros((size, size, 4))
    # rounded square tile with a vertical gradient
    corner = np.maximum(np.abs(x), np.abs(y))
    rounded = np.hypot(np.maximum(np.abs(x) - 0.72, 0), np.maximum(np.abs(y) - 0.72, 0))
    tile = (corner <= 0.92) & (rounded <= 0.2)
    sky = np.stack((0.08 + 0.1 * (1 - y), 0.12 + 0.18 * (1 - y), 0.3 + 0.25 * (1 - y)), -1)
    img[..., :3] = sky
    img[..., 3] = tile
    # the loop: an ellipse ring tilted like a banked turn
    u, v = x * 0.9 + y * 0.25, y * 1.15 - x * 0.1
    r = np.hypot(u, v * 1.25)
    road = (r > 0.42) & (r < 0.66)
    edge = road & ((r < 0.45) | (r > 0.63))
    img[road, :3] = (0.22, 0.23, 0.26)
    img[edge, :3] = (0.95, 0.95, 0.95)
    # orange racing line and a checkered start band
    line = road & (np.abs(r - 0.54) < 0.018)
    img[line, :3] = (1.0, 0.55, 0.1)
    band = road & (np.abs(u + 0.05) < 0.09) & (v > 0)
    checks = ((np.floor((u + 1) * 22) + np.floor((r) * 22)) % 2) == 0
    img[band & checks, :3] = (1, 1, 1)
    img[band & ~checks, :3] = (0.05, 0.05, 0.05)
    img[~tile] = 0
    return (np.clip(img, 0, 1) * 255).astype(np.uint8)


def track_file_icon_pixels(size: int = ICON_SIZE) -> np.ndarray:
    """(size, size, 4) uint8: a sheet of paper with a folded corner carrying the game's loop."""
    y, x = (np.mgrid[0:size, 0:size] + 0.5) / size * 2 - 1
    img = np.zeros((size, size, 4))
    fold = 0.34  # the folded corner's size, top right
    sheet = (np.abs(x) <= 0.72) & (np.abs(y) <= 0.92) & (x - y <= 0.72 + 0.92 - fold)
    corner = (x - y > 0.72 + 0.92 - fold) & (x <= 0.72) & (y >= -0.92)
    img[sheet, :3] = np.stack((0.93 - 0.05 * y, 0.94 - 0.05 * y, 0.96 - 0.04 * y), -1)[sheet]
    img[sheet, 3] = 1.0
    img[corner & (x - y <= 0.72 + 0.92), :] = (0.74, 0.76, 0.8, 1.0)
    border = sheet & ((np.abs(x) > 0.69) | (np.abs(y) > 0.89))
    img[border, :3] = (0.55, 0.58, 0.64)
    # the game's own icon, shrunk onto the sheet's lower part
    small = size * 5 // 8
    logo = icon_pixels(small).astype(np.float64) / 255.0
    top, left = size - small - size // 8, (size - small) // 2
    area = img[top:top + small, left:left + small]
    a = logo[..., 3:]
    area[..., :3] = area[..., :3] * (1 - a) + logo[..., :3] * a
    area[..., 3:] = np.maximum(area[..., 3:], a)
    return (np.clip(img, 0, 1) * 255).astype(np.uint8)


def png_bytes(rgba: np.ndarray) -> bytes:
    h, w, _ = rgba.shape
    raw = np.concatenate((np.zeros((h, 1), np.uint8), rgba.reshape(h, w * 4)), axis=1).tobytes()

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9))
            + chunk(b"IEND", b""))  # fmt: skip


def _refresh_caches() -> None:
    """The menu's and the MIME database's caches, by their own tools where they exist: the
    MIME cache is rebuilt from the packages folder (uninstalled packages drop out)."""
    steps = (("update-desktop-database", entry_path().parent),
             ("update-mime-database", mime_package_path().parent.parent))  # fmt: skip
    for name, folder in steps:
        tool = shutil.which(name)
        if tool and folder.is_dir():
            try:
                subprocess.run([tool, str(folder)], capture_output=True, check=False, timeout=60)
            except (OSError, subprocess.SubprocessError):
                continue  # a cache left stale is refreshed by the desktop's next login


def install() -> int:
    """Write the icons, the file type and the menu entry (atomically); 0, or 1 with one line
    on stderr."""
    command = launch_command()
    try:
        entry = desktop_entry(command).encode("utf-8")
    except UnicodeEncodeError:  # a desktop file is UTF-8: it cannot name a non-UTF-8 path
        shown = display_name(command[0])
        print(f"{shown}: cannot be named in a menu entry (not UTF-8)", file=sys.stderr)
        return 1
    contents = [png_bytes(icon_pixels()), png_bytes(track_file_icon_pixels()),
                mime_package().encode("utf-8"), entry]  # fmt: skip
    try:
        for path, data in zip(installed_paths(), contents, strict=True):
            write_atomic(path, data)
    except WriteError as err:
        print(err, file=sys.stderr)
        return 1
    _refresh_caches()
    print(f"installed {display_name(entry_path())}, the *.trk file type "
          f"({display_name(mime_package_path())}) and their icons")  # fmt: skip
    return 0


def uninstall() -> int:
    removed = []
    for path in reversed(installed_paths()):  # the entry first: nothing points at a lost icon
        try:
            path.unlink()
            removed.append(display_name(path))
        except FileNotFoundError:
            pass
        except OSError as err:
            print(f"{display_name(path)}: cannot remove: {os_reason(err)}", file=sys.stderr)
            return 1
    _refresh_caches()
    print("removed " + (", ".join(removed) if removed else "nothing (not installed)"))
    return 0
