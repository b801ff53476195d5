"""The menu's list screens drawn by the HUD renderer: the track browser (with thumbnails), the
settings and the results of a run. Rows sit where screen_layout says, the same layout the
menu system maps clicks with."""

from __future__ import annotations

from .hud import AMBER, DIM, GREEN, WHITE, format_time
from .scene import Browser, Hud, Results, SettingsScreen
from .screen_layout import (
    FOOTER_H,
    THUMB_H,
    THUMB_W,
    TITLE_H,
    browser_layout,
    results_layout,
    settings_layout,
)

BACKDROP = (0.0, 0.0, 0.0, 0.35)
PANEL = (0.04, 0.05, 0.08, 0.88)
HIGHLIGHT = (1.0, 0.76, 0.18, 0.9)
ON_HIGHLIGHT = (0.08, 0.08, 0.1, 1.0)
PLACEHOLDER = (0.13, 0.19, 0.13, 1.0)  # a thumbnail not made yet: the grass it will show
MEDAL_COLORS = {"gold": (1.0, 0.82, 0.22, 1.0), "silver": (0.82, 0.86, 0.92, 1.0),
                "bronze": (0.86, 0.56, 0.32, 1.0), "author": (0.4, 0.95, 0.55, 1.0)}  # fmt: skip


def medal_color(medal: str | None, default=DIM):
    return MEDAL_COLORS.get((medal or "").lower(), default)


def draw_screens(r, hud: Hud, w: float, h: float, k: float) -> None:
    """Draw whichever list screen the HUD holds (r: the HudRenderer)."""
    if hud.browser is not None:
        draw_browser(r, hud.browser, w, h, k)
    if hud.settings is not None:
        draw_settings(r, hud.settings, w, h, k)
    if hud.results is not None:
        draw_results(r, hud.results, w, h, k)


def _frame(r, lay, w, h, k, title: str, hint: str) -> None:
    r.panel(0, 0, w, h, BACKDROP, radius=0)
    r.panel(lay.left, lay.top, lay.width, lay.height, PANEL, radius=14 * k)
    r.text(title, lay.left + 28 * k, lay.top + TITLE_H / 2 * k, 34, WHITE, "ml")
    if hint:
        r.text(hint, w / 2, lay.top + lay.height - FOOTER_H / 2 * k, 17, DIM, "mc")


def _highlight(r, lay, y, k, height) -> None:
    r.panel(lay.left + 14 * k, y, lay.width - 28 * k, height, HIGHLIGHT, radius=10 * k)


def draw_browser(r, b: Browser, w, h, k) -> None:
    lay = browser_layout((w, h))
    _frame(r, lay, w, h, k, "Tracks", b.hint)
    shown = b.rows[b.first : b.first + lay.visible]
    if len(b.rows) > lay.visible:
        last = b.first + len(shown)
        r.text(f"{b.first + 1}-{last} of {len(b.rows)}", lay.left + lay.width - 28 * k,
               lay.top + TITLE_H / 2 * k, 18, DIM, "mr")  # fmt: skip
    tw, th = THUMB_W * k, THUMB_H * k
    for slot, row in enumerate(shown):
        y = lay.row_top(slot)
        box = lay.pitch - 8 * k
        selected = b.first + slot == b.selected
        if selected:
            _highlight(r, lay, y, k, box)
        main, dim = (ON_HIGHLIGHT, ON_HIGHLIGHT) if selected else (WHITE, DIM)
        tx, ty = lay.left + 24 * k, y + (box - th) / 2
        tex = r.thumbnails.get(row.thumbnail) if row.thumbnail else None
        if tex is None:
            r.panel(tx, ty, tw, th, PLACEHOLDER, radius=6 * k)
            if row.thumbnail and row.track is not None:
                r.thumbs_wanted.append((row.thumbnail, row.track))
        else:
            r.image(tex, tx, ty, tw, th, radius=6 * k)
        x = tx + tw + 20 * k
        mid = y + box / 2
        r.text(r.fit(row.name, lay.width * 0.5, 26, 18, elide="end").lines[0], x, mid - 14 * k,
               26, main, "ml")  # fmt: skip
        about = f"{row.kind}  ·  {row.length / 1000:.2f} km" + ("  ·  yours" if row.yours else "")
        r.text(about, x, mid + 16 * k, 18, dim, "ml")
        right = lay.left + lay.width - 30 * k
        r.text(format_time(row.best) if row.best is not None else "no time yet", right,
               mid - 14 * k, 24, main, "mr")  # fmt: skip
        medal = row.medal.upper() if row.medal else None
        author = f"author {format_time(row.author)}" if row.author is not None else ""
        under = "   ".join(s for s in (medal, author) if s)
        color = ON_HIGHLIGHT if selected else medal_color(row.medal)
        r.text(under, right, mid + 16 * k, 18, color, "mr")


def draw_settings(r, s: SettingsScreen, w, h, k) -> None:
    lay = settings_layout((w, h))
    _frame(r, lay, w, h, k, "Settings", s.hint)
    for slot, row in enumerate(s.rows[s.first : s.first + lay.visible]):
        y = lay.row_top(slot)
        box = lay.pitch - 4 * k
        mid = y + box / 2
        selected = s.first + slot == s.selected
        if selected:
            _highlight(r, lay, y, k, box)
        main = ON_HIGHLIGHT if selected else WHITE
        r.text(row.label, lay.left + 36 * k, mid, 21, main, "ml")
        right = lay.left + lay.width - 36 * k
        value = "press a key..." if row.waiting else row.value
        vcol = AMBER if row.waiting and not selected else main
        r.text(value, right, mid, 21, vcol, "mr")
        if row.fraction is not None:
            bw, bh = 200 * k, 10 * k
            bx = right - 70 * k - bw
            r.panel(bx, mid - bh / 2, bw, bh, (0.0, 0.0, 0.0, 0.5), radius=bh / 2)
            fill = max(bh, bw * min(max(row.fraction, 0.0), 1.0))
            r.panel(bx, mid - bh / 2, fill, bh, main if selected else AMBER, radius=bh / 2)


def draw_results(r, res: Results, w, h, k) -> None:
    lay = results_layout((w, h), len(res.items))
    _frame(r, lay, w, h, k, res.title, res.hint)
    cx, y = w / 2, lay.top + TITLE_H * k
    r.text(format_time(res.time), cx, y + 44 * k, 64, WHITE, "mc")
    if res.new_best:
        r.text("NEW BEST", cx, y + 96 * k, 24, GREEN, "mc")
    rows = [("best", format_time(res.best), WHITE)]
    if res.medal:
        rows.append(("medal", res.medal.upper(), medal_color(res.medal, WHITE)))
    elif res.author is not None:
        rows.append(("medal", "none yet", DIM))
    if res.author is not None:
        rows.append(("author time", format_time(res.author), WHITE))
    for i, (label, value, color) in enumerate(rows):
        ry = y + (132 + 34 * i) * k
        r.text(label, cx - 12 * k, ry, 21, DIM, "mr")
        r.text(value, cx + 12 * k, ry, 21, color, "ml")
    for slot, item in enumerate(res.items):
        top = lay.row_top(slot)
        box = lay.pitch - 8 * k
        selected = slot == res.selected
        if selected:
            _highlight(r, lay, top, k, box)
        r.text(item, cx, top + box / 2, 26, ON_HIGHLIGHT if selected else DIM, "mc")
