"""The game window: builds the ECS world and runs the main loop.

Systems run in this order every frame: input → dialogs → modes/requests → editor tool →
commands → regeneration → race controls → physics (fixed 120 Hz steps with an accumulator;
rendering interpolates between the last two states) → camera → HUD → render.
"""

from __future__ import annotations

import gc
import json
import os
import sys
import time
from pathlib import Path

from .context import EDITOR, RACE, GameContext
from .session import Session
from .track.model import TrackError

WORLD_NAME = "gforce"


def build_world(ctx: GameContext, window=None, renderer=None):
    """Create the esper world with every system; returns the systems by name."""
    import esper

    from gforce.editor.tool import EditorTool
    from gforce.gfx.camera import ChaseCamera, OrbitCamera
    from gforce.systems.camera import CameraSystem
    from gforce.systems.editing import CommandSystem, EditorSystem
    from gforce.systems.hud import HudSystem
    from gforce.systems.input import InputSystem
    from gforce.systems.modes import ModeSystem
    from gforce.systems.physics import PhysicsSystem, RaceControlSystem
    from gforce.systems.race import RaceSystem, gates_of
    from gforce.systems.regen import RegenerationSystem
    from gforce.systems.render import RenderSystem
    from gforce.systems.ui import DialogSystem

    esper.switch_world("default")  # a fresh world, even after a previous game (tests)
    if WORLD_NAME in esper.list_worlds():
        esper.delete_world(WORLD_NAME)
    esper.switch_world(WORLD_NAME)

    ctx.orbit = OrbitCamera()
    ctx.orbit.frame([p.pos for p in ctx.session.track.points])
    ctx.chase = ChaseCamera()
    ctx.tool = EditorTool(ctx.session, ctx.orbit)

    race = RaceSystem(ctx)
    systems = {
        "regen": RegenerationSystem(ctx, renderer),
        "race": race,
        "modes": ModeSystem(ctx, window, on_race_start=race.start),
        "commands": CommandSystem(ctx),
        "editor": EditorSystem(ctx),
        "dialogs": DialogSystem(ctx),
        "controls": RaceControlSystem(ctx),
        "physics": PhysicsSystem(ctx, race),
        "camera": CameraSystem(ctx),
        "hud": HudSystem(ctx, race_hud=race.fill_hud),
    }
    if window is not None:
        systems["input"] = InputSystem(ctx, window)
    if renderer is not None:
        systems["render"] = RenderSystem(ctx, renderer, systems["hud"],
                                         gates=lambda: gates_of(ctx))  # fmt: skip
    order = ["input", "dialogs", "modes", "editor", "commands", "regen", "controls",
             "physics", "camera", "hud", "render"]  # fmt: skip
    for priority, name in zip(range(len(order), 0, -1), order, strict=True):
        if name in systems:
            esper.add_processor(systems[name], priority=priority)
    systems["regen"].process()  # entities for the opened track
    if ctx.mode == RACE:
        race.start()
    return systems


class Game:
    """A window, its renderer and the ECS world: `frame()` runs one frame of the main loop.

    run_app drives it until quit; end-to-end tests drive it frame by frame, posting real
    pygame events in between.
    """

    def __init__(self, session: Session, mode: str = RACE, size=(1280, 720), fullscreen=False,
                 offscreen=False, autopilot=False):  # fmt: skip
        from .gfx.renderer import Renderer
        from .window import open_window as Window

        self.window = Window(size=size, fullscreen=fullscreen, offscreen=offscreen,
                             title=session.title(), vsync=not offscreen)  # fmt: skip
        self.renderer = Renderer(self.window)
        self.ctx = GameContext(session, mode=EDITOR if mode in ("edit", EDITOR) else RACE,
                               size=self.window.size, autopilot=autopilot)  # fmt: skip
        self.systems = build_world(self.ctx, self.window, self.renderer)
        # Everything made so far lives for the whole game: keep it out of the collector's
        # full passes, which otherwise stall a frame for 15 ms now and then.
        gc.collect()
        gc.freeze()
        self.frame_ms: list[float] = []
        self._last = time.perf_counter()
        self.frames = 0

    def frame(self, dt: float | None = None) -> None:
        """One frame; dt fixes the frame time (tests), else real time is used (clamped)."""
        import esper

        now = time.perf_counter()
        real = now - self._last
        self._last = now
        self.ctx.frame_dt = min(real, 0.1) if dt is None else dt
        self.ctx.time += self.ctx.frame_dt
        esper.process()
        self.window.swap()
        if self.frames:
            self.frame_ms.append(real * 1e3)
        self.frames += 1

    def close(self) -> None:
        self.renderer.delete()
        self.window.close()


def run_app(track_path: str, mode: str = RACE, size=(1280, 720), fullscreen=False,
            offscreen=False, frames=None, autopilot=False, stats_path=None,
            screenshot_path=None, track_given=True) -> int:  # fmt: skip
    try:
        session = Session.open(track_path)
    except TrackError as err:
        print(err, file=sys.stderr)
        return 1
    problem = None if offscreen else missing_display()
    if problem:
        print(f"gforce: cannot open a window: {problem}", file=sys.stderr)
        return 1
    try:
        game = Game(session, mode, size, fullscreen, offscreen, autopilot)
    except Exception as err:  # SDL, EGL/GLX or the driver: one clear line, not a traceback
        if not _platform_error(err):
            raise
        reason = " ".join(str(err).split()) or type(err).__name__
        print(f"gforce: cannot open a window: {reason} (OpenGL 3.3 is needed)", file=sys.stderr)
        return 1
    if not offscreen and frames is None:
        game.systems["modes"].offer_recovery()
    try:
        while not game.ctx.quit and (frames is None or game.frames < frames):
            game.frame()
        if frames is not None:
            game.frame_ms.append((time.perf_counter() - game._last) * 1e3)
        if screenshot_path:
            game.window.save_screenshot(screenshot_path)
    finally:
        if stats_path:
            _write_stats(stats_path, game.frame_ms, game.ctx)
        game.close()
    return 0


def _platform_error(err: Exception) -> bool:
    """An error of the window system or the GL driver (not of the game's own code)."""
    module = type(err).__module__ or ""
    return isinstance(err, (RuntimeError, OSError)) or module.startswith(("pygame", "OpenGL"))


def missing_display() -> str | None:
    """Why no window can appear on this Linux desktop-less machine, or None."""
    if not sys.platform.startswith("linux") or os.environ.get("SDL_VIDEODRIVER"):
        return None
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    return "no display (neither DISPLAY nor WAYLAND_DISPLAY is set); --offscreen runs headless"


def _write_stats(path, frame_ms, ctx) -> None:
    doc = {"frame_ms": [round(v, 3) for v in frame_ms], "laps": ctx.laps,
           "events": ctx.events}  # fmt: skip
    Path(path).write_text(json.dumps(doc), encoding="utf-8")
