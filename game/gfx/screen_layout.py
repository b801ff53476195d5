"""Where the rows of the menu's list screens (track browser, settings, results) are on screen:
one answer for the HUD that draws them and for the menu system that turns a click into a row.

Lengths are given at 720 px of window height and scale with it, as in menu_layout.
Pure arithmetic: no pygame, no OpenGL.
"""

from __future__ import annotations

from dataclasses import dataclass

from .menu_layout import ui_scale

EDGE = 16  # the panel keeps at least this far from the window's sides
PANEL_TOP = 20  # from the window's top to the panel
TITLE_H = 70  # the panel's title band, above the first row
FOOTER_H = 44  # the hint line under the last row
BROWSER_PITCH = 92  # a row: its thumbnail (THUMB_H) and a margin
THUMB_W, THUMB_H = 128, 72  # the thumbnail as drawn (16:9)
SETTINGS_PITCH = 36
RESULTS_PITCH = 48
RESULTS_HEADER = 250  # time, best, medal above the results' rows
BROWSER_WIDTH, SETTINGS_WIDTH, RESULTS_WIDTH = 1000, 760, 560


@dataclass(frozen=True)
class ListLayout:
    size: tuple[int, int]  # window pixels
    k: float  # ui_scale of the window
    left: float  # panel left, pixels
    width: float
    top: float  # panel top
    first_row: float  # top of the first visible row
    pitch: float  # pixels between row tops
    visible: int  # rows that fit
    height: float  # the whole panel

    def row_top(self, slot: int) -> float:
        """Top of the slot-th visible row."""
        return self.first_row + slot * self.pitch

    def row_at(self, pos, first: int, count: int) -> int | None:
        """The row (index into all `count` rows, `first` scrolled off) under `pos`, or None."""
        x, y = pos
        if not self.left <= x <= self.left + self.width:
            return None
        slot = int((y - self.first_row) // self.pitch)
        if y < self.first_row or slot >= self.visible:
            return None
        row = first + slot
        return row if 0 <= row < count else None

    def scrolled(self, first: int, selected: int, count: int) -> int:
        """The first row to show so that `selected` is visible, scrolling as little as can be."""
        first = min(first, selected)
        first = max(first, selected - self.visible + 1)
        return max(0, min(first, count - self.visible))


def list_layout(size, pitch: float, width: float, header: float = 0.0,
                rows: int | None = None) -> ListLayout:  # fmt: skip
    """A centred panel `width` wide (layout units) with a title band, `header` units of other
    content, then rows `pitch` apart. rows: the panel hugs that many rows (vertically
    centred); None: it takes the window's height and shows as many rows as fit."""
    w, h = size
    k = ui_scale(h)
    pw = max(0.0, min(width * k, w - 2 * EDGE * k))
    fixed = (TITLE_H + header + FOOTER_H) * k
    fit = max(1, int((h - 2 * PANEL_TOP * k - fixed) // (pitch * k)))
    visible = fit if rows is None else max(1, min(rows, fit))
    height = fixed + visible * pitch * k
    top = PANEL_TOP * k if rows is None else max(PANEL_TOP * k, h / 2 - height / 2)
    first_row = top + (TITLE_H + header) * k
    return ListLayout((int(w), int(h)), k, w / 2 - pw / 2, pw, top, first_row, pitch * k,
                      visible, height)  # fmt: skip


def browser_layout(size) -> ListLayout:
    return list_layout(size, BROWSER_PITCH, BROWSER_WIDTH)


def settings_layout(size) -> ListLayout:
    return list_layout(size, SETTINGS_PITCH, SETTINGS_WIDTH)


def results_layout(size, rows: int) -> ListLayout:
    return list_layout(size, RESULTS_PITCH, RESULTS_WIDTH, RESULTS_HEADER, rows)
