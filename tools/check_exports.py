#!/usr/bin/env python3
"""Independent check of exported tracks against the geometry promises (docs/track-format.md,
"What a built track guarantees").

    python tools/check_exports.py TRACK.obj TRACK.glb TRACK.json ...

Knows nothing of the project's code: it reads the files themselves (OBJ text, glTF binary
parsed by hand, the gforce-centerline JSON) so a bug shared by the generator and its own
checks cannot hide. Prints one line per problem and `OK <file>` per good file; exit 1 if any
file has a problem.

Centre line (.json): field lengths agree; tangent, up, right unit and orthogonal with
right = tangent × up; level where the slope is at most 45° (promise 1); up and right turn at
most 30°/m between samples, across the closing seam too (promise 3); samples at most 2 m apart
(promise 7); no repeated samples, a closed track's last sample is not its first again.
Meshes (.obj, .glb): after welding coincident vertices, every edge has exactly two triangles
in opposite directions, Euler characteristic 0 (closed: a torus) or 2 (open: a sphere),
positive volume (outward), unit normals, and texture v continuous across welded vertices
(a whole-number jump is allowed on closed tracks: the start line's seam). Whether a track is
closed comes from the centre line of the same name when given, else from the mesh topology.
Surfaces: the centre line's curl (0..360°), walls ([left, right], 0..5 m) and surface (a known
name, one per segment) per sample; a .glb has one material per surface, each named after it
and used by one primitive; an .obj's `usemtl` names are surfaces. With a centre line of the
same name, the mesh's surfaces are exactly the centre line's.
Cross-sections: with a centre line of the same name, the road's two edges at every sample are
vertices of the mesh where the curl puts them: the road is a circular arc of angle curl and
length width, centred on the sample and bending toward its up (flat at curl 0), so its edges
sit at r·sin(curl/2) to either side and r·(1 − cos(curl/2)) above, r = width / curl (a tube's
edges stop a few millimetres short of meeting: ARC_END_TOL allows for that).
"""

from __future__ import annotations

import argparse
import json
import struct
import sys

import numpy as np

WELD = 1e-4  # metres
UNIT_TOL = 1e-4  # frame vectors: unit and orthogonal
BANK_TOL = 0.01  # promise 1
MAX_TURN = 30.0  # degrees per metre, promise 3
MAX_GAP = 2.0  # metres, promise 7
NORMAL_TOL = 1e-3
V_TOL = 1e-3  # texture v, in texture repeats
ARC_END_TOL = 0.05  # metres: a road edge's vertex from where the curl puts it
SIN45 = float(np.sqrt(0.5))
CL_FIELDS = ("s", "position", "tangent", "up", "right", "roll", "width", "segment")
VECTOR_FIELDS = ("position", "tangent", "up", "right")
SURFACES = ("asphalt", "concrete", "dirt", "ice", "boost")
MAX_CURL, MAX_WALL = 360.0, 5.0


class Unreadable(Exception):
    """The file cannot be read as its format at all: one line, no further checks."""


def _xyz(p) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})"


# --- centre line -------------------------------------------------------------------------------
def load_centerline(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f, parse_constant=_refuse_constant)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise Unreadable(f"cannot read the centre line: {e}") from None
    if not isinstance(doc, dict):
        raise Unreadable("not a JSON object")
    return doc


def _refuse_constant(name: str):
    raise ValueError(f"non-finite number {name}")


def centerline_header(doc: dict) -> list[str]:
    problems = []
    if doc.get("format") != "gforce-centerline":
        problems.append(f"format is {doc.get('format')!r}, expected 'gforce-centerline'")
    if doc.get("version") != 1:
        problems.append(f"version is {doc.get('version')!r}, expected 1")
    if not isinstance(doc.get("closed"), bool):
        problems.append("closed: missing or not true/false")
    length = doc.get("length")
    if isinstance(length, bool) or not isinstance(length, (int, float)) or not length > 0:
        problems.append(f"length: missing or not a positive number, got {length!r}")
    return problems


def centerline_arrays(doc: dict) -> tuple[dict, list[str]]:
    """The per-sample fields as arrays; problems if any is missing, malformed or mis-sized."""
    arrays, problems = {}, []
    for name in CL_FIELDS:
        try:
            a = np.asarray(doc[name], dtype=np.float64)
        except KeyError:
            problems.append(f"{name}: missing")
            continue
        except (TypeError, ValueError):
            problems.append(f"{name}: not a list of numbers")
            continue
        want = 2 if name in VECTOR_FIELDS else 1
        if a.ndim != want or (want == 2 and a.shape[1] != 3):
            problems.append(f"{name}: expected a list of {'[x, y, z]' if want == 2 else 'numbers'}")
        elif not np.isfinite(a).all():
            problems.append(f"{name}: non-finite number")
        else:
            arrays[name] = a
    sizes = {k: len(v) for k, v in arrays.items()}
    if len(set(sizes.values())) > 1:
        shown = ", ".join(f"{k} {n}" for k, n in sizes.items())
        problems.append(f"the fields have different lengths: {shown}")
    elif sizes and min(sizes.values()) < 2:
        problems.append("fewer than two samples")
    return arrays, problems


