"""Sound: decides what plays, how loud and at what pitch; the audio backend plays it.

Every frame the engine follows the car (gforce.audio.engine: pitch from speed and load, volume
from load and boost), the boost's rush and the wall scrape follow the car's state, the tyres
roll with the sound of the surface under the car (louder with speed, silent in the air, a
short crossfade where the surface changes), and the
one-shots heard since the last frame play: countdown beeps, checkpoint / lap / best-lap chimes,
wall hits and landings scaled by impact, the boost whoosh, the overheat warning, a reset, and
menu clicks. Volumes are the player's (master × engine or effects; mute silences all) and apply
at once. Loops fade out when the race is not running (paused, a menu, the editor).

Menu clicks follow what the menus show, not the keys (the dialogs and the menu system take the
intents before this system runs): a click when the highlighted row moves or a volume setting
changes (heard at its new level), a confirm when a screen or dialog opens or closes.
"""

from __future__ import annotations

import esper

from gforce.audio import synth
from gforce.audio.engine import EngineVoice, follow, target_pitch, target_volume
from gforce.components.car import Car
from gforce.physics.car import Event
from gforce.race import (
    CarReset,
    CheckpointPassed,
    CountdownTick,
    Go,
    LapCompleted,
    RacePhase,
    SprintFinished,
)
from gforce.state import Mode

MIN_HIT = 1.0  # m/s into a wall: slower is a scrape (the scrape loop), not a hit
HARD_HIT = 8.0  # m/s: from here the hit crunches
FULL_HIT = 20.0  # m/s: a hit this hard is at full volume
MIN_LANDING, FULL_LANDING = 1.5, 12.0  # m/s into the road
HIT_GAP = 0.08  # s between two hit sounds, unless the later is harder
LOAD_ACCEL = 4.0  # m/s² of acceleration that counts as full throttle (for the autopilot)
SCRAPE_SPEED, FULL_SCRAPE = 3.0, 45.0  # m/s along a wall
ROLL_SPEED, FULL_ROLL = 1.0, 60.0  # m/s: the tyres are heard from ROLL_SPEED, fully at FULL_ROLL
SURFACE_LAG = 0.08  # s: one surface's tyre sound fades into the next this fast
LOOP_LAG = 0.05  # s: boost and scrape fade in and out this fast
CHANGE = 1.0 / 256.0  # a loop's volume is sent again only after a change this big
VOLUMES = {  # the one-shots' own loudness
    "beep": 0.7, "beep_go": 0.9, "checkpoint": 0.7, "lap": 0.85, "best_lap": 1.0,
    "boost": 0.7, "reset": 0.6, "overheat": 0.9, "click": 0.5, "confirm": 0.6,
}  # fmt: skip
BOOST_LOOP = 0.55


