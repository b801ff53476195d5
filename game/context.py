"""Resources shared by the systems (Bevy's "resources"): one object, created by the app, handed
to every processor. Entities and components hold the per-thing data; this holds the singletons."""

from __future__ import annotations

from dataclasses import dataclass, field

from .session import Session

RACE, EDITOR = "race", "editor"
PHYSICS_HZ = 120
DT = 1.0 / PHYSICS_HZ


@dataclass
class GameContext:
    session: Session
    mode: str = RACE
    size: tuple[int, int] = (1280, 720)
    intents: list = field(default_factory=list)  # this frame's intents, in order
    requests: list = field(default_factory=list)  # save, open, new, race... for the app
    held: set[str] = field(default_factory=set)  # keys held down (names), tracked from events
    ctrl: bool = False
    shift: bool = False
    mouse: tuple[float, float] = (0.0, 0.0)
    frame_dt: float = 0.0  # seconds since the previous frame (clamped)
    time: float = 0.0  # seconds since the start
    alpha: float = 0.0  # render interpolation between the last two physics states
    autopilot: bool = False
    paused: bool = False
    show_help: bool = False
    quit: bool = False
    dialog: object = None  # the open modal dialog (systems.ui), or None
    camera: object = None  # the Camera used this frame (for picking)
    chase: object = None  # ChaseCamera
    orbit: object = None  # OrbitCamera
    tool: object = None  # editor.tool.EditorTool
    physics_world: object = None  # game.physics.world.World
    race: object = None  # the time trial (game.race)
    events: list = field(default_factory=list)  # physics/race events of this frame, for stats
    laps: list = field(default_factory=list)  # finished laps, for --stats

    def switch_mode(self, mode: str) -> None:
        self.mode = mode
        self.intents.clear()
