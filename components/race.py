"""Checkpoint gates of the time trial: made when a race starts from the race's gates, updated
by the race system as the car passes them, drawn by the render system and named by the HUD."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gforce.gfx.scene import GateKind, GateState


@dataclass
class Checkpoint:
    order: int  # the race's gate index (0 is the start/finish of a circuit); -1 a sprint's start
    s: float  # arc length along the track
    position: np.ndarray
    tangent: np.ndarray
    up: np.ndarray
    width: float
    kind: GateKind = GateKind.CHECKPOINT
    state: GateState = GateState.IDLE
