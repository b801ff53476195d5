"""Input without a window: pygame events (built in memory, as SDL would deliver them) become the
intents and held state the game reads; gamepads merge, steer with a dead zone and drive menus.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path

os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import pygame  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import gforce.components  # noqa: E402
import gforce.editor  # noqa: E402
import gforce.systems  # noqa: E402
from gforce.intents import (  # noqa: E402
    FocusLost,
    InputState,
    Key,
    PadState,
    PointerDown,
    PointerMove,
    PointerUp,
    Quit,
    Resize,
    Wheel,
)
from gforce.systems.input import InputSystem  # noqa: E402
from gforce.window.events import EventTranslator  # noqa: E402
from gforce.window.gamepad import AXES, BUTTONS, STEER_DEAD_ZONE, Pads, dead_zone  # noqa: E402

SIZE = (800, 600)


def ev(kind: int, **attrs) -> pygame.event.Event:
    return pygame.event.Event(kind, **attrs)


def key_down(code: int, mod: int = 0, text: str = "") -> pygame.event.Event:
    return ev(pygame.KEYDOWN, key=code, mod=mod, unicode=text, scancode=0)


def key_up(code: int, mod: int = 0) -> pygame.event.Event:
    return ev(pygame.KEYUP, key=code, mod=mod, unicode="", scancode=0)


def axis(axis_id: int, value: int, pad: int = 0) -> pygame.event.Event:
    return ev(pygame.CONTROLLERAXISMOTION, instance_id=pad, axis=axis_id, value=value)


def button(button_id: int, down: bool = True, pad: int = 0) -> pygame.event.Event:
    kind = pygame.CONTROLLERBUTTONDOWN if down else pygame.CONTROLLERBUTTONUP
    return ev(kind, instance_id=pad, button=button_id)


@pytest.fixture(scope="module")
def translator():
    pygame.display.init()  # key names need SDL's video subsystem (no window is opened)
    t = EventTranslator()
    yield t
    t.close()


@pytest.fixture
def fresh(translator):
    """The module's translator with no pad state left from another test."""
    translator.pads.devices.clear()
    return translator


# --- keyboard and mouse -----------------------------------------------------------------------
def test_keys_are_held_between_down_and_up_and_only_downs_are_intents(fresh):
    state = InputState()
    out = fresh.translate([key_down(pygame.K_w), key_down(pygame.K_LSHIFT, pygame.KMOD_LSHIFT)],
                          state, SIZE)  # fmt: skip
    assert out == [Key("w"), Key("left shift", shift=True)]
    assert state.held == {"w", "left shift"} and state.shift and not state.ctrl
    out = fresh.translate([key_up(pygame.K_LSHIFT), key_up(pygame.K_w)], state, SIZE)
    assert out == [] and state.held == set() and not state.shift


def test_a_key_carries_its_modifiers_and_typed_character(fresh):
    state = InputState()
    out = fresh.translate([key_down(pygame.K_s, pygame.KMOD_LCTRL, "s"),
                           key_down(pygame.K_a, pygame.KMOD_LSHIFT, "A")], state, SIZE)  # fmt: skip
    assert out == [Key("s", ctrl=True, text="s"), Key("a", shift=True, text="A")]


def test_pointer_events_keep_their_order_and_the_pointer_position(fresh):
    state = InputState()
    events = [ev(pygame.MOUSEMOTION, pos=(10, 20), rel=(3, 4), buttons=(0, 0, 0), touch=False),
              ev(pygame.MOUSEBUTTONDOWN, pos=(11, 21), button=1, touch=False),
              ev(pygame.MOUSEBUTTONDOWN, pos=(11, 21), button=4, touch=False),  # a wheel click
              ev(pygame.MOUSEBUTTONUP, pos=(12, 22), button=1, touch=False),
              ev(pygame.MOUSEWHEEL, x=0, y=-1, precise_x=0.0, precise_y=-1.5, flipped=False)]
    out = fresh.translate(events, state, SIZE)
    assert out == [PointerMove((10, 20), (3, 4), (0, 0, 0)), PointerDown(1, (11, 21)),
                   PointerUp(1, (12, 22)), Wheel(-1.5)]  # fmt: skip
    assert state.mouse == (12, 22)


def test_quit_and_resize_become_intents(fresh):
    out = fresh.translate([ev(pygame.VIDEORESIZE, size=(1, 1), w=1, h=1), ev(pygame.QUIT)],
                          InputState(), SIZE)  # fmt: skip
    assert out == [Resize(SIZE), Quit()]  # the window's real size, not the event's


def test_losing_focus_releases_keys_modifiers_and_the_pad(fresh):
    state = InputState()
    ctrl = pygame.KMOD_LCTRL
    fresh.translate([key_down(pygame.K_LCTRL, ctrl), key_down(pygame.K_d, ctrl),
                     axis(pygame.CONTROLLER_AXIS_TRIGGERRIGHT, 32767)], state, SIZE)  # fmt: skip
    assert state.held and state.ctrl and state.pad.throttle == 1.0
    out = fresh.translate([ev(pygame.WINDOWFOCUSLOST)], state, SIZE)
    assert out == [FocusLost()]
    assert state.held == set() and not state.ctrl and state.pad.throttle == 0.0


def test_the_input_system_refills_the_frame_intents_each_frame(fresh):
    class Backend:  # what the system needs of a window: poll(state)
        def __init__(self):
            self.frames = [[key_down(pygame.K_r)], []]

        def poll(self, state):
            return fresh.translate(self.frames.pop(0), state, SIZE)

    state, frame_intents = InputState(), [Quit()]  # last frame's intent must not survive
    system = InputSystem(Backend(), state, frame_intents)
    system.process()
    assert frame_intents == [Key("r")] and state.held == {"r"}
    system.process()
    assert frame_intents == [] and state.held == {"r"}


