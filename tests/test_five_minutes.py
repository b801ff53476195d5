"""The five-minute promise, end to end on the real window: from Ctrl+N, with the sketch and the
pieces only, a new user builds a closed circuit with a loop, a corkscrew and a banked hairpin in
at most 40 actions (a key press or a mouse drag each), saves it, and it passes `gforce check`
and the autopilot completes it.

The session is driven with posted pygame events, as tests/test_editor_e2e.py drives the editor:
the stroke is drawn where the frame's camera shows the ground, so it is the pixels a user would
drag through. The world is planned in metres (the new track's 14 m road, the pieces' default
sizes) and turned into pixels with the camera on screen at the time.
"""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "offscreen"
os.environ["PYOPENGL_PLATFORM"] = "egl"
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from gforce import cli  # noqa: E402
from gforce.app import Game  # noqa: E402
from gforce.document import TrackDocument, new_track  # noqa: E402
from gforce.drive import run_drive  # noqa: E402
from gforce.events import EditRefused, EventBus  # noqa: E402
from gforce.recovery import RecoveryStore  # noqa: E402
from gforce.state import Mode, Status  # noqa: E402
from gforce.track.model import Track  # noqa: E402
from gforce.track.trackfile import save_track  # noqa: E402
from tests.test_editor_e2e import CTRL, App  # noqa: E402

MAX_ACTIONS = 40
SIZE = (640, 360)  # a small window: every frame is rendered (in software), and sizes do not matter
MARGIN_PX = 12  # every pixel of a stroke stays this far inside the window
# The first stroke: a straight start east from the origin.
OUT_STROKE = [(0.0, 0.0, 0.0), (60.0, 0.0, 0.0), (120.0, 0.0, 0.0)]


def home_stroke(end) -> list[tuple[float, float, float]]:
    """The stroke home from the end of the road, which the loop, the corkscrew and the hairpin
    leave heading west beside the way out: on west past the start, round, and back onto the
    start line heading east."""
    x, _, z = end
    return [tuple(end), (x - 90.0, 0.0, z), (40.0, 0.0, z), (-30.0, 0.0, z - 12.0),
            (-55.0, 0.0, 25.0), (-35.0, 0.0, 2.0), (-5.0, 0.0, 0.0)]  # fmt: skip


class Session(App):
    """The user's hands on the window, counting every key press and drag."""

    def __init__(self, data_dir: Path):
        super().__init__(data_dir)
        self.actions = 0

    def launch(self, track_path: Path) -> Game:
        """`gforce edit TRACK` in a small window (App.launch's, at this module's size)."""
        self.store = RecoveryStore()
        document = TrackDocument.open(track_path, EventBus(), Status(), self.store)
        self.game = Game(document, Mode.EDITOR, SIZE, offscreen=True)
        self.res.bus.subscribe(EditRefused, self.refusals.append)
        self.frames(2)
        return self.game

    def press(self, key, mod: int = 0, text: str = "") -> None:
        self.actions += 1
        self.tap(key, mod, text)

    def sketch(self, world: list[tuple[float, float, float]], samples: int = 30) -> None:
        """Hold K and draw through these ground points (two actions: the key and the drag)."""
        pts = np.asarray(world, dtype=np.float64)
        t = np.linspace(0.0, len(pts) - 1.0, samples)
        dense = np.column_stack([np.interp(t, np.arange(len(pts)), pts[:, k]) for k in range(3)])
        px, in_front = self.view.camera.project(dense)
        w, h = SIZE
        assert in_front.all(), "the stroke runs behind the camera"
        inside = (px[:, 0] > MARGIN_PX) & (px[:, 0] < w - MARGIN_PX) & (px[:, 1] > MARGIN_PX) \
            & (px[:, 1] < h - MARGIN_PX)  # fmt: skip
        assert inside.all(), f"the stroke leaves the window: {px.min(axis=0)} {px.max(axis=0)}"
        self.actions += 2
        self.down("k")
        self.frames(1)
        self.drag_path([tuple(p) for p in px])
        self.up("k")
        self.frames(2)

    def zoom_out(self, notches: int) -> None:
        """Turn the wheel away, one action a notch."""
        for _ in range(notches):
            self.actions += 1
            pygame.event.post(pygame.event.Event(pygame.MOUSEWHEEL, x=0, y=-1, flipped=False,
                                                 precise_x=0.0, precise_y=-1.0, touch=False))
            self.frames(1)
        self.frames(1)

    def piece(self, kind_key: str | None) -> None:
        """P at the selected joint, the kind's number key (None: the kind shown), Enter."""
        self.press("p")
        if kind_key is not None:
            self.press(kind_key)
        self.press("return")


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    data = tmp_path_factory.mktemp("gforce-data")
    old = os.environ.get("GFORCE_DATA_DIR")
    os.environ["GFORCE_DATA_DIR"] = str(data)
    user = Session(data)
    first = data / "first.trk"  # the game opens on a small track (cheap to build), then Ctrl+N
    save_track(new_track(), first)
    user.launch(first)
    yield user
    user.close()
    if old is None:
        os.environ.pop("GFORCE_DATA_DIR", None)
    else:
        os.environ["GFORCE_DATA_DIR"] = old


def test_a_circuit_with_a_loop_a_corkscrew_and_a_banked_hairpin_in_forty_actions(session):
    user = session
    user.press("n", CTRL)  # a new track
    assert user.track.name == "New Track" and user.document.path is None
    assert user.actions == 1
    user.press("t")  # the top view: the ground as a map
    user.zoom_out(2)
    user.sketch(OUT_STROKE)  # the start straight: replaces the placeholder curve
    assert not user.track.closed and user.tool.selected == user.track.segments[-1][-1]
    for key, kind in ((None, "loop"), ("2", "corkscrew"), ("4", "hairpin")):
        user.piece(key)  # P opens on the kind placed last (a loop the first time)
        assert user.document.stack.undo_text() == f"Insert {kind}", user.status()
        assert user.tool.selected == user.track.segments[-1][-1]  # ready for the next one
    track = user.track
    end = track.points[track.segments[-1][-1]].pos
    user.press("home")  # the whole track in view
    user.zoom_out(3)  # and room round it for the way home
    assert end[0] > 150.0 and end[2] > 40.0  # east of the start and beside the way out
    user.sketch(home_stroke(end))  # from the end back onto the start line: closes
    assert user.refusals == [], user.refusals
    track = user.track
    assert track.closed, user.status()
    assert user.actions <= MAX_ACTIONS, user.actions
    assert_has_loop_corkscrew_and_banked_hairpin(track)

    user.press("s", CTRL)  # save: a new track asks for a name, offering its own
    user.press("return")
    saved = user.document.path
    assert saved is not None and saved.is_file() and not user.document.dirty, user.status()
    assert user.actions <= MAX_ACTIONS, user.actions
    assert cli.main(["check", str(saved)]) == 0
    assert run_drive(saved, boost=True) == 0  # the game's autopilot: it boosts


def assert_has_loop_corkscrew_and_banked_hairpin(track: Track) -> None:
    rolls = np.array([p.roll for p in track.points])
    heights = np.array([p.pos[1] for p in track.points])
    assert heights.max() > 30.0  # the loop's top (default radius 20 m: 40 m up)
    assert rolls.max() >= 360.0 or rolls.min() <= -360.0  # a whole corkscrew turn
    bank = np.abs((rolls + 180.0) % 360.0 - 180.0)  # after the corkscrew, 360° is upright
    assert ((bank >= 15.0) & (bank <= 45.0)).any(), rolls  # the hairpin's bank (20° by default)
