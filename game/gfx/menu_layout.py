"""Where the menu panel and its rows are on screen: one answer for the HUD that draws them and
for the dialog that turns a click into a row (systems/ui.py), so the two cannot drift apart.

Lengths are given at 720 px of window height and scale with it (never below half size).
Pure arithmetic: no pygame, no OpenGL.
"""

from __future__ import annotations

from dataclasses import dataclass

FIRST_ROW = 100  # from the panel's top to the centre of row 0
ROW_PITCH = 50  # between row centres
ROW_HALF = 20  # half the height of a row's highlight (and of its click target)
PANEL_EXTRA = 112  # panel height = PANEL_EXTRA + ROW_PITCH * rows
TITLE_Y = 42  # from the panel's top to the centre of the title (one or two lines)
MIN_WIDTH = 360
MAX_WIDTH = 640  # the widest panel; a click this far across (centred) hits a row
EDGE = 16  # the panel keeps at least this far from the window's sides


def ui_scale(height: float) -> float:
    """Pixels per layout unit for a window `height` pixels tall."""
    return max(0.5, height / 720.0)


@dataclass(frozen=True)
class MenuLayout:
    size: tuple[int, int]  # window pixels
    rows: int
    k: float  # ui_scale of the window
    top: float  # panel top, pixels
    height: float
    max_width: float  # the widest the panel may be here (it is centred)

    def row_y(self, i: int) -> float:
        """Centre of row i, pixels from the window's top."""
        return self.top + (FIRST_ROW + ROW_PITCH * i) * self.k

    def row_at(self, pos) -> int | None:
        """The row under the pointer at `pos` (pixels), or None."""
        k = self.k
        if abs(pos[0] - self.size[0] / 2) > self.max_width / 2:
            return None
        row = round((pos[1] - self.top - FIRST_ROW * k) / (ROW_PITCH * k))
        inside = abs(pos[1] - self.row_y(row)) <= ROW_HALF * k
        return row if 0 <= row < self.rows and inside else None


def menu_layout(size, rows: int) -> MenuLayout:
    """The menu panel of `rows` rows, centred in a window of `size` (w, h) pixels."""
    w, h = size
    k = ui_scale(h)
    height = (PANEL_EXTRA + ROW_PITCH * rows) * k
    max_width = max(0.0, min(MAX_WIDTH * k, w - 2 * EDGE * k))
    return MenuLayout((int(w), int(h)), rows, k, h / 2 - height / 2, height, max_width)
