"""Editing: the editor tool turns intents into command events; the command system is the only
place where the track changes, through the session's undo stack."""

from __future__ import annotations

import time

import esper

from gforce.intents import Key, PointerDown, PointerMove, PointerUp, Wheel
from gforce.editor.commands import Command

COMMAND_EVENT = "command"
REQUEST_EVENT = "request"


class EditorSystem(esper.Processor):
    """Editor mode: pointer and keys → tool actions → command / request events."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.refusals = ctx.session.refusals

    def process(self) -> None:
        ctx = self.ctx
        tool = ctx.tool
        if ctx.mode != "editor" or ctx.dialog is not None or ctx.paused:
            self.send(tool.release())  # the mouse went to a dialog or the race: let go
            return
        camera = ctx.camera
        if ctx.session.refusals != self.refusals:  # an edit was refused: stop dragging
            self.refusals = ctx.session.refusals
            tool.cancel_drag()
        actions = []
        for intent in ctx.intents:
            if isinstance(intent, PointerDown) and camera is not None:
                actions += tool.pointer_down(intent, camera, insert_held="e" in ctx.held)
            elif isinstance(intent, PointerMove) and camera is not None:
                if tool.dragging_point and ctx.session.edit_started is None:
                    ctx.session.edit_started = time.perf_counter()  # drag → mesh latency
                actions += tool.pointer_move(intent, camera, ctx.size)
            elif isinstance(intent, PointerUp):
                actions += tool.pointer_up(intent)
            elif isinstance(intent, Wheel):
                tool.wheel(intent)
            elif isinstance(intent, Key):
                actions += tool.key(intent)
        actions += tool.held(ctx.held, ctx.ctrl, ctx.frame_dt)
        self.send(actions)

    @staticmethod
    def send(actions) -> None:
        for action in actions:
            if action.macro is not None:
                esper.dispatch_event(COMMAND_EVENT, action.macro)
            if action.command is not None:
                esper.dispatch_event(COMMAND_EVENT, action.command)
            if action.request is not None:
                esper.dispatch_event(REQUEST_EVENT, action.request)


class CommandSystem(esper.Processor):
    """Applies command events through the command stack; undo and redo too."""

    def __init__(self, ctx):
        self.ctx = ctx
        esper.set_handler(COMMAND_EVENT, self.on_command)
        esper.set_handler(REQUEST_EVENT, self.on_request)

    def on_command(self, command: Command | str) -> None:
        session = self.ctx.session
        if isinstance(command, str):  # macro markers from the tool
            if command.startswith("begin:"):
                session.stack.begin_macro(command[6:])
            elif command == "end" and session.stack.in_macro():
                session.stack.end_macro()
            return
        applied = session.apply(command)
        if applied and self.ctx.tool is not None:
            self.ctx.tool.applied(command)
            self.ctx.tool.clamp_selection()

    def on_request(self, request: str) -> None:
        session = self.ctx.session
        if request == "undo":
            session.undo()
        elif request == "redo":
            session.redo()
        elif request == "end-gesture":
            session.end_gesture()
        else:
            self.ctx.requests.append(request)
        if self.ctx.tool is not None:
            self.ctx.tool.clamp_selection()

    def process(self) -> None:
        pass  # everything happens in the event handlers, in the order the tool sent them
