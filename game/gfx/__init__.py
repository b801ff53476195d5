"""Rendering library: window-independent OpenGL 3.3 core drawing of the track, car, sky and HUD.

Nothing here imports OpenGL at import time (see gl.py), so the camera and matrix helpers work
headless and the Window can choose PyOpenGL's platform first.
"""
