"""A window without a display: SDL's offscreen video driver with an EGL context.

For tests, benchmarks and `--offscreen`. Nothing paces an offscreen window (there is no
vblank), so swap() paces it the way a driver does with one frame in flight.
"""

from __future__ import annotations

import os
import sys

import pygame

from . import WindowBackend
from .context import open_context, set_mode, start_pygame


def prepare_offscreen() -> None:
    """Select SDL's offscreen video driver, the dummy audio driver and PyOpenGL's EGL platform.

    Must run before OpenGL.GL is first imported: PyOpenGL picks its platform then, for good."""
    if "OpenGL.GL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") != "egl":
        raise RuntimeError("OpenGL.GL was imported before the offscreen window was created; "
                           "headless rendering needs PYOPENGL_PLATFORM=egl set first")  # fmt: skip
    os.environ["SDL_VIDEODRIVER"] = "offscreen"
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


class OffscreenBackend(WindowBackend):
    offscreen = True

    def __init__(self, size: tuple[int, int], title: str = "GForce", samples: int | None = None):
        prepare_offscreen()
        start_pygame()
        flags = pygame.OPENGL | pygame.DOUBLEBUF | pygame.RESIZABLE
        info = open_context(lambda: set_mode(size, flags, vsync=False), samples)
        self._fence = None
        super().__init__(info, title)

    def swap(self) -> None:
        super().swap()
        self._pace()

    def _pace(self) -> None:
        """Wait for the previous frame to be drawn, then let this one draw while the game works
        out the next: frame times are then real, and CPU and GPU overlap."""
        from gforce.gfx.gl import load_gl

        GL = load_gl()
        if self._fence is not None:
            GL.glClientWaitSync(self._fence, GL.GL_SYNC_FLUSH_COMMANDS_BIT, 2_000_000_000)
            GL.glDeleteSync(self._fence)
        self._fence = GL.glFenceSync(GL.GL_SYNC_GPU_COMMANDS_COMPLETE, 0)

    def close(self) -> None:
        self._fence = None  # it belongs to the context that is going away
        super().close()
