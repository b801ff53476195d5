"""Mode.REPLAY: a recorded run played again by re-simulating it (gforce.playback), with pause
(Space), seeking (Left/Right; Home, End), speed (Up/Down) and three cameras (C): chase,
orbit around the car (View.orbit, drag and wheel) and free (WASD, Q/E, drag to look).

Runs after the HUD system: it steps the playback, moves the Car entity and the gates, sets
this frame's camera and fills the HUD's race part and its time line from the replay.
"""

from __future__ import annotations

import dataclasses

import esper

from gforce.components.car import Car
from gforce.gfx.free_camera import FreeCamera
from gforce.gfx.hud import format_time
from gforce.gfx.scene import ReplayBar
from gforce.intents import Key, PointerMove, Wheel
from gforce.playback import Playback
from gforce.race import CheckpointPassed, LapCompleted, SprintFinished
from gforce.replay import Replay, SaveReplay, WatchReplay, save_run
from gforce.sim import DT, FixedSteps
from gforce.state import Mode
from gforce.track.model import TrackError

from .camera import interpolated_pose
from .race import Banner, RaceState, mark_gates, physics_world, race_hud

SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0)
SEEK_SECONDS, FINE_SEEK_SECONDS = 5.0, 1.0  # Left/Right; with Shift
SEEK_STEPS_PER_FRAME = 240  # one keyframe span (about 0.1 s): seeks back take one frame
CAMERAS = ("chase", "orbit", "free")
ORBIT_DISTANCE = 25.0  # m from the car when the orbit camera is chosen
ORBIT_PER_PIXEL = 0.3  # degrees per pixel dragged
BANNER_SECONDS = 3.0
RACE_FIELDS = ("speed", "lap", "laps", "lap_time", "best_lap", "last_lap", "splits",
               "engine_temp", "boosting", "overheated", "countdown", "message", "submessage")
REPLAY_KEYS = [
    ("Space", "pause / play"),
    ("Left / Right", "back / ahead 5 s (Shift: 1 s)"),
    ("Home / End", "the start / the end"),
    ("Up / Down", "faster / slower"),
    ("C", "camera: chase, orbit, free"),
    ("drag / wheel", "orbit and zoom; free camera: look"),
    ("W A S D  Q E", "free camera: fly (Shift: faster)"),
    ("Esc", "menu (save the replay, back to the race)"),
    ("Tab", "back to the race"),
]


