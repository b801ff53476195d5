"""The track document: the track being raced and edited, its undo history and its geometry.

Every change goes through `apply` (or undo, redo, replace). A command is validated at once
with the rules `gforce check` uses: the command checks the model (limits, G1 joints,
checkpoints), then the geometry is rebuilt for the segments it touched, which refuses folds,
turns faster than the car can follow, odd inversions, cusps and tracks over the geometry
budget. A refused command is taken back before it reaches the undo stack, the geometry is
left exactly as it was (TrackGeometry.rebuild is all-or-nothing), and the status line says
why and where. An accepted one is recorded and announced with a TrackChanged event.

Files: save back to the file opened, save-as into the user's track folder (shipped tracks are
never overwritten), atomic writes that keep `.bak`, and an autosave for crash recovery.
"""

from __future__ import annotations

import enum
import os
import time
from pathlib import Path

from . import files, resources
from .editor.commands import Command, EditRefused, ReplaceTrack
from .editor.stack import CommandStack
from .events import EditRefused as EditRefusedEvent
from .events import EventBus, TrackChanged
from .state import Status
from .track.build import TrackGeometry
from .track.model import Track, TrackError, TrackPoint
from .track.trackfile import load_track, save_track

AUTOSAVE_SECONDS = 30.0
UNDO_LIMIT = 500


class SaveResult(enum.Enum):
    SAVED = enum.auto()
    NEEDS_NAME = enum.auto()  # never saved, or a shipped track: ask for a name
    EXISTS = enum.auto()  # save-as onto another file: ask before overwriting
    BAD_NAME = enum.auto()
    FAILED = enum.auto()  # the status line says why


class OpenResult(enum.Enum):
    OPENED = enum.auto()
    FAILED = enum.auto()  # the status line says why; the current track stays


def short_reason(err: Exception) -> str:
    """The gist of a refusal for the status line: its first clause, without 'track: '."""
    text = " ".join(str(err).split())
    if text.startswith("track: "):
        text = text[len("track: ") :]
    if ";" in text:
        text = text[: text.index(";")]
    return text if len(text) <= 110 else text[:109] + "…"


def new_track() -> Track:
    """Ctrl+N: one gentle curve to start from."""
    pts = [
        TrackPoint((0.0, 0.0, 0.0), 0.0, 14.0),
        TrackPoint((40.0, 0.0, 0.0), 0.0, 14.0),
        TrackPoint((80.0, 0.0, 10.0), 0.0, 14.0),
        TrackPoint((120.0, 0.0, 30.0), 0.0, 14.0),
    ]
    return Track(pts, [[0, 1, 2, 3]], False, "New Track")


