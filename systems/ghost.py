"""The ghost: the track's best lap driven again beside the player, and kept when beaten.

At each lap's start a second physics car starts from the ghost's recorded start and takes,
frame by frame, as many fixed steps as the race's car has taken in this lap, with the ghost's
recorded controls, on the race's own world (the physics is deterministic, so it drives the
recorded lap exactly). Its pose goes into the GhostView resource, which the renderer (a
translucent car) and the minimap read. A lap faster than the ghost becomes the new ghost and
is saved (files.user_data_dir()/ghosts/<content hash>.json).
"""

from __future__ import annotations

from dataclasses import dataclass

import esper
import numpy as np

from gforce.ghost import Ghost, GhostError, GhostRun, ghosts_dir, read_ghost, save_ghost
from gforce.physics.car import CarState
from gforce.race import LapCompleted, SprintFinished
from gforce.sim import MAX_STEPS_PER_FRAME
from gforce.state import Mode
from gforce.track.trackfile import content_hash

CATCH_UP_STEPS = 2 * MAX_STEPS_PER_FRAME  # a ghost joins a lap only this near its start


@dataclass
class GhostView:
    """The ghost car this frame: `state` and `previous` (one step earlier, to interpolate
    with Clock.alpha) are None when no ghost is shown. `lap_time` is the ghost's lap."""

    state: CarState | None = None
    previous: CarState | None = None
    lap_time: float | None = None

    @property
    def visible(self) -> bool:
        return self.state is not None

    @property
    def position(self) -> np.ndarray | None:
        return None if self.state is None else self.state.position

    def hide(self) -> None:
        self.state = self.previous = None


class GhostSystem(esper.Processor):
    """Runs after physics (and the race) in Mode.RACE: loads the track's ghost when a race
    starts, keeps its car in step with the player's lap, and keeps a faster lap as the ghost.
    `ghost` is the ghost raced against (None: none yet, or dropped)."""

    def __init__(self, ui, document, race_state, settings, view: GhostView, bus):
        self.ui, self.document, self.race, self.settings = ui, document, race_state, settings
        self.view = view
        self.ghost: Ghost | None = None
        self._sim = None  # the RaceSim the ghost belongs to
        self._hash: str | None = None
        self._where: object = None  # the document's file when the ghost was loaded
        self._run: GhostRun | None = None
        self._lap = -1  # the player's lap (laps completed) the run belongs to
        for kind in (LapCompleted, SprintFinished):
            bus.subscribe(kind, self._lap_done)

    def process(self) -> None:
        sim = self.race.sim
        if self.ui.mode is not Mode.RACE or sim is None:
            self.view.hide()
            return
        if sim is not self._sim:
            self._new_race(sim)
        if self.ui.modal:
            return
        if not self.settings.ghost or self.ghost is None or sim.finished or sim.test_run:
            self._run = None
            self.view.hide()
            return
        self._follow(sim)

    # --- a race starts ---------------------------------------------------------------------------
    def _new_race(self, sim) -> None:
        """Load the ghost of the track being raced; a ghost of the same file's earlier shape
        is dropped, with a message."""
        self._sim, self._run, self._lap = sim, None, -1
        self.view.hide()
        track = self.document.track
        key = content_hash(track)
        where = self.document.path
        had = self.ghost
        if had is not None and had.track_hash == key:
            return  # the same track again (a restart): the ghost in memory is the newest
        self._hash = key
        self.ghost = self._load(key)
        if had is not None and where == self._where and self.ghost is None:
            self.document.status.show("the track changed, so its ghost was dropped: "
                                      "a lap on it now makes a new one", 6.0)  # fmt: skip
        self._where = where
        self.view.lap_time = self.ghost.lap_time if self.ghost else None

    def _load(self, key: str) -> Ghost | None:
        path = ghosts_dir() / f"{key}.json"
        try:
            ghost = read_ghost(path)
        except FileNotFoundError:
            return None
        except GhostError as err:
            self.document.status.show(f"ghost dropped: {err}", 6.0)
            return None
        if ghost.track_hash != key:
            self.document.status.show(f"ghost dropped: {path.name} was driven on another "
                                      "version of this track", 6.0)  # fmt: skip
            return None
        return ghost

    # --- each frame ------------------------------------------------------------------------------
    def _follow(self, sim) -> None:
        lap = len(sim.race.laps)
        target = sim.lap_steps
        run = self._run
        if run is None or lap != self._lap or target < run.index:
            self._lap = lap
            run = self._run = None
            if target > CATCH_UP_STEPS:  # switched on mid-lap: the ghost joins the next lap
                self.view.hide()
                return
            run = self._run = GhostRun(self.ghost, sim.world)
        while run.index < target and not run.done:
            run.step()
        if run.done and run.index < target:
            self.view.hide()  # its lap is over: it waits for the player's next one
            return
        self.view.state, self.view.previous = run.car, run.previous

    # --- a lap ends ------------------------------------------------------------------------------
    def _lap_done(self, _event) -> None:
        sim = self.race.sim
        lap = sim.last_lap if sim is not None else None
        if lap is None or self._hash is None or sim is not self._sim or sim.test_run:
            return
        if self.ghost is not None and self.ghost.lap_time <= lap.time:
            return
        ghost = Ghost.from_lap(lap, self.document.track, self._hash)
        self.ghost = ghost
        self.view.lap_time = ghost.lap_time
        problem = save_ghost(ghost)
        if problem:
            self.document.status.show(problem, 6.0)
