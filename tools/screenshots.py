"""The screenshots in docs/screenshots/, made headless: `python tools/screenshots.py [NAME...]`.

One function per screenshot, each opening the real game offscreen at 960x540, bringing it to
the screen it shows and saving the last frame as docs/screenshots/<name>.png. The user's
folders point at a scratch folder, so no shot depends on (or touches) your own best times.
Add a shot: write a function taking (out_dir) and list it in SHOTS.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

HEADLESS = {"SDL_VIDEODRIVER": "offscreen", "PYOPENGL_PLATFORM": "egl",
            "SDL_AUDIODRIVER": "dummy", "PYGAME_HIDE_SUPPORT_PROMPT": "1"}  # fmt: skip
for _name, _value in HEADLESS.items():
    os.environ.setdefault(_name, _value)

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "screenshots"
SIZE = (960, 540)
DT = 1.0 / 60.0


def open_game(track: Path | None = None, mode=None):
    """The game in an offscreen window on `track` (the default circuit), in `mode`."""
    from gforce import resources
    from gforce.app import Game
    from gforce.document import TrackDocument
    from gforce.events import EventBus
    from gforce.state import Mode, Status

    document = TrackDocument.open(track or resources.default_track(), EventBus(), Status())
    return Game(document, mode or Mode.MENU, SIZE, offscreen=True)


def run(game, frames: int) -> None:
    for _ in range(frames):
        game.frame(DT)


def save(game, out_dir: Path, name: str) -> Path:
    """Draw one more frame and keep it as <name>.png."""
    game.frame(DT)
    path = shrink_png(game.window.save_screenshot(out_dir / f"{name}.png"))
    game.close()
    print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")
    return path


def shrink_png(path: Path, bits: int = 5) -> Path:
    """Keep `bits` per colour channel: a 960x540 frame compresses to about a third (the docs
    keep each picture under 200 KB), with no banding the eye notices on the HUD or the road."""
    import numpy as np
    import pygame

    pixels = pygame.surfarray.array3d(pygame.image.load(str(path)))
    drop = 8 - bits
    pixels = (pixels >> drop << drop) | (1 << (drop - 1))
    pygame.image.save(pygame.surfarray.make_surface(pixels.astype(np.uint8)), str(path))
    return path


def keys(game, *names: str) -> None:
    """Press keys one frame at a time, as the window would report them."""
    from gforce.intents import Key

    for name in names:
        _frame_with(game, [Key(name)])
        _frame_with(game, [])


def _frame_with(game, intents) -> None:
    """One frame with exactly these intents (the input system is skipped for it)."""
    from gforce.app import step_world

    system = game.systems["input"]
    backend, system.backend = system.backend, _Replay(intents)
    try:
        step_world(game.res, DT)
        game.window.swap()
    finally:
        system.backend = backend


class _Replay:
    def __init__(self, intents):
        self.intents = list(intents)

    def poll(self, _state):
        out, self.intents = self.intents, []
        return out


# --- the shots ----------------------------------------------------------------------------
def menu(out_dir: Path) -> Path:
    """The main menu over the default circuit."""
    game = open_game()
    run(game, 30)
    return save(game, out_dir, "menu")


def browser(out_dir: Path) -> Path:
    """The track browser, every thumbnail made (one a frame), the second track selected."""
    game = open_game()
    keys(game, "down", "down", "return", "down")  # Tracks, then the second track
    run(game, 12)
    return save(game, out_dir, "browser")


def results(out_dir: Path) -> Path:
    """The results of a sprint the autopilot drove, with its medal when medals exist."""
    from gforce import resources
    from gforce.state import Mode

    game = open_game(resources.shipped_tracks_dir() / "sprint.trk", Mode.RACE)
    game.res.settings.autopilot = True
    game.systems["menu"].restart_race()
    for _ in range(600):  # two minutes of race time at most, 0.2 s (24 physics steps) a frame
        game.frame(0.2)
        if game.res.menu.results is not None:
            break
    run(game, 4)
    return save(game, out_dir, "results")


def replay(out_dir: Path) -> Path:
    """A run the autopilot drove on the loop, watched again: paused on the orbit camera
    beside the car, the time line at the bottom."""
    from gforce import resources
    from gforce.replay import WatchReplay
    from gforce.state import Mode

    game = open_game(resources.shipped_tracks_dir() / "loop.trk", Mode.RACE)
    game.res.settings.autopilot = True
    game.systems["menu"].restart_race()
    run(game, 60 * 9)  # the countdown and six seconds of driving
    game.res.bus.send(WatchReplay())
    run(game, 60 * 7)
    keys(game, "c", "space")  # the orbit camera, paused
    game.res.view.orbit.yaw, game.res.view.orbit.pitch = 120.0, 20.0
    return save(game, out_dir, "replay")


def loop_top(out_dir: Path) -> Path:
    """The autopilot upside down at the top of the loop: the road lit as clearly as upright,
    the minimap and the HEAT bar in their corners."""
    from gforce import resources
    from gforce.state import Mode

    game = open_game(resources.shipped_tracks_dir() / "loop.trk", Mode.RACE)
    game.res.settings.autopilot = True
    game.systems["menu"].restart_race()
    for _ in range(60 * 60):  # a minute of race time at most
        game.frame(DT)
        if game.res.race.sim.car.up[1] < -0.97:
            break
    return save(game, out_dir, "loop_top")


def ghost(out_dir: Path) -> Path:
    """The ghost (translucent) beside the car early in the first lap: the best lap is the
    autopilot's, and the player, on the throttle too, has moved over to the left."""
    from gforce import resources
    from gforce.ghost import Ghost, save_ghost
    from gforce.sim import RaceSim
    from gforce.state import Mode
    from gforce.track.build import TrackGeometry
    from gforce.track.trackfile import load_track

    track = load_track(resources.default_track())
    sim = RaceSim(TrackGeometry(track), countdown=0.0, autopilot=True)
    while not sim.finished:
        sim.step()
    save_ghost(Ghost.from_lap(sim.last_lap, track))
    game = open_game(resources.default_track(), Mode.RACE)
    game.systems["menu"].restart_race()
    held = game.res.input.held
    run(game, 60 * 3)  # the countdown
    for keys_held, frames in ((("w",), 30), (("w", "a"), 30), (("w", "d"), 30), (("w",), 40)):
        held.clear()
        held.update(keys_held)
        run(game, frames)
    return save(game, out_dir, "ghost")


SHOTS = {"menu": menu, "browser": browser, "results": results, "replay": replay,
         "loop_top": loop_top, "ghost": ghost}  # fmt: skip


def main(argv: list[str]) -> int:
    names = argv or list(SHOTS)
    unknown = [n for n in names if n not in SHOTS]
    if unknown:
        print(f"unknown screenshot: {', '.join(unknown)} (known: {', '.join(SHOTS)})",
              file=sys.stderr)  # fmt: skip
        return 2
    with tempfile.TemporaryDirectory() as scratch:
        os.environ["GFORCE_DATA_DIR"] = scratch  # records, cache, config: a clean player
        OUT.mkdir(parents=True, exist_ok=True)
        for name in names:
            SHOTS[name](OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
