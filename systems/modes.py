"""Modes and requests: Tab between race and editor, the pause menu, help, fullscreen, and the
file flows (save, save as, open, new, quit) that never drop unsaved work without asking."""

from __future__ import annotations

import time
from pathlib import Path

import esper
import numpy as np

from gforce.intents import Key, Quit, Resize
from gforce import resources
from gforce.context import EDITOR, RACE
from gforce.session import clear_recovery, new_track, read_recovery, sanitize_name
from gforce.track.model import TrackError
from gforce.track.trackfile import load_track

from .ui import Dialog

CAR_VIEW_DISTANCE = 80.0  # Tab from the race: the editor looks at the car from this far


class ModeSystem(esper.Processor):
    def __init__(self, ctx, window=None, on_race_start=None):
        self.ctx = ctx
        self.window = window
        self.on_race_start = on_race_start  # (re)starts the race on the current track
        self._title = ""
        self.frame_track()

    def frame_track(self) -> None:
        """The editor's view of a track just opened: its start, close enough to see the road."""
        ctx = self.ctx
        if ctx.tool is not None:
            ctx.tool.frame_start(ctx.session.geometry, ctx.size)

    # --- per frame --------------------------------------------------------------------------
    def process(self) -> None:
        ctx = self.ctx
        for intent in ctx.intents:
            if isinstance(intent, Quit):
                self.request_quit()
            elif isinstance(intent, Resize):
                ctx.size = intent.size
            elif isinstance(intent, Key) and ctx.dialog is None:
                self._global_key(intent)
        requests, ctx.requests = ctx.requests, []
        for request in requests:
            self.handle(request)
        dragging = ctx.tool is not None and ctx.tool.dragging_point
        if not dragging and ctx.session.autosave_due():
            ctx.session.autosave()
        title = ctx.session.title()
        if self.window is not None and title != self._title:
            self.window.set_title(title)
            self._title = title

    def _global_key(self, ev: Key) -> None:
        ctx = self.ctx
        if ev.key == "f11" and self.window is not None:
            self.window.toggle_fullscreen()
            ctx.size = self.window.size
        elif ev.key == "f1":
            ctx.show_help = not ctx.show_help
        elif ev.key == "escape":
            if ctx.show_help:
                ctx.show_help = False
            else:
                self.pause_menu()
        elif ctx.mode == RACE and ev.key == "tab":
            self.handle("editor")

    # --- requests ---------------------------------------------------------------------------
    def handle(self, request: str) -> None:
        handlers = {
            "race": self.to_race,
            "editor": self.to_editor,
            "save": self.save,
            "save-as": self.save_as_dialog,
            "open": lambda: self.unless_unsaved(self.open_dialog),
            "new": lambda: self.unless_unsaved(self.new),
            "quit": self.request_quit,
        }
        handler = handlers.get(request)
        if handler:
            handler()

    def to_race(self) -> None:
        ctx = self.ctx
        if ctx.tool is not None:
            ctx.tool.release()
        ctx.session.end_gesture()
        if ctx.session.dirty:
            ctx.session.autosave()  # switching to race writes the recovery file
        ctx.switch_mode(RACE)
        ctx.paused = False
        if self.on_race_start:
            self.on_race_start()

    def to_editor(self) -> None:
        ctx = self.ctx
        ctx.switch_mode(EDITOR)
        ctx.paused = False
        car = self.car_state()
        if car is not None and ctx.orbit is not None:  # look over the car, the way it faces
            ctx.orbit.target = np.array(car.position, dtype=np.float64)
            ctx.orbit.distance = CAR_VIEW_DISTANCE
            fwd = np.asarray(car.forward, dtype=np.float64)
            if np.hypot(fwd[0], fwd[2]) > 1e-6:
                ctx.orbit.yaw = float(np.degrees(np.arctan2(-fwd[0], -fwd[2]))) % 360.0
            ctx.orbit.pitch = 35.0

    def car_state(self):
        from gforce.components.car import Car

        for _, car in esper.get_component(Car):
            return car.state
        return None

    def car_position(self):
        car = self.car_state()
        return None if car is None else car.position

    def pause_menu(self) -> None:
        ctx = self.ctx
        ctx.paused = True

        def resume():
            ctx.paused = False

        other = ("Edit this track", self.to_editor) if ctx.mode == RACE else \
            ("Race this track", self.to_race)  # fmt: skip
        items = [("Resume", resume), other]
        if ctx.mode == RACE:
            items.append(("Restart race", lambda: (resume(), self.on_race_start and
                                                   self.on_race_start())))  # fmt: skip
        else:
            items += [("Save", lambda: (resume(), self.handle("save"))),
                      ("New track", lambda: (resume(), self.handle("new")))]  # fmt: skip
        items += [("Open track...", lambda: (resume(), self.handle("open"))),
                  ("Keys", lambda: (resume(), setattr(ctx, "show_help", True))),
                  ("Quit", lambda: (resume(), self.request_quit()))]  # fmt: skip
        ctx.dialog = Dialog("Paused", items, on_cancel=resume)

    # --- files ------------------------------------------------------------------------------
    def save(self, then=None) -> None:
        session = self.ctx.session
        try:
            result = session.save()
        except TrackError as err:
            session.status.show(_brief(err, session.path), 8.0)
            return
        if result == "ask-name":
            self.save_as_dialog(then)
        elif then:
            then()

    def save_as_dialog(self, then=None, text: str | None = None) -> None:
        session = self.ctx.session
        start = session.path.stem if session.path else sanitize_name(session.track.name)
        if session.shipped:
            start = f"my {start}"
        if text is not None:
            start = text

        def submit(name: str) -> None:
            self._save_as(name, then)

        names = [(p.stem, None) for p in _user_tracks()]
        self.ctx.dialog = Dialog("Save track as", names, selected=-1, text=start,
                                 on_text=submit, hint="Enter saves, Esc cancels")  # fmt: skip

    def _save_as(self, name: str, then, overwrite: bool = False) -> None:
        session, ctx = self.ctx.session, self.ctx
        try:
            result = session.save_as(name, overwrite=overwrite)
        except TrackError as err:
            session.status.show(_brief(err, session.save_as_target(name)), 8.0)
            ctx.dialog = None
            return
        if result == "bad-name":
            session.status.show("type a name made of letters, digits, spaces, - or _")
            return
        if result == "exists":
            target = session.save_as_target(name)
            ctx.dialog = Dialog(f"{target.name} exists: overwrite it?", [
                ("Overwrite", lambda: self._save_as(name, then, overwrite=True)),
                ("Cancel", lambda: self.save_as_dialog(then, name)),
            ])  # fmt: skip
            return
        ctx.dialog = None
        if then:
            then()

    def unless_unsaved(self, action) -> None:
        """Run action, asking first (save / discard / cancel) if there are unsaved changes."""
        session = self.ctx.session
        if not session.dirty:
            action()
            return
        self.ctx.dialog = Dialog("Unsaved changes", [
            ("Save them first", lambda: self.save(then=action)),
            ("Discard them", action),
            ("Cancel", None),
        ])  # fmt: skip

    def open_dialog(self) -> None:
        items = [(f"{p.stem}  (shipped)", _opener(self, p)) for p in resources.shipped_tracks()]
        items += [(f"{p.stem}  (yours)", _opener(self, p)) for p in _user_tracks()]
        self.ctx.dialog = Dialog("Open track", items, hint="Enter opens, Esc cancels")

    def open_path(self, path: Path) -> None:
        session = self.ctx.session
        try:
            track = load_track(path)
        except TrackError as err:
            session.status.show(_brief(err, path), 8.0)
            return
        if session.replace(track, Path(path)):
            self._after_replace()
            session.status.show(f"opened {Path(path).name}", 3.0)

    def new(self) -> None:
        if self.ctx.session.replace(new_track(), None):
            self._after_replace()
            self.ctx.session.status.show("a new track: E+drag from its end adds a segment", 6.0)

    def _after_replace(self) -> None:
        ctx = self.ctx
        if ctx.tool is not None:
            ctx.tool.release()
            ctx.tool.selected = None
        self.frame_track()
        if ctx.mode == RACE and self.on_race_start:
            ctx.session.rebuild()
            self.on_race_start()

    def request_quit(self) -> None:
        def leave():
            if self.ctx.session.recovery_written:
                clear_recovery()
            self.ctx.quit = True

        self.unless_unsaved(leave)

    def offer_recovery(self) -> bool:
        """After a crash: offer the autosaved track. True if a dialog was opened."""
        found = read_recovery()
        if found is None:
            return False
        track, original = found

        def restore():
            session = self.ctx.session
            if session.replace(track, original, saved=False):
                session.recovery_written = True  # this session looks after the file now
                self._after_replace()
                session.status.show("restored the unsaved track: save it with Ctrl+S", 8.0)

        stamp = time.strftime("%H:%M", time.localtime(_recovery_time()))
        self.ctx.dialog = Dialog(f"Restore unsaved work on {track.name!r} from {stamp}?", [
            ("Restore it", restore),
            ("Discard it", clear_recovery),
        ], on_cancel=None)  # fmt: skip
        return True


def _brief(err: Exception, path: Path | None) -> str:
    """A file error for the status line: the file's name rather than its whole path."""
    text = str(err)
    return text.replace(str(path), Path(path).name) if path is not None else text


def _opener(system: ModeSystem, path: Path):
    return lambda: system.open_path(path)


def _user_tracks() -> list[Path]:
    folder = resources.user_tracks_dir()
    return sorted(folder.glob("*.trk")) if folder.is_dir() else []


def _recovery_time() -> float:
    from gforce.session import recovery_path

    try:
        return recovery_path().stat().st_mtime
    except OSError:
        return time.time()
