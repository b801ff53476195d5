"""Editor overlays: round screen-facing markers and thick lines, rebuilt from plain data each
frame (a few thousand vertices at most) and blended over the scene. Parts hidden behind the
track are drawn again, dimmed, so a point under a bridge can still be found and picked."""

from __future__ import annotations

import numpy as np

from .buffers import GpuMesh
from .gl import GL
from .scene import Lines, Markers
from .shaders import Program

VERTEX = np.dtype([("pos", np.float32, 3), ("other", np.float32, 3), ("corner", np.float32, 2),
                   ("color", np.uint8, 4), ("size", np.float32)])  # fmt: skip
HIDDEN_ALPHA = 0.3
_QUAD = np.array([(-1, -1), (1, -1), (1, 1), (-1, -1), (1, 1), (-1, 1)], dtype=np.float32)


def _rgba(colors, n: int) -> np.ndarray:
    c = np.asarray(colors, dtype=np.float64)
    c = np.broadcast_to(c, (n, c.shape[-1])) if c.ndim == 1 else c
    if c.shape[1] == 3:
        c = np.hstack((c, np.ones((n, 1))))
    return np.clip(np.round(c * 255), 0, 255).astype(np.uint8)


def marker_vertices(m: Markers) -> np.ndarray:
    p = np.asarray(m.positions, dtype=np.float32).reshape(-1, 3)
    n = len(p)
    v = np.empty(n * 6, dtype=VERTEX)
    v["pos"] = v["other"] = np.repeat(p, 6, axis=0)
    v["corner"] = np.tile(_QUAD, (n, 1))
    v["color"] = np.repeat(_rgba(m.colors, n), 6, axis=0)
    v["size"] = np.repeat(np.broadcast_to(np.asarray(m.size, dtype=np.float32), (n,)), 6)
    return v


def line_vertices(lines: Lines) -> np.ndarray:
    p = np.asarray(lines.points, dtype=np.float32).reshape(-1, 3)
    if lines.pairs:
        a, b = p[0::2], p[1::2]
    else:
        if lines.closed and len(p) > 2:
            p = np.vstack((p, p[:1]))
        a, b = p[:-1], p[1:]
    n = len(a)
    # Per quad: (end, side) for 6 vertices; the far end's side is negated because its
    # direction is taken towards the near end.
    ends = np.array([0, 0, 1, 0, 1, 1])
    sides = np.array([-1, 1, 1, -1, 1, -1], dtype=np.float32)
    v = np.empty(n * 6, dtype=VERTEX)
    at_b = np.tile(ends, n).astype(bool)
    aa, bb = np.repeat(a, 6, axis=0), np.repeat(b, 6, axis=0)
    v["pos"] = np.where(at_b[:, None], bb, aa)
    v["other"] = np.where(at_b[:, None], aa, bb)
    side = np.tile(sides, n)
    v["corner"] = np.column_stack((np.where(at_b, -side, side), np.where(at_b, 1.0, -1.0)))
    v["color"] = np.repeat(_rgba(lines.color, n), 6, axis=0)
    v["size"] = lines.width
    return v


class LineRenderer:
    def __init__(self):
        self.program = Program("line")
        self.gpu = GpuMesh(np.zeros(0, dtype=VERTEX), dynamic=True)

    def draw(self, overlays) -> None:
        if not overlays:
            return
        # Lines first, markers over them; each list split by whether hidden parts show.
        parts = [o for o in overlays if isinstance(o, Lines)] + \
                [o for o in overlays if isinstance(o, Markers)]  # fmt: skip
        arrays = [marker_vertices(o) if isinstance(o, Markers) else line_vertices(o)
                  for o in parts]  # fmt: skip
        if not arrays or sum(len(a) for a in arrays) == 0:
            return
        self.gpu.upload(np.concatenate(arrays))
        offsets = np.cumsum([0] + [len(a) for a in arrays])
        p = self.program.use()
        self.gpu.bind()
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
        GL.glDepthMask(GL.GL_FALSE)
        for i, o in enumerate(parts):
            first, count = int(offsets[i]), len(arrays[i])
            if o.on_top:
                GL.glDepthFunc(GL.GL_GREATER)
                p.set_float("u_alpha", HIDDEN_ALPHA)
                self.gpu.draw(first=first, count=count)
            GL.glDepthFunc(GL.GL_LESS)
            p.set_float("u_alpha", 1.0)
            self.gpu.draw(first=first, count=count)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glDisable(GL.GL_BLEND)
        GL.glEnable(GL.GL_CULL_FACE)

    def delete(self) -> None:
        self.gpu.delete()
        self.program.delete()
