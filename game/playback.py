"""Playing a replay: its run re-simulated step by step with RaceSim, with keyframes of the
whole simulation every KEYFRAME_STEPS steps so that seeking anywhere re-simulates less than
that many steps. A seek lands on exactly the state playing straight through had there.
"""

from __future__ import annotations

import copy

from gforce.physics.world import World
from gforce.race import RaceEvent
from gforce.replay import Replay
from gforce.sim import DT, RaceSim
from gforce.track.build import TrackGeometry

KEYFRAME_STEPS = 240  # 2 s of driving: a seek re-simulates at most this many steps


class Playback:
    """A replay on a track geometry. `position` is the number of steps played (0: the race
    start, `steps`: the end); `sim` is the race as it was there."""

    def __init__(self, replay: Replay, geom: TrackGeometry, world: World | None = None,
                 keyframe_steps: int = KEYFRAME_STEPS):  # fmt: skip
        self.replay = replay
        self.sim = RaceSim(geom, laps=replay.laps, countdown=replay.countdown,
                           autopilot=replay.autopilot, boost=replay.boost, store=None,
                           world=world)  # fmt: skip
        self.keyframe_steps = keyframe_steps
        self.position = 0
        self._keyframes = {0: self._snapshot()}

    @property
    def steps(self) -> int:
        return self.replay.steps

    @property
    def time(self) -> float:
        return self.position * DT

    @property
    def at_end(self) -> bool:
        return self.position >= self.steps

    def advance(self, n: int = 1) -> list[RaceEvent]:
        """Play up to n more steps (never past the end); the race events they announced."""
        events: list[RaceEvent] = []
        for _ in range(min(n, self.steps - self.position)):
            events += self.sim.step(self.replay.controls(self.position))
            self.position += 1
            if self.position % self.keyframe_steps == 0 and self.position not in self._keyframes:
                self._keyframes[self.position] = self._snapshot()
        return events

    def seek(self, step: int) -> None:
        """Go to `step` (clamped to the replay): from the nearest keyframe at or before it, or
        from here when that is closer."""
        while not self.seek_toward(step, self.steps + 1):
            pass

    def seek_toward(self, step: int, max_steps: int) -> bool:
        """Like seek, but simulate at most `max_steps` steps now; True once at `step`. A seek
        far past what was played so far takes many frames this way instead of freezing one."""
        step = max(0, min(int(step), self.steps))
        k = step - step % self.keyframe_steps
        while k not in self._keyframes:  # not played that far yet: the last one before it
            k -= self.keyframe_steps
        if not k <= self.position <= step:
            self._restore(k)
            self.position = k
        self.advance(min(step - self.position, max_steps))
        return self.position == step

    def seek_time(self, seconds: float) -> None:
        self.seek(round(seconds / DT))

    # --- keyframes: the whole simulation but what never changes while it runs -----------------
    def _shared(self) -> dict:
        sim = self.sim
        fixed = (sim.geom, sim.world, sim.params, sim.store, getattr(sim, "_pilot", None),
                 sim.race.line, sim.race.gates)  # fmt: skip
        return {id(o): o for o in fixed if o is not None}

    def _snapshot(self) -> dict:
        return copy.deepcopy(self.sim.__dict__, self._shared())

    def _restore(self, step: int) -> None:
        self.sim.__dict__.update(copy.deepcopy(self._keyframes[step], self._shared()))
