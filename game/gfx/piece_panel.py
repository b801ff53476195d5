"""The piece placement panel: the piece's kind, its parameters (the row the arrow keys change
highlighted), why the latest change did not fit, and the keys. Drawn on the left, under the
title, so it leaves the editor's own panel on the right free."""

from __future__ import annotations

from .scene import PiecePanel

LEFT, TOP, WIDTH, ROW_H, PAD = 16, 64, 330, 22, 10  # layout units (pixels at 720 px high)
PANEL_COLOR = (0.04, 0.05, 0.08, 0.78)
FOCUS_COLOR = (1.0, 0.76, 0.18, 0.9)
TEXT, DIM, WARN = (1.0, 1.0, 1.0, 1.0), (0.72, 0.76, 0.82, 1.0), (1.0, 0.45, 0.35, 1.0)


def draw_piece_panel(hud, panel: PiecePanel, size) -> None:
    """Draw with the HudRenderer `hud` (its k is this frame's UI scale)."""
    k = hud.k
    x, y, w = LEFT * k, TOP * k, WIDTH * k
    fitted = hud.fit(panel.note, w - 2 * PAD * k, 13, 11, max_lines=2) if panel.note else None
    note = fitted.lines if fitted else ()
    lines = 1 + len(panel.rows) + len(note) + len(panel.keys)
    hud.panel(x, y, w, (lines * ROW_H + 2 * PAD) * k, PANEL_COLOR, radius=10 * k)
    row = y + PAD * k
    hud.text(panel.title, x + PAD * k, row + ROW_H * k / 2, 17, FOCUS_COLOR, "ml")
    row += ROW_H * k
    for label, value, focused in panel.rows:
        if focused:
            hud.panel(x + 4 * k, row + k, w - 8 * k, (ROW_H - 2) * k, FOCUS_COLOR, radius=5 * k)
        ink = (0.08, 0.08, 0.1, 1.0) if focused else DIM
        hud.text(label, x + PAD * k, row + ROW_H * k / 2, 15, ink, "ml")
        hud.text(value, x + w - PAD * k, row + ROW_H * k / 2, 15, ink if focused else TEXT, "mr")
        row += ROW_H * k
    for line in note:
        hud.text(line, x + PAD * k, row + ROW_H * k / 2, fitted.px / k, WARN, "ml")
        row += ROW_H * k
    for line in panel.keys:
        hud.text(line, x + PAD * k, row + ROW_H * k / 2, 12, DIM, "ml")
        row += ROW_H * k
