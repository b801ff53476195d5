"""Stepped edits from held keys: a tap is exactly one step; holding repeats after a delay and
then speeds up. The timing is pure: the tool feeds it the frame's dt (never wall time), so a hold
plays out the same in a test as on screen.

`steps_by(t)` is the number of steps a hold of t seconds has made (the first at the press);
a `Hold` remembers how many it has sent, so each frame sends only the new ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gforce.events import ApplyCommand, EndGesture
from gforce.track.model import MAX_WIDTH, MIN_WIDTH

from .commands import SetRoll, SetWidth

ROLL_STEP = 5.0  # degrees per step (angle snapping: 15)
WIDTH_STEP = 0.5  # metres per step
BIG = 3.0  # Ctrl held: steps this many times bigger
REPEAT_DELAY = 0.4  # seconds held before the key repeats
REPEAT_RATE = 8.0  # steps per second when it starts repeating
ACCEL = 1.5  # the rate grows by this many times REPEAT_RATE per second held...
MAX_RATE = 40.0  # ...up to this many steps per second
STEP_KEYS = {"d": ("roll", 1), "a": ("roll", -1), "w": ("width", 1), "s": ("width", -1)}


def steps_by(t: float) -> int:
    """Steps a hold of t seconds has made: 1 at the press, none more until REPEAT_DELAY, then
    at a rate that grows linearly from REPEAT_RATE until MAX_RATE (the integral of the rate,
    so it never runs backwards)."""
    if t < 0.0:
        return 0
    held = t - REPEAT_DELAY
    if held < 0.0:
        return 1
    slope = ACCEL * REPEAT_RATE
    ramp = (MAX_RATE - REPEAT_RATE) / slope  # seconds until the rate tops out
    if held <= ramp:
        made = REPEAT_RATE * held + 0.5 * slope * held * held
    else:
        made = REPEAT_RATE * ramp + 0.5 * slope * ramp * ramp + MAX_RATE * (held - ramp)
    return 1 + int(math.floor(made + 1e-9))


@dataclass
class Hold:
    """One key held down: how long, and how many steps it has sent."""

    gesture: int  # the undo step it merges into
    elapsed: float = 0.0
    sent: int = 0

    def advance(self, dt: float) -> int:
        """Steps due since the last call (the first call, at the press, gives the tap's one)."""
        if self.sent:
            self.elapsed += max(dt, 0.0)
        due = steps_by(self.elapsed) - self.sent
        self.sent += due
        return due


class SteppedKeys:
    """A/D (roll) and W/S (width) of the selected point, one step a tap, repeating while held.
    Each hold is one undo step: its commands share a merge id, and its end closes the step."""

    def __init__(self, new_gesture) -> None:
        self.new_gesture = new_gesture  # () -> a fresh gesture id
        self.holds: dict[str, Hold] = {}

    def press(self, key: str, ctrl: bool, track, i: int | None, snapping) -> list:
        """The key went down: a new hold, and its first step at once (a tap shorter than a
        frame is released before the frame looks at the held keys)."""
        self.holds[key] = Hold(self.new_gesture())
        return self._steps(key, self.holds[key], ctrl, 0.0, track, i, snapping)

    def frame(self, held: set[str], ctrl: bool, dt: float, track, i: int | None, snapping,
              blocked: bool) -> list:  # fmt: skip
        """The repeats due this frame for the keys still held; a released key (or a drag, or
        no selection) ends its hold."""
        out: list = []
        for key, hold in list(self.holds.items()):
            if key not in held or blocked or i is None:
                del self.holds[key]
                out.append(EndGesture())
                continue
            out += self._steps(key, hold, ctrl, dt, track, i, snapping)
        return out

    def _steps(self, key: str, hold: Hold, ctrl: bool, dt: float, track, i, snapping) -> list:
        n = hold.advance(dt)
        if not n or i is None:
            return []
        what, sign = STEP_KEYS[key]
        p = track.points[i]
        merge = (what, hold.gesture, i)
        big = BIG if ctrl else 1.0
        if what == "roll":
            roll = snapping.step_roll(p.roll, sign * n, big, ROLL_STEP)
            return [ApplyCommand(SetRoll(track, i, roll, merge))]
        width = min(max(p.width + sign * n * WIDTH_STEP * big, MIN_WIDTH), MAX_WIDTH)
        if width == p.width:  # at the limit: try past it, so the refusal says why
            width = p.width + sign * WIDTH_STEP * big
        return [ApplyCommand(SetWidth(track, i, width, merge))]
