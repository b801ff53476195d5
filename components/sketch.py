"""The stroke being sketched in the editor (editor/sketch_tool.py), for the renderer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SketchStroke:
    points: np.ndarray  # (N, 3) the path drawn so far, just above the plane it is drawn on
