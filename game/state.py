"""The game's resources: small typed singletons the app creates and hands to each system that
uses them (Bevy's `Res<T>`). Entities and components hold per-thing data; these hold the rest.

    Clock     frame time, game time and the render interpolation factor
    Intents   this frame's input intents, in order (filled by the input system)
    View      window size, the camera used this frame, the orbit and chase cameras
    Ui        the mode (with enter/exit hooks), the open dialog, pause, help, quit
    Status    the one-line status message and how long it shows
    Stats     what --stats and the benchmarks read: race events, laps, rebuild timings
    Settings  choices made at launch (autopilot)
The input state (held keys, modifiers, pointer, gamepad) is gforce.intents.InputState; the
track document is gforce.document.TrackDocument; the race is gforce.systems.race.RaceState.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # types only: state.py loads no renderer or system code
    from .gfx.camera import Camera, ChaseCamera, OrbitCamera
    from .gfx.scene import Hud
    from .systems.ui import Dialog


class Mode(enum.Enum):
    MENU = "menu"  # the main menu, the track browser, settings
    RACE = "race"
    EDITOR = "editor"
    REPLAY = "replay"  # watching a recorded run again


@dataclass
class Clock:
    dt: float = 0.0  # seconds since the previous frame (clamped)
    time: float = 0.0  # seconds of game time since the start
    alpha: float = 0.0  # rendering between the last two physics states (0..1)
    frame: int = 0


class Intents(list):
    """This frame's intents (gforce.intents), in the order they happened."""


@dataclass
class View:
    size: tuple[int, int] = (1280, 720)
    camera: Camera | None = None  # the camera used this frame (picking reads it)
    orbit: OrbitCamera | None = None  # the editor's view
    chase: ChaseCamera | None = None  # behind the car


@dataclass
class Status:
    text: str = ""
    until: float = 0.0
    clock: Callable[[], float] = time.monotonic

    def show(self, text: str, seconds: float = 4.0) -> None:
        self.text, self.until = text, self.clock() + seconds

    def current(self) -> str:
        return self.text if self.clock() < self.until else ""


class Ui:
    """The mode and the modal state. `switch(mode)` runs the old mode's exit hooks, then the new
    mode's enter hooks (systems register them)."""

    def __init__(self, mode: Mode):
        self.mode = mode
        self.dialog: Dialog | None = None  # the open dialog
        self.paused = False
        self.show_help = False
        self.quit = False
        self._enter: dict[Mode, list[Callable[[], None]]] = {m: [] for m in Mode}
        self._exit: dict[Mode, list[Callable[[], None]]] = {m: [] for m in Mode}

    def on_enter(self, mode: Mode, hook: Callable[[], None]) -> None:
        self._enter[mode].append(hook)

    def on_exit(self, mode: Mode, hook: Callable[[], None]) -> None:
        self._exit[mode].append(hook)

    def switch(self, mode: Mode) -> None:
        old = self.mode
        for hook in self._exit[old]:
            hook()
        self.mode = mode
        self.paused = False
        for hook in self._enter[mode]:
            hook()

    def enter_current(self) -> None:
        """At start-up: the first mode's enter hooks."""
        for hook in self._enter[self.mode]:
            hook()

    @property
    def modal(self) -> bool:
        """A dialog or the pause menu holds the game still; so does the help (F1) in the race,
        which would otherwise keep the clock running while the player reads it."""
        help_in_race = self.show_help and self.mode is Mode.RACE
        return self.dialog is not None or self.paused or help_in_race


@dataclass
class Stats:
    events: list[dict] = field(default_factory=list)  # race events, for --stats
    laps: list[dict] = field(default_factory=list)  # finished laps, for --stats
    rebuild_ms: list[float] = field(default_factory=list)  # entity + GPU sync per change
    latency_ms: list[float] = field(default_factory=list)  # drag event → its mesh on the GPU
    edit_started: float | None = None  # perf_counter when the drag event came in


class SpeedUnit(enum.Enum):
    KMH = "km/h"
    MPH = "mph"


# The race's actions and their default keys (pygame key names, as gforce.intents.Key.key).
DEFAULT_BINDINGS: dict[str, tuple[str, ...]] = {
    "throttle": ("w", "up"),
    "brake": ("s", "down"),
    "left": ("a", "left"),
    "right": ("d", "right"),
    "boost": ("left shift", "right shift"),
    "reset": ("r",),
    "restart": ("backspace",),
}


@dataclass
class Settings:
    """The player's choices (saved in the user config folder by gforce.settings) and the
    launch's own (autopilot). Systems read them every frame, so a change applies at once."""

    autopilot: bool = False  # launch option, never saved
    master_volume: float = 0.8  # 0..1
    engine_volume: float = 0.8
    effects_volume: float = 0.8
    muted: bool = False
    window_size: tuple[int, int] = (1280, 720)
    fullscreen: bool = False
    vsync: bool = True
    antialias: bool = True
    camera_distance: float = 1.0  # times the chase camera's own distance
    fov: float = 68.0  # degrees, vertical (the chase camera widens it with speed)
    units: SpeedUnit = SpeedUnit.KMH
    bindings: dict[str, tuple[str, ...]] = field(default_factory=lambda: dict(DEFAULT_BINDINGS))
    ghost: bool = True


@dataclass
class HudFrame:
    """What the HUD shows this frame (gforce.gfx.scene.Hud): written by the HUD system, drawn
    by the render system."""

    hud: Hud | None = None
