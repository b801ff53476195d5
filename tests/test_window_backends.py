"""The window backends on this machine, headless: a real GL context that draws and reads back,
the windowed backend's vsync and full screen on SDL's offscreen driver, real window events, and
gamepads plugged in and out through SDL's own virtual devices (no hardware needed).
"""

from __future__ import annotations

import ctypes
import os
import re
import sys
import warnings

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
# SDL ignores pads while no window has the keyboard, and an offscreen window never gets it.
os.environ["SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS"] = "1"

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from gforce.intents import InputState, Key, PadConnected, PadDisconnected, PadState  # noqa: E402
from gforce.window import WindowBackend, open_window  # noqa: E402
from gforce.window.offscreen import OffscreenBackend  # noqa: E402
from gforce.window.windowed import WindowedBackend  # noqa: E402

SIZE = (320, 200)


@pytest.fixture
def window():
    win = open_window(SIZE, offscreen=True, samples=0, title="test")
    yield win
    win.close()


def clear(rgb, box=None) -> None:
    """Clear the whole frame, or only box = (x, y, w, h) in GL's bottom-up pixels."""
    from OpenGL import GL

    if box:
        GL.glEnable(GL.GL_SCISSOR_TEST)
        GL.glScissor(*box)
    GL.glClearColor(*rgb, 1.0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT)
    GL.glDisable(GL.GL_SCISSOR_TEST)


