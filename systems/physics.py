"""Race controls (keyboard, gamepad or autopilot) and the physics fixed-step loop.

Physics advances in fixed 1/120 s steps taken from an accumulator of real time ("Fix Your
Timestep!"); the renderer interpolates between the last two states with ctx.alpha. The same
inputs give the same steps, bit for bit.
"""

from __future__ import annotations

import esper

from gforce.components.car import Car
from gforce.intents import Key
from gforce.context import DT, RACE
from gforce.physics.car import Controls, step

MAX_STEPS_PER_FRAME = 24  # after a stall, drop time rather than spiral


class RaceControlSystem(esper.Processor):
    def __init__(self, ctx):
        self.ctx = ctx
        self.pad = None
        self._pad_checked = False

    def _gamepad(self):
        if not self._pad_checked:
            self._pad_checked = True
            try:
                import pygame

                pygame.joystick.init()
                if pygame.joystick.get_count():
                    self.pad = pygame.joystick.Joystick(0)
            except Exception:  # no joystick subsystem: keyboard only
                self.pad = None
        return self.pad

    def process(self) -> None:
        ctx = self.ctx
        if ctx.mode != RACE:
            return
        held = ctx.held
        for _, car in esper.get_component(Car):
            c = Controls(
                throttle=1.0 if ({"w", "up"} & held) else 0.0,
                brake=1.0 if ({"s", "down"} & held) else 0.0,
                steer=(1.0 if ({"d", "right"} & held) else 0.0)
                - (1.0 if ({"a", "left"} & held) else 0.0),
                boost=bool({"left shift", "right shift"} & held) or ctx.shift,
                reset=car.controls.reset,
            )
            pad = self._gamepad()
            if pad is not None:
                _merge_pad(c, pad)
            for intent in ctx.intents:
                if isinstance(intent, Key) and intent.key == "r" and ctx.dialog is None:
                    c.reset = True
            car.controls = c
            car.autopilot = ctx.autopilot


def _merge_pad(c: Controls, pad) -> None:
    axes = pad.get_numaxes()
    steer = pad.get_axis(0) if axes > 0 else 0.0
    if abs(steer) > 0.15:
        c.steer = max(-1.0, min(1.0, steer))
    if axes > 5:
        c.throttle = max(c.throttle, (pad.get_axis(5) + 1.0) / 2.0)
        c.brake = max(c.brake, (pad.get_axis(4) + 1.0) / 2.0)
    buttons = pad.get_numbuttons()
    if buttons > 1:
        c.throttle = max(c.throttle, float(pad.get_button(0)))
        c.brake = max(c.brake, float(pad.get_button(1)))
    if buttons > 5:
        c.boost = c.boost or bool(pad.get_button(2) or pad.get_button(5))
        c.reset = c.reset or bool(pad.get_button(3))


class PhysicsSystem(esper.Processor):
    def __init__(self, ctx, race):
        self.ctx = ctx
        self.race = race
        self.accumulator = 0.0

    def process(self) -> None:
        ctx = self.ctx
        if ctx.mode != RACE or ctx.paused or ctx.dialog is not None:
            return
        self.accumulator += ctx.frame_dt
        steps = 0
        for _, car in esper.get_component(Car):
            world = self.race.world()
            while self.accumulator >= DT and steps < MAX_STEPS_PER_FRAME:
                car.previous = car.state.copy()
                events = []
                if self.race.moving():  # the car waits for the start signal
                    events = step(car.state, self.race.controls_for(car), world, DT)
                car.controls.reset = False
                self.race.after_step(car, events)
                self.accumulator -= DT
                steps += 1
        if steps == MAX_STEPS_PER_FRAME:
            self.accumulator = 0.0
        ctx.alpha = min(1.0, self.accumulator / DT)
