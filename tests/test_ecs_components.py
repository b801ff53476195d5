"""Every component type is written by some system and read by another: real frames of the
real game (headless window and renderer) in both modes, with esper's calls watched."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import os
import pkgutil

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import esper  # noqa: E402
import numpy as np  # noqa: E402

import gforce.components  # noqa: E402
from gforce import resources  # noqa: E402
from gforce.document import TrackDocument  # noqa: E402
from gforce.events import EventBus, Request, Requested  # noqa: E402
from gforce.state import Status  # noqa: E402

READS = ("get_component", "get_components", "component_for_entity", "components_for_entity",
         "try_component", "try_components", "has_component", "has_components")  # fmt: skip
WRITES = ("create_entity", "add_component")


def component_types() -> set[type]:
    found = set()
    for info in pkgutil.iter_modules(gforce.components.__path__):
        module = importlib.import_module(f"gforce.components.{info.name}")
        for _, obj in inspect.getmembers(module, dataclasses.is_dataclass):
            if inspect.isclass(obj) and obj.__module__ == module.__name__:
                found.add(obj)
    return found


class Watch:
    """Records the component types passed to esper's query and creation calls."""

    def __init__(self, monkeypatch):
        self.read: set[type] = set()
        self.written: set[type] = set()
        self.on = False
        for name in READS:
            monkeypatch.setattr(esper, name, self._wrap(getattr(esper, name), self.read))
        for name in WRITES:
            monkeypatch.setattr(esper, name, self._wrap(getattr(esper, name), self.written))

    def _wrap(self, fn, into: set):
        def watched(*args, **kwargs):
            if self.on:
                for arg in args:
                    into.add(arg if isinstance(arg, type) else type(arg))
            return fn(*args, **kwargs)

        return watched


def test_every_component_type_is_written_and_read_in_real_frames(monkeypatch, tmp_path):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    watch = Watch(monkeypatch)
    from gforce.app import Game

    watch.on = True  # building the world counts: the first entities are made there
    doc = TrackDocument.open(resources.default_track(), EventBus(), Status())
    game = Game(doc, size=(320, 180), offscreen=True, autopilot=True)
    try:
        for _ in range(5):
            game.frame(dt=1 / 30)
        game.res.bus.send(Requested(Request.EDITOR))
        game.res.tool.selected = 4  # as a click on point 4 does
        game.res.tool.group.box = ((10.0, 10.0), (100.0, 80.0))  # a Ctrl+drag box under way
        game.res.tool.sketch.stroke = [np.zeros(3), np.array([8.0, 0.0, 0.0])]  # a K+drag too
        for _ in range(3):
            game.frame(dt=1 / 30)
    finally:
        watch.on = False
        game.close()
    types = component_types()
    assert len(types) >= 7  # ControlPoint, Selected, Segment, SegmentBuffers, TrackChunk...
    assert types - watch.written == set(), "never written"
    assert types - watch.read == set(), "never read"
