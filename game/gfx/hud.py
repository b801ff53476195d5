"""The 2D overlay: panels and text drawn in pixels over the 3D view.

Text comes from pygame.font through a glyph atlas (see GlyphAtlas); panels sample a white
block of the same texture, so a whole HUD is one vertex upload and one draw call.
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path

import numpy as np
import pygame

from .buffers import GpuMesh
from .editor_overlay import draw_panel
from .gl import GL
from .menu_layout import MIN_WIDTH, ROW_HALF, TITLE_Y, menu_layout, ui_scale
from .piece_panel import draw_piece_panel
from .scene import Hud, Minimap
from .shaders import Program
from .textfit import Fitted, fit_text
from .thumbnails import Thumbnails

VERTEX = np.dtype([("pos", np.float32, 2), ("uv", np.float32, 2), ("color", np.uint8, 4),
                   ("box", np.float32, 4), ("radius", np.float32)])  # fmt: skip
CACHE_SIZE = 384  # string layouts kept
MAX_GLYPH = 200  # pixels: larger text is scaled up from this size
# pygame's own font, opened by path: Font(None, n) scales n by 0.6875 for old times' sake.
FONT = Path(pygame.__file__).parent / "freesansbold.ttf"

WHITE = (1.0, 1.0, 1.0, 1.0)
DIM = (0.78, 0.82, 0.88, 1.0)
AMBER = (1.0, 0.76, 0.18, 1.0)
GREEN = (0.35, 0.92, 0.45, 1.0)
RED = (1.0, 0.33, 0.3, 1.0)
ICE = (0.62, 0.88, 1.0, 1.0)  # the surface warning on ice
PANEL = (0.04, 0.05, 0.08, 0.58)
GHOST = (0.55, 0.8, 1.0, 0.75)  # the ghost car's colour on the minimap
MINIMAP_SIDE = 190  # pixels at 720 px height
MINIMAP_LINE = (0.9, 0.92, 0.97, 0.9)
MEDAL_COLORS = {"AUTHOR": (0.45, 0.85, 1.0, 1.0), "GOLD": (1.0, 0.82, 0.25, 1.0),
                "SILVER": (0.82, 0.86, 0.92, 1.0), "BRONZE": (0.86, 0.56, 0.32, 1.0)}  # fmt: skip
SHADOW = (0.0, 0.0, 0.0, 0.6)
# Menu text sizes (at 720 px height) and the floors they may shrink to before a title wraps
# onto two lines or anything is elided; margins inside the panel on each side.
TITLE_SIZE, TITLE_FLOOR, TITLE_MARGIN = 40, 24, 24
ITEM_SIZE, ITEM_FLOOR, ITEM_MARGIN = 30, 20, 36
TITLE_LEADING = 1.0  # two title lines: centre to centre, in font heights
FIT_CACHE = 64  # fitted strings kept (a menu's few strings, for every window size seen)


def format_time(t: float | None) -> str:
    if t is None:
        return "-:--.---"
    ms = int(round(max(t, 0.0) * 1000))
    return f"{ms // 60000}:{ms // 1000 % 60:02d}.{ms % 1000:03d}"


def _diff_text(d: float | None) -> tuple[str | None, tuple]:
    """A time difference and its colour: green when faster, red when slower."""
    if d is None:
        return None, DIM
    return format_diff(d), (GREEN if d < 0 else RED if d > 0 else WHITE)


def format_diff(d: float) -> str:
    return f"{'-' if d < 0 else '+'}{abs(d):.3f}"


KM_PER_MILE = 1.609344


def speed_text(kmh: float, unit: str = "km/h") -> tuple[str, str]:
    """The speedometer's number and unit: km/h, or "mph" converted."""
    if unit == "mph":
        return f"{abs(kmh) / KM_PER_MILE:.0f}", "mph"
    return f"{abs(kmh):.0f}", "km/h"


