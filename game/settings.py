"""The player's settings on disk: gforce.state.Settings as JSON in the user config folder.

    load(path)          -> Loaded(settings, warning): never raises; what is bad in the file
                           gets its default, and `warning` is one line saying what (or None)
    save(settings, path) -> None, or one line saying why nothing was written; never raises
    rebind(settings, action, key) -> None, or why the key cannot drive that action

A file the game cannot trust (not JSON, not a regular file, too big, a value of the wrong type
or out of range) never stops the game: the defaults stand in for exactly what is bad. Fields
the file does not have (a file from an older version) and fields this version does not know (a
newer one) are not problems and are passed over in silence.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields
from pathlib import Path

from . import files
from .state import DEFAULT_BINDINGS, Settings, SpeedUnit

FILE_NAME = "settings.json"
FORMAT = "gforce-settings"
VERSION = 1
MAX_BYTES = 64 * 1024  # a real file is under 1 KiB
# Ranges a player can choose from (the settings screen steps inside these).
WINDOW_WIDTH = (160, 16384)
WINDOW_HEIGHT = (120, 16384)
CAMERA_DISTANCE = (0.5, 2.0)  # times the chase camera's own distance
FOV = (40.0, 110.0)  # degrees, vertical
MAX_KEYS_PER_ACTION = 4
MAX_KEY_NAME = 32
# Keys the game itself answers in the race (menu, help, full screen, editor, files): binding
# a race action to one would make both happen at once.
RESERVED_KEYS = frozenset({"escape", "f1", "f2", "f5", "f6", "f11", "tab"})
# The fields saved; autopilot is a launch option and never saved.
SAVED = tuple(f.name for f in fields(Settings) if f.name != "autopilot")


@dataclass(frozen=True)
class Loaded:
    settings: Settings
    warning: str | None = None  # one line for the status line and stderr; None: all was fine


def settings_path() -> Path:
    return files.user_config_dir() / FILE_NAME


# --- reading ------------------------------------------------------------------------------------
def load(path: str | Path | None = None) -> Loaded:
    """The settings saved at `path` (default: the user's settings file). A missing file is the
    defaults without a warning; anything wrong with it is the defaults for what is wrong and one
    warning line naming the file and what was wrong."""
    path = settings_path() if path is None else Path(path)
    where = files.display_name(path)
    try:
        data = files.read_regular(path, MAX_BYTES)
    except FileNotFoundError:
        return Loaded(Settings())
    except files.ReadError as err:
        return Loaded(Settings(), f"{err}; using the default settings")
    except OSError as err:
        reason = f"cannot read: {files.os_reason(err)}"
        return Loaded(Settings(), f"{where}: {reason}; using the default settings")
    try:
        doc = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        return Loaded(Settings(), f"{where}: not UTF-8 text; using the default settings")
    except json.JSONDecodeError as err:
        at = f"line {err.lineno}, column {err.colno}"
        return Loaded(Settings(), f"{where}: not valid JSON ({at}); using the default settings")
    except (ValueError, RecursionError):  # a number too long, nesting too deep
        return Loaded(Settings(), f"{where}: not valid JSON; using the default settings")
    if not isinstance(doc, dict):
        return Loaded(Settings(), f"{where}: not a settings object; using the default settings")
    if doc.get("format", FORMAT) != FORMAT:
        return Loaded(Settings(), f"{where}: not a GForce settings file; using the default "
                                  "settings")  # fmt: skip
    settings, bad = from_dict(doc)
    if not bad:
        return Loaded(settings)
    them = "it" if len(bad) == 1 else "them"
    return Loaded(settings, f"{where}: bad {', '.join(bad)}; using the defaults for {them}")


def from_dict(doc: dict) -> tuple[Settings, list[str]]:
    """Settings from a parsed file, and the names of the fields whose values were bad (those
    keep their defaults)."""
    settings, bad = Settings(), []
    for name in SAVED:
        if name not in doc:
            continue
        value = _READERS[name](doc[name])
        if value is None:
            bad.append(name)
        else:
            setattr(settings, name, value)
    return settings, bad


def _number(lo: float, hi: float):
    def read(v):
        if isinstance(v, bool) or not isinstance(v, int | float):
            return None
        v = float(v)
        return v if math.isfinite(v) and lo <= v <= hi else None

    return read


def _flag(v):
    return v if isinstance(v, bool) else None


def _window_size(v):
    if not isinstance(v, list) or len(v) != 2:
        return None
    if not all(isinstance(n, int) and not isinstance(n, bool) for n in v):
        return None
    (w, h), (w0, w1), (h0, h1) = v, WINDOW_WIDTH, WINDOW_HEIGHT
    return (w, h) if w0 <= w <= w1 and h0 <= h <= h1 else None


def _units(v):
    try:
        return SpeedUnit(v)
    except (ValueError, TypeError):
        return None


def _bindings(v):
    """Every race action's keys: an action the file lacks keeps its default keys; a key that
    is not a key name, or that two actions share, makes the whole table bad."""
    if not isinstance(v, dict):
        return None
    table = dict(DEFAULT_BINDINGS)
    for action, keys in v.items():
        if action not in DEFAULT_BINDINGS:
            continue  # an action of another version
        if not isinstance(keys, list) or not 1 <= len(keys) <= MAX_KEYS_PER_ACTION:
            return None
        if not all(key_problem(k) is None for k in keys):
            return None
        table[action] = tuple(dict.fromkeys(keys))
    used = [k for keys in table.values() for k in keys]
    return table if len(used) == len(set(used)) else None


_READERS = {
    "master_volume": _number(0.0, 1.0),
    "engine_volume": _number(0.0, 1.0),
    "effects_volume": _number(0.0, 1.0),
    "muted": _flag,
    "window_size": _window_size,
    "fullscreen": _flag,
    "vsync": _flag,
    "antialias": _flag,
    "camera_distance": _number(*CAMERA_DISTANCE),
    "fov": _number(*FOV),
    "units": _units,
    "bindings": _bindings,
    "ghost": _flag,
}
assert set(_READERS) == set(SAVED), "every saved setting needs a reader"


# --- writing ------------------------------------------------------------------------------------
def to_dict(settings: Settings) -> dict:
    doc: dict = {"format": FORMAT, "version": VERSION}
    for name in SAVED:
        value = getattr(settings, name)
        if isinstance(value, SpeedUnit):
            value = value.value
        elif isinstance(value, tuple):
            value = list(value)
        elif isinstance(value, dict):
            value = {action: list(keys) for action, keys in value.items()}
        doc[name] = value
    return doc


def save(settings: Settings, path: str | Path | None = None) -> str | None:
    """Write the settings (atomically); None when written, else one line saying what failed."""
    path = settings_path() if path is None else Path(path)
    try:
        files.write_atomic(path, json.dumps(to_dict(settings), indent=1) + "\n")
    except OSError as err:  # WriteError: one line naming the file and the reason
        return f"settings not saved: {err}"
    return None


# --- key bindings -------------------------------------------------------------------------------
def key_problem(key) -> str | None:
    """Why `key` cannot be bound to a race action, or None. Keys are named as in
    gforce.intents.Key.key (lower case: "w", "up", "left shift", "space")."""
    if not isinstance(key, str) or not key or len(key) > MAX_KEY_NAME:
        return "not a key name"
    if not key.isprintable() or key != key.lower():
        return "not a key name"
    if key in RESERVED_KEYS:
        return f"{key_label(key)} is the game's own key"
    return None


def rebind(settings: Settings, action: str, key: str) -> str | None:
    """Make `key` the one key of `action` and take it away from any other action. An action
    left with no key gets back its default keys that are free, else the keys `action` just
    gave up (the two swap). Returns None, or one line saying why nothing changed."""
    if action not in DEFAULT_BINDINGS:
        return f"{files.display_name(action)} is not a race action"
    problem = key_problem(key)
    if problem is not None:
        return problem
    given_up = [k for k in settings.bindings.get(action, ()) if k != key]
    table = {name: tuple(k for k in keys if k != key) for name, keys in settings.bindings.items()}
    table[action] = (key,)
    for name, keys in table.items():
        if not keys:
            taken = {k for ks in table.values() for k in ks}
            free = [k for k in DEFAULT_BINDINGS[name] if k not in taken]
            table[name] = tuple(free or given_up)
    settings.bindings = table
    return None


def key_label(key: str) -> str:
    """A key as the player reads it: "W", "Up", "Left Shift"."""
    return key.upper() if len(key) == 1 else key.title()


def binding_label(keys) -> str:
    """An action's keys for the settings screen and the help: "W / Up"."""
    return " / ".join(key_label(k) for k in keys)


# --- what cannot change live --------------------------------------------------------------------
def antialias_note(wanted: bool, samples: int, software: bool) -> str | None:
    """What the player should know about anti-aliasing in this window, or None when the
    setting applies as it is. Multisampling is part of the GL context, made once when the
    window opens: a window opened without it can only get it at the next launch."""
    if not wanted or samples:
        return None
    if software:
        return "no anti-aliasing on a software renderer (it would halve the frame rate)"
    return "anti-aliasing applies at the next launch (this window was opened without it)"
