"""Track entities: one per control point, per segment and per chunk of the mesh.

Who reads what: the editor picks ControlPoint entities and marks the chosen ones Selected,
the renderer draws their markers; the renderer draws TrackChunk entities out of their segment's
SegmentBuffers; physics builds its collision index from the TrackChunk entities.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np

from gforce.track.chunks import Chunk


class PointKind(enum.Enum):
    END = "end"  # the start/finish line, or an open end
    JOINT = "joint"  # shared by two segments
    HANDLE = "handle"  # next to a joint: kept in line with the handle across it
    INNER = "inner"  # any other point of a high-order segment


@dataclass
class ControlPoint:
    index: int  # index into the track model's points
    kind: PointKind
    position: np.ndarray  # (3,) float64, mirrored from the model for picking and drawing


@dataclass
class Selected:
    """Tag: a control point the editor works on (several when a group is selected)."""

    primary: bool = True  # the one the single-point keys edit


@dataclass
class Segment:
    index: int
    points: tuple[int, ...]  # its control points, in curve order (the order is their count)


@dataclass
class SegmentBuffers:
    """The segment's mesh on the GPU (gforce.gfx.track_renderer.SegmentGpu)."""

    gpu: Any


@dataclass
class TrackChunk:
    data: Chunk  # bounding sphere, triangle range and triangle arrays (gforce.track.chunks)
    segment: int  # entity id of its Segment
