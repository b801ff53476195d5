"""Pieces: each kind gives valid track with the frames it promises, the track after it follows
rigidly, refusals are clean, undo is exact, and random piece sequences stay valid."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gforce.document import TrackDocument, new_track
from gforce.editor.commands import AppendSegment, EditRefused
from gforce.editor.pieces import KINDS, PARAMS, InsertPiece, jump_knots
from gforce.events import EventBus
from gforce.state import Status
from gforce.track.design import from_parametric
from gforce.track.model import Track
from gforce.track.trackfile import dumps_track
from gforce.track.verify import check_track
from tests.fuzz import examples


def document(track: Track | None = None) -> TrackDocument:
    return TrackDocument(track if track is not None else new_track(), None, EventBus(), Status())


def oval(joints: int = 6) -> Track:
    """A small circuit with long, gentle bends."""

    def curve(u):
        a = 2.0 * np.pi * u
        return np.stack((150.0 * np.cos(a), 0.0 * a, 90.0 * np.sin(a)), axis=1)

    return from_parametric(curve, joints, True, width=12.0)


def piece_samples(doc: TrackDocument, first_segment: int, count: int):
    """Centre-line samples of the piece's segments."""
    cl = doc.geometry.centerline()
    keep = (cl.segment >= first_segment) & (cl.segment < first_segment + count)
    return cl, keep


def applied(kind: str, side: str = "right", **params) -> tuple[TrackDocument, InsertPiece]:
    """The piece at the end of the new track (after its one segment)."""
    doc = document()
    cmd = InsertPiece(kind, -1, params, side)
    assert doc.apply(cmd), doc.status.current()
    return doc, cmd


# --- each kind ---------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_with_its_defaults_is_valid_track_and_undoes_exactly(kind):
    doc = document()
    before, text = doc.track.copy(), dumps_track(doc.track)
    cmd = InsertPiece(kind, 3, {}, "left")  # the end of the new track: it grows
    assert doc.apply(cmd), doc.status.current()
    assert check_track(doc.geometry) == []
    assert cmd.new_index == doc.track.segments[-1][-1]
    doc.undo()
    assert doc.track == before and dumps_track(doc.track) == text
    doc.redo()
    assert cmd.new_index == doc.track.segments[-1][-1] and len(doc.track.segments) > 1


def test_a_loop_is_upside_down_at_its_top_and_comes_out_upright():
    doc, _ = applied("loop", radius=25.0)
    cl, keep = piece_samples(doc, 1, 4)
    top = np.argmax(np.where(keep, cl.position[:, 1], -np.inf))
    assert cl.position[top, 1] == pytest.approx(50.0, abs=0.5)
    assert cl.up[top, 1] <= -0.99
    start = np.flatnonzero(keep)[0]
    assert cl.up[-1, 1] >= 0.999 and np.allclose(cl.tangent[-1], cl.tangent[start])
    # the exit runs beside the entry: a road width and its walls to the right
    entry, exit_ = cl.position[start], cl.position[-1]
    assert np.linalg.norm(exit_ - entry) > doc.track.points[3].width + 2.0


def test_a_corkscrew_rolls_whole_turns_towards_its_side_and_the_track_after_it_is_upright():
    doc, _ = applied("corkscrew", side="left", length=150.0, turns=2.0)
    cl, keep = piece_samples(doc, 1, 4)
    assert cl.roll[keep].min() == pytest.approx(-720.0, abs=1e-6) and cl.roll[keep].max() <= 1e-9
    assert cl.up[keep, 1].min() <= -0.99  # upside down on the way round
    assert cl.up[-1, 1] >= 0.999


