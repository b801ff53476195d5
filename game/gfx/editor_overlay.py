"""The editor's clarity overlays: how big the point markers are at each distance and which of
them show in the overview, and the side panel (the selected point's values, the snapping and
view state, the legend of the marker colours).

The sizing and the layout are plain arithmetic (no OpenGL), shared by the render system that
sizes the markers, the HUD that draws the panel and the editor that turns a click into a row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .menu_layout import ui_scale

NEAR_M = 40.0  # metres: markers at or nearer than this keep their full size
SMALLEST = 0.4  # the farthest markers shrink to this fraction of their size
HANDLE_GAP_PX = 14.0  # a handle closer than this on screen to its neighbour is hidden
HANDLE_FAR_M = 700.0  # handles farther than this are hidden (joints always show)

PANEL_W, PANEL_TOP, ROW_H, PAD = 270, 64, 22, 10  # layout units (pixels at 720 px high)
LEGEND_H = 18
PANEL_COLOR = (0.04, 0.05, 0.08, 0.72)
FOCUS_COLOR = (1.0, 0.76, 0.18, 0.9)


def marker_scale(distance) -> np.ndarray:
    """Size factor for markers `distance` metres from the eye: 1 up close, then shrinking as
    the square root of the distance (they stay visible but stop covering the road), never
    below SMALLEST."""
    d = np.maximum(np.asarray(distance, dtype=np.float64), 1e-6)
    return np.clip(np.sqrt(NEAR_M / d), SMALLEST, 1.0)


def screen_gaps(pos, neighbour, distance, camera) -> np.ndarray:
    """About how many pixels apart each point and its neighbour are drawn: their distance
    over the depth, at the camera's focal length (no projection matrix: this runs every
    frame for every point)."""
    focal = camera.size[1] / (2.0 * math.tan(math.radians(camera.fov_y) * 0.5))
    gap = np.linalg.norm(pos - pos[neighbour], axis=1)
    return gap * focal / np.maximum(distance, 1e-6)


def visible_handles(gap_px, in_front, distance, is_handle) -> np.ndarray:
    """(N,) which markers show: every joint; a handle only when it is in front, near enough,
    and drawn far enough from its neighbour (`gap_px`, see screen_gaps), so the overview shows
    the joints, not a cloud of handles."""
    spaced = in_front & (np.asarray(gap_px) >= HANDLE_GAP_PX)
    spaced &= np.asarray(distance) <= HANDLE_FAR_M
    return ~np.asarray(is_handle) | spaced


@dataclass(frozen=True)
class PanelLayout:
    """Where the editor's panel is: its box, and one box per value row (pixels)."""

    left: float
    top: float
    width: float
    row_h: float
    rows: int

    def row_at(self, pos) -> int | None:
        x, y = pos
        if not self.left <= x <= self.left + self.width:
            return None
        k = int((y - self.top) // self.row_h)
        return k if 0 <= k < self.rows and y >= self.top else None


def panel_layout(size, rows: int) -> PanelLayout:
    w, h = size
    k = ui_scale(h)
    width = PANEL_W * k
    return PanelLayout(w - width - 16 * k, (PANEL_TOP + PAD) * k, width, ROW_H * k, rows)


def draw_panel(hud, panel, size) -> None:
    """Draw the editor's panel (scene.EditorPanel) with the HudRenderer `hud`: the value rows
    (the one being typed into highlighted), the snapping and view line, then the legend."""
    w, h = size
    k = hud.k
    rows = panel.rows
    lay = panel_layout(size, len(rows))
    height = (len(rows) * ROW_H + LEGEND_H * (len(panel.legend) + 1) + 3 * PAD) * k
    hud.panel(lay.left, PANEL_TOP * k, lay.width, height, PANEL_COLOR, radius=10 * k)
    x_value = lay.left + lay.width - PAD * k
    for n, row in enumerate(rows):
        y = lay.top + n * lay.row_h
        if row.focused:
            hud.panel(lay.left + 4 * k, y + 1 * k, lay.width - 8 * k, lay.row_h - 2 * k,
                      FOCUS_COLOR, radius=5 * k)  # fmt: skip
        ink = (0.08, 0.08, 0.1, 1.0) if row.focused else (0.78, 0.82, 0.88, 1.0)
        hud.text(row.name, lay.left + PAD * k, y + lay.row_h / 2, 15, ink, "ml")
        value = f"{row.value} {row.unit}".strip()
        hud.text(value, x_value, y + lay.row_h / 2, 15, ink if row.focused else (1, 1, 1, 1),
                 "mr")  # fmt: skip
    y = lay.top + len(rows) * lay.row_h + PAD * k
    hud.text(panel.modes, lay.left + PAD * k, y + LEGEND_H * k / 2, 13, (1.0, 0.76, 0.18, 1.0),
             "ml")  # fmt: skip
    for n, (color, label) in enumerate(panel.legend):
        cy = y + (n + 1.5) * LEGEND_H * k
        r = 5 * k
        hud.panel(lay.left + PAD * k, cy - r, 2 * r, 2 * r, (*color[:3], 1.0), radius=r)
        hud.text(label, lay.left + PAD * k + 3 * r, cy, 13, (0.78, 0.82, 0.88, 1.0), "ml")