class GlyphAtlas:
    """Glyphs rendered by pygame.font once per (character, pixel size) into one texture.

    Strings are laid out from these glyphs and the layouts are cached by (string, size), so
    a label that does not change costs neither rendering nor layout; one texture means the
    whole HUD is a single draw call. When the atlas fills up (many window sizes) it starts over.
    """

    SIZE = 1024
    PAD = 1

    def __init__(self):
        self._fonts: dict[int, pygame.font.Font] = {}
        self._glyphs: dict[tuple[str, int], tuple] = {}
        self._layouts: OrderedDict[tuple[str, int], tuple] = OrderedDict()
        self.tex = GL.glGenTextures(1)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.tex)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, self.SIZE, self.SIZE, 0, GL.GL_RGBA,
                        GL.GL_UNSIGNED_BYTE, None)  # fmt: skip
        for name in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, name, GL.GL_LINEAR)
        for name in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, name, GL.GL_CLAMP_TO_EDGE)
        self.renders = 0  # glyphs rendered so far (the tests check that caching works)
        self._reset()

    def _reset(self) -> None:
        self.generation = getattr(self, "generation", -1) + 1  # uvs from before are stale
        self._glyphs.clear()
        self._layouts.clear()
        self._x, self._y, self._row = 0, 0, 0
        # A white block for panels: their quads sample its centre.
        white = np.full((4, 4, 4), 255, np.uint8)
        self._put(white, 4, 4)
        self.white_uv = ((1.5) / self.SIZE, 1.5 / self.SIZE, 2.5 / self.SIZE, 2.5 / self.SIZE)

    def font(self, size: int) -> pygame.font.Font:
        f = self._fonts.get(size)
        if f is None:
            if not pygame.font.get_init():
                pygame.font.init()
            f = self._fonts[size] = pygame.font.Font(FONT if FONT.exists() else None, size)
        return f

    def _put(self, rgba: np.ndarray, w: int, h: int) -> tuple[int, int] | None:
        if self._x + w + self.PAD > self.SIZE:
            self._x, self._y, self._row = 0, self._y + self._row + self.PAD, 0
        if self._y + h > self.SIZE:
            return None
        x, y = self._x, self._y
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.tex)
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
        GL.glTexSubImage2D(GL.GL_TEXTURE_2D, 0, x, y, w, h, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE,
                           np.ascontiguousarray(rgba))  # fmt: skip
        self._x += w + self.PAD
        self._row = max(self._row, h)
        return x, y

    def glyph(self, ch: str, size: int) -> tuple:
        """(u0, v0, u1, v1, x offset, y offset, width, height, advance) of one character.

        The glyph is cropped to its visible pixels: blending empty texels still costs fill.
        """
        key = (ch, size)
        g = self._glyphs.get(key)
        if g is not None:
            return g
        font = self.font(size)
        surf = font.render(ch, True, (255, 255, 255))  # white: tinted when drawn
        w, h = surf.get_size()
        metrics = font.metrics(ch)
        advance = metrics[0][4] if metrics and metrics[0] else w
        rgba = np.frombuffer(pygame.image.tobytes(surf, "RGBA", False), np.uint8)
        rgba = rgba.reshape(h, w, 4) if w and h else np.zeros((0, 0, 4), np.uint8)
        cols = np.flatnonzero(rgba[..., 3].any(axis=0))
        rows = np.flatnonzero(rgba[..., 3].any(axis=1))
        if not len(cols):
            g = self._glyphs[key] = (0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0, advance)
            return g
        x0, x1, y0, y1 = cols[0], cols[-1] + 1, rows[0], rows[-1] + 1
        crop = rgba[y0:y1, x0:x1]
        cw, chh = x1 - x0, y1 - y0
        spot = self._put(crop, cw, chh)
        if spot is None:  # full: start over (the caller's layouts are dropped too)
            self._reset()
            spot = self._put(crop, cw, chh) or (0, 0)  # MAX_GLYPH keeps one glyph smaller
        x, y = spot
        n = self.SIZE
        g = (x / n, y / n, (x + cw) / n, (y + chh) / n, int(x0), int(y0), cw, chh, advance)
        self._glyphs[key] = g
        self.renders += 1
        return g

    def layout(self, text: str, size: int) -> tuple[np.ndarray, float, float]:
        """Glyph quads (n, 8): x0, y0, x1, y1, u0, v0, u1, v1 from the text's top left."""
        key = (text, size)
        item = self._layouts.get(key)
        if item is not None:
            self._layouts.move_to_end(key)
            return item
        for _ in range(2):  # once more if the atlas started over halfway through
            generation = self.generation
            rows, x = [], 0.0
            for ch in text:
                u0, v0, u1, v1, ox, oy, w, h, adv = self.glyph(ch, size)
                if w:
                    rows.append((x + ox, oy, x + ox + w, oy + h, u0, v0, u1, v1))
                x += adv
            if generation == self.generation:
                break
        quads = np.array(rows, dtype=np.float64).reshape(-1, 8)
        item = self._layouts[key] = (quads, x, float(self.font(size).get_height()))
        while len(self._layouts) > CACHE_SIZE:
            self._layouts.popitem(last=False)
        return item

    def delete(self) -> None:
        GL.glDeleteTextures(1, [self.tex])


