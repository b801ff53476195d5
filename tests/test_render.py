"""The rendering library, headless: a real frame read back and checked pixel by pixel, the
matrix conventions, picking rays, culling and per-segment uploads.

One offscreen window and renderer serve the whole module (opening them takes about a second).
"""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
os.environ.setdefault("GFORCE_GL_DEBUG", "1")  # report GL errors (when this module loads GL)

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from gforce.gfx import mat, scene  # noqa: E402
from gforce.gfx.camera import Camera, ChaseCamera, OrbitCamera  # noqa: E402
from gforce.gfx.car_model import build_car  # noqa: E402
from gforce.gfx.textures import checker_image, road_image  # noqa: E402
from gforce.track.build import TrackGeometry  # noqa: E402
from gforce.track.design import from_parametric  # noqa: E402
from gforce.track.model import Track  # noqa: E402

SIZE = (640, 360)


def oval() -> Track:
    """A flat 600 m x 300 m ellipse (every turn within what a car can follow)."""

    def curve(u):
        a = 2 * np.pi * u
        x = 300 * np.cos(a)
        z = 150 * np.sin(a)
        return np.stack((x, np.zeros_like(x), z), -1)

    return from_parametric(curve, 16, True, width=14.0, checkpoint_joints=[4, 8, 12])


@pytest.fixture(scope="module")
def gfx():
    from gforce.gfx.renderer import Renderer
    from gforce.window import open_window

    win = open_window(SIZE, offscreen=True)
    renderer = Renderer(win)
    geom = TrackGeometry(oval())
    renderer.set_track(geom)
    yield win, renderer, geom
    renderer.delete()
    win.close()


def straight_pose(geom):
    """Car pose on the middle of a straight (the sample with the least curvature)."""
    cl = geom.centerline()
    turn = np.linalg.norm(np.diff(cl.tangent, axis=0), axis=1)
    i = int(np.argmin(np.convolve(turn, np.ones(40), "same")[50:-50])) + 50
    return cl.position[i], cl.tangent[i], cl.up[i]


def chase_frame(win, renderer, geom, hud=None):
    pos, fwd, up = straight_pose(geom)
    cam = ChaseCamera().update(pos, fwd, up, 1 / 60, win.size)
    renderer.draw_frame(cam, mat.from_frame(pos, fwd, up), [], [], hud)
    return win.read_pixels(), cam


