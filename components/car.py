"""The player's car: what the camera follows and the renderer draws."""

from __future__ import annotations

from dataclasses import dataclass, field

from gforce.physics.car import CarState, Controls


@dataclass
class Car:
    state: CarState  # current physics state (the race simulation's)
    previous: CarState  # state one fixed step earlier: rendering interpolates between them
    controls: Controls = field(default_factory=Controls)  # the player's, this frame
