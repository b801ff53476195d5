"""The editor's precision keys: snapping toggles, the top view, the cross-section presets
(curl, walls), the segment's surface, and the property panel's typing. `key` turns one key
into the tool's actions, or returns None when the key is not one of these."""

from __future__ import annotations

from gforce.events import ApplyCommand
from gforce.intents import Key
from gforce.track.model import SURFACES

from .commands import SetCurl, SetSurface, SetWalls
from .property_panel import CONFIRM, selected_segment

CURL_PRESETS = (0.0, 180.0, 360.0)  # flat road, half-pipe, tube
WALL_PRESETS = (0.0, 1.0, 2.0, 5.0)  # metres, both sides
GRID_KEY, ANGLE_KEY, TOP_KEY = "g", "h", "t"
CURL_KEY, WALLS_KEY, SURFACE_KEY = "u", "j", "v"
POINT_KEYS = (CURL_KEY, WALLS_KEY, SURFACE_KEY) + CONFIRM  # these need a selected point
KEY_ROWS = [  # the F1 help's rows for these keys
    ("G  H  T  /  U  J  V", "snap to grid, angles; top view / curl, walls, surface"),
    ("Enter, click a value", "type it in the panel (Up Down: field, Esc cancels)"),
]


def next_preset(presets, value: float, back: bool) -> float:
    """The preset after value (before, going back), wrapping round."""
    if back:
        lower = [p for p in presets if p < value - 1e-9]
        return lower[-1] if lower else presets[-1]
    higher = [p for p in presets if p > value + 1e-9]
    return higher[0] if higher else presets[0]


def key(tool, ev: Key) -> list | None:
    """The tool's actions for a precision key; None: not one of them."""
    k, panel, i = ev.key, tool.panel, tool.selected
    if panel.typing:
        if i is None:
            panel.cancel()
            return None
        result = panel.key(k, ev.text, tool.track, i)
        if result.error:
            tool.document.status.show(result.error, 5.0)
        return [ApplyCommand(result.command)] if result.command is not None else []
    if k == GRID_KEY:
        tool.snapping.cycle_grid()
    elif k == ANGLE_KEY:
        tool.snapping.toggle_angle()
    elif k == TOP_KEY:
        top = tool.orbit.toggle_top()
        tool.document.status.show("top view" if top else "back to the view before", 2.0)
        return []
    elif k not in POINT_KEYS:
        return None
    elif i is None:
        tool.document.status.show("click a point first (or [ ] to step through them)", 3.0)
        return []
    else:
        return _point_key(tool, k, ev.shift, i)
    tool.document.status.show(tool.snapping.label(), 2.0)
    return []


def _point_key(tool, k: str, back: bool, i: int) -> list:
    track = tool.track
    p = track.points[i]
    if k in CONFIRM:
        tool.panel.focus_field(0)
        return []
    if k == CURL_KEY:
        return [ApplyCommand(SetCurl(track, i, next_preset(CURL_PRESETS, p.curl, back)))]
    if k == WALLS_KEY:
        h = next_preset(WALL_PRESETS, max(p.walls), back)
        return [ApplyCommand(SetWalls(track, i, (h, h)))]
    seg = selected_segment(track, i)
    now = SURFACES.index(track.surface(seg))
    name = SURFACES[(now + (-1 if back else 1)) % len(SURFACES)]
    return [ApplyCommand(SetSurface(track, seg, name))]


def section_menu_items(tool, send, done) -> list[tuple[str, object]]:
    """The pause menu's "Cross-section and surface" rows for the selected point: the curl
    presets, the wall heights and its segment's surfaces, each row one command (sent with
    `send`, built from the track as it is when the row is chosen); `done` runs after (the menu
    resumes the editor). Empty with nothing selected."""
    i = tool.selected
    if i is None:
        return []
    track = tool.track

    def do(make):
        return lambda: (send(ApplyCommand(make())), done())

    names = {0.0: "flat road", 180.0: "half-pipe", 360.0: "tube"}
    items = [(f"Curl {c:g}° ({names[c]})", do(lambda c=c: SetCurl(tool.track, i, c)))
             for c in CURL_PRESETS]  # fmt: skip
    items += [(f"Walls {h:g} m", do(lambda h=h: SetWalls(tool.track, i, (h, h))))
              for h in WALL_PRESETS]  # fmt: skip
    seg = selected_segment(track, i)
    items += [(f"Surface {name}", do(lambda name=name: SetSurface(tool.track, seg, name)))
              for name in SURFACES]  # fmt: skip
    return items