class HudRenderer:
    def __init__(self):
        self.program = Program("ui")
        self.gpu = GpuMesh(np.zeros(0, dtype=VERTEX), dynamic=True)
        self.atlas = GlyphAtlas()
        self._blocks: list[np.ndarray] = []  # rows: rect 4, uv 4, radius, 4 corner colours
        self.k = 1.0
        self.menu_rect: tuple[float, float, float, float] | None = None  # x, y, w, h drawn
        self.menu_title: Fitted | None = None  # the menu title as drawn: size and lines
        self._fits: OrderedDict[tuple, Fitted] = OrderedDict()
        self.thumbnails = Thumbnails()  # the track browser's pictures, by content hash
        self.thumbs_wanted: list[tuple] = []  # (key, track) drawn without one this frame
        self._images: list[tuple[int, tuple]] = []  # (texture, (x, y, w, h, radius))
        self._image_gpu: GpuMesh | None = None
        # The minimap's outline: hundreds of dots that change only with the track or the
        # window, so made into vertices once and drawn under the rest of the HUD.
        self._minimap_gpu: GpuMesh | None = None
        self._minimap_made: tuple | None = None  # (outline, layout) the vertices are for
        self._minimap_shown = False

    # --- primitives (pixels, y down) ----------------------------------------------------------
    def _add(self, rects, uvs, colors, radius: float) -> None:
        rects = np.asarray(rects, dtype=np.float64).reshape(-1, 4)
        n = len(rects)
        c = np.asarray(colors, dtype=np.float64)
        c = np.broadcast_to(c, (4, 4)) if c.ndim == 1 else c  # one colour or tl, tr, br, bl
        block = np.empty((n, 25))
        block[:, 0:4] = rects
        block[:, 4:8] = uvs
        block[:, 8] = radius
        block[:, 9:] = c.reshape(-1)
        self._blocks.append(block)

    def panel(self, x, y, w, h, color=PANEL, radius: float | None = None) -> None:
        r = 10.0 * self.k if radius is None else radius
        self._add((x, y, x + w, y + h), self.atlas.white_uv, color, min(r, w / 2, h / 2))

    def text(self, s: str, x, y, size: float, color=WHITE, anchor: str = "tl",
             shadow: bool = False) -> tuple[float, float]:  # fmt: skip
        """Draw s with its anchor ('t'/'m'/'b' + 'l'/'c'/'r') at (x, y); returns its size.

        Text on a panel needs no shadow; text straight over the scene should have one."""
        if not s:
            return 0.0, 0.0
        quads, w, h = self._layout(s, size)
        if anchor[1] == "c":
            x -= w / 2
        elif anchor[1] == "r":
            x -= w
        if anchor[0] == "m":
            y -= h / 2
        elif anchor[0] == "b":
            y -= h
        if len(quads):
            x, y = round(x), round(y)
            if shadow:
                off = max(1, round(2 * self.k))
                rects = quads[:, :4] + (x + off, y + off, x + off, y + off)
                self._add(rects, quads[:, 4:], (*SHADOW[:3], SHADOW[3] * color[3]), -1.0)
            self._add(quads[:, :4] + (x, y, x, y), quads[:, 4:], color, -1.0)
        return w, h

    def text_width(self, s: str, size: float) -> float:
        return self._layout(s, size)[1] if s else 0.0

    def fit(self, s: str, width: float, size: float, floor: float, max_lines: int = 1,
            elide: str = "end") -> Fitted:  # fmt: skip
        """s fitted to `width` pixels (textfit.fit_text), measured with the glyphs it is drawn
        with; sizes are at 720 px height like text()'s. Draw each line at Fitted.px / self.k."""
        px, floor_px = self._px(size), self._px(floor)
        key = (s, round(width, 2), px, floor_px, max_lines, elide)
        got = self._fits.get(key)
        if got is None:
            got = self._fits[key] = fit_text(s, width, px, floor_px, self._advances, max_lines,
                                             elide)  # fmt: skip
            while len(self._fits) > FIT_CACHE:
                self._fits.popitem(last=False)
        return got

    def _px(self, size: float) -> int:
        return max(6, int(round(size * self.k)))

    def _advances(self, s: str, px: int) -> np.ndarray:
        """Pixel advance of each character of s at px, as _layout places them."""
        base = min(px, MAX_GLYPH)
        adv = np.array([self.atlas.glyph(ch, base)[8] for ch in s], dtype=np.float64)
        return adv * (px / base)

    def _layout(self, s: str, size: float) -> tuple[np.ndarray, float, float]:
        """Glyph quads at the window's scale; text bigger than MAX_GLYPH is drawn scaled up,
        so one glyph always fits the atlas whatever the window size."""
        px = self._px(size)
        if px <= MAX_GLYPH:
            return self.atlas.layout(s, px)
        quads, w, h = self.atlas.layout(s, MAX_GLYPH)
        f = px / MAX_GLYPH
        scaled = quads.copy()
        scaled[:, :4] *= f
        return scaled, w * f, h * f

    # --- the HUD ------------------------------------------------------------------------------
    def draw(self, hud: Hud | None, size, time_s: float = 0.0) -> None:
        if hud is None:
            return
        generation = self.atlas.generation
        self._build(hud, size, time_s)
        if self.atlas.generation != generation:  # the atlas started over: earlier uvs are stale
            self._build(hud, size, time_s)
        self._flush_minimap(size)
        self._flush(size)
        self._flush_images(size)
        self.thumbnails.pump(self.thumbs_wanted, budget=1)  # one a frame: the menu never stalls

    def _build(self, hud: Hud, size, time_s: float) -> None:
        w, h = size
        self.k = k = ui_scale(h)
        self._blocks = []
        self.menu_rect = self.menu_title = None
        self._images, self.thumbs_wanted = [], []
        self._minimap_shown = False
        self._race_panel(hud, k)
        self._speed(hud, w, h, k, time_s)
        if hud.minimap is not None:
            self._minimap(hud.minimap, w, k)
        if hud.title:
            tw = self.text_width(hud.title, 22) + 36 * k
            self.panel(w / 2 - tw / 2, 14 * k, tw, 36 * k, radius=18 * k)
            self.text(hud.title, w / 2, 32 * k, 22, WHITE, "mc")
        if hud.status:
            self.panel(0, h - 30 * k, w, 30 * k, (0.03, 0.04, 0.06, 0.7), radius=0)
            self.text(hud.status, 14 * k, h - 15 * k, 18, DIM, "ml")
        if hud.message:
            self.text(hud.message, w / 2, h * 0.36, 76, WHITE, "mc", shadow=True)
            if hud.submessage:
                self.text(hud.submessage, w / 2, h * 0.36 + 58 * k, 28, DIM, "mc", shadow=True)
        if hud.countdown is not None:
            go = not isinstance(hud.countdown, int) or hud.countdown <= 0
            label = "GO!" if go else str(hud.countdown)
            self.text(label, w / 2, h * 0.4, 180, GREEN if go else AMBER, "mc", shadow=True)
        if hud.wrong_way:
            flash = 0.6 + 0.4 * abs(np.sin(time_s * 5.0))
            self.text("WRONG WAY", w / 2, h * 0.22, 64, (*RED[:3], flash), "mc", shadow=True)
        if hud.surface_warning:
            self.text(hud.surface_warning, w / 2, h * 0.3, 44, ICE, "mc", shadow=True)
        if hud.medals:
            self._medal_row(hud.medals, w, h, k)
        if hud.replay:
            self._replay_bar(hud, w, h, k)
        if hud.editor is not None:  # under the menu and the help
            draw_panel(self, hud.editor, size)
        if hud.piece is not None:
            draw_piece_panel(self, hud.piece, size)
        if hud.browser or hud.settings or hud.results:
            from .menu_screens import draw_screens

            draw_screens(self, hud, w, h, k)
        if hud.menu:
            self._menu(hud, w, h, k)
        if hud.help:
            self._help(hud, w, h, k)

    def _medal_row(self, medals: list[tuple[str, float]], w, h, k: float) -> None:
        """The times to beat, in a row under the countdown: AUTHOR, GOLD, SILVER, BRONZE."""
        cells = [(label, format_time(t)) for label, t in medals]
        cw = max(self.text_width(f"{a}  {b}", 20) for a, b in cells) + 28 * k
        y = h * 0.62
        x = w / 2 - cw * len(cells) / 2
        self.panel(x - 10 * k, y - 22 * k, cw * len(cells) + 20 * k, 44 * k, radius=22 * k)
        for i, (label, time_text) in enumerate(cells):
            cx = x + cw * i + 14 * k
            self.text(label, cx, y, 16, MEDAL_COLORS.get(label, DIM), "ml")
            self.text(time_text, cx + cw - 28 * k, y, 20, WHITE, "mr")

    def _replay_bar(self, hud: Hud, w, h, k: float) -> None:
        """A replay's time line, bottom centre above the status line: play state, time, length,
        speed and camera over a bar filled to where the replay is."""
        bar = hud.replay
        pw, ph = min(w * 0.5, 640 * k), 62 * k
        x, y = w / 2 - pw / 2, h - ph - 20 * k - (30 * k if hud.status else 0)
        self.panel(x, y, pw, ph)
        state = "PAUSED" if bar.paused else "REPLAY"
        self.text(state, x + 16 * k, y + 20 * k, 18, AMBER if bar.paused else GREEN, "ml")
        times = f"{format_time(bar.time)} / {format_time(bar.duration)}"
        self.text(times, w / 2, y + 20 * k, 18, WHITE, "mc")
        self.text(f"{bar.speed:g}x  {bar.camera}", x + pw - 16 * k, y + 20 * k, 18, DIM, "mr")
        by, bw, bh = y + ph - 22 * k, pw - 32 * k, 10 * k
        self.panel(x + 16 * k, by, bw, bh, (0.0, 0.0, 0.0, 0.5), radius=bh / 2)
        done = min(max(bar.time / bar.duration, 0.0), 1.0) if bar.duration > 0 else 0.0
        if done > 0.0:
            self.panel(x + 16 * k, by, max(bh, bw * done), bh, AMBER, radius=bh / 2)

    def _race_panel(self, hud: Hud, k: float) -> None:
        rows = []  # (text, size, colour, right text, right colour, middle text, middle colour)
        if hud.lap is not None:
            lap = f"LAP {hud.lap}" + (f" / {hud.laps}" if hud.laps else "")
            rows.append((lap, 22, AMBER, None, None, None, None))
        if hud.lap_time is not None:
            rows.append((format_time(hud.lap_time), 46, WHITE, None, None, None, None))
        if hud.best_lap is not None or hud.last_lap is not None:
            rows.append(("BEST", 18, DIM, format_time(hud.best_lap), WHITE, None, None))
            rows.append(("LAST", 18, DIM, format_time(hud.last_lap), WHITE, hud.medal,
                         MEDAL_COLORS.get(hud.medal, DIM)))  # fmt: skip
        splits = hud.splits[-6:]
        if any(sp.diff is not None or sp.diff_previous is not None for sp in splits):
            rows.append(("", 14, DIM, "best", DIM, "last lap", DIM))
        for sp in splits:
            rows.append((f"{sp.label}  {format_time(sp.time)}", 18, WHITE,
                         *_diff_text(sp.diff), *_diff_text(sp.diff_previous)))  # fmt: skip
        if not rows:
            return
        x, y, pw = 20 * k, 20 * k, 330 * k
        heights = [r[1] * 1.12 * k for r in rows]
        self.panel(x, y, pw, sum(heights) + 24 * k)
        y += 12 * k
        for (s, sz, col, right, rcol, mid, mcol), rh in zip(rows, heights, strict=True):
            if s:
                self.text(s, x + 16 * k, y + rh / 2, sz, col, "ml")
            if right:
                self.text(right, x + pw - 16 * k, y + rh / 2, sz, rcol, "mr")
            if mid:
                self.text(mid, x + pw - 96 * k, y + rh / 2, sz, mcol, "mr")
            y += rh

    def _speed(self, hud: Hud, w, h, k: float, time_s: float) -> None:
        if hud.speed is None and hud.engine_temp is None:
            return
        pw, ph = 250 * k, (138 if hud.engine_temp is not None else 96) * k
        x, y = w - pw - 20 * k, h - ph - 20 * k - (30 * k if hud.status else 0)
        self.panel(x, y, pw, ph)
        if hud.speed is not None:
            number, unit = speed_text(hud.speed, hud.speed_unit)
            self.text(number, x + pw - 82 * k, y + 56 * k, 78, WHITE, "br")
            self.text(unit, x + pw - 18 * k, y + 50 * k, 22, DIM, "br")
        if hud.engine_temp is None:
            return
        t = min(max(hud.engine_temp, 0.0), 1.0)
        by, bw, bh = y + ph - 34 * k, pw - 32 * k, 12 * k
        label, col = "HEAT", DIM  # the boost heats the engine: this is not engine power
        if hud.overheated:
            flash = 0.55 + 0.45 * abs(np.sin(time_s * 6.0))
            label, col = "OVERHEATED", (RED[0], RED[1], RED[2], flash)
        elif hud.boosting:
            label, col = "HEAT · BOOST", AMBER
        self.text(label, x + 16 * k, by - 6 * k, 16, col, "bl")
        self.text(f"{t * 100:.0f}%", x + pw - 16 * k, by - 6 * k, 16, DIM, "br")
        self.panel(x + 16 * k, by, bw, bh, (0.0, 0.0, 0.0, 0.5), radius=bh / 2)
        if t > 0.0:
            cool, hot = (0.25, 0.8, 0.95, 1.0), (1.0, 0.5 - 0.4 * t, 0.1, 1.0)
            mid = tuple(c0 + (c1 - c0) * t for c0, c1 in zip(cool, hot, strict=True))
            fw = max(bh, bw * t)
            self.panel(x + 16 * k, by, fw, bh, (cool, mid, mid, cool), radius=bh / 2)

    def _minimap(self, m: Minimap, w, k: float) -> None:
        """Top right: the track's outline as dots close enough to read as a line, the start
        line, the ghost and, on top, the car. A dark halo under the dots keeps the line clear
        over a bright sky without a panel (whose fill would cost a software renderer a
        millisecond a frame)."""
        side, pad = MINIMAP_SIDE * k, 12 * k
        x, y = w - side - 20 * k, 20 * k
        inner, origin = side - 2 * pad, np.array((x + pad, y + pad))
        dot = max(2.0, 3.0 * k)
        layout = (x, y, side, dot, self.atlas.generation)
        made = self._minimap_made
        if made is None or made[0] is not m.outline or made[1] != layout:
            blocks, self._blocks = self._blocks, []
            points = m.outline * inner + origin
            for size, color in ((1.7 * dot, (0.02, 0.03, 0.06, 0.5)), (dot, MINIMAP_LINE)):
                self._add(np.hstack((points - size / 2, points + size / 2)), self.atlas.white_uv,
                          color, size / 2)  # fmt: skip
            verts, self._blocks = self._vertices(), blocks
            if self._minimap_gpu is None:
                self._minimap_gpu = GpuMesh(verts, dynamic=True)
            else:
                self._minimap_gpu.upload(verts)
            self._minimap_made = (m.outline, layout)
        self._minimap_shown = True
        marks = ((m.start, 2.2, WHITE), (m.ghost, 3.2, GHOST), (m.car, 4.0, (0, 0, 0, 0.8)),
                 (m.car, 3.0, AMBER))  # fmt: skip
        for where, size, color in marks:
            if where is not None:
                cx, cy = np.asarray(where) * inner + origin
                r = size * dot / 2
                self.panel(cx - r, cy - r, 2 * r, 2 * r, color, radius=r)

    def _flush_minimap(self, size) -> None:
        """The minimap's outline as last made: one draw, nothing uploaded."""
        if not self._minimap_shown or self._minimap_gpu is None:
            return
        self._draw_overlay(self._minimap_gpu, size)

    def _draw_overlay(self, gpu, size) -> None:
        """Draw `gpu` (HUD vertices) over the frame: atlas texture, blended, no depth."""
        p = self.program.use()
        p.set_vec2("u_size", size)
        p.set_int("u_tex", 0)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.atlas.tex)
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
        gpu.bind()
        gpu.draw()
        GL.glDisable(GL.GL_BLEND)
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_DEPTH_TEST)

    def _menu(self, hud: Hud, w, h, k: float) -> None:
        """The panel hugs its text up to menu_layout's widest; rows sit where the layout says
        (the dialog maps clicks with the same layout). A title too wide shrinks, then wraps
        onto two lines, then is elided; an item shrinks, then loses its middle."""
        m = hud.menu
        lay = menu_layout((w, h), len(m.items))
        widest = max((self.text_width(s, ITEM_SIZE) for s in m.items), default=0.0)
        want = max(MIN_WIDTH * k, widest + 2 * ITEM_MARGIN * k,
                   self.text_width(m.title, TITLE_SIZE) + 2 * TITLE_MARGIN * k)  # fmt: skip
        pw = min(lay.max_width, want)
        x, y = w / 2 - pw / 2, lay.top
        self.menu_rect = (x, y, pw, lay.height)
        self.panel(0, 0, w, h, (0.0, 0.0, 0.0, 0.35), radius=0)
        self.panel(x, y, pw, lay.height, (0.04, 0.05, 0.08, 0.85), radius=14 * k)
        self.menu_title = title = self.fit(m.title, pw - 2 * TITLE_MARGIN * k, TITLE_SIZE,
                                           TITLE_FLOOR, 2)  # fmt: skip
        step = self._layout(title.lines[0], title.px / k)[2] * TITLE_LEADING
        for n, line in enumerate(title.lines):
            ty = y + TITLE_Y * k + (n - (len(title.lines) - 1) / 2) * step
            self.text(line, w / 2, ty, title.px / k, WHITE, "mc")
        for i, item in enumerate(m.items):
            iy = lay.row_y(i)
            fitted = self.fit(item, pw - 2 * ITEM_MARGIN * k, ITEM_SIZE, ITEM_FLOOR,
                              elide="middle")  # fmt: skip
            color = DIM
            if i == m.selected:
                r = ROW_HALF * k
                self.panel(x + 24 * k, iy - r, pw - 48 * k, 2 * r, (1.0, 0.76, 0.18, 0.9),
                           radius=r)  # fmt: skip
                color = (0.08, 0.08, 0.1, 1.0)
            self.text(fitted.lines[0], w / 2, iy, fitted.px / k, color, "mc")

    def _help(self, hud: Hud, w, h, k: float) -> None:
        rows = hud.help
        key_w = max(self.text_width(a, 20) for a, _ in rows)
        act_w = max(self.text_width(b, 20) for _, b in rows)
        line = 28 * k
        pw = key_w + act_w + 80 * k
        ph = line * len(rows) + 90 * k
        x, y = w / 2 - pw / 2, max(10 * k, h / 2 - ph / 2)
        self.panel(x, y, pw, ph, (0.04, 0.05, 0.08, 0.82), radius=14 * k)
        self.text("KEYS", w / 2, y + 34 * k, 30, WHITE, "mc")
        for i, (keys, action) in enumerate(rows):
            ry = y + 74 * k + line * i
            self.text(keys, x + 30 * k + key_w, ry, 20, AMBER, "mr")
            self.text(action, x + 50 * k + key_w, ry, 20, WHITE, "ml")

    def image(self, tex: int, x, y, w, h, radius: float = 0.0) -> None:
        """A textured quad (a GL texture, top row first) drawn over this frame's panels."""
        self._images.append((tex, (x, y, w, h, radius)))

    def _flush_images(self, size) -> None:
        """The textured quads: one upload, one draw per texture, with the panels' shader."""
        if not self._images:
            return
        blocks, self._blocks = self._blocks, []
        for _, (x, y, w, h, radius) in self._images:
            self._add((x, y, x + w, y + h), (0.0, 0.0, 1.0, 1.0), WHITE, min(radius, w / 2, h / 2))
        verts, self._blocks = self._vertices(), blocks
        if self._image_gpu is None:
            self._image_gpu = GpuMesh(verts, dynamic=True)
        else:
            self._image_gpu.upload(verts)
        p = self.program.use()
        p.set_vec2("u_size", size)
        p.set_int("u_tex", 0)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
        self._image_gpu.bind()
        for i, (tex, _) in enumerate(self._images):
            GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
            self._image_gpu.draw(first=6 * i, count=6)
        GL.glDisable(GL.GL_BLEND)
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_DEPTH_TEST)

    def _vertices(self) -> np.ndarray:
        q = np.concatenate(self._blocks)
        corner = np.array([(0, 0), (1, 0), (1, 1), (0, 0), (1, 1), (0, 1)], dtype=np.float64)
        color_of = np.array([0, 1, 2, 0, 2, 3])  # corners tl, tr, br, bl
        x0, y0, x1, y1 = (q[:, i, None] for i in range(4))
        w, h = x1 - x0, y1 - y0
        v = np.empty((len(q), 6), dtype=VERTEX)
        v["pos"] = np.stack((x0 + corner[:, 0] * w, y0 + corner[:, 1] * h), -1)
        v["uv"] = np.stack(
            (
                q[:, 4, None] + corner[:, 0] * (q[:, 6, None] - q[:, 4, None]),
                q[:, 5, None] + corner[:, 1] * (q[:, 7, None] - q[:, 5, None]),
            ),
            -1,
        )
        colors = q[:, 9:].reshape(-1, 4, 4)[:, color_of]
        v["color"] = np.round(np.clip(colors, 0, 1) * 255).astype(np.uint8)
        v["box"] = np.concatenate((np.stack(((corner[:, 0] - 0.5) * w, (corner[:, 1] - 0.5) * h),
                                            -1),
                                   np.broadcast_to(np.stack((w / 2, h / 2), -1), (len(q), 6, 2))),
                                  -1)  # fmt: skip
        v["radius"] = q[:, 8, None]
        return v.reshape(-1)

    def _flush(self, size) -> None:
        if not self._blocks:
            return
        self.gpu.upload(self._vertices())
        self._draw_overlay(self.gpu, size)

    def delete(self) -> None:
        self.atlas.delete()
        self.gpu.delete()
        self.program.delete()
        self.thumbnails.delete()
        if self._image_gpu is not None:
            self._image_gpu.delete()
        if self._minimap_gpu is not None:
            self._minimap_gpu.delete()