# --- the context --------------------------------------------------------------------------------
def test_offscreen_window_has_a_core_context_that_draws_and_reads_back(window, tmp_path):
    assert isinstance(window, OffscreenBackend) and isinstance(window, WindowBackend)
    assert window.size == SIZE and window.title == "test" and window.renderer_name
    major, minor = (int(v) for v in re.match(r"(\d+)\.(\d+)", window.gl_version).groups())
    assert (major, minor) >= (3, 3)
    clear((0.0, 0.0, 1.0))
    clear((1.0, 0.0, 0.0), box=(0, SIZE[1] // 2, SIZE[0], SIZE[1] // 2))  # GL's top half
    px = window.read_pixels()
    assert px.shape == (SIZE[1], SIZE[0], 3) and px.dtype == np.uint8
    assert tuple(px[0, 0]) == (255, 0, 0) and tuple(px[-1, -1]) == (0, 0, 255)  # top row first
    shot = window.save_screenshot(tmp_path / "deep" / "shot.png")
    saved = pygame.surfarray.array3d(pygame.image.load(str(shot))).transpose(1, 0, 2)
    assert np.array_equal(saved, px)
    window.swap()
    window.swap()  # pacing waits on the previous frame's fence: it must not hang or fail


def test_a_software_renderer_gets_no_msaa_by_default():
    win = open_window(SIZE, offscreen=True)  # samples=None: the backend decides
    try:
        if win.software:
            assert win.samples == 0  # 4x MSAA costs about a second frame on the CPU
        else:
            assert win.samples in (4, 2, 0)
    finally:
        win.close()


def test_msaa_falls_back_to_fewer_samples_then_none(monkeypatch):
    from gforce.window import context

    for failures, expected in ((0, 4), (1, 2), (2, 0)):
        asked = []
        monkeypatch.setattr(context, "_attributes", asked.append)

        def open_mode(failures=failures, asked=asked):
            if len(asked) <= failures:
                raise pygame.error("no such visual")

        assert context._open_with_samples(open_mode, 4) == expected
        assert asked == [4, 2, 0][: failures + 1]

    def no_gl():
        raise pygame.error("no GL")

    with pytest.raises(pygame.error, match="no GL"):  # the driver's own words are reported
        context._open_with_samples(no_gl, 4)


def test_a_gpu_gets_msaa_by_reopening_and_software_keeps_its_first_context(monkeypatch):
    from gforce.window import context

    opened = []
    monkeypatch.setattr(context, "_open_with_samples", lambda open_mode, n: opened.append(n) or n)
    for software, samples, expected in ((True, None, [0]), (False, None, [0, 4]),
                                        (False, 2, [2]), (True, 2, [2])):  # fmt: skip
        opened.clear()
        monkeypatch.setattr(context, "_describe", lambda n, sw=software: context.ContextInfo(
            "renderer", "4.5", sw, n))  # fmt: skip
        info = context.open_context(lambda: None, samples)
        assert opened == expected and info.samples == expected[-1]


def test_windowed_backend_asks_for_vsync_quietly_and_toggles_full_screen():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the offscreen driver has no vsync: no warning either
        win = open_window(SIZE, offscreen=False, samples=0)
    try:
        assert isinstance(win, WindowedBackend) and win.vsync and not win.fullscreen
        win.toggle_fullscreen()
        assert win.fullscreen
        win.toggle_fullscreen()
        assert not win.fullscreen and win.size == SIZE
    finally:
        win.close()


# --- events ---------------------------------------------------------------------------------
def post(kind: int, **attrs) -> None:
    pygame.event.post(pygame.event.Event(kind, **attrs))


def test_poll_drains_real_window_events_into_intents_and_state(window):
    state = InputState()
    window.poll(state)  # whatever the window said while opening
    post(pygame.KEYDOWN, key=pygame.K_TAB, mod=0, unicode="\t", scancode=0)
    post(pygame.KEYDOWN, key=pygame.K_a, mod=0, unicode="a", scancode=0)
    post(pygame.KEYUP, key=pygame.K_TAB, mod=0, unicode="", scancode=0)
    assert window.poll(state) == [Key("tab", text="\t"), Key("a", text="a")]
    assert state.held == {"a"}
    assert window.poll(state) == []  # drained


# --- gamepads through SDL's virtual devices ---------------------------------------------------
class VirtualPads:
    """SDL's virtual joysticks (SDL_JoystickAttachVirtual), through the SDL library pygame
    itself loaded: SDL treats them like hardware, plug and unplug events included."""

    CONTROLLER, UNKNOWN = 1, 0  # SDL_JoystickType
    HAT_UP = 1

    def __init__(self):
        maps = open("/proc/self/maps", encoding="utf-8").read()  # noqa: SIM115
        found = re.search(r"(/\S*libSDL2-2\.0\S*\.so\S*|/\S*libSDL2-2-\S*\.so\S*)", maps)
        if not found:
            pytest.skip("the SDL library pygame uses was not found")
        self.sdl = sdl = ctypes.CDLL(found.group(1))
        sdl.SDL_JoystickOpen.restype = ctypes.c_void_p
        for name, kind in (("Axis", ctypes.c_int16), ("Button", ctypes.c_uint8),
                           ("Hat", ctypes.c_uint8)):  # fmt: skip
            fn = getattr(sdl, f"SDL_JoystickSetVirtual{name}")
            fn.argtypes = [ctypes.c_void_p, ctypes.c_int, kind]
        sdl.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
        self.open: list[tuple[int, int]] = []

    def attach(self, kind: int, axes: int, buttons: int, hats: int = 0) -> int:
        index = self.sdl.SDL_JoystickAttachVirtual(kind, axes, buttons, hats)
        assert index >= 0
        handle = self.sdl.SDL_JoystickOpen(index)
        self.open.append((index, handle))
        return handle

    def detach_all(self) -> None:
        for index, handle in reversed(self.open):
            self.sdl.SDL_JoystickClose(handle)
            self.sdl.SDL_JoystickDetachVirtual(index)
        self.open.clear()


@pytest.fixture
def pads():
    if not sys.platform.startswith("linux"):
        pytest.skip("finds SDL through /proc")
    pygame.joystick.init()
    virtual = VirtualPads()
    yield virtual
    virtual.detach_all()


def poll_until(window, state, condition, polls: int = 20) -> list:
    """Poll until `condition(state)` holds (SDL reports a device on its next update)."""
    out = []
    for _ in range(polls):
        out += window.poll(state)
        if condition(state):
            break
    return out


def test_a_pad_plugged_in_after_launch_drives_and_unplugged_stops(window, pads):
    state = InputState()
    window.poll(state)
    js = pads.attach(VirtualPads.CONTROLLER, axes=6, buttons=15)
    out = poll_until(window, state, lambda s: s.pad.connected)
    assert [type(i) for i in out] == [PadConnected] and state.pad.connected
    pads.sdl.SDL_JoystickSetVirtualAxis(js, 0, -32768)  # left stick full left
    pads.sdl.SDL_JoystickSetVirtualAxis(js, 5, 32767)  # right trigger
    pads.sdl.SDL_JoystickSetVirtualButton(js, 9 + 1, 1)  # right shoulder (standard order)
    poll_until(window, state, lambda s: s.pad.throttle == 1.0 and s.pad.boost)
    assert state.pad == PadState(connected=True, steer=-1.0, throttle=1.0, brake=0.0, boost=True)
    pads.sdl.SDL_JoystickSetVirtualButton(js, 3, 1)  # Y: back to the last checkpoint
    assert poll_until(window, state, lambda s: False, polls=3) == [Key("r", action="reset")]
    pads.detach_all()
    out = poll_until(window, state, lambda s: not s.pad.connected)
    assert [type(i) for i in out] == [PadDisconnected] and state.pad == PadState()


def test_a_device_sdl_has_no_mapping_for_is_read_as_a_raw_joystick(window, pads):
    state = InputState()
    window.poll(state)
    js = pads.attach(VirtualPads.UNKNOWN, axes=6, buttons=8, hats=1)
    assert not pygame._sdl2.controller.is_controller(pygame.joystick.get_count() - 1)
    poll_until(window, state, lambda s: s.pad.connected)
    pads.sdl.SDL_JoystickSetVirtualAxis(js, 0, 32767)
    pads.sdl.SDL_JoystickSetVirtualAxis(js, 5, 32767)  # trigger from its resting value
    pads.sdl.SDL_JoystickSetVirtualButton(js, 0, 1)  # A boosts
    pads.sdl.SDL_JoystickSetVirtualHat(js, 0, VirtualPads.HAT_UP)
    out = poll_until(window, state, lambda s: s.pad.boost and s.pad.throttle > 0.99)
    assert Key("up") in out
    assert state.pad.steer == pytest.approx(1.0, abs=1e-3) and state.pad.throttle > 0.99


def test_a_pad_already_plugged_in_is_found_by_a_new_window(pads):
    pads.attach(VirtualPads.CONTROLLER, axes=6, buttons=15)
    win = open_window(SIZE, offscreen=True, samples=0)  # e.g. the editor test relaunching
    try:
        state = InputState()
        out = poll_until(win, state, lambda s: s.pad.connected, polls=3)
        assert state.pad.connected and [type(i) for i in out] == [PadConnected]
    finally:
        win.close()
