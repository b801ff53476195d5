"""The window and its OpenGL 3.3 core context behind one small interface (moderngl-window's
shape): one backend class per kind of window, chosen by `open_window`.

    WindowedBackend   a real window: vsync, F11 full screen      (gforce.window.windowed)
    OffscreenBackend  no display: SDL offscreen + EGL, paced like a driver (gforce.window.offscreen)

Both open the context the same way (gforce.window.context) and turn pygame events into input
intents in the same place (gforce.window.events). Nothing is imported until a window opens,
so code that never opens one (`gforce check`, `gforce drive`) never loads pygame or OpenGL.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

    from gforce.intents import InputState, Intent

    from .context import ContextInfo


class WindowBackend:
    """One window with a current OpenGL 3.3 core context. Subclasses open it; this holds what
    every kind of window does the same way.

    Attributes: `software` (a CPU rasteriser: draw less), `renderer_name`, `gl_version`,
    `samples` (MSAA the context has), `title`, `fullscreen`, `offscreen`, `vsync`.
    """

    offscreen = False
    fullscreen = False
    vsync = False

    def __init__(self, info: ContextInfo, title: str):
        import pygame

        from .events import EventTranslator

        self._pg = pygame
        self.renderer_name = info.renderer_name
        self.gl_version = info.gl_version
        self.software = info.software
        self.samples = info.samples
        self._events = EventTranslator()
        self.set_title(title)

    @property
    def size(self) -> tuple[int, int]:
        """The drawable size in pixels (it follows the user resizing the window)."""
        w, h = self._pg.display.get_window_size()
        return int(w), int(h)

    def poll(self, state: InputState) -> list[Intent]:
        """Drain the window's events: update `state` (held keys, modifiers, pointer, pads) and
        return the intents in the order they happened."""
        return self._events.translate(self._pg.event.get(), state, self.size)

    def rumble(self, strength: float, ms: int) -> bool:
        """Shake the gamepads that have motors (0..1 for ms milliseconds); False when none did."""
        return self._events.rumble(strength, ms)

    def set_title(self, title: str) -> None:
        self.title = title
        self._pg.display.set_caption(title)

    def toggle_fullscreen(self) -> None:
        """Switch between a window and the desktop-sized full screen (where there is one)."""

    def set_fullscreen(self, on: bool) -> None:
        if on != self.fullscreen:
            self.toggle_fullscreen()

    def resize(self, size: tuple[int, int]) -> None:
        """Give the window this size (in full screen: the size it has when it leaves it). An
        offscreen window keeps its first size: SDL's offscreen surface cannot grow."""

    def set_vsync(self, on: bool) -> None:
        """Wait for the display's refresh to show a frame (where there is a display)."""

    def set_multisample(self, on: bool) -> None:
        """Anti-aliasing on or off, live, in a context that has samples (only a new context
        can get samples: see gforce.window.context)."""
        if self.samples:
            from gforce.gfx.gl import load_gl

            GL = load_gl()
            (GL.glEnable if on else GL.glDisable)(GL.GL_MULTISAMPLE)

    def swap(self) -> None:
        """Show the frame just drawn."""
        self._pg.display.flip()

    def read_pixels(self) -> np.ndarray:
        """The frame drawn so far as (H, W, 3) uint8, top row first."""
        from .context import read_pixels

        return read_pixels(self.size)

    def save_screenshot(self, path) -> Path:
        """Save the frame drawn so far as PNG, atomically (gforce.files.write_atomic); returns
        the path. Raises WriteError (one line) when it cannot be written."""
        import io

        from gforce.files import write_atomic

        pixels = self.read_pixels()
        h, w = pixels.shape[:2]
        png = io.BytesIO()
        self._pg.image.save(self._pg.image.frombuffer(pixels.tobytes(), (w, h), "RGB"), png,
                            "shot.png")  # fmt: skip
        return write_atomic(Path(path), png.getvalue())

    def close(self) -> None:
        self._events.close()
        self._pg.display.quit()


def open_window(size=(1280, 720), fullscreen: bool = False, offscreen: bool = False,
                title: str = "GForce", vsync: bool | None = None,
                samples: int | None = None) -> WindowBackend:  # fmt: skip
    """Open a window with a GL 3.3 core context.

    offscreen: no display (tests, benchmarks, `--offscreen`); fullscreen is then ignored.
    vsync: None means on for a visible window and off offscreen (nothing to sync to).
    samples: MSAA samples; None picks 4 on a GPU and none on a software renderer.
    Raises pygame.error (or an OpenGL/EGL error) when no such window can be opened.
    """
    size = (int(size[0]), int(size[1]))
    if offscreen:
        from .offscreen import OffscreenBackend

        return OffscreenBackend(size, title=title, samples=samples)
    from .windowed import WindowedBackend

    return WindowedBackend(size, fullscreen=fullscreen, title=title,
                           vsync=True if vsync is None else vsync, samples=samples)  # fmt: skip
