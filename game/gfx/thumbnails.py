"""Thumbnails of tracks for the browser: each track seen from above, rendered offscreen once
per track content and cached as PNG in the user cache folder (thumbnails/<content_hash>.png),
then kept as a GL texture for the HUD's textured quads.

Rendering one needs the track's geometry (tens of milliseconds), so the browser asks for at
most `budget` new textures a frame (`pump`); a thumbnail already on disk costs only a load.
A cache that cannot be written never stops the menu: the texture is made all the same.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pygame

from .. import files
from .buffers import GpuMesh
from .gl import GL
from .shaders import Program

SIZE = (256, 144)  # pixels, 16:9 like the window
SUPERSAMPLE = 2  # rendered this many times larger, then averaged: smooth edges without MSAA
MARGIN = 1.08  # the track's bounds fill the image but for this margin
BACKGROUND = (0.13, 0.19, 0.13)  # grass, darker than the road
FOLDER = "thumbnails"
MAX_PNG_BYTES = 2 * 1024 * 1024
VERTEX = np.dtype([("pos", np.float32, 3), ("normal", np.float32, 3),
                   ("material", np.float32)])  # fmt: skip


class Thumbnails:
    """Textures by content hash: `get(key)` for one already made, `pump(wanted)` to make the
    next few, from the cache on disk or rendered (then saved there)."""

    def __init__(self, folder: Path | None = None):
        self._folder = folder
        self._textures: dict[str, int] = {}
        self._failed: set[str] = set()  # never tried again this game (a track that won't build)
        self._program: Program | None = None
        self.renders = 0  # thumbnails rendered (the tests check the cache is used)
        self.loads = 0  # thumbnails read from the cache

    @property
    def folder(self) -> Path:
        return self._folder if self._folder is not None else files.user_cache_dir() / FOLDER

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.png"

    def get(self, key: str) -> int | None:
        return self._textures.get(key)

    def pump(self, wanted, budget: int = 1) -> int:
        """Make textures for up to `budget` of `wanted` ((key, track) pairs) that have none;
        returns how many were made."""
        made = 0
        for key, track in wanted:
            if made >= budget:
                break
            if key in self._textures or key in self._failed:
                continue
            if self.make(key, track) is not None:
                made += 1
        return made

    def make(self, key: str, track) -> int | None:
        """The texture for `key`: from the PNG cache, else rendered from `track` and cached."""
        tex = self._textures.get(key)
        if tex is not None:
            return tex
        rgba = self._load(key)
        if rgba is None:
            try:
                rgba = self.render(track)
            except Exception:  # noqa: BLE001 - a track that cannot be built gets no picture
                self._failed.add(key)
                return None
            self._save(key, rgba)
        tex = self._textures[key] = _texture(rgba)
        return tex

    def render(self, track) -> np.ndarray:
        """The track seen from above as (H, W, 4) uint8, top row first (needs a GL context)."""
        from ..track.build import TrackGeometry

        mesh = TrackGeometry(track).mesh()
        self.renders += 1
        if self._program is None:
            self._program = Program("thumb")
        return _draw(self._program, mesh)

    def _load(self, key: str) -> np.ndarray | None:
        try:
            data = files.read_regular(self.path(key), MAX_PNG_BYTES)
            surf = pygame.image.load(io.BytesIO(data), "thumb.png")
        except (OSError, pygame.error, ValueError):
            return None
        if surf.get_size() != SIZE:
            return None  # made at another size: render it again
        self.loads += 1
        raw = pygame.image.tobytes(surf, "RGBA", False)
        return np.frombuffer(raw, np.uint8).reshape(SIZE[1], SIZE[0], 4)

    def _save(self, key: str, rgba: np.ndarray) -> None:
        surf = pygame.image.frombuffer(np.ascontiguousarray(rgba).tobytes(), SIZE, "RGBA")
        buf = io.BytesIO()
        try:
            pygame.image.save(surf, buf, "thumb.png")
            files.write_atomic(self.path(key), buf.getvalue())
        except (OSError, pygame.error):
            pass  # made again next game: a cache, never a reason to fail

    def delete(self) -> None:
        if self._textures:
            GL.glDeleteTextures(len(self._textures), list(self._textures.values()))
        self._textures.clear()
        if self._program is not None:
            self._program.delete()
            self._program = None


def view_bounds(positions: np.ndarray) -> tuple[tuple, tuple, tuple]:
    """(centre x z, half extents x z, (lowest y, height range)): the track's bounds seen from
    above, widened to the image's aspect so it is not stretched."""
    lo, hi = positions.min(axis=0), positions.max(axis=0)
    center = ((lo[0] + hi[0]) / 2, (lo[2] + hi[2]) / 2)
    half_x, half_z = max((hi[0] - lo[0]) / 2, 1.0), max((hi[2] - lo[2]) / 2, 1.0)
    aspect = SIZE[0] / SIZE[1]
    half_x, half_z = max(half_x, half_z * aspect), max(half_z, half_x / aspect)
    return center, (half_x * MARGIN, half_z * MARGIN), (float(lo[1]), float(hi[1] - lo[1]))


def _draw(program: Program, mesh) -> np.ndarray:
    w, h = SIZE[0] * SUPERSAMPLE, SIZE[1] * SUPERSAMPLE
    verts = np.empty(len(mesh.positions), VERTEX)
    verts["pos"], verts["normal"] = mesh.positions, mesh.normals
    verts["material"] = mesh.material
    center, half, height = view_bounds(np.asarray(mesh.positions, np.float64))
    old_fbo = GL.glGetIntegerv(GL.GL_FRAMEBUFFER_BINDING)
    old_viewport = GL.glGetIntegerv(GL.GL_VIEWPORT)
    fbo = GL.glGenFramebuffers(1)
    color, depth = GL.glGenRenderbuffers(2)
    gpu = GpuMesh(verts, np.asarray(mesh.indices, np.uint32))
    try:
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, color)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA8, w, h)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, w, h)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0,
                                     GL.GL_RENDERBUFFER, color)  # fmt: skip
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT,
                                     GL.GL_RENDERBUFFER, depth)  # fmt: skip
        GL.glViewport(0, 0, w, h)
        GL.glClearColor(*BACKGROUND, 1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDisable(GL.GL_CULL_FACE)  # from above, a loop's top shows its underside
        p = program.use()
        p.set_vec2("u_center", center)
        p.set_vec2("u_half", half)
        p.set_vec2("u_height", height)
        gpu.bind()
        gpu.draw()
        GL.glBindVertexArray(0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE)
    finally:
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, int(np.ravel(old_fbo)[0]))
        GL.glViewport(*(int(v) for v in np.ravel(old_viewport)))
        gpu.delete()
        GL.glDeleteRenderbuffers(2, [color, depth])
        GL.glDeleteFramebuffers(1, [fbo])
    big = np.frombuffer(data, np.uint8).reshape(h, w, 4)[::-1].astype(np.float32)
    s = SUPERSAMPLE
    small = big.reshape(SIZE[1], s, SIZE[0], s, 4).mean(axis=(1, 3))
    return np.round(small).astype(np.uint8)


def _texture(rgba: np.ndarray) -> int:
    tex = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, SIZE[0], SIZE[1], 0, GL.GL_RGBA,
                    GL.GL_UNSIGNED_BYTE, np.ascontiguousarray(rgba))  # fmt: skip
    for name in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, name, GL.GL_LINEAR)
    for name in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, name, GL.GL_CLAMP_TO_EDGE)
    return int(tex)
