"""Sound: what the sound system decides (which sound, how loud, at what pitch), heard through a
recording backend on the headless world; the synthesized sounds themselves; the mixer on SDL's
dummy driver, and silence with one line when there is no device."""

from __future__ import annotations

import io
import math
from types import SimpleNamespace

import esper
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gforce import resources
from gforce.audio import synth
from gforce.audio.engine import MAX_OCTAVES_PER_S, EngineVoice, target_pitch
from gforce.audio.mixer import MixerBackend, RecordingBackend, SilentBackend, open_audio
from gforce.events import EventBus
from gforce.physics.car import Event
from gforce.race import Lap, LapCompleted, RacePhase, SprintFinished
from gforce.state import Clock, Mode, Settings, Ui
from gforce.systems.menu import MenuState, Screen
from gforce.systems.race import RaceState
from gforce.systems.sound import FULL_HIT, MIN_HIT, VOLUMES, SoundSystem
from gforce.systems.ui import Dialog

from .ecs_world import HeadlessGame

DT = 1.0 / 60.0


@pytest.fixture(autouse=True)
def data_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))


class Rig:
    """A sound system on a stand-in race (no track): events in, decisions out."""

    def __init__(self, speed: float = 0.0):
        esper.switch_world("sound-test")
        esper.clear_database()
        self.bus, self.clock, self.settings = EventBus(), Clock(), Settings()
        self.ui = Ui(Mode.RACE)
        self.car = SimpleNamespace(speed=speed, boosting=False, wall_contact=False,
                                   on_track=True, surface="asphalt")  # fmt: skip
        self.race = SimpleNamespace(phase=RacePhase.RACING, best=None)
        self.audio = RecordingBackend()
        self.sound = SoundSystem(self.ui, self.clock, RaceState(sim=SimpleNamespace(
            car=self.car, race=self.race)), self.settings, self.bus, self.audio)  # fmt: skip

    def frame(self, *events, dt: float = DT) -> None:
        self.clock.dt = dt
        self.clock.time += dt
        for ev in events:
            self.bus.send(ev)
        self.sound.process()

    def engine_level(self) -> float:
        return math.sqrt(sum(self.audio.loops.get(n, 0.0) ** 2 for n in synth.ENGINE_LOOPS))


def loudest_layer(audio: RecordingBackend) -> int:
    return max(range(len(synth.ENGINE_LOOPS)), key=lambda i: audio.loops[synth.ENGINE_LOOPS[i]])


# --- in the game ------------------------------------------------------------------------------
def test_the_race_beeps_three_two_one_go_and_the_engine_rises_with_speed():
    game = HeadlessGame(resources.shipped_tracks_dir() / "loop.trk", autopilot=True)
    audio = game.systems["sound"].audio = RecordingBackend()
    samples = []  # (speed, decided pitch, loudest layer)
    for _ in range(int(6.5 / 0.025)):
        game.frame(dt=0.025)
        car = game.res.race.sim.car
        samples.append((abs(car.speed), game.systems["sound"].engine.pitch, loudest_layer(audio)))
    beeps = [name for name, _ in audio.plays if name.startswith("beep")]
    assert beeps == ["beep", "beep", "beep", "beep_go"]
    standing, fast = samples[60], max(samples)  # in the countdown; the fastest moment
    assert standing[0] == 0.0 and fast[0] > 30.0
    assert fast[1] > 1.8 * standing[1] and fast[2] > standing[2]
    for (s0, p0, _), (s1, p1, _) in zip(samples[:-8:8], samples[8::8], strict=False):
        if s1 > s0 + 3.0:  # clearly faster 0.2 s later (the pitch lags a little)
            assert p1 > p0
    assert 0.2 < sum(v * v for v in audio.loops.values() if v) ** 0.5 <= 1.0


def test_steering_into_the_wall_is_heard_from_the_physics_steps():
    game = HeadlessGame(resources.shipped_tracks_dir() / "loop.trk")
    audio = game.systems["sound"].audio = RecordingBackend()
    game.res.input.held.update({"w", "d"})  # full throttle, full right, from the start
    for _ in range(int(8.0 / 0.025)):
        game.frame(dt=0.025)
        if any(name.startswith("hit") for name, _ in audio.plays):
            break
    hits = [v for name, v in audio.plays if name.startswith("hit")]
    assert len(hits) == 1 and 0.0 < hits[0] <= 0.64  # at most master × effects