def _where(cl: dict, i: int) -> str:
    return f"sample {i} (s = {cl['s'][i]:.1f} m, segment {int(cl['segment'][i])})"


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def check_frames(cl: dict) -> list[str]:
    """Tangent, up and right are unit, orthogonal, and right = tangent × up."""
    t, u, r = cl["tangent"], cl["up"], cl["right"]
    errs = {
        "tangent, up and right are not all unit length": np.max(
            np.abs(np.linalg.norm(np.stack((t, u, r)), axis=2) - 1.0), axis=0),
        "tangent, up and right are not orthogonal": np.max(
            np.abs(np.stack((_dot(t, u), _dot(t, r), _dot(u, r)))), axis=0),
        "right is not tangent × up": np.linalg.norm(np.cross(t, u) - r, axis=1),
    }  # fmt: skip
    problems = []
    for what, err in errs.items():
        i = int(np.argmax(err))
        if err[i] > UNIT_TOL:
            problems.append(f"{_where(cl, i)}: {what} (off by {err[i]:.2g})")
    return problems


def check_level(cl: dict) -> list[str]:
    """Promise 1: where the slope is at most 45°, U·y = σ cos(slope) cos(roll), R·y = −σ ... sin."""
    t, u, r = cl["tangent"], cl["up"], cl["right"]
    level = np.abs(t[:, 1]) <= SIN45
    cos_slope = np.sqrt(np.maximum(0.0, 1.0 - t[:, 1] ** 2))
    roll = np.radians(cl["roll"])
    want_u, want_r = cos_slope * np.cos(roll), -cos_slope * np.sin(roll)
    err = np.minimum(*(np.maximum(np.abs(u[:, 1] - s * want_u), np.abs(r[:, 1] - s * want_r))
                       for s in (1.0, -1.0)))  # fmt: skip
    bad = np.flatnonzero(level & (err > BANK_TOL))
    if len(bad) == 0:
        return []
    i = int(bad[np.argmax(err[bad])])
    return [f"{_where(cl, i)}: bank differs from the roll by {err[i]:.3f} on a level part "
            f"(promise 1; samples off: {len(bad)})"]  # fmt: skip


