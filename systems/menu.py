"""The menus around the race: the main menu, the track browser and the settings (Mode.MENU),
and the results of a run (over the race), all driven by Key and pointer intents alone, so the
keyboard, the mouse and a gamepad (which sends Key "up" / "down" / "return" / "escape" while
InputState.menu_open is set) work the same. Also the race's one-key restart.

MenuSystem runs after the dialogs and before the modes system: while a screen shows, it takes
the keyboard and the pointer (Esc means back, not the pause menu). MenuHudSystem runs after
the HUD system and puts the screen into this frame's HUD.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from pathlib import Path

import esper

from gforce import catalog as catalog_mod
from gforce.document import OpenResult, SaveResult
from gforce.events import Request, Requested
from gforce.gfx.menu_layout import menu_layout
from gforce.gfx.scene import Browser, Hud, Menu, Results, SettingRow, SettingsScreen, TrackRow
from gforce.gfx.screen_layout import browser_layout, results_layout, settings_layout
from gforce.intents import Key, PointerDown, PointerMove, Wheel
from gforce.race import SprintFinished
from gforce.state import DEFAULT_BINDINGS, Mode, Settings, SpeedUnit

from .ui import Dialog

MAIN_ITEMS = ("Race", "Edit", "Tracks", "Settings", "Quit")
RESULTS_DELAY = 1.2  # seconds of the FINISH banner before a sprint's results open
ORBIT_SPEED = 5.0  # degrees a second: the menu's backdrop turns slowly
CONFIRM = ("return", "enter", "keypad enter")
WINDOW_SIZES = ((960, 540), (1280, 720), (1600, 900), (1920, 1080), (2560, 1440))
VOLUME_STEP = 0.1
BROWSER_HINT = "Enter races  ·  E edits  ·  Esc back"
SETTINGS_HINT = "Left / Right change  ·  Enter toggles or rebinds  ·  Esc back"
RESULTS_HINT = "Enter or Backspace restarts  ·  Esc {}"


class Screen(enum.Enum):
    MAIN = "main"
    TRACKS = "tracks"
    SETTINGS = "settings"
    RESULTS = "results"  # over the race, which is paused meanwhile


@dataclass
class MenuState:
    """The menu resource: the screen shown (None: none), its selected row and scroll, the
    track list, a key binding waiting for its key, and the results on show."""

    screen: Screen | None = None
    selected: int = 0
    first: int = 0  # rows scrolled off the top (browser, settings)
    catalog: catalog_mod.Catalog | None = None
    rebinding: str | None = None  # the race action whose key is awaited
    results: Results | None = None
    results_due: float | None = None  # game time a sprint's results open


# --- the settings screen's rows ----------------------------------------------------------------
@dataclass(frozen=True)
class Setting:
    label: str
    field: str | None  # the Settings field, None for the rows that are actions
    kind: str  # volume, bool, size, range, units, binding, reset, back
    low: float = 0.0
    high: float = 1.0
    step: float = VOLUME_STEP


SETTINGS_ROWS = (
    Setting("Master volume", "master_volume", "volume"),
    Setting("Engine volume", "engine_volume", "volume"),
    Setting("Effects volume", "effects_volume", "volume"),
    Setting("Mute", "muted", "bool"),
    Setting("Window size", "window_size", "size"),
    Setting("Fullscreen", "fullscreen", "bool"),
    Setting("Vertical sync", "vsync", "bool"),
    Setting("Anti-aliasing", "antialias", "bool"),
    Setting("Camera distance", "camera_distance", "range", 0.5, 2.0, 0.1),
    Setting("Field of view", "fov", "range", 50.0, 100.0, 2.0),
    Setting("Speed in", "units", "units"),
    Setting("Ghost car", "ghost", "bool"),
    *(Setting(f"Key: {action}", action, "binding") for action in DEFAULT_BINDINGS),
    Setting("Reset to defaults", None, "reset"),
    Setting("Back", None, "back"),
)


def setting_row(spec: Setting, settings: Settings, waiting: bool = False) -> SettingRow:
    """How one row reads on screen."""
    if spec.kind == "binding":
        keys = settings.bindings.get(spec.field, ())
        saved = _saved_settings()
        label = saved.binding_label(keys) if saved else " / ".join(keys)
        return SettingRow(spec.label, label or "none", waiting=waiting)
    if spec.field is None:
        return SettingRow(spec.label, "")
    value = getattr(settings, spec.field)
    if spec.kind == "volume":
        return SettingRow(spec.label, f"{value * 100:.0f}%", fraction=value)
    if spec.kind == "range":
        text = f"{value:.0f}°" if spec.field == "fov" else f"{value:.1f}x"
        return SettingRow(spec.label, text, fraction=(value - spec.low) / (spec.high - spec.low))
    if spec.kind == "bool":
        return SettingRow(spec.label, "on" if value else "off")
    if spec.kind == "size":
        return SettingRow(spec.label, f"{value[0]} x {value[1]}")
    return SettingRow(spec.label, value.value)  # units


def change_setting(settings: Settings, spec: Setting, direction: int) -> bool:
    """Step a row left (-1) or right (+1), or Enter (0: toggle, cycle); True if it changed."""
    if spec.field is None or spec.kind == "binding":
        return False
    value = getattr(settings, spec.field)
    if spec.kind == "bool":
        new = not value
    elif spec.kind in ("volume", "range"):
        step = spec.step * (direction or 1)
        new = round(value + step, 3)
        if direction == 0 and new > spec.high + 1e-9:
            new = spec.low  # Enter goes round
        new = min(max(new, spec.low), spec.high)
    elif spec.kind == "size":
        sizes = list(WINDOW_SIZES)
        i = sizes.index(tuple(value)) if tuple(value) in sizes else 0
        new = sizes[(i + (direction or 1)) % len(sizes)]
    else:  # units
        new = SpeedUnit.MPH if value is SpeedUnit.KMH else SpeedUnit.KMH
    if new == value:
        return False
    setattr(settings, spec.field, new)
    return True


def _saved_settings():
    """gforce.settings (loading, saving, the key rules), or None where it is not installed."""
    try:
        from gforce import settings  # type: ignore[attr-defined]
    except ImportError:
        return None
    return settings


def rebind(settings: Settings, action: str, key: str) -> str | None:
    """`key` becomes `action`'s key by gforce.settings' rules; None, or why not."""
    saved = _saved_settings()
    if saved is not None:
        return saved.rebind(settings, action, key)
    settings.bindings = {name: tuple(k for k in keys if k != key)
                         for name, keys in settings.bindings.items()}  # fmt: skip
    settings.bindings[action] = (key,)
    return None


def reset_settings(settings: Settings) -> None:
    """Every saved choice back to its default (the launch's own, autopilot, stays)."""
    fresh = Settings(autopilot=settings.autopilot)
    for name in Settings.__dataclass_fields__:
        setattr(settings, name, getattr(fresh, name))


def medal_name(medal) -> str | None:
    if medal is None:
        return None
    name = getattr(medal, "value", None)
    name = name if isinstance(name, str) else getattr(medal, "name", str(medal))
    return str(name).lower()


# --- the systems -------------------------------------------------------------------------------
class MenuSystem(esper.Processor):
    def __init__(self, ui, intents, input_state, view, clock, document, tool, race_state,
                 settings, menu_state, bus):  # fmt: skip
        self.ui, self.intents, self.input, self.view = ui, intents, input_state, view
        self.clock, self.document, self.tool, self.race = clock, document, tool, race_state
        self.settings, self.state, self.bus = settings, menu_state, bus
        ui.on_enter(Mode.MENU, self._enter_menu)
        ui.on_exit(Mode.MENU, self._leave_screen)
        ui.on_enter(Mode.RACE, self._enter_race)
        ui.on_exit(Mode.RACE, self._leave_screen)
        bus.subscribe(SprintFinished, self._sprint_finished)

    # --- mode hooks -----------------------------------------------------------------------
    def _enter_menu(self) -> None:
        self.view.orbit.frame([p.pos for p in self.document.track.points])  # the backdrop
        self.show(Screen.MAIN)

    def _leave_screen(self) -> None:
        st = self.state
        st.screen, st.results, st.results_due, st.rebinding = None, None, None, None
        self.input.menu_open = self.ui.dialog is not None  # the pad drives again at once

    def _enter_race(self) -> None:
        self._leave_screen()
        catalog_mod.remember_last(self.document.path)

    def _sprint_finished(self, _event) -> None:
        self.state.results_due = self.clock.time + RESULTS_DELAY

    # --- per frame ------------------------------------------------------------------------
    def process(self) -> None:
        ui, st = self.ui, self.state
        if ui.mode is Mode.MENU:
            self.view.orbit.yaw = (self.view.orbit.yaw + ORBIT_SPEED * self.clock.dt) % 360.0
            if st.screen is None:
                self.show(Screen.MAIN)
        due = st.results_due
        if ui.mode is Mode.RACE and due is not None and self.clock.time >= due and not ui.modal:
            self.show_results()
        if ui.dialog is not None:
            return  # the dialog system has the keyboard
        if st.screen is None:
            if ui.mode is Mode.RACE:
                self._race_keys()
            return
        self.input.menu_open = True  # a pad's A / B confirm and go back
        if st.screen is Screen.RESULTS:
            ui.paused = True  # the race holds still behind its results
        pending = list(self.intents)
        self.intents.clear()
        for intent in pending:
            if isinstance(intent, (Key, PointerDown, PointerMove, Wheel)) and not (
                isinstance(intent, Key) and intent.key == "f11"
            ):  # fmt: skip
                if self.state.screen is not None and self.ui.dialog is None:
                    self._handle(intent)
            else:
                self.intents.append(intent)  # quit, resize, pads, focus: the game's business

    def _race_keys(self) -> None:
        """Racing: the restart key restarts; Esc after a circuit's lap shows its results."""
        restart = self.settings.bindings.get("restart", ())
        for intent in list(self.intents):
            if not isinstance(intent, Key) or intent.ctrl:
                continue
            if intent.key in restart or intent.action == "restart":
                self.intents.remove(intent)
                self.restart_race()
                return
            sim = self.race.sim
            laps = sim.race.laps if sim is not None else []
            if intent.key == "escape" and not self.ui.show_help and laps and sim.race.closed:
                self.intents.remove(intent)
                self.show_results()
                return

    # --- screens --------------------------------------------------------------------------
    def show(self, screen: Screen, selected: int = 0) -> None:
        st = self.state
        st.screen, st.selected, st.first, st.rebinding = screen, selected, 0, None
        if screen is Screen.TRACKS:
            st.catalog = catalog_mod.load_catalog()  # fresh best times and medals
            if st.catalog.problems:
                self.document.status.show(f"{len(st.catalog.problems)} track(s) left out: "
                                          f"{st.catalog.problems[0]}", 8.0)  # fmt: skip
            current = st.catalog.index_of(self.document.path)
            st.selected = current if current is not None else 0

    def show_results(self) -> None:
        st, sim = self.state, self.race.sim
        st.results_due = None
        if sim is None:
            return
        race = sim.race
        time = race.laps[-1].time if race.laps else None
        best = race.best.time if race.best else None
        medal, author = catalog_mod.medal_and_author(self.document.track, time)
        items = (["Resume"] if race.closed else []) + ["Restart", "Next track", "Edit", "Menu"]
        title = f"LAP {len(race.laps)}" if race.closed else "FINISH"
        st.results = Results(title, time, best, time is not None and best is not None and
                             abs(best - time) < 1e-9, medal_name(medal), author, items,
                             items.index("Restart"),
                             RESULTS_HINT.format("resumes" if race.closed else "menu"))  # fmt: skip
        self.show(Screen.RESULTS, st.results.selected)
        self.ui.paused = True

    def _rows(self) -> int:
        st = self.state
        if st.screen is Screen.MAIN:
            return len(MAIN_ITEMS)
        if st.screen is Screen.TRACKS:
            return len(st.catalog.entries) if st.catalog else 0
        if st.screen is Screen.SETTINGS:
            return len(SETTINGS_ROWS)
        return len(st.results.items) if st.results else 0

    def _layout(self):
        st, size = self.state, self.view.size
        if st.screen is Screen.TRACKS:
            return browser_layout(size)
        if st.screen is Screen.SETTINGS:
            return settings_layout(size)
        return results_layout(size, self._rows())

    def _row_at(self, pos) -> int | None:
        st = self.state
        if st.screen is Screen.MAIN:
            return menu_layout(self.view.size, len(MAIN_ITEMS)).row_at(pos)
        first = st.first if st.screen in (Screen.TRACKS, Screen.SETTINGS) else 0
        return self._layout().row_at(pos, first, self._rows())

    def _select(self, row: int) -> None:
        st, n = self.state, self._rows()
        st.selected = max(0, min(row, n - 1)) if n else 0
        if st.screen in (Screen.TRACKS, Screen.SETTINGS):
            st.first = self._layout().scrolled(st.first, st.selected, n)
        if st.results is not None and st.screen is Screen.RESULTS:
            st.results.selected = st.selected

    # --- input ----------------------------------------------------------------------------
    def _handle(self, intent) -> None:
        st = self.state
        if st.rebinding is not None:
            if isinstance(intent, Key):
                if intent.key != "escape":  # Esc: keep the keys as they were
                    problem = rebind(self.settings, st.rebinding, intent.key)
                    if problem:
                        self.document.status.show(problem, 5.0)
                st.rebinding = None
            return
        if isinstance(intent, Wheel):
            self._select(st.selected - (1 if intent.steps > 0 else -1))
            return
        if isinstance(intent, (PointerDown, PointerMove)):
            row = self._row_at(intent.pos)
            if row is None:
                return
            self._select(row)
            if isinstance(intent, PointerDown) and intent.button == 1:
                self._activate()
            return
        key = intent.key
        if key in ("up", "w"):
            self._select(st.selected - 1)
        elif key in ("down", "s", "tab"):
            self._select(st.selected + 1)
        elif key in ("left", "right", "a", "d") and st.screen is Screen.SETTINGS:
            spec = SETTINGS_ROWS[st.selected]
            change_setting(self.settings, spec, -1 if key in ("left", "a") else 1)
        elif key in CONFIRM:
            self._activate()
        elif key == "e" and st.screen is Screen.TRACKS:
            self._open_selected(Mode.EDITOR)
        elif st.screen is Screen.RESULTS and (key in self.settings.bindings.get("restart", ())
                                              or intent.action == "restart"):
            self.restart_race()
        elif key in ("escape", "backspace"):
            self._back()

    def _back(self) -> None:
        st = self.state
        if st.screen is Screen.MAIN:
            self.bus.send(Requested(Request.QUIT))
        elif st.screen is Screen.RESULTS:
            if st.results is not None and "Resume" in st.results.items:
                self._resume()
            else:
                self.ui.switch(Mode.MENU)
        else:
            self.show(Screen.MAIN, MAIN_ITEMS.index(st.screen.value.title()))

    def _activate(self) -> None:
        st = self.state
        if st.screen is Screen.MAIN:
            item = MAIN_ITEMS[st.selected]
            if item == "Race":
                self.bus.send(Requested(Request.RACE))
            elif item == "Edit":
                self.bus.send(Requested(Request.EDITOR))
            elif item == "Tracks":
                self.show(Screen.TRACKS)
            elif item == "Settings":
                self.show(Screen.SETTINGS)
            else:
                self.bus.send(Requested(Request.QUIT))
        elif st.screen is Screen.TRACKS:
            self._open_selected(Mode.RACE)
        elif st.screen is Screen.SETTINGS:
            spec = SETTINGS_ROWS[st.selected]
            if spec.kind == "binding":
                st.rebinding = spec.field
            elif spec.kind == "reset":
                reset_settings(self.settings)
            elif spec.kind == "back":
                self._back()
            else:
                change_setting(self.settings, spec, 0)
        elif st.screen is Screen.RESULTS and st.results is not None:
            item = st.results.items[st.selected]
            if item == "Resume":
                self._resume()
            elif item == "Restart":
                self.restart_race()
            elif item == "Next track":
                entry = (st.catalog or catalog_mod.load_catalog()).after(self.document.path)
                if entry is not None:
                    self.open_track(entry.path, Mode.RACE)
            elif item == "Edit":
                self._resume()
                self.bus.send(Requested(Request.EDITOR))
            else:
                self.ui.switch(Mode.MENU)

    def _resume(self) -> None:
        self._leave_screen()
        self.ui.paused = False

    # --- tracks ---------------------------------------------------------------------------
    def restart_race(self) -> None:
        """The race again from the start line, in one key."""
        self.ui.paused = False
        self.bus.send(Requested(Request.RESTART))

    def _open_selected(self, mode: Mode) -> None:
        st = self.state
        if st.catalog and st.catalog.entries:
            self.open_track(st.catalog.entries[st.selected].path, mode)

    def open_track(self, path: Path, mode: Mode) -> None:
        """Race or edit `path`; unsaved work on another track is not dropped without asking."""
        doc = self.document
        same = doc.path is not None and _same_file(doc.path, path)

        def go() -> None:
            if not same:
                if doc.open_file(Path(path)) is not OpenResult.OPENED:
                    return  # the status line says why; the current track stays
                for event in self.tool.release():
                    self.bus.send(event)
                self.tool.selected = None
                self.tool.frame_start(doc.geometry, self.view.size)
            self.ui.paused = False
            self.ui.switch(mode)

        if same or not doc.dirty:
            go()
            return

        def save_first() -> None:
            result = doc.save()
            if result is SaveResult.SAVED:
                go()
            elif result is SaveResult.NEEDS_NAME:
                self.bus.send(Requested(Request.SAVE_AS))

        self.ui.dialog = Dialog(f"Unsaved changes to {doc.track.name}", [
            ("Save them first", save_first),
            ("Discard them", go),
            ("Cancel", None),
        ])  # fmt: skip


class MenuHudSystem(esper.Processor):
    """Puts the menu's screen into this frame's HUD: in the menu, the HUD shows only it (and
    the status line and any dialog); over the race, the results replace the banners."""

    def __init__(self, ui, document, menu_state, settings, hud_frame):
        self.ui, self.document, self.state = ui, document, menu_state
        self.settings, self.hud_frame = settings, hud_frame

    def process(self) -> None:
        ui, st, frame = self.ui, self.state, self.hud_frame
        old = frame.hud or Hud()
        if ui.mode is Mode.MENU:
            frame.hud = hud = Hud(status=old.status, menu=old.menu)
        elif st.screen is Screen.RESULTS:
            hud = old
            hud.message = hud.submessage = hud.countdown = None
        else:
            return
        if ui.dialog is not None:
            return  # the dialog is drawn instead (hud.menu)
        if st.screen is Screen.MAIN:
            items = list(MAIN_ITEMS)
            items[0] = f"Race: {self.document.track.name}"  # the track raced last, or opened
            hud.menu = Menu("GForce", items, st.selected)
        elif st.screen is Screen.TRACKS:
            hud.browser = self._browser()
        elif st.screen is Screen.SETTINGS:
            rows = [setting_row(spec, self.settings, st.rebinding == spec.field)
                    for spec in SETTINGS_ROWS]  # fmt: skip
            hud.settings = SettingsScreen(rows, st.selected, st.first, SETTINGS_HINT)
        elif st.screen is Screen.RESULTS:
            hud.results = st.results

    def _browser(self) -> Browser:
        st = self.state
        entries = st.catalog.entries if st.catalog else []
        rows = [TrackRow(e.name, e.kind, e.length, e.best, medal_name(e.medal), e.author,
                         not e.shipped, e.key, e.track) for e in entries]  # fmt: skip
        return Browser(rows, st.selected, st.first, BROWSER_HINT)


def _same_file(a: Path, b: Path) -> bool:
    try:
        return Path(a).resolve() == Path(b).resolve()
    except OSError:
        return False