def test_a_hairpin_turns_back_banked_into_the_turn_and_out_again():
    doc, cmd = applied("hairpin", radius=30.0, bank=25.0)
    cl, keep = piece_samples(doc, 1, len(doc.track.segments) - 1)
    start = np.flatnonzero(keep)[0]
    assert np.dot(cl.tangent[-1], cl.tangent[start]) == pytest.approx(-1.0, abs=1e-9)
    assert cl.roll[keep].max() == pytest.approx(25.0) and cl.roll[-1] == pytest.approx(0.0)
    # banked into a right-hand turn: the right edge is lower (R·y < 0)
    middle = np.argmax(np.where(keep, cl.roll, -np.inf))
    assert cl.right[middle, 1] < -0.3
    # turned towards the right: the exit lies to the right of the entry
    right = np.cross(cl.tangent[start], [0.0, 1.0, 0.0])
    assert np.dot(cl.position[-1] - cl.position[start], right) == pytest.approx(60.0, abs=0.1)


def test_a_helix_climbs_its_climb_and_comes_out_on_its_heading_and_flat_across():
    doc, _ = applied("helix", radius=40.0, turns=2.0, climb=-20.0)
    cl, keep = piece_samples(doc, 1, len(doc.track.segments) - 1)
    start = np.flatnonzero(keep)[0]
    assert cl.position[-1, 1] - cl.position[start, 1] == pytest.approx(-20.0, abs=1e-6)
    assert np.allclose(cl.tangent[-1], cl.tangent[start])
    assert np.abs(cl.right[keep, 1]).max() < 0.01  # roll 0: level across on every turn


def test_a_jump_falls_away_below_the_lip_and_lands_back_on_the_grade():
    doc, _ = applied("jump", gap=20.0, height=4.0)
    cl, keep = piece_samples(doc, 1, 4)
    knots = jump_knots(20.0, 4.0)
    start = np.flatnonzero(keep)[0]
    ahead = np.linalg.norm((cl.position - cl.position[start])[:, [0, 2]], axis=1)
    lip = np.argmin(np.where(keep, np.abs(ahead - knots[1][0]), np.inf))
    assert cl.position[lip, 1] == pytest.approx(4.0, abs=0.05)
    # over the gap the road lies below a car leaving the lip on its tangent line
    over = keep & (ahead > knots[2][0]) & (ahead < knots[3][0])
    lip_line = 4.0 + (ahead - ahead[lip]) * math.tan(math.radians(12.0))
    below = lip_line[over] - cl.position[over, 1]
    assert below.min() > 0.5 and below[-1] > 4.0  # and further below the longer it flies
    assert cl.position[-1, 1] == pytest.approx(0.0, abs=1e-9) and cl.up[-1, 1] > 0.999


def test_an_s_bend_moves_the_road_aside_and_keeps_the_heading():
    doc, _ = applied("s-bend", side="left", length=100.0, offset=20.0)
    cl, keep = piece_samples(doc, 1, 4)
    start = np.flatnonzero(keep)[0]
    t = cl.tangent[start]
    right = np.cross(t, [0.0, 1.0, 0.0])
    step = cl.position[-1] - cl.position[start]
    assert np.dot(step, right) == pytest.approx(-20.0, abs=1e-6)
    assert np.dot(step, t) == pytest.approx(100.0, abs=1e-6)
    assert np.allclose(cl.tangent[-1], t)


# --- the track after the piece -------------------------------------------------------------------
def test_the_track_after_the_piece_is_carried_rigidly_and_its_rolls_follow_a_corkscrew():
    track = new_track()
    AppendSegment().do(track)
    AppendSegment((330.0, 0.0, 160.0), order=4).do(track)
    tail_before = np.array([p.pos for p in track.points[4:]])
    rolls_before = [p.roll for p in track.points[4:]]
    doc = document(track)
    cmd = InsertPiece("hairpin", 3, {"radius": 30.0})
    assert doc.apply(cmd), doc.status.current()
    e = cmd.new_index
    tail_after = np.array([p.pos for p in doc.track.points[e + 1 :]])
    # distances within the tail (and its heights) are unchanged: it moved as one body about y
    d0 = np.linalg.norm(tail_before[:, None] - tail_before[None], axis=2)
    d1 = np.linalg.norm(tail_after[:, None] - tail_after[None], axis=2)
    assert np.allclose(d0, d1) and np.allclose(tail_after[:, 1], tail_before[:, 1])
    assert check_track(doc.geometry) == []
    doc.undo()
    cmd = InsertPiece("corkscrew", 3, {"turns": 2.0})
    assert doc.apply(cmd)
    assert [p.roll for p in doc.track.points[cmd.new_index + 1 :]] == [
        r + 720.0 for r in rolls_before
    ]


