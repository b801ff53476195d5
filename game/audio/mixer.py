"""Where sounds are played: the only module that imports pygame.mixer.

    AudioBackend      the interface the sound system plays through: one-shots and loop volumes
    MixerBackend      SDL's audio through pygame.mixer (SDL_AUDIODRIVER picks the driver)
    SilentBackend     no device: plays nothing
    RecordingBackend  for tests: keeps every decision (what played, how loud; each loop's volume)

`open_audio()` opens the mixer, or says in one line why there is no sound and plays silently.
Every loop plays from the start, on its own channel, at volume 0; the sound system only sets
loop volumes, so a loop never restarts (no click) and costs nothing to "start".
"""

from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass, field

import numpy as np

from . import synth

ONE_SHOT_CHANNELS = 12  # one-shots at once; the oldest is cut off for a new one


class AudioBackend:
    """Plays sounds by name (gforce.audio.synth.LOOPS and ONE_SHOTS); volumes are 0..1."""

    def play(self, name: str, volume: float) -> None:
        """Start one-shot `name` at this volume."""

    def set_loop(self, name: str, volume: float) -> None:
        """Loop `name` now plays at this volume (0: silent)."""

    def close(self) -> None:
        """Stop everything and release the device."""


class SilentBackend(AudioBackend):
    """No audio device (or none wanted): every call does nothing."""


@dataclass
class RecordingBackend(AudioBackend):
    """What the sound system decided, for tests. Names are checked against the synthesized
    bank's, so a test cannot pass on a sound that does not exist."""

    plays: list[tuple[str, float]] = field(default_factory=list)  # (name, volume), in order
    loops: dict[str, float] = field(default_factory=dict)  # each loop's latest volume
    loop_calls: int = 0
    closed: bool = False

    def play(self, name: str, volume: float) -> None:
        if name not in synth.ONE_SHOTS:
            raise KeyError(f"no one-shot named {name!r}")
        self.plays.append((name, volume))

    def set_loop(self, name: str, volume: float) -> None:
        if name not in synth.LOOPS:
            raise KeyError(f"no loop named {name!r}")
        self.loops[name] = volume
        self.loop_calls += 1

    def close(self) -> None:
        self.closed = True

    def played(self, name: str) -> list[float]:
        """The volumes `name` was played at."""
        return [v for n, v in self.plays if n == name]


class MixerBackend(AudioBackend):
    """pygame.mixer at synth.RATE, 16-bit stereo, a short buffer (about 12 ms)."""

    def __init__(self, rate: int = synth.RATE, buffer: int = 512):
        from pygame import mixer

        self._mixer = mixer
        with _quiet_stderr():  # ALSA prints its own lines when there is no card; we print one
            mixer.init(frequency=rate, size=-16, channels=2, buffer=buffer, allowedchanges=0)
        try:
            freq, _size, channels = mixer.get_init()
            bank = synth.sound_bank(freq)
            loops = [name for name, s in bank.items() if s.loop]
            mixer.set_num_channels(len(loops) + ONE_SHOT_CHANNELS)
            mixer.set_reserved(len(loops))  # one-shots never take a loop's channel
            self._sounds = {name: mixer.Sound(buffer=_pcm16(s.samples, channels))
                            for name, s in bank.items()}  # fmt: skip
            self._loops = {}
            for i, name in enumerate(loops):
                channel = mixer.Channel(i)
                channel.set_volume(0.0)
                channel.play(self._sounds[name], loops=-1)
                channel.set_volume(0.0)
                self._loops[name] = channel
            self._shots = [mixer.Channel(len(loops) + i) for i in range(ONE_SHOT_CHANNELS)]
            self._steal = 0
        except BaseException:
            mixer.quit()
            raise

    def play(self, name: str, volume: float) -> None:
        # A free one-shot channel, else the next in turn (SDL's own "oldest" could be a loop's).
        channel = next((c for c in self._shots if not c.get_busy()), None)
        if channel is None:
            channel = self._shots[self._steal]
            self._steal = (self._steal + 1) % len(self._shots)
        channel.set_volume(volume)  # before it starts: no first buffer at another volume
        channel.play(self._sounds[name])

    def set_loop(self, name: str, volume: float) -> None:
        self._loops[name].set_volume(volume)

    def close(self) -> None:
        if self._mixer.get_init():
            self._mixer.stop()
            self._mixer.quit()


def open_audio(out=None) -> AudioBackend:
    """The mixer on SDL's audio device, or (no device, no driver) the silent backend after one
    line on `out` (stderr) saying why."""
    try:
        return MixerBackend()
    except (ImportError, RuntimeError, OSError) as err:  # pygame.error is a RuntimeError
        reason = " ".join(str(err).split()) or type(err).__name__
        print(f"gforce: no sound ({reason}); playing silently", file=out or sys.stderr)
        return SilentBackend()


def _pcm16(samples: np.ndarray, channels: int) -> bytes:
    """Mono float -1..1 as interleaved signed 16-bit frames of `channels` channels."""
    pcm = np.rint(np.clip(samples, -1.0, 1.0) * 32767.0).astype(np.int16)
    return np.repeat(pcm[:, None], channels, axis=1).tobytes()


@contextlib.contextmanager
def _quiet_stderr():
    """Send the C libraries' writes to stderr (fd 2) to /dev/null for a moment."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 2)
        finally:
            os.close(devnull)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
