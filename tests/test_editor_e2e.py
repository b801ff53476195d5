"""The editor end to end: the real game window (headless), driven by injected pygame events.

Every test talks to the program the way a user does: it finds where a point is drawn with the
frame's camera, clicks there, drags, holds and taps keys, types into dialogs, and then checks
the track, the undo history, the window title, the HUD and the files on disk. One window is
shared by the whole module (opening one takes about half a second): a new launch builds a new
document, recovery store and ECS world on it. Each test opens its track through the real open
flow and forgets the history before it starts.
"""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import json  # noqa: E402
import shutil  # noqa: E402
import unicodedata  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from gforce import resources  # noqa: E402
from gforce.app import Game  # noqa: E402
from gforce.components.car import Car  # noqa: E402
from gforce.components.track import PointKind  # noqa: E402
from gforce.document import AUTOSAVE_SECONDS, TrackDocument  # noqa: E402
from gforce.editor.continuity import bend_deg  # noqa: E402
from gforce.editor.picking import PICK_RADIUS_PX  # noqa: E402
from gforce.events import EditRefused, EventBus  # noqa: E402
from gforce.race import RacePhase  # noqa: E402
from gforce.recovery import RecoveryStore  # noqa: E402
from gforce.state import Mode, Status  # noqa: E402
from gforce.track.model import Track  # noqa: E402
from gforce.track.trackfile import dumps_track, load_track  # noqa: E402
from gforce.track.validate import validate  # noqa: E402

SIZE = (640, 360)  # small: llvmpipe renders every frame of these tests
DT = 1.0 / 60.0
SHIPPED = resources.shipped_tracks_dir()
CTRL, SHIFT = pygame.KMOD_LCTRL, pygame.KMOD_LSHIFT
MOD_KEYS = ((CTRL, pygame.K_LCTRL), (SHIFT, pygame.K_LSHIFT))
NAMED = {"[": pygame.K_LEFTBRACKET, "]": pygame.K_RIGHTBRACKET}
JOINT, HANDLE = PointKind.JOINT, PointKind.HANDLE


# --- driving the window ---------------------------------------------------------------------
def post(kind: int, **attrs) -> None:
    pygame.event.post(pygame.event.Event(kind, **attrs))


def keycode(key) -> int:
    if isinstance(key, int):
        return key
    return NAMED.get(key) or pygame.key.key_code(key)


