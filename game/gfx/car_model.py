"""A low-poly sports car built in code: lofted body with a racing stripe, glass cabin,
wheels with hubs, lamps and a rear wing. Flat shaded: every triangle has its own vertices.

Car space: x right, y up, the car faces -z (see mat.from_frame); the origin is on the ground
between the wheels. Colours carry a shininess in alpha; alpha 1 marks a lamp (unlit).
"""

from __future__ import annotations

import numpy as np

from . import mat
from .buffers import GpuMesh
from .gl import GL
from .shaders import Program

VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3), ("color", np.uint8, 4)])

LENGTH, WIDTH = 4.3, 1.86
WHEEL_RADIUS, WHEEL_WIDTH = 0.34, 0.26
WHEEL_X, WHEEL_Z = 0.80, (-1.36, 1.32)
STRIPE = 0.17  # half width of the stripe over hood, roof and deck

BODY = (0.86, 0.09, 0.07, 0.85)
STRIPE_COLOR = (0.95, 0.95, 0.93, 0.85)
GLASS = (0.07, 0.09, 0.13, 0.95)  # very shiny; alpha 1 would make it a lamp
DARK = (0.06, 0.06, 0.07, 0.15)
TYRE = (0.07, 0.07, 0.08, 0.1)
HUB = (0.72, 0.73, 0.76, 0.9)
HEADLAMP = (1.0, 0.97, 0.86, 1.0)
TAILLAMP = (0.95, 0.08, 0.05, 1.0)
GHOST_TINT = (0.45, 0.8, 1.0)  # the ghost car: a pale blue glass car ...
GHOST_ALPHA = 0.42  # ... that lets the road show through

# Body stations from nose to tail: z, half width, lower half width, bottom, fender bottom,
# shoulder, deck height.
_STATIONS = np.array([
    (-2.15, 0.80, 0.78, 0.22, 0.34, 0.46, 0.56),
    (-1.98, 0.90, 0.86, 0.17, 0.36, 0.56, 0.67),
    (-1.30, 0.93, 0.74, 0.16, 0.42, 0.63, 0.78),
    (-0.55, 0.93, 0.74, 0.16, 0.42, 0.66, 0.85),
    (0.90, 0.93, 0.74, 0.16, 0.42, 0.69, 0.89),
    (1.75, 0.92, 0.76, 0.18, 0.42, 0.71, 0.91),
    (2.15, 0.86, 0.84, 0.26, 0.38, 0.68, 0.87),
])  # fmt: skip
# Cabin stations: z, base half width, roof half width, base height, roof height.
_CABIN = np.array([
    (-0.55, 0.84, 0.84, 0.84, 0.86),
    (0.20, 0.80, 0.60, 0.86, 1.25),
    (0.95, 0.80, 0.62, 0.88, 1.24),
    (1.62, 0.84, 0.84, 0.90, 0.92),
])  # fmt: skip


class _Builder:
    def __init__(self):
        self.pos: list[np.ndarray] = []
        self.col: list[tuple] = []

    def tri(self, a, b, c, color, inside) -> None:
        """A triangle wound to face away from the point `inside`; slivers are dropped."""
        a, b, c = (np.asarray(p, dtype=np.float64) for p in (a, b, c))
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-7:
            return
        if np.dot(n, (a + b + c) / 3.0 - inside) < 0:
            b, c = c, b
        self.pos.append(np.array((a, b, c)))
        self.col.append(color)

    def quad(self, a, b, c, d, color, inside) -> None:
        self.tri(a, b, c, color, inside)
        self.tri(a, c, d, color, inside)

    def box(self, center, half, color) -> None:
        c, h = np.asarray(center, dtype=float), np.asarray(half, dtype=float)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        p = c + corners * h
        for axis in range(3):
            for sign in (-1, 1):
                face = p[corners[:, axis] == sign]
                self.quad(face[0], face[1], face[3], face[2], color, c)

    def vertices(self) -> np.ndarray:
        tris = np.array(self.pos)
        normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        v = np.empty(len(tris) * 3, dtype=VERTEX)
        v["pos"] = tris.reshape(-1, 3)
        v["normal"] = np.repeat(normals, 3, axis=0)
        v["color"] = np.repeat(np.round(np.array(self.col) * 255).astype(np.uint8), 3, axis=0)
        return v