class SoundSystem(esper.Processor):
    def __init__(self, ui, clock, race_state, settings, bus, audio, menu_state=None):
        self.ui, self.clock, self.race_state, self.settings = ui, clock, race_state, settings
        self.audio = audio  # gforce.audio.mixer.AudioBackend
        self.menu = menu_state  # gforce.systems.menu.MenuState (None: no menu screens)
        self.engine = EngineVoice(synth.ENGINE_PITCHES)
        self._pending: list[tuple[str, float]] = []  # one-shots since the last frame
        self._sent: dict[str, float] = {}  # each loop's volume as last sent
        self._boost = self._scrape = 0.0
        self._tyres = dict.fromkeys(synth.TYRE_LOOPS, 0.0)  # each surface's tyre loop level
        self._race = None  # the race the countdown beeps were started for
        self._speed = 0.0
        self._boosting = False
        self._last_hit = (-1e9, 0.0)  # game time, volume
        self._dialog, self._selected = None, None
        self._screen = self._menu_row = None
        self._levels = self._volume_settings()
        bus.subscribe(Event, self._car_event)
        for kind in (CountdownTick, Go, CheckpointPassed, LapCompleted, SprintFinished, CarReset):
            bus.subscribe(kind, self._race_event)

    # --- what was heard -------------------------------------------------------------------------
    def _car_event(self, ev: Event) -> None:
        if ev.kind == "wall" and ev.value >= MIN_HIT:
            self._hit(ev.value)
        elif ev.kind == "land" and ev.value >= MIN_LANDING:
            self._cue("land", min(1.0, 0.15 + 0.85 * ev.value / FULL_LANDING))
        elif ev.kind == "overheat":
            self._cue("overheat")

    def _hit(self, impact: float) -> None:
        """A wall hit: louder (and from HARD_HIT on, crunchier) the harder it is."""
        volume = min(1.0, 0.15 + 0.85 * impact / FULL_HIT)
        when, last = self._last_hit
        if self.clock.time - when < HIT_GAP and volume <= last:
            return  # the same crash heard again in the next step
        self._last_hit = (self.clock.time, volume)
        self._cue("hit_hard" if impact >= HARD_HIT else "hit_soft", volume)

    def _race_event(self, ev) -> None:
        if isinstance(ev, CountdownTick):
            self._cue("beep")
        elif isinstance(ev, Go):
            self._cue("beep_go")
        elif isinstance(ev, CheckpointPassed):
            self._cue("checkpoint")
        elif isinstance(ev, (LapCompleted, SprintFinished)):
            self._cue("best_lap" if self._is_best(ev.time) else "lap")
        elif isinstance(ev, CarReset):
            self._cue("reset")

    def _is_best(self, time: float) -> bool:
        """The lap just finished is the track's best (its records were updated before)."""
        sim = self.race_state.sim
        best = sim.race.best if sim is not None else None
        return best is not None and abs(best.time - time) < 1e-9

    def _cue(self, name: str, volume: float | None = None) -> None:
        self._pending.append((name, VOLUMES[name] if volume is None else volume))

    # --- each frame -----------------------------------------------------------------------------
    def process(self) -> None:
        s = self.settings
        master = 0.0 if s.muted else s.master_volume
        effects, engine = master * s.effects_volume, master * s.engine_volume
        dt = self.clock.dt
        self._follow_race(dt)
        for name, volume in zip(synth.ENGINE_LOOPS, self.engine.layer_volumes(), strict=True):
            self._loop(name, volume * engine)
        self._loop("boost_loop", self._boost * effects)
        self._loop("scrape_loop", self._scrape * effects)
        for surface, level in self._tyres.items():
            self._loop(synth.TYRE_LOOPS[surface], level * effects)
        self._menu_clicks()
        pending, self._pending = self._pending, []
        for name, volume in pending:
            if volume * effects > 0.0:
                self.audio.play(name, volume * effects)

    def _follow_race(self, dt: float) -> None:
        """The engine, boost and scrape loops follow the car while the race runs."""
        sim = self.race_state.sim
        running = self.ui.mode is Mode.RACE and not self.ui.modal and sim is not None
        if not running:
            self.engine.update(dt, self.engine.pitch, 0.0)
            self._boost = follow(self._boost, 0.0, dt, LOOP_LAG)
            self._scrape = follow(self._scrape, 0.0, dt, LOOP_LAG)
            self._roll(dt, None, 0.0)
            return
        if sim.race is not self._race:  # a new race: its countdown shows 3 from the start
            self._race = sim.race
            if sim.race.phase is RacePhase.COUNTDOWN:
                self._cue("beep")
        car = sim.car
        speed = abs(car.speed)
        accel = (speed - self._speed) / dt if dt > 0.0 else 0.0
        self._speed = speed
        load = max(self._throttle(), min(1.0, max(0.0, accel / LOAD_ACCEL)))
        if car.boosting and not self._boosting:
            self._cue("boost")
        self._boosting = car.boosting
        self.engine.update(dt, target_pitch(speed, load, car.boosting),
                           target_volume(load, car.boosting))  # fmt: skip
        self._boost = follow(self._boost, BOOST_LOOP if car.boosting else 0.0, dt, LOOP_LAG)
        scraping = car.wall_contact and car.on_track and speed >= SCRAPE_SPEED
        level = min(1.0, 0.2 + 0.8 * speed / FULL_SCRAPE) if scraping else 0.0
        self._scrape = follow(self._scrape, level, dt, LOOP_LAG)
        self._roll(dt, car.surface if car.on_track else None, speed)

    def _roll(self, dt: float, surface: str | None, speed: float) -> None:
        """The tyre loop of `surface` (None: off the road) follows the speed; the others fade."""
        level = 0.0
        if speed >= ROLL_SPEED:
            level = min(1.0, 0.25 + 0.75 * (speed - ROLL_SPEED) / (FULL_ROLL - ROLL_SPEED))
        for name, now in self._tyres.items():
            self._tyres[name] = follow(now, level if name == surface else 0.0, dt, SURFACE_LAG)

    @staticmethod
    def _throttle() -> float:
        """The player's throttle this frame (the autopilot's shows as acceleration instead)."""
        return max((car.controls.throttle for _, car in esper.get_component(Car)), default=0.0)

    def _loop(self, name: str, volume: float) -> None:
        if volume < CHANGE:
            volume = 0.0  # a fade ends in silence, not in an endless tail
        last = self._sent.get(name)
        if last is None or abs(volume - last) >= CHANGE or (volume == 0.0 and last != 0.0):
            self.audio.set_loop(name, volume)
            self._sent[name] = volume

    def _menu_clicks(self) -> None:
        """A click when a dialog opens or its highlighted row moves; a confirm when it closes;
        the same for the menu's screens; a click when a volume setting changes."""
        dialog = self.ui.dialog
        selected = dialog.selected if dialog is not None else None
        if dialog is not self._dialog:
            self._cue("confirm" if dialog is None else "click")
        elif selected != self._selected:
            self._cue("click")
        self._dialog, self._selected = dialog, selected
        if self.menu is not None:
            screen = self.menu.screen
            row = self.menu.selected if screen is not None else None
            if screen is not self._screen:
                self._cue("confirm")
            elif row != self._menu_row:
                self._cue("click")
            self._screen, self._menu_row = screen, row
        levels = self._volume_settings()
        if levels != self._levels:
            self._cue("click")
        self._levels = levels

    def _volume_settings(self) -> tuple:
        s = self.settings
        return s.master_volume, s.engine_volume, s.effects_volume, s.muted
