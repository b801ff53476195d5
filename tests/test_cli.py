"""The command line as a user meets it: exit codes, one-line errors, exports, the launcher.

A few tests start `gforce` as a program; the rest call its entry point (gforce.cli:main, what
the `gforce` script runs) in this process, which is the same code without a second start-up."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from gforce import cli
from tests import disk_faults
from tests.disk_faults import FAULTS, temp_files

ROOT = Path(__file__).resolve().parent.parent
TRACKS = sorted((ROOT / "tracks").glob("*.trk"))
disk = disk_faults.disk  # a fixture: a small tmpfs that can be filled or made read-only


def gforce(*args, env=None, cwd=ROOT):
    full_env = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "gforce", *args], capture_output=True, text=True,
                          env=full_env, cwd=cwd, timeout=120)  # fmt: skip


def test_check_accepts_every_shipped_track():
    assert len(TRACKS) >= 5
    res = gforce("check", *map(str, TRACKS))
    assert res.returncode == 0, res.stderr
    assert res.stdout.count(": ok") == len(TRACKS)


def test_check_reports_one_line_and_exit_1_for_a_broken_file(tmp_path, capsys):
    doc = json.loads((ROOT / "tracks" / "sprint.trk").read_text())
    doc["points"][3]["width"] = -3
    bad = tmp_path / "bad.trk"
    bad.write_text(json.dumps(doc))
    assert cli.main(["check", str(bad)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"{bad}: points[3].width: must be between 1 and 200, got -3"]


def test_check_names_a_missing_file(tmp_path, capsys):
    assert cli.main(["check", str(tmp_path / "nope.trk")]) == 1
    err = capsys.readouterr().err
    assert str(tmp_path / "nope.trk") in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("name", ["two\nlines.trk", "red\x1b[31m.trk", b"\xff\xfe.trk"],
                         ids=["newline", "escape", "not-utf8"])
def test_check_prints_hostile_file_names_as_one_safe_line(tmp_path, name):
    folder = os.fsencode(tmp_path)
    path = os.path.join(folder, name if isinstance(name, bytes) else os.fsencode(name))
    with open(path, "wb") as f:
        f.write(b"{}")
    res = subprocess.run([sys.executable, "-m", "gforce", "check", path], capture_output=True,
                         timeout=60)  # fmt: skip
    assert res.returncode == 1
    err = res.stderr.decode("utf-8")  # decodable: no raw bytes reach the terminal
    assert err.count("\n") == 1 and "\x1b" not in err and "Traceback" not in err
    assert "\\n" in err or "\\x1b" in err or "\\xff" in err  # shown escaped


@pytest.mark.parametrize("argv", [["check"], ["frobnicate"], ["drive", "x.trk", "--laps", "zero"],
                                  ["--size", "10x10"], ["--frames", "0"], ["--fullscreen", "-x"]])
def test_usage_errors_exit_2(argv, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: gforce") and "Traceback" not in err


def test_version_comes_from_the_package_metadata():
    from importlib.metadata import version

    res = gforce("--version")
    assert res.returncode == 0 and res.stdout.strip() == f"gforce {version('gforce')}"


@pytest.mark.parametrize("argv, mode, track, size, frames", [
    ([], "menu", None, None, None),  # no track: the main menu; no --size: the saved size
    (["--size", "800x600"], "menu", None, (800, 600), None),
    (["--offscreen", "--frames", "3"], "menu", None, None, 3),
    (["play", "--frames", "3"], "play", None, None, 3),  # `play`: straight into the race
    (["my track.trk", "--size", "640x360"], "play", "my track.trk", (640, 360), None),
    (["edit", "x.trk", "--frames", "2"], "edit", "x.trk", None, 2),
])  # fmt: skip
def test_window_options_work_without_a_command(monkeypatch, argv, mode, track, size, frames):
    seen = []
    monkeypatch.setattr(cli, "cmd_window", lambda args, m: seen.append((args, m)) or 0)
    assert cli.main(argv) == 0
    (args, got_mode), = seen
    assert (got_mode, args.track, args.size, args.frames) == (mode, track, size, frames)


def test_a_track_given_first_is_raced(tmp_path):
    shot = tmp_path / "shot.png"
    res = gforce(str(ROOT / "tracks" / "sprint.trk"), "--offscreen", "--size", "320x240",
                 "--frames", "2", "--screenshot", str(shot),
                 env={"SDL_VIDEODRIVER": "offscreen", "PYOPENGL_PLATFORM": "egl",
                      "SDL_AUDIODRIVER": "dummy", "GFORCE_DATA_DIR": str(tmp_path)})  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert shot.read_bytes().startswith(b"\x89PNG")


def test_a_missing_track_without_a_command_is_one_line_and_exit_1(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GFORCE_DATA_DIR", str(tmp_path))
    assert cli.main(["nowhere.trk", "--offscreen", "--frames", "1"]) == 1
    assert capsys.readouterr().err.strip().splitlines() == ["nowhere.trk: no such file"]


def test_headless_commands_never_load_pygame_or_opengl():
    track = str(ROOT / "tracks" / "sprint.trk")
    probe = (f"import sys; from gforce.cli import main; code = main(['check', {track!r}]);"
             "print(code, 'pygame' in sys.modules, 'OpenGL' in sys.modules)")  # fmt: skip
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=120)  # fmt: skip
    assert res.stdout.split()[-3:] == ["0", "False", "False"], res.stderr


def test_export_writes_all_three_formats_that_an_outside_checker_accepts(tmp_path):
    outs = []
    # A circuit with a loop and an open track (each shipped track's mesh is checked in
    # tests/test_shipped_tracks.py); the entry point runs in this process.
    for track in (t for t in TRACKS if t.stem in ("loop", "spiral")):
        for suffix in (".obj", ".glb", ".json"):
            out = tmp_path / f"{track.stem}{suffix}"
            assert cli.main(["export", str(track), "-o", str(out)]) == 0
            outs.append(str(out))
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "check_exports.py"), *outs],
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr


def test_export_to_an_unknown_format_is_a_usage_error(tmp_path, capsys):
    assert cli.main(["export", str(TRACKS[0]), "-o", str(tmp_path / "x.stl")]) == 2
    assert not (tmp_path / "x.stl").exists() and ".stl" in capsys.readouterr().err


def exec_argv(entry: Path, file: str | None = None, group: str = "Desktop Entry") -> list[str]:
    """The command of a menu entry (or of its action's `group`), read as the Desktop Entry spec
    says (independently of the code that wrote it): string escapes first, then double-quoted
    arguments, then the field code %f (the file opened; gone when there is none), then %%."""
    lines = entry.read_text("utf-8").splitlines()
    start = lines.index(f"[{group}]")
    line = next(x for x in lines[start:] if x.startswith("Exec="))
    value, i, unescaped = line[5:], 0, []
    string_escapes = {"s": " ", "n": "\n", "t": "\t", "r": "\r", "\\": "\\"}
    while i < len(value):
        if value[i] == "\\" and i + 1 < len(value) and value[i + 1] in string_escapes:
            unescaped.append(string_escapes[value[i + 1]])
            i += 2
        else:
            unescaped.append(value[i])
            i += 1
    text, argv, arg, quoted, i = "".join(unescaped), [], None, False, 0
    while i < len(text):
        c = text[i]
        if quoted:
            if c == "\\" and text[i + 1] in '"`$\\':
                arg += text[i + 1]
                i += 1
            elif c == '"':
                quoted = False
            else:
                arg += c
        elif c == " ":
            if arg is not None:
                argv.append(arg)
            arg = None
        elif c == '"':
            quoted, arg = True, arg or ""
        else:
            arg = (arg or "") + c
        i += 1
    assert not quoted, f"unterminated quote in {line!r}"
    if arg is not None:
        argv.append(arg)
    argv = [file if a == "%f" else a for a in argv]
    return [a.replace("%%", "%") for a in argv if a is not None]


def validate_entry(entry: Path) -> None:
    validator = shutil.which("desktop-file-validate")
    if validator is None and not os.environ.get("CI"):
        pytest.skip("desktop-file-validate is not installed here (CI installs it)")
    assert validator, "CI must install desktop-file-utils"
    res = subprocess.run([validator, str(entry)], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_install_desktop_writes_a_valid_entry_and_uninstall_removes_it(tmp_path):
    env = {"XDG_DATA_HOME": str(tmp_path)}
    assert gforce("install-desktop", env=env).returncode == 0
    entry = tmp_path / "applications" / "gforce.desktop"
    icon = tmp_path / "icons" / "hicolor" / "256x256" / "apps" / "gforce.png"
    assert entry.exists() and icon.read_bytes().startswith(b"\x89PNG")
    command = exec_argv(entry)
    assert Path(command[0]).exists()
    # the menu entry's command starts the game (here headless, for a few frames)
    started = subprocess.run(
        [*command, "play", str(ROOT / "tracks" / "default.trk"), "--offscreen", "--frames", "3"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
        env=dict(os.environ, SDL_VIDEODRIVER="offscreen", PYOPENGL_PLATFORM="egl",
                 SDL_AUDIODRIVER="dummy", GFORCE_DATA_DIR=str(tmp_path / "data"),
                 PYTHONPATH=str(ROOT)),
    )  # fmt: skip
    assert started.returncode == 0, started.stderr
    validate_entry(entry)
    assert gforce("install-desktop", "--uninstall", env=env).returncode == 0
    assert not entry.exists() and not icon.exists()


@pytest.mark.skipif(os.name != "posix", reason="a shell launcher")
def test_a_menu_entry_for_an_install_path_with_spaces_and_quotes_is_valid_and_starts(tmp_path):
    from gforce.desktop import desktop_entry
    from gforce.files import write_atomic

    folder = tmp_path / "My Games (x86)" / "it's 100% \"$HOME\" `here` \\ there"
    folder.mkdir(parents=True)
    launcher = folder / "gforce"
    launcher.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m gforce "$@"\n')
    launcher.chmod(0o755)
    entry = write_atomic(tmp_path / "applications" / "gforce.desktop",
                         desktop_entry([str(launcher), "--size", "800x600"]))  # fmt: skip
    validate_entry(entry)
    command = exec_argv(entry)
    assert command == [str(launcher), "--size", "800x600"]
    res = subprocess.run([command[0], "--version"], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and res.stdout.startswith("gforce"), res.stderr


def test_a_relative_xdg_data_home_is_ignored(tmp_path):
    """The XDG base directory spec: relative paths are invalid and must be ignored."""
    env = {"XDG_DATA_HOME": "relative/share", "HOME": str(tmp_path / "home")}
    res = gforce("install-desktop", env=env, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "home" / ".local" / "share" / "applications" / "gforce.desktop").exists()
    assert not (tmp_path / "relative").exists()


@pytest.mark.skipif(os.name != "posix", reason="tmpfs")
@pytest.mark.parametrize("fault", FAULTS)
def test_install_desktop_on_a_full_disk_or_read_only_folder_is_one_line(disk, fault):
    env = {"XDG_DATA_HOME": str(disk.folder)}
    assert gforce("install-desktop", env=env).returncode == 0
    entry = disk.folder / "applications" / "gforce.desktop"
    icon = disk.folder / "icons" / "hicolor" / "256x256" / "apps" / "gforce.png"
    before = entry.read_bytes(), icon.read_bytes()
    disk.fail(fault)
    res = gforce("install-desktop", env=env)
    reason = "no space left on the disk" if fault == "full disk" else "the folder is read-only"
    assert res.returncode == 1 and res.stderr == f"{icon}: cannot write: {reason}\n"
    assert (entry.read_bytes(), icon.read_bytes()) == before
    assert temp_files(disk.folder) == []


def test_installed_wheel_carries_tracks_and_shaders_under_gforce_only(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w",
         str(tmp_path / "dist"), str(ROOT)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    wheel = next((tmp_path / "dist").glob("gforce-*.whl"))
    site = tmp_path / "site"
    names = zipfile.ZipFile(wheel).namelist()
    top = {name.split("/")[0] for name in names}
    assert all(name.startswith("gforce") for name in top), sorted(top)
    assert "gforce/systems/regen.py" in names and "gforce/editor/commands.py" in names
    zipfile.ZipFile(wheel).extractall(site)
    probe = (
        "import gforce.resources as r;"
        "print(r.default_track().is_file(), len(r.shipped_tracks()),"
        f" 'void main' in r.shader_source('track.vert'), r.__file__.startswith({str(site)!r}))"
    )
    env = dict(os.environ, PYTHONPATH=str(site))
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         cwd=tmp_path, env=env, timeout=60)  # fmt: skip
    assert out.stdout.split() == ["True", str(len(TRACKS)), "True", "True"], out.stderr
