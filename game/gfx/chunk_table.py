"""What the track renderer draws: the chunks of the mesh as flat arrays (bounding spheres for
culling, triangle ranges for drawing) and the GPU buffers of the segments they belong to.

The game builds it from its TrackChunk and SegmentBuffers entities whenever the track changes;
code without an ECS world (tests, benchmarks) lets the track renderer make its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ChunkTable:
    center: np.ndarray  # (N, 3) float64 bounding-sphere centres
    radius: np.ndarray  # (N,)
    slot: np.ndarray  # (N,) int64: index of the chunk's segment in `buffers`
    tri0: np.ndarray  # (N,) first triangle of the chunk in its segment's buffers
    tri1: np.ndarray  # (N,) one past its last triangle
    buffers: list  # per slot: the segment's GPU mesh (track_renderer.SegmentGpu)

    @classmethod
    def build(cls, chunks, slots, buffers) -> ChunkTable:
        """chunks: gforce.track.chunks.Chunk objects in drawing order; slots: each one's
        segment slot in `buffers`."""
        n = len(chunks)
        center = np.array([c.center for c in chunks], dtype=np.float64).reshape(n, 3)
        radius = np.array([c.radius for c in chunks], dtype=np.float64).reshape(n)
        tri0 = np.array([c.tri_start for c in chunks], dtype=np.int64).reshape(n)
        count = np.array([c.tri_count for c in chunks], dtype=np.int64).reshape(n)
        slot = np.asarray(slots, dtype=np.int64).reshape(n)
        return cls(center, radius, slot, tri0, tri0 + count, list(buffers))

    def __len__(self) -> int:
        return len(self.radius)