class App:
    """The one game window of the module and the user's hands on it."""

    def __init__(self, data_dir: Path):
        self.data_dir = data_dir
        self.game: Game | None = None
        self.store: RecoveryStore | None = None
        self.refusals: list[EditRefused] = []
        self.mods = 0

    # --- the program ------------------------------------------------------------------------
    def launch(self, track_path: Path, mode: Mode = Mode.EDITOR) -> Game:
        """Start the program (again), as `gforce edit` does for an interactive launch: a new
        document with its own recovery store, and a new ECS world. The previous launch ends
        without a clean exit, as if it crashed: its autosave stays behind for the next one."""
        if self.store is not None:
            self.store.close()  # a dead process holds no lock
        self.store = RecoveryStore()
        document = TrackDocument.open(track_path, EventBus(), Status(), self.store)
        if self.game is None:
            self.game = Game(document, mode, SIZE, offscreen=True)
        else:  # the same window, everything else new (opening a window costs half a second)
            pygame.event.clear()
            self.game.start(document, mode)
        self.refusals = []
        self.res.bus.subscribe(EditRefused, self.refusals.append)
        self.mods = 0
        self.frames(2)
        return self.game

    def close(self) -> None:
        self.game.close()
        self.store.close()

    @property
    def res(self):
        return self.game.res

    @property
    def ui(self):
        return self.game.res.ui

    @property
    def view(self):
        return self.game.res.view

    @property
    def document(self) -> TrackDocument:
        return self.game.res.document

    @property
    def track(self) -> Track:
        return self.game.res.document.track

    @property
    def tool(self):
        return self.game.res.tool

    @property
    def modes(self):
        return self.game.systems["modes"]

    @property
    def race(self):
        return self.game.res.race.sim.race

    def frames(self, n: int = 1, dt: float = DT) -> None:
        for _ in range(n):
            self.game.frame(dt=dt)

    def open(self, path: Path) -> None:
        """The real open flow, then a fresh history: the state a test starts from."""
        ui, held = self.ui, self.res.input
        pygame.event.clear()
        ui.dialog, ui.paused, ui.show_help, ui.quit = None, False, False, False
        held.held.clear()
        held.ctrl = held.shift = False
        self.mods = 0
        if ui.mode is not Mode.EDITOR:
            ui.switch(Mode.EDITOR)
        self.tool.drag = None
        self.modes.open_path(Path(path))
        assert self.document.path == Path(path), self.document.status.current()
        self.document.stack.clear()
        self.document.status.show("", 0.0)
        self.frames(2)
        assert not self.document.dirty

    # --- keys -------------------------------------------------------------------------------
    def down(self, key, mod: int = 0, text: str = "") -> None:
        for bit, code in MOD_KEYS:
            if mod & bit and not self.mods & bit:
                self.mods |= bit
                post(pygame.KEYDOWN, key=code, mod=self.mods, unicode="", scancode=0)
        post(pygame.KEYDOWN, key=keycode(key), mod=self.mods, unicode=text, scancode=0)

    def up(self, key) -> None:
        post(pygame.KEYUP, key=keycode(key), mod=self.mods, unicode="", scancode=0)

    def release_mods(self) -> None:
        for bit, code in MOD_KEYS:
            if self.mods & bit:
                self.mods &= ~bit
                post(pygame.KEYUP, key=code, mod=self.mods, unicode="", scancode=0)

    def tap(self, key, mod: int = 0, text: str = "") -> None:
        """Press and release a key (with its modifiers), a frame each."""
        self.down(key, mod, text)
        self.frames(1)
        self.up(key)
        self.release_mods()
        self.frames(1)

    def hold(self, key, frames: int, mod: int = 0, dt: float = DT) -> None:
        """Hold a key down for exactly `frames` frames of dt seconds each."""
        self.down(key, mod)
        self.frames(frames, dt)
        self.up(key)
        self.release_mods()
        self.frames(1)

    def keys(self, *names) -> None:
        """Tap these keys one after another, all within the next frame (as a fast typist or
        a held auto-repeat does)."""
        for name in names:
            self.down(name)
            self.up(name)
        self.frames(1)

    def type(self, text: str) -> None:
        """Type text into the focused field: every key of it reaches the next frame, in order
        (characters without a key of their own arrive as the text of an unknown key)."""
        for ch in text:
            shifted = ch.isupper() or ch in "!_?"
            if shifted:
                self.down(pygame.K_LSHIFT, SHIFT)
            code = pygame.K_SPACE if ch == " " else keycode(ch.lower()) if ch.isascii() \
                else pygame.K_UNKNOWN  # fmt: skip
            self.down(code, self.mods, text=ch)
            self.up(code)
            if shifted:
                self.release_mods()
        self.frames(1)

    # --- mouse ------------------------------------------------------------------------------
    def screen(self, i: int) -> np.ndarray:
        """Where point i is drawn this frame (pixels, y down)."""
        px, in_front = self.view.camera.project(np.array([self.track.points[i].pos]))
        assert in_front[0], f"point {i} is behind the camera"
        return px[0]

    def pickable(self, kinds=tuple(PointKind), margin: float = 60.0):
        """Points drawn well inside the window with no other marker within the pick radius."""
        from gforce.systems.regen import point_kinds

        pts = np.array([p.pos for p in self.track.points])
        px, in_front = self.view.camera.project(pts)
        kind = point_kinds(self.track)
        w, h = SIZE
        out = []
        for i, (x, y) in enumerate(px):
            inside = margin < x < w - margin and margin < y < h - margin
            if not (in_front[i] and inside and kind[i] in kinds):
                continue
            d = np.hypot(px[:, 0] - x, px[:, 1] - y)
            d[i] = np.inf
            if d[in_front].min() > 2.2 * PICK_RADIUS_PX:
                out.append(i)
        return out

    def move_mouse(self, pos, buttons=(0, 0, 0)) -> None:
        pos = (int(round(pos[0])), int(round(pos[1])))
        last = self.res.input.mouse
        rel = (pos[0] - int(last[0]), pos[1] - int(last[1]))
        post(pygame.MOUSEMOTION, pos=pos, rel=rel, buttons=buttons, touch=False)

    def press_mouse(self, pos, button: int = 1) -> None:
        pos = (int(round(pos[0])), int(round(pos[1])))
        post(pygame.MOUSEBUTTONDOWN, pos=pos, button=button, touch=False)

    def release_mouse(self, pos, button: int = 1) -> None:
        pos = (int(round(pos[0])), int(round(pos[1])))
        post(pygame.MOUSEBUTTONUP, pos=pos, button=button, touch=False)

    def click(self, pos, button: int = 1) -> None:
        self.move_mouse(pos)
        self.frames(1)
        self.press_mouse(pos, button)
        self.frames(1)
        self.release_mouse(pos, button)
        self.frames(1)

    def drag(self, start, end, steps: int = 12, button: int = 1) -> None:
        """Press at start, move in `steps` motion events (one a frame), release at end."""
        start, end = np.asarray(start, float), np.asarray(end, float)
        buttons = tuple(int(b == button) for b in (1, 2, 3))
        self.move_mouse(start)
        self.frames(1)
        self.press_mouse(start, button)
        self.frames(1)
        for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
            self.move_mouse(start + (end - start) * t, buttons)
            self.frames(1)
        self.release_mouse(end, button)
        self.frames(1)

    def drag_path(self, pixels, button: int = 1) -> None:
        """Press at the first pixel, move through the others (one a frame), release."""
        buttons = tuple(int(b == button) for b in (1, 2, 3))
        self.move_mouse(pixels[0])
        self.frames(1)
        self.press_mouse(pixels[0], button)
        self.frames(1)
        for p in pixels[1:]:
            self.move_mouse(p, buttons)
            self.frames(1)
        self.release_mouse(pixels[-1], button)
        self.frames(1)

    def select(self, i: int) -> None:
        self.click(self.screen(i))
        assert self.tool.selected == i

    def status(self) -> str:
        return self.res.hud.hud.status or ""

    def title(self) -> str:
        return pygame.display.get_caption()[0]


# --- fixtures -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def app(tmp_path_factory):
    data = tmp_path_factory.mktemp("gforce-data")
    old = os.environ.get("GFORCE_DATA_DIR")
    os.environ["GFORCE_DATA_DIR"] = str(data)
    shipped_before = {p.name: p.read_bytes() for p in SHIPPED.glob("*") if p.is_file()}
    driver = App(data)
    driver.launch(SHIPPED / "default.trk")
    yield driver
    driver.close()
    if old is None:
        os.environ.pop("GFORCE_DATA_DIR", None)
    else:
        os.environ["GFORCE_DATA_DIR"] = old
    # Nothing a test did may have written into the shipped tracks.
    assert {p.name: p.read_bytes() for p in SHIPPED.glob("*") if p.is_file()} == shipped_before


