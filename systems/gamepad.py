"""The gamepad in the race beyond driving: a pad unplugged mid-race pauses it (the player has
just lost their controls), and wall hits and hard landings rumble the pads that have motors.

Rumble goes through the window backend (`rumble(strength, ms)`), the only place that talks to
pygame; without a window (tests, headless) the hits are still judged, only nothing shakes.
"""

from __future__ import annotations

from collections.abc import Callable

import esper

from gforce.intents import PadDisconnected
from gforce.physics.car import Event
from gforce.state import Mode

WALL_MIN = 1.0  # m/s into a wall: gentler touches are scrapes, felt in the sound only
WALL_FULL = 14.0  # m/s into a wall for full strength
LAND_MIN = 4.0  # m/s into the road: ordinary bumps and crests do not shake the pad
LAND_FULL = 20.0
SHORTEST_MS, LONGEST_MS = 60, 220  # a light tap .. the hardest hit


def rumble_for(event: Event) -> tuple[float, int] | None:
    """(strength 0..1, milliseconds) for a car event, or None when it should not rumble."""
    if event.kind == "wall":
        low, full = WALL_MIN, WALL_FULL
    elif event.kind == "land":
        low, full = LAND_MIN, LAND_FULL
    else:
        return None
    if event.value < low:
        return None
    strength = min(1.0, 0.2 + 0.8 * (event.value - low) / (full - low))
    return strength, int(round(SHORTEST_MS + (LONGEST_MS - SHORTEST_MS) * strength))


class PadSystem(esper.Processor):
    """`pause` opens the race's pause menu (the mode system's); `window` may be None."""

    def __init__(self, ui, intents, clock, status, bus, pause: Callable[[], None], window=None):
        self.ui, self.intents, self.clock, self.status = ui, intents, clock, status
        self.pause, self.window = pause, window
        self._shaking_until = -1.0  # game time the current rumble ends
        self._shaking = 0.0  # its strength: a weaker hit meanwhile adds nothing
        bus.subscribe(Event, self._car_event)

    def process(self) -> None:
        for intent in self.intents:
            if isinstance(intent, PadDisconnected) and self.ui.mode is Mode.RACE:
                self.status.show(f"gamepad unplugged ({intent.name}): the race is paused", 6.0)
                if not self.ui.modal:
                    self.pause()

    def _car_event(self, event: Event) -> None:
        if self.window is None or self.ui.mode is not Mode.RACE:
            return
        shake = rumble_for(event)
        if shake is None:
            return
        strength, ms = shake
        now = self.clock.time
        if now < self._shaking_until and strength <= self._shaking:
            return
        if self.window.rumble(strength, ms):
            self._shaking, self._shaking_until = strength, now + ms / 1000.0
