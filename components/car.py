"""The player's car."""

from __future__ import annotations

from dataclasses import dataclass, field

from gforce.physics.car import CarState, Controls


@dataclass
class Car:
    state: CarState  # current physics state
    previous: CarState  # state one fixed step earlier: rendering interpolates between them
    controls: Controls = field(default_factory=Controls)
    autopilot: bool = False