def _pairs(cl: dict, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Consecutive sample pairs, the closing pair (last → first) included on a closed track."""
    n = len(cl["s"])
    a = np.arange(n if closed else n - 1)
    return a, (a + 1) % n


def check_smooth(cl: dict, closed: bool) -> list[str]:
    """Promise 3: U and R turn at most 30° per metre between consecutive samples."""
    a, b = _pairs(cl, closed)
    dist = np.maximum(np.linalg.norm(cl["position"][b] - cl["position"][a], axis=1), 1e-9)
    problems = []
    for name in ("up", "right"):
        v = cl[name]
        angle = np.degrees(np.arccos(np.clip(_dot(v[a], v[b]), -1.0, 1.0)))
        rate = angle / dist
        i = int(np.argmax(rate))
        if rate[i] > MAX_TURN:
            problems.append(f"{_where(cl, int(a[i]))}: {name} turns {rate[i]:.0f}°/m to the next "
                            "sample (at most 30°/m, promise 3)")  # fmt: skip
    return problems


def check_spacing(cl: dict, closed: bool) -> list[str]:
    """Promise 7 (at most 2 m apart), and no sample repeated (a joint appears once)."""
    a, b = _pairs(cl, closed)
    gap = np.linalg.norm(cl["position"][b] - cl["position"][a], axis=1)
    problems = []
    i = int(np.argmax(gap))
    if gap[i] > MAX_GAP:
        problems.append(f"{_where(cl, int(a[i]))}: next sample {gap[i]:.2f} m away "
                        "(at most 2 m, promise 7)")  # fmt: skip
    same = np.flatnonzero(gap <= 1e-6)
    if len(same):
        i = int(a[same[0]])
        if closed and i == len(gap) - 1:
            problems.append("the last sample is a copy of the first (a closed track's seam "
                            "appears once)")  # fmt: skip
        else:
            problems.append(f"{_where(cl, i)}: the next sample is at the same place "
                            "(a repeated sample or joint)")  # fmt: skip
    return problems


def check_order(cl: dict, closed: bool, length: float) -> list[str]:
    """s runs from 0 up the track; segment numbers count up from 0 in steps of 0 or 1."""
    s, seg = cl["s"], cl["segment"]
    problems = []
    if abs(s[0]) > 1e-6:
        problems.append(f"s starts at {s[0]:.3f}, not 0")
    if np.any(np.diff(s) <= 0):
        problems.append(f"{_where(cl, int(np.argmax(np.diff(s) <= 0)))}: s does not increase")
    if closed and s[-1] >= length:
        problems.append(f"the last s {s[-1]:.3f} is not below the length {length:.3f}")
    if not closed and abs(s[-1] - length) > 1e-6 * max(1.0, length):
        problems.append(f"the last s {s[-1]:.3f} is not the length {length:.3f}")
    steps = np.diff(seg)
    if np.any(seg != np.round(seg)) or seg[0] != 0 or np.any((steps != 0) & (steps != 1)):
        problems.append("segment: must count up from 0 in driving order")
    return problems


def check_centerline(doc: dict) -> list[str]:
    problems = centerline_header(doc)
    cl, more = centerline_arrays(doc)
    problems += more
    if problems:
        return problems
    closed, length = doc["closed"], float(doc["length"])
    return (check_order(cl, closed, length) + check_frames(cl) + check_level(cl)
            + check_smooth(cl, closed) + check_spacing(cl, closed)
            + check_cross_sections(doc, cl))  # fmt: skip


def check_cross_sections(doc: dict, cl: dict) -> list[str]:
    """curl, walls and surface: one per sample, in range, one surface per segment."""
    n, problems = len(cl["s"]), []
    for name, shape, top in (("curl", (n,), MAX_CURL), ("walls", (n, 2), MAX_WALL)):
        try:
            a = np.asarray(doc[name], dtype=np.float64)
        except KeyError:
            problems.append(f"{name}: missing")
            continue
        except (TypeError, ValueError):
            problems.append(f"{name}: not a list of numbers")
            continue
        if a.shape != shape:
            problems.append(f"{name}: expected shape {shape}, got {a.shape}")
        elif not (np.isfinite(a).all() and (a >= 0.0).all() and (a <= top).all()):
            i = int(np.flatnonzero(~((a >= 0.0) & (a <= top)).reshape(n, -1).all(axis=1))[0])
            problems.append(f"{name}: must be between 0 and {top:g} at {_where(cl, i)}")
    names = doc.get("surface")
    if not isinstance(names, list) or len(names) != n:
        return problems + [f"surface: expected a list of {n} names"]
    unknown = [i for i, x in enumerate(names) if x not in SURFACES]
    if unknown:
        return problems + [f"surface: unknown {names[unknown[0]]!r} at {_where(cl, unknown[0])}"]
    codes = np.array([SURFACES.index(x) for x in names])
    seg = cl["segment"]
    split = np.flatnonzero((codes[1:] != codes[:-1]) & (seg[1:] == seg[:-1]))
    if len(split):
        problems.append(f"surface: changes within a segment at {_where(cl, int(split[0]) + 1)}")
    return problems


def centerline_surfaces(doc: dict) -> set[str] | None:
    names = doc.get("surface")
    return set(names) if isinstance(names, list) and all(x in SURFACES for x in names) else None


def glb_materials(doc: dict) -> tuple[set[str], list[str]]:
    """The surfaces of a glTF document's primitives: one material each, named after it."""
    materials, problems, used = doc.get("materials", []), [], {}
    for m, mesh in enumerate(doc.get("meshes", [])):
        for p, prim in enumerate(mesh.get("primitives", [])):
            where, k = f"meshes[{m}].primitives[{p}]", prim.get("material")
            if not isinstance(k, int) or not 0 <= k < len(materials):
                problems.append(f"{where}: no material")
            elif k in used:
                problems.append(f"{where}: shares material {k} with {used[k]}")
            else:
                used[k] = where
    names = [mat.get("name") for mat in materials]
    for k, name in enumerate(names):
        if name not in SURFACES:
            problems.append(f"materials[{k}]: {name!r} is not a surface name")
        elif names.index(name) != k:
            problems.append(f"materials[{k}]: a second material named {name!r}")
    return {x for x in names if x in SURFACES}, problems


# --- meshes: readers ---------------------------------------------------------------------------
# A mesh is read into: positions (V, 3); tris (F, 3) position indices; normal (F, 3, 3) and
# v (F, 3), the normal and texture v of each triangle corner (OBJ indexes them separately).


def _obj_index(token: str, count: int) -> int:
    i = int(token)
    return i - 1 if i > 0 else count + i  # negative: relative to the end of the list so far


def _obj_faces(face_lines: list[tuple[list[str], int, int, int]]) -> np.ndarray:
    """(F, 3, 3) indices (position, uv, normal; -1 absent), polygons split into fans."""
    corners = []
    for tokens, nv, nt, nn in face_lines:
        poly = []
        for tok in tokens:
            parts = (tok.split("/") + ["", ""])[:3]
            counts = (nv, nt, nn)
            poly.append([_obj_index(p, c) if p else -1 for p, c in zip(parts, counts, strict=True)])
        corners.extend((poly[0], poly[k], poly[k + 1]) for k in range(1, len(poly) - 1))
    return np.array(corners, dtype=np.int64).reshape(-1, 3, 3)


def load_obj(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise Unreadable(f"cannot read: {e}") from None
    data = {"v": [], "vt": [], "vn": []}
    faces, materials = [], []
    try:
        for line in lines:
            tokens = line.split()
            if not tokens:
                continue
            key = tokens[0]
            if key in data:
                data[key].append([float(x) for x in tokens[1:4]])
            elif key == "f":
                if len(tokens) < 4:
                    raise ValueError(f"a face with fewer than 3 corners: {line!r}")
                faces.append((tokens[1:], len(data["v"]), len(data["vt"]), len(data["vn"])))
            elif key == "usemtl":
                materials.append(line[len("usemtl") :].strip())
        pos = np.array(data["v"], dtype=np.float64).reshape(-1, 3)
        corners = _obj_faces(faces)
    except ValueError as e:
        raise Unreadable(f"not a readable OBJ file: {e}") from None
    mesh = _corner_mesh(pos, data["vt"], data["vn"], corners)
    mesh["problems"] += [f"usemtl {x!r}: not a surface name" for x in materials
                         if x not in SURFACES]  # fmt: skip
    mesh["surfaces"] = {x for x in materials if x in SURFACES}
    return mesh


def _corner_mesh(pos, uvs, normals, corners) -> dict:
    """Resolve the OBJ corner indices into per-corner normals and v; range-check them."""
    if len(corners) == 0:
        raise Unreadable("no faces")
    mesh = {"positions": pos, "tris": corners[:, :, 0], "problems": []}
    for key, table, col, width in (("v", uvs, 1, 2), ("normal", normals, 2, 3)):
        idx = corners[:, :, col]
        if len(table) == 0 or np.any(idx < 0):
            mesh["problems"].append(f"some corners have no {'uv' if key == 'v' else 'normal'}")
            mesh[key] = None
            continue
        arr = np.array([row[:width] + [0.0] * (width - len(row)) for row in table])
        if idx.max() >= len(arr):
            raise Unreadable(f"a face refers to a {key} that does not exist")
        mesh[key] = arr[idx, 1] if key == "v" else arr[idx]
    if len(pos) == 0 or corners[:, :, 0].min() < 0 or corners[:, :, 0].max() >= len(pos):
        raise Unreadable("a face refers to a vertex that does not exist (or there are none)")
    return mesh


_COMPONENT = {5120: "i1", 5121: "u1", 5122: "i2", 5123: "u2", 5125: "u4", 5126: "f4"}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963


def glb_chunks(blob: bytes) -> tuple[dict, bytes, list[str]]:
    """The JSON and BIN chunks of a GLB file, with problems in its framing."""
    if len(blob) < 20:
        raise Unreadable("too short for a glTF binary file")
    magic, version, length = struct.unpack_from("<4sII", blob, 0)
    if magic != b"glTF":
        raise Unreadable("not a glTF binary file (bad magic)")
    problems = []
    if version != 2:
        problems.append(f"glTF container version {version}, expected 2")
    if length != len(blob):
        problems.append(f"header length {length} but the file has {len(blob)} bytes")
    chunks, offset = [], 12
    while offset + 8 <= len(blob):
        size, kind = struct.unpack_from("<II", blob, offset)
        if size % 4:
            problems.append(f"chunk at byte {offset} is not padded to 4 bytes")
        chunks.append((kind, blob[offset + 8 : offset + 8 + size]))
        offset += 8 + size
    if not chunks or chunks[0][0] != 0x4E4F534A:
        raise Unreadable("the first chunk is not JSON")
    try:
        doc = json.loads(chunks[0][1].decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise Unreadable(f"the JSON chunk does not parse: {e}") from None
    bin_chunk = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == 0x004E4942 else b""
    return doc, bin_chunk, problems


def glb_buffer_views(doc: dict, bin_chunk: bytes) -> tuple[list[bytes], list[str]]:
    """The bytes of every bufferView (all in the GLB's BIN chunk), checking offsets and sizes."""
    problems = []
    buffers = doc.get("buffers", [])
    if len(buffers) != 1 or "uri" in buffers[0]:
        raise Unreadable("expected exactly one buffer, the BIN chunk")
    size = buffers[0].get("byteLength", -1)
    if not 0 <= len(bin_chunk) - size < 4:
        problems.append(f"buffer byteLength {size} does not match the BIN chunk "
                        f"({len(bin_chunk)} bytes)")  # fmt: skip
    views = []
    for i, view in enumerate(doc.get("bufferViews", [])):
        start, count = view.get("byteOffset", 0), view.get("byteLength", 0)
        if start % 4:
            problems.append(f"bufferViews[{i}].byteOffset {start} is not a multiple of 4")
        if start + count > min(size, len(bin_chunk)):
            raise Unreadable(f"bufferViews[{i}] runs past the end of the buffer")
        views.append(bin_chunk[start : start + count])
    return views, problems


def glb_accessor(doc: dict, views: list[bytes], index: int, role: str) -> tuple[np.ndarray, list]:
    """Accessor data as an (count, width) array; role 'vertex' or 'index' for target checks."""
    acc = doc["accessors"][index]
    where = f"accessors[{index}]"
    problems = []
    if "sparse" in acc or "bufferView" not in acc:
        raise Unreadable(f"{where}: sparse or view-less accessors are not supported")
    vi = acc["bufferView"]
    view = doc["bufferViews"][vi]
    want = _ARRAY_BUFFER if role == "vertex" else _ELEMENT_ARRAY_BUFFER
    if view.get("target") != want:
        problems.append(f"bufferViews[{vi}].target is {view.get('target')}, expected {want}")
    dtype = np.dtype(_COMPONENT[acc["componentType"]]).newbyteorder("<")
    width, count = _WIDTH[acc["type"]], acc["count"]
    offset = acc.get("byteOffset", 0)
    if (offset + view.get("byteOffset", 0)) % dtype.itemsize:
        problems.append(f"{where} is not aligned to its component size")
    stride = view.get("byteStride", dtype.itemsize * width)
    if role == "index" and "byteStride" in view:
        problems.append(f"bufferViews[{vi}] holds indices but has a byteStride")
    raw = views[vi]
    if count and offset + stride * (count - 1) + dtype.itemsize * width > len(raw):
        raise Unreadable(f"{where} runs past the end of its bufferView")
    # rows of `stride` bytes from `offset`, each starting with `width` components
    raw_bytes = np.frombuffer(raw, np.uint8)[offset:]
    rows = np.lib.stride_tricks.as_strided(raw_bytes, (count, width * dtype.itemsize), (stride, 1))
    data = rows.copy().view(dtype).reshape(count, width)
    return data, problems


def _check_bounds(acc: dict, data: np.ndarray, where: str) -> list[str]:
    """POSITION must carry min and max, equal to the data's (the Khronos rule)."""
    if "min" not in acc or "max" not in acc:
        return [f"{where}: POSITION accessor without min/max"]
    lo, hi = np.asarray(acc["min"], np.float32), np.asarray(acc["max"], np.float32)
    if not (np.array_equal(lo, data.min(axis=0)) and np.array_equal(hi, data.max(axis=0))):
        return [f"{where}: POSITION min/max do not match the data"]
    return []


def glb_primitive(doc: dict, views: list[bytes], prim: dict, where: str) -> tuple[dict, list]:
    """One triangle primitive as a corner mesh."""
    if prim.get("mode", 4) != 4:
        raise Unreadable(f"{where}: only triangle primitives are supported")
    attrs = prim.get("attributes", {})
    if "POSITION" not in attrs:
        raise Unreadable(f"{where}: no POSITION attribute")
    problems = []
    pos, more = glb_accessor(doc, views, attrs["POSITION"], "vertex")
    problems += more + _check_bounds(doc["accessors"][attrs["POSITION"]], pos, where)
    if "indices" in prim:
        idx, more = glb_accessor(doc, views, prim["indices"], "index")
        problems += more
        tris = idx.reshape(-1).astype(np.int64)
    else:
        tris = np.arange(len(pos), dtype=np.int64)
    if len(tris) % 3 or (len(tris) and (tris.min() < 0 or tris.max() >= len(pos))):
        raise Unreadable(f"{where}: indices out of range or not whole triangles")
    tris = tris.reshape(-1, 3)
    mesh = {"positions": pos.astype(np.float64), "tris": tris, "normal": None, "v": None}
    for key, attr in (("normal", "NORMAL"), ("v", "TEXCOORD_0")):
        if attr not in attrs:
            problems.append(f"{where}: no {attr} attribute")
            continue
        data, more = glb_accessor(doc, views, attrs[attr], "vertex")
        problems += more
        if len(data) != len(pos):
            problems.append(f"{where}: {attr} has {len(data)} entries for {len(pos)} vertices")
            continue
        mesh[key] = data[tris].astype(np.float64) if key == "normal" else data[tris, 1]
    return mesh, problems


def load_glb(path: str) -> dict:
    try:
        with open(path, "rb") as f:
            blob = f.read()
    except OSError as e:
        raise Unreadable(f"cannot read: {e}") from None
    doc, bin_chunk, problems = glb_chunks(blob)
    if doc.get("asset", {}).get("version") != "2.0":
        problems.append("asset.version is not '2.0'")
    try:
        views, more = glb_buffer_views(doc, bin_chunk)
        problems += more
        meshes = []
        for m, mesh in enumerate(doc.get("meshes", [])):
            for p, prim in enumerate(mesh.get("primitives", [])):
                part, more = glb_primitive(doc, views, prim, f"meshes[{m}].primitives[{p}]")
                meshes.append(part)
                problems += more
    except (KeyError, IndexError, TypeError) as e:
        raise Unreadable(f"malformed glTF JSON ({type(e).__name__}: {e})") from None
    if not meshes:
        raise Unreadable("no mesh primitives")
    merged = _merge(meshes)
    merged["surfaces"], more = glb_materials(doc)
    merged["problems"] = problems + more
    return merged


def _merge(parts: list[dict]) -> dict:
    offsets = np.cumsum([0] + [len(p["positions"]) for p in parts[:-1]])
    tris = [p["tris"] + o for p, o in zip(parts, offsets, strict=True)]
    out = {"positions": np.concatenate([p["positions"] for p in parts])}
    out["tris"] = np.concatenate(tris)
    for key in ("normal", "v"):
        have = all(p[key] is not None for p in parts)
        out[key] = np.concatenate([p[key] for p in parts]) if have else None
    return out


# --- meshes: checks ----------------------------------------------------------------------------
def weld(positions: np.ndarray, tol: float = WELD) -> np.ndarray:
    """Welded vertex id per vertex: points closer than tol/2 on each axis always join.

    Rounding to one grid would split a pair that straddles a cell border; on one of 8 grids
    shifted by half a cell per axis any such pair shares a cell, and the ids are the connected
    components of "shares a cell on some grid".
    """
    scaled = positions / tol
    groups = []
    for shift in np.ndindex(2, 2, 2):
        cells = np.floor(scaled + 0.5 * np.array(shift)).astype(np.int64)
        groups.append(np.unique(cells, axis=0, return_inverse=True)[1].reshape(-1))
    labels = np.arange(len(positions))
    while True:
        new = labels
        for g in groups:
            low = np.full(g.max() + 1, len(positions))
            np.minimum.at(low, g, new)
            new = low[g]
        if np.array_equal(new, labels):
            break
        labels = new
    return np.unique(labels, return_inverse=True)[1].reshape(-1)


def check_edges(ids: np.ndarray, pos: np.ndarray, tris: np.ndarray) -> list[str]:
    """Every edge in exactly two triangles, once in each direction."""
    t = ids[tris]
    n = int(ids.max()) + 1
    degenerate = (t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 2] == t[:, 0])
    problems = []
    if degenerate.any():
        i = int(np.argmax(degenerate))
        problems.append(f"{int(degenerate.sum())} triangles collapse after welding, e.g. at "
                        f"{_xyz(pos[tris[i, 0]])}")  # fmt: skip
    a = np.concatenate((t[:, 0], t[:, 1], t[:, 2]))
    b = np.concatenate((t[:, 1], t[:, 2], t[:, 0]))
    directed, dcount = np.unique(a * n + b, return_counts=True)
    if np.any(dcount > 1):
        e = int(directed[np.argmax(dcount > 1)])
        problems.append(f"{int(np.sum(dcount > 1))} edges are used twice in the same direction "
                        f"(inconsistent winding), e.g. at "
                        f"{_where_edge(e, n, ids, pos)}")  # fmt: skip
    undirected, ucount = np.unique(np.minimum(a, b) * n + np.maximum(a, b), return_counts=True)
    kinds = ((ucount == 1, "belong to only one triangle (a hole: not watertight)"),
             (ucount > 2, "belong to more than two triangles (not a manifold)"))  # fmt: skip
    for bad, what in kinds:
        if bad.any():
            e = int(undirected[np.argmax(bad)])
            problems.append(f"{int(bad.sum())} edges {what}, e.g. at {_where_edge(e, n, ids, pos)}")
    return problems


def _where_edge(code: int, n: int, ids: np.ndarray, pos: np.ndarray) -> str:
    a, b = divmod(code, n)
    pa, pb = pos[np.argmax(ids == a)], pos[np.argmax(ids == b)]
    return _xyz(0.5 * (pa + pb))


def euler_characteristic(ids: np.ndarray, tris: np.ndarray) -> int:
    t = ids[tris]
    n = int(ids.max()) + 1
    a = np.concatenate((t[:, 0], t[:, 1], t[:, 2]))
    b = np.concatenate((t[:, 1], t[:, 2], t[:, 0]))
    edges = len(np.unique(np.minimum(a, b) * n + np.maximum(a, b)))
    return len(np.unique(t)) - edges + len(t)


def check_volume(pos: np.ndarray, tris: np.ndarray) -> list[str]:
    """Outward winding encloses a positive volume (divergence theorem, about the centroid)."""
    p = pos - pos.mean(axis=0)  # about the centroid: less cancellation far from the origin
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    volume = float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
    if volume <= 0:
        return [f"signed volume {volume:.3f} m³ is not positive (faces point inwards)"]
    return []


def check_normals(normal: np.ndarray | None, pos: np.ndarray, tris: np.ndarray) -> list[str]:
    if normal is None:
        return []
    err = np.abs(np.linalg.norm(normal, axis=2) - 1.0)
    if err.max() > NORMAL_TOL:
        f, c = np.unravel_index(int(np.argmax(err)), err.shape)
        return [f"{int(np.sum(err > NORMAL_TOL))} normals are not unit length, e.g. at "
                f"{_xyz(pos[tris[f, c]])} (length {1 + err.max():.4f})"]  # fmt: skip
    return []


def check_v(v: np.ndarray | None, ids: np.ndarray, pos, tris, closed: bool | None) -> list[str]:
    """All corners at one welded vertex share v (closed or unknown: up to a whole number)."""
    if v is None:
        return []
    wid = ids[tris].reshape(-1)
    vv = v.reshape(-1)
    low = np.full(int(ids.max()) + 1, np.inf)
    np.minimum.at(low, wid, vv)
    jump = vv - low[wid]
    whole = np.round(jump)
    problems = []
    bad = np.abs(jump - whole) > V_TOL
    if bad.any():
        k = int(np.argmax(np.abs(jump - whole)))
        problems.append(f"texture v jumps by {jump[k]:.4f} at {_xyz(pos[tris.reshape(-1)[k]])} "
                        f"({int(bad.sum())} corners; v must be continuous)")  # fmt: skip
    wraps = ~bad & (whole != 0)
    if wraps.any() and closed is False:
        k = int(np.argmax(wraps))
        problems.append(f"texture v jumps by {jump[k]:.0f} at {_xyz(pos[tris.reshape(-1)[k]])} "
                        "on an open track")  # fmt: skip
    return problems


def check_mesh(mesh: dict, closed: bool | None) -> tuple[list[str], str]:
    """Problems of a mesh, and a note on how `closed` was decided."""
    pos, tris = mesh["positions"], mesh["tris"]
    problems = list(mesh.get("problems", []))
    if len(tris) == 0:
        return problems + ["no triangles"], ""
    if not np.isfinite(pos).all():
        return problems + ["non-finite vertex positions"], ""
    ids = weld(pos)
    problems += check_edges(ids, pos, tris)
    euler = euler_characteristic(ids, tris)
    note = ""
    if closed is None:
        if euler in (0, 2):
            closed = euler == 0
            note = f" ({'closed' if closed else 'open'} track, inferred from the topology)"
        else:
            problems.append(f"Euler characteristic {euler}: neither a closed track (0) "
                            "nor an open one (2)")  # fmt: skip
    elif euler != (0 if closed else 2):
        shape = "0 for a closed track (a torus)" if closed else "2 for an open track (capped)"
        problems.append(f"Euler characteristic {euler}, expected {shape}")
    problems += check_volume(pos, tris)
    problems += check_normals(mesh["normal"], pos, tris)
    problems += check_v(mesh["v"], ids, pos, tris, closed)
    return problems, note


# --- driver ------------------------------------------------------------------------------------
def _stem(path: str) -> str:
    dot = path.rfind(".")
    return path[:dot] if dot > path.rfind("/") else path


def _suffix(path: str) -> str:
    return path[len(_stem(path)) :].lower()


def centerlines_by_stem(paths: list[str]) -> dict[str, dict]:
    """Each readable centre line among `paths`, by stem: read once, then checked against the
    mesh of the same name (its loop, its surfaces, its curl)."""
    out = {}
    for path in paths:
        if _suffix(path) == ".json":
            try:
                out[_stem(path)] = load_centerline(path)
            except Unreadable:
                continue
    return out


def closed_by_stem(docs: dict[str, dict]) -> dict[str, bool]:
    """`closed` of each centre line, so a mesh of the same name is checked with it."""
    return {stem: doc["closed"] for stem, doc in docs.items()
            if isinstance(doc.get("closed"), bool)}  # fmt: skip


def surfaces_by_stem(docs: dict[str, dict]) -> dict[str, set[str]]:
    """The surfaces of each centre line, which a mesh of the same name must match."""
    out = {}
    for stem, doc in docs.items():
        names = centerline_surfaces(doc)
        if names is not None:
            out[stem] = names
    return out


def sections_by_stem(docs: dict[str, dict]) -> dict[str, dict]:
    """Each valid centre line with its curl, so a mesh of the same name is checked against it."""
    out = {}
    for stem, doc in docs.items():
        cl, problems = centerline_arrays(doc)
        try:
            curl = np.asarray(doc["curl"], dtype=np.float64)
        except (KeyError, TypeError, ValueError):
            continue
        if not problems and curl.shape == cl["s"].shape and np.isfinite(curl).all():
            out[stem] = dict(cl, curl=curl)
    return out


def arc_edges(cl: dict) -> np.ndarray:
    """(n, 2, 3) where the curl puts the road's left and right edge at each sample."""
    theta = np.radians(np.clip(cl["curl"], 0.0, 360.0))
    half = 0.5 * theta
    # r·sin(θ/2) and r·(1 − cos(θ/2)) with r = w/θ, written to be exact at θ = 0
    side = 0.5 * cl["width"] * np.sinc(half / np.pi)
    lift = 0.5 * cl["width"] * (0.5 * half) * np.sinc(0.5 * half / np.pi) ** 2
    pos, right, up = cl["position"], cl["right"], cl["up"]
    return np.stack([pos + sign * side[:, None] * right + lift[:, None] * up
                     for sign in (-1.0, 1.0)], axis=1)  # fmt: skip


def check_arc_ends(mesh: dict, cl: dict | None) -> list[str]:
    """Every road edge the centre line's curl and width predict is a vertex of the mesh."""
    if cl is None:
        return []
    want = arc_edges(cl).reshape(-1, 3)
    pos = mesh["positions"]
    order = np.argsort(pos[:, 0], kind="stable")
    xs = pos[order, 0]
    lo = np.searchsorted(xs, want[:, 0] - ARC_END_TOL, side="left")
    hi = np.searchsorted(xs, want[:, 0] + ARC_END_TOL, side="right")
    missing = []
    for i, (a, b) in enumerate(zip(lo.tolist(), hi.tolist(), strict=True)):
        near = pos[order[a:b]] - want[i]
        if b <= a or np.einsum("ij,ij->i", near, near).min() > ARC_END_TOL**2:
            missing.append(i)
    if not missing:
        return []
    i = missing[0] // 2
    side = "right" if missing[0] % 2 else "left"
    return [f"{_where(cl, i)}: no mesh vertex at the road's {side} edge {_xyz(want[missing[0]])} "
            f"for curl {cl['curl'][i]:.1f}° and width {cl['width'][i]:.2f} m "
            f"({len(missing)} edges missing)"]  # fmt: skip


def check_file(path: str, closed: dict[str, bool],
               surfaces: dict[str, set[str]] | None = None,
               sections: dict[str, dict] | None = None) -> tuple[list[str], str]:  # fmt: skip
    suffix = _suffix(path)
    try:
        if suffix == ".json":
            return check_centerline(load_centerline(path)), ""
        if suffix in (".obj", ".glb"):
            mesh = load_obj(path) if suffix == ".obj" else load_glb(path)
            problems, note = check_mesh(mesh, closed.get(_stem(path)))
            want = (surfaces or {}).get(_stem(path))
            if want is not None and mesh["surfaces"] != want:
                problems.append(f"surfaces {sorted(mesh['surfaces'])}, but the centre line has "
                                f"{sorted(want)}")  # fmt: skip
            problems += check_arc_ends(mesh, (sections or {}).get(_stem(path)))
            return problems, note
    except Unreadable as e:
        return [str(e)], ""
    return [f"unknown file type {suffix or '(none)'!r}: expected .obj, .glb or .json"], ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="+", help="exported .obj, .glb and centre-line .json files")
    args = parser.parse_args(argv)
    docs = centerlines_by_stem(args.files)
    closed, surfaces = closed_by_stem(docs), surfaces_by_stem(docs)
    sections = sections_by_stem(docs)
    failed = False
    for path in args.files:
        problems, note = check_file(path, closed, surfaces, sections)
        for p in problems:
            print(f"{path}: {p}")
        if problems:
            failed = True
        else:
            print(f"OK {path}{note}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