def user_copy(app: App, shipped: str, name: str) -> Path:
    """A shipped track copied into the user's folder, as if saved there earlier."""
    folder = app.data_dir / "tracks"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.trk"
    shutil.copyfile(SHIPPED / f"{shipped}.trk", path)
    for extra in (path.with_name(path.name + ".bak"),):
        extra.unlink(missing_ok=True)
    return path


@pytest.fixture
def default(app):
    app.open(SHIPPED / "default.trk")
    return app


@pytest.fixture
def sprint(app):
    app.open(user_copy(app, "sprint", "sprint-copy"))
    return app


# --- helpers on tracks ----------------------------------------------------------------------
def pos(track: Track, i: int) -> np.ndarray:
    return np.array(track.points[i].pos)


def joint_of(track: Track, handle: int) -> tuple[int, int] | None:
    """(joint, opposite handle) for a curve handle next to a joint between two segments."""
    segs = track.segments
    for k, seg in enumerate(segs):
        nxt = segs[(k + 1) % len(segs)] if (track.closed or k + 1 < len(segs)) else None
        if nxt is None or len(seg) < 3 or len(nxt) < 3:
            continue
        if seg[-2] == handle:
            return seg[-1], nxt[1]
        if nxt[1] == handle:
            return seg[-1], seg[-2]
    return None


def assert_collinear(track: Track, joint: int, a: int, b: int) -> None:
    pa, pj, pb = pos(track, a), pos(track, joint), pos(track, b)
    assert bend_deg(pj - pa, pb - pj) < 1e-6


def ground_hit(camera, pixel, height: float) -> np.ndarray:
    origin, direction = camera.screen_ray(*pixel)
    t = (height - origin[1]) / direction[1]
    return origin + t * direction


def steps_of(app: App) -> int:
    return app.document.stack.index


# --- selecting and moving points ------------------------------------------------------------
def test_the_editor_opens_showing_the_track_start_with_markers_and_mesh(default):
    cam = default.view.camera
    start = pos(default.track, 0)
    px, in_front = cam.project(start[None])
    assert in_front[0] and 0 < px[0][0] < SIZE[0] and 0 < px[0][1] < SIZE[1]
    # the road is wide enough on screen to see it between the markers
    right = start + np.array([0.0, 0.0, default.track.points[0].width])
    px2, _ = cam.project(right[None])
    assert np.hypot(*(px2[0] - px[0])) > 12.0 * SIZE[1] / 540  # 12 px in a 960x540 window
    assert len(default.pickable()) >= 6  # joints and the handles far enough apart to pick
    assert "click a point" in default.status()


