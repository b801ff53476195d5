"""Checkpoint gates of the time trial."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Checkpoint:
    order: int  # 0 is the start/finish line
    joint: int  # point index of the joint it stands on
    s: float  # arc length along the track
    position: np.ndarray
    right: np.ndarray
    up: np.ndarray
    width: float