class ReplaySystem(esper.Processor):
    def __init__(self, ui, intents, input_state, clock, view, document, race_state, recorder,
                 hud_frame, bus):  # fmt: skip
        self.ui, self.intents, self.input, self.clock = ui, intents, input_state, clock
        self.view, self.document, self.race_state = view, document, race_state
        self.recorder, self.hud_frame = recorder, hud_frame
        self.playback: Playback | None = None
        self.paused = False
        self.seek_target: int | None = None  # a seek still under way
        self.speed = 1.0
        self.camera = "chase"
        self.free = FreeCamera()
        self.banner: Banner | None = None
        self._steps = FixedSteps(max_steps=24 * int(max(SPEEDS)))
        self._pending: Replay | None = None
        self._orbit_saved = None
        bus.subscribe(WatchReplay, self._watch)
        bus.subscribe(SaveReplay, lambda _ev: self.save())
        ui.on_enter(Mode.REPLAY, self._enter)
        ui.on_exit(Mode.REPLAY, self._exit)

    # --- what the player asked ----------------------------------------------------------------
    def last_run(self) -> Replay | None:
        """The run raced last on the current track, or None (nothing raced on it yet)."""
        return self.recorder.replay(self.document.track)

    def play(self, replay: Replay) -> None:
        """Watch `replay` (of the current track) from its start."""
        self._pending = replay
        self.ui.switch(Mode.REPLAY)

    def _watch(self, event: WatchReplay) -> None:
        replay = event.replay or self.last_run()
        if replay is None:
            self.document.status.show("no run to replay yet: race this track first")
            return
        self.play(replay)

    def save(self) -> None:
        replay = self.playback.replay if self.ui.mode is Mode.REPLAY and self.playback \
            else self.last_run()  # fmt: skip
        if replay is None:
            self.document.status.show("no run to save yet: race this track first")
            return
        self.document.status.show(save_run(replay)[1], 6.0)

    # --- entering and leaving -----------------------------------------------------------------
    def _enter(self) -> None:
        replay, self._pending = self._pending, None
        replay = replay or self.last_run()
        self.playback = None
        if replay is None:
            self.document.status.show("no run to replay yet: race this track first")
            return
        try:
            geom = self.document.geometry  # the race's world: no second collision index
            self.playback = Playback(replay, geom, physics_world(self.race_state, geom))
        except TrackError as err:
            self.document.status.show(f"cannot replay this track: {err}", 8.0)
            return
        self.paused, self.speed, self.banner = False, 1.0, None
        self.seek_target: int | None = None  # a seek still under way
        self._steps.reset()
        orbit = self.view.orbit
        self._orbit_saved = (orbit.target.copy(), orbit.yaw, orbit.pitch, orbit.distance)
        for ent, _ in list(esper.get_component(Car)):
            esper.delete_entity(ent, immediate=True)
        sim = self.playback.sim
        esper.create_entity(Car(sim.car, sim.previous))
        from .race import RaceSystem

        RaceSystem._make_checkpoints(sim)
        self.view.chase.reset(sim.car.forward, sim.car.up)

    def _exit(self) -> None:
        if self._orbit_saved is not None:  # the editor's view as it was
            orbit = self.view.orbit
            orbit.target, orbit.yaw, orbit.pitch, orbit.distance = self._orbit_saved
            self._orbit_saved = None

    # --- each frame ---------------------------------------------------------------------------
    def process(self) -> None:
        pb = self.playback
        if self.ui.mode is not Mode.REPLAY or pb is None:
            return
        if not self.ui.modal:
            self._keys(pb)
            if self.seek_target is not None:
                self._go_on_seeking(pb)
            elif not self.paused:
                self._play(pb)
        car = self._sync_car(pb)
        self._camera(car)
        self._hud(pb, car)

    def _keys(self, pb: Playback) -> None:
        for intent in self.intents:
            if isinstance(intent, Key) and not intent.ctrl:
                self._key(pb, intent)
            elif isinstance(intent, PointerMove) and any(intent.buttons):
                dx, dy = intent.rel
                if self.camera == "free":
                    self.free.look(dx, dy)
                elif self.camera == "orbit":
                    self.view.orbit.orbit(-dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL)
            elif isinstance(intent, Wheel) and self.camera == "orbit":
                self.view.orbit.zoom(intent.steps)

    def _key(self, pb: Playback, ev: Key) -> None:
        step = round((FINE_SEEK_SECONDS if ev.shift else SEEK_SECONDS) / DT)
        if ev.key == "space":
            if pb.at_end:
                self._seek(pb, 0)
            self.paused = not self.paused and not pb.at_end
        elif ev.key in ("left", "right"):
            self._seek(pb, pb.position + (step if ev.key == "right" else -step))
        elif ev.key == "home":
            self._seek(pb, 0)
        elif ev.key == "end":
            self._seek(pb, pb.steps)
        elif ev.key in ("up", "down"):
            i = SPEEDS.index(self.speed) + (1 if ev.key == "up" else -1)
            self.speed = SPEEDS[max(0, min(len(SPEEDS) - 1, i))]
        elif ev.key == "c":
            self._switch_camera(CAMERAS[(CAMERAS.index(self.camera) + 1) % len(CAMERAS)])

    def _seek(self, pb: Playback, step: int) -> None:
        """Seeking runs over as many frames as it needs (SEEK_STEPS_PER_FRAME each)."""
        self.seek_target = step
        self.banner = None
        self._steps.reset()
        self._go_on_seeking(pb)

    def _go_on_seeking(self, pb: Playback) -> None:
        if pb.seek_toward(self.seek_target, SEEK_STEPS_PER_FRAME):
            self.seek_target = None
        self.view.chase.reset(pb.sim.car.forward, pb.sim.car.up)

    def _switch_camera(self, name: str) -> None:
        if name == "orbit":
            orbit = self.view.orbit
            orbit.distance, orbit.pitch = ORBIT_DISTANCE, 25.0
        elif name == "free" and self.view.camera is not None:
            self.free.look_from(self.view.camera.eye, self.view.camera.target)
        self.camera = name

    def _play(self, pb: Playback) -> None:
        n = self._steps.take(self.clock.dt * self.speed)
        for ev in pb.advance(n):
            self._banner(ev)
        if pb.at_end:
            self.paused = True

    def _banner(self, ev) -> None:
        until = self.clock.time + BANNER_SECONDS
        if isinstance(ev, CheckpointPassed):
            self.banner = Banner(f"CP {ev.gate + 1}  {format_time(ev.time)}", "", until)
        elif isinstance(ev, LapCompleted):
            self.banner = Banner(f"LAP {ev.lap}  {format_time(ev.time)}", "", until)
        elif isinstance(ev, SprintFinished):
            self.banner = Banner(f"FINISH  {format_time(ev.time)}", "", until)

    def _sync_car(self, pb: Playback) -> Car | None:
        sim = pb.sim
        self.clock.alpha = 1.0 if self.paused else self._steps.alpha
        race = sim.race
        mark_gates(race)
        for _, car in esper.get_component(Car):
            car.state, car.previous = sim.car, sim.previous
            return car
        return None

    def _camera(self, car: Car | None) -> None:
        view, dt = self.view, self.clock.dt
        if car is None:
            return
        pos, fwd, up = interpolated_pose(car, self.clock.alpha)
        if self.camera == "chase":
            view.camera = view.chase.update(pos, fwd, up, dt, view.size,
                                            speed=abs(car.state.speed))  # fmt: skip
        elif self.camera == "orbit":
            view.orbit.target = pos.copy()
            view.camera = view.orbit.camera(view.size)
        else:
            held = self.input.held
            ahead = float("w" in held) - float("s" in held)
            right = float("d" in held) - float("a" in held)
            lift = float("e" in held) - float("q" in held)
            self.free.fly(ahead, right, lift, dt, fast=self.input.shift)
            view.camera = self.free.camera(view.size)

    def _hud(self, pb: Playback, car: Car | None) -> None:
        hud = self.hud_frame.hud
        if hud is None:
            return
        defaults = {f.name: f for f in dataclasses.fields(hud)}
        for name in RACE_FIELDS:
            f = defaults[name]
            value = f.default_factory() if f.default is dataclasses.MISSING else f.default
            setattr(hud, name, value)
        if car is not None:
            race_hud(RaceState(sim=pb.sim, banner=self.banner), car, hud, self.clock.time)
        if self.ui.show_help:
            hud.help = REPLAY_KEYS
        hud.title = f"REPLAY — {self.document.track.name}"
        hud.replay = ReplayBar(pb.time, pb.steps * DT, self.paused, self.speed, self.camera)
