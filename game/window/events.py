"""pygame events become input intents here, and only here: no other module of the game knows
pygame's event types, key codes or controller constants.

`EventTranslator.translate(events, state, size)` returns the intents in the order the events
happened and keeps the InputState up to date: held keys from KEYDOWN/KEYUP (so injected events
act like a real keyboard), modifiers, the pointer, and the gamepads.

Gamepads go through SDL's GameController API, which gives every known pad the standard layout
(gamepad.py says what each control does). Pads plugged in after launch are picked up from
CONTROLLERDEVICEADDED / JOYDEVICEADDED; a device SDL has no mapping for is read through the raw
joystick API with the usual Xbox-style numbering.
"""

from __future__ import annotations

import pygame

from gforce.intents import (
    FocusLost,
    InputState,
    Intent,
    Key,
    PadConnected,
    PadDisconnected,
    PointerDown,
    PointerMove,
    PointerUp,
    Quit,
    Resize,
    Wheel,
)

from .gamepad import Pads

try:
    from pygame._sdl2 import controller as sdl_controller
except ImportError:  # a pygame without SDL2 bindings: raw joysticks only
    sdl_controller = None

POINTER_BUTTONS = (1, 2, 3)  # left, middle, right; 4-7 are wheel clicks on some systems
AXIS_FULL = 32767.0  # SDL controller axes are int16
# An unmapped device: the numbering most pads use (Linux xpad, XInput)
RAW_BUTTONS = {0: "a", 1: "b", 2: "x", 3: "y", 4: "leftshoulder", 5: "rightshoulder",
               6: "back", 7: "start"}  # fmt: skip
RAW_STEER_AXIS = 0
RAW_TRIGGER_AXES = {4: "lefttrigger", 5: "righttrigger"}  # only on devices with 6+ axes
HAT_BUTTONS = (((0, -1), "dpleft"), ((0, 1), "dpright"), ((1, 1), "dpup"), ((1, -1), "dpdown"))


def _controller_buttons() -> dict[int, str]:
    return {getattr(pygame, f"CONTROLLER_BUTTON_{name}"): key for name, key in (
        ("A", "a"), ("B", "b"), ("X", "x"), ("Y", "y"), ("BACK", "back"), ("GUIDE", "guide"),
        ("START", "start"), ("LEFTSTICK", "leftstick"), ("RIGHTSTICK", "rightstick"),
        ("LEFTSHOULDER", "leftshoulder"), ("RIGHTSHOULDER", "rightshoulder"),
        ("DPAD_UP", "dpup"), ("DPAD_DOWN", "dpdown"), ("DPAD_LEFT", "dpleft"),
        ("DPAD_RIGHT", "dpright"))}  # fmt: skip


def _controller_axes() -> dict[int, str]:
    return {getattr(pygame, f"CONTROLLER_AXIS_{name}"): key for name, key in (
        ("LEFTX", "leftx"), ("LEFTY", "lefty"), ("RIGHTX", "rightx"), ("RIGHTY", "righty"),
        ("TRIGGERLEFT", "lefttrigger"), ("TRIGGERRIGHT", "righttrigger"))}  # fmt: skip


class RawJoystick:
    """A joystick SDL has no controller mapping for, kept open so that it sends events."""

    def __init__(self, joystick):
        self.joystick = joystick
        self.name = joystick.get_name()
        n = joystick.get_numaxes()
        # A trigger's resting value depends on the driver (-1 on xpad, 0 elsewhere): take the
        # value at opening as released, so a trigger at rest never reads as half pressed.
        self.trigger_rest = {axis: min(0.0, max(-1.0, joystick.get_axis(axis)))
                             for axis in RAW_TRIGGER_AXES if n >= 6}  # fmt: skip

    def axis(self, axis: int, value: float) -> tuple[str, float] | None:
        if axis == RAW_STEER_AXIS:
            return "leftx", value
        if axis in self.trigger_rest:
            rest = self.trigger_rest[axis]
            return RAW_TRIGGER_AXES[axis], max(0.0, (value - rest) / (1.0 - rest))
        return None


