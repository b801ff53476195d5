"""The sky: a dome with the gradient shaded per vertex, far hills on the horizon, and the sun
as a small glowing quad.

Both are drawn after everything opaque, on the far plane with depth test LEQUAL and no depth
write, so only pixels that nothing else covers are shaded.
"""

from __future__ import annotations

import numpy as np

from .buffers import GpuMesh
from .gl import GL
from .shaders import Program

# Latitudes (degrees), dense around the horizon where the gradient changes fastest.
LATITUDES = (-90, -30, -8, -1.5, 0, 1.5, 5, 11, 20, 32, 50, 70, 90)
SECTORS = 32
SUN_SIZE = 0.1  # half size of the sun quad (about 6 degrees across)


VERTEX = np.dtype([("dir", np.float32, 3), ("land", np.float32)])
HILLS = (0.36, 0.45, 0.42)  # far hills, seen through the haze
HILL_SECTORS = 160


def _directions(lat_deg: np.ndarray, lon: np.ndarray) -> np.ndarray:
    la, lo = np.broadcast_arrays(np.radians(lat_deg), lon)
    return np.stack((np.cos(la) * np.cos(lo), np.sin(la), np.cos(la) * np.sin(lo)), -1)


def _grid(rows: int, cols: int, closed: bool) -> np.ndarray:
    """Triangles over a (rows, cols) vertex grid; columns wrap around when closed."""
    i = np.arange(rows - 1)[:, None]
    j = np.arange(cols if closed else cols - 1)[None, :]
    a = i * cols + j
    b = i * cols + (j + 1) % cols
    c, d = a + cols, b + cols
    return np.stack((np.stack((a, c, b), -1), np.stack((b, c, d), -1)), -2).reshape(-1, 3)


def hill_profile(sectors: int = HILL_SECTORS, seed: int = 5) -> np.ndarray:
    """Height of the far hills above the horizon (degrees) round the compass: a few
    overlapping ranges with a low valley here and there."""
    rng = np.random.default_rng(seed)
    lon = np.linspace(0.0, 2.0 * np.pi, sectors, endpoint=False)
    h = np.zeros(sectors)
    for k, amp in ((2, 1.2), (3, 0.9), (5, 0.7), (9, 0.45), (17, 0.25), (31, 0.12)):
        h += amp * np.sin(k * lon + rng.uniform(0, 2 * np.pi))
    return np.clip(1.4 + h, 0.25, None)


def dome_mesh(latitudes=LATITUDES, sectors: int = SECTORS) -> tuple[np.ndarray, np.ndarray]:
    """The sky dome, then the hills (drawn after it in the same call, so they cover it)."""
    lon = np.linspace(0.0, 2.0 * np.pi, sectors, endpoint=False)
    lat = np.asarray(latitudes, dtype=np.float64)
    dome = _directions(lat[:, None], lon[None, :]).reshape(-1, 3)
    tris = [_grid(len(lat), sectors, True)]
    hl = np.linspace(0.0, 2.0 * np.pi, HILL_SECTORS, endpoint=False)
    top = hill_profile()
    hills = np.concatenate((_directions(np.full(HILL_SECTORS, -2.0), hl),
                            _directions(top, hl)))  # fmt: skip
    tris.append(_grid(2, HILL_SECTORS, True) + len(dome))
    verts = np.empty(len(dome) + len(hills), dtype=VERTEX)
    verts["dir"] = np.concatenate((dome, hills))
    verts["land"] = np.concatenate((np.zeros(len(dome)), np.full(HILL_SECTORS, 0.22),
                                    0.32 + 0.1 * top / top.max()))  # fmt: skip
    return verts, np.concatenate(tris).astype(np.uint32)


class SkyRenderer:
    def __init__(self):
        self.program = Program("sky")
        self.sun_program = Program("sun")
        self.dome = GpuMesh(*dome_mesh())
        quad = np.empty(4, dtype=[("corner", np.float32, 2)])
        quad["corner"] = [(-1, -1), (1, -1), (-1, 1), (1, 1)]
        self.sun = GpuMesh(quad)

    def draw(self) -> None:
        GL.glDepthFunc(GL.GL_LEQUAL)
        GL.glDepthMask(GL.GL_FALSE)
        GL.glDisable(GL.GL_CULL_FACE)  # the eye is inside the dome: no winding to rely on
        p = self.program.use()
        p.set_vec3("u_hills", HILLS)
        self.dome.bind()
        self.dome.draw()
        p = self.sun_program.use()
        p.set_float("u_size", SUN_SIZE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(GL.GL_ONE, GL.GL_ONE)
        self.sun.bind()
        self.sun.draw(GL.GL_TRIANGLE_STRIP)
        GL.glDisable(GL.GL_BLEND)
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glDepthFunc(GL.GL_LESS)

    def delete(self) -> None:
        self.dome.delete()
        self.sun.delete()
        self.program.delete()
        self.sun_program.delete()
