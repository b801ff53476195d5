"""Every sound of the game, synthesized with numpy at start-up: nothing to license or ship.

A sound is mono float32 in -1..1 at the mixer's rate. Loops (the engine's layers, the boost's
rush, the wall scrape) are built in the frequency domain with every component a whole number
of cycles long, so their last sample runs into their first without a click. One-shots start
and end on short ramps, for the same reason.

The engine is one timbre rendered at several fixed pitches (ENGINE_PITCHES); the sound system
glides between neighbouring layers (gforce.audio.engine), so its pitch moves continuously
while every layer loops on without a restart.

The tyres have one loop per road surface (TYRE_LOOPS): asphalt's low road roar, concrete's
brighter hum with the knock of slab joints, dirt's gravel crunch, ice's faint hiss and
crackle, and the electric buzz of a boost pad.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

RATE = 44100  # Hz, what the mixer is asked for
LOOP_SECONDS = 1.0  # loops repeat once a second: long enough not to be heard repeating
ENGINE_BASE_HZ = 56.0  # the firing frequency at pitch 1
ENGINE_LOWEST, ENGINE_HIGHEST, ENGINE_LAYERS = 0.8, 3.2, 9
# Each layer's pitch (relative to ENGINE_BASE_HZ), rounded so its half frequency (the engine's
# uneven firing) is a whole number of hertz: then every harmonic fits the loop exactly.
ENGINE_PITCHES: tuple[float, ...] = tuple(
    2.0 * round(ENGINE_BASE_HZ * ENGINE_LOWEST * (ENGINE_HIGHEST / ENGINE_LOWEST)
                ** (i / (ENGINE_LAYERS - 1)) / 2.0) / ENGINE_BASE_HZ
    for i in range(ENGINE_LAYERS)
)  # fmt: skip
ENGINE_LOOPS = tuple(f"engine{i}" for i in range(ENGINE_LAYERS))
SURFACE_NAMES = ("asphalt", "concrete", "dirt", "ice", "boost")  # gforce.track.model.SURFACES
TYRE_LOOPS = {name: f"tyres_{name}" for name in SURFACE_NAMES}
LOOPS = (*ENGINE_LOOPS, "boost_loop", "scrape_loop", *TYRE_LOOPS.values())
ONE_SHOTS = ("beep", "beep_go", "checkpoint", "lap", "best_lap", "hit_soft", "hit_hard", "land",
             "boost", "reset", "overheat", "click", "confirm")  # fmt: skip
RAMP_SECONDS = 0.004  # fade in and out of every one-shot


@dataclass(frozen=True)
class Sound:
    samples: np.ndarray  # float32, mono, -1..1
    loop: bool = False


@functools.cache
def sound_bank(rate: int = RATE) -> dict[str, Sound]:
    """Every sound, by name (LOOPS and ONE_SHOTS), at `rate` samples per second. Made once per
    process (a new game in the same process reuses it); the arrays are read-only."""
    rng = np.random.default_rng(9)  # the same sounds on every start
    hiss = _level(_noise_loop(rate, 150.0, 2500.0, -1.0, rng), 0.03)  # shared by the layers
    bank = {name: Sound(engine_layer(rate, p, hiss, rng), loop=True)
            for name, p in zip(ENGINE_LOOPS, ENGINE_PITCHES, strict=True)}  # fmt: skip
    bank["boost_loop"] = Sound(_level(_noise_loop(rate, 350.0, 5000.0, -0.6, rng), 0.16), True)
    grit = 0.55 + 0.45 * _level(_noise_loop(rate, 6.0, 40.0, 0.0, rng), 1.0)  # rough contact
    scrape = _noise_loop(rate, 1200.0, 7000.0, -0.3, rng) * grit
    bank["scrape_loop"] = Sound(_level(scrape, 0.16), loop=True)
    for name, samples in tyre_loops(rate, rng).items():
        bank[TYRE_LOOPS[name]] = Sound(samples, loop=True)
    shots = {
        "beep": _tones(rate, 0.16, [(0.0, 784.0, 1.0)], decay=0.06),
        "beep_go": _tones(rate, 0.55, [(0.0, 1568.0, 1.0)], decay=0.25),
        "checkpoint": _tones(rate, 0.7, [(0.0, 1318.5, 0.8), (0.07, 1760.0, 1.0)], decay=0.22),
        "lap": _tones(rate, 1.0, [(0.0, 1046.5, 0.8), (0.09, 1318.5, 0.9), (0.18, 1568.0, 1.0)],
                      decay=0.3),  # fmt: skip
        "best_lap": _tones(rate, 1.5, [(0.0, 1046.5, 0.7), (0.08, 1318.5, 0.8),
                                       (0.16, 1568.0, 0.9), (0.24, 2093.0, 1.0),
                                       (0.24, 3136.0, 0.35)], decay=0.45),  # fmt: skip
        "hit_soft": _hit(rate, 0.22, hard=False, rng=rng),
        "hit_hard": _hit(rate, 0.4, hard=True, rng=rng),
        "land": _land(rate, rng),
        "boost": _sweep(rate, 0.75, (300.0, 1200.0), (1500.0, 7000.0), 0.15, rng),
        "reset": _sweep(rate, 0.45, (2000.0, 6000.0), (200.0, 800.0), 0.03, rng),
        "overheat": _alarm(rate),
        "click": _tones(rate, 0.035, [(0.0, 2400.0, 1.0)], decay=0.008, partials=(1.0,)),
        "confirm": _tones(rate, 0.12, [(0.0, 1200.0, 1.0), (0.045, 1800.0, 1.0)], decay=0.02,
                          partials=(1.0,)),  # fmt: skip
    }
    for name, samples in shots.items():
        bank[name] = Sound(_ramped(samples, rate))
    for sound in bank.values():
        sound.samples.flags.writeable = False
    return bank


# --- loops --------------------------------------------------------------------------------------
def engine_layer(rate: int, pitch: float, hiss: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:  # fmt: skip
    """One loop of the engine at `pitch`: harmonics of the firing frequency shaped by an
    intake resonance, the half orders of uneven firing, and `hiss` (one loop of mechanical
    noise)."""
    n = int(rate * LOOP_SECONDS)
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    half = ENGINE_BASE_HZ * pitch / 2.0  # whole hertz by construction of ENGINE_PITCHES
    orders = np.arange(1, int(4000.0 / half) + 1)  # in half orders, up to 4 kHz
    freqs = orders * half
    amps = (orders / 2.0) ** -0.9 * (1.0 + 1.6 * np.exp(-(((freqs - 650.0) / 380.0) ** 2)))
    amps[orders % 2 == 1] *= 0.35  # the half orders: the lope of uneven firing
    bins = np.rint(freqs * LOOP_SECONDS).astype(int)
    spectrum[bins] = amps * np.exp(2j * math.pi * rng.random(len(bins)))
    signal = np.fft.irfft(spectrum, n)
    signal = _level(signal, 0.25) + hiss
    return _level(signal, 0.25)


def _noise_loop(rate: int, lo: float, hi: float, tilt: float,
                rng: np.random.Generator) -> np.ndarray:  # fmt: skip
    """One loop of noise between lo and hi Hz, its level falling as frequency**tilt."""
    n = int(rate * LOOP_SECONDS)
    freqs = np.fft.rfftfreq(n, 1.0 / rate)
    band = (freqs >= lo) & (freqs <= hi)
    spectrum = np.zeros(len(freqs), dtype=complex)
    count = int(band.sum())
    spectrum[band] = (rng.standard_normal(count) + 1j * rng.standard_normal(count)) \
        * freqs[band] ** tilt  # fmt: skip
    return np.fft.irfft(spectrum, n)


def tyre_loops(rate: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """One loop of rolling noise per surface name: what the tyres sound like on it."""
    n = int(rate * LOOP_SECONDS)
    t = np.arange(n) / rate
    roar = _noise_loop(rate, 60.0, 1400.0, -0.9, rng)
    # Concrete: a brighter hum, and a slab joint knocking under the wheels 4 times a loop.
    knock = np.exp(-np.mod(t, 0.25) / 0.018)
    concrete = _level(_noise_loop(rate, 120.0, 3000.0, -0.6, rng), 1.0) * (0.75 + 0.9 * knock)
    # Dirt: a low rumble and gravel, its grit tumbling 20 to 90 times a second.
    grit = np.maximum(0.0, _level(_noise_loop(rate, 20.0, 90.0, 0.0, rng), 1.0))
    gravel = _level(_noise_loop(rate, 500.0, 7000.0, -0.4, rng), 1.0) * (0.3 + grit)
    dirt = _level(_noise_loop(rate, 40.0, 400.0, -0.8, rng), 1.0) + 0.8 * _level(gravel, 1.0)
    # Ice: hardly any contact noise, a thin hiss with a sparse crackle.
    crackle = _level(_band_noise(n, rate, 3000.0, 9000.0, rng), 1.0) \
        * (rng.random(n) < 0.0015)  # fmt: skip
    ice = _level(_noise_loop(rate, 2500.0, 9000.0, -0.3, rng), 1.0) + 2.5 * crackle
    # Boost pad: a mains-like electric buzz (whole-hertz harmonics, so it loops) and shimmer.
    buzz = sum(np.sin(2.0 * math.pi * 120.0 * k * t) / k for k in range(1, 12))
    boost = _level(buzz, 1.0) + 0.4 * _level(_noise_loop(rate, 4000.0, 10000.0, 0.0, rng), 1.0)
    return {"asphalt": _level(roar, 0.12), "concrete": _level(concrete, 0.11),
            "dirt": _level(dirt, 0.14), "ice": _level(ice, 0.05),
            "boost": _level(boost, 0.1)}  # fmt: skip


# --- one-shots ----------------------------------------------------------------------------------
def _tones(rate: int, seconds: float, notes: list[tuple[float, float, float]], decay: float,
           partials: tuple[float, ...] = (1.0, 2.0, 3.0, 4.2)) -> np.ndarray:  # fmt: skip
    """Bell-like notes (start s, Hz, level), each partial decaying faster than the one below."""
    n = int(rate * seconds)
    out = np.zeros(n)
    for start, hz, level in notes:
        i0 = int(start * rate)
        i1 = min(n, i0 + int(decay * 9.0 * rate))  # on to a ten-thousandth of its level
        local = np.arange(i1 - i0, dtype=np.float32) / np.float32(rate)
        fade = np.exp(-local / np.float32(decay))
        env = np.float32(level) * fade
        for ratio in partials:  # partial k decays as fade**(k + 1) and is 2**-k as loud
            out[i0:i1] += env * np.sin(np.float32(2.0 * math.pi * hz * ratio) * local)
            env *= fade * np.float32(0.5)
    return _level(out, 0.6, peak=True)


def _hit(rate: int, seconds: float, hard: bool, rng: np.random.Generator) -> np.ndarray:
    """A thud of low noise and body; a hard hit adds crunch and the ring of bent metal."""
    t = np.arange(int(rate * seconds)) / rate
    out = _band_noise(len(t), rate, 40.0, 900.0, rng) * np.exp(-t / 0.05)
    out = _level(out, 1.0) + 0.8 * np.sin(2.0 * math.pi * 85.0 * t) * np.exp(-t / 0.07)
    if hard:
        crunch = _band_noise(len(t), rate, 900.0, 6000.0, rng) * np.exp(-t / 0.03)
        ring = sum(np.sin(2.0 * math.pi * hz * t) * np.exp(-t / d) * a
                   for hz, d, a in ((523.0, 0.15, 0.4), (1370.0, 0.1, 0.3), (2210.0, 0.07, 0.2)))
        out = out + 0.7 * _level(crunch, 1.0) + ring  # fmt: skip
    return _level(out, 0.9, peak=True)


def _land(rate: int, rng: np.random.Generator) -> np.ndarray:
    """Tyres and springs taking the car's weight: a falling low thump."""
    t = np.arange(int(rate * 0.3)) / rate
    hz = 45.0 + 65.0 * np.exp(-t / 0.05)  # 110 Hz falling to 45
    body = np.sin(2.0 * math.pi * np.cumsum(hz) / rate) * np.exp(-t / 0.09)
    thump = _level(_band_noise(len(t), rate, 50.0, 600.0, rng), 1.0) * np.exp(-t / 0.04)
    return _level(body + 0.5 * thump, 0.9, peak=True)


