"""The track list the menu shows: the shipped tracks, then the player's own, each with its name,
kind, length, the player's best time and medal, and the content hash that keys its caches.

A track's length needs its geometry (tens of milliseconds), so it is kept in the user cache
folder by content hash: only a track never seen before is built. A file that cannot be read
is left out and named in `Catalog.problems`. The last track raced is remembered in the user
data folder, so the menu's "Race" and a plain `gforce` start from it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from . import files, resources
from .race import RecordStore
from .track.model import Track, TrackError
from .track.trackfile import content_hash, load_track

LENGTHS_FOLDER = "lengths"  # in the user cache folder: <content_hash>.json
LAST_TRACK_FILE = "last-track.json"  # in the user data folder
MAX_SMALL_FILE = 64 * 1024


@dataclass(frozen=True)
class CatalogEntry:
    path: Path
    track: Track
    shipped: bool
    length: float  # metres along the centre line
    key: str  # gforce.track.trackfile.content_hash: thumbnails, ghosts, author times
    best: float | None = None  # the player's best lap (circuit) or run (sprint), seconds
    medal: object = None  # gforce.medals.Medal earned with `best`, or None
    author: float | None = None  # the autopilot's time, None until computed

    @property
    def name(self) -> str:
        return self.track.name or self.path.stem

    @property
    def kind(self) -> str:
        return "circuit" if self.track.closed else "sprint"


@dataclass
class Catalog:
    entries: list[CatalogEntry] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  # one line per track left out

    def index_of(self, path: Path | None) -> int | None:
        if path is None:
            return None
        target = _resolved(path)
        for i, entry in enumerate(self.entries):
            if _resolved(entry.path) == target:
                return i
        return None

    def after(self, path: Path | None) -> CatalogEntry | None:
        """The entry after `path` (wrapping round); the first when `path` is not listed."""
        if not self.entries:
            return None
        i = self.index_of(path)
        return self.entries[0 if i is None else (i + 1) % len(self.entries)]


def load_catalog() -> Catalog:
    """Every shipped track, then the player's tracks (by file name); never raises."""
    catalog = Catalog()
    for path in resources.shipped_tracks():
        _add(catalog, path, shipped=True)
    for path in user_track_files():
        _add(catalog, path, shipped=False)
    return catalog


def user_track_files() -> list[Path]:
    folder = files.user_tracks_dir()
    try:
        return sorted(p for p in folder.glob("*.trk") if p.is_file()) if folder.is_dir() else []
    except OSError:
        return []


def _add(catalog: Catalog, path: Path, shipped: bool) -> None:
    try:
        track = load_track(path)
        key = content_hash(track)
        length = track_length(track, key)
    except (TrackError, MemoryError, OSError) as err:
        catalog.problems.append(files.display_name(str(err)) or files.display_name(path.name))
        return
    best = _best_time(track)
    medal, author = medal_and_author(track, best)
    catalog.entries.append(CatalogEntry(path, track, shipped, length, key, best, medal, author))


def _best_time(track: Track) -> float | None:
    lap = RecordStore(track).load().best_lap
    return None if lap is None else lap.time


def medal_and_author(track: Track, best: float | None) -> tuple[object, float | None]:
    """(medal earned with `best`, author time) from gforce.medals; (None, None) while that
    module is missing or cannot say (the browser then shows no medal, never an error)."""
    try:
        from . import medals  # type: ignore[attr-defined]
    except ImportError:
        return None, None
    try:
        author = medals.author_time(track)
        medal = medals.medal_for(track, best) if best is not None else None
    except Exception:  # noqa: BLE001 - a medal never stops the menu
        return None, None
    return medal, author


def track_length(track: Track, key: str | None = None) -> float:
    """The centre line's length: from the cache when this content was measured before, else
    built once and cached (a cache that cannot be written only costs the next build)."""
    key = key or content_hash(track)
    path = files.user_cache_dir() / LENGTHS_FOLDER / f"{key}.json"
    try:
        length = float(json.loads(files.read_regular(path, MAX_SMALL_FILE))["length"])
        if math.isfinite(length) and length > 0:
            return length
    except (OSError, ValueError, KeyError, TypeError):
        pass
    from .track.build import TrackGeometry

    length = round(float(TrackGeometry(track).length), 3)  # as cached: the same every time
    try:
        files.write_atomic(path, json.dumps({"length": length}))
    except OSError:
        pass
    return length


def remember_last(path: Path | None) -> None:
    """The track just raced, for the next `gforce` and the menu's "Race"."""
    if path is None:
        return
    try:
        doc = json.dumps({"path": str(Path(path).resolve())}, ensure_ascii=False)
        files.write_atomic(files.user_data_dir() / LAST_TRACK_FILE, doc)
    except (OSError, ValueError):
        pass


def last_track() -> Path | None:
    """The track raced last, if it is still a file; else None."""
    try:
        raw = files.read_regular(files.user_data_dir() / LAST_TRACK_FILE, MAX_SMALL_FILE)
        path = Path(json.loads(raw.decode("utf-8"))["path"])
        return path if path.is_file() else None
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _resolved(path: Path) -> Path:
    try:
        return Path(path).resolve()
    except OSError:
        return Path(path)
