"""Where the shipped data lives: the tracks and shaders that come with the game.

Shipped files are package data of `gforce.tracks` and `gforce.shaders`, so they are found the
same way from a source checkout and from an installed wheel. The user's own folders are named
by gforce.files alone (re-exported here for older callers).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from . import files


def shipped_tracks_dir() -> Path:
    return Path(str(resources.files("gforce.tracks")))


def default_track() -> Path:
    return shipped_tracks_dir() / "default.trk"


def shipped_tracks() -> list[Path]:
    return sorted(shipped_tracks_dir().glob("*.trk"))


def shader_source(name: str) -> str:
    return resources.files("gforce.shaders").joinpath(name).read_text(encoding="utf-8")


# The user's folders are named in one place, gforce.files; these names stay for old callers.
user_data_dir = files.user_data_dir
user_tracks_dir = files.user_tracks_dir
