"""One frame: the car, the track and its pillars, gates, trees, ground and sky, then the
editor overlays and the HUD.

Opaque things go nearest first and the sky last, so on a software renderer the depth test
rejects covered pixels before they are shaded (the frame is bound by fill rate there).
`draw_frame` draws into the back buffer; the caller reads pixels if it wants and then calls
`window.swap()`.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from . import mat
from .camera import Camera
from .car_model import CarRenderer
from .frame import FrameUniforms, fog_far
from .gates import GateRenderer
from .gl import GL
from .ground import GroundRenderer
from .hud import HudRenderer
from .lines import LineRenderer
from .scene import Environment, Gate, Hud
from .scenery import SceneryRenderer
from .sky import SkyRenderer
from .textures import Textures
from .track_renderer import TrackRenderer

FOCUS_FOG = 2.5  # the fog distance is at least this many times the camera's focus distance
PROPS_WAIT = 0.25  # seconds of no edits before pillars and trees follow the track


class Renderer:
    """Draws frames into a Window's context. `set_track` / `update_track` follow the track
    geometry; `draw_frame` takes everything else as plain data (see scene.py)."""

    def __init__(self, window, env: Environment | None = None):
        self.window = window
        self.env = env or Environment()
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glCullFace(GL.GL_BACK)
        GL.glFrontFace(GL.GL_CCW)
        self.textures = Textures(software=getattr(window, "software", False))
        self.frame = FrameUniforms()
        self.track = TrackRenderer(self.textures)
        self.ground = GroundRenderer(self.textures)
        self.scenery = SceneryRenderer()
        self.sky = SkyRenderer()
        self.car = CarRenderer()
        self.gates = GateRenderer(self.textures)
        self.lines = LineRenderer()
        self.hud = HudRenderer()
        self._t0 = time.perf_counter()
        self._props_changed: float | None = None  # when the track changed, props not yet
        self.stats: dict = {}
        self._props_placed = False

    # --- track --------------------------------------------------------------------------------
    def set_track(self, geom) -> None:
        """Upload a whole track (a new or structurally changed one)."""
        self.update_track(geom, None)

    def update_track(self, geom, changed) -> None:
        """Re-upload the segments an edit changed (TrackGeometry.rebuild's return value;
        None: all). Pillars and trees depend on the whole track and take a few milliseconds
        to place, so during a drag they wait until the track has been still for a moment."""
        uploads = self.track.update(geom, changed)
        self.ground.set_height(self.track.ground_y)
        self._props_changed = time.perf_counter()
        if changed is None and (not self._props_placed or 2 * uploads > len(geom.segments)):
            self._update_props()  # a new track: place them now; an edit of one: after a pause

    def _update_props(self) -> None:
        self._props_placed = True
        self.track.update_pillars()
        self.scenery.update(self.track.centerline, self.track.ground_y)
        self._props_changed = None

    # --- frame --------------------------------------------------------------------------------
    def draw_frame(self, camera: Camera, car_matrix=None, gates: list[Gate] = (),
                   overlays=(), hud: Hud | None = None) -> None:  # fmt: skip
        """Draw one frame seen by `camera`: the car at `car_matrix` (mat.from_frame; None:
        no car), scene.Gate arches, scene.Markers / scene.Lines overlays and a scene.Hud."""
        since = self._props_changed
        if since is not None and time.perf_counter() - since > PROPS_WAIT:
            self._update_props()
        size = self.window.size
        if tuple(camera.size) != tuple(size):
            camera.size = tuple(size)  # keeps later screen_ray() calls in step with the window
        env = self.env
        # An editor camera far away keeps what it looks at clear of haze: the fog scales with it.
        focus = float(np.linalg.norm(np.asarray(camera.target) - camera.eye))
        if focus * FOCUS_FOG > env.fog_distance:
            env = replace(env, fog_distance=focus * FOCUS_FOG)
        far = min(camera.far, fog_far(env))
        view_proj = mat.multiply(
            camera.view(), mat.perspective(camera.fov_y, camera.aspect, camera.near, far * 1.02)
        )
        planes = mat.frustum_planes(view_proj)
        now = time.perf_counter() - self._t0
        eye = np.asarray(camera.eye, dtype=np.float64)
        self.frame.upload(view_proj, eye, env, size, now, far)

        GL.glViewport(0, 0, size[0], size[1])
        GL.glClearColor(*env.horizon, 1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        if car_matrix is not None:
            self.car.draw(car_matrix)
        self.track.draw(planes, eye, far)
        self.gates.draw(list(gates), now)
        self.scenery.draw(planes, eye, far)
        self.ground.draw(eye, far)
        self.sky.draw()
        if car_matrix is not None:
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glDepthMask(GL.GL_FALSE)
            self.car.draw_shadow(car_matrix)
            GL.glDepthMask(GL.GL_TRUE)
            GL.glDisable(GL.GL_BLEND)
        self.lines.draw(list(overlays))
        self.hud.draw(hud, size, now)
        GL.glBindVertexArray(0)
        self.stats = dict(self.track.stats)

    def delete(self) -> None:
        for part in (self.track, self.ground, self.scenery, self.sky, self.car, self.gates,
                     self.lines, self.hud, self.frame, self.textures):  # fmt: skip
            part.delete()
