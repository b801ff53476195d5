"""Medals in the game: the author time is asked for when a track is raced or saved, the medal
times are shown while the race counts down, and each finished lap (or sprint) says the medal
it earned. The times themselves come from gforce.medals (computed in the background)."""

from __future__ import annotations

import esper

from gforce import medals
from gforce.race import LapCompleted, SprintFinished
from gforce.state import Mode
from gforce.track.trackfile import content_hash


class MedalSystem(esper.Processor):
    """Writes RaceState.medals ((label, time) rows: author, gold, silver, bronze; None while
    the author time is unknown) and RaceState.medal (the medal of the last lap or sprint)."""

    def __init__(self, ui, document, race_state, bus):
        self.ui, self.document, self.race = ui, document, race_state
        self._sim = None
        self._hash: str | None = None
        self._was_dirty = document.dirty
        for kind in (LapCompleted, SprintFinished):
            bus.subscribe(kind, self._lap_done)

    def process(self) -> None:
        doc, state = self.document, self.race
        dirty = doc.dirty
        if self._was_dirty and not dirty and doc.path is not None:  # just saved
            medals.ensure_author_time(doc.track)
        self._was_dirty = dirty
        if self.ui.mode is not Mode.RACE or state.sim is None:
            return
        if state.sim is not self._sim:  # a race starts: its medals, once the time is known
            self._sim = state.sim
            self._hash = content_hash(doc.track)
            state.medals = state.medal = None
            medals.ensure_author_time(doc.track)
        if state.sim.test_run:  # a run from the middle of the track earns no medal
            return
        if state.medals is None:
            author = self._author()
            if author is not None:
                times = medals.medal_times_for(author)
                state.medals = [("AUTHOR", author)] + [(m.label, t) for m, t in times.items()]

    def _author(self) -> float | None:
        return medals.author_time_of(self._hash) if self._hash else None

    def _lap_done(self, event) -> None:
        if self.race.sim is not self._sim or self._sim.test_run:
            return
        medal = medals.medal_for_time(self._author(), event.time)
        self.race.medal = medal.label if medal is not None else None