def _ring(points_right: list[tuple[float, float]], z: float) -> np.ndarray:
    """A closed cross-section from its right half (bottom centre to top centre), mirrored."""
    right = np.array(points_right)
    left = right[-2:0:-1] * np.array([-1.0, 1.0])
    xy = np.vstack((right, left))
    return np.column_stack((xy, np.full(len(xy), z)))


def _loft(b: _Builder, rings: list[np.ndarray], color_of) -> None:
    for r0, r1 in zip(rings[:-1], rings[1:], strict=True):
        inside = np.concatenate((r0, r1)).mean(axis=0)
        m = len(r0)
        for i in range(m):
            j = (i + 1) % m
            quad = (r0[i], r0[j], r1[j], r1[i])
            b.quad(*quad, color_of(np.array(quad)), inside)


def _cap(b: _Builder, ring: np.ndarray, color, outward_z: float) -> None:
    center = ring.mean(axis=0)
    inside = center - np.array([0.0, 0.0, outward_z])
    for i in range(len(ring)):
        b.tri(center, ring[i], ring[(i + 1) % len(ring)], color, inside)


def _body(b: _Builder, body, stripe) -> None:
    rings = []
    for z, w, wl, yb, ym, ys, yt in _STATIONS:
        rings.append(_ring([(0.0, yb), (wl - 0.05, yb), (wl, yb + 0.06), (wl, ym),
                            (w, ym + 0.05), (w, ys), (w - 0.14, yt), (STRIPE, yt + 0.015),
                            (0.0, yt + 0.02)], z))  # fmt: skip

    def color_of(q):
        if np.all(np.abs(q[:, 0]) <= STRIPE + 1e-6) and q[:, 1].min() > 0.4:
            return stripe
        return DARK if q[:, 1].max() < 0.2 else body

    _loft(b, rings, color_of)
    _cap(b, rings[0], body, -1.0)
    _cap(b, rings[-1], body, 1.0)


def _cabin(b: _Builder, body, stripe) -> None:
    rings = [_ring([(0.0, yb), (wb, yb), (wr, yr), (STRIPE, yr + 0.01), (0.0, yr + 0.012)], z)
             for z, wb, wr, yb, yr in _CABIN]  # fmt: skip

    def color_of(q):
        e1, e2 = q[1] - q[0], q[2] - q[0]
        n = np.cross(e1, e2)
        n = n / max(np.linalg.norm(n), 1e-9)
        if abs(n[1]) > 0.9 and q[:, 1].min() > 1.1:  # the roof
            return stripe if np.all(np.abs(q[:, 0]) <= STRIPE + 1e-6) else body
        return GLASS

    _loft(b, rings, color_of)


def _wheel(b: _Builder, x: float, z: float, segments: int = 12) -> None:
    side = 1.0 if x > 0 else -1.0
    a = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    cy, sz = np.cos(a) * WHEEL_RADIUS + WHEEL_RADIUS, np.sin(a) * WHEEL_RADIUS + z
    x_in, x_out = x - side * WHEEL_WIDTH / 2, x + side * WHEEL_WIDTH / 2
    inner = np.column_stack((np.full(segments, x_in), cy, sz))
    outer = np.column_stack((np.full(segments, x_out), cy, sz))
    center = np.array([x, WHEEL_RADIUS, z])
    hub = center + np.array([side * WHEEL_WIDTH / 2 + side * 0.01, 0.0, 0.0])
    rim = hub + (outer - center - np.array([side * WHEEL_WIDTH / 2, 0.0, 0.0])) * 0.62
    for i in range(segments):
        j = (i + 1) % segments
        b.quad(inner[i], inner[j], outer[j], outer[i], TYRE, center)
        b.quad(outer[i], outer[j], rim[j], rim[i], TYRE, center)
        b.tri(hub + np.array([side * 0.03, 0, 0]), rim[i], rim[j], HUB, center)


