"""The minimap: the track seen from above with the car and the ghost on it, for the HUD.

The outline is made once per track shape (evenly spaced points, so the HUD draws it as dots
that read as a line) and shared by every frame's scene.Minimap; each frame only places the
car and the ghost with the same fit.
"""

from __future__ import annotations

import esper
import numpy as np

from gforce.events import TrackChanged
from gforce.gfx.scene import Minimap
from gforce.state import Mode

DOTS_PER_UNIT = 60  # outline points per side of the unit square: 2.8 px apart at 720 px
MIN_DOTS, MAX_DOTS = 48, 400  # drawn: each dot costs a software renderer a little
MAX_SAMPLES = 4000  # along the path, before dots on top of each other are dropped
OVERLAP = 0.7  # dots closer than this many steps apart (a road above a road) are drawn once
MARGIN = 0.04  # of the square kept clear around the track


class MinimapFit:
    """A track's outline fitted into the unit square, and the same fit for any world point."""

    def __init__(self, positions: np.ndarray, closed: bool):
        xz = np.asarray(positions, dtype=np.float64)[:, (0, 2)]
        lo, hi = xz.min(axis=0), xz.max(axis=0)
        extent = max(float((hi - lo).max()), 1e-6)
        self.scale = (1.0 - 2 * MARGIN) / extent
        self.offset = 0.5 - (lo + hi) / 2 * self.scale  # the track centred in the square
        path = evenly_spaced(xz * self.scale + self.offset, closed)
        self.outline = without_overlaps(path, OVERLAP / DOTS_PER_UNIT)
        self.start = self.place(positions[0])

    def place(self, position) -> tuple[float, float]:
        x, _, z = position
        return (float(x * self.scale + self.offset[0]), float(z * self.scale + self.offset[1]))


def evenly_spaced(points: np.ndarray, closed: bool) -> np.ndarray:
    """Points along the polyline at equal steps (as many as its drawn length needs)."""
    path = np.concatenate((points, points[:1])) if closed else points
    steps = np.hypot(*np.diff(path, axis=0).T)
    along = np.concatenate(([0.0], np.cumsum(steps)))
    total = float(along[-1])
    n = int(np.clip(total * DOTS_PER_UNIT, MIN_DOTS, MAX_SAMPLES))
    at = np.linspace(0.0, total, n, endpoint=not closed)
    return np.stack((np.interp(at, along, path[:, 0]), np.interp(at, along, path[:, 1])), -1)


def without_overlaps(points: np.ndarray, cell: float) -> np.ndarray:
    """The points in path order, one per grid cell (the turns of a helix seen from above are
    one circle), thinned evenly to at most MAX_DOTS."""
    cells = np.floor(points / cell).astype(np.int64)
    _, first = np.unique(cells, axis=0, return_index=True)
    kept = points[np.sort(first)]
    if len(kept) > MAX_DOTS:
        kept = kept[np.linspace(0, len(kept) - 1, MAX_DOTS).astype(np.int64)]
    return kept


def ghost_position(ghost) -> np.ndarray | None:
    """Where the ghost car is, from the ghost resource (None: no ghost shown)."""
    if ghost is None or not getattr(ghost, "visible", True):
        return None
    position = getattr(ghost, "position", None)
    return None if position is None else np.asarray(position, dtype=np.float64)


class MinimapSystem(esper.Processor):
    """Runs after the HUD system: adds the minimap to this frame's HUD while racing."""

    def __init__(self, ui, document, race_state, hud_frame, bus, ghost=None):
        self.ui, self.document, self.race_state = ui, document, race_state
        self.hud_frame, self.ghost = hud_frame, ghost
        self.fit: MinimapFit | None = None
        bus.subscribe(TrackChanged, self._track_changed)

    def _track_changed(self, _event: TrackChanged) -> None:
        self.fit = None  # made again when next shown (an edit in the editor shows none)

    def process(self) -> None:
        hud, sim = self.hud_frame.hud, self.race_state.sim
        if self.ui.mode is not Mode.RACE or hud is None or sim is None:
            return
        if self.fit is None:
            cl = self.document.geometry.centerline()
            self.fit = MinimapFit(cl.position, bool(cl.closed))
        fit = self.fit
        ghost = ghost_position(self.ghost)
        hud.minimap = Minimap(fit.outline, fit.place(sim.car.position),
                              None if ghost is None else fit.place(ghost), fit.start)  # fmt: skip
