"""One frame: the car, the track and its pillars, gates, trees, ground and sky, then the
editor overlays and the HUD.

Opaque things go nearest first and the sky last, so on a software renderer the depth test
rejects covered pixels before they are shaded (the frame is bound by fill rate there).
`draw_frame` draws into the back buffer; the caller reads pixels if it wants and then calls
`window.swap()`.

The world (ground height and forest, world.py) is placed when a track is opened and on
request, never by an edit; the pillars belong to the track and follow its edits.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from . import mat
from .camera import Camera
from .car_model import CarRenderer
from .chunk_table import ChunkTable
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
from .world import World, place_world

FOCUS_FOG = 2.5  # the fog distance is at least this many times the camera's focus distance
PROPS_WAIT = 0.25  # seconds of no edits before pillars follow the track and trees clear it


class Renderer:
    """Draws frames into a Window's context. `set_track` / `update_track` follow the track
    geometry, `place_world` places the ground and trees; `draw_frame` takes everything else
    as plain data (see scene.py)."""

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
        self.world: World | None = None  # None until a track is first given
        self._geom = None

    # --- track --------------------------------------------------------------------------------
    def set_track(self, geom, place_world: bool = True) -> None:
        """Upload a whole track, with its pillars. place_world: a track just opened, so the
        ground and trees are placed for it too; False keeps the world where it is (the first
        track always places one)."""
        self.track.update(geom, None)
        self._geom = geom
        if place_world or self.world is None:
            self._place(geom)
        self._follow_track()

    def update_track(self, geom, changed) -> None:
        """Re-upload the segments an edit changed (TrackGeometry.rebuild's return value;
        None: a structural edit, where unchanged segments keep their buffers). Never moves the
        ground or a tree. Pillars and the trees' road clearance depend on the whole track and
        take a few milliseconds, so during a drag they wait until the track has been still for
        a moment."""
        self.track.update(geom, changed)
        self._geom = geom
        if self.world is None:  # no world yet: place one now, as set_track would
            self._place(geom)
            self._follow_track()
            return
        self._props_changed = time.perf_counter()

    def place_world(self, geom) -> None:
        """Place the ground and the trees for the track as it is now ("Re-place scenery"),
        and the pillars down to the new ground. geom is the geometry last given to
        set_track / update_track."""
        self._geom = geom
        self._place(geom)
        self._follow_track()

    def _place(self, geom) -> None:
        self.world = world = place_world(geom)
        self.ground.set_height(world.ground_y)
        self.scenery.plant(world.trees, world.ground_y)

    def _follow_track(self) -> None:
        """Pillars down to the world's ground; trees the road now runs through hidden."""
        cl = self._geom.centerline()
        self.track.update_pillars(cl, self.world.ground_y)
        self.scenery.clear_road(cl)
        self._props_changed = None

    # --- frame --------------------------------------------------------------------------------
    def draw_frame(self, camera: Camera, car_matrix=None, gates: list[Gate] = (),
                   overlays=(), hud: Hud | None = None,
                   chunks: ChunkTable | None = None, ghost_matrix=None) -> None:  # fmt: skip
        """Draw one frame seen by `camera`: the track's `chunks` (the game passes its chunk
        entities; None: every chunk of the track last given), the car at `car_matrix`
        (mat.from_frame; None: no car), scene.Gate arches, scene.Markers / scene.Lines
        overlays and a scene.Hud; the ghost car, translucent, at `ghost_matrix` (None: none)."""
        since = self._props_changed
        if since is not None and time.perf_counter() - since > PROPS_WAIT:
            self._follow_track()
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
        if chunks is None:
            chunks = self.track.own_table()
        self.track.draw(planes, eye, far, chunks)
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
        if ghost_matrix is not None:  # translucent: after everything opaque
            self.car.draw_ghost(ghost_matrix)
        self.lines.draw(list(overlays))
        self.hud.draw(hud, size, now)
        GL.glBindVertexArray(0)
        self.stats = dict(self.track.stats)

    def delete(self) -> None:
        for part in (self.track, self.ground, self.scenery, self.sky, self.car, self.gates,
                     self.lines, self.hud, self.frame, self.textures):  # fmt: skip
            part.delete()
