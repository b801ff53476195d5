"""The game: builds the ECS world from typed resources and runs the main loop.

Systems run in this order every frame (`order` in build_world): input → dialogs → menu →
modes and files → gamepad → editor tool → commands → regeneration → race controls → physics
(fixed 120 Hz steps with an accumulator; rendering interpolates between the last two states)
→ race → ghost → medals → sound → camera → HUD → minimap → menu HUD → settings → replay →
render.

A key press travels one way: window backend → intent → input system → editor tool → edit
event → command system → track document (validated) → TrackChanged → regeneration → chunk
entities → physics and render.
"""

from __future__ import annotations

import gc
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import esper

from . import files
from .document import TrackDocument
from .events import EventBus
from .intents import InputState
from .state import Clock, HudFrame, Intents, Mode, Settings, Stats, Status, Ui, View
from .track.model import TrackError

if TYPE_CHECKING:  # types only: these load when the world is built
    from .audio.mixer import AudioBackend
    from .editor.tool import EditorTool
    from .replay import RunRecorder
    from .systems.ghost import GhostView
    from .systems.menu import MenuState
    from .systems.race import RaceState

WORLD_NAME = "gforce"


@dataclass
class Resources:
    """Every resource of one game, for the app, the tests and the benchmarks to reach."""

    bus: EventBus
    document: TrackDocument
    ui: Ui
    clock: Clock = field(default_factory=Clock)
    intents: Intents = field(default_factory=Intents)
    input: InputState = field(default_factory=InputState)
    view: View = field(default_factory=View)
    status: Status = field(default_factory=Status)
    stats: Stats = field(default_factory=Stats)
    settings: Settings = field(default_factory=Settings)
    hud: HudFrame = field(default_factory=HudFrame)
    race: RaceState | None = None
    audio: AudioBackend | None = None  # None: silent, as in tests
    settings_file: Path | None = None  # where changed settings are saved (None: never)
    tool: EditorTool | None = None
    menu: MenuState | None = None  # the menu's screens and the results
    recorder: RunRecorder | None = None  # the run being raced, for replays
    ghost: GhostView | None = None  # the ghost car (renderer, minimap)


def make_resources(document: TrackDocument, mode: Mode, size=(1280, 720),
                   autopilot: bool = False, settings: Settings | None = None,
                   settings_file: Path | None = None) -> Resources:  # fmt: skip
    """settings: the player's (gforce.settings.load), kept by the new resources and saved to
    settings_file when they change; None: the defaults, never saved (tests)."""
    from .editor.tool import EditorTool
    from .gfx.camera import ChaseCamera, OrbitCamera
    from .replay import RunRecorder
    from .systems.ghost import GhostView
    from .systems.menu import MenuState
    from .systems.race import RaceState

    res = Resources(document.bus, document, Ui(mode), status=document.status)
    res.view = View(size=tuple(size), orbit=OrbitCamera(), chase=ChaseCamera())
    res.recorder = RunRecorder()
    res.view.orbit.frame([p.pos for p in document.track.points])
    if settings is not None:
        res.settings, res.settings_file = settings, settings_file
    res.settings.autopilot = autopilot
    res.race = RaceState()
    res.ghost = GhostView()
    res.tool = EditorTool(document, res.view.orbit)
    res.menu = MenuState()
    return res


