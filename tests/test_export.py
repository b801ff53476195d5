"""Exports (.obj, .glb, centre-line .json), checked by the independent tools/check_exports.py."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pygltflib
import pytest

from gforce.track.build import TrackGeometry
from gforce.track.design import from_parametric
from gforce.track.export import export_arrays, export_track, texture_tile

ROOT = Path(__file__).resolve().parents[1]
CHECKER = ROOT / "tools" / "check_exports.py"
FORMATS = ("obj", "glb", "json")


def circle_curve(u: np.ndarray) -> np.ndarray:
    a = 2 * np.pi * u
    return np.stack((60 * np.cos(a), 0 * u, 60 * np.sin(a)), 1)


def loop_curve(u: np.ndarray) -> np.ndarray:
    a = 2 * np.pi * u
    return np.stack((20 * np.sin(a) + 40 * u, 20 * (1 - np.cos(a)), 8 * u), 1)


@pytest.fixture(scope="module")
def tracks() -> dict[str, TrackGeometry]:
    """A banked flat circuit and an open loop-the-loop (upside down at the top)."""
    circle = from_parametric(circle_curve, 8, True, roll=lambda u: 10 + 10 * np.sin(2 * np.pi * u))
    loop = from_parametric(loop_curve, 8, False, span=(-0.3, 1.3))
    return {"circle": TrackGeometry(circle), "loop": TrackGeometry(loop)}


@pytest.fixture(scope="module")
def exported(tracks, tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("export")
    files = {}
    for name, geom in tracks.items():
        for ext in FORMATS:
            files[f"{name}.{ext}"] = out / f"{name}.{ext}"
            export_track(geom, files[f"{name}.{ext}"])
    return files


def check(*paths: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(CHECKER), *map(str, paths)],
                          capture_output=True, text=True, timeout=60)  # fmt: skip


def test_independent_checker_passes_every_export(exported):
    result = check(*exported.values())
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.splitlines() == [f"OK {p}" for p in exported.values()]


def test_checker_infers_closed_without_the_centre_line(exported):
    result = check(exported["circle.glb"], exported["loop.obj"])
    assert result.returncode == 0, result.stdout
    assert "closed track, inferred" in result.stdout and "open track, inferred" in result.stdout


def test_checker_finds_a_missing_triangle(exported, tmp_path):
    lines = exported["circle.obj"].read_text().splitlines(keepends=True)
    first_face = next(i for i, line in enumerate(lines) if line.startswith("f "))
    broken = tmp_path / "circle.obj"
    broken.write_text("".join(lines[: first_face + 7] + lines[first_face + 8 :]))
    result = check(broken, exported["circle.json"])
    assert result.returncode == 1
    assert "only one triangle (a hole: not watertight)" in result.stdout


def test_checker_finds_a_flipped_up_vector(exported, tmp_path):
    doc = json.loads(exported["loop.json"].read_text())
    doc["up"][30] = [-c for c in doc["up"][30]]
    broken = tmp_path / "loop.json"
    broken.write_text(json.dumps(doc))
    result = check(broken)
    assert result.returncode == 1
    assert "sample 30 " in result.stdout and "right is not tangent × up" in result.stdout
    assert "promise 3" in result.stdout  # the frame flips from one sample to the next


def test_checker_finds_inward_faces(exported, tmp_path):
    text = exported["loop.obj"].read_text().splitlines(keepends=True)
    reversed_faces = [" ".join(["f"] + line.split()[:0:-1]) + "\n" if line.startswith("f ")
                      else line for line in text]  # fmt: skip
    broken = tmp_path / "loop.obj"
    broken.write_text("".join(reversed_faces))
    result = check(broken)
    assert result.returncode == 1 and "faces point inwards" in result.stdout


def test_glb_loads_back_with_the_mesh(tracks, exported):
    gltf = pygltflib.GLTF2().load(str(exported["loop.glb"]))
    mesh = tracks["loop"].mesh()
    prim = gltf.meshes[0].primitives[0]
    assert gltf.asset.generator == "GForce" and gltf.asset.version == "2.0"
    assert gltf.accessors[prim.attributes.POSITION].count == len(mesh.positions)
    assert gltf.accessors[prim.indices].count == mesh.indices.size
    assert gltf.accessors[prim.indices].componentType == pygltflib.UNSIGNED_INT
    assert all(v.byteOffset % 4 == 0 and v.target for v in gltf.bufferViews)


def test_obj_has_one_line_per_vertex_and_triangle(tracks, exported):
    mesh = tracks["circle"].mesh()
    kinds = [line.split(" ", 1)[0] for line in exported["circle.obj"].read_text().splitlines()]
    for kind, count in (("v", len(mesh.positions)), ("vn", len(mesh.normals)),
                        ("vt", len(mesh.uv)), ("f", len(mesh.indices))):  # fmt: skip
        assert kinds.count(kind) == count, kind


def test_centerline_json_is_the_spec_document(tracks, exported):
    doc = json.loads(exported["circle.json"].read_text())
    cl = tracks["circle"].centerline()
    fields = ["s", "position", "tangent", "up", "right", "roll", "width", "segment", "curl",
              "walls", "surface"]  # fmt: skip
    assert list(doc) == ["format", "version", "closed", "length", *fields]
    assert (doc["format"], doc["version"], doc["closed"]) == ("gforce-centerline", 1, True)
    assert doc["length"] == pytest.approx(tracks["circle"].length)
    assert np.array_equal(np.array(doc["up"]), cl.up)
    assert all(len(doc[k]) == len(cl.s) for k in fields)
    assert doc["position"][-1] != doc["position"][0]


def test_closed_texture_repeats_a_whole_number_of_times(tracks):
    geom = tracks["circle"]
    arrays = export_arrays(geom)
    tile = float(arrays["texture_tile"])
    assert tile == pytest.approx(texture_tile(geom.length, True))
    assert geom.length / tile == pytest.approx(round(geom.length / 10.0))
    v = arrays["uv"][:, 1]
    assert v.max() == pytest.approx(geom.length / tile, abs=1e-4)  # the seam's far side
    assert texture_tile(123.0, False) == 10.0


def test_export_arrays_are_plain_arrays(tracks):
    arrays = export_arrays(tracks["loop"])
    mesh = tracks["loop"].mesh()
    assert all(isinstance(a, np.ndarray) for a in arrays.values())
    assert arrays["positions"].shape == mesh.positions.shape
    assert arrays["indices"].dtype == np.uint32 and arrays["indices"].shape == mesh.indices.shape
    assert arrays["position"].shape == (len(arrays["s"]), 3)
    assert not bool(arrays["closed"])


def test_unknown_suffix_is_refused_without_writing(tracks, tmp_path):
    with pytest.raises(ValueError, match="unknown export format"):
        export_track(tracks["loop"], tmp_path / "track.stl")
    assert list(tmp_path.iterdir()) == []


def test_export_replaces_a_file_atomically(tracks, tmp_path):
    out = tmp_path / "track.json"
    out.write_text("old")
    export_track(tracks["loop"], out)
    assert json.loads(out.read_text())["format"] == "gforce-centerline"
    assert [p.name for p in tmp_path.iterdir()] == ["track.json"]  # no temp file left behind
