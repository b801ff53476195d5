"""The real game launched headless from the command line: its first frames show sky, road and
car where they belong, the editor shows the track, --stats and --screenshot write their files,
and a broken file or a missing display is one line and exit 1.

Two launches in all (race and editor, a few frames each); the error paths run `gforce`'s own
entry point in this process, since they end before any window opens.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gforce import cli

ROOT = Path(__file__).resolve().parent.parent
FRAMES = 3  # the chase camera starts behind the car: the first frame already shows it all


def run_game(tmp_path, *args):
    env = dict(os.environ, SDL_VIDEODRIVER="offscreen", PYOPENGL_PLATFORM="egl",
               SDL_AUDIODRIVER="dummy", GFORCE_DATA_DIR=str(tmp_path / "data"))  # fmt: skip
    return subprocess.run([sys.executable, "-m", "gforce", *args], env=env, cwd=ROOT,
                          capture_output=True, text=True, timeout=300)  # fmt: skip


def load_png(path: Path) -> np.ndarray:
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    surface = pygame.image.load(str(path))
    return pygame.surfarray.array3d(surface).transpose(1, 0, 2).astype(int)  # (H, W, 3)


@pytest.fixture(scope="module")
def default_frame(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("frame")
    shot, stats = tmp / "frame.png", tmp / "stats.json"
    res = run_game(tmp, "play", "tracks/default.trk", "--offscreen", "--size", "640x360",
                   "--frames", str(FRAMES), "--stats", str(stats),
                   "--screenshot", str(shot))  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""  # no warnings, no driver noise
    return load_png(shot), json.loads(stats.read_text())


def test_sky_is_at_the_top(default_frame):
    img, _ = default_frame
    top = img[5:40, 200:440].reshape(-1, 3).mean(axis=0)
    assert top[2] > top[0] + 30 and top[2] > 150  # blue sky, not the clear colour or black


def test_road_is_grey_below_the_car(default_frame):
    img, _ = default_frame
    h, w, _ = img.shape
    patch = img[int(h * 0.9) :, int(w * 0.3) : int(w * 0.45)].reshape(-1, 3)
    spread = patch.max(axis=1) - patch.min(axis=1)
    grey = (spread < 25) & (patch.mean(axis=1) > 30) & (patch.mean(axis=1) < 170)
    assert grey.mean() > 0.5  # asphalt: neutral grey, neither sky nor grass


def test_red_car_is_in_the_lower_middle(default_frame):
    img, _ = default_frame
    h, w, _ = img.shape
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    red = (r > 120) & (r > g + 60) & (r > b + 60)
    ys, xs = np.nonzero(red[int(h * 0.4) :, int(w * 0.3) : int(w * 0.7)])
    assert len(xs) > 300
    assert abs(xs.mean() + w * 0.3 - w / 2) < w * 0.08  # centred behind the chase camera


def test_stats_file_has_one_time_per_frame(default_frame):
    _, stats = default_frame
    assert set(stats) >= {"frame_ms", "laps", "events"}
    assert len(stats["frame_ms"]) == FRAMES and all(v > 0 for v in stats["frame_ms"])


def test_editor_mode_opens_and_shows_the_track(tmp_path):
    shot = tmp_path / "editor.png"
    res = run_game(tmp_path, "edit", "tracks/loop.trk", "--offscreen", "--size", "640x360",
                   "--frames", "2", "--screenshot", str(shot))  # fmt: skip
    assert res.returncode == 0, res.stderr
    img = load_png(shot)
    yellow = (img[..., 0] > 200) & (img[..., 1] > 170) & (img[..., 2] < 90)  # joint markers
    assert yellow.sum() > 50


def test_a_broken_track_is_one_line_and_exit_1(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path / "data"))
    bad = tmp_path / "bad.trk"
    bad.write_text("{not json")
    assert cli.main(["play", str(bad), "--offscreen", "--frames", "1"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and str(bad) in err


def test_no_display_is_one_line_and_exit_1(tmp_path, capsys, monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    monkeypatch.setattr(sys, "platform", "linux")
    assert cli.main([]) == 1
    assert capsys.readouterr().err.strip().splitlines() == [
        "gforce: cannot open a window: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
        "--offscreen runs headless"
    ]


def test_a_screenshot_that_cannot_be_written_is_one_line_and_exit_1(tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the folder should be")
    res = run_game(tmp_path, "play", "tracks/sprint.trk", "--offscreen", "--size", "320x180",
                   "--frames", "1", "--screenshot", str(blocker / "shot.png"))  # fmt: skip
    assert res.returncode == 1
    lines = [ln for ln in res.stderr.splitlines() if "no sound" not in ln]
    assert len(lines) == 1 and "shot.png" in lines[0] and "Traceback" not in res.stderr
