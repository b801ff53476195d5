"""The per-frame uniform buffer (the `Frame` block in shaders/common.glsl)."""

from __future__ import annotations

import math

import numpy as np

from . import mat
from .gl import GL
from .scene import Environment
from .shaders import FRAME_BINDING

_FLOATS = 16 * 2 + 4 * 9  # two mat4 and nine vec4, std140 (all 16-byte aligned)


def fog_far(env: Environment) -> float:
    """Distance where the haze is 99.5 % opaque: nothing beyond it needs drawing."""
    return env.fog_distance * math.sqrt(-math.log(0.005))


class FrameUniforms:
    def __init__(self):
        self.ubo = GL.glGenBuffers(1)
        GL.glBindBuffer(GL.GL_UNIFORM_BUFFER, self.ubo)
        GL.glBufferData(GL.GL_UNIFORM_BUFFER, _FLOATS * 4, None, GL.GL_DYNAMIC_DRAW)
        GL.glBindBufferBase(GL.GL_UNIFORM_BUFFER, FRAME_BINDING, self.ubo)
        self._data = np.zeros(_FLOATS, dtype=np.float32)

    def upload(self, view_proj, eye, env: Environment, size, time_s: float, far: float) -> None:
        d = self._data
        d[0:16] = np.asarray(view_proj, dtype=np.float32).reshape(-1)
        d[16:32] = mat.inverse(view_proj).reshape(-1)
        sun = np.asarray(env.sun_dir, dtype=np.float64)
        sun = sun / np.linalg.norm(sun)
        vec4s = [(*eye, time_s), (*sun, 0.0), (*env.sun_color, 1.0), (*env.zenith, 1.0),
                 (*env.horizon, 1.0), (*env.ambient_sky, 1.0), (*env.ambient_ground, 1.0),
                 (1.0 / env.fog_distance, far, 0.0, 0.0),
                 (size[0], size[1], 1.0 / size[0], 1.0 / size[1])]  # fmt: skip
        d[32:] = np.asarray(vec4s, dtype=np.float32).reshape(-1)
        GL.glBindBufferBase(GL.GL_UNIFORM_BUFFER, FRAME_BINDING, self.ubo)
        GL.glBufferSubData(GL.GL_UNIFORM_BUFFER, 0, d.nbytes, d)

    def delete(self) -> None:
        GL.glDeleteBuffers(1, [self.ubo])
