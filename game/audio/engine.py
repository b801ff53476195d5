"""The engine's voice: speed and load in; a gliding pitch and each engine layer's volume out.

The layers (gforce.audio.synth) are one engine sound at fixed pitches, all looping without a
pause; only their volumes change. The two layers either side of the voice's pitch share it in
an equal-power crossfade along log pitch, so the sound glides between them with no restart and
no click. Pitch and volume are slewed every frame (a first-order lag with a top rate), so a
sudden change of speed (a reset, a wall) sweeps instead of jumping.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

IDLE_PITCH = 0.85  # standing still, off the throttle
TOP_PITCH = 3.05  # at PITCH_SPEED (full load and boost stay within the top layer)
PITCH_SPEED = 110.0  # m/s: about the top speed on boost
REV_PITCH = 0.4  # added by full throttle while standing (revving at the start line) ...
REV_FADE = 30.0  # ... and gone by this speed (m/s), slower than the pitch rises with speed
LOAD_PITCH = 0.08  # added by full throttle at any speed
PITCH_LAG = 0.1  # s: the pitch's time constant
MAX_OCTAVES_PER_S = 2.5  # fastest glide
VOLUME_LAG = 0.06  # s
IDLE_VOLUME, LOAD_VOLUME, BOOST_VOLUME = 0.45, 0.4, 0.15  # engine loudness parts (sum 1)


def target_pitch(speed: float, load: float, boosting: bool = False) -> float:
    """Pitch (1 = synth.ENGINE_BASE_HZ) for a speed in m/s and a load 0..1: rises with speed
    over the whole range (at any load), a little more on the throttle, and revs when standing."""
    x = min(1.0, abs(speed) / PITCH_SPEED)
    standing = max(0.0, 1.0 - abs(speed) / REV_FADE)
    boost = 0.05 if boosting else 0.0
    rise = (TOP_PITCH - IDLE_PITCH) * x**0.75
    return IDLE_PITCH + rise + load * (LOAD_PITCH + REV_PITCH * standing) + boost


def target_volume(load: float, boosting: bool = False) -> float:
    """Engine loudness 0..1: idling is quieter than pulling, boosting is loudest."""
    boost = BOOST_VOLUME if boosting else 0.0
    return IDLE_VOLUME + LOAD_VOLUME * min(1.0, max(0.0, load)) + boost


def follow(value: float, target: float, dt: float, lag: float) -> float:
    """A first-order lag: `value` moves towards `target` with time constant `lag` seconds,
    the same way at any frame rate."""
    return target + (value - target) * math.exp(-dt / lag) if dt > 0.0 else value


class EngineVoice:
    def __init__(self, pitches: Sequence[float]):
        self.logs = [math.log2(p) for p in pitches]  # the layers' pitches, ascending
        self.log_pitch = math.log2(IDLE_PITCH)
        self.volume = 0.0

    @property
    def pitch(self) -> float:
        return 2.0**self.log_pitch

    def update(self, dt: float, pitch: float, volume: float) -> None:
        """Slew towards this pitch and volume for a frame of dt seconds."""
        lo, hi = self.logs[0], self.logs[-1]
        goal = min(hi, max(lo, math.log2(max(pitch, 1e-6))))
        step = follow(self.log_pitch, goal, dt, PITCH_LAG) - self.log_pitch
        top = MAX_OCTAVES_PER_S * dt
        self.log_pitch += max(-top, min(top, step))
        self.volume = follow(self.volume, volume, dt, VOLUME_LAG)

    def layer_volumes(self) -> list[float]:
        """Each layer's volume now: at most two are not silent, and their powers add up to
        the voice's volume squared."""
        logs, lp = self.logs, self.log_pitch
        out = [0.0] * len(logs)
        i = 0
        while i < len(logs) - 2 and lp > logs[i + 1]:
            i += 1
        u = min(1.0, max(0.0, (lp - logs[i]) / (logs[i + 1] - logs[i])))
        out[i] = self.volume * math.cos(0.5 * math.pi * u)
        out[i + 1] = self.volume * math.sin(0.5 * math.pi * u)
        return out
