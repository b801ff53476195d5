"""Track entities: one per control point, per segment and per racing chunk."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gforce.track.chunks import Chunk


@dataclass
class ControlPoint:
    index: int  # index into the track model's points
    kind: str  # "end" (start/finish or open end), "joint", "handle" or "inner"
    position: np.ndarray  # (3,) float64, mirrored from the model for picking and drawing


@dataclass
class Selected:
    """Tag: the control point the editor works on."""


@dataclass
class Segment:
    index: int
    order: int


@dataclass
class TrackChunk:
    data: Chunk  # bounding sphere and triangle arrays (game.track.chunks)
