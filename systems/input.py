"""Input: each frame, the window backend's events become this frame's intents.

The backend (gforce.window) is the only place that knows pygame; this system only asks it to
poll, which also keeps the InputState (held keys, modifiers, pointer, gamepads) up to date.
"""

from __future__ import annotations

import esper

from gforce.intents import InputState, Intent


class InputSystem(esper.Processor):
    """Runs first: clears `frame_intents` and fills it with this frame's intents, in order."""

    def __init__(self, backend, input_state: InputState, frame_intents: list[Intent]):
        self.backend = backend  # a gforce.window.WindowBackend (anything with poll(state))
        self.input_state = input_state
        self.frame_intents = frame_intents

    def process(self) -> None:
        self.frame_intents.clear()
        self.frame_intents.extend(self.backend.poll(self.input_state))
