"""Race controls (keyboard, gamepad or autopilot) and the fixed-step physics loop.

Physics advances the race simulation in fixed 1/120 s steps taken from an accumulator of real
time ("Fix Your Timestep!"); the renderer interpolates between the last two states with
Clock.alpha. The same inputs give the same steps, bit for bit, as `gforce drive`.
"""

from __future__ import annotations

import esper

from gforce.components.car import Car
from gforce.intents import Key
from gforce.physics.car import Controls
from gforce.sim import FixedSteps
from gforce.state import Mode

SHIFT_KEYS = frozenset({"left shift", "right shift"})


def key_controls(held: set[str], shift: bool, bindings: dict[str, tuple[str, ...]]) -> Controls:
    """The car's controls from the keys held down, through the player's key bindings
    (gforce.state.Settings.bindings: race action -> key names)."""

    def down(action: str) -> bool:
        return any(k in held for k in bindings.get(action, ()))

    # The Shift modifier boosts too when Shift is bound to boost: a Shift held down before the
    # window had the keyboard is known only from the modifiers.
    shift_boosts = shift and not SHIFT_KEYS.isdisjoint(bindings.get("boost", ()))
    return Controls(
        throttle=1.0 if down("throttle") else 0.0,
        brake=1.0 if down("brake") else 0.0,
        steer=float(down("right")) - float(down("left")),
        boost=down("boost") or shift_boosts,
    )


class RaceControlSystem(esper.Processor):
    """The player's controls for the car this frame: keys (as the settings bind them), then the
    gamepad on top."""

    def __init__(self, ui, intents, input_state, settings):
        self.ui, self.intents, self.input, self.settings = ui, intents, input_state, settings

    def process(self) -> None:
        if self.ui.mode is not Mode.RACE:
            return
        state = self.input
        bindings = self.settings.bindings
        reset_keys = bindings.get("reset", ())
        for _, car in esper.get_component(Car):
            c = key_controls(state.held, state.shift, bindings)
            pad = state.pad
            if pad.connected:
                if abs(pad.steer) > abs(c.steer):
                    c.steer = max(-1.0, min(1.0, pad.steer))
                c.throttle = max(c.throttle, pad.throttle)
                c.brake = max(c.brake, pad.brake)
                c.boost = c.boost or pad.boost
            c.reset = car.controls.reset or any(
                isinstance(i, Key) and ((i.key in reset_keys and not i.ctrl) or i.action == "reset")
                for i in self.intents
            )
            car.controls = c


class PhysicsSystem(esper.Processor):
    """Steps the race simulation; the Car entity shows its current and previous states. Each
    step's race events, then its car events (gforce.physics.car.Event), go on the bus."""

    def __init__(self, ui, clock, race_state, bus, recorder=None):
        self.ui, self.clock, self.race, self.bus = ui, clock, race_state, bus
        self.recorder = recorder  # gforce.replay.RunRecorder: every step's controls, for replays
        self.steps = FixedSteps()  # the same accumulator as every RaceSim driver

    def process(self) -> None:
        sim = self.race.sim
        if self.ui.mode is not Mode.RACE or self.ui.modal or sim is None:
            return
        n = self.steps.take(self.clock.dt)
        for _, car in esper.get_component(Car):
            for _ in range(n):
                if self.recorder is not None:
                    self.recorder.record(sim, car.controls)
                events = sim.step(car.controls)
                car.controls.reset = False
                car.state, car.previous = sim.car, sim.previous
                for event in events:
                    self.bus.send(event)
                for event in sim.car_events:  # walls, landings, overheating: sound, rumble
                    self.bus.send(event)
        self.clock.alpha = self.steps.alpha
