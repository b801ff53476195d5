"""Editor-only entities besides the control points: the box a Ctrl+drag is drawing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SelectionBox:
    """The box select under way: its four screen corners as world points just in front of the
    camera (the overlay draws world points), in order round the box."""

    corners: np.ndarray  # (4, 3) float64
