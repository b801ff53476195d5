"""The OpenGL 3.3 core context, opened the same way for every backend.

pygame and SDL are started here; OpenGL is imported only once a context exists (through
gforce.gfx.gl), so PyOpenGL picks the platform the backend chose (EGL when offscreen).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass

SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "swiftshader", "software")
GPU_SAMPLES = 4  # MSAA on a GPU; none on a software renderer, where 4x costs a second frame


@dataclass(frozen=True)
class ContextInfo:
    renderer_name: str  # GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    gl_version: str  # GL_VERSION
    software: bool  # a CPU rasteriser (Mesa llvmpipe and the like)
    samples: int  # MSAA samples the context really has (0: none)


def start_pygame():
    """pygame with its display and font modules started; returns the module."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    pygame.display.init()
    pygame.font.init()
    return pygame


def set_mode(size: tuple[int, int], flags: int, vsync: bool) -> None:
    """pygame.display.set_mode with an OpenGL window; vsync is dropped where the driver has
    none (pygame then raises, or warns: the warning says nothing a player can act on)."""
    import pygame

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pygame.display.set_mode(size, flags, vsync=1 if vsync else 0)
    except pygame.error:
        if not vsync:
            raise
        pygame.display.set_mode(size, flags)


def open_context(open_mode: Callable[[], None], samples: int | None) -> ContextInfo:
    """Open the window through `open_mode` (which calls set_mode) with a GL 3.3 core context.

    samples: MSAA samples; None picks GPU_SAMPLES on a GPU and none on a software renderer.
    Asking for more samples than the driver offers falls back to 2, then to none.
    """
    import pygame

    info = _describe(_open_with_samples(open_mode, 0 if samples is None else samples))
    if samples is None and not info.software:
        # Which renderer it is shows only once a context exists. Software renderers (the
        # slow case: every CI machine) keep this first one; a GPU gets MSAA by reopening
        # while the context is new and holds nothing.
        pygame.display.quit()
        pygame.display.init()
        info = _describe(_open_with_samples(open_mode, GPU_SAMPLES))
    return info


def _attributes(samples: int) -> None:
    import pygame as pg

    pg.display.gl_set_attribute(pg.GL_CONTEXT_MAJOR_VERSION, 3)
    pg.display.gl_set_attribute(pg.GL_CONTEXT_MINOR_VERSION, 3)
    pg.display.gl_set_attribute(pg.GL_CONTEXT_PROFILE_MASK, pg.GL_CONTEXT_PROFILE_CORE)
    pg.display.gl_set_attribute(pg.GL_CONTEXT_FLAGS, pg.GL_CONTEXT_FORWARD_COMPATIBLE_FLAG)
    pg.display.gl_set_attribute(pg.GL_DEPTH_SIZE, 24)
    pg.display.gl_set_attribute(pg.GL_MULTISAMPLEBUFFERS, 1 if samples else 0)
    pg.display.gl_set_attribute(pg.GL_MULTISAMPLESAMPLES, samples)


def _open_with_samples(open_mode: Callable[[], None], samples: int) -> int:
    """Open with `samples`, else 2, else none; returns the samples the window got."""
    import pygame

    for n in dict.fromkeys((samples, 2 if samples > 2 else 0)):
        if n == 0:
            break
        _attributes(n)
        try:
            open_mode()
        except pygame.error:
            continue
        return n
    _attributes(0)
    open_mode()  # the last resort: its error is the one to report
    return 0


def _describe(samples: int) -> ContextInfo:
    from gforce.gfx.gl import load_gl

    GL = load_gl()

    def text(name: int) -> str:
        value = GL.glGetString(name)
        return value.decode(errors="replace") if value else ""

    renderer = text(GL.GL_RENDERER)
    return ContextInfo(renderer_name=renderer, gl_version=text(GL.GL_VERSION),
                       software=any(s in renderer.lower() for s in SOFTWARE_RENDERERS),
                       samples=samples)  # fmt: skip


def read_pixels(size: tuple[int, int]):
    """The frame drawn so far as (H, W, 3) uint8, top row first."""
    import numpy as np

    from gforce.gfx.gl import load_gl

    GL = load_gl()
    w, h = size
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    data = GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
    return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1].copy()
