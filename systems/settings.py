"""Settings applied live: whatever changes the Settings resource (the settings screen, a test)
takes effect on the next frame, and the settings are saved a moment after the last change.

    window      size, full screen and vsync through the window backend; F11 and the player
                resizing the window are written back into the settings, so they are kept too
    anti-alias  multisampling switched on or off live when the window has samples; one made
                without them gets them only at the next launch, which the status line says
    camera      distance and field of view of the chase camera (View.chase)
    units       the HUD's speed unit (scene.Hud.speed_unit)
Key bindings, volumes and the ghost are read where they are used (the race controls, the sound
and ghost systems), so there is nothing to apply for them.
"""

from __future__ import annotations

import dataclasses

import esper

from gforce import settings as saved_settings
from gforce.intents import Resize
from gforce.state import Settings

SAVE_AFTER = 0.5  # seconds without a change before saving: a slider held down writes once


def _snapshot(settings: Settings) -> Settings:
    """A copy that later edits of `settings` (its bindings table included) leave alone."""
    return dataclasses.replace(settings, bindings=dict(settings.bindings))


def _clamp_size(size) -> tuple[int, int]:
    (w0, w1), (h0, h1) = saved_settings.WINDOW_WIDTH, saved_settings.WINDOW_HEIGHT
    return min(max(int(size[0]), w0), w1), min(max(int(size[1]), h0), h1)


class SettingsSystem(esper.Processor):
    """path: the settings file to keep up to date, or None to never write (tests, a game whose
    settings were not loaded from the player's file)."""

    def __init__(self, settings, view, ui, intents, clock, status, hud_frame, window=None,
                 path=None):  # fmt: skip
        self.settings, self.view, self.ui, self.intents = settings, view, ui, intents
        self.clock, self.status, self.hud_frame, self.window = clock, status, hud_frame, window
        self.path = path
        chase = view.chase
        self._chase_base = (chase.distance, chase.height)  # the camera's own, at distance 1
        self._seen = _snapshot(settings)  # as last applied
        self._saved = _snapshot(settings)  # as on disk (it was loaded from there)
        self._window_fullscreen = window.fullscreen if window is not None else False
        self._changed_at: float | None = None
        self._save_failed = False
        self._apply_camera(settings)
        if window is not None and window.samples:
            window.set_multisample(settings.antialias)

    def process(self) -> None:
        s = self.settings
        self._follow_window()
        if s != self._seen:
            self._apply(self._seen, s)
            self._seen = _snapshot(s)
            self._changed_at = self.clock.time
        if self._changed_at is not None and (
            self.ui.quit or self.clock.time - self._changed_at >= SAVE_AFTER
        ):
            self._changed_at = None
            self.save()
        hud = self.hud_frame.hud
        if hud is not None:
            hud.speed_unit = s.units.value

    def save(self) -> None:
        """Write the settings now if they differ from the file; a failure is said once, on the
        status line, until a save works again."""
        s = self.settings
        if self.path is None or s == self._saved:
            return
        problem = saved_settings.save(s, self.path)
        if problem is None:
            self._saved, self._save_failed = _snapshot(s), False
        elif not self._save_failed:
            self._save_failed = True
            self.status.show(problem)

    # --- the window told us -------------------------------------------------------------------
    def _follow_window(self) -> None:
        """F11 and the player resizing the window change the settings too (and only the
        settings: the window is already so)."""
        window, s = self.window, self.settings
        if window is None:
            return
        if window.fullscreen != self._window_fullscreen:
            self._window_fullscreen = window.fullscreen
            self._record(fullscreen=window.fullscreen)
        if window.offscreen or window.fullscreen:
            return
        for intent in self.intents:
            if isinstance(intent, Resize) and _clamp_size(intent.size) != s.window_size:
                self._record(window_size=_clamp_size(intent.size))

    def _record(self, **changes) -> None:
        for name, value in changes.items():
            setattr(self.settings, name, value)
            setattr(self._seen, name, value)
        self._changed_at = self.clock.time

    # --- the settings changed -----------------------------------------------------------------
    def _apply(self, old: Settings, new: Settings) -> None:
        if (old.camera_distance, old.fov) != (new.camera_distance, new.fov):
            self._apply_camera(new)
        window = self.window
        if window is None:
            return
        if old.fullscreen != new.fullscreen:
            window.set_fullscreen(new.fullscreen)
            self._window_fullscreen = window.fullscreen
        if old.window_size != new.window_size:
            window.resize(new.window_size)  # in full screen: the size it comes back to
        if old.vsync != new.vsync:
            window.set_vsync(new.vsync)
        if old.antialias != new.antialias:
            window.set_multisample(new.antialias)
            note = saved_settings.antialias_note(new.antialias, window.samples, window.software)
            if note:
                self.status.show(note)
        self.view.size = window.size

    def _apply_camera(self, s: Settings) -> None:
        chase = self.view.chase
        distance, height = self._chase_base
        chase.distance = distance * s.camera_distance
        chase.height = height * s.camera_distance  # farther along the same line of sight
        chase.fov_y = s.fov
