"""Where the shipped data (tracks, shaders) and the user's own files live.

Shipped files are package data of the `tracks` and `shaders` packages, so they are found the
same way from a source checkout and from an installed wheel. User files go to the platform's
user data folder (platformdirs), overridable with GFORCE_DATA_DIR for tests.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

APP_NAME = "gforce"


def shipped_tracks_dir() -> Path:
    return Path(str(resources.files("gforce.tracks")))


def default_track() -> Path:
    return shipped_tracks_dir() / "default.trk"


def shipped_tracks() -> list[Path]:
    return sorted(shipped_tracks_dir().glob("*.trk"))


def shader_source(name: str) -> str:
    return resources.files("gforce.shaders").joinpath(name).read_text(encoding="utf-8")


def user_data_dir() -> Path:
    override = os.environ.get("GFORCE_DATA_DIR")
    if override:
        return Path(override)
    from platformdirs import user_data_dir as _user_data_dir

    return Path(_user_data_dir(APP_NAME, appauthor=False))


def user_tracks_dir() -> Path:
    return user_data_dir() / "tracks"