@pytest.mark.parametrize("kind", ["loop", "corkscrew", "jump", "s-bend"])
def test_on_a_circuit_the_rest_bends_back_to_the_start_line(kind):
    doc = document(oval())
    start = doc.track.points[0].pos
    cmd = InsertPiece(kind, 6, {})
    assert doc.apply(cmd), doc.status.current()
    assert check_track(doc.geometry) == [] and doc.track.closed
    assert doc.track.points[0].pos == start and doc.track.points[0].roll == 0.0
    if kind == "corkscrew":  # the road after it carries the turn; the last segment unrolls it
        closing = doc.track.segments[-1]
        assert doc.track.points[closing[0]].roll == 360.0
        assert doc.geometry.centerline().up[:, 1].min() <= -0.99


def test_on_a_circuit_a_piece_the_rest_cannot_follow_is_refused_with_the_track_unchanged():
    doc = document(oval())
    before = doc.track.copy()
    assert not doc.apply(InsertPiece("hairpin", 0, {}))  # it would turn the circuit round
    assert "cannot turn back after a piece that turns it 180°" in doc.status.current()
    assert doc.track == before
    assert not doc.apply(InsertPiece("helix", 6, {"turns": 0.25, "radius": 15.0, "climb": 0.0}))
    assert doc.status.current().startswith("refused: segments[")  # the document's own rules
    assert doc.track == before
    # two turns of corkscrew to unroll in a last segment of some 25 m: too fast
    doc = document(oval(joints=24))
    before = doc.track.copy()
    assert not doc.apply(InsertPiece("corkscrew", 6, {"turns": 2.0}))
    assert "its last segment would unroll 720° in 2" in doc.status.current()
    assert doc.track == before


@pytest.mark.parametrize(
    ("kind", "at", "params", "side", "reason"),
    [
        ("spiral", 3, {}, "right", "no piece 'spiral'"),
        ("loop", 3, {"gap": 3.0}, "right", "a loop has no 'gap'"),
        ("loop", 3, {"radius": 2.0}, "right", "radius must be 8 to 100 m, not 2"),
        ("loop", 3, {"radius": float("nan")}, "right", "radius must be"),
        ("loop", 3, {}, "up", 'side of a piece is "right" or "left"'),
        ("loop", 1, {}, "right", "point 1 is not a joint"),
        ("loop", 9, {}, "right", "there is no point 9"),
        ("hairpin", 3, {"radius": 9.0}, "right", "needs a radius of at least 11.5 m"),
        ("corkscrew", 3, {"turns": 1.0, "length": 30.0, "side": 1}, "right", "no 'side'"),
        ("corkscrew", 3, {"turns": 3.0, "length": 60.0}, "right", "needs at least 90 m"),
        ("helix", 3, {"turns": 2.0, "climb": 3.0}, "right", "needs a climb of at least"),
        ("jump", 3, {"gap": 5.0, "height": 15.0}, "right", "needs a longer gap"),
        ("s-bend", 3, {"length": 40.0, "offset": 30.0}, "right", "at most 15 m aside"),
    ],
)
def test_refusals_say_why_and_leave_the_track_as_it_was(kind, at, params, side, reason):
    doc = document()
    before = doc.track.copy()
    assert not doc.apply(InsertPiece(kind, at, params, side))
    message = doc.status.current()
    assert reason in message and "\n" not in message
    assert doc.track == before and len(doc.stack) == 0