def test_clicking_a_point_selects_it_and_the_status_line_tells_about_it(default):
    i = default.pickable(kinds=(HANDLE,))[0]
    default.click(default.screen(i))
    assert default.tool.selected == i
    p = default.track.points[i]
    status = default.status()
    assert f"point {i}" in status and "handle" in status
    assert f"x {p.pos[0]:.1f}" in status and f"roll {p.roll:.1f}" in status
    assert f"width {p.width:.1f}" in status
    # a click on empty sky clears nothing and selects nothing new
    default.click((SIZE[0] // 2, 5))
    assert default.tool.selected == i
    assert steps_of(default) == 0


def test_dragging_a_handle_moves_it_on_the_ground_and_keeps_the_joint_smooth(default):
    track = default.track
    i = next(h for h in default.pickable(kinds=(HANDLE,)) if joint_of(track, h))
    joint, other = joint_of(track, i)
    before = track.copy()
    gpu = default.game.renderer.track.segments
    uploads = [seg.uploads for seg in gpu]
    start = default.screen(i)
    end = start + np.array([70.0, -40.0])
    default.drag(start, end)
    # only the segments either side of the joint were rebuilt and uploaded again
    rebuilt = {k for k, seg in enumerate(gpu) if seg.uploads != uploads[k]}
    assert rebuilt == set(track.segments_of_point(joint))
    p = pos(track, i)
    assert p[1] == before.points[i].pos[1]  # height kept exactly
    assert np.hypot(*(p - pos(before, i))[[0, 2]]) > 5.0
    assert np.allclose(default.screen(i), end, atol=1.5)  # the point stayed under the cursor
    assert track.points[joint].pos == before.points[joint].pos
    assert_collinear(track, joint, i, other)
    validate(track)
    assert steps_of(default) == 1  # the whole drag is one step
    assert default.document.dirty
    default.tap("z", CTRL)
    assert track == before
    default.tap("y", CTRL)
    assert pos(track, i)[1] == before.points[i].pos[1] and track != before
    default.tap("z", CTRL)
    default.tap("z", CTRL | SHIFT)
    assert np.allclose(default.screen(i), end, atol=1.5)


def test_shift_drag_moves_a_point_along_y_only(default):
    track = default.track
    i = default.pickable(kinds=(HANDLE,))[0]
    before = track.copy()
    start = default.screen(i)
    default.down(pygame.K_LSHIFT, SHIFT)
    default.frames(1)
    default.drag(start, start + np.array([0.0, -60.0]))
    default.release_mods()
    default.frames(1)
    p, q = pos(track, i), pos(before, i)
    assert (p[0], p[2]) == (q[0], q[2])
    assert p[1] > q[1] + 3.0
    validate(track)
    assert steps_of(default) == 1


def test_dragging_empty_space_pans_and_right_drag_orbits_without_editing(default):
    orbit = default.view.orbit
    target, yaw = orbit.target.copy(), orbit.yaw
    default.drag((480, 500), (380, 450))
    assert not np.allclose(orbit.target, target)
    default.drag((480, 500), (560, 500), button=3)
    assert orbit.yaw != yaw
    distance = orbit.distance
    post(pygame.MOUSEWHEEL, x=0, y=2, precise_x=0.0, precise_y=2.0, flipped=False, touch=False)
    default.frames(1)
    assert orbit.distance < distance
    assert steps_of(default) == 0 and not default.document.dirty


# --- keys on the selection ------------------------------------------------------------------
def test_holding_d_rolls_step_by_step_in_one_undo_step(default):
    from gforce.editor.stepping import BIG, ROLL_STEP, steps_by

    i = default.pickable(kinds=(JOINT,))[0]
    default.select(i)
    before = default.track.copy()
    default.hold("d", 5, dt=0.1)  # half a second: the press, then repeats
    assert default.track.points[i].roll == pytest.approx(
        before.points[i].roll + ROLL_STEP * steps_by(0.5))
    assert steps_of(default) == 1
    rolled = default.track.points[i].roll
    default.hold("a", 5, mod=CTRL, dt=0.05)  # Ctrl: bigger steps, the other way
    expected = rolled - ROLL_STEP * BIG * steps_by(0.25)
    assert default.track.points[i].roll == pytest.approx(expected)
    assert steps_of(default) == 2
    default.tap("z", CTRL)
    default.tap("z", CTRL)
    assert default.track == before
    assert not default.document.dirty


def test_w_and_s_change_the_width_a_step_a_tap(default):
    from gforce.editor.stepping import WIDTH_STEP

    i = default.pickable(kinds=(JOINT,))[0]
    default.select(i)
    w0 = default.track.points[i].width
    default.tap("w")
    assert default.track.points[i].width == pytest.approx(w0 + WIDTH_STEP)
    default.tap("s")
    default.tap("s")
    assert default.track.points[i].width == pytest.approx(w0 - WIDTH_STEP)
    assert steps_of(default) == 3


def test_width_below_one_is_refused_with_a_message_and_the_track_stays_valid(default):
    i = default.pickable(kinds=(JOINT,))[0]
    default.select(i)
    default.down("s")  # S first, then Ctrl for speed (Ctrl+S would save)
    default.frames(1)
    default.down(pygame.K_LCTRL, CTRL)
    default.frames(20, dt=0.1)  # 2 s of ever faster big steps: far past the minimum
    default.up("s")
    default.release_mods()
    default.frames(1)
    assert not (default.data_dir / "tracks" / "my default.trk").exists()
    assert default.track.points[i].width == pytest.approx(1.0)
    validate(default.track)
    status = default.status()
    assert "width" in status and len(status) < 160
    default.tap("z", CTRL)
    assert default.track.points[i].width == 14.0


def test_brackets_step_the_selection_round_the_track(default):
    n = len(default.track.points)
    default.select(0)
    default.tap("]")
    assert default.tool.selected == 1
    default.tap("[")
    default.tap("[")
    assert default.tool.selected == n - 1
    assert f"point {n - 1}" in default.status()


# --- structural edits -----------------------------------------------------------------------
def test_e_drag_from_a_point_inserts_one_that_follows_the_cursor_in_one_step(default):
    track = default.track
    i = default.pickable(kinds=(HANDLE,))[0]
    before = track.copy()
    start = default.screen(i)
    end = start + np.array([-50.0, 35.0])
    default.down("e")
    default.frames(1)
    default.drag(start, end)
    default.up("e")
    default.frames(1)
    assert len(track.points) == len(before.points) + 1
    new = default.tool.selected
    assert new == i + 1
    assert np.allclose(default.screen(new), end, atol=1.5)
    assert pos(track, new)[1] == pytest.approx(pos(before, i)[1])
    validate(track)
    assert steps_of(default) == 1  # the insert and its drag are one step
    default.tap("z", CTRL)
    assert track == before
    default.tap("y", CTRL)
    assert len(track.points) == len(before.points) + 1
    assert np.allclose(default.screen(new), end, atol=1.5)


def test_e_click_inserts_a_point_halfway(default):
    track = default.track
    i = default.pickable(kinds=(HANDLE,))[0]
    n = len(track.points)
    seg = next(s for s in track.segments if i in s[1:-1])
    nxt = seg[seg.index(i) + 1]
    expected = (pos(track, i) + pos(track, nxt)) / 2
    default.down("e")
    default.click(default.screen(i))
    default.up("e")
    default.frames(1)
    assert len(track.points) == n + 1 and default.tool.selected == i + 1
    assert np.allclose(pos(track, i + 1), expected)
    assert steps_of(default) == 1


def test_e_drag_from_the_last_point_of_an_open_track_adds_a_segment(sprint):
    track = sprint.track
    last = track.segments[-1][-1]
    sprint.view.orbit.target = pos(track, last).copy()  # look at the end of the track
    sprint.view.orbit.distance = 150.0
    sprint.frames(1)
    before = track.copy()
    start = sprint.screen(last)
    end = start + np.array([120.0, -60.0])
    sprint.down("e")
    sprint.drag(start, end, steps=20)
    sprint.up("e")
    sprint.frames(1)
    assert len(track.segments) == len(before.segments) + 1
    new_end = track.segments[-1][-1]
    assert track.segments[-1][0] == last and sprint.tool.selected == new_end
    assert np.allclose(sprint.screen(new_end), end, atol=1.5)
    validate(track)
    seg = track.segments[-1]  # the new curve leaves the old end along its tangent
    assert_collinear(track, last, before.segments[-1][-2], seg[1])
    assert len(sprint.document.geometry.segments) == len(track.segments)
    assert steps_of(sprint) == 1
    sprint.tap("z", CTRL)
    assert track == before


def test_delete_removes_the_selected_point_and_undo_puts_it_back(default):
    track = default.track
    i = default.pickable(kinds=(HANDLE,))[0]
    before = track.copy()
    default.select(i)
    default.tap("delete")
    assert len(track.points) == len(before.points) - 1
    validate(track)
    assert len(default.document.geometry.segments) == len(track.segments)
    default.tap("z", CTRL)
    assert track == before
    default.tap("z", CTRL | SHIFT)
    assert len(track.points) == len(before.points) - 1


def test_c_toggles_a_checkpoint_on_a_joint_and_refuses_a_handle(default):
    track = default.track
    joint = next(j for j in default.pickable(kinds=(JOINT,)) if j not in track.checkpoints)
    default.select(joint)
    default.tap("c")
    assert joint in track.checkpoints
    assert "checkpoint" in default.status()
    default.tap("c")
    assert joint not in track.checkpoints
    handle = default.pickable(kinds=(HANDLE,))[0]
    default.select(handle)
    cps = list(track.checkpoints)
    default.tap("c")
    assert track.checkpoints == cps
    assert "not a joint" in default.status()
    assert steps_of(default) == 2


def test_l_closes_an_open_track_into_a_circuit_that_builds_and_opens_it_again(sprint):
    track = sprint.track
    before = track.copy()
    sprint.tap("l")
    assert track.closed and len(track.segments) == len(before.segments) + 1
    validate(track)
    geom = sprint.document.geometry
    assert geom.closed and len(geom.segments) == len(track.segments)
    assert "refused" not in sprint.status()
    sprint.tap("l")
    assert track == before
    sprint.tap("z", CTRL)
    assert track.closed
    sprint.tap("z", CTRL)
    assert track == before


# --- files ----------------------------------------------------------------------------------
def menu(app: App) -> list[str]:
    d = app.ui.dialog
    return [] if d is None else [d.title, *d.rows()]


def choose(app: App, label: str) -> None:
    """Pick a dialog item with the arrow keys and Enter, as a user would."""
    d = app.ui.dialog
    labels = [item for item, _ in d.items]
    target = next(k for k, item in enumerate(labels) if item.startswith(label))
    arrow = "down" if d.selected < target else "up"
    app.keys(*[arrow] * abs(target - d.selected), "return")
    app.frames(1)


def test_ctrl_s_saves_a_user_file_in_place_atomically_keeping_a_backup(sprint):
    path = sprint.document.path
    original = path.read_bytes()
    i = sprint.pickable(kinds=(JOINT,))[0]
    sprint.select(i)
    sprint.hold("d", 5, dt=0.08)
    assert sprint.title().endswith("•") and "sprint-copy.trk" in sprint.title()
    sprint.tap("s", CTRL)
    assert sprint.ui.dialog is None
    assert not sprint.document.dirty and not sprint.title().endswith("•")
    assert "saved sprint-copy.trk" in sprint.status()
    saved = load_track(path)
    assert saved == sprint.track
    assert path.read_bytes() == dumps_track(sprint.track).encode("utf-8")
    assert dumps_track(saved) == path.read_text(encoding="utf-8")  # a byte-exact round trip
    assert path.with_name(path.name + ".bak").read_bytes() == original
    assert sorted(p.name for p in path.parent.iterdir() if p.name.startswith(".")) == []
    assert not (SHIPPED / "sprint-copy.trk").exists()
    assert sprint.track.points[i].width == 13.0 and sprint.track.points[i].roll != 0.0


def clear_name_field(app: App) -> None:
    app.keys(*["backspace"] * len(app.ui.dialog.text))
    assert app.ui.dialog.text == ""


def test_ctrl_s_on_a_shipped_track_asks_a_name_and_saves_the_users_copy(default):
    name = "C\u00f4te Rapide"  # typed with a combining accent, saved composed (NFC)
    target = default.data_dir / "tracks" / f"{name}.trk"
    target.unlink(missing_ok=True)
    i = default.pickable(kinds=(JOINT,))[0]
    default.select(i)
    default.hold("w", 12)
    default.tap("s", CTRL)
    assert menu(default)[0] == "Save track as"
    assert default.ui.dialog.text == "my default"
    folder = target.parent
    listing = sorted(os.listdir(folder)) if folder.exists() else []
    refusals = {"Hill/Climb": "cannot contain /", "nul": "NUL is a reserved device name"}
    for refused, why in refusals.items():  # a separator would leave the folder; a device
        clear_name_field(default)
        default.type(refused)
        default.tap("return")
        assert menu(default)[0] == "Save track as"  # still asking, and the status says why
        assert default.ui.dialog.text == refused and default.document.dirty
        assert why in default.status()
    assert (sorted(os.listdir(folder)) if folder.exists() else []) == listing
    clear_name_field(default)
    default.type(unicodedata.normalize("NFD", name))
    default.tap("return")
    assert default.ui.dialog is None
    assert target.exists() and default.document.path == target
    assert not default.document.dirty and not default.document.shipped
    assert load_track(target) == default.track
    assert default.track.name == name
    assert f"{name}.trk" in default.title() and not default.title().endswith("•")
    assert f"saved {name}.trk in {target.parent}" in default.status()
    # saving again writes the same file without asking
    default.hold("w", 6)
    default.tap("s", CTRL)
    assert default.ui.dialog is None and load_track(target) == default.track


def test_saving_as_an_existing_name_asks_before_overwriting(default):
    existing = user_copy(default, "sprint", "taken")
    before = existing.read_bytes()
    default.select(default.pickable(kinds=(JOINT,))[0])
    default.hold("d", 6)
    default.tap("f5")
    clear_name_field(default)
    default.type("taken")
    default.tap("return")
    assert "exists: overwrite it?" in menu(default)[0]
    choose(default, "Cancel")  # back to the name field, nothing written
    assert menu(default)[0] == "Save track as" and existing.read_bytes() == before
    default.tap("return")
    choose(default, "Overwrite")
    assert default.ui.dialog is None
    assert load_track(existing) == default.track and default.document.path == existing


def test_ctrl_n_asks_before_dropping_unsaved_changes(default):
    default.select(default.pickable(kinds=(JOINT,))[0])
    default.hold("d", 6)
    edited = default.track.copy()
    default.tap("n", CTRL)
    assert menu(default)[0] == "Unsaved changes"
    choose(default, "Cancel")
    assert default.track == edited and default.document.dirty
    default.tap("n", CTRL)
    choose(default, "Discard")
    assert default.track.name == "New Track" and default.document.path is None
    assert "not saved" in default.title() and not default.document.dirty
    default.tap("n", CTRL)  # nothing to lose now: no question
    assert default.ui.dialog is None


def test_ctrl_o_lists_shipped_and_user_tracks_and_opens_one(default):
    user_copy(default, "loop", "my-loop")
    default.tap("o", CTRL)
    rows = menu(default)
    assert rows[0] == "Open track  (Enter opens, Esc cancels)" or rows[0].startswith("Open")
    assert any("default" in r and "shipped" in r for r in rows)
    assert any("my-loop" in r and "yours" in r for r in rows)
    choose(default, "my-loop")
    assert default.document.path.name == "my-loop.trk" and default.track.name == "Loop"
    assert not default.document.dirty and default.ui.dialog is None
    default.tap("z", CTRL)  # opening starts a new history
    assert default.document.path.name == "my-loop.trk" and default.track.name == "Loop"


def test_closing_the_window_with_unsaved_changes_asks_first(sprint):
    sprint.select(sprint.pickable(kinds=(JOINT,))[0])
    sprint.hold("a", 6)
    post(pygame.QUIT)
    sprint.frames(1)
    assert menu(sprint)[0] == "Unsaved changes" and not sprint.ui.quit
    choose(sprint, "Cancel")
    assert not sprint.ui.quit and sprint.document.dirty
    post(pygame.QUIT)
    sprint.frames(1)
    choose(sprint, "Save them first")  # saved to its file, then the program ends
    assert sprint.ui.quit and not sprint.document.dirty
    assert load_track(sprint.document.path) == sprint.track
    sprint.ui.quit = False


def test_a_save_that_fails_says_why_and_keeps_the_work_unsaved(sprint):
    path = sprint.document.path
    path.unlink()
    path.mkdir()  # something in the way: the file cannot be written
    try:
        sprint.select(sprint.pickable(kinds=(JOINT,))[0])
        sprint.hold("d", 6)
        sprint.tap("s", CTRL)
        assert sprint.document.dirty and sprint.title().endswith("•")
        status = sprint.status()
        assert f"{path}: cannot save: is a directory" in status and "\n" not in status
        validate(sprint.track)
    finally:
        path.rmdir()


# --- race and back --------------------------------------------------------------------------
def car_state(app: App):
    import esper

    return next(car for _, car in esper.get_component(Car)).state


def test_tab_races_the_edited_track_from_the_start_and_tab_comes_back(default):
    track = default.track
    i = default.pickable(kinds=(HANDLE,))[0]
    default.drag(default.screen(i), default.screen(i) + np.array([40.0, 10.0]))
    edited = track.copy()
    default.tap("tab")
    assert default.ui.mode is Mode.RACE
    race = default.race
    assert race.phase is RacePhase.COUNTDOWN and race.countdown_number == 3
    start = default.document.geometry.centerline().position[0]
    assert np.linalg.norm(car_state(default).position - start) < 2.0
    assert default.race.line is not None
    default.frames(17, dt=0.2)  # through the countdown
    default.down("w")  # the car drives off
    default.frames(10, dt=1 / 15)
    default.up("w")
    default.frames(1)
    assert race.phase is RacePhase.RACING
    car = car_state(default).position.copy()
    assert np.linalg.norm(car - start) > 1.0
    default.tap("tab")
    assert default.ui.mode is Mode.EDITOR
    assert np.linalg.norm(default.view.orbit.target - car) < 5.0
    assert default.view.orbit.distance < 150.0
    assert track == edited  # racing changed nothing, and W held in the race set no width
    assert default.document.dirty
    default.tap("f2")
    assert default.ui.mode is Mode.RACE and default.race.phase is RacePhase.COUNTDOWN
    default.tap("tab")
    assert default.ui.mode is Mode.EDITOR


def autosaved(app: App) -> tuple[Track, str | None] | None:
    """This game's autosave as it is on disk: the track and the file it was opened from."""
    store = app.document.recovery
    if not store.path.exists():
        return None
    note = json.loads(store.meta_path.read_text(encoding="utf-8"))
    return load_track(store.path), note["original"]


def autosaves_in_folder(app: App) -> list[str]:
    return sorted(p.name for p in (app.data_dir / "recovery").glob("*.trk"))


def test_switching_to_race_and_every_30_s_of_unsaved_work_write_the_recovery_file(default):
    default.frames(2)
    assert autosaved(default) is None  # nothing unsaved: no autosave
    i = default.pickable(kinds=(JOINT,))[0]
    default.select(i)
    default.hold("d", 6)
    default.frames(5)
    assert autosaved(default) is None  # not yet 30 s
    default.document.last_autosave -= AUTOSAVE_SECONDS + 0.5  # half a minute passes
    default.frames(1)
    found = autosaved(default)
    assert found is not None and found[0] == default.track
    assert found[1] == str(SHIPPED / "default.trk")
    with RecoveryStore() as other:  # a second game running beside this one offers nothing
        assert list(other.stale()) == []
    default.hold("d", 6)
    default.tap("tab")  # to the race: the autosave has the latest state
    assert autosaved(default)[0] == default.track
    default.tap("tab")
    default.tap("z", CTRL)
    default.tap("z", CTRL)  # back to the saved state: nothing to recover any more
    assert not default.document.dirty
    default.frames(1)
    assert autosaved(default) is None and autosaves_in_folder(default) == []


def test_after_a_crash_the_next_launch_offers_the_unsaved_track(app):
    app.open(user_copy(app, "sprint", "crashy"))
    i = app.pickable(kinds=(JOINT,))[0]
    app.select(i)
    app.hold("d", 5, dt=0.08)
    app.drag(app.screen(i), app.screen(i) + np.array([30.0, 20.0]))
    unsaved = app.track.copy()
    app.tap("tab")  # writes the autosave
    app.frames(3)
    crashed = app.document.recovery.path
    assert crashed.exists()
    # the program dies here (no clean exit) and the user starts it again
    app.launch(SHIPPED / "default.trk")
    assert app.modes.offer_recovery()
    assert menu(app)[0].startswith("Restore unsaved work on 'Sprint'")
    choose(app, "Restore")
    assert app.track == unsaved and app.document.dirty
    assert app.document.path == app.data_dir / "tracks" / "crashy.trk"
    assert app.title().endswith("•")
    # the new game looks after the work now: the dead game's autosave became its own
    assert not crashed.exists() and autosaved(app)[0] == unsaved
    app.tap("s", CTRL)  # saved back to the file it came from; the autosave goes
    assert load_track(app.data_dir / "tracks" / "crashy.trk") == unsaved
    assert autosaved(app) is None and autosaves_in_folder(app) == []
    app.launch(SHIPPED / "default.trk")
    assert not app.modes.offer_recovery()


def test_a_recovery_can_be_put_off_and_then_discarded(app):
    app.open(SHIPPED / "default.trk")
    app.select(app.pickable(kinds=(JOINT,))[0])
    app.hold("w", 6)
    app.tap("tab")
    app.launch(SHIPPED / "sprint.trk")
    assert app.modes.offer_recovery()
    choose(app, "Later")  # kept for the next launch
    assert app.track.name == "Sprint" and not app.document.dirty
    assert len(autosaves_in_folder(app)) == 1
    app.launch(SHIPPED / "sprint.trk")
    assert app.modes.offer_recovery()
    choose(app, "Discard")
    assert app.track.name == "Sprint" and not app.document.dirty
    assert autosaves_in_folder(app) == []
    app.launch(SHIPPED / "sprint.trk")
    assert not app.modes.offer_recovery()


# --- menu and help --------------------------------------------------------------------------
def test_f1_toggles_the_keys_and_esc_closes_them(default):
    from gforce.systems.hud import EDITOR_KEYS

    default.tap("f1")
    assert default.res.hud.hud.help == EDITOR_KEYS
    default.tap("f1")
    assert default.res.hud.hud.help is None
    default.tap("f1")
    default.tap("escape")
    assert default.res.hud.hud.help is None and default.ui.dialog is None


def test_esc_opens_the_pause_menu_and_its_items_work(default):
    default.tap("escape")
    rows = menu(default)
    assert rows[0] == "Paused" and default.ui.paused
    assert default.res.hud.hud.menu is not None
    for item in ("Resume", "Race this track", "Save", "New track", "Open track", "Keys",
                 "Quit"):  # fmt: skip
        assert any(r.startswith(item) for r in rows[1:]), item
    choose(default, "Resume")
    assert default.ui.dialog is None and not default.ui.paused
    default.tap("escape")
    default.tap("escape")  # Esc again closes the menu
    assert default.ui.dialog is None and not default.ui.paused
    default.tap("escape")
    choose(default, "Keys")
    assert default.ui.show_help and not default.ui.paused
    default.tap("f1")
    default.tap("escape")
    choose(default, "Open track")
    assert menu(default)[0].startswith("Open track")
    default.tap("escape")
    assert default.ui.dialog is None and not default.ui.paused
    default.tap("escape")
    choose(default, "Race this track")
    assert default.ui.mode is Mode.RACE and not default.ui.paused
    default.tap("escape")
    rows = menu(default)
    assert any(r.startswith("Restart race") for r in rows)
    assert any(r.startswith("Edit this track") for r in rows)
    choose(default, "Edit this track")
    assert default.ui.mode is Mode.EDITOR
    default.tap("escape")
    choose(default, "Quit")  # nothing unsaved: quits at once
    assert default.ui.quit
    default.ui.quit = False


# --- a whole session ------------------------------------------------------------------------
def test_a_scripted_session_gives_the_saved_file_it_should(app):
    """Open a user's copy of the sprint, reshape a turn, add a segment from the end, close the
    loop, undo and redo, save, race, come back: the file on disk is the track built."""
    path = user_copy(app, "sprint", "my-sprint")
    app.open(path)
    original = app.track.copy()
    track = app.track

    # 1. reshape a turn: drag a handle next to a joint, sideways on the ground
    handle = next(h for h in app.pickable(kinds=(HANDLE,)) if joint_of(track, h))
    joint, opposite = joint_of(track, handle)
    grab_px = app.screen(handle)
    drop_px = grab_px + np.array([45.0, 30.0])
    cam = app.view.camera
    y = original.points[handle].pos[1]
    grab = ground_hit(cam, np.round(grab_px), y) - pos(original, handle)
    app.drag(grab_px, drop_px)
    expected_handle = ground_hit(cam, np.round(drop_px), y) - grab
    assert np.allclose(pos(track, handle), expected_handle, atol=1e-6)
    assert_collinear(track, joint, handle, opposite)
    reshaped = track.copy()

    # 2. add a segment: E+drag from the last point (look at it first)
    last = track.segments[-1][-1]
    app.view.orbit.target = pos(track, last).copy()
    app.view.orbit.distance = 160.0
    app.frames(1)
    cam = app.view.camera
    start_px = app.screen(last)
    end_px = start_px + np.array([80.0, -90.0])
    app.down("e")
    app.drag(start_px, end_px, steps=16)
    app.up("e")
    app.frames(1)
    new_end = track.segments[-1][-1]
    assert len(track.segments) == len(original.segments) + 1
    expected_end = ground_hit(cam, np.round(end_px), original.points[last].pos[1])
    assert np.allclose(pos(track, new_end), expected_end, atol=1e-6)

    # 3. close the loop
    app.tap("l")
    assert track.closed and len(track.segments) == len(original.segments) + 2
    built = track.copy()
    assert steps_of(app) == 3

    # 4. undo and redo freely
    app.tap("z", CTRL)
    assert not track.closed
    app.tap("z", CTRL)
    assert track == reshaped
    app.tap("y", CTRL)
    app.tap("z", CTRL | SHIFT)
    assert track == built
    app.tap("z", CTRL)
    app.tap("z", CTRL)
    app.tap("z", CTRL)
    assert track == original and not app.document.dirty
    for _ in range(3):
        app.tap("y", CTRL)
    assert track == built and app.document.dirty

    # 5. save, race, come back
    app.tap("s", CTRL)
    assert app.ui.dialog is None and not app.document.dirty
    app.tap("tab")
    assert app.ui.mode is Mode.RACE and app.race.closed
    app.frames(15, dt=0.2)
    app.tap("tab")
    assert app.ui.mode is Mode.EDITOR and track == built

    # the file is the track built, byte for byte, and the old file is its backup
    assert path.read_bytes() == dumps_track(built).encode("utf-8")
    saved = load_track(path)
    assert saved == built and saved.closed
    validate(saved)
    assert load_track(path.with_name(path.name + ".bak")) == original
    untouched = set(range(len(original.points))) - {joint, handle, opposite, last}
    untouched -= set(original.segments[-1])
    for i in untouched:
        assert saved.points[i] == original.points[i]


def test_a_drag_the_generator_cannot_build_stops_at_the_last_good_place(default):
    """Pulling a handle of the climb to the bridge back past its joint folds the road over
    itself: the first move that would is refused at once, the point lets go of the cursor
    where the track last built, and that track is one `gforce check` accepts."""
    from gforce.track.build import TrackGeometry
    from gforce.track.verify import check_track

    track, handle = default.track, 49
    original = track.copy()
    p0 = pos(track, handle)
    default.view.orbit.target = p0.copy()
    default.view.orbit.distance = 120.0
    default.frames(1)
    refusals = len(default.refusals)
    path = [p0 + np.array([36.0, 0.0, -21.0]) * t for t in np.linspace(0.0, 1.0, 25)]
    default.drag_path([default.view.camera.project(p[None])[0][0] for p in path])
    assert len(default.refusals) == refusals + 1
    status = default.status()
    assert "refused: segments[16]" in status and "folds over itself" in status
    assert len(status) < 250 and "\n" not in status
    validate(track)
    assert check_track(default.document.geometry) == []
    stopped = pos(track, handle)
    assert 5.0 < np.linalg.norm(stopped - p0) < np.linalg.norm(path[-1] - p0)
    full = TrackGeometry(track).mesh()
    assert np.array_equal(default.document.geometry.mesh().positions, full.positions)
    assert steps_of(default) == 1
    default.tap("z", CTRL)
    assert track == original


def test_menu_items_can_be_clicked_where_they_are_drawn(default):
    default.tap("escape")
    d = default.ui.dialog
    rows = d.rows()
    keys = rows.index("Keys")
    y = next(y for y in range(SIZE[1]) if d.row_at((SIZE[0] / 2, y), SIZE) == keys)
    centre = (SIZE[0] / 2, y + 10)
    default.move_mouse(centre)
    default.frames(1)
    assert d.selected == keys
    pixels = default.game.window.read_pixels()  # the highlighted row is drawn there (amber)
    r, g, b = pixels[int(centre[1]), int(SIZE[0] / 2 - 100)].astype(int)
    assert r > 150 and g > 100 and b < 120, (r, g, b)
    default.click(centre)
    assert default.ui.dialog is None and default.ui.show_help
    default.tap("f1")