def _alarm(rate: int) -> np.ndarray:
    """The overheat warning: four pulses alternating between two tones."""
    t = np.arange(int(rate * 0.56)) / rate
    pulse = np.floor(t / 0.14).astype(int)
    hz = np.where(pulse % 2 == 0, 880.0, 660.0)
    phase = 2.0 * math.pi * np.cumsum(hz) / rate
    square = np.tanh(3.0 * np.sin(phase))  # a soft square: urgent, not harsh
    local = t - pulse * 0.14
    gate = np.clip(local / 0.005, 0.0, 1.0) * np.clip((0.12 - local) / 0.005, 0.0, 1.0)
    return _level(square * gate, 0.6, peak=True)


def _sweep(rate: int, seconds: float, band0: tuple[float, float], band1: tuple[float, float],
           rise: float, rng: np.random.Generator) -> np.ndarray:  # fmt: skip
    """A whoosh: noise whose band glides from band0 to band1 (Hz), rising in `rise` seconds
    and dying away. Made frame by frame in the frequency domain and overlap-added."""
    size, hop = 1024, 256
    n = int(rate * seconds)
    starts = np.arange(0, n, hop)
    x = (starts / n)[:, None]  # 0..1 along the sound, per frame
    lo = band0[0] * (band1[0] / band0[0]) ** x
    hi = band0[1] * (band1[1] / band0[1]) ** x
    freqs = np.fft.rfftfreq(size, 1.0 / rate)[None, :]
    mask = 1.0 / (1.0 + (lo / np.maximum(freqs, 1.0)) ** 4) / (1.0 + (freqs / hi) ** 4)
    shape = (len(starts), freqs.shape[1])
    spectra = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)) * mask
    frames = np.fft.irfft(spectra, size, axis=1) * np.hanning(size)
    out = np.zeros(n + size)
    np.add.at(out, starts[:, None] + np.arange(size), frames)
    t = np.arange(n) / rate
    env = np.minimum(1.0, t / rise) * np.exp(-np.maximum(0.0, t - rise) / (0.3 * seconds))
    return _level(out[:n] * env, 0.8, peak=True)