class EventTranslator:
    """pygame events → intents and InputState. One per window; close() releases the pads."""

    def __init__(self):
        self.pads = Pads()
        self._controllers: dict[int, object] = {}  # instance id → pygame Controller
        self._joysticks: dict[int, RawJoystick] = {}  # instance id → unmapped device
        self._buttons = _controller_buttons()
        self._axes = _controller_axes()
        self._announce: list[Intent] = []  # pads found at start, reported by the first poll
        self._start_pads()

    # --- devices ----------------------------------------------------------------------------
    def _start_pads(self) -> None:
        """Start SDL's joystick and controller subsystems and open the pads already there
        (SDL announces pads only once: a second window in the same process sees no events)."""
        try:
            pygame.joystick.init()
            if sdl_controller is not None:
                sdl_controller.init()
            count = pygame.joystick.get_count()
        except pygame.error:  # no joystick support on this system: keyboard and mouse only
            return
        for index in range(count):
            name = self._open(index)
            if name is not None:
                self._announce.append(PadConnected(name))

    def _is_controller(self, index: int) -> bool:
        return sdl_controller is not None and sdl_controller.is_controller(index)

    def _open(self, index: int) -> str | None:
        """Open device `index`; returns its name when it is a pad not seen before."""
        try:
            if self._is_controller(index):
                pad = sdl_controller.Controller(index)
                device, name = pad.as_joystick().get_instance_id(), pad.name
                if device in self._controllers:
                    return None
                self._controllers[device] = pad
            else:
                joystick = pygame.joystick.Joystick(index)
                device = joystick.get_instance_id()
                if device in self._joysticks or device in self._controllers:
                    return None
                raw = RawJoystick(joystick)
                self._joysticks[device], name = raw, raw.name
        except pygame.error:  # unplugged again before we got to it
            return None
        return name if self.pads.add(device, name) else None

    def _close(self, device: int) -> str | None:
        self._controllers.pop(device, None)
        self._joysticks.pop(device, None)
        pad = self.pads.remove(device)
        return pad.name if pad else None

    def rumble(self, strength: float, ms: int) -> bool:
        """Shake every pad that can, `strength` 0..1 for `ms` milliseconds: the heavy motor at
        full strength, the light one at half (a thud rather than a buzz). True when one did."""
        strength = min(max(float(strength), 0.0), 1.0)
        if strength <= 0.0 or ms <= 0:
            return False
        shook = False
        devices = [*self._controllers.values(), *(r.joystick for r in self._joysticks.values())]
        for device in devices:
            try:
                shook |= bool(device.rumble(strength, strength * 0.5, int(ms)))
            except (pygame.error, AttributeError):  # unplugged meanwhile, or an older pygame
                continue
        return shook

    def close(self) -> None:
        for pad in self._controllers.values():
            pad.quit()
        for raw in self._joysticks.values():
            raw.joystick.quit()
        self._controllers.clear()
        self._joysticks.clear()
        self.pads.devices.clear()

    # --- events -----------------------------------------------------------------------------
    def translate(self, events, state: InputState, size: tuple[int, int]) -> list[Intent]:
        out: list[Intent] = self._announce
        pads_moved = bool(out)
        self._announce = []
        for ev in events:
            t = ev.type
            if t == pygame.QUIT:
                out.append(Quit())
            elif t == pygame.KEYDOWN:
                name = pygame.key.name(ev.key).lower()
                self._modifiers(ev.mod, state)
                state.held.add(name)
                out.append(Key(name, state.ctrl, state.shift, getattr(ev, "unicode", "")))
            elif t == pygame.KEYUP:
                state.held.discard(pygame.key.name(ev.key).lower())
                self._modifiers(ev.mod, state)
            elif t == pygame.MOUSEBUTTONDOWN and ev.button in POINTER_BUTTONS:
                state.mouse = ev.pos
                out.append(PointerDown(ev.button, ev.pos, state.shift, state.ctrl))
            elif t == pygame.MOUSEBUTTONUP and ev.button in POINTER_BUTTONS:
                state.mouse = ev.pos
                out.append(PointerUp(ev.button, ev.pos))
            elif t == pygame.MOUSEMOTION:
                state.mouse = ev.pos
                out.append(PointerMove(ev.pos, ev.rel, tuple(ev.buttons), state.shift))
            elif t == pygame.MOUSEWHEEL:
                out.append(Wheel(float(getattr(ev, "precise_y", 0.0) or ev.y)))
            elif t in (pygame.VIDEORESIZE, pygame.WINDOWSIZECHANGED):
                out.append(Resize(size))
            elif t == pygame.WINDOWFOCUSLOST:
                state.held.clear()  # keys released while away would otherwise stick
                state.ctrl = state.shift = False
                self.pads.release_all()
                pads_moved = True
                out.append(FocusLost())
            else:
                pads_moved |= self._pad_event(ev, state, out)
        if pads_moved:
            self.pads.write(state.pad)
        return out

    def _modifiers(self, mod: int, state: InputState) -> None:
        state.ctrl = bool(mod & pygame.KMOD_CTRL)
        state.shift = bool(mod & pygame.KMOD_SHIFT)

    def _pad_event(self, ev, state: InputState, out: list[Intent]) -> bool:
        """Handle a controller or joystick event; True when the pads' state may have changed."""
        t = ev.type
        if t in (pygame.CONTROLLERDEVICEADDED, pygame.JOYDEVICEADDED):
            name = self._open(ev.device_index)
            if name is not None:
                out.append(PadConnected(name))
            return name is not None
        if t in (pygame.CONTROLLERDEVICEREMOVED, pygame.JOYDEVICEREMOVED):
            name = self._close(ev.instance_id)
            if name is not None:
                out.append(PadDisconnected(name))
            return name is not None
        if t == pygame.CONTROLLERAXISMOTION:
            axis = self._axes.get(ev.axis)
            if axis is not None:
                self.pads.axis(ev.instance_id, axis, ev.value / AXIS_FULL)
            return axis is not None
        if t in (pygame.CONTROLLERBUTTONDOWN, pygame.CONTROLLERBUTTONUP):
            button = self._buttons.get(ev.button)
            if button is not None:
                down = t == pygame.CONTROLLERBUTTONDOWN
                out += self.pads.button(ev.instance_id, button, down, state.menu_open)
            return button is not None
        raw = self._joysticks.get(getattr(ev, "instance_id", None))
        if raw is None:  # not a joystick event, or a mapped pad's raw twin (already handled)
            return False
        device = ev.instance_id
        if t == pygame.JOYAXISMOTION:
            mapped = raw.axis(ev.axis, ev.value)
            if mapped is not None:
                self.pads.axis(device, *mapped)
            return mapped is not None
        if t in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
            button = RAW_BUTTONS.get(ev.button)
            if button is not None:
                down = t == pygame.JOYBUTTONDOWN
                out += self.pads.button(device, button, down, state.menu_open)
            return button is not None
        if t == pygame.JOYHATMOTION and ev.hat == 0:
            for (i, sign), button in HAT_BUTTONS:
                down = ev.value[i] == sign
                if down != (button in self.pads.devices[device].buttons):
                    out += self.pads.button(device, button, down, state.menu_open)
            return True
        return False
