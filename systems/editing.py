"""Editing: the editor tool turns intents into edit events; the command system is the only
place where the track changes, through the track document (validated, then recorded)."""

from __future__ import annotations

import time

import esper
import numpy as np

from gforce.components.editor import SelectionBox
from gforce.components.sketch import SketchStroke
from gforce.components.track import ControlPoint, Selected
from gforce.editor.sketch_tool import SKETCH_KEY
from gforce.events import (
    ApplyCommand,
    BeginMacro,
    EditRefused,
    EndGesture,
    EndMacro,
    Redo,
    Undo,
)
from gforce.intents import Key, PointerDown, PointerMove, PointerUp, Wheel
from gforce.state import Mode

from .editor_clarity import panel_click, shown_for_picking, sync_warning


class EditorSystem(esper.Processor):
    """Editor mode: pointer and keys → the tool → edit events. Picks ControlPoint entities
    and keeps the Selected tag on the points the tool works on (and the box being drawn)."""

    def __init__(self, ui, intents, input_state, view, clock, tool, bus, stats):
        self.ui, self.intents, self.input, self.view = ui, intents, input_state, view
        self.clock, self.tool, self.bus, self.stats = clock, tool, bus, stats
        bus.subscribe(EditRefused, self._refused)

    def _refused(self, _event: EditRefused) -> None:
        self.tool.cancel_drag()  # the point stays where it was last accepted

    def process(self) -> None:
        tool = self.tool
        if self.ui.mode is not Mode.EDITOR or self.ui.modal:
            self.send(tool.release())  # the mouse went to a dialog or the race: let go
            sync_warning(None)
            self._mark_selected()
            self._show_box(None)
            self._show_stroke()
            return
        camera = self.view.camera
        for intent in self.intents:
            if (isinstance(intent, PointerDown) and intent.button == 1
                    and panel_click(tool, intent.pos, self.view.size)):  # fmt: skip
                continue  # a value row of the property panel: type into it
            if isinstance(intent, PointerDown) and camera is not None:
                self.send(tool.pointer_down(intent, camera, "e" in self.input.held,
                                            points=shown_for_picking(self.point_positions(),
                                                                     camera),
                                            sketch_held=SKETCH_KEY in self.input.held))  # fmt: skip
            elif isinstance(intent, PointerMove) and camera is not None:
                if tool.dragging_point and self.stats.edit_started is None:
                    self.stats.edit_started = time.perf_counter()  # drag → mesh latency
                self.send(tool.pointer_move(intent, camera, self.view.size))
            elif isinstance(intent, PointerUp):
                self.send(tool.pointer_up(intent))
            elif isinstance(intent, Wheel):
                tool.wheel(intent)
            elif isinstance(intent, Key):
                self.send(tool.key(intent))
        self.send(tool.held(self.input.held, self.input.ctrl, self.clock.dt))
        self.send(tool.drag_check())  # a stopped drag: where it would break, or it goes on
        sync_warning(tool.warnings)
        tool.frame_update(self.view.size, self.clock.dt)
        self.send(tool.group.held(tool, self.input.held, self.clock.dt))  # transform repeats
        self._mark_selected()
        self._show_box(camera)
        self._show_stroke()

    def send(self, events) -> None:
        for event in events:
            self.bus.send(event)

    @staticmethod
    def point_positions() -> np.ndarray:
        """The ControlPoint entities' positions, by point index: what the player sees."""
        points = sorted(esper.get_component(ControlPoint), key=lambda ec: ec[1].index)
        return np.array([cp.position for _, cp in points], dtype=np.float64).reshape(-1, 3)

    def _mark_selected(self) -> None:
        chosen, primary = self.tool.selection, self.tool.selected
        for ent, tag in list(esper.get_component(Selected)):
            cp = esper.try_component(ent, ControlPoint)
            if cp is None or cp.index not in chosen:
                esper.remove_component(ent, Selected)
            else:
                tag.primary = cp.index == primary
        if not chosen:
            return
        for ent, cp in esper.get_component(ControlPoint):
            if cp.index in chosen and not esper.has_component(ent, Selected):
                esper.add_component(ent, Selected(primary=cp.index == primary))

    def _show_box(self, camera) -> None:
        """The SelectionBox entity while a box select is drawn: its corners just in front of
        the camera, so the outline lies over everything."""
        box = self.tool.group.box if self.ui.mode is Mode.EDITOR else None
        found = esper.get_component(SelectionBox)
        if box is None or camera is None:
            for ent, _ in list(found):
                esper.delete_entity(ent, immediate=True)
            return
        (x0, y0), (x1, y1) = box
        corners = []
        for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
            origin, direction = camera.screen_ray(x, y)
            corners.append(np.asarray(origin) + np.asarray(direction) * camera.near * 4.0)
        if found:
            found[0][1].corners = np.array(corners)
        else:
            esper.create_entity(SelectionBox(np.array(corners)))


    def _show_stroke(self) -> None:
        """The SketchStroke entity while a path is sketched (K+drag)."""
        stroke = self.tool.sketch.overlay()
        found = esper.get_component(SketchStroke)
        if stroke is None:
            for ent, _ in list(found):
                esper.delete_entity(ent, immediate=True)
        elif found:
            found[0][1].points = stroke
        else:
            esper.create_entity(SketchStroke(stroke))


class CommandSystem(esper.Processor):
    """Applies edit events through the track document as they are sent (a command is built
    from the track as it stands, so it must be applied before the next one is made), and
    each frame keeps the crash-recovery autosave up to date."""

    def __init__(self, bus, document, tool):
        self.document, self.tool = document, tool
        bus.subscribe(ApplyCommand, self._apply)
        bus.subscribe(BeginMacro, lambda ev: self.document.begin_macro(ev.text))
        bus.subscribe(EndMacro, lambda _ev: self.document.end_macro())
        bus.subscribe(EndGesture, lambda _ev: self.document.end_gesture())
        bus.subscribe(Undo, lambda _ev: self._history(self.document.undo))
        bus.subscribe(Redo, lambda _ev: self._history(self.document.redo))

    def _apply(self, event: ApplyCommand) -> None:
        if self.document.apply(event.command):
            self.tool.applied(event.command)
            self.tool.clamp_selection()

    def _history(self, step) -> None:
        step()
        self.tool.clamp_selection()

    def process(self) -> None:
        if not self.tool.dragging_point and self.document.autosave_due():
            self.document.autosave()
