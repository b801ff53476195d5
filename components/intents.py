"""Intents: what the player asked for this frame, decoupled from pygame's event types.

The input system turns window events into these; the editor tool and the race controls read
them. Tests drive the game by feeding intents (or real injected window events).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PointerDown:
    button: int  # 1 left, 2 middle, 3 right
    pos: tuple[float, float]
    shift: bool = False
    ctrl: bool = False


@dataclass(frozen=True)
class PointerMove:
    pos: tuple[float, float]
    rel: tuple[float, float]
    buttons: tuple[bool, bool, bool] = (False, False, False)
    shift: bool = False


@dataclass(frozen=True)
class PointerUp:
    button: int
    pos: tuple[float, float]


@dataclass(frozen=True)
class Wheel:
    steps: float  # positive: away from the user (zoom in)


@dataclass(frozen=True)
class Key:
    key: str  # pygame key name, lower case ("a", "tab", "f5", "[", "delete", ...)
    ctrl: bool = False
    shift: bool = False
    text: str = ""  # the character typed, for text fields


@dataclass(frozen=True)
class Quit:
    """The window's close button (or the OS) asked to quit."""


@dataclass(frozen=True)
class Resize:
    size: tuple[int, int]
