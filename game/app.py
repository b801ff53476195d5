"""The game window: builds the ECS world and runs the main loop.

Systems run in this order every frame: input → dialogs → modes/requests → editor tool →
commands → regeneration → race controls → physics (fixed 120 Hz steps with an accumulator;
rendering interpolates between the last two states) → camera → HUD → render.
"""

from __future__ import annotations

import json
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
    from systems.race import RaceSystem, gates_of, race_hud

    from editor.tool import EditorTool
    from game.gfx.camera import ChaseCamera, OrbitCamera
    from systems.camera import CameraSystem
    from systems.editing import CommandSystem, EditorSystem
    from systems.hud import HudSystem
    from systems.input import InputSystem
    from systems.modes import ModeSystem
    from systems.physics import PhysicsSystem, RaceControlSystem
    from systems.regen import RegenerationSystem
    from systems.render import RenderSystem
    from systems.ui import DialogSystem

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
        "hud": HudSystem(ctx, race_hud=race_hud),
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


def run_app(track_path: str, mode: str = RACE, size=(1280, 720), fullscreen=False,
            offscreen=False, frames=None, autopilot=False, stats_path=None,
            screenshot_path=None, track_given=True) -> int:  # fmt: skip
    try:
        session = Session.open(track_path)
    except TrackError as err:
        print(err, file=sys.stderr)
        return 1
    from .window import Window

    try:
        window = Window(size=size, fullscreen=fullscreen, offscreen=offscreen,
                        title=session.title())  # fmt: skip
    except RuntimeError as err:
        print(f"gforce: cannot open a window: {err}", file=sys.stderr)
        return 1
    from .gfx.renderer import Renderer

    renderer = Renderer(window)
    ctx = GameContext(session, mode=EDITOR if mode == "edit" else RACE, size=window.size,
                      autopilot=autopilot)  # fmt: skip
    import esper

    systems = build_world(ctx, window, renderer)
    if not offscreen and frames is None:
        systems["modes"].offer_recovery()
    frame_ms: list[float] = []
    last = time.perf_counter()
    count = 0
    try:
        while not ctx.quit:
            now = time.perf_counter()
            ctx.frame_dt = min(now - last, 0.1)
            ctx.time += ctx.frame_dt
            if count:
                frame_ms.append((now - last) * 1e3)
            last = now
            esper.process()
            window.swap()
            count += 1
            if frames is not None and count >= frames:
                break
        if frames is not None:
            frame_ms.append((time.perf_counter() - last) * 1e3)
        if screenshot_path:
            window.save_screenshot(screenshot_path)
    finally:
        if stats_path:
            _write_stats(stats_path, frame_ms, ctx)
        renderer.delete()
        window.close()
    return 0


def _write_stats(path, frame_ms, ctx) -> None:
    doc = {"frame_ms": [round(v, 3) for v in frame_ms], "laps": ctx.laps,
           "events": ctx.events}  # fmt: skip
    Path(path).write_text(json.dumps(doc), encoding="utf-8")
