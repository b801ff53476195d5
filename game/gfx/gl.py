"""OpenGL.GL, imported on first use.

PyOpenGL picks its platform (GLX, EGL, ...) when OpenGL.GL is first imported, and headless
rendering needs EGL. Deferring the import until the first GL call lets `gforce.window.open_window`
set PYOPENGL_PLATFORM even when the renderer modules were imported before the window existed.

PyOpenGL checks glGetError after every call unless told not to; with a few hundred calls a
frame that costs about half a millisecond, so it is off unless GFORCE_GL_DEBUG=1 (shader
compile and link errors are checked either way).
"""

from __future__ import annotations

import importlib
import os
import sys


def load_gl():
    """The OpenGL.GL module, configured (the first import decides for the whole process)."""
    if "OpenGL.GL" not in sys.modules:
        import OpenGL

        OpenGL.ERROR_CHECKING = os.environ.get("GFORCE_GL_DEBUG") == "1"
    return importlib.import_module("OpenGL.GL")


class _LazyGL:
    def __getattr__(self, name: str):
        value = getattr(load_gl(), name)
        setattr(self, name, value)  # later lookups are plain attribute reads
        return value


GL = _LazyGL()
