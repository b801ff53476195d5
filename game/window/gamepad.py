"""Gamepads as the game sees them, in SDL GameController terms ("a", "leftx", "righttrigger"...).

events.py turns pygame's controller and joystick events into calls here; this module holds no
pygame. Every connected pad is tracked on its own and all of them merge into one PadState (the
strongest input wins), so a second pad never cancels the first.

Layout (the standard one SDL maps every known pad to): the left stick steers (the d-pad
too), the right trigger is throttle, the left trigger (or B) is brake, A (or the right shoulder)
boosts, Y is "back to the last checkpoint" (the R key), Back restarts the race (Backspace),
Start pauses (Esc), the d-pad sends the arrow keys, and while a menu is open A and B confirm
(Return) and go back (Esc) instead. B brakes only while driving: in a menu it means back, and
nothing else uses it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from gforce.intents import Key, PadState

STEER_DEAD_ZONE = 0.15  # a resting stick drifts by up to about a tenth
TRIGGER_DEAD_ZONE = 0.05
BUTTON_KEYS = {"dpup": "up", "dpdown": "down", "dpleft": "left", "dpright": "right",
               "start": "escape", "y": "r", "back": "backspace"}  # fmt: skip
MENU_KEYS = {"a": "return", "b": "escape"}  # only while a menu is open: else A/B only drive
BUTTON_ACTIONS = {"y": "reset", "back": "restart"}  # race actions, whatever their keys
BUTTONS = ("a", "b", "x", "y", "back", "guide", "start", "leftstick", "rightstick",
           "leftshoulder", "rightshoulder", "dpup", "dpdown", "dpleft", "dpright")  # fmt: skip
AXES = ("leftx", "lefty", "rightx", "righty", "lefttrigger", "righttrigger")


def dead_zone(value: float, zone: float) -> float:
    """0 inside the zone; beyond it, rescaled so that the stick's full range is still ±1."""
    magnitude = min(abs(value), 1.0)
    if magnitude <= zone:
        return 0.0
    scaled = (magnitude - zone) / (1.0 - zone)
    return scaled if value > 0 else -scaled


@dataclass
class Pad:
    """One device's inputs as last reported."""

    name: str
    axes: dict[str, float] = field(default_factory=dict)  # sticks -1..1, triggers 0..1
    buttons: set[str] = field(default_factory=set)

    def steer(self) -> float:
        digital = ("dpright" in self.buttons) - ("dpleft" in self.buttons)
        if digital:
            return float(digital)
        return dead_zone(self.axes.get("leftx", 0.0), STEER_DEAD_ZONE)

    def throttle(self) -> float:
        return dead_zone(self.axes.get("righttrigger", 0.0), TRIGGER_DEAD_ZONE)

    def brake(self) -> float:
        trigger = dead_zone(self.axes.get("lefttrigger", 0.0), TRIGGER_DEAD_ZONE)
        return max(trigger, 1.0 if "b" in self.buttons else 0.0)

    def boost(self) -> bool:
        return bool({"a", "rightshoulder"} & self.buttons)


class Pads:
    """Every connected pad by its SDL instance id."""

    def __init__(self):
        self.devices: dict[int, Pad] = {}

    def add(self, device: int, name: str) -> bool:
        """True when the device is new (SDL may announce one pad more than once)."""
        if device in self.devices:
            return False
        self.devices[device] = Pad(name or "gamepad")
        return True

    def remove(self, device: int) -> Pad | None:
        return self.devices.pop(device, None)

    def _pad(self, device: int) -> Pad:
        # SDL reports motion only for opened devices, so an unknown id is an injected event.
        return self.devices.setdefault(device, Pad("gamepad"))

    def axis(self, device: int, axis: str, value: float) -> None:
        self._pad(device).axes[axis] = max(-1.0, min(1.0, float(value)))

    def button(self, device: int, button: str, down: bool, menu_open: bool) -> list[Key]:
        """Record a press or release; returns the key intents a press stands for."""
        buttons = self._pad(device).buttons
        if not down:
            buttons.discard(button)
            return []
        buttons.add(button)
        out = [Key(MENU_KEYS[button])] if menu_open and button in MENU_KEYS else []
        if button in BUTTON_KEYS:
            out.append(Key(BUTTON_KEYS[button], action=BUTTON_ACTIONS.get(button, "")))
        return out

    def release_all(self) -> None:
        """Focus lost: SDL stops reporting the pads, so nothing may stay pressed."""
        for pad in self.devices.values():
            pad.axes.clear()
            pad.buttons.clear()

    def write(self, state: PadState) -> None:
        """Merge every pad into `state` in place (systems may hold on to the object)."""
        pads = list(self.devices.values())
        steers = [p.steer() for p in pads]
        state.connected = bool(pads)
        state.steer = max(steers, key=abs, default=0.0)
        state.throttle = max((p.throttle() for p in pads), default=0.0)
        state.brake = max((p.brake() for p in pads), default=0.0)
        state.boost = any(p.boost() for p in pads)
