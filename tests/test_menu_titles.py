"""Dialog titles fit their panels: at any window size a long title shrinks, wraps onto two
lines, and only then is elided; the panel stays on screen and its rows stay where the dialog
maps clicks. Frames are rendered headless and read back.
"""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from gforce.gfx import scene  # noqa: E402
from gforce.gfx.camera import Camera  # noqa: E402
from gforce.gfx.menu_layout import menu_layout  # noqa: E402
from gforce.gfx.textfit import ELLIPSIS, fit_text  # noqa: E402
from tests.fuzz import examples

RESTORE = "Restore unsaved work on 'A very long track name indeed' from 14:05?"
OVERWRITE = "Very Long Name.trk exists: overwrite it?"
NO_SPACES = "Supercalifragilistic_expialidocious_and_then_some_more_of_it.trk exists: overwrite?"
ITEMS = ["Restore", "Discard", "Name: A very long track name indeed, longer than any sane one_"]
SIZES = [(1280, 720), (640, 360), (420, 720)]


@pytest.fixture(scope="module", params=SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def gfx(request):
    from gforce.gfx.renderer import Renderer
    from gforce.track.build import TrackGeometry
    from gforce.track.design import from_parametric
    from gforce.window import open_window

    def ring(u):
        a = 2 * np.pi * u
        return np.stack((200 * np.cos(a), np.zeros_like(a), 200 * np.sin(a)), -1)

    win = open_window(request.param, offscreen=True)
    renderer = Renderer(win)
    renderer.set_track(TrackGeometry(from_parametric(ring, 8, True, width=14.0)))
    yield win, renderer
    renderer.delete()
    win.close()


def menu_frame(win, renderer, title, items=ITEMS, selected=1):
    cam = Camera(np.array([0.0, 30.0, -320.0]), np.zeros(3), np.array([0.0, 1.0, 0.0]),
                 win.size)  # fmt: skip
    renderer.draw_frame(cam, hud=scene.Hud(menu=scene.Menu(title, list(items), selected)))
    return win.read_pixels().astype(int)


@pytest.mark.parametrize("title", [RESTORE, OVERWRITE, NO_SPACES])
def test_a_long_title_is_drawn_inside_its_panel(gfx, title):
    win, renderer = gfx
    px = menu_frame(win, renderer, title)
    w, h = win.size
    x, y, pw, ph = renderer.hud.menu_rect
    assert 0 <= x and x + pw <= w and 0 <= y and y + ph <= h, "the panel leaves the window"
    white = np.argwhere(px.min(axis=2) >= 236)  # only the title is drawn in white
    assert len(white) > 50, "no title drawn"
    ys, xs = white[:, 0], white[:, 1]
    assert xs.min() >= x and xs.max() < x + pw, "title pixels beside the panel"
    assert ys.min() >= y and ys.max() < menu_layout(win.size, len(ITEMS)).row_y(0) - 10
    lines = renderer.hud.menu_title.lines
    if title != NO_SPACES and w >= 16 / 9 * h:  # room for all of it on two lines here
        assert " ".join(lines) == title and ELLIPSIS not in "".join(lines)


def test_title_lines_and_items_measure_within_the_panel(gfx):
    win, renderer = gfx
    hud = renderer.hud
    for title in (RESTORE, OVERWRITE, NO_SPACES):
        menu_frame(win, renderer, title)
        fitted = hud.menu_title
        _, _, pw, _ = hud.menu_rect
        for line in fitted.lines:  # measured with the glyphs the HUD draws
            assert hud.text_width(line, fitted.px / hud.k) <= pw - 2 * 24 * hud.k + 1e-6
        assert len(fitted.lines) <= 2 and fitted.px >= round(24 * hud.k)


def test_a_short_title_keeps_its_full_size_and_one_line(gfx):
    win, renderer = gfx
    menu_frame(win, renderer, "Paused", ["Resume", "Quit"], 0)
    fitted = renderer.hud.menu_title
    assert fitted.lines == ("Paused",) and fitted.px == max(6, round(40 * renderer.hud.k))


def test_rows_stay_where_the_dialog_maps_clicks(gfx):
    from gforce.systems.ui import Dialog

    win, renderer = gfx
    selected = 2
    px = menu_frame(win, renderer, RESTORE, selected=selected)
    w, h = win.size
    x, _, pw, _ = renderer.hud.menu_rect
    column = px[:, int(x + 0.5 * pw * 0.2)]  # inside the highlight, clear of its text
    amber = np.flatnonzero((column[:, 0] > 200) & (column[:, 1] > 140) & (column[:, 2] < 110))
    assert len(amber), "no highlighted row"
    centre = (amber.min() + amber.max()) / 2
    layout = menu_layout(win.size, len(ITEMS))
    assert abs(centre - layout.row_y(selected)) <= 1.5
    assert layout.row_at((w / 2, centre)) == selected
    dialog = Dialog(RESTORE, [(label, None) for label in ITEMS])
    for yy in range(0, h, 3):  # the dialog's own click mapping agrees with the drawn layout
        for xx in (w / 2, x + 4):
            assert dialog.row_at((xx, yy), (w, h)) == layout.row_at((xx, yy))


# --- fitting, pure arithmetic ----------------------------------------------------------------
def fake_advances(text: str, px: int) -> np.ndarray:
    """A font whose glyphs are 0.4 to 0.8 of the pixel size wide, depending on the letter."""
    return np.array([px * (0.4 + 0.1 * (ord(c) % 5)) for c in text], dtype=np.float64)


words = st.text("abcdefghijklmnopqrstuvwxyzABCDEFGHIJ0123456789_.:'?", min_size=1, max_size=14)


@settings(max_examples=examples(100, 300), deadline=None)
@given(st.lists(words, min_size=1, max_size=14).map(" ".join), st.floats(60.0, 900.0),
       st.integers(20, 60), st.integers(8, 30), st.sampled_from([1, 2]),
       st.sampled_from(["end", "middle"]))  # fmt: skip
def test_fitted_text_fits_and_loses_nothing_it_need_not(text, width, px, floor, lines, elide):
    floor = min(floor, px)
    got = fit_text(text, width, px, floor, fake_advances, lines, elide)
    assert floor <= got.px <= px and 1 <= len(got.lines) <= lines
    for line in got.lines:
        assert fake_advances(line, got.px).sum() <= width + 1e-9, (line, got)
    whole = fake_advances(text, got.px).sum() <= width
    if got.px > floor or whole:  # it fits on one line: the whole text, as large as fits
        assert got.lines == (text,)
        assert got.px == px or fake_advances(text, got.px + 1).sum() > width
    joined = "".join(got.lines)
    if ELLIPSIS not in joined:  # wrapped only: every character is still there
        assert joined.replace(" ", "") == text.replace(" ", "")
    else:  # elided: what is left starts as the text does
        assert text.startswith(got.lines[0].split(ELLIPSIS)[0])
