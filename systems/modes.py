"""Modes and files: Tab between race and editor, the pause menu, help, fullscreen, and the
file flows (save, save as, open, new, quit) that work in both modes and never drop unsaved
work without asking."""

from __future__ import annotations

import time
from pathlib import Path

import esper
import numpy as np

from gforce import files, resources
from gforce.components.car import Car
from gforce.document import OpenResult, SaveResult, new_track
from gforce.editor.precision import section_menu_items
from gforce.events import Request, Requested
from gforce.intents import Key, Quit, Resize
from gforce.physics.trackline import joint_s
from gforce.replay import SaveReplay, WatchReplay
from gforce.sim import CAR_LENGTH
from gforce.state import Mode

from .ui import Dialog

CAR_VIEW_DISTANCE = 80.0  # Tab from the race: the editor looks at the car from this far
# Keys that mean the same in the race and the editor (Ctrl held or not).
FILE_KEYS = {("s", True): Request.SAVE, ("f5", False): Request.SAVE,
             ("o", True): Request.OPEN, ("f6", False): Request.OPEN,
             ("n", True): Request.NEW}  # fmt: skip


class ModeSystem(esper.Processor):
    def __init__(self, ui, intents, view, document, tool, bus, window=None, recovery=None,
                 race_state=None):  # fmt: skip
        self.ui, self.intents, self.view = ui, intents, view
        self.document, self.tool, self.bus = document, tool, bus
        self.window, self.recovery = window, recovery
        self.race_state = race_state  # RaceState: where a test run starts
        self._editor_view: tuple | None = None  # the view to come back to after a test run
        self._title = ""
        bus.subscribe(Requested, lambda ev: self.handle(ev.request))
        ui.on_exit(Mode.EDITOR, self._leave_editor)
        ui.on_enter(Mode.EDITOR, self._look_at_car)
        self.frame_track()

    def frame_track(self) -> None:
        """The editor's view of a track just opened: its start, close enough to see the road."""
        self.tool.frame_start(self.document.geometry, self.view.size)

    # --- per frame ----------------------------------------------------------------------------
    def process(self) -> None:
        for intent in list(self.intents):
            if isinstance(intent, Quit):
                self.handle(Request.QUIT)
            elif isinstance(intent, Resize):
                self.view.size = intent.size
            elif isinstance(intent, Key) and self.ui.dialog is None:
                self._global_key(intent)
        title = self.document.title()
        if self.window is not None and title != self._title:
            self.window.set_title(title)
            self._title = title

    def _global_key(self, ev: Key) -> None:
        ui = self.ui
        if ui.mode is Mode.EDITOR and self.tool.panel.typing:
            return  # a value is being typed: Esc, Tab and the rest are the property panel's
        request = FILE_KEYS.get((ev.key, ev.ctrl))
        if ev.key == "s" and ev.ctrl and ev.shift:
            request = Request.SAVE_AS
        if request is not None:
            self.bus.send(Requested(request))
        elif ev.key == "f11" and self.window is not None:
            self.window.toggle_fullscreen()
            self.view.size = self.window.size
        elif ev.key == "f1":
            ui.show_help = not ui.show_help
        elif ev.key == "escape":
            if ui.show_help:
                ui.show_help = False
            elif ui.mode is Mode.EDITOR and self.tool.pieces.active:
                pass  # placing a piece: the editor's Esc cancels it
            elif ui.mode is Mode.EDITOR and self.tool.group.drop_extra(self.tool):
                pass  # several points selected: Esc first keeps just the primary one
            else:
                self.pause_menu()
        elif ev.key in ("tab", "f2") and ev.shift and ui.mode is Mode.EDITOR:
            self.bus.send(Requested(Request.RACE_FROM_HERE))
        elif ev.key in ("tab", "f2"):
            self.bus.send(Requested(Request.EDITOR if ui.mode is Mode.RACE else Request.RACE))

    # --- requests -----------------------------------------------------------------------------
    def handle(self, request: Request) -> None:
        handlers = {
            Request.RACE: self.race,
            Request.RACE_FROM_HERE: self.race_from_here,
            Request.EDITOR: lambda: self.ui.switch(Mode.EDITOR),
            Request.MENU: lambda: self.ui.switch(Mode.MENU),
            Request.RESTART: self.restart,
            Request.SAVE: self.save,
            Request.SAVE_AS: self.save_as_dialog,
            Request.OPEN: lambda: self.unless_unsaved(self.open_dialog),
            Request.NEW: lambda: self.unless_unsaved(self.new),
            Request.QUIT: self.request_quit,
        }
        handler = handlers.get(request)
        if handler:
            handler()

    def race(self) -> None:
        """The whole track, from the start line."""
        if self.race_state is not None:
            self.race_state.test_from = None
        self._editor_view = None
        self.ui.switch(Mode.RACE)

    def race_from_here(self) -> None:
        """A test run from the selected joint (or the joint that starts the selected point's
        segment); leaving the race comes back to this very editor view."""
        track, geom = self.document.track, self.document.geometry
        point = self.tool.selected
        if point is None or self.race_state is None:
            self.document.status.show("select a point to race from (Tab races the whole "
                                      "track)", 4.0)  # fmt: skip
            return
        joint = next((seg[0] for seg in track.segments if point in seg[:-1]), point)
        s = joint_s(geom, joint)
        if s is None or (not geom.closed and s >= geom.length - CAR_LENGTH):
            self.document.status.show("the track ends here: select an earlier point", 4.0)
            return
        orbit = self.view.orbit
        self._editor_view = (orbit.target.copy(), orbit.distance, orbit.yaw, orbit.pitch)
        self.race_state.test_from = s
        self.ui.switch(Mode.RACE)
        self.document.status.show(f"test run from point {joint}: no records are kept "
                                  "(Tab: back to the editor)", 5.0)  # fmt: skip

    def restart(self) -> None:
        """The race again from the start line (the race system starts it on entering)."""
        self.ui.switch(Mode.RACE)

    def _leave_editor(self) -> None:
        for event in self.tool.release():
            self.bus.send(event)
        self.document.end_gesture()
        if self.document.dirty:
            self.document.autosave()  # leaving the editor writes the crash-recovery file

    def _look_at_car(self) -> None:
        """Tab from the race: the editor looks over the car, the way it faces; after a test run
        ("race from here") it comes back to the view the run started from."""
        if self._editor_view is not None:
            orbit = self.view.orbit
            target, orbit.distance, orbit.yaw, orbit.pitch = self._editor_view
            orbit.target = target.copy()
            return
        for _, car in esper.get_component(Car):
            orbit = self.view.orbit
            orbit.target = np.array(car.state.position, dtype=np.float64)
            orbit.distance = CAR_VIEW_DISTANCE
            fwd = np.asarray(car.state.forward, dtype=np.float64)
            if np.hypot(fwd[0], fwd[2]) > 1e-6:
                orbit.yaw = float(np.degrees(np.arctan2(-fwd[0], -fwd[2]))) % 360.0
            orbit.pitch = 35.0
            return

    def pause_menu(self) -> None:
        ui = self.ui
        ui.paused = True

        def resume():
            ui.paused = False

        def then(request: Request):
            return lambda: (resume(), self.bus.send(Requested(request)))

        if ui.mode is Mode.RACE:
            items = [("Resume", resume), ("Restart race", then(Request.RESTART)),
                     ("Watch replay", lambda: (resume(), self.bus.send(WatchReplay()))),
                     ("Save replay", lambda: (resume(), self.bus.send(SaveReplay()))),
                     ("Edit this track", then(Request.EDITOR))]  # fmt: skip
        elif ui.mode is Mode.REPLAY:
            items = [("Resume", resume), ("Save replay", lambda: (resume(),
                                                                  self.bus.send(SaveReplay()))),
                     ("Back to the race", then(Request.RESTART)),
                     ("Edit this track", then(Request.EDITOR))]  # fmt: skip
        else:
            items = [("Resume", resume), ("Race this track", then(Request.RACE)),
                     ("Re-place ground and scenery", then(Request.PLACE_WORLD))]  # fmt: skip
            if self.tool.selected is not None:  # curl, walls, surface (editor/precision.py)
                items.append(("Cross-section and surface...", self.section_menu))
        items += [("Save", then(Request.SAVE)), ("Save as...", then(Request.SAVE_AS)),
                  ("Open track...", then(Request.OPEN)), ("New track", then(Request.NEW)),
                  ("Keys", lambda: (resume(), setattr(ui, "show_help", True))),
                  ("Main menu", then(Request.MENU)), ("Quit", then(Request.QUIT))]  # fmt: skip
        ui.dialog = Dialog("Paused", items, on_cancel=resume)

    def section_menu(self) -> None:
        """The selected point's curl and walls, and its segment's surface, as menu rows."""
        ui = self.ui

        def resume():
            ui.paused = False

        items = section_menu_items(self.tool, self.bus.send, resume)
        ui.paused = True
        ui.dialog = Dialog(f"Point {self.tool.selected}: cross-section and surface",
                           items + [("Back", resume)], on_cancel=resume)  # fmt: skip

    # --- files --------------------------------------------------------------------------------
    def save(self, then=None) -> None:
        result = self.document.save()
        if result is SaveResult.NEEDS_NAME:
            self.save_as_dialog(then)
        elif result is SaveResult.SAVED and then:
            then()

    def save_as_dialog(self, then=None, text: str | None = None) -> None:
        doc = self.document
        start = doc.path.stem if doc.path else doc.track.name
        if doc.shipped:
            start = f"my {start}"
        if text is not None:
            start = text
        folder = files.display_name(str(files.user_tracks_dir()))
        names = [(p.stem, None) for p in _user_tracks()]
        self.ui.dialog = Dialog("Save track as", names, selected=-1, text=start,
                                on_text=lambda name: self._save_as(name, then),
                                hint=f"into {folder} · Enter saves, Esc cancels")  # fmt: skip

    def _save_as(self, name: str, then, overwrite: bool = False) -> None:
        result = self.document.save_as(name, overwrite=overwrite)
        if result is SaveResult.BAD_NAME:
            return  # the dialog stays open; the status line says what is wrong with the name
        if result is SaveResult.EXISTS:
            target = self.document.save_as_target(name)
            self.ui.dialog = Dialog(f"{files.display_name(target.name)} exists: overwrite it?", [
                ("Overwrite", lambda: self._save_as(name, then, overwrite=True)),
                ("Cancel", lambda: self.save_as_dialog(then, name)),
            ])  # fmt: skip
            return
        self.ui.dialog = None
        if result is SaveResult.SAVED and then:
            then()

    def unless_unsaved(self, action) -> None:
        """Run action, asking first (save / discard / cancel) if there are unsaved changes."""
        if not self.document.dirty:
            action()
            return
        self.ui.dialog = Dialog("Unsaved changes", [
            ("Save them first", lambda: self.save(then=action)),
            ("Discard them", action),
            ("Cancel", None),
        ])  # fmt: skip

    def open_dialog(self) -> None:
        items = [(f"{p.stem}  (shipped)", _opener(self, p)) for p in resources.shipped_tracks()]
        items += [(f"{files.display_name(p.stem)}  (yours)", _opener(self, p))
                  for p in _user_tracks()]  # fmt: skip
        self.ui.dialog = Dialog("Open track", items, hint="Enter opens, Esc cancels")

    def open_path(self, path: Path) -> None:
        if self.document.open_file(Path(path)) is OpenResult.OPENED:
            self._after_replace()

    def new(self) -> None:
        if self.document.replace(new_track(), None):
            self._after_replace()
            self.document.status.show("a new track: E+drag from its end adds a segment", 6.0)

    def _after_replace(self) -> None:
        for event in self.tool.release():
            self.bus.send(event)
        self.tool.selected = None
        self.frame_track()
        if self.ui.mode is Mode.RACE:
            self.restart()  # race the track just opened

    def request_quit(self) -> None:
        def leave():
            self.document.discard_autosave()
            self.ui.quit = True

        self.unless_unsaved(leave)

    # --- crash recovery -----------------------------------------------------------------------
    def offer_recovery(self, found: list | None = None) -> bool:
        """At launch: offer the autosaves crashed games left, one at a time, newest first.
        True if a dialog was opened."""
        if self.recovery is None:
            return False
        if found is None:
            stale = self.recovery.stale()
            for problem in stale.problems:  # broken files were set aside: say so, once
                self.document.status.show(problem, 8.0)
            found = list(stale)
        if not found:
            return False
        rec, rest = found[0], found[1:]

        def restore():
            doc = self.document
            if not doc.replace(rec.track, rec.original, saved=False):
                return
            try:
                self.recovery.adopt(rec)  # this game looks after it from now on
                doc.recovery_written = True
            except OSError as err:  # kept where it was: offered again next time
                doc.status.show(f"restored, but the autosave stays: {err}", 8.0)
            else:
                doc.status.show("restored the unsaved track: save it with Ctrl+S", 8.0)
            self._after_replace()

        def discard():
            self.recovery.discard(rec)
            self.offer_recovery(rest)  # the next one, if another crash left one too

        stamp = time.strftime("%d %b %H:%M", time.localtime(rec.written))
        name = files.display_name(rec.name)
        self.ui.dialog = Dialog(f"Restore unsaved work on {name!r} from {stamp}?", [
            ("Restore it", restore),
            ("Discard it", discard),
            ("Later", None),
        ], on_cancel=None)  # fmt: skip
        return True


def _opener(system: ModeSystem, path: Path):
    return lambda: system.open_path(path)


def _user_tracks() -> list[Path]:
    folder = files.user_tracks_dir()
    try:
        return sorted(p for p in folder.glob("*.trk") if p.is_file()) if folder.is_dir() else []
    except OSError:
        return []