# --- helpers ------------------------------------------------------------------------------------
def _band_noise(n: int, rate: int, lo: float, hi: float, rng: np.random.Generator) -> np.ndarray:
    freqs = np.fft.rfftfreq(n, 1.0 / rate)
    spectrum = (rng.standard_normal(len(freqs)) + 1j * rng.standard_normal(len(freqs)))
    return np.fft.irfft(spectrum * ((freqs >= lo) & (freqs <= hi)), n)


def _level(x: np.ndarray, level: float, peak: bool = False) -> np.ndarray:
    """x scaled to this RMS (or this peak), clipped to -1..1, as float32."""
    size = float(np.abs(x).max()) if peak else float(np.sqrt(np.mean(x * x)))
    scaled = x * (level / size) if size > 0.0 else x
    return np.clip(scaled, -1.0, 1.0).astype(np.float32)


def _ramped(x: np.ndarray, rate: int) -> np.ndarray:
    """Fade the first and last few milliseconds, so a one-shot never starts or ends on a step."""
    ramp = min(len(x) // 2, max(1, int(rate * RAMP_SECONDS)))
    x = x.copy()
    edge = np.linspace(0.0, 1.0, ramp, dtype=np.float32)
    x[:ramp] *= edge
    x[-ramp:] *= edge[::-1]
    return x
