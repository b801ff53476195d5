"""A headless game for tests: the real ECS world and every system but input and render, driven
by feeding intents frame by frame. No window, no OpenGL: race rules, files and modes are
tested here in milliseconds instead of through hundreds of rendered frames."""

from __future__ import annotations

from pathlib import Path

from gforce import resources
from gforce.app import Resources, build_world, make_resources, step_world
from gforce.document import TrackDocument
from gforce.events import EventBus
from gforce.intents import Key
from gforce.state import Mode, Status


class HeadlessGame:
    def __init__(self, track: Path | str | None = None, mode: Mode = Mode.RACE,
                 autopilot: bool = False, recovery=None):  # fmt: skip
        path = Path(track) if track is not None else resources.default_track()
        document = TrackDocument.open(path, EventBus(), Status(), recovery)
        self.res: Resources = make_resources(document, mode, autopilot=autopilot)
        self.systems = build_world(self.res)

    @classmethod
    def editing_new_track(cls, folder: Path) -> HeadlessGame:
        """The editor on the new track (Ctrl+N's), saved in `folder`: opening it is quicker than
        the default circuit's."""
        from gforce.document import new_track
        from gforce.track.trackfile import save_track

        path = folder / "new.trk"
        save_track(new_track(), path)
        return cls(path, mode=Mode.EDITOR)

    @property
    def document(self) -> TrackDocument:
        return self.res.document

    def frame(self, *intents, dt: float = 1.0 / 60.0) -> None:
        """One frame with these intents (the input system's job in the real game)."""
        self.res.intents[:] = intents
        step_world(self.res, dt)

    def frames(self, n: int, dt: float = 1.0 / 60.0) -> None:
        for _ in range(n):
            self.frame(dt=dt)

    def key(self, name: str, ctrl: bool = False, shift: bool = False, text: str = "") -> None:
        self.res.input.held.add(name)
        self.frame(Key(name, ctrl, shift, text))
        self.res.input.held.discard(name)
        self.frame()

    def type_text(self, text: str) -> None:
        for ch in text:
            self.frame(Key(ch if ch != " " else "space", text=ch))
