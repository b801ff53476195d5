"""The HUD's surface warning: a short banner when the car drives onto ice.

It shows for WARNING_SECONDS from the moment the car's surface (the physics' CarState.surface)
turns to ice while it is on the road; a car already on ice when the race starts is warned as
it sets off. Driving off the ice ends the banner at once.
"""

from __future__ import annotations

WARNING_SECONDS = 2.5
WARNED = {"ice": "ICE  ·  LOW GRIP"}  # the surfaces worth a warning, and what the banner says


class SurfaceWarning:
    def __init__(self) -> None:
        self._surface: str | None = None  # the surface under the car last frame (None: air)
        self._text: str | None = None
        self._until = float("-inf")
        self._race = None  # the race (gforce.race) it follows

    def follow(self, sim, car, now: float) -> str | None:
        """The banner for the race simulation `sim` (None: no race) and its car's state."""
        race = sim.race if sim is not None else None
        if race is not self._race:
            self.reset()
            self._race = race
        running = race is not None and race.running and car.on_track
        return self.update(car.surface if running else None, now)

    def update(self, surface: str | None, now: float) -> str | None:
        """The banner to show now, for the car on `surface` (None: off the road, or no race
        running) at game time `now` in seconds."""
        if surface is None:
            return self._text if now < self._until else None
        if surface != self._surface:
            self._surface = surface
            self._text = WARNED.get(surface)
            self._until = now + WARNING_SECONDS if self._text else float("-inf")
        return self._text if now < self._until else None

    def reset(self) -> None:
        """A new race: the next surface the car is on counts as entered."""
        self._surface, self._text, self._until = None, None, float("-inf")
