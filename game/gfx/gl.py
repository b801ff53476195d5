"""OpenGL.GL, imported on first use.

PyOpenGL picks its platform (GLX, EGL, ...) when OpenGL.GL is first imported, and headless
rendering needs EGL. Deferring the import until the first GL call lets `game.window.Window`
set PYOPENGL_PLATFORM even when the renderer modules were imported before the window existed.
"""

from __future__ import annotations

import importlib


class _LazyGL:
    def __getattr__(self, name: str):
        value = getattr(importlib.import_module("OpenGL.GL"), name)
        setattr(self, name, value)  # later lookups are plain attribute reads
        return value


GL = _LazyGL()
