"""The track being raced and edited: its file, its undo history, its built geometry.

Every change goes through `apply` (a command on the undo stack); the segments it touched are
collected in `pending` for the regeneration system, which rebuilds only those. Files: save back
to the file opened, save-as into the user's folder (shipped tracks are never overwritten),
atomic writes with `.bak`, and a recovery file written by autosave and removed on a clean exit.
"""

from __future__ import annotations

import json
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from gforce.editor.commands import Command, EditRefused, PointValues, ReplaceTrack
from gforce.editor.stack import CommandStack

from . import resources
from .track.build import TrackGeometry
from .track.model import Track, TrackError, TrackPoint
from .track.trackfile import dumps_track, load_track, loads_track, save_track

AUTOSAVE_SECONDS = 30.0
UNDO_LIMIT = 500
_NAME_OK = re.compile(r"[^A-Za-z0-9 _.-]+")


def sanitize_name(name: str) -> str:
    """A file name that stays inside the user's folder: no separators, no leading dots."""
    stem = name.strip()
    if stem.lower().endswith(".trk"):
        stem = stem[:-4]
    stem = _NAME_OK.sub("_", stem).strip(" .")
    stem = stem[:64].strip(" .")
    return stem


def short_reason(err: Exception) -> str:
    """The gist of a generator's refusal, for the status line: its first clause, without
    the place when that is the whole track."""
    text = str(err).strip()
    if text.startswith("track: "):
        text = text[len("track: ") :]
    for cut in (";", " ("):
        if cut in text:
            text = text[: text.index(cut)]
    return text if len(text) <= 90 else text[:89] + "…"


def new_track() -> Track:
    """Ctrl+N: one gentle curve to start from."""
    pts = [
        TrackPoint((0.0, 0.0, 0.0), 0.0, 14.0),
        TrackPoint((40.0, 0.0, 0.0), 0.0, 14.0),
        TrackPoint((80.0, 0.0, 10.0), 0.0, 14.0),
        TrackPoint((120.0, 0.0, 30.0), 0.0, 14.0),
    ]
    return Track(pts, [[0, 1, 2, 3]], False, "New Track")


@dataclass
class Status:
    text: str = ""
    until: float = 0.0

    def show(self, text: str, seconds: float = 4.0) -> None:
        self.text, self.until = text, time.monotonic() + seconds

    def current(self) -> str:
        return self.text if time.monotonic() < self.until else ""


