"""Typed events between systems, and the bus that carries them.

Events are small frozen dataclasses; a handler subscribes to one event class and is called
with each event of exactly that class, in the order they were sent. Nothing parses a string.
Handlers are held strongly (esper's own event handlers are weak references, which silently
drop bound methods and lambdas).
"""

from __future__ import annotations

import enum
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


class Request(enum.Enum):
    """What the player asked of the game as a whole (keys, menus, the editor tool)."""

    SAVE = enum.auto()
    SAVE_AS = enum.auto()
    OPEN = enum.auto()
    NEW = enum.auto()
    RACE = enum.auto()  # switch to the race on the current track
    RACE_FROM_HERE = enum.auto()  # a test run from the editor's selected joint
    EDITOR = enum.auto()  # switch to the editor
    RESTART = enum.auto()  # restart the race
    PLACE_WORLD = enum.auto()  # place the ground and scenery for the track as it is now
    MENU = enum.auto()  # the main menu (the track stays open, unsaved work and all)
    QUIT = enum.auto()


@dataclass(frozen=True)
class Requested:
    request: Request


# --- editing: sent by the editor tool, consumed by the command system --------------------------
@dataclass(frozen=True)
class ApplyCommand:
    command: Any  # gforce.editor.commands.Command


@dataclass(frozen=True)
class BeginMacro:
    text: str


@dataclass(frozen=True)
class EndMacro:
    pass


@dataclass(frozen=True)
class Undo:
    pass


@dataclass(frozen=True)
class Redo:
    pass


@dataclass(frozen=True)
class EndGesture:
    """A drag or a held key ended: the next edit is a new undo step."""


EditEvent = ApplyCommand | BeginMacro | EndMacro | Undo | Redo | EndGesture


# --- the track: sent by the track document -----------------------------------------------------
@dataclass(frozen=True)
class TrackChanged:
    """The document's geometry changed. `segments`: the segments re-meshed, in place (their
    number and membership are unchanged); None: the structure changed (segments added or
    removed, or another track), so every entity is made again. `opened`: another track was
    opened or made (its world is placed anew)."""

    segments: frozenset[int] | None
    opened: bool = False


@dataclass(frozen=True)
class EditRefused:
    """An edit was refused: the track and the geometry are as they were before it."""

    reason: str


class EventBus:
    """Typed dispatch: `subscribe(TrackChanged, handler)`, `send(TrackChanged(...))`."""

    def __init__(self) -> None:
        self._handlers: dict[type, list[Callable[[Any], None]]] = defaultdict(list)

    def subscribe(self, kind: type, handler: Callable[[Any], None]) -> None:
        self._handlers[kind].append(handler)

    def send(self, event: object) -> None:
        for handler in list(self._handlers.get(type(event), ())):
            handler(event)
