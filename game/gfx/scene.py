"""Plain data the renderer draws besides the track: gates, editor overlays, the HUD and the
look of the world. No logic and no OpenGL: the game's systems fill these in each frame."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


class GateKind(enum.Enum):
    START = "start"
    CHECKPOINT = "checkpoint"
    FINISH = "finish"


class GateState(enum.Enum):
    IDLE = "idle"
    NEXT = "next"  # the gate to drive through
    PASSED = "passed"


START, CHECKPOINT, FINISH = GateKind.START, GateKind.CHECKPOINT, GateKind.FINISH
NEXT, PASSED, IDLE = GateState.NEXT, GateState.PASSED, GateState.IDLE


@dataclass
class Gate:
    """An arch across the track at a centre-line frame (right = forward x up)."""

    position: np.ndarray  # (3,) centre of the road surface
    forward: np.ndarray  # (3,) track tangent
    up: np.ndarray  # (3,) road normal
    width: float  # road width between the walls (m)
    kind: GateKind = GateKind.CHECKPOINT
    state: GateState = GateState.IDLE


@dataclass
class Markers:
    """Round screen-facing markers (control points), one colour each."""

    positions: np.ndarray  # (N, 3)
    colors: np.ndarray  # (N, 3) or (N, 4), 0..1
    size: float | np.ndarray = 14.0  # diameter in pixels, one for all or (N,)
    on_top: bool = True  # also show, dimmed, where the track hides them


@dataclass
class Lines:
    """Screen-space lines: a polyline through the points, or separate (a, b) pairs."""

    points: np.ndarray  # (N, 3)
    color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    width: float = 2.0  # pixels
    closed: bool = False
    pairs: bool = False  # points are a0, b0, a1, b1, ...
    on_top: bool = True


@dataclass
class Split:
    label: str  # "CP 1"
    time: float  # seconds since the lap started
    diff: float | None = None  # against the best lap: negative is faster (green)
    diff_previous: float | None = None  # against the previous lap


@dataclass
class Menu:
    title: str
    items: list[str]
    selected: int = 0


@dataclass
class Hud:
    """What the overlay shows; None or empty hides an element."""

    speed: float | None = None  # km/h
    speed_unit: str = "km/h"  # what the speed is shown in: "km/h" or "mph" (the settings')
    lap: int | None = None
    laps: int | None = None
    lap_time: float | None = None
    best_lap: float | None = None
    last_lap: float | None = None
    splits: list[Split] = field(default_factory=list)
    engine_temp: float | None = None  # 0 cold .. 1 overheated
    boosting: bool = False
    overheated: bool = False
    countdown: int | str | None = None  # 3, 2, 1, "GO"
    medals: list[tuple[str, float]] | None = None  # (label, time) to beat: AUTHOR, GOLD...
    medal: str | None = None  # the medal the last lap earned ("GOLD"), beside LAST
    message: str | None = None  # big centred text ("FINISH")
    submessage: str | None = None  # smaller line under it
    title: str | None = None  # top centre (track name, "EDITOR")
    status: str = ""  # bottom status line
    help: list[tuple[str, str]] | None = None  # (keys, action) rows of the help overlay
    menu: Menu | None = None
    browser: Browser | None = None  # the menu's track browser
    settings: SettingsScreen | None = None  # the menu's settings
    results: Results | None = None  # after a run: time, best, medal and what next
    replay: ReplayBar | None = None  # watching a replay: its time line
    wrong_way: bool = False  # driving backwards along the track for a while: warn
    surface_warning: str | None = None  # a banner as the car drives onto ice
    minimap: Minimap | None = None  # the track from above with the car (and the ghost)
    editor: EditorPanel | None = None  # the editor's values, snapping and marker legend
    piece: PiecePanel | None = None  # the editor placing a piece: its kind and parameters


@dataclass(frozen=True)
class PiecePanel:
    """The piece being placed in the editor (editor.piece_tool)."""

    title: str  # "LOOP at point 12"
    rows: list[tuple[str, str, bool]]  # (parameter, value, the row the arrow keys change)
    note: str  # why the latest change did not fit, or ""
    keys: tuple[str, ...]  # lines of key help


@dataclass
class EditorPanel:
    """The editor's side panel: the selected point's values (rows: editor.property_panel's
    PanelRow, empty with nothing selected), the snapping and view state, and what each marker
    colour means."""

    rows: list = field(default_factory=list)
    modes: str = ""  # "grid 5 m · angle off · top view"
    legend: list[tuple[tuple[float, float, float], str]] = field(default_factory=list)


@dataclass
class Minimap:
    """The track seen from above, fitted into a unit square (x right, y down: world x and z),
    so the HUD only scales it to its corner."""

    outline: np.ndarray  # (N, 2): points evenly spaced along the centre line
    car: tuple[float, float] | None = None
    ghost: tuple[float, float] | None = None
    start: tuple[float, float] | None = None  # the start line


@dataclass
class ReplayBar:
    """A replay's time line: where it is, how long it is and how it is watched."""

    time: float  # seconds from the race start
    duration: float
    paused: bool = False
    speed: float = 1.0  # times real time
    camera: str = "chase"  # chase, orbit or free


@dataclass
class TrackRow:
    """One track in the browser."""

    name: str
    kind: str  # "circuit" or "sprint"
    length: float  # metres
    best: float | None = None  # the player's best time, seconds
    medal: str | None = None  # the medal earned with it ("gold", ...)
    author: float | None = None  # the author time, None until computed
    yours: bool = False  # one of the player's tracks (not shipped)
    thumbnail: str | None = None  # its content hash: the thumbnail cache's key
    track: object = None  # gforce.track.model.Track: what the thumbnail is rendered from


@dataclass
class Browser:
    rows: list[TrackRow]
    selected: int = 0
    first: int = 0  # rows scrolled off the top
    hint: str = ""


@dataclass
class SettingRow:
    label: str
    value: str
    fraction: float | None = None  # a slider's position 0..1, None: no slider
    waiting: bool = False  # a key binding waiting for its key


@dataclass
class SettingsScreen:
    rows: list[SettingRow]
    selected: int = 0
    first: int = 0
    hint: str = ""


@dataclass
class Results:
    title: str  # "FINISH", "LAP 3"
    time: float | None
    best: float | None = None
    new_best: bool = False
    medal: str | None = None  # earned with this time ("gold", ...), None: none or no medals
    author: float | None = None
    items: list[str] = field(default_factory=list)  # Restart, Next track, Edit, Menu
    selected: int = 0
    hint: str = ""


@dataclass
class Environment:
    """Sun, sky and haze. Colours are linear-ish 0..1 RGB; the fog fades into the sky."""

    sun_dir: tuple[float, float, float] = (0.45, 0.62, 0.35)  # towards the sun
    sun_color: tuple[float, float, float] = (1.0, 0.94, 0.82)
    zenith: tuple[float, float, float] = (0.23, 0.45, 0.80)
    horizon: tuple[float, float, float] = (0.72, 0.82, 0.92)
    ambient_sky: tuple[float, float, float] = (0.36, 0.42, 0.52)
    ambient_ground: tuple[float, float, float] = (0.30, 0.30, 0.26)
    fog_distance: float = 650.0  # metres where the haze reaches 63 %