@dataclass
class Session:
    track: Track
    path: Path | None = None  # the file it was opened from (None: never saved)
    stack: CommandStack = field(default_factory=lambda: CommandStack(UNDO_LIMIT))
    status: Status = field(default_factory=Status)
    geometry: TrackGeometry | None = None
    pending: set[int] | None = field(default_factory=set)  # None: rebuild everything
    structure_version: int = 0  # bumps on structural edits (entities are recreated)
    last_autosave: float = field(default_factory=time.monotonic)
    refusals: int = 0  # bumps when the generator refused an edit: tools cancel their drags
    recovery_written: bool = False  # this session left a recovery file behind
    edit_started: float | None = None  # perf_counter when a drag event came in (benchmarks)

    def __post_init__(self) -> None:
        if self.geometry is None:
            self.geometry = TrackGeometry(self.track)
        self.stack.set_clean()
        self._mark_built()

    def _mark_built(self) -> None:
        """The geometry matches the track: remember the step it was built for, so that an
        edit the generator refuses is taken back to exactly here."""
        self._built_top = self.stack.top()
        self._built_latest = self.stack.latest()
        self._merged_since_build = False
        # (attribute, point) -> its value when last built, while only point values changed
        self._built_values: dict[tuple[str, int], object] | None = {}

    # --- opening ----------------------------------------------------------------------------
    @classmethod
    def open(cls, path: str | os.PathLike) -> Session:
        path = Path(path)
        return cls(load_track(path), path)

    @property
    def shipped(self) -> bool:
        """Opened from the shipped tracks: saving writes the user's own copy instead."""
        if self.path is None:
            return False
        try:
            return self.path.resolve().parent == resources.shipped_tracks_dir().resolve()
        except OSError:
            return False

    @property
    def dirty(self) -> bool:
        return not self.stack.is_clean()

    def title(self) -> str:
        name = self.path.name if self.path else f"{self.track.name} (not saved)"
        return f"GForce — {name}{' •' if self.dirty else ''}"

    # --- editing ----------------------------------------------------------------------------
    def apply(self, command: Command) -> bool:
        """Run a command through the undo stack; False (and a status message) if refused."""
        latest = self.stack.latest()
        try:
            touched = self.stack.push(command, self.track)
        except EditRefused as refusal:
            self.status.show(str(refusal))
            return False
        if self.stack.latest() is latest and not command.obsolete:
            self._merged_since_build = True  # a drag went on: the command built last grew
        if isinstance(command, PointValues) and self._built_values is not None:
            for i, (old, _) in command.changes.items():
                self._built_values.setdefault((command.attr, i), old)
        else:
            self._built_values = None
        self._touch(touched)
        return True

    def undo(self) -> None:
        if not self.stack.can_undo():
            self.status.show("nothing to undo")
            return
        text = self.stack.undo_text()
        self._touch(self.stack.undo(self.track))
        self.status.show(f"undo: {text}", 2.0)

    def redo(self) -> None:
        if not self.stack.can_redo():
            self.status.show("nothing to redo")
            return
        text = self.stack.redo_text()
        self._touch(self.stack.redo(self.track))
        self.status.show(f"redo: {text}", 2.0)

    def end_gesture(self) -> None:
        """A drag or a held key ended: the next edit is a new undo step (and a compound edit
        left open, an E-drag cut short by a dialog or the race, is closed as it stands)."""
        while self.stack.in_macro():
            self.stack.end_macro()
        self.stack.close_merge()

    def _touch(self, touched: set[int] | None) -> None:
        if touched is None or self.pending is None:
            self.pending = None
            self.structure_version += 1
        else:
            self.pending |= touched

    def rebuild(self) -> set[int] | None:
        """Rebuild what changed; returns the segments re-meshed (None: everything)."""
        pending, self.pending = self.pending, set()
        if pending is not None and not pending:
            return set()
        try:
            if pending is None:  # structural: the geometry keeps the segments that stayed
                self.geometry.rebuild(None)
                changed = None
            else:
                changed = self.geometry.rebuild(pending)
        except TrackError as err:  # an edit the generator cannot build: take it back at once
            self.status.show(f"refused: {short_reason(err)}", 6.0)
            self.refusals += 1
            self._take_back()
            self.structure_version += 1
            return None
        self._mark_built()
        return changed

    def _take_back(self) -> None:
        """Back to the state last built (every edit since goes), then build that. A drag
        that went too far stops where it was last built; other edits go back whole."""
        stack, track = self.stack, self.track
        latest, values = stack.latest(), self._built_values
        if (values and latest is self._built_latest and isinstance(latest, PointValues)
                and all(attr == latest.attr for attr, _ in values)):  # fmt: skip
            latest.retract(track, {i: v for (_, i), v in values.items()})
            stack.drop_latest_if_obsolete()
            stack.close_merge()
            self.geometry = TrackGeometry(track)
            self.pending = set()
            self._mark_built()
            return
        while stack.in_macro():
            stack.abort_macro(track)
        steps = stack.distance_to(self._built_top)
        if steps is None:  # the history was trimmed past it: take back the latest step
            steps = -1
        for _ in range(-steps):
            stack.undo(track)
        for _ in range(steps):
            stack.redo(track)
        if self._merged_since_build and stack.can_undo():
            stack.undo(track)  # a drag grew the step built last: the whole drag goes
        while True:
            try:
                self.geometry = TrackGeometry(track)
            except TrackError:
                if not stack.can_undo():
                    raise
                stack.undo(track)
                continue
            break
        self.pending = set()
        self._mark_built()

    # --- files ------------------------------------------------------------------------------
    def save(self) -> str:
        """Save back to the file opened. Returns "saved", or "ask-name" when a name is needed."""
        if self.path is None or self.shipped:
            return "ask-name"
        self.end_gesture()
        save_track(self.track, self.path)
        self.stack.set_clean()
        self.status.show(f"saved {self.path.name}")
        self._saved()
        return "saved"

    def save_as_target(self, name: str) -> Path | None:
        stem = sanitize_name(name)
        return resources.user_tracks_dir() / f"{stem}.trk" if stem else None

    def save_as(self, name: str, overwrite: bool = False) -> str:
        """Save into the user's folder: "saved", "exists" (ask first) or "bad-name"."""
        target = self.save_as_target(name)
        if target is None:
            return "bad-name"
        if target.exists() and not overwrite and target != self.path:
            return "exists"
        self.end_gesture()
        if self.track.name in ("", "New Track", "Untitled") or self.shipped:
            self.track.name = sanitize_name(name)
        save_track(self.track, target)
        self.path = target
        self.stack.set_clean()
        self.status.show(f"saved {target.name}")
        self._saved()
        return "saved"

    def _saved(self) -> None:
        if self.recovery_written:
            clear_recovery()
            self.recovery_written = False

    def replace(self, track: Track, path: Path | None, saved: bool = True) -> bool:
        """Open or new: another track in a fresh history, its file `path`; saved=False keeps
        it unsaved (a restored recovery). False, with a message, when it cannot be built."""
        self.end_gesture()
        command = ReplaceTrack(track, "open track" if path else "new track")
        try:
            command.do(self.track)
        except EditRefused as refusal:
            self.status.show(str(refusal), 8.0)
            return False
        try:
            geometry = TrackGeometry(self.track)
        except TrackError as err:
            command.undo(self.track)
            self.status.show(f"{track.name}: {err}", 8.0)
            return False
        self.geometry = geometry
        self.stack.clear()
        if not saved:
            self.stack.reset_clean()
        self.path = path
        self.pending = set()
        self.structure_version += 1  # every entity and buffer is made again
        self._mark_built()
        return True

    # --- autosave and recovery --------------------------------------------------------------
    def autosave_due(self, now: float | None = None) -> bool:
        """Called every frame: the 30 s start at the first unsaved change; once the work is
        saved (or undone) again, the recovery file it left is due to go."""
        now = time.monotonic() if now is None else now
        if not self.dirty:
            self.last_autosave = now
            return self.recovery_written
        return now - self.last_autosave >= AUTOSAVE_SECONDS

    def autosave(self) -> None:
        """Unsaved work goes to the recovery file; with none, the file goes."""
        self.last_autosave = time.monotonic()
        try:
            if self.dirty:
                write_recovery(self.track, self.path)
                self.recovery_written = True
            elif self.recovery_written:
                clear_recovery()
                self.recovery_written = False
        except OSError as err:
            self.status.show(f"autosave failed: {err.strerror or err}")


def recovery_path() -> Path:
    return resources.user_data_dir() / "recovery.trk"


def write_recovery(track: Track, original: Path | None) -> None:
    """The unsaved track beside a note of which file it came from, both written atomically."""
    folder = recovery_path().parent
    folder.mkdir(parents=True, exist_ok=True)
    meta = json.dumps({"original": str(original) if original else None, "time": time.time()})
    for path, text in ((recovery_path(), dumps_track(track)),
                       (recovery_path().with_suffix(".json"), meta)):  # fmt: skip
        tmp = path.with_name(f".{path.name}.tmp")
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)


def read_recovery() -> tuple[Track, Path | None] | None:
    """The track left by a crash, if any (and readable)."""
    path = recovery_path()
    if not path.exists():
        return None
    try:
        track, _ = loads_track(path.read_bytes(), str(path))
        meta = json.loads(path.with_suffix(".json").read_text(encoding="utf-8"))
        original = Path(meta["original"]) if meta.get("original") else None
    except (TrackError, OSError, ValueError, KeyError, TypeError):
        return None
    return track, original


def clear_recovery() -> None:
    for path in (recovery_path(), recovery_path().with_suffix(".json")):
        try:
            path.unlink()
        except FileNotFoundError:
            pass
