"""Input intents: what the player asked for this frame, in words the game understands.

The window backend (gforce.window) is the only place that knows pygame's events and key codes;
it turns them into these frozen dataclasses, in order, and keeps the `InputState` (what is held
down right now) up to date. Systems dispatch intents by type; tests drive the game by posting
real window events or by feeding intents directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class PointerDown:
    button: int  # 1 left, 2 middle, 3 right
    pos: tuple[float, float]  # pixels, y down
    shift: bool = False
    ctrl: bool = False


@dataclass(frozen=True)
class PointerMove:
    pos: tuple[float, float]
    rel: tuple[float, float]
    buttons: tuple[bool, bool, bool] = (False, False, False)
    shift: bool = False


@dataclass(frozen=True)
class PointerUp:
    button: int
    pos: tuple[float, float]


@dataclass(frozen=True)
class Wheel:
    steps: float  # positive: away from the user (zoom in)


@dataclass(frozen=True)
class Key:
    """A key pressed (never a release: held keys are in InputState.held). A gamepad sends the
    same intents for menu navigation, so a dialog works with either."""

    key: str  # lower-case key name: "a", "tab", "f5", "[", "left shift", "up", "return", ...
    ctrl: bool = False
    shift: bool = False
    text: str = ""  # the character typed, for text fields ("" from a gamepad)
    action: str = ""  # from a gamepad button that means a race action ("reset", "restart"):
    # it keeps that meaning whatever key the player bound the action to


@dataclass(frozen=True)
class Quit:
    """The window's close button (or the OS) asked to quit."""


@dataclass(frozen=True)
class Resize:
    size: tuple[int, int]  # the window's new size in pixels


@dataclass(frozen=True)
class FocusLost:
    """The window lost the keyboard: held keys and the pad's inputs were released."""


@dataclass(frozen=True)
class PadConnected:
    name: str  # the device's name as the driver reports it


@dataclass(frozen=True)
class PadDisconnected:
    name: str


Intent = (PointerDown | PointerMove | PointerUp | Wheel | Key | Quit | Resize | FocusLost
          | PadConnected | PadDisconnected)  # fmt: skip


@dataclass
class PadState:
    """The gamepads' driving inputs (all connected pads together; the strongest input wins)."""

    connected: bool = False
    steer: float = 0.0  # -1 full left .. 1 full right, zero inside the stick's dead zone
    throttle: float = 0.0  # 0..1: the right trigger
    brake: float = 0.0  # 0..1: the left trigger, or B
    boost: bool = False  # A or the right shoulder


@dataclass
class InputState:
    """What is held down right now, kept by the window backend's `poll` from the events
    themselves (so injected events behave exactly like a real keyboard and pad).

    `menu_open` is the one field the game writes: while a menu or dialog takes input, the
    pad's A and B mean confirm and back (Key "return" / "escape") instead of only driving.
    """

    held: set[str] = field(default_factory=set)  # key names as in Key.key
    ctrl: bool = False
    shift: bool = False
    mouse: tuple[float, float] = (0.0, 0.0)  # the pointer's last position, pixels
    pad: PadState = field(default_factory=PadState)
    menu_open: bool = False