def _details(b: _Builder, body) -> None:
    for sx in (-1.0, 1.0):
        b.box((sx * 0.60, 0.50, -2.07), (0.20, 0.05, 0.08), HEADLAMP)
        b.box((sx * 0.62, 0.60, 2.12), (0.19, 0.05, 0.05), TAILLAMP)
        b.box((sx * 0.95, 0.98, -0.38), (0.07, 0.05, 0.09), body)  # mirrors
        b.box((sx * 0.55, 1.02, 1.98), (0.03, 0.10, 0.06), DARK)  # wing struts
        b.box((sx * 0.84, 1.16, 2.00), (0.02, 0.07, 0.19), body)  # wing end plates
    b.box((0.0, 0.30, -2.12), (0.50, 0.07, 0.05), DARK)  # grille
    b.box((0.0, 1.13, 2.00), (0.84, 0.025, 0.18), DARK)  # wing
    b.box((0.0, 0.24, 2.14), (0.55, 0.05, 0.04), DARK)  # diffuser


def build_car(body=BODY, stripe=STRIPE_COLOR) -> np.ndarray:
    """Flat-shaded car triangles as VERTEX records (three per triangle)."""
    b = _Builder()
    _body(b, body, stripe)
    _cabin(b, body, stripe)
    for x in (-WHEEL_X, WHEEL_X):
        for z in WHEEL_Z:
            _wheel(b, x, z)
    _details(b, body)
    return b.vertices()


class CarRenderer:
    """Draws the car at a model matrix (mat.from_frame), its soft shadow on the road, and
    the ghost car (translucent)."""

    SHADOW_HALF = (1.15, 2.45)

    def __init__(self, body=BODY):
        self.program = Program("car")
        self.shadow_program = Program("shadow")
        self.gpu = GpuMesh(build_car(body))
        quad = np.empty(4, dtype=[("xy", np.float32, 2)])
        quad["xy"] = [(-1, -1), (1, -1), (-1, 1), (1, 1)]
        self.shadow = GpuMesh(quad)

    @property
    def triangle_count(self) -> int:
        return self.gpu.vertex_count // 3

    def set_color(self, body) -> None:
        self.gpu.upload(build_car((*body[:3], BODY[3])))

    def draw(self, model) -> None:
        p = self.program.use()
        p.set_mat4("u_model", model)
        self.gpu.bind()
        self.gpu.draw()

    def draw_ghost(self, model, tint=GHOST_TINT, alpha: float = GHOST_ALPHA) -> None:
        """The car tinted and translucent, after everything opaque. Its depth goes first, so
        only its nearest surface is blended (its far side never shows through)."""
        p = self.program.use()
        p.set_mat4("u_model", model)
        self.gpu.bind()
        GL.glColorMask(GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE)
        self.gpu.draw()
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
        GL.glDepthFunc(GL.GL_LEQUAL)
        p.set_vec4("u_ghost", (*tint, alpha))
        self.gpu.draw()
        p.set_vec4("u_ghost", (0.0, 0.0, 0.0, 0.0))
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDisable(GL.GL_BLEND)

    def draw_shadow(self, model, strength: float = 0.55) -> None:
        """Blend a dark soft rectangle under the car (blending and depth state set by caller)."""
        p = self.shadow_program.use()
        p.set_mat4("u_model", model)
        p.set_vec2("u_half", self.SHADOW_HALF)
        p.set_float("u_strength", strength)
        self.shadow.bind()
        self.shadow.draw(GL.GL_TRIANGLE_STRIP)

    def delete(self) -> None:
        self.gpu.delete()
        self.shadow.delete()
        self.program.delete()
        self.shadow_program.delete()


def car_matrix(position, forward, up) -> np.ndarray:
    """The car's model matrix from its frame (a shortcut to mat.from_frame)."""
    return mat.from_frame(position, forward, up)
