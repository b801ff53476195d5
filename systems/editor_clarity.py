"""What makes the editor's view readable: the side panel's data for the HUD (values, snapping,
the legend of the marker colours), marker sizes by distance with handles thinned out in the
overview, and the red marks of a drag that stopped where the track would break (one
DragWarning entity, kept by the editor system, drawn by the render system)."""

from __future__ import annotations

from dataclasses import dataclass

import esper
import numpy as np

from gforce.components.track import ControlPoint, PointKind, Segment, Selected
from gforce.editor.property_panel import FIELDS
from gforce.gfx.editor_overlay import (
    marker_scale,
    panel_layout,
    screen_gaps,
    visible_handles,
)
from gforce.gfx.scene import EditorPanel, Lines, Markers

WARNING_COLOR = (1.0, 0.1, 0.1)
CHECKPOINT_COLOR = (0.2, 1.0, 0.4)


@dataclass
class DragWarning:
    """Where the drag under way would break the track (drag_warnings.Warnings' arrays)."""

    pairs: np.ndarray  # (2M, 3) line pairs along the broken stretches
    marks: np.ndarray  # (K, 3) markers along them


def legend(kind_colors, selected_color) -> list[tuple[tuple[float, float, float], str]]:
    """What each colour on the track means, in the order a new user meets them."""
    return [
        (kind_colors[PointKind.JOINT], "joint: where two segments meet"),
        (kind_colors[PointKind.HANDLE], "handle: shapes the curve at a joint"),
        (kind_colors[PointKind.INNER], "inner point of a long segment"),
        (kind_colors[PointKind.END], "start / finish, or an open end"),
        (selected_color, "selected point"),
        (CHECKPOINT_COLOR, "checkpoint flag"),
        (WARNING_COLOR, "red on the road: a drag would break it"),
    ]


def editor_panel(document, tool, kind_colors, selected_color) -> EditorPanel:
    i = tool.selected
    track = document.track
    rows = tool.panel.rows(track, i) if i is not None and i < len(track.points) else []
    modes = tool.snapping.label() + (" · top view" if tool.orbit.top_view else "")
    return EditorPanel(rows, modes, legend(kind_colors, selected_color))


def marker_sizes(pos, kinds, sizes, camera, segments) -> tuple[np.ndarray, np.ndarray]:
    """(sizes, shown): the markers scaled by their distance from the camera, and which show
    (joints and ends always; handles and inner points only where they stand apart on screen
    from the nearer end of their segment, and not too far away)."""
    if camera is None or not len(pos):
        return sizes, np.ones(len(pos), dtype=bool)
    eye = np.asarray(camera.eye, dtype=np.float64)
    distance = np.linalg.norm(pos - eye, axis=1)
    in_front = (pos - eye) @ camera.forward > 0.0
    neighbour = np.arange(len(pos))
    for seg in segments:  # each handle or inner point against the nearer end of its segment
        last = len(seg) - 1
        for m in range(1, last):
            neighbour[seg[m]] = seg[0] if 2 * m <= last else seg[-1]
    is_handle = np.array([k in (PointKind.HANDLE, PointKind.INNER) for k in kinds], dtype=bool)
    gaps = screen_gaps(pos, neighbour, distance, camera)
    shown = visible_handles(gaps, in_front, distance, is_handle)
    return sizes * marker_scale(distance), shown


def polygon_edges(segments, shown) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) point indices of the control polygon's edges whose two ends both show."""
    if not segments:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    a = np.array([i for seg in segments for i in seg[:-1]], dtype=int)
    b = np.array([i for seg in segments for i in seg[1:]], dtype=int)
    keep = shown[a] & shown[b]
    return a[keep], b[keep]


def sync_warning(warnings) -> None:
    """Keep the one DragWarning entity in step with the tool's warnings (None or empty: none)."""
    found = esper.get_component(DragWarning)
    if not warnings:
        for ent, _ in list(found):
            esper.delete_entity(ent, immediate=True)
        return
    if found:
        found[0][1].pairs, found[0][1].marks = warnings.pairs, warnings.marks
    else:
        esper.create_entity(DragWarning(warnings.pairs, warnings.marks))


def warning_overlays() -> list:
    """Red lines along, and red markers on, where the stopped drag would break the track."""
    out = []
    for _, w in esper.get_component(DragWarning):
        out.append(Lines(w.pairs, (*WARNING_COLOR, 1.0), 4.0, pairs=True))
        if len(w.marks):
            out.append(Markers(w.marks, np.tile(WARNING_COLOR, (len(w.marks), 1)), 11.0))
    return out


def panel_click(tool, pos, size) -> bool:
    """A left click on one of the panel's value rows gives that field the keyboard (True: the
    click was the panel's); a click anywhere else drops what was being typed."""
    if tool.selected is None:
        return False
    row = panel_layout(size, len(FIELDS)).row_at(pos)
    if row is None:
        tool.panel.cancel()
        return False
    tool.panel.focus_field(row)
    return True


def shown_for_picking(positions: np.ndarray, camera) -> np.ndarray:
    """The control points as the picker should see them: a handle the overview hides is not
    there to grab (NaN), so a click takes the joint that is drawn, never a hidden handle."""
    if camera is None or not len(positions):
        return positions
    points = sorted(esper.get_component(ControlPoint), key=lambda ec: ec[1].index)
    if len(points) != len(positions):
        return positions
    segments = sorted(esper.get_component(Segment), key=lambda ec: ec[1].index)
    _, shown = marker_sizes(positions, [cp.kind for _, cp in points], np.ones(len(points)),
                            camera, [seg.points for _, seg in segments])  # fmt: skip
    for ent, _ in esper.get_component(Selected):
        cp = esper.try_component(ent, ControlPoint)
        if cp is not None and cp.index < len(shown):
            shown[cp.index] = True
    out = positions.copy()
    out[~shown] = np.nan
    return out
