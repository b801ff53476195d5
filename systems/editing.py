"""Editing: the editor tool turns intents into edit events; the command system is the only
place where the track changes, through the track document (validated, then recorded)."""

from __future__ import annotations

import time

import esper
import numpy as np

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


class EditorSystem(esper.Processor):
    """Editor mode: pointer and keys → the tool → edit events. Picks ControlPoint entities
    and keeps the Selected tag on the one the tool works on."""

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
            self._mark_selected()
            self._show_stroke()
            return
        camera = self.view.camera
        for intent in self.intents:
            if isinstance(intent, PointerDown) and camera is not None:
                self.send(tool.pointer_down(intent, camera, "e" in self.input.held,
                                            points=self.point_positions(),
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
        self._mark_selected()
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
        selected = self.tool.selected
        for ent, _ in list(esper.get_component(Selected)):
            cp = esper.try_component(ent, ControlPoint)
            if cp is None or cp.index != selected:
                esper.remove_component(ent, Selected)
        if selected is None:
            return
        for ent, cp in esper.get_component(ControlPoint):
            if cp.index == selected and not esper.has_component(ent, Selected):
                esper.add_component(ent, Selected())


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
