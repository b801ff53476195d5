"""Camera: the chase camera behind the car when racing, the orbit camera in the editor."""

from __future__ import annotations

import esper
import numpy as np

from gforce.components.car import Car
from gforce.context import EDITOR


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
    def __init__(self, ctx):
        self.ctx = ctx

    def process(self) -> None:
        ctx = self.ctx
        if ctx.mode == EDITOR:
            ctx.camera = ctx.orbit.camera(ctx.size)
            return
        for _, car in esper.get_component(Car):
            pos, fwd, up = interpolated_pose(car, ctx.alpha)
            ctx.camera = ctx.chase.update(pos, fwd, up, ctx.frame_dt, ctx.size,
                                          speed=abs(car.state.speed))  # fmt: skip
            return
        ctx.camera = ctx.orbit.camera(ctx.size)
