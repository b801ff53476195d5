"""The time trial in the game: starts the race on the current track, runs its rules after
every physics step, and says what the HUD and the gates show."""

from __future__ import annotations

import esper
import numpy as np

from gforce.components.car import Car
from gforce.components.race import Checkpoint
from gforce.context import DT
from gforce.gfx.hud import format_diff, format_time
from gforce.gfx.scene import CHECKPOINT, FINISH, IDLE, NEXT, PASSED, START, Gate, Split
from gforce.physics.autopilot import Autopilot
from gforce.physics.car import Controls, new_car, place
from gforce.physics.world import World
from gforce.race import Race, RecordStore

BANNER_SECONDS = 3.0


class RaceSystem:
    """The race on the current track; the physics system calls it after every step."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.race: Race | None = None
        self.autopilot: Autopilot | None = None
        self.banner: tuple[str, str, float] | None = None  # text, subtext, shown until

    # --- lifecycle --------------------------------------------------------------------------
    def world(self) -> World:
        ctx = self.ctx
        if ctx.physics_world is None or ctx.physics_world.geom is not ctx.session.geometry:
            ctx.physics_world = World(ctx.session.geometry)
        return ctx.physics_world

    def start(self) -> None:
        """(Re)start the race from the start line with a 3-2-1 countdown."""
        ctx = self.ctx
        ctx.session.rebuild()
        geom = ctx.session.geometry
        world = self.world()
        self.race = Race(geom, laps=None, store=RecordStore(ctx.session.track))
        ctx.race = self.race
        self.autopilot = Autopilot(geom, boost=True) if ctx.autopilot else None
        state = new_car(world, 0.0)
        for ent, _ in list(esper.get_component(Car)):
            esper.delete_entity(ent, immediate=True)
        esper.create_entity(Car(state, state.copy(), autopilot=ctx.autopilot))
        for ent, _ in list(esper.get_component(Checkpoint)):
            esper.delete_entity(ent, immediate=True)
        for gate in self.race.gates:
            esper.create_entity(Checkpoint(gate.index, -1, gate.s, gate.position, gate.right,
                                           gate.up, gate.width))  # fmt: skip
        if ctx.chase is not None:
            ctx.chase.reset(state.forward, state.up)
        self.banner = None

    # --- per physics step -------------------------------------------------------------------
    def moving(self) -> bool:
        """The car moves between the start signal and the finish: a sprint ends at the very end
        of its road, so the car stops there rather than roll off into the void."""
        return self.race is not None and self.race.running

    def controls_for(self, car: Car) -> Controls:
        if car.autopilot and self.autopilot is not None:
            c = self.autopilot.controls(car.state)
            c.reset = car.controls.reset
            return c
        return car.controls

    def after_step(self, car: Car, events) -> None:
        ctx = self.ctx
        for ev in self.race.update(car.state, events, DT):
            ctx.events.append({"kind": ev.kind, "time": round(ev.time, 4), "lap": ev.lap,
                               "gate": ev.gate})  # fmt: skip
            if ev.kind in ("lap", "finish"):
                ctx.laps.append({"time": ev.time, "splits": list(self.race.laps[-1].splits)})
            if ev.kind == "finish":  # the sprint is over: the car stands on its finish line
                place(car.state, self.world(), max(0.0, self.race.gates[-1].s - 0.5))
                car.previous = car.state.copy()
            self._announce(ev)

    def _announce(self, ev) -> None:
        now = self.ctx.time
        diffs = []
        if ev.diff_previous is not None:
            diffs.append(f"{format_diff(ev.diff_previous)} to the last lap")
        if ev.diff_best is not None:
            diffs.append(f"{format_diff(ev.diff_best)} to the best")
        sub = "   ".join(diffs)
        if ev.kind == "go":
            self.banner = ("GO!", "", now + 1.0)
        elif ev.kind == "checkpoint":
            self.banner = (f"CP {ev.gate + 1}  {format_time(ev.time)}", sub, now + BANNER_SECONDS)
        elif ev.kind == "lap":
            best = self.race.best is not None and abs(self.race.best.time - ev.time) < 1e-9
            title = f"LAP {ev.lap}  {format_time(ev.time)}" + ("  BEST!" if best else "")
            self.banner = (title, sub, now + BANNER_SECONDS)
        elif ev.kind == "finish":
            self.banner = (f"FINISH  {format_time(ev.time)}", sub or "Tab: edit · Esc: menu",
                           now + 1e9)  # fmt: skip

    def fill_hud(self, ctx, car: Car, hud) -> None:
        race_hud(ctx, car, hud, self.banner)


def race_hud(ctx, car: Car, hud, banner=None) -> None:
    """Fill the race part of the HUD; banner: (text, subtext, shown until) or None."""
    race = ctx.race
    st = car.state
    hud.speed = abs(st.speed) * 3.6
    hud.engine_temp = st.engine_temp
    hud.boosting = st.boosting
    hud.overheated = st.overheated
    if race is None:
        return
    hud.lap = race.lap_number if race.closed else None
    hud.lap_time = race.lap_time if race.phase != "countdown" else 0.0
    hud.best_lap = race.best.time if race.best else None
    hud.last_lap = race.laps[-1].time if race.laps else None
    if race.phase == "countdown":
        hud.countdown = race.countdown_number
    best, previous = race.best, (race.laps[-1] if race.laps else None)

    def diff(lap, i, t):
        return t - lap.splits[i] if lap is not None and i < len(lap.splits) else None

    hud.splits = [Split(f"CP {i + 1}", t, diff(best, i, t), diff(previous, i, t))
                  for i, t in enumerate(race.splits)]  # fmt: skip
    if banner and ctx.time < banner[2]:
        hud.message, hud.submessage = banner[0], banner[1] or None


def gates_of(ctx) -> list[Gate]:
    race = ctx.race
    if race is None or ctx.mode != "race":
        return []
    out = []
    for gate in race.gates:
        if gate.finish:
            kind = FINISH if not race.closed else START
        else:
            kind = CHECKPOINT
        if gate.index == race.next_gate and race.phase != "finished":
            state = NEXT
        elif gate.index < race.next_gate:
            state = PASSED
        else:
            state = IDLE
        out.append(Gate(np.asarray(gate.position), np.asarray(gate.tangent),
                        np.asarray(gate.up), float(gate.width), kind, state))  # fmt: skip
    if not race.closed:  # a sprint also shows its start line
        pos, t, u, _, w = race.line.frame(0.0)
        out.append(Gate(pos, t, u, float(w), START, IDLE))
    return out
