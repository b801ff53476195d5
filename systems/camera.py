"""Camera: the chase camera behind the car when racing, the orbit camera in the editor."""

from __future__ import annotations

import esper
import numpy as np

from gforce.components.car import Car
from gforce.state import Mode


def interpolated_pose(car: Car, alpha: float):
    """The car between its last two physics states (rendering runs between physics steps)."""
    a, b = car.previous, car.state
    pos = a.position + (b.position - a.position) * alpha
    fwd = a.forward + (b.forward - a.forward) * alpha
    up = a.up + (b.up - a.up) * alpha
    fwd /= max(np.linalg.norm(fwd), 1e-12)
    up = up - fwd * float(up @ fwd)
    up /= max(np.linalg.norm(up), 1e-12)
    return pos, fwd, up


class CameraSystem(esper.Processor):
    def __init__(self, ui, view, clock):
        self.ui, self.view, self.clock = ui, view, clock

    def process(self) -> None:
        view = self.view
        if self.ui.mode is Mode.RACE:
            for _, car in esper.get_component(Car):
                pos, fwd, up = interpolated_pose(car, self.clock.alpha)
                view.camera = view.chase.update(pos, fwd, up, self.clock.dt, view.size,
                                                speed=abs(car.state.speed))  # fmt: skip
                return
        view.camera = view.orbit.camera(view.size)
