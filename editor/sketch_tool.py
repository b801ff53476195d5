"""The sketch interaction: hold K and drag with the left button to draw a path on the ground;
on release it becomes track (editor/sketch.py fits it, editor/sketch_command.py applies it).

Where the stroke starts decides what it does:
- pressed on (or near) the end point of an open track: it extends the track from there, on
  the plane at that point's height, leaving along the track's direction;
- anywhere else (and always on the track Ctrl+N makes): it becomes the whole track, on the
  ground (y = 0). Ctrl+Z brings the old track back.
Ending the stroke near the start (the track's start when extending, the stroke's own start
otherwise) closes it into a circuit. New points take the track's width there and roll 0.
"""

from __future__ import annotations

import math

import numpy as np

from gforce.events import ApplyCommand, EndGesture

from .commands import _direction_in, _direction_out
from .picking import ray_plane
from .sketch import End, SketchError, fit_stroke
from .sketch_command import Sketch

SKETCH_KEY = "k"
START_PX = 24.0  # pressed this near the end point's marker: the stroke extends the track
CLOSE_PX = 36.0  # released this near the start on screen: the stroke closes the circuit
CLOSE_WIDTHS = 1.5  # ... or this many road widths from it on the ground
MIN_CLOSE_WIDTHS = 6.0  # a loop shorter than this many road widths is a scribble, not a circuit
STEP_PX = 2.0  # mouse positions closer than this on screen add nothing to the stroke
TOLERANCE_PX = 3.0  # the fit keeps within about this many pixels of the stroke...
TOLERANCE_WIDTHS = (0.1, 0.4)  # ... but within these fractions of the road width
LIFT = 0.15  # metres: the drawn stroke floats this far above its plane (not hidden by it)
UP = np.array([0.0, 1.0, 0.0])


class SketchTool:
    def __init__(self, tool) -> None:
        self.tool = tool  # gforce.editor.tool.EditorTool: its document, track and status
        self.stroke: list[np.ndarray] | None = None  # ground points while drawing
        self.pixels: list[tuple[float, float]] = []
        self.height = 0.0
        self.extend = False
        self.metres_per_px = 0.5
        self.camera = None  # the view the stroke is drawn in (closing is judged on screen)

    @property
    def active(self) -> bool:
        return self.stroke is not None

    def overlay(self) -> np.ndarray | None:
        """The stroke drawn so far, for the renderer (None: not sketching)."""
        if not self.stroke or len(self.stroke) < 2:
            return None
        return np.array(self.stroke) + LIFT * UP

    # --- the gesture --------------------------------------------------------------------------
    def begin(self, pixel, camera) -> list:
        track = self.tool.track
        self.extend, self.height, self.stroke, self.pixels = False, 0.0, [], []
        self.camera = camera
        if not track.closed and not self._placeholder():
            end = np.array(track.points[track.segments[-1][-1]].pos, dtype=np.float64)
            px, in_front = camera.project(end[None])
            if in_front[0] and math.dist(px[0], pixel) <= START_PX:
                self.extend, self.height = True, float(end[1])
                self.stroke.append(end)
                self.pixels.append(tuple(pixel))
        here = self._ground(camera, pixel)
        beside = self._ground(camera, (pixel[0] + 1.0, pixel[1]))
        if here is not None and beside is not None:
            self.metres_per_px = float(np.linalg.norm(beside - here))
        if not self.extend:
            self._add(pixel, here)
        return []

    def move(self, pixel, buttons, camera) -> list:
        if not any(buttons):  # the release happened where we did not see it
            return self.end()
        self.camera = camera
        if not self.pixels or math.dist(self.pixels[-1], pixel) >= STEP_PX:
            self._add(pixel, self._ground(camera, pixel))
        return []

    def end(self) -> list:
        """The button came up: fit the stroke and send the edit (or say why not)."""
        stroke, self.stroke, camera = self.stroke, None, self.camera
        status = self.tool.document.status
        if stroke is None or len(stroke) < 2:
            status.show(f"sketch: hold {SKETCH_KEY.upper()} and drag on the ground to draw a path",
                        4.0)  # fmt: skip
            return []
        track = self.tool.track
        points = np.array(stroke)
        width = self._width()
        start = finish = None
        if self.extend:
            last = track.segments[-1]
            start = End(points[0], _direction_in(track, last))
            target = np.array(track.points[track.segments[0][0]].pos, dtype=np.float64)
        else:
            target = points[0]
        close = self._ends_near(points, target, camera, width)
        if close and self.extend:
            finish = End(target, _direction_out(track, track.segments[0]))
        lo, hi = TOLERANCE_WIDTHS
        tolerance = float(np.clip(TOLERANCE_PX * self.metres_per_px, lo * width, hi * width))
        try:
            cubics = fit_stroke(points, width, tolerance, start, finish,
                                closed=close and not self.extend)  # fmt: skip
        except SketchError as err:
            status.show(str(err), 6.0)
            return []
        command = Sketch(cubics, width, self.extend, close)
        undo = "" if self.extend else " (Ctrl+Z: the track before)"
        status.show(command.text.lower() + undo, 5.0)  # a refusal overwrites this
        return [ApplyCommand(command), EndGesture()]

    def cancel(self) -> None:
        self.stroke = None

    # --- helpers ------------------------------------------------------------------------------
    def _add(self, pixel, hit: np.ndarray | None) -> None:
        if hit is not None:
            self.stroke.append(hit)
            self.pixels.append(tuple(pixel))

    def _ground(self, camera, pixel) -> np.ndarray | None:
        origin, direction = camera.screen_ray(*pixel)
        hit = ray_plane(origin, direction, np.array([0.0, self.height, 0.0]), UP)
        if hit is not None:
            hit[1] = self.height
        return hit

    def _width(self) -> float:
        """The track's width where the sketch joins it, or at the selected point."""
        track, selected = self.tool.track, self.tool.selected
        if self.extend:
            return float(track.points[track.segments[-1][-1]].width)
        if selected is not None and selected < len(track.points):
            return float(track.points[selected].width)
        return float(track.points[0].width)

    def _ends_near(self, points: np.ndarray, target: np.ndarray, camera, width: float) -> bool:
        length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
        if length < MIN_CLOSE_WIDTHS * width:
            return False
        ground = math.hypot(points[-1, 0] - target[0], points[-1, 2] - target[2])
        px, in_front = camera.project(target[None])
        on_screen = bool(in_front[0]) and math.dist(px[0], self.pixels[-1]) <= CLOSE_PX
        return on_screen or ground <= CLOSE_WIDTHS * width

    def _placeholder(self) -> bool:
        """The track is the one Ctrl+N makes, untouched: a sketch replaces it."""
        from gforce.document import new_track  # the document imports the editor's commands

        fresh, track = new_track(), self.tool.track
        return (track.segments == fresh.segments and len(track.points) == len(fresh.points)
                and all(tuple(a.pos) == tuple(b.pos) and a.width == b.width
                        for a, b in zip(track.points, fresh.points, strict=True)))  # fmt: skip
