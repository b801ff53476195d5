"""Checkpoint and start/finish gates: an arch over the road (two posts on the walls, a banner
between them) and a painted line across the road, coloured by state.

One gate mesh is built in gate space; each gate is drawn with its own frame and width as
uniforms, so gates cost one draw call each and nothing is rebuilt when the track changes.
"""

from __future__ import annotations

import math

import numpy as np

from .buffers import GpuMesh
from .gl import GL
from .scene import FINISH, NEXT, PASSED, START, Gate
from .shaders import Program

VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3), ("side", np.float32),
                   ("uv", np.float32, 2), ("part", np.float32)])  # fmt: skip
FRAME_PART, BANNER_PART, LINE_PART = 0.0, 1.0, 2.0
POST_HALF = 0.22
HEIGHT = 5.8  # top of the banner above the road
BANNER_DEPTH = 1.1

COLORS = {NEXT: (1.0, 0.72, 0.08), PASSED: (0.18, 0.78, 0.32)}
IDLE_COLOR = (0.78, 0.8, 0.86)
GLOW = {PASSED: 0.35}  # the next gate pulses; others shine this much (idle: 0.1)
FRAME_COLOR = (0.5, 0.52, 0.56)


def _box(rows: list, side_lo: float, side_hi: float, lo, hi, part: float) -> None:
    """An axis-aligned box in gate space; x of its low/high faces follows side_lo/side_hi."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    faces = [((0, -1), [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)]),
             ((0, 1), [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)]),
             ((1, -1), [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)]),
             ((1, 1), [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)]),
             ((2, -1), [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)]),
             ((2, 1), [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)])]  # fmt: skip
    for (axis, sign), corners in faces:
        n = np.zeros(3)
        n[axis] = sign
        quad = []
        for c in corners:
            p = np.where(np.array(c) == 1, hi, lo)
            side = side_hi if c[0] == 1 else side_lo
            quad.append((p, side, (c[0], c[1])))
        for i in (0, 1, 2, 0, 2, 3):
            p, side, uv = quad[i]
            rows.append((p, n, side, uv, part))


def gate_vertices() -> np.ndarray:
    rows: list = []
    for s in (-1.0, 1.0):  # posts stand on the walls (0.6 m thick beyond the road edges)
        x0, x1 = s * 0.3 - POST_HALF, s * 0.3 + POST_HALF
        _box(rows, s, s, (x0, 0.0, -POST_HALF), (x1, HEIGHT + 0.15, POST_HALF), FRAME_PART)
    _box(rows, -1.0, 1.0, (-0.3, HEIGHT - BANNER_DEPTH, -0.12), (0.3, HEIGHT, 0.12), BANNER_PART)
    line = [((0.0, 0.02, -0.35), -1.0), ((0.0, 0.02, 0.35), -1.0), ((0.0, 0.02, 0.35), 1.0),
            ((0.0, 0.02, -0.35), 1.0)]  # fmt: skip
    for i in (0, 1, 2, 0, 2, 3):
        p, side = line[i]
        rows.append((np.array(p), np.array([0.0, 1.0, 0.0]), side, (0.0, 0.0), LINE_PART))
    v = np.empty(len(rows), dtype=VERTEX)
    for i, (p, n, side, uv, part) in enumerate(rows):
        v[i] = (p, n, side, uv, part)
    return v


def gate_axes(forward, up):
    """Unit forward, up (made square to forward) and right = forward x up, as plain floats
    (a handful of gates per frame: numpy's per-call overhead would dominate)."""
    fx, fy, fz = (float(v) for v in forward)
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    fx, fy, fz = fx / n, fy / n, fz / n
    ux, uy, uz = (float(v) for v in up)
    d = ux * fx + uy * fy + uz * fz
    ux, uy, uz = ux - d * fx, uy - d * fy, uz - d * fz
    n = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / n, uy / n, uz / n
    right = (fy * uz - fz * uy, fz * ux - fx * uz, fx * uy - fy * ux)
    return (fx, fy, fz), (ux, uy, uz), right


class GateRenderer:
    def __init__(self, textures):
        self.textures = textures
        self.program = Program("gate")
        self.gpu = GpuMesh(gate_vertices())

    def draw(self, gates: list[Gate], time_s: float) -> None:
        if not gates:
            return
        p = self.program.use()
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glBindTexture(GL.GL_TEXTURE_2D_ARRAY, self.textures.track)
        p.set_int("u_tex", 0)
        p.set_vec3("u_frame", FRAME_COLOR)
        GL.glDisable(GL.GL_CULL_FACE)  # the banner box is wound per face; two-sided is simpler
        GL.glEnable(GL.GL_POLYGON_OFFSET_FILL)
        GL.glPolygonOffset(-1.0, -4.0)  # the painted line must win against the road
        self.gpu.bind()
        pulse = 0.55 + 0.25 * math.sin(time_s * 5.0)
        for g in gates:
            f, u, r = gate_axes(g.forward, g.up)
            p.set_vec3("u_origin", g.position)
            p.set_vec3("u_forward", f)
            p.set_vec3("u_up", u)
            p.set_vec3("u_right", r)
            p.set_float("u_half_width", g.width * 0.5)
            p.set_vec3("u_color", COLORS.get(g.state, IDLE_COLOR))
            checker = g.kind in (START, FINISH)
            p.set_float("u_checker", 1.0 if checker else 0.0)
            glow = pulse if g.state == NEXT else GLOW.get(g.state, 0.1)
            p.set_float("u_glow", max(glow, 0.75) if checker else glow)  # crisp black and white
            self.gpu.draw()
        GL.glDisable(GL.GL_POLYGON_OFFSET_FILL)
        GL.glEnable(GL.GL_CULL_FACE)

    def delete(self) -> None:
        self.gpu.delete()
        self.program.delete()