# --- a frame, pixel by pixel --------------------------------------------------------------
def test_chase_frame_shows_sky_road_and_car(gfx, tmp_path):
    win, renderer, geom = gfx
    px, _ = chase_frame(win, renderer, geom)
    h, w = px.shape[:2]
    assert (h, w) == (SIZE[1], SIZE[0]) and px.dtype == np.uint8
    rgb = px.astype(float)

    top = rgb[: h // 10].reshape(-1, 3).mean(axis=0)
    assert top[2] > top[0] + 40 and top[2] > 150, f"top rows are not sky blue: {top}"

    road = rgb[int(h * 0.85) : int(h * 0.95), int(w * 0.3) : int(w * 0.42)].reshape(-1, 3)
    grey = np.median(road, axis=0)
    assert np.ptp(grey) < 20 and 35 < grey.mean() < 150, f"lower middle is not road grey: {grey}"

    car = rgb[int(h * 0.5) : int(h * 0.72), int(w * 0.4) : int(w * 0.6)].reshape(-1, 3)
    red = (car[:, 0] > 120) & (car[:, 1] < 80) & (car[:, 2] < 80)
    assert red.mean() > 0.15, "the red car is not in the centre-lower area"
    assert not ((rgb[:, :, 0] > 120) & (rgb[:, :, 1] < 80))[: h // 3].any(), "red above the car"

    path = win.save_screenshot(tmp_path / "chase.png")
    shot = pygame.image.load(str(path))
    assert shot.get_size() == (w, h)
    assert np.array_equal(pygame.surfarray.array3d(shot).transpose(1, 0, 2), px)


def test_hud_is_drawn_and_its_text_cached(gfx):
    win, renderer, geom = gfx
    hud = scene.Hud(speed=123.0, lap=1, laps=3, lap_time=12.5, engine_temp=0.4,
                    status="status line", splits=[scene.Split("CP 1", 10.0, -0.2)])  # fmt: skip
    plain, _ = chase_frame(win, renderer, geom)
    with_hud, _ = chase_frame(win, renderer, geom, hud)
    h, w = plain.shape[:2]
    changed = np.any(plain != with_hud, axis=2)
    assert changed[: h // 3, : w // 3].mean() > 0.2  # the lap panel, top left
    assert changed[-h // 3 :, -w // 3 :].mean() > 0.2  # speed and engine, bottom right
    assert changed[-8:].mean() > 0.3  # the status line
    renders = renderer.hud.atlas.renders
    chase_frame(win, renderer, geom, hud)
    assert renderer.hud.atlas.renders == renders, "unchanged text was rendered again"


def test_editor_overlay_marker_lands_on_its_point(gfx):
    win, renderer, geom = gfx
    orbit = OrbitCamera()
    pts = np.array([p.pos for p in geom.track.points])
    orbit.frame(pts)
    cam = orbit.camera(win.size)
    marker = scene.Markers(pts[:1], np.array([[1.0, 0.0, 1.0]]), 16.0)
    line = scene.Lines(pts[:8], (1.0, 1.0, 0.0, 1.0), 3.0)
    renderer.draw_frame(cam, None, [], [line, marker], None)
    px = win.read_pixels().astype(int)
    ((x, y),), in_front = cam.project(pts[:1])
    assert in_front[0]
    spot = px[int(y) - 3 : int(y) + 4, int(x) - 3 : int(x) + 4].reshape(-1, 3)
    assert ((spot[:, 0] > 200) & (spot[:, 1] < 60) & (spot[:, 2] > 200)).mean() > 0.5


def test_gates_are_drawn_in_their_state_colour(gfx):
    win, renderer, geom = gfx
    pos, fwd, up = straight_pose(geom)
    cam = ChaseCamera().update(pos, fwd, up, 1 / 60, win.size)
    ahead = pos + fwd * 25.0
    gate = scene.Gate(ahead, fwd, up, 14.0, scene.CHECKPOINT, scene.PASSED)
    renderer.draw_frame(cam, None, [gate], [], None)
    px = win.read_pixels().astype(int)
    green = (px[..., 1] > 150) & (px[..., 0] < 120) & (px[..., 2] < 140)
    assert green.sum() > 200, "no green banner for a passed gate"


# --- matrices, cameras, picking -----------------------------------------------------------
def test_mat_conventions_project_points_where_expected():
    view = mat.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0))
    proj = mat.perspective(90.0, 1.0, 0.1, 100.0)
    vp = mat.multiply(view, proj)
    assert vp.dtype == np.float32 and vp.shape == (4, 4)
    px, front = mat.project(vp, [(0, 0, -5), (5, 0, -5), (0, 5, -5), (0, 0, 5)], (200, 100))
    assert np.allclose(px[0], (100, 50)) and front[0]
    assert np.allclose(px[1], (200, 50))  # 45 degrees right: the right edge
    assert np.allclose(px[2], (100, 0))  # up is the top row
    assert not front[3]  # behind the camera
    # Row vectors: a model matrix goes first; from_frame maps -z to forward.
    model = mat.from_frame((10, 0, 0), (1, 0, 0), (0, 1, 0))
    assert np.allclose(mat.transform_points(model, [(0, 0, -2)]), [(12, 0, 0)])
    assert np.allclose(mat.transform_points(model, [(1, 0, 0)]), [(10, 0, 1)])  # x is right
    assert np.isclose(np.linalg.det(model[:3, :3]), 1.0)


def test_frustum_accepts_a_sphere_in_front_and_rejects_one_behind():
    cam = Camera(np.zeros(3), np.array([0.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0]), (800, 600))
    planes = cam.frustum()
    assert mat.sphere_in_frustum(planes, (0, 0, -20), 1.0)
    assert not mat.sphere_in_frustum(planes, (0, 0, 20), 1.0)
    assert not mat.sphere_in_frustum(planes, (500, 0, -20), 1.0)  # far off to the right
    assert mat.sphere_in_frustum(planes, (0, 0, 0.5), 1.0)  # straddles the near plane
    assert not mat.sphere_in_frustum(planes, (0, 0, -5000), 1.0)  # beyond the far plane
    vis = mat.spheres_in_frustum(planes, [(0, 0, -20), (0, 0, 20)], [1.0, 1.0])
    assert vis.tolist() == [True, False]


def test_screen_ray_through_the_centre_is_the_camera_forward():
    eye, target = np.array([3.0, 4.0, 5.0]), np.array([-2.0, 1.0, -7.0])
    cam = Camera(eye, target, np.array([0.0, 1.0, 0.0]), (1280, 720), fov_y=60.0)
    origin, d = cam.screen_ray((1280 - 1) / 2, (720 - 1) / 2)
    assert np.allclose(origin, eye)
    assert np.allclose(d, cam.forward, atol=1e-9)
    # Any pixel: the ray passes through the point that projects there.
    p = np.array([[1.0, 2.0, -3.0]])
    ((mx, my),), _ = cam.project(p)
    o, d = cam.screen_ray(mx - 0.5, my - 0.5)
    closest = o + d * np.dot(p[0] - o, d)
    assert np.linalg.norm(closest - p[0]) < 1e-6


def test_chase_camera_follows_the_car_upside_down():
    chase = ChaseCamera()
    pos, fwd, up = np.array([0.0, 30.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0, -1.0, 0])
    chase.reset(fwd, up)
    cam = chase.update(pos, fwd, up, 1 / 60)
    assert cam.up[1] < -0.99  # at the top of a loop the camera is inverted with the car
    assert cam.eye[1] < pos[1]  # "above" the car is below it
    assert np.dot(cam.forward, fwd) > 0.9


def test_orbit_camera_pans_zooms_and_frames():
    orbit = OrbitCamera(yaw=0.0, pitch=30.0, distance=100.0)
    before = orbit.camera().eye.copy()
    orbit.zoom(1)
    assert orbit.distance < 100.0
    orbit.pan(100, 0)
    assert orbit.target[0] < 0  # dragging right moves the view's target left
    orbit.lift(-50)
    assert orbit.target[1] > 0
    orbit.frame([(0, 0, 0), (100, 0, 100)])
    assert np.allclose(orbit.target, (50, 0, 50))
    assert not np.allclose(orbit.camera().eye, before)


# --- the track on the GPU -----------------------------------------------------------------
def read_buffer(gpu, nbytes=None):
    from OpenGL import GL

    nbytes = gpu.vertex_count * 36 if nbytes is None else nbytes
    GL.glBindBuffer(GL.GL_ARRAY_BUFFER, gpu.vbo)
    return np.frombuffer(GL.glGetBufferSubData(GL.GL_ARRAY_BUFFER, 0, nbytes), np.uint8)


def test_updating_a_segment_uploads_only_that_segment(gfx):
    win, renderer, geom = gfx
    track = geom.track
    k = 5
    handle = track.segments[k][1]  # a handle: segment k and at most its neighbour change
    before_uploads = [s.uploads for s in renderer.track.segments]
    before_data = [read_buffer(s.gpu).copy() for s in renderer.track.segments]
    old = track.points[handle].pos
    track.points[handle].pos = (old[0], old[1] + 3.0, old[2])
    try:
        changed = geom.rebuild({k})
        assert k in changed and len(changed) <= 2
        renderer.update_track(geom, changed)
        after = [s.uploads for s in renderer.track.segments]
        assert [a - b for a, b in zip(after, before_uploads, strict=True)] == [
            1 if i in changed else 0 for i in range(len(after))
        ]
        for i, seg in enumerate(renderer.track.segments):
            same = np.array_equal(read_buffer(seg.gpu), before_data[i])
            assert same != (i in changed), f"segment {i}: buffer {'kept' if same else 'changed'}"
        positions = geom.segments[k].mesh.positions
        uploaded = read_buffer(renderer.track.segments[k].gpu, 36 * len(positions))
        assert np.allclose(uploaded.view(np.float32).reshape(-1, 9)[:, :3], positions)
    finally:
        track.points[handle].pos = old
        renderer.update_track(geom, geom.rebuild({k}))


def test_frustum_culling_skips_chunks_behind_the_camera(gfx):
    win, renderer, geom = gfx
    pos, fwd, up = straight_pose(geom)
    look = Camera(pos + up * 2, pos + up * 2 + fwd, up, win.size, far=300.0)
    renderer.draw_frame(look, None, [], [], None)
    total, visible = renderer.stats["chunks"], renderer.stats["visible"]
    assert 0 < visible < total / 2
    away = Camera(pos + up * 400, pos + up * 800, np.array([1.0, 0, 0]), win.size)
    renderer.draw_frame(away, None, [], [], None)
    assert renderer.stats["visible"] == 0


# --- pure data ----------------------------------------------------------------------------
def test_car_model_is_low_poly_with_unit_normals():
    v = build_car()
    assert 300 <= len(v) // 3 <= 1500
    assert np.allclose(np.linalg.norm(v["normal"], axis=1), 1.0, atol=1e-5)
    tris = v["pos"].reshape(-1, 3, 3).astype(np.float64)
    facing = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    assert (np.einsum("ij,ij->i", facing, v["normal"][::3]) > 0).all()  # wound as lit
    lo, hi = v["pos"].min(axis=0), v["pos"].max(axis=0)
    assert lo[1] >= -1e-6 and hi[1] < 1.5  # stands on y = 0
    assert hi[2] - lo[2] > 4.0 and lo[2] < -2.0  # about 4.3 m long, the nose towards -z


def test_road_texture_has_markings_and_curbs():
    img = road_image(256).astype(int)
    row = img[10, :, :3]  # inside a dash (the first 3 m of the period)
    assert row[128].min() > 180  # the dashed centre line
    assert (row[5, 0] > 150) and row[5, 1] < 60  # a red curb stripe at the edge
    assert 40 < np.median(row[60:100], axis=0).mean() < 90  # dark asphalt between
    gap = img[img.shape[0] * 3 // 8, 128, :3]  # 4.5 m: between two dashes
    assert gap.max() < 120
    checker = checker_image(64, cols=4, rows=2)
    assert checker[0, 0, 0] < 50 and checker[0, 20, 0] > 200


def test_the_ghost_car_is_a_translucent_blue_car_over_the_road(gfx):
    win, renderer, geom = gfx
    pos, fwd, up = straight_pose(geom)
    cam = ChaseCamera().update(pos, fwd, up, 1 / 60, win.size)
    renderer.draw_frame(cam, None, [], [], None)
    road = win.read_pixels().astype(float)
    renderer.draw_frame(cam, None, [], [], None, ghost_matrix=mat.from_frame(pos, fwd, up))
    ghost = win.read_pixels().astype(float)
    changed = np.abs(ghost - road).sum(axis=2) > 30
    h, w = changed.shape
    assert changed[int(h * 0.5) : int(h * 0.72), int(w * 0.4) : int(w * 0.6)].mean() > 0.15
    assert changed[: h // 3].mean() < 0.01 and changed[:, : w // 4].mean() < 0.01
    seen = ghost[changed]
    assert (seen[:, 2] > seen[:, 0] + 5).mean() > 0.7, "the ghost is not tinted blue"
    assert not ((seen[:, 0] > 120) & (seen[:, 1] < 80)).any(), "the solid red car shows"
    draw_ghost = renderer.car.draw_ghost
    renderer.car.draw_ghost = lambda model: draw_ghost(model, alpha=1.0)
    try:
        renderer.draw_frame(cam, None, [], [], None, ghost_matrix=mat.from_frame(pos, fwd, up))
        opaque = win.read_pixels().astype(float)
    finally:
        renderer.car.draw_ghost = draw_ghost
    through = np.abs(ghost - road).sum(axis=2)[changed].mean()
    assert through < 0.75 * np.abs(opaque - road).sum(axis=2)[changed].mean(), "not see-through"
    renderer.draw_frame(cam, None, [], [], None)  # the solid car's pass is left as it was
    assert np.array_equal(win.read_pixels().astype(float), road)