class TrackDocument:
    def __init__(self, track: Track, path: Path | None, bus: EventBus, status: Status,
                 recovery=None, geometry: TrackGeometry | None = None):  # fmt: skip
        """recovery: this game's gforce.recovery.RecoveryStore (None: no autosave)."""
        self.track = track
        self.path = path
        self.bus = bus
        self.status = status
        self.recovery = recovery
        self.stack = CommandStack(UNDO_LIMIT)
        self.geometry = geometry if geometry is not None else TrackGeometry(track)
        self.recovery_written = False  # this game's autosave holds unsaved work
        self._autosave_failing = False
        self.last_autosave = time.monotonic()

    @classmethod
    def open(cls, path: str | os.PathLike, bus: EventBus, status: Status,
             recovery=None) -> TrackDocument:  # fmt: skip
        """Raises TrackError (one line) when the file cannot be read or built."""
        path = Path(path)
        return cls(load_track(path), path, bus, status, recovery)

    # --- what it is ---------------------------------------------------------------------------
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
        name = files.display_name(self.path.name) if self.path else \
            f"{self.track.name} (not saved)"  # fmt: skip
        return f"GForce — {name}{' •' if self.dirty else ''}"

    # --- editing ------------------------------------------------------------------------------
    def apply(self, command: Command) -> bool:
        """Validate and apply one command; False (with the reason on the status line, and the
        track and geometry as they were) when it is refused."""
        track = self.track
        try:
            command.do(track)
        except EditRefused as refusal:
            return self._refused(str(refusal))
        dirty = command.dirty(track)
        try:
            changed = self.geometry.rebuild(dirty)
        except TrackError as err:
            command.undo(track)
            return self._refused(f"refused: {short_reason(err)}")
        except MemoryError:
            command.undo(track)
            return self._refused("refused: the track would be too big to build")
        self.stack.record(command, track)
        self._changed(None if dirty is None else changed)
        return True

    def _refused(self, reason: str) -> bool:
        self.status.show(reason, 6.0)
        self.bus.send(EditRefusedEvent(reason))
        return False

    def begin_macro(self, text: str) -> None:
        self.stack.begin_macro(text)

    def end_macro(self) -> None:
        if self.stack.in_macro():
            self.stack.end_macro()

    def end_gesture(self) -> None:
        """A drag or a held key ended: the next edit is a new undo step (and a compound edit
        left open, an E-drag cut short by a dialog or the race, is closed as it stands)."""
        while self.stack.in_macro():
            self.stack.end_macro()
        self.stack.close_merge()

    def undo(self) -> None:
        self.end_gesture()
        if not self.stack.can_undo():
            self.status.show("nothing to undo")
            return
        text = self.stack.undo_text()
        if self._step(self.stack.undo, self.stack.redo):
            self.status.show(f"undo: {text}", 2.0)

    def redo(self) -> None:
        self.end_gesture()
        if not self.stack.can_redo():
            self.status.show("nothing to redo")
            return
        text = self.stack.redo_text()
        if self._step(self.stack.redo, self.stack.undo):
            self.status.show(f"redo: {text}", 2.0)

    def _step(self, forward, back) -> bool:
        """Undo or redo, then build. Every state on the stack was built once, so this fails
        only if the generator's rules grew stricter since; then the step is taken back."""
        dirty = forward(self.track)
        try:
            changed = self.geometry.rebuild(dirty)
        except (TrackError, MemoryError) as err:
            back(self.track)
            self._refused(f"cannot go back there: {short_reason(err)}")
            return False
        self._changed(None if dirty is None else changed)
        return True

    def _changed(self, segments: set[int] | None, opened: bool = False) -> None:
        if segments is not None and not segments:
            return  # nothing to re-mesh (a command that changed no geometry)
        self.bus.send(TrackChanged(None if segments is None else frozenset(segments), opened))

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
        except (TrackError, MemoryError) as err:
            command.undo(self.track)
            self.status.show(f"{track.name}: {short_reason(err)}", 8.0)
            return False
        self.geometry = geometry
        self.stack.clear()
        if not saved:
            self.stack.reset_clean()
        self.path = path
        self._changed(None, opened=True)
        return True

    def open_file(self, path: Path) -> OpenResult:
        try:
            track = load_track(path)
        except TrackError as err:
            self.status.show(files.display_name(str(err)), 8.0)
            return OpenResult.FAILED
        if not self.replace(track, Path(path)):
            return OpenResult.FAILED
        self.status.show(f"opened {files.display_name(Path(path).name)}", 3.0)
        return OpenResult.OPENED

    # --- saving -------------------------------------------------------------------------------
    def save(self) -> SaveResult:
        """Save back to the file opened; NEEDS_NAME when a name must be asked for."""
        if self.path is None or self.shipped:
            return SaveResult.NEEDS_NAME
        return self._write(self.path)

    def save_as_target(self, name: str) -> Path | None:
        stem = files.safe_track_name(name)
        return files.user_tracks_dir() / f"{stem}.trk" if stem else None

    def save_as(self, name: str, overwrite: bool = False) -> SaveResult:
        """Save into the user's track folder under a name the player typed."""
        target = self.save_as_target(name)
        if target is None:
            reason = files.track_name_problem(name) or "that name cannot be a file name"
            self.status.show(reason, 6.0)
            return SaveResult.BAD_NAME
        if target.exists() and not overwrite and target != self.path:
            return SaveResult.EXISTS
        renamed = self.track.name in ("", "New Track", "Untitled") or self.shipped
        old_name = self.track.name
        if renamed:
            self.track.name = target.stem
        result = self._write(target)
        if result is SaveResult.SAVED:
            self.path = target
        elif renamed:
            self.track.name = old_name
        return result

    def _write(self, target: Path) -> SaveResult:
        self.end_gesture()
        try:
            save_track(self.track, target)
        except TrackError as err:
            self.status.show(files.display_name(str(err)), 8.0)
            return SaveResult.FAILED
        self.stack.set_clean()
        where = files.display_name(str(target.parent))
        self.status.show(f"saved {files.display_name(target.name)} in {where}", 5.0)
        self._clear_recovery()
        return SaveResult.SAVED

    # --- autosave -----------------------------------------------------------------------------
    def autosave_due(self, now: float | None = None) -> bool:
        """Called every frame: the 30 s start at the first unsaved change; once the work is
        saved (or undone) again, the autosave it left is due to go."""
        now = time.monotonic() if now is None else now
        if not self.dirty:
            self.last_autosave = now
            return self.recovery_written
        return now - self.last_autosave >= AUTOSAVE_SECONDS

    def autosave(self, force: bool = False) -> None:
        """Unsaved work goes to this game's autosave; with none, the autosave goes.
        force: only write (a crash is under way: never remove anything then)."""
        self.last_autosave = time.monotonic()
        if self.recovery is None:
            return
        if not self.dirty:
            if force:
                return
            self._clear_recovery()
            return
        try:
            self.recovery.write(self.track, self.path)
        except OSError as err:  # said once, until an autosave works again
            if not self._autosave_failing:
                self.status.show(f"autosave failed: {files.display_name(str(err))}", 8.0)
            self._autosave_failing = True
        else:
            self.recovery_written = True
            self._autosave_failing = False

    def discard_autosave(self) -> None:
        """The player chose to drop the unsaved work (quit without saving)."""
        self._clear_recovery()

    def _clear_recovery(self) -> None:
        if self.recovery is not None and self.recovery_written:
            try:
                self.recovery.clear()
            except OSError:
                pass  # an autosave that outlives its save is offered again: nothing is lost
            self.recovery_written = False