def build_world(res: Resources, window=None, renderer=None) -> dict:
    """A fresh esper world with every system, each given only the resources it uses; returns
    the systems by name. Without a window or renderer it runs headless (tests)."""
    from .audio.mixer import SilentBackend
    from .systems.camera import CameraSystem
    from .systems.editing import CommandSystem, EditorSystem
    from .systems.gamepad import PadSystem
    from .systems.ghost import GhostSystem
    from .systems.hud import HudSystem
    from .systems.input import InputSystem
    from .systems.medals import MedalSystem
    from .systems.menu import MenuHudSystem, MenuSystem
    from .systems.minimap import MinimapSystem
    from .systems.modes import ModeSystem
    from .systems.physics import PhysicsSystem, RaceControlSystem
    from .systems.race import RaceSystem
    from .systems.regen import RegenerationSystem
    from .systems.render import RenderSystem
    from .systems.replay import ReplaySystem
    from .systems.settings import SettingsSystem
    from .systems.sound import SoundSystem
    from .systems.ui import DialogSystem

    esper.switch_world("default")  # a fresh world, even after a previous game (tests)
    if WORLD_NAME in esper.list_worlds():
        esper.delete_world(WORLD_NAME)
    esper.switch_world(WORLD_NAME)

    bus, doc, ui = res.bus, res.document, res.ui
    systems = {
        "dialogs": DialogSystem(ui, res.intents, res.view, res.input),
        "modes": ModeSystem(ui, res.intents, res.view, doc, res.tool, bus, window,
                            doc.recovery, res.race),  # fmt: skip
        "editor": EditorSystem(ui, res.intents, res.input, res.view, res.clock, res.tool, bus,
                               res.stats),  # fmt: skip
        "menu": MenuSystem(ui, res.intents, res.input, res.view, res.clock, doc, res.tool,
                           res.race, res.settings, res.menu, bus),  # fmt: skip
        "menu_hud": MenuHudSystem(ui, doc, res.menu, res.settings, res.hud),
        "commands": CommandSystem(bus, doc, res.tool),
        "regen": RegenerationSystem(bus, doc, res.stats, renderer),
        "controls": RaceControlSystem(ui, res.intents, res.input, res.settings),
        "physics": PhysicsSystem(ui, res.clock, res.race, bus, res.recorder),
        "race": RaceSystem(ui, res.clock, res.view, doc, res.race, res.stats, res.settings, bus),
        "ghost": GhostSystem(ui, doc, res.race, res.settings, res.ghost, bus),
        "medals": MedalSystem(ui, doc, res.race, bus),
        "sound": SoundSystem(ui, res.clock, res.race, res.settings, bus,
                             res.audio or SilentBackend(), res.menu),  # fmt: skip
        "camera": CameraSystem(ui, res.view, res.clock),
        "hud": HudSystem(ui, res.clock, doc, res.tool, res.race, res.hud, res.settings),
        "minimap": MinimapSystem(ui, doc, res.race, res.hud, bus, res.ghost),
        "settings": SettingsSystem(res.settings, res.view, ui, res.intents, res.clock,
                                   res.status, res.hud, window, res.settings_file),  # fmt: skip
        "replay": ReplaySystem(ui, res.intents, res.input, res.clock, res.view, doc, res.race,
                               res.recorder, res.hud, bus),  # fmt: skip
    }
    systems["pad"] = PadSystem(ui, res.intents, res.clock, res.status, bus,
                               systems["modes"].pause_menu, window)  # fmt: skip
    if window is not None:
        systems["input"] = InputSystem(window, res.input, res.intents)
    if renderer is not None:
        systems["render"] = RenderSystem(ui, res.view, res.clock, doc, res.hud, renderer, bus,
                                         res.ghost)  # fmt: skip
    order = ["input", "dialogs", "menu", "modes", "pad", "editor", "commands", "regen",
             "controls", "physics", "race", "ghost", "medals", "sound", "camera", "hud",
             "minimap", "menu_hud", "settings", "replay", "render"]  # fmt: skip
    for priority, name in zip(range(len(order), 0, -1), order, strict=True):
        if name in systems:
            esper.add_processor(systems[name], priority=priority)
    systems["regen"].process()  # entities for the opened track
    ui.enter_current()  # racing: the race starts on them
    systems["race"].process()
    return systems


def step_world(res: Resources, dt: float) -> None:
    """One frame of the world: the clock advances by dt, then every system runs."""
    res.clock.dt = dt
    res.clock.time += dt
    res.clock.frame += 1
    esper.process()


class Game:
    """A window, its renderer and the ECS world: `frame()` runs one frame of the main loop.

    run_app drives it until quit; end-to-end tests drive it frame by frame, posting real
    pygame events in between.
    """

    def __init__(self, document: TrackDocument, mode: Mode = Mode.RACE, size=(1280, 720),
                 fullscreen=False, offscreen=False, autopilot=False,
                 settings: Settings | None = None, settings_file=None):  # fmt: skip
        from .audio.mixer import open_audio
        from .gfx.renderer import Renderer
        from .window import open_window

        # The settings outlive a game in this window (start() makes a new one on them).
        self.settings = settings if settings is not None else Settings()
        self.settings_file = settings_file if settings is not None else None
        self.window = open_window(size=size, fullscreen=fullscreen, offscreen=offscreen,
                                  title=document.title(), vsync=self.settings.vsync,
                                  samples=None if self.settings.antialias else 0)  # fmt: skip
        self.renderer = Renderer(self.window)
        self.audio = open_audio()  # SDL's audio device, or silence after one line
        self.start(document, mode, autopilot)
        # Everything made so far lives for the whole game: keep it out of the collector's
        # full passes, which otherwise stall a frame for 15 ms now and then.
        gc.collect()
        gc.freeze()
        self.frame_ms: list[float] = []
        self._last = time.perf_counter()
        self.frames = 0

    def start(self, document: TrackDocument, mode: Mode = Mode.RACE,
              autopilot: bool = False) -> None:  # fmt: skip
        """A new game in this window: new resources and a new ECS world for `document`."""
        self.res = make_resources(document, mode, self.window.size, autopilot, self.settings,
                                  self.settings_file)  # fmt: skip
        self.res.audio = self.audio
        self.systems = build_world(self.res, self.window, self.renderer)

    @property
    def document(self) -> TrackDocument:
        return self.res.document

    def frame(self, dt: float | None = None) -> None:
        """One frame; dt fixes the frame time (tests), else real time is used (clamped)."""
        now = time.perf_counter()
        real = now - self._last
        self._last = now
        step_world(self.res, min(real, 0.1) if dt is None else dt)
        self.window.swap()
        if self.frames:
            self.frame_ms.append(real * 1e3)
        self.frames += 1

    def close(self) -> None:
        self.audio.close()
        self.renderer.delete()
        self.window.close()


