"""A grass plane at the world's ground height, following the camera out to the haze.

It is a disc of rings around the eye, dense near it and sparse far away, so the fog can be
computed per vertex (the pixel shader is one texture read); the texture is anchored to the
world, so moving the disc with the camera does not slide the grass.

The ground is a backdrop: drawn after everything else but the sky, at one depth just in front
of the sky's, so it fills only pixels nothing else covers. Seen from above, a plane hides only
what lies below it, and the only things there are a road the editor lowered under the ground
(which stays put while editing, world.py): that road shows, as if in a cutting, instead of
vanishing. The depth test still rejects covered pixels before they are shaded.
"""

from __future__ import annotations

import numpy as np

from .buffers import GpuMesh
from .gl import GL
from .shaders import Program
from .textures import GRASS_PERIOD

SECTORS = 32
# Ring radii as fractions of the far distance: dense near the eye, where the disc is seen
# closely, and spaced so the fog between neighbouring rings stays close to linear.
RINGS = (0.0, 0.003, 0.007, 0.013, 0.027, 0.047, 0.08, 0.133, 0.213, 0.333, 0.5, 0.75, 1.0)
# Window depth of every ground pixel: in front of the sky (1.0), behind anything nearer than
# about 98 % of the far distance (24-bit depth, near 0.25 m, far 1500 m), where fog is total.
BACKDROP_DEPTH = 1.0 - 2.0**-18


def disc_mesh(far: float = 1.0, rings=RINGS, sectors: int = SECTORS):
    """Vertices (xz offsets) and counter-clockwise (seen from above) triangles of the disc."""
    radii = np.asarray(rings) * far
    a = np.linspace(0.0, 2.0 * np.pi, sectors, endpoint=False)
    ring = np.stack((np.cos(a), np.sin(a)), -1)
    xz = np.concatenate([np.zeros((1, 2))] + [ring * r for r in radii[1:]])
    verts = np.empty(len(xz), dtype=[("xz", np.float32, 2)])
    verts["xz"] = xz
    j = np.arange(sectors)
    tris = [np.stack((np.zeros(sectors, int), 1 + (j + 1) % sectors, 1 + j), -1)]
    for i in range(len(radii) - 2):
        a0, b0 = 1 + i * sectors + j, 1 + i * sectors + (j + 1) % sectors
        a1, b1 = a0 + sectors, b0 + sectors
        tris += [np.stack((a0, b0, a1), -1), np.stack((b0, b1, a1), -1)]
    return verts, np.concatenate(tris).astype(np.uint32)


class GroundRenderer:
    def __init__(self, textures):
        self.textures = textures
        self.program = Program("ground")
        self.gpu = GpuMesh(*disc_mesh())
        self._far = 1.0
        self.height = 0.0

    def set_height(self, y: float) -> None:
        self.height = y

    def draw(self, eye, far: float) -> None:
        if eye[1] < self.height:
            return  # under the ground (an editor camera can go there): show the sky
        if abs(far - self._far) > 1e-3 * far:
            self.gpu.upload(*disc_mesh(far))
            self._far = far
        p = self.program.use()
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.textures.grass)
        p.set_int("u_tex", 0)
        p.set_vec3("u_center", (float(eye[0]), self.height, float(eye[2])))
        p.set_float("u_period", GRASS_PERIOD)
        self.gpu.bind()
        GL.glDepthRange(BACKDROP_DEPTH, BACKDROP_DEPTH)
        self.gpu.draw()
        GL.glDepthRange(0.0, 1.0)

    def delete(self) -> None:
        self.gpu.delete()
        self.program.delete()