def test_a_piece_keeps_the_joints_cross_section_and_the_segments_surface():
    from gforce.editor.commands import SetCurl, SetSurface, SetWalls

    doc = document()
    for cmd in (SetCurl(doc.track, 3, 90.0), SetWalls(doc.track, 3, (2.0, 0.0)),
                SetSurface(doc.track, 0, "dirt")):  # fmt: skip
        assert doc.apply(cmd), doc.status.current()
    before = dumps_track(doc.track)
    cmd = InsertPiece("s-bend", 3, {})
    assert doc.apply(cmd), doc.status.current()
    piece = doc.track.points[4 : cmd.new_index + 1]
    assert {p.curl for p in piece} == {90.0} and {tuple(p.walls) for p in piece} == {(2.0, 0.0)}
    assert doc.track.surface_list() == ["dirt"] * len(doc.track.segments)
    doc.undo()
    assert dumps_track(doc.track) == before


def test_a_steep_joint_is_refused():
    track = new_track()
    track.points[2].pos = (80.0, 30.0, 10.0)
    track.points[3].pos = (120.0, 60.0, 30.0)  # the end climbs at about 34°
    with pytest.raises(EditRefused, match="too steep for a piece"):
        InsertPiece("loop", 3, {}).do(track)


# --- previews: one step however often the piece is changed ------------------------------------
def test_a_piece_replaced_while_previewing_is_one_undo_step():
    doc = document()
    before = dumps_track(doc.track)
    first = InsertPiece("loop", 3, {}, merge_id=("piece", 1))
    assert doc.apply(first)
    for kind, params in (("hairpin", {"bank": 30.0}), ("jump", {"gap": 5.0, "height": 15.0}),
                         ("helix", {"turns": 0.5})):  # fmt: skip
        doc.apply(InsertPiece(kind, 3, params, merge_id=("piece", 1), replaces=first))
    assert len(doc.stack) == 1 and first.kind == "helix"  # the refused jump changed nothing
    assert check_track(doc.geometry) == []
    doc.undo()
    assert dumps_track(doc.track) == before
    doc.redo()
    assert first.new_index == doc.track.segments[-1][-1] and first.params == {"turns": 0.5}


# --- random sequences ------------------------------------------------------------------------
def _params(kind: str):
    """Mostly in range, sometimes outside it."""
    def values(p):
        inside = st.floats(p.lo, p.hi)
        if kind == "corkscrew" and p.name == "turns":
            inside = st.integers(1, 4).map(float)
        return st.one_of(inside, inside, st.floats(p.lo * 0.5, p.hi * 1.1))

    return st.fixed_dictionaries({}, optional={p.name: values(p) for p in PARAMS[kind]})


pieces = st.sampled_from(KINDS).flatmap(
    lambda kind: st.tuples(st.just(kind), _params(kind), st.integers(-12, 12), st.booleans(),
                           st.sampled_from(("right", "left")))  # fmt: skip
)


def _where(track: Track, choice: int, on_joint: bool) -> int:
    """Mostly a joint (by its place among the joints), sometimes any index at all."""
    if not on_joint:
        return choice
    joints = track.joints()
    return joints[choice % len(joints)]


