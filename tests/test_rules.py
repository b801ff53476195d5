"""One set of geometry rules: what the editor's path (validate + rebuild) accepts, `gforce check`
accepts, and what it refuses is refused with one line naming the segment and the figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gforce.cli import cmd_check
from gforce.track.build import TrackGeometry
from gforce.track.design import from_hermite
from gforce.track.model import TrackError
from gforce.track.trackfile import dumps_track
from gforce.track.validate import validate
from gforce.track.verify import check_track


def hairpin(radius: float = 15.0, width: float = 8.0):
    """A straight in, a half circle round to the left, a straight back; the apex is joint 2."""
    k = 4 * np.tan(np.pi / 8) * radius  # |dP/du| of a cubic quarter circle
    pos = [(-80.0, 0.0, 0.0), (0.0, 0.0, 0.0), (radius, 0.0, radius),
           (0.0, 0.0, 2 * radius), (-80.0, 0.0, 2 * radius)]  # fmt: skip
    tan = [(80.0, 0.0, 0.0), (k, 0.0, 0.0), (0.0, 0.0, k), (-k, 0.0, 0.0), (-80.0, 0.0, 0.0)]
    n = len(pos)
    track = from_hermite(pos, tan, [0.0] * n, [width] * n, False, "hairpin")
    return track, track.segments[2][0]


def check_path(track, tmp_path) -> int:
    path = tmp_path / "hairpin.trk"
    path.write_text(dumps_track(track), encoding="utf-8")
    return cmd_check([str(path)])


def test_widening_a_hairpin_apex_is_refused_before_it_folds(tmp_path, capsys):
    """Holding W on the apex: every width the editor's path accepts passes `gforce check`, and
    the width that would fold the inner edge is refused, naming the fold."""
    track, apex = hairpin()
    geom = TrackGeometry(track)
    accepted = []
    refusal = None
    for _ in range(60):  # one step a frame, as the key repeats
        old = track.points[apex].width
        track.points[apex].width = min(200.0, old + 1.0)
        try:
            validate(track)
            geom.rebuild(set(track.segments_of_point(apex)))
        except TrackError as err:
            refusal = str(err)
            track.points[apex].width = old
            break
        accepted.append(track.points[apex].width)
        assert check_track(geom) == []
    assert refusal is not None and "folds over itself" in refusal and "\n" not in refusal
    assert refusal.startswith("segments[")
    assert accepted[-1] >= 2 * 15.0  # wider than the turn's diameter at the apex itself
    assert check_path(track, tmp_path) == 0  # what would be saved now
    assert capsys.readouterr().err == ""


def test_check_refuses_the_fold_with_the_same_line_as_the_build(tmp_path, capsys):
    track, apex = hairpin()
    track.points[apex].width = 60.0
    with pytest.raises(TrackError) as info:
        TrackGeometry(track)
    assert check_path(track, tmp_path) == 1
    err = capsys.readouterr().err
    assert err == f"{tmp_path / 'hairpin.trk'}: {info.value}\n"


def test_turning_faster_than_30_degrees_a_metre_is_refused_with_the_figure():
    track, apex = hairpin(radius=15.0)
    handles = track.segments[1][1:3] + track.segments[2][1:3]
    for i in handles:  # a full turn of roll over the few metres around the apex
        track.points[i].roll = 0.0
    track.points[apex].roll = 720.0
    with pytest.raises(TrackError, match=r"^segments\[[12]\] at \d+\.\d m: the track turns "
                       r"\d+°/m there \(at most 30°/m\)"):  # fmt: skip
        TrackGeometry(track)


def test_a_rule_broken_by_a_rebuild_is_refused_and_the_track_still_checks(tmp_path):
    track, apex = hairpin()
    geom = TrackGeometry(track)
    track.points[apex].width = 80.0
    with pytest.raises(TrackError, match="folds over itself"):
        geom.rebuild(set(track.segments_of_point(apex)))
    track.points[apex].width = 8.0
    assert check_track(geom) == [] and check_path(track, tmp_path) == 0


def test_closing_a_long_sprint_gives_a_closing_segment_sampled_within_the_spacing_rule():
    """The closing curve of sprint.trk is 1.4 km with bunched handles: snapping its samples to
    the parameter lattice used to stretch intervals past 2 m, and L was refused."""
    from gforce.editor.commands import ToggleClosed
    from gforce.track.trackfile import load_track

    track = load_track(Path(__file__).resolve().parent.parent / "tracks" / "sprint.trk")
    geom = TrackGeometry(track)
    close = ToggleClosed()
    close.do(track)
    geom.rebuild(close.dirty(track))
    cl = geom.centerline()
    gaps = np.linalg.norm(np.diff(np.vstack((cl.position, cl.position[:1])), axis=0), axis=1)
    assert geom.closed and gaps.max() <= 2.0