def test_every_sound_the_system_plays_is_synthesized():
    assert set(synth.sound_bank()) == set(synth.LOOPS) | set(synth.ONE_SHOTS)
    rig = Rig(speed=30.0)  # the recording backend refuses any other name
    rig.car.wall_contact = True
    rig.frame(Event("wall", 2.0), Event("land", 5.0), Event("overheat"))
    assert [n for n, _ in rig.audio.plays] == ["hit_soft", "land", "overheat"]
    assert rig.audio.loops["scrape_loop"] > 0.0


# --- decisions ------------------------------------------------------------------------------
@given(st.floats(MIN_HIT, 60.0), st.floats(MIN_HIT, 60.0))
@settings(max_examples=30, deadline=None)
def test_a_harder_wall_hit_is_louder(a, b):
    soft, hard = sorted((a, b))
    volumes = []
    for impact in (soft, hard):
        rig = Rig(speed=20.0)
        rig.frame(Event("wall", impact))
        [(_, volume)] = rig.audio.plays
        volumes.append(volume)
    assert volumes[0] <= volumes[1]
    if soft < FULL_HIT and hard - soft > 0.1:  # below full volume, harder is strictly louder
        assert volumes[0] < volumes[1]


def test_hits_crunch_from_hard_impacts_and_a_graze_is_only_a_scrape():
    rig = Rig(speed=20.0)
    rig.frame(Event("wall", 0.5))  # grazing: the scrape loop's job
    rig.frame(Event("wall", 3.0))
    rig.frame(dt=0.5)
    rig.frame(Event("wall", 15.0))
    assert [n for n, _ in rig.audio.plays] == ["hit_soft", "hit_hard"]


def test_one_crash_heard_over_several_steps_plays_once():
    rig = Rig(speed=20.0)
    rig.frame(Event("wall", 10.0), Event("wall", 9.0), Event("wall", 4.0))
    assert len(rig.audio.plays) == 1


def test_mute_silences_everything_and_the_volumes_scale_what_plays():
    rig = Rig(speed=40.0)
    rig.car.boosting = True
    rig.frame(Event("wall", 10.0))
    loud = rig.audio.played("hit_hard")[0]
    assert rig.engine_level() > 0.0 and rig.audio.loops["boost_loop"] > 0.0
    rig.settings.muted = True
    before = len(rig.audio.plays)
    for _ in range(5):
        rig.frame(Event("wall", 30.0), Event("land", 9.0), LapCompleted(50.0, 1, 3))
    assert len(rig.audio.plays) == before
    assert set(rig.audio.loops.values()) == {0.0}
    rig.settings.muted = False
    rig.settings.effects_volume /= 2.0
    rig.frame(dt=0.5)
    rig.frame(Event("wall", 10.0))
    assert rig.audio.played("hit_hard")[-1] == pytest.approx(loud / 2.0)


def test_a_best_lap_plays_the_best_chime_and_a_slower_one_the_lap_chime():
    rig = Rig()
    rig.race.best = Lap(61.25, [])  # the records already hold this lap as the best
    rig.frame(LapCompleted(61.25, 2, 3, diff_previous=-0.5, diff_best=0.0))
    rig.frame(LapCompleted(64.0, 3, 3, diff_previous=2.75, diff_best=2.75))
    rig.frame(SprintFinished(61.25, 1, 3))
    assert [n for n, _ in rig.audio.plays] == ["best_lap", "lap", "best_lap"]


def test_the_engine_fades_out_when_paused_and_back_in_when_resumed():
    rig = Rig(speed=25.0)
    for _ in range(30):
        rig.frame()
    running = rig.engine_level()
    rig.ui.paused = True
    levels = []
    for _ in range(30):
        rig.frame()
        levels.append(rig.engine_level())
    assert levels[0] > 0.0 and levels[-1] == 0.0  # a fade, not a cut
    rig.ui.paused = False
    for _ in range(30):
        rig.frame()
    assert rig.engine_level() == pytest.approx(running, rel=0.05)


def test_boost_whooshes_once_when_it_starts():
    rig = Rig(speed=30.0)
    rig.frame()
    rig.car.boosting = True
    for _ in range(10):
        rig.frame()
    assert rig.audio.played("boost") == [pytest.approx(0.7 * 0.64)]


def test_menus_click_when_the_highlight_moves_and_confirm_when_they_close():
    rig = Rig()
    rig.frame()
    dialog = Dialog("Paused", [("Resume", None), ("Quit", None)])
    rig.ui.dialog = dialog
    rig.frame()
    dialog.selected = 1
    rig.frame()
    rig.frame()
    rig.ui.dialog = None
    rig.frame()
    assert [n for n, _ in rig.audio.plays] == ["click", "click", "confirm"]


