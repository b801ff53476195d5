"""The time trial in the game: starts the race (gforce.sim.RaceSim, the same simulation
`gforce drive` steps) when the race mode is entered, keeps the physics world's collision index
in step with the TrackChunk entities, follows the race's events (banners, checkpoint gate
states, stats) and says what the HUD shows."""

from __future__ import annotations

from dataclasses import dataclass

import esper

from gforce.components.car import Car
from gforce.components.race import Checkpoint
from gforce.components.track import TrackChunk
from gforce.events import TrackChanged
from gforce.gfx.hud import format_diff, format_time
from gforce.gfx.scene import GateKind, GateState, Split
from gforce.physics.world import World
from gforce.race import (
    CarReset,
    CheckpointPassed,
    Go,
    LapCompleted,
    RacePhase,
    RecordsNotSaved,
    RecordStore,
    SprintFinished,
)
from gforce.sim import RaceSim
from gforce.state import Mode
from gforce.track.model import TrackError

BANNER_SECONDS = 3.0
WRONG_WAY_SPEED = 5.0  # m/s backwards along the road: slower is manoeuvring, not a wrong way
WRONG_WAY_SECONDS = 1.0  # for this long before the warning shows
RACE_EVENTS = (Go, CheckpointPassed, LapCompleted, SprintFinished, CarReset, RecordsNotSaved)


@dataclass
class Banner:
    text: str
    subtext: str
    until: float  # game time


@dataclass
class RaceState:
    """The race resource: the simulation (None: no race), the banner shown, and the physics
    world, kept between races and refreshed from the chunk entities after edits."""

    sim: RaceSim | None = None
    banner: Banner | None = None
    world: World | None = None
    world_stale: bool = True
    wrong_way_for: float = 0.0  # seconds the car has been driven backwards along the road
    medals: list[tuple[str, float]] | None = None  # (label, time): author, gold, silver, bronze
    medal: str | None = None  # the medal the last lap (or the sprint) earned
    test_from: float | None = None  # a test run from this arc length ("race from here")


def entity_chunks() -> list:
    """The TrackChunk entities' chunks in driving order: what physics collides with."""
    found = [tc.data for _, tc in esper.get_component(TrackChunk)]
    found.sort(key=lambda c: (c.segment, c.tri_start))
    return found


def physics_world(state: RaceState, geom) -> World:
    """The physics world of `geom`, kept in the race state: its collision index is built from
    the TrackChunk entities, again only when the track changed since (TrackChanged)."""
    if state.world is None or state.world.geom is not geom:
        state.world = World(geom, chunks=entity_chunks() or None)
    elif state.world_stale:
        state.world.rebuild(entity_chunks() or None)
    state.world_stale = False
    return state.world


class RaceSystem(esper.Processor):
    def __init__(self, ui, clock, view, document, race_state, stats, settings, bus):
        self.ui, self.clock, self.view, self.document = ui, clock, view, document
        self.state, self.stats, self.settings = race_state, stats, settings
        self._start_pending = False
        ui.on_enter(Mode.RACE, self.request_start)
        bus.subscribe(TrackChanged, self._track_changed)
        for kind in RACE_EVENTS:
            bus.subscribe(kind, self._on_race_event)

    def _track_changed(self, _event: TrackChanged) -> None:
        self.state.world_stale = True

    # --- lifecycle ----------------------------------------------------------------------------
    def world(self) -> World:
        return physics_world(self.state, self.document.geometry)

    def request_start(self) -> None:
        """Entering the race: it starts in this frame's race step, after the regeneration
        system has brought the chunk entities up to date with the track."""
        self._start_pending = True

    def start(self) -> None:
        """(Re)start the race from the start line with a 3-2-1 countdown."""
        self._start_pending = False
        doc, state = self.document, self.state
        test_from = state.test_from or 0.0  # a test run keeps no records
        store = None if test_from > 0.0 else RecordStore(doc.track)
        try:
            sim = RaceSim(doc.geometry, laps=None, autopilot=self.settings.autopilot,
                          boost=True, store=store, world=self.world(),
                          start_s=test_from)  # fmt: skip
        except TrackError as err:
            doc.status.show(f"cannot race this track: {err}", 8.0)
            state.sim = None
            return
        state.sim, state.banner = sim, None
        for ent, _ in list(esper.get_component(Car)):
            esper.delete_entity(ent, immediate=True)
        esper.create_entity(Car(sim.car, sim.previous))
        self._make_checkpoints(sim)
        self.view.chase.reset(sim.car.forward, sim.car.up)

    @staticmethod
    def _make_checkpoints(sim: RaceSim) -> None:
        for ent, _ in list(esper.get_component(Checkpoint)):
            esper.delete_entity(ent, immediate=True)
        race = sim.race
        for gate in race.gates:
            kind = GateKind.CHECKPOINT
            if gate.finish:
                kind = GateKind.START if race.closed else GateKind.FINISH
            esper.create_entity(Checkpoint(gate.index, gate.s, gate.position, gate.tangent,
                                           gate.up, gate.width, kind))  # fmt: skip
        if not race.closed:  # a sprint also shows its start line
            pos, t, u, _, w = race.line.frame(0.0)
            esper.create_entity(Checkpoint(-1, 0.0, pos, t, u, float(w), GateKind.START))

    # --- each frame and each event ------------------------------------------------------------
    def process(self) -> None:
        if self.ui.mode is not Mode.RACE:
            return
        if self._start_pending:
            self.start()
        sim = self.state.sim
        if sim is None:
            return
        race = sim.race
        mark_gates(race)
        if not self.ui.modal:
            self.state.wrong_way_for = wrong_way_time(self.state.wrong_way_for, sim,
                                                      self.clock.dt)  # fmt: skip

    def _on_race_event(self, ev) -> None:
        stats, now = self.stats, self.clock.time
        stats.events.append(_stat(ev))
        race = self.state.sim.race if self.state.sim is not None else None
        if isinstance(ev, (LapCompleted, SprintFinished)) and race is not None and race.laps:
            stats.laps.append({"time": ev.time, "splits": list(race.laps[-1].splits)})
        if isinstance(ev, RecordsNotSaved):  # said once a race: the race goes on regardless
            self.document.status.show(ev.message, 8.0)
            return
        sub = _diffs(ev)
        if isinstance(ev, Go):
            self.state.banner = Banner("GO!", "", now + 1.0)
        elif isinstance(ev, CheckpointPassed):
            self.state.banner = Banner(f"CP {ev.gate + 1}  {format_time(ev.time)}", sub,
                                       now + BANNER_SECONDS)  # fmt: skip
        elif isinstance(ev, LapCompleted):
            best = race is not None and race.best is not None and \
                abs(race.best.time - ev.time) < 1e-9  # fmt: skip
            title = f"LAP {ev.lap}  {format_time(ev.time)}" + ("  BEST!" if best else "")
            self.state.banner = Banner(title, sub, now + BANNER_SECONDS)
        elif isinstance(ev, SprintFinished):
            self.state.banner = Banner(f"FINISH  {format_time(ev.time)}",
                                       sub or "Tab: edit · Esc: menu", now + 1e9)  # fmt: skip


