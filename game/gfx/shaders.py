"""GLSL sources from the `shaders` package, compiled and linked with errors that name the file.

A source may pull in shared code with a line `#include "name.glsl"`. Every program that
declares the `Frame` uniform block reads the per-frame data (camera, sun, sky, fog) from
binding point FRAME_BINDING, so it is uploaded once per frame, not once per program.
"""

from __future__ import annotations

import re
from importlib import resources

import numpy as np

from .gl import GL

FRAME_BINDING = 0
_INCLUDE = re.compile(r'^\s*#include\s+"([\w.\-]+)"\s*$', re.MULTILINE)


class ShaderError(RuntimeError):
    """A shader that does not compile or link, with the driver's log."""


def load_source(name: str, _seen: tuple[str, ...] = ()) -> str:
    if name in _seen:
        raise ShaderError(f"{name}: recursive #include")
    try:
        text = resources.files("gforce.shaders").joinpath(name).read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise ShaderError(f"{name}: no such shader in the shaders package") from exc
    return _INCLUDE.sub(lambda m: load_source(m.group(1), _seen + (name,)), text)


def _compile(name: str, stage) -> int:
    shader = GL.glCreateShader(stage)
    GL.glShaderSource(shader, load_source(name))
    GL.glCompileShader(shader)
    if not GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
        log = GL.glGetShaderInfoLog(shader).decode(errors="replace").strip()
        GL.glDeleteShader(shader)
        raise ShaderError(f"{name}: compile failed:\n{log}")
    return shader


class Program:
    """A linked program with cached uniform locations (unused uniforms are skipped)."""

    def __init__(self, name: str, vert: str | None = None, frag: str | None = None):
        self.name = name
        stages = [_compile(vert or f"{name}.vert", GL.GL_VERTEX_SHADER),
                  _compile(frag or f"{name}.frag", GL.GL_FRAGMENT_SHADER)]  # fmt: skip
        self.id = GL.glCreateProgram()
        for s in stages:
            GL.glAttachShader(self.id, s)
        GL.glLinkProgram(self.id)
        for s in stages:
            GL.glDetachShader(self.id, s)
            GL.glDeleteShader(s)
        if not GL.glGetProgramiv(self.id, GL.GL_LINK_STATUS):
            log = GL.glGetProgramInfoLog(self.id).decode(errors="replace").strip()
            raise ShaderError(f"{name}: link failed:\n{log}")
        block = GL.glGetUniformBlockIndex(self.id, "Frame")
        if block != GL.GL_INVALID_INDEX:
            GL.glUniformBlockBinding(self.id, block, FRAME_BINDING)
        self._loc: dict[str, int] = {}

    def use(self) -> Program:
        GL.glUseProgram(self.id)
        return self

    def loc(self, name: str) -> int:
        loc = self._loc.get(name)
        if loc is None:
            loc = self._loc[name] = GL.glGetUniformLocation(self.id, name)
        return loc

    # Setters for the program in use; a uniform the compiler removed has location -1.
    def set_int(self, name: str, v: int) -> None:
        if (loc := self.loc(name)) >= 0:
            GL.glUniform1i(loc, int(v))

    def set_float(self, name: str, v: float) -> None:
        if (loc := self.loc(name)) >= 0:
            GL.glUniform1f(loc, float(v))

    def set_vec2(self, name: str, v) -> None:
        if (loc := self.loc(name)) >= 0:
            GL.glUniform2f(loc, *map(float, v))

    def set_vec3(self, name: str, v) -> None:
        if (loc := self.loc(name)) >= 0:
            GL.glUniform3f(loc, *map(float, v))

    def set_vec4(self, name: str, v) -> None:
        if (loc := self.loc(name)) >= 0:
            GL.glUniform4f(loc, *map(float, v))

    def set_vec3_array(self, name: str, v) -> None:
        if (loc := self.loc(name)) >= 0:
            a = np.ascontiguousarray(v, dtype=np.float32).reshape(-1, 3)
            GL.glUniform3fv(loc, len(a), a)

    def set_mat4(self, name: str, m) -> None:
        if (loc := self.loc(name)) >= 0:
            GL.glUniformMatrix4fv(loc, 1, GL.GL_FALSE, np.ascontiguousarray(m, dtype=np.float32))

    def delete(self) -> None:
        GL.glDeleteProgram(self.id)