# --- gamepads ---------------------------------------------------------------------------------
def test_every_sdl_controller_button_and_axis_has_a_name(translator):
    assert set(translator._buttons.values()) == set(BUTTONS)
    assert set(translator._axes.values()) == set(AXES)


@given(st.floats(-1.0, 1.0))
def test_dead_zone_is_zero_inside_and_keeps_the_full_range(value):
    out = dead_zone(value, STEER_DEAD_ZONE)
    assert -1.0 <= out <= 1.0
    if abs(value) <= STEER_DEAD_ZONE:
        assert out == 0.0
    else:
        assert (out > 0) == (value > 0)
    assert dead_zone(1.0, STEER_DEAD_ZONE) == 1.0 and dead_zone(-1.0, STEER_DEAD_ZONE) == -1.0


@given(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_a_stick_pushed_further_never_steers_less(a, b):
    lo, hi = sorted((abs(a), abs(b)))
    assert dead_zone(lo, STEER_DEAD_ZONE) <= dead_zone(hi, STEER_DEAD_ZONE)


def test_standard_layout_drives_the_car(fresh):
    state = InputState()
    fresh.translate([axis(pygame.CONTROLLER_AXIS_LEFTX, -32768),
                     axis(pygame.CONTROLLER_AXIS_TRIGGERRIGHT, 16384),
                     axis(pygame.CONTROLLER_AXIS_TRIGGERLEFT, 32767),
                     button(pygame.CONTROLLER_BUTTON_RIGHTSHOULDER)], state, SIZE)  # fmt: skip
    pad = state.pad
    assert pad.connected and pad.steer == -1.0 and pad.brake == 1.0 and pad.boost
    assert 0.4 < pad.throttle < 0.6
    fresh.translate([axis(pygame.CONTROLLER_AXIS_LEFTX, 2000),  # resting drift
                     axis(pygame.CONTROLLER_AXIS_TRIGGERRIGHT, 0),
                     button(pygame.CONTROLLER_BUTTON_RIGHTSHOULDER, down=False),
                     button(pygame.CONTROLLER_BUTTON_X)], state, SIZE)  # fmt: skip
    assert pad.steer == 0.0 and pad.throttle == 0.0 and not pad.boost  # X does nothing
    fresh.translate([button(pygame.CONTROLLER_BUTTON_A),
                     button(pygame.CONTROLLER_BUTTON_DPAD_RIGHT)], state, SIZE)  # fmt: skip
    assert pad.boost and pad.steer == 1.0 and pad.throttle == 0.0  # A boosts; d-pad steers


def test_pad_buttons_send_the_keys_a_keyboard_would(fresh):
    state = InputState()
    presses = [button(b) for b in (pygame.CONTROLLER_BUTTON_DPAD_UP,
                                   pygame.CONTROLLER_BUTTON_DPAD_DOWN,
                                   pygame.CONTROLLER_BUTTON_Y, pygame.CONTROLLER_BUTTON_START,
                                   pygame.CONTROLLER_BUTTON_A, pygame.CONTROLLER_BUTTON_B)]
    out = fresh.translate(presses, state, SIZE)  # A and B only drive
    assert out == [Key("up"), Key("down"), Key("r", action="reset"), Key("escape")]
    assert state.held == set()  # a pad never holds keyboard keys
    state.menu_open = True
    out = fresh.translate([button(pygame.CONTROLLER_BUTTON_A, down=False),
                           button(pygame.CONTROLLER_BUTTON_A),
                           button(pygame.CONTROLLER_BUTTON_B)], state, SIZE)  # fmt: skip
    assert out == [Key("return"), Key("escape")]  # in a menu: confirm and back


def test_two_pads_merge_and_the_strongest_input_wins():
    pads, state = Pads(), PadState()
    pads.add(1, "left hand")
    pads.add(2, "right hand")
    pads.axis(1, "leftx", -0.3)
    pads.axis(2, "leftx", 0.9)
    pads.axis(1, "righttrigger", 0.8)
    pads.write(state)
    assert state.steer == pytest.approx(dead_zone(0.9, STEER_DEAD_ZONE)) and state.throttle > 0.7
    pads.remove(2)
    pads.write(state)
    assert state.steer == pytest.approx(dead_zone(-0.3, STEER_DEAD_ZONE)) and state.connected
    pads.remove(1)
    pads.write(state)
    assert state == PadState()  # nothing connected: nothing pressed


def test_raw_joystick_events_of_an_unknown_device_are_ignored(fresh):
    """A mapped pad sends each input twice (controller and joystick events): only the
    controller events count, or the pad would steer twice as hard or send keys twice."""
    state = InputState()
    out = fresh.translate([ev(pygame.JOYAXISMOTION, instance_id=5, joy=0, axis=0, value=-1.0),
                           ev(pygame.JOYBUTTONDOWN, instance_id=5, joy=0, button=3)],
                          state, SIZE)  # fmt: skip
    assert out == [] and state.pad == PadState()


# --- the architecture -------------------------------------------------------------------------
@pytest.mark.parametrize("package", [gforce.systems, gforce.editor, gforce.components])
def test_no_system_editor_or_component_module_knows_pygame(package):
    offenders = []
    for path in Path(package.__path__[0]).glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []  # fmt: skip
            if any(n == "pygame" or n.startswith("pygame.") for n in names):
                offenders.append(path.name)
    assert offenders == []
