"""What stays put while a track is edited: the height of the ground and the forest.

Both are placed from the track as it is when it is opened, or when the player asks for it
(Renderer.place_world), and never by an edit: rolling or lowering one point must not make
the grass and every tree jump. Pure numpy: no OpenGL here, so placement is tested without a
window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..track.sweep import ROAD
from .scenery import tree_sites

GROUND_SINK = 0.25  # the ground lies this far below the lowest road surface at placement


@dataclass(frozen=True)
class World:
    ground_y: float  # height of the grass plane
    trees: np.ndarray  # (n, 5) scenery.tree_sites rows: every tree placed, read-only


def lowest_road(geom) -> float:
    """The lowest road-surface vertex of the whole track (any vertex if it has no road)."""
    low = np.inf
    for g in geom.segments:
        m = g.mesh
        road = m.positions[m.material == ROAD]
        low = min(low, float((road if len(road) else m.positions)[:, 1].min()))
    return low if np.isfinite(low) else 0.0


def place_world(geom) -> World:
    """Ground just under the lowest road, trees round the track as it is now."""
    trees = tree_sites(geom.centerline())
    trees.setflags(write=False)
    return World(lowest_road(geom) - GROUND_SINK, trees)
