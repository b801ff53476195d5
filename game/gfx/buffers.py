"""Vertex arrays from numpy structured arrays: one interleaved VBO, an optional index buffer."""

from __future__ import annotations

import ctypes

import numpy as np

from .gl import GL


def _attrib_format(dtype: np.dtype):
    """(components, GL type, normalized) for one field of a vertex dtype."""
    base, shape = dtype.subdtype if dtype.subdtype else (dtype, ())
    n = int(np.prod(shape)) if shape else 1
    if base == np.float32:
        return n, GL.GL_FLOAT, False
    if base == np.uint8:
        return n, GL.GL_UNSIGNED_BYTE, True  # colours 0..255 read as 0..1
    raise TypeError(f"unsupported vertex field type {dtype}")


class GpuMesh:
    """A VAO over an interleaved vertex buffer; field k of the dtype is attribute location k."""

    def __init__(self, vertices: np.ndarray, indices: np.ndarray | None = None,
                 dynamic: bool = False):  # fmt: skip
        self.usage = GL.GL_DYNAMIC_DRAW if dynamic else GL.GL_STATIC_DRAW
        self.vao = GL.glGenVertexArrays(1)
        self.vbo = GL.glGenBuffers(1)
        self.ibo = GL.glGenBuffers(1) if indices is not None else 0
        GL.glBindVertexArray(self.vao)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        stride = vertices.dtype.itemsize
        for loc, name in enumerate(vertices.dtype.names):
            field_dtype, offset = vertices.dtype.fields[name][:2]
            n, gl_type, normalized = _attrib_format(field_dtype)
            GL.glEnableVertexAttribArray(loc)
            GL.glVertexAttribPointer(loc, n, gl_type, normalized, stride,
                                     ctypes.c_void_p(offset))  # fmt: skip
        if self.ibo:
            GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.ibo)  # recorded in the VAO
        GL.glBindVertexArray(0)
        self.vertex_count = 0
        self.index_count = 0
        self._vbo_bytes = 0
        self._ibo_bytes = 0
        self.upload(vertices, indices)

    def upload(self, vertices: np.ndarray, indices: np.ndarray | None = None) -> None:
        """Replace the contents (reallocating only when the data grows)."""
        data = np.ascontiguousarray(vertices)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        if data.nbytes > self._vbo_bytes or self.usage == GL.GL_STATIC_DRAW:
            GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data if data.nbytes else None,
                            self.usage)  # fmt: skip
            self._vbo_bytes = data.nbytes
        elif data.nbytes:
            GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, data.nbytes, data)
        self.vertex_count = len(data)
        if indices is not None and self.ibo:
            idx = np.ascontiguousarray(indices, dtype=np.uint32).reshape(-1)
            GL.glBindVertexArray(self.vao)
            GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.ibo)
            if idx.nbytes > self._ibo_bytes or self.usage == GL.GL_STATIC_DRAW:
                GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes,
                                idx if idx.nbytes else None, self.usage)  # fmt: skip
                self._ibo_bytes = idx.nbytes
            elif idx.nbytes:
                GL.glBufferSubData(GL.GL_ELEMENT_ARRAY_BUFFER, 0, idx.nbytes, idx)
            GL.glBindVertexArray(0)
            self.index_count = len(idx)

    def bind(self) -> None:
        GL.glBindVertexArray(self.vao)

    def draw(self, mode=None, first: int = 0, count: int | None = None) -> None:
        """Draw `count` indices (or vertices) from `first`; the VAO must be bound."""
        mode = GL.GL_TRIANGLES if mode is None else mode
        if self.ibo:
            n = self.index_count - first if count is None else count
            if n > 0:
                GL.glDrawElements(mode, n, GL.GL_UNSIGNED_INT, ctypes.c_void_p(first * 4))
        else:
            n = self.vertex_count - first if count is None else count
            if n > 0:
                GL.glDrawArrays(mode, first, n)

    def delete(self) -> None:
        GL.glDeleteVertexArrays(1, [self.vao])
        GL.glDeleteBuffers(1, [self.vbo])
        if self.ibo:
            GL.glDeleteBuffers(1, [self.ibo])
        self.vao = self.vbo = self.ibo = 0
