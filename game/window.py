"""The window and its OpenGL 3.3 core context, behind one small interface.

`Window(offscreen=True)` renders without a display (tests, benchmarks, `--offscreen`): SDL's
offscreen video driver with EGL, and SDL's dummy audio driver. OpenGL is imported only inside
this module's methods, so code that never opens a window (`gforce drive`) never loads it.
"""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

import numpy as np

SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "swiftshader", "software")


def prepare_offscreen() -> None:
    """Select the headless SDL drivers and PyOpenGL's EGL platform (before pygame/OpenGL)."""
    if "OpenGL.GL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") != "egl":
        raise RuntimeError("OpenGL.GL was imported before the offscreen window was created; "
                           "headless rendering needs PYOPENGL_PLATFORM=egl set first")  # fmt: skip
    os.environ["SDL_VIDEODRIVER"] = "offscreen"
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


def _no_sound_device() -> bool:
    """True on Linux when there is plainly no sound device or sound server (a container):
    trying the mixer there only makes ALSA print errors."""
    if not sys.platform.startswith("linux") or os.environ.get("SDL_AUDIODRIVER"):
        return False
    run = Path(os.environ.get("XDG_RUNTIME_DIR", "/nonexistent"))
    servers = [run / "pulse" / "native", run / "pipewire-0"]
    return not (Path("/dev/snd").exists() or os.environ.get("PULSE_SERVER")
                or any(p.exists() for p in servers))  # fmt: skip


def init_audio() -> bool:
    """Start the mixer if a sound device exists; the game runs silently otherwise."""
    if _no_sound_device():
        return False
    import pygame

    try:
        pygame.mixer.init()
    except pygame.error:
        return False
    return pygame.mixer.get_init() is not None


class Window:
    def __init__(self, size=(1280, 720), fullscreen=False, offscreen=False, title="GForce",
                 vsync=False, samples: int | None = None):  # fmt: skip
        """samples: MSAA samples; None picks 4 on a GPU and none on a software renderer,
        where 4x MSAA costs about as much as shading the whole frame again."""
        if offscreen:
            prepare_offscreen()
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        self._pg = pygame
        self.offscreen = offscreen
        self._fence = None
        self.fullscreen = fullscreen
        self.vsync = vsync
        self._windowed_size = (int(size[0]), int(size[1]))
        pygame.display.init()
        pygame.font.init()
        pygame.joystick.init()
        self._open(4 if samples is None else samples)
        self.renderer_name = self._gl_string("GL_RENDERER")
        self.gl_version = self._gl_string("GL_VERSION")
        self.software = any(s in self.renderer_name.lower() for s in SOFTWARE_RENDERERS)
        if samples is None and self.software and self.samples:
            # The context is new and holds nothing yet: reopen it without multisampling.
            pygame.display.quit()
            pygame.display.init()
            self._open(0)
        self.set_title(title)
        self.audio = False if offscreen else init_audio()

    # --- context ------------------------------------------------------------------------------
    def _attributes(self, samples: int) -> None:
        pg = self._pg
        pg.display.gl_set_attribute(pg.GL_CONTEXT_MAJOR_VERSION, 3)
        pg.display.gl_set_attribute(pg.GL_CONTEXT_MINOR_VERSION, 3)
        pg.display.gl_set_attribute(pg.GL_CONTEXT_PROFILE_MASK, pg.GL_CONTEXT_PROFILE_CORE)
        pg.display.gl_set_attribute(pg.GL_CONTEXT_FLAGS, pg.GL_CONTEXT_FORWARD_COMPATIBLE_FLAG)
        pg.display.gl_set_attribute(pg.GL_DEPTH_SIZE, 24)
        pg.display.gl_set_attribute(pg.GL_MULTISAMPLEBUFFERS, 1 if samples else 0)
        pg.display.gl_set_attribute(pg.GL_MULTISAMPLESAMPLES, samples)

    def _flags(self) -> int:
        pg = self._pg
        flags = pg.OPENGL | pg.DOUBLEBUF | pg.RESIZABLE
        if self.fullscreen and not self.offscreen:
            flags |= pg.FULLSCREEN
        return flags

    def _mode_size(self) -> tuple[int, int]:
        if self.fullscreen and not self.offscreen:
            sizes = self._pg.display.get_desktop_sizes()
            if sizes:
                return sizes[0]
        return self._windowed_size

    def _open(self, samples: int) -> None:
        pg = self._pg
        for n in dict.fromkeys((samples, 2 if samples > 2 else 0, 0)):  # fall back step by step
            self._attributes(n)
            try:
                self._set_mode()
            except pg.error:
                if n == 0:
                    raise
                continue
            self.samples = n
            return

    def _set_mode(self) -> None:
        pg = self._pg
        try:
            with warnings.catch_warnings():  # pygame warns when the driver has no vsync
                warnings.simplefilter("ignore")
                pg.display.set_mode(self._mode_size(), self._flags(),
                                    vsync=1 if self.vsync else 0)  # fmt: skip
        except pg.error:
            if not self.vsync:
                raise
            pg.display.set_mode(self._mode_size(), self._flags())  # no vsync on this driver

    def _gl_string(self, name: str) -> str:
        from gforce.gfx.gl import load_gl

        GL = load_gl()
        value = GL.glGetString(getattr(GL, name))
        return value.decode(errors="replace") if value else ""

    # --- interface ----------------------------------------------------------------------------
    @property
    def size(self) -> tuple[int, int]:
        return tuple(self._pg.display.get_window_size())

    def set_title(self, title: str) -> None:
        self.title = title
        self._pg.display.set_caption(title)

    def toggle_fullscreen(self) -> None:
        """F11: switch between a window and the desktop-sized full screen."""
        if self.offscreen:
            return
        pg = self._pg
        if not self.fullscreen:
            self._windowed_size = self.size
        self.fullscreen = not self.fullscreen
        try:
            pg.display.toggle_fullscreen()
        except pg.error:
            self._set_mode()  # pygame 2 keeps the GL context across set_mode

    def events(self) -> list:
        """This frame's pygame events (a resized window needs no action: size follows it)."""
        return self._pg.event.get()

    def swap(self) -> None:
        self._pg.display.flip()
        if self.offscreen:
            self._pace()

    def _pace(self) -> None:
        """No display paces an offscreen window, so pace it like a driver with one frame in
        flight: wait for the previous frame to be drawn, then let this one draw while the
        game works out the next (frame times are then real, and CPU and GPU overlap)."""
        from gforce.gfx.gl import load_gl

        GL = load_gl()
        if self._fence is not None:
            GL.glClientWaitSync(self._fence, GL.GL_SYNC_FLUSH_COMMANDS_BIT, 2_000_000_000)
            GL.glDeleteSync(self._fence)
        self._fence = GL.glFenceSync(GL.GL_SYNC_GPU_COMMANDS_COMPLETE, 0)

    def read_pixels(self) -> np.ndarray:
        """The frame drawn so far as (H, W, 3) uint8, top row first."""
        from gforce.gfx.gl import load_gl

        GL = load_gl()
        w, h = self.size
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1].copy()

    def save_screenshot(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        pixels = self.read_pixels()
        surface = self._pg.image.frombuffer(pixels.tobytes(), (pixels.shape[1], pixels.shape[0]),
                                            "RGB")  # fmt: skip
        self._pg.image.save(surface, str(path))
        return path

    def close(self) -> None:
        self._pg.display.quit()