def mark_gates(race) -> None:
    """Each Checkpoint entity's state from the race's progress: passed, next or idle."""
    for _, cp in esper.get_component(Checkpoint):
        if cp.order < 0:
            continue  # a sprint's start line is never the one to drive through
        if cp.order == race.next_gate and not race.finished:
            cp.state = GateState.NEXT
        elif cp.order < race.next_gate or race.finished:
            cp.state = GateState.PASSED
        else:
            cp.state = GateState.IDLE


def _stat(ev) -> dict:
    """A race event as --stats writes it: its kind, and its time rounded to 0.1 ms."""
    doc = ev.as_dict()
    if isinstance(doc.get("time"), float):
        doc["time"] = round(doc["time"], 4)
    return doc


def _diffs(ev) -> str:
    diffs = []
    if getattr(ev, "diff_previous", None) is not None:
        diffs.append(f"{format_diff(ev.diff_previous)} to the last lap")
    if getattr(ev, "diff_best", None) is not None:
        diffs.append(f"{format_diff(ev.diff_best)} to the best")
    return "   ".join(diffs)


def wrong_way_time(so_far: float, sim: RaceSim, dt: float) -> float:
    """How long the car has been going backwards along the centre line, faster than
    WRONG_WAY_SPEED: 0 once it goes forward, slows down, or the race is not running; held while
    it flies (a crest does not restart the count)."""
    car, race = sim.car, sim.race
    if not race.running:
        return 0.0
    if not car.on_track:
        return so_far
    tangent = race.line.frame(car.s)[1]
    backwards = -float(car.velocity @ tangent)
    return so_far + dt if backwards > WRONG_WAY_SPEED else 0.0


def race_hud(state: RaceState, car: Car, hud, now: float) -> None:
    """Fill the race part of the HUD: speed and engine, timers, splits, the banner."""
    st = car.state
    hud.speed = abs(st.speed) * 3.6
    hud.engine_temp = st.engine_temp
    hud.boosting = st.boosting
    hud.overheated = st.overheated
    if state.sim is None:
        return
    race = state.sim.race
    counting = race.phase is RacePhase.COUNTDOWN
    hud.wrong_way = state.wrong_way_for >= WRONG_WAY_SECONDS
    hud.lap = race.lap_number if race.closed else None
    hud.lap_time = 0.0 if counting else race.lap_time
    hud.best_lap = race.best.time if race.best else None
    hud.last_lap = race.laps[-1].time if race.laps else None
    if counting:
        hud.countdown = race.countdown_number
        hud.medals = state.medals  # the times to beat, shown at the start
    hud.medal = state.medal
    best, previous = race.best, (race.laps[-1] if race.laps else None)

    def diff(lap, i, t):
        return t - lap.splits[i] if lap is not None and i < len(lap.splits) else None

    hud.splits = [Split(f"CP {i + 1}", t, diff(best, i, t), diff(previous, i, t))
                  for i, t in enumerate(race.splits)]  # fmt: skip
    banner = state.banner
    if banner is not None and now < banner.until:
        hud.message, hud.submessage = banner.text, banner.subtext or None
