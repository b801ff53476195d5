"""Track exports for other tools and game engines: `.obj`, `.glb` and the centre line.

The mesh files carry positions, outward normals and uv, where u runs across each face of the
cross-section and v is the arc length divided by a texture tile length: 10 m on an open track;
on a closed track the nearest length that fits a whole number of times into the lap, so a
tiling texture meets itself at the start line without a seam. Every file is written atomically
(gforce.files.write_atomic): a reader sees the old file or the new one, never half of one.

Surfaces: each segment's triangles (road, walls and underside) belong to its surface. The
`.glb` has one primitive and one material per surface the track uses, named after it; the
`.obj` groups the faces the same way under `usemtl NAME`; the centre line carries each
sample's curl, walls and surface.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pygltflib

from gforce.files import write_atomic

from .build import Centerline, TrackGeometry
from .model import SURFACES

TEXTURE_TILE = 10.0  # metres of track per texture repeat (before fitting it to a closed lap)
GENERATOR = "GForce"

_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963
_FLOAT = 5126
_UNSIGNED_INT = 5125
_TRIANGLES = 4
# Each surface's glTF material: base colour (linear RGBA), metallic, roughness, emissive.
SURFACE_MATERIALS = {
    "asphalt": ([0.6, 0.6, 0.62, 1.0], 0.0, 0.8, None),
    "concrete": ([0.75, 0.74, 0.7, 1.0], 0.0, 0.85, None),
    "dirt": ([0.5, 0.36, 0.23, 1.0], 0.0, 1.0, None),
    "ice": ([0.8, 0.9, 0.98, 1.0], 0.0, 0.1, None),
    "boost": ([1.0, 0.72, 0.08, 1.0], 0.0, 0.5, [0.4, 0.25, 0.0]),
}


# --- shared --------------------------------------------------------------------------------------
def texture_tile(length: float, closed: bool) -> float:
    """Metres per texture repeat: a whole number of repeats per lap on a closed track."""
    if not closed:
        return TEXTURE_TILE
    return length / max(1, round(length / TEXTURE_TILE))


def _centerline_fields(cl: Centerline, geom: TrackGeometry) -> dict:
    track = geom.track
    names = np.array(track.surface_list() or [SURFACES[0]])
    return {
        "s": cl.s.astype(np.float64),
        "position": cl.position.astype(np.float64),
        "tangent": cl.tangent.astype(np.float64),
        "up": cl.up.astype(np.float64),
        "right": cl.right.astype(np.float64),
        "roll": cl.roll.astype(np.float64),
        "width": cl.width.astype(np.float64),
        "segment": cl.segment.astype(np.int64),
        "curl": cl.curl.astype(np.float64),
        "walls": cl.walls.astype(np.float64),
        "surface": names[cl.segment],
    }


def triangle_surfaces(geom: TrackGeometry) -> np.ndarray:
    """(F,) uint8: the index in SURFACES of each triangle's segment's surface, in the order
    of TrackGeometry.mesh()."""
    track = geom.track
    codes = [SURFACES.index(track.surface(k)) for k in range(len(geom.segments))]
    counts = [len(g.mesh.indices) for g in geom.segments]
    return np.repeat(np.array(codes, dtype=np.uint8), counts)


def export_arrays(geom: TrackGeometry) -> dict[str, np.ndarray]:
    """The track as plain numpy arrays, for game developers (e.g. `np.savez(f, **arrays)`).

    Mesh, one vertex per row, triangles counter-clockwise seen from outside:
      positions (V, 3) float32, metres, y up;  normals (V, 3) float32, unit, outward;
      uv (V, 2) float32: u across the face 0..1, v = arc length / texture_tile (as in the
      .obj/.glb exports);  material (V,) uint8: 0 road, 1 wall, 2 underside, 3 end cap;
      indices (F, 3) uint32;  triangle_surface (F,) uint8: index in
      gforce.track.model.SURFACES of the surface of the triangle's segment.
    Centre line, one sample per row in driving order (as the `.json` export):
      s (n,) arc length in metres; position, tangent, up, right (n, 3), the last three unit
      with right = tangent × up; roll (n,) degrees; width (n,) metres; segment (n,) int64;
      curl (n,) degrees; walls (n, 2) metres, left and right; surface (n,) names.
    Scalars as 0-d arrays: closed (bool), length (metres), texture_tile (metres).
    """
    mesh = geom.mesh()
    cl = geom.centerline()
    tile = texture_tile(cl.length, cl.closed)
    arrays = {
        "positions": mesh.positions.astype(np.float32),
        "normals": mesh.normals.astype(np.float32),
        "uv": _tiled_uv(mesh.uv, tile),
        "material": mesh.material.astype(np.uint8),
        "indices": mesh.indices.astype(np.uint32),
        "triangle_surface": triangle_surfaces(geom),
    }
    arrays.update(_centerline_fields(cl, geom))
    arrays["closed"] = np.asarray(bool(cl.closed))
    arrays["length"] = np.asarray(float(cl.length))
    arrays["texture_tile"] = np.asarray(float(tile))
    return arrays


def _tiled_uv(uv: np.ndarray, tile: float) -> np.ndarray:
    out = uv.astype(np.float64)
    out[:, 1] /= tile
    return out.astype(np.float32)


# --- .obj ----------------------------------------------------------------------------------------
def _format_rows(line: str, values: np.ndarray) -> str:
    """One `line % row` per row, formatted in a single C-level call instead of a Python loop."""
    if len(values) == 0:
        return ""
    return (line * len(values)) % tuple(values.ravel().tolist())


def _surface_groups(arrays: dict[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
    """(surface name, its triangles' rows in `indices`, in order) per surface in use, in the
    order of SURFACES."""
    codes = arrays["triangle_surface"]
    return [(name, np.flatnonzero(codes == i)) for i, name in enumerate(SURFACES)
            if (codes == i).any()]  # fmt: skip


def obj_text(arrays: dict[str, np.ndarray]) -> str:
    """Wavefront OBJ: v, vn, vt per vertex and 1-based `f a/a/a b/b/b c/c/c` triangles, the
    faces of each surface after its `usemtl NAME`."""
    faces = np.repeat(arrays["indices"].astype(np.int64) + 1, 3, axis=1)  # a a a b b b c c c
    parts = [
        f"# {GENERATOR} track export: {len(arrays['positions'])} vertices, "
        f"{len(faces)} triangles; v = arc length / {float(arrays['texture_tile']):.6f} m\n",
        "o track\n",
        _format_rows("v %.9g %.9g %.9g\n", arrays["positions"].astype(np.float64)),
        _format_rows("vn %.9g %.9g %.9g\n", arrays["normals"].astype(np.float64)),
        _format_rows("vt %.9g %.9g\n", arrays["uv"].astype(np.float64)),
    ]
    for name, rows in _surface_groups(arrays):
        parts.append(f"usemtl {name}\n")
        parts.append(_format_rows("f %d/%d/%d %d/%d/%d %d/%d/%d\n", faces[rows]))
    return "".join(parts)


# --- .glb ----------------------------------------------------------------------------------------
def _glb_views(blocks: list[tuple[np.ndarray, int]]) -> tuple[bytes, list[pygltflib.BufferView]]:
    """Pack arrays into one buffer, each view starting on a 4-byte boundary."""
    blob = bytearray()
    views = []
    for data, target in blocks:
        raw = np.ascontiguousarray(data).astype(data.dtype.newbyteorder("<"), copy=False)
        raw = raw.tobytes()
        blob.extend(b"\0" * (-len(blob) % 4))
        views.append(pygltflib.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(raw),
                                          target=target))  # fmt: skip
        blob.extend(raw)
    blob.extend(b"\0" * (-len(blob) % 4))
    return bytes(blob), views


def _accessor(view: int, data: np.ndarray, kind: str, component: int, bounds: bool = False):
    acc = pygltflib.Accessor(bufferView=view, byteOffset=0, componentType=component,
                             count=len(data), type=kind)  # fmt: skip
    if bounds:  # float32 → float64 is exact, so min/max match the stored values bit for bit
        acc.min = [float(x) for x in data.min(axis=0)]
        acc.max = [float(x) for x in data.max(axis=0)]
    return acc


def _material(name: str) -> pygltflib.Material:
    color, metallic, roughness, emissive = SURFACE_MATERIALS[name]
    return pygltflib.Material(
        name=name,
        pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
            baseColorFactor=color, metallicFactor=metallic, roughnessFactor=roughness
        ),
        emissiveFactor=emissive or [0.0, 0.0, 0.0],
    )


def glb_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """glTF 2.0 binary: one mesh with one indexed triangle primitive and one PBR material per
    surface the track uses; each primitive has only the vertices its triangles use."""
    pos = arrays["positions"].astype(np.float32)
    nrm = arrays["normals"].astype(np.float32)
    uv = arrays["uv"].astype(np.float32)
    tris = arrays["indices"].astype(np.uint32)
    blocks, accessors, primitives, materials = [], [], [], []
    for name, rows in _surface_groups(arrays):
        used, local = np.unique(tris[rows].reshape(-1), return_inverse=True)
        idx = local.reshape(-1).astype(np.uint32)
        view = len(blocks)
        blocks += [(pos[used], _ARRAY_BUFFER), (nrm[used], _ARRAY_BUFFER),
                   (uv[used], _ARRAY_BUFFER), (idx, _ELEMENT_ARRAY_BUFFER)]  # fmt: skip
        accessors += [
            _accessor(view, pos[used], pygltflib.VEC3, _FLOAT, bounds=True),
            _accessor(view + 1, nrm[used], pygltflib.VEC3, _FLOAT),
            _accessor(view + 2, uv[used], pygltflib.VEC2, _FLOAT),
            _accessor(view + 3, idx, pygltflib.SCALAR, _UNSIGNED_INT),
        ]
        primitives.append(pygltflib.Primitive(
            attributes=pygltflib.Attributes(POSITION=view, NORMAL=view + 1, TEXCOORD_0=view + 2),
            indices=view + 3, material=len(materials), mode=_TRIANGLES,
        ))  # fmt: skip
        materials.append(_material(name))
    blob, views = _glb_views(blocks)
    gltf = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0", generator=GENERATOR),
        scene=0,
        scenes=[pygltflib.Scene(nodes=[0])],
        nodes=[pygltflib.Node(name="track", mesh=0)],
        meshes=[pygltflib.Mesh(name="track", primitives=primitives)],
        materials=materials,
        accessors=accessors,
        bufferViews=views,
        buffers=[pygltflib.Buffer(byteLength=len(blob))],
    )
    gltf.set_binary_blob(blob)
    return b"".join(gltf.save_to_bytes())


# --- .json (centre line) -------------------------------------------------------------------------
def centerline_document(geom: TrackGeometry) -> dict:
    """The `gforce-centerline` version 1 document."""
    cl = geom.centerline()
    doc = {"format": "gforce-centerline", "version": 1, "closed": bool(cl.closed),
           "length": float(cl.length)}  # fmt: skip
    doc.update({k: v.tolist() for k, v in _centerline_fields(cl, geom).items()})
    return doc


def centerline_text(geom: TrackGeometry) -> str:
    doc = centerline_document(geom)
    return json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n"


# --- dispatch ------------------------------------------------------------------------------------
def export_track(geom: TrackGeometry, path: str | os.PathLike) -> None:
    """Write the track to path; the suffix picks the format: .obj, .glb or .json (centre line).

    Raises ValueError("unknown export format ...") for any other suffix, before writing, and
    gforce.files.WriteError (an OSError, one line) when the file cannot be written; the file
    is then unchanged.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        data = centerline_text(geom).encode("utf-8")
    elif suffix == ".obj":
        data = obj_text(export_arrays(geom)).encode("ascii")
    elif suffix == ".glb":
        data = glb_bytes(export_arrays(geom))
    else:
        shown = suffix or "(no suffix)"
        raise ValueError(f"unknown export format {shown!r} for {path}: use .obj, .glb or .json")
    write_atomic(path, data)