@settings(max_examples=examples(4, 40), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
@given(st.booleans(), st.lists(pieces, min_size=1, max_size=3))
def test_random_piece_sequences_give_valid_track_or_clean_refusals(closed, sequence):
    doc = document(oval() if closed else new_track())
    original = dumps_track(doc.track)
    accepted = 0
    for kind, params, choice, on_joint, side in sequence:
        before = doc.track.copy()
        at = _where(doc.track, choice, on_joint)
        if doc.apply(InsertPiece(kind, at, params, side)):
            accepted += 1
            assert check_track(doc.geometry) == []
        else:
            message = doc.status.current()
            assert message and "\n" not in message
            assert doc.track == before
    for _ in range(accepted):
        doc.undo()
    assert dumps_track(doc.track) == original


# --- placing a piece from the keyboard ---------------------------------------------------------
@pytest.fixture
def editor(tmp_path):
    from tests.ecs_world import HeadlessGame

    return HeadlessGame.editing_new_track(tmp_path)


def loop_top(track: Track) -> float:
    return max(p.pos[1] for p in track.points)


def test_p_previews_a_piece_live_and_enter_keeps_it_as_one_undo_step(editor):
    doc = editor.document
    original = dumps_track(doc.track)
    editor.key("p")  # nothing selected: the end of the open track
    panel = editor.res.hud.hud.piece
    assert panel.title == "LOOP at point 3" and panel.rows[0] == ("radius", "20 m", True)
    assert loop_top(doc.track) == pytest.approx(40.0)  # shown before anything is confirmed
    editor.key("right", shift=True)  # five steps of 1 m
    assert loop_top(doc.track) == pytest.approx(50.0)
    editor.key("2")  # a corkscrew instead
    assert max(p.roll for p in doc.track.points) == pytest.approx(360.0)
    editor.key("space")  # to the left
    assert min(p.roll for p in doc.track.points) == pytest.approx(-360.0)
    editor.key("return")
    assert editor.res.hud.hud.piece is None and len(doc.stack) == 1
    assert editor.res.tool.selected == doc.track.segments[-1][-1]  # ready for the next piece
    assert check_track(doc.geometry) == []
    editor.key("z", ctrl=True)
    assert dumps_track(doc.track) == original


def test_esc_takes_the_preview_back_and_opens_no_menu(editor):
    doc = editor.document
    original = dumps_track(doc.track)
    editor.key("p")
    editor.key("4")
    editor.key("down")
    editor.key("right")
    assert dumps_track(doc.track) != original
    editor.key("escape")
    assert dumps_track(doc.track) == original and not doc.dirty
    assert editor.res.ui.dialog is None and editor.res.hud.hud.piece is None
    assert editor.res.tool.selected == 3  # back on the joint it was placed at


def test_a_change_that_does_not_fit_is_explained_and_the_last_piece_that_fits_stays(editor):
    doc = editor.document
    editor.key("p")
    editor.key("4")  # a hairpin, radius 25
    editor.key("left", shift=True)
    editor.key("left", shift=True)  # 15 m
    kept = dumps_track(doc.track)
    editor.key("left", shift=True)  # 10 m: too tight for the 14 m road
    panel = editor.res.hud.hud.piece
    assert "needs a radius of at least 11.5 m" in panel.note
    assert panel.rows[0] == ("radius", "10 m", True) and dumps_track(doc.track) == kept
    editor.key("return")
    assert len(doc.stack) == 1 and check_track(doc.geometry) == []


def test_p_on_a_circuit_with_nothing_selected_asks_for_a_joint(tmp_path):
    from gforce.state import Mode
    from gforce.track.trackfile import save_track
    from tests.ecs_world import HeadlessGame

    path = tmp_path / "oval.trk"
    save_track(oval(), path)
    game = HeadlessGame(path, mode=Mode.EDITOR)
    game.key("p")
    assert game.res.hud.hud.piece is None
    assert "select a joint" in game.document.status.current()
    game.res.tool.selected = 4  # a handle of segment 1: the piece goes at its end
    game.key("p")
    assert game.res.hud.hud.piece.title == "LOOP at point 6"


def test_a_piece_that_would_run_into_the_road_is_refused():
    """A right loop, then a left loop from its exit: the second would share the first's top.
    The rules of a build see each stretch of road alone; the piece itself refuses."""
    doc = document(oval())
    end = doc.track.joints()[-1]
    assert doc.apply(InsertPiece("loop", end, {}, "right"))
    before = dumps_track(doc.track)
    assert not doc.apply(InsertPiece("loop", -3, {}, "left"))
    assert "would run into the road of segment" in doc.status.current()
    assert dumps_track(doc.track) == before
    assert check_track(doc.geometry) == []
