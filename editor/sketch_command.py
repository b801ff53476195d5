"""The sketch edit: fitted cubic segments (editor/sketch.py) made into track, in one command.

Two ways, decided by the sketch tool from where the stroke starts:
- extend: the cubics continue an open track from its end point (the fit leaves along the
  end's direction, so the joint is G1); with `close` the last one ends on the track's start
  point and the track becomes a circuit.
- replace: the cubics become the whole track (checkpoints and surfaces go with the old one);
  with `close` the last cubic ends on the first point.
New points get the given width and roll 0. Undo puts the track back exactly.
"""

from __future__ import annotations

import numpy as np

from gforce.track.model import DEFAULT_SURFACE, Track, TrackPoint

from .commands import EditRefused, _Log, _Structural


class Sketch(_Structural):
    def __init__(self, cubics: np.ndarray, width: float, extend: bool, close: bool) -> None:
        super().__init__()
        self.cubics = np.asarray(cubics, dtype=np.float64).reshape(-1, 4, 3)
        self.width = float(width)
        self.extend = extend
        self.close = close
        self.new_index: int | None = None  # the last point added (the tool selects it)
        n = len(self.cubics)
        how = "closed into a circuit" if close else "open"
        self.text = f"Sketch ({'extended' if extend else 'new track'}, {n} segments, {how})"

    def _edit(self, track: Track, log: _Log) -> None:
        if not len(self.cubics):
            raise EditRefused("sketch: nothing to add")
        if self.extend:
            if track.closed:
                raise EditRefused("sketch: the loop is closed, there is no end to extend")
            joint = track.segments[-1][-1]
            finish = track.segments[0][0] if self.close else None
        else:
            self._clear(track, log)
            joint = self._add(track, log, self.cubics[0, 0])
            finish = joint if self.close else None
        for k, ctrl in enumerate(self.cubics):
            last = k == len(self.cubics) - 1
            inner = [self._add(track, log, q) for q in ctrl[1:3]]
            end = finish if last and finish is not None else self._add(track, log, ctrl[3])
            log.add_segment(track, len(track.segments), [joint, *inner, end],
                            DEFAULT_SURFACE)  # segments made here are asphalt
            joint = end
            self.new_index = end
        if self.close:
            log.set_closed(track, True)

    def _add(self, track: Track, log: _Log, pos) -> int:
        q = len(track.points)
        log.add_point(track, q, TrackPoint(tuple(float(c) for c in pos), 0.0, self.width))
        return q

    @staticmethod
    def _clear(track: Track, log: _Log) -> None:
        """Everything of the old track goes, last first (so nothing needs renumbering)."""
        for k in reversed(range(len(track.segments))):
            log.remove_segment(track, k)
        for c in reversed(range(len(track.checkpoints))):
            log.remove_checkpoint(track, c)
        for q in reversed(range(len(track.points))):
            log.remove_point(track, q)
        if track.closed:
            log.set_closed(track, False)