def open_document(track_path: str, bus: EventBus, status: Status, recovery=None):
    """The track document for a file, or None after printing one line."""
    try:
        return TrackDocument.open(track_path, bus, status, recovery)
    except TrackError as err:
        print(files.display_name(str(err)), file=sys.stderr)
    except MemoryError:
        print(f"{files.display_name(track_path)}: too big to build", file=sys.stderr)
    return None


def open_replay(path: str, bus: EventBus, status: Status):
    """A replay file and a document of the track it carries, or (None, None) after printing
    one line."""
    from .replay import ReplayError, load_replay

    try:
        replay = load_replay(path)
        return replay, TrackDocument(replay.track, None, bus, status)
    except ReplayError as err:
        print(files.display_name(str(err)), file=sys.stderr)
    except TrackError as err:  # its track cannot be built
        print(files.display_name(f"{path}: track: {err}"), file=sys.stderr)
    except MemoryError:
        print(f"{files.display_name(path)}: too big to build", file=sys.stderr)
    return None, None


def run_app(track_path: str, mode: Mode | str = Mode.RACE, size=None, fullscreen=False,
            offscreen=False, frames=None, autopilot=False, stats_path=None,
            screenshot_path=None, replay_path=None) -> int:  # fmt: skip
    """mode: Mode, or the command's name ("play", "edit", "menu"); replay_path: watch that replay
    file (on the track it carries) instead. The player's saved settings apply;
    a size or full screen given here wins over theirs (an offscreen window ignores theirs)."""
    from . import settings as saved_settings
    from .recovery import RecoveryStore

    if not isinstance(mode, Mode):
        mode = {"edit": Mode.EDITOR, "editor": Mode.EDITOR, "menu": Mode.MENU}.get(mode, Mode.RACE)
    bus, status = EventBus(), Status()
    code = 0
    loaded = saved_settings.load()
    if loaded.warning:
        print(loaded.warning, file=sys.stderr)
        status.show(loaded.warning, 10.0)
    if not offscreen:
        size = size or loaded.settings.window_size
        fullscreen = fullscreen or loaded.settings.fullscreen
    size = size or (1280, 720)
    problem = None if offscreen else missing_display()
    if problem:
        print(f"gforce: cannot open a window: {problem}", file=sys.stderr)
        return 1
    interactive = not offscreen and frames is None
    recovery = RecoveryStore() if interactive and replay_path is None else None
    try:
        replay = None
        if replay_path is not None:
            replay, document = open_replay(replay_path, bus, status)
            mode = Mode.REPLAY
        else:
            document = open_document(track_path, bus, status, recovery)
        if document is None:
            return 1
        try:
            game = Game(document, mode, size, fullscreen, offscreen, autopilot, loaded.settings,
                        saved_settings.settings_path())  # fmt: skip
        except Exception as err:  # SDL, EGL/GLX or the driver: one clear line, not a traceback
            if not _platform_error(err):
                raise
            reason = " ".join(str(err).split()) or type(err).__name__
            print(f"gforce: cannot open a window: {reason} (OpenGL 3.3 is needed)",
                  file=sys.stderr)  # fmt: skip
            return 1
        if interactive and replay is None:
            game.systems["modes"].offer_recovery()
        if replay is not None:
            game.systems["replay"].play(replay)
        try:
            while not game.res.ui.quit and (frames is None or game.frames < frames):
                game.frame()
        except BaseException:
            document.autosave(force=True)  # a crash: keep what the autosave has not yet
            raise
        else:
            if frames is not None:
                game.frame_ms.append((time.perf_counter() - game._last) * 1e3)
            if screenshot_path:
                try:
                    game.window.save_screenshot(screenshot_path)
                except OSError as err:  # a WriteError: one line naming the file
                    print(files.display_name(str(err)), file=sys.stderr)
                    code = 1
        finally:
            if stats_path:
                _write_stats(stats_path, game.frame_ms, game.res.stats)
            game.close()
    finally:
        if recovery is not None:
            recovery.close()  # a clean exit: this game's autosave was saved or discarded
    return code


def _platform_error(err: Exception) -> bool:
    """An error of the window system or the GL driver (not of the game's own code)."""
    module = type(err).__module__ or ""
    return isinstance(err, (RuntimeError, OSError)) or module.startswith(("pygame", "OpenGL"))


def missing_display() -> str | None:
    """Why no window can appear on this Linux desktop-less machine, or None."""
    if not sys.platform.startswith("linux") or os.environ.get("SDL_VIDEODRIVER"):
        return None
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    return "no display (neither DISPLAY nor WAYLAND_DISPLAY is set); --offscreen runs headless"


def _write_stats(path, frame_ms, stats: Stats) -> None:
    doc = {"frame_ms": [round(v, 3) for v in frame_ms], "laps": stats.laps,
           "events": stats.events}  # fmt: skip
    try:
        files.write_atomic(Path(path), json.dumps(doc))
    except OSError as err:
        print(files.display_name(str(err)), file=sys.stderr)