def test_the_menu_screens_click_and_a_volume_change_is_heard_at_its_new_level():
    rig = Rig()
    menu = rig.sound.menu = MenuState()
    rig.frame()
    menu.screen = Screen.MAIN
    rig.frame()
    menu.selected = 2
    rig.frame()
    menu.screen, menu.selected = Screen.SETTINGS, 0
    rig.frame()
    rig.settings.effects_volume = 0.4
    rig.frame()
    rig.frame()
    assert [n for n, _ in rig.audio.plays] == ["confirm", "click", "confirm", "click"]
    assert rig.audio.plays[-1][1] == pytest.approx(VOLUMES["click"] * 0.8 * 0.4)


# --- the engine's voice: smooth, whatever the car does -----------------------------------------
@given(st.lists(st.tuples(st.floats(0.0, 120.0), st.floats(0.0, 1.0), st.booleans()),
                min_size=1, max_size=40))  # fmt: skip
@settings(max_examples=40, deadline=None)
def test_the_engine_glides_between_neighbouring_layers_at_constant_power(targets):
    voice = EngineVoice(synth.ENGINE_PITCHES)
    for speed, load, boosting in targets:
        before = voice.log_pitch
        voice.update(DT, target_pitch(speed, load, boosting), 0.7)
        assert abs(voice.log_pitch - before) <= MAX_OCTAVES_PER_S * DT + 1e-12
        volumes = voice.layer_volumes()
        loud = [i for i, v in enumerate(volumes) if v > 1e-12]
        assert len(loud) <= 2 and (len(loud) < 2 or loud[1] == loud[0] + 1)
        assert sum(v * v for v in volumes) == pytest.approx(voice.volume**2)


def test_target_pitch_rises_with_speed_and_stays_within_the_layers():
    speeds = np.linspace(0.0, 110.0, 200)
    for load, boosting in ((0.0, False), (0.5, False), (1.0, False), (1.0, True)):
        pitches = [target_pitch(s, load, boosting) for s in speeds]
        assert all(b > a for a, b in zip(pitches, pitches[1:], strict=False))
        assert synth.ENGINE_PITCHES[0] <= pitches[0] and pitches[-1] <= synth.ENGINE_PITCHES[-1]
    assert target_pitch(0.0, 1.0) > target_pitch(0.0, 0.0)  # revving on the start line


# --- the sounds -------------------------------------------------------------------------------
def test_sounds_are_in_range_loops_repeat_seamlessly_and_one_shots_start_and_end_silent():
    for name, sound in synth.sound_bank().items():
        x = sound.samples
        assert x.dtype == np.float32 and np.abs(x).max() <= 1.0 and np.abs(x).max() > 0.1, name
        steps = np.abs(np.diff(x))
        if sound.loop:  # the jump from the last sample to the first is an ordinary step
            assert abs(float(x[0] - x[-1])) <= np.percentile(steps, 99.9), name
        else:
            assert x[0] == 0.0 and x[-1] == 0.0, name


def test_each_engine_layer_sounds_at_its_pitch():
    rate = synth.RATE
    bank = synth.sound_bank(rate)
    for name, pitch in zip(synth.ENGINE_LOOPS, synth.ENGINE_PITCHES, strict=True):
        spectrum = np.abs(np.fft.rfft(bank[name].samples))
        fundamental = synth.ENGINE_BASE_HZ * pitch
        band = slice(int(fundamental * 0.8), int(fundamental * 1.2) + 1)  # 1 Hz per bin
        peak = band.start + int(np.argmax(spectrum[band]))
        assert peak == pytest.approx(fundamental, abs=1.0), name


# --- the backends -----------------------------------------------------------------------------
def test_the_mixer_plays_on_sdls_dummy_driver(monkeypatch):
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    audio = MixerBackend()
    try:
        audio.set_loop("engine2", 0.5)
        for _ in range(20):  # more than its channels: the oldest one-shots give way
            audio.play("click", 0.3)
        assert all(channel.get_busy() for channel in audio._loops.values())  # loops never stop
        assert audio._loops["engine2"].get_volume() == pytest.approx(0.5, abs=0.01)
    finally:
        audio.close()


def test_no_audio_device_means_silence_and_one_line(monkeypatch):
    import pygame

    pygame.mixer.quit()
    monkeypatch.setenv("SDL_AUDIODRIVER", "no-such-driver")
    out = io.StringIO()
    audio = open_audio(out)
    assert isinstance(audio, SilentBackend)
    lines = out.getvalue().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gforce: no sound") and "silently" in lines[0]
