"""The `gforce` command line. Exit codes: 0 success, 1 bad input, 2 usage error.

Heavy modules (pygame, OpenGL) are imported only by the commands that open a window, so
`check`, `export` and `drive` run headless and start fast.
"""

from __future__ import annotations

import argparse
import sys
from importlib import metadata
from pathlib import Path

from . import resources
from .files import WriteError, display_name


class UsageError(Exception):
    pass


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1280x720, got {text!r}") from None
    if not (160 <= w <= 16384 and 120 <= h <= 16384):
        raise argparse.ArgumentTypeError(f"size {w}x{h} is out of range")
    return w, h


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of at least 1, got {value}")
    return value


def _window_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("track", nargs="?", help="track file (default: the default circuit)")
    p.add_argument("--size", type=_size, metavar="WxH",
                   help="window size (default: the size saved in the settings)")  # fmt: skip
    p.add_argument("--fullscreen", action="store_true")
    p.add_argument("--offscreen", action="store_true", help="no visible window (tests)")
    p.add_argument("--frames", type=_positive, metavar="N", help="quit after N frames")
    p.add_argument("--autopilot", action="store_true", help="the autopilot drives")
    p.add_argument("--stats", metavar="FILE", help="write frame times and laps as JSON")
    p.add_argument("--screenshot", metavar="FILE", help="save the last frame as PNG")


COMMANDS = ("play", "edit", "check", "export", "drive", "apply", "replay", "install-desktop")
TOP_LEVEL_FLAGS = ("-h", "--help", "--version")


def version() -> str:
    """The installed package's version (from its metadata, so it never disagrees with pip)."""
    try:
        return metadata.version("gforce")
    except metadata.PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="gforce",
        usage="%(prog)s [TRACK] [window options]\n       %(prog)s COMMAND ...",
        description="GForce: build Bezier race tracks and race them against the clock.",
        epilog="With no command, gforce races: `gforce [TRACK] [window options]` is "
        "`gforce play [TRACK] [window options]` (see `gforce play --help`).",
    )
    ap.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", prog="gforce")
    _window_options(sub.add_parser("play", help="race a track in the window (the default)"))
    _window_options(sub.add_parser("edit", help="open a track in the editor"))
    p = sub.add_parser("check", help="validate track files")
    p.add_argument("tracks", nargs="+", metavar="TRACK")
    p = sub.add_parser("export", help="write a track's mesh (.obj, .glb) or centre line (.json)")
    p.add_argument("track", metavar="TRACK")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    p = sub.add_parser("drive", help="the autopilot races a track headless")
    p.add_argument("track", metavar="TRACK")
    p.add_argument("--laps", type=_positive, default=1, metavar="N")
    p.add_argument("--boost", action="store_true")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--trace", metavar="FILE", help="write every physics step as CSV")
    p.add_argument("--ghost", metavar="FILE",
                   help="drive a ghost's lap again instead (it must belong to TRACK)")
    p = sub.add_parser("apply", help="run a script of editor commands on a track headless")
    p.add_argument("track", metavar="TRACK", help="a track file, or `new` for the new track")
    p.add_argument("script", metavar="SCRIPT", help="one JSON command per line")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    p = sub.add_parser("replay", help="watch a saved replay in the window")
    p.add_argument("file", metavar="FILE", help="a .replay file (it carries its track)")
    p.add_argument("--size", type=_size, metavar="WxH")
    p.add_argument("--fullscreen", action="store_true")
    p.add_argument("--offscreen", action="store_true", help="no visible window (tests)")
    p.add_argument("--frames", type=_positive, metavar="N", help="quit after N frames")
    p.add_argument("--stats", metavar="FILE", help="write frame times as JSON")
    p.add_argument("--screenshot", metavar="FILE", help="save the last frame as PNG")
    p = sub.add_parser("install-desktop", help="add GForce to the desktop menu")
    p.add_argument("--uninstall", action="store_true", help="remove the menu entry and icon")
    return ap


def with_default_command(argv: list[str]) -> list[str]:
    """`play` when no command is given: nothing, window options first, or a track file first.

    A first word that is neither a command nor a track (no .trk suffix, no such file) stays
    as it is, so argparse reports it as an unknown command (exit 2) rather than a missing file.
    """
    if not argv:
        return ["play"]
    first = argv[0]
    if first in COMMANDS or first in TOP_LEVEL_FLAGS:
        return argv
    if first.startswith("-") or first.lower().endswith(".trk") or Path(first).is_file():
        return ["play", *argv]
    return argv


def say(text: str, stream=None) -> None:
    """Print one line with control characters and undecodable bytes escaped: file names come
    from the user and must not move the terminal's cursor or break the encoding."""
    print(display_name(text), file=stream or sys.stdout)


def cmd_check(paths: list[str]) -> int:
    from .track.build import TrackGeometry
    from .track.model import TrackError
    from .track.trackfile import load_track_with_warnings
    from .track.verify import check_track

    bad = 0
    for path in paths:
        try:
            track, warnings = load_track_with_warnings(path)  # its errors name the file
        except TrackError as err:
            problems = [str(err)]
        except MemoryError:
            problems = [f"{path}: too big to load: out of memory"]
        else:
            for w in warnings:
                say(f"warning: {w}", sys.stderr)
            try:
                geom = TrackGeometry(track)
                problems = [f"{path}: {p}" for p in check_track(geom)]
            except TrackError as err:
                problems = [f"{path}: {err}"]
            except MemoryError:  # the budget should prevent it; one line all the same
                problems = [f"{path}: too big to build: out of memory"]
        if problems:
            bad += 1
            for p in problems:
                say(p, sys.stderr)
        else:
            kind = "circuit" if track.closed else "point-to-point"
            say(f"{path}: ok ({track.name!r}, {kind}, {geom.length:.0f} m, "
                f"{len(track.segments)} segments)")  # fmt: skip
    return 1 if bad else 0


def cmd_export(track_path: str, out: str) -> int:
    from .track.build import TrackGeometry
    from .track.export import export_track
    from .track.model import TrackError
    from .track.trackfile import load_track

    if Path(out).suffix.lower() not in (".obj", ".glb", ".json"):
        raise UsageError(f"unknown export format for {out!r}: use .obj, .glb or .json")
    try:
        geom = TrackGeometry(load_track(track_path))
        export_track(geom, out)
    except TrackError as err:
        msg = str(err)
        say(msg if msg.startswith(track_path) else f"{track_path}: {msg}", sys.stderr)
        return 1
    except MemoryError:
        say(f"{track_path}: too big to export: out of memory", sys.stderr)
        return 1
    except OSError as err:  # a WriteError names the file and the reason in one line
        say(str(err) if isinstance(err, WriteError) else f"{out}: cannot write: "
            f"{err.strerror or err}", sys.stderr)  # fmt: skip
        return 1
    return 0


def cmd_apply(track: str, script: str, out: str) -> int:
    from .editor.script import ScriptError, apply_script

    try:
        apply_script(track, script, out)
    except ScriptError as err:
        say(str(err), sys.stderr)
        return 1
    return 0


def cmd_window(args: argparse.Namespace, mode: str) -> int:
    """mode "menu": a plain `gforce` (no command, no track) opens the main menu over the
    track raced last; "play" and "edit" go straight into the race or the editor."""
    from .app import run_app

    track = args.track or str(resources.default_track())
    if mode == "menu":
        from .catalog import last_track

        track = str(last_track() or track)
    return run_app(
        track_path=track,
        mode=mode,
        size=args.size,
        fullscreen=args.fullscreen,
        offscreen=args.offscreen,
        frames=args.frames,
        autopilot=args.autopilot,
        stats_path=args.stats,
        screenshot_path=args.screenshot,
    )


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    explicit = bool(argv) and argv[0] in COMMANDS  # `gforce play` races; a bare `gforce`: menu
    argv = with_default_command(argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 2 for usage errors, 0 for --help
        return int(exc.code or 0)
    try:
        if args.command == "check":
            return cmd_check(args.tracks)
        if args.command == "export":
            return cmd_export(args.track, args.output)
        if args.command == "drive":
            from .drive import run_drive

            if args.ghost is not None:
                from .drive import run_ghost

                return run_ghost(args.track, args.ghost, json_out=args.json)
            return run_drive(args.track, laps=args.laps, boost=args.boost, json_out=args.json,
                             trace_path=args.trace)  # fmt: skip
        if args.command == "apply":
            return cmd_apply(args.track, args.script, args.output)
        if args.command == "replay":
            from .app import run_app

            return run_app(None, size=args.size, fullscreen=args.fullscreen,
                           offscreen=args.offscreen, frames=args.frames, stats_path=args.stats,
                           screenshot_path=args.screenshot, replay_path=args.file)  # fmt: skip
        if args.command == "install-desktop":
            from .desktop import install, uninstall

            return uninstall() if args.uninstall else install()
        menu = args.command == "play" and not explicit and args.track is None
        return cmd_window(args, "menu" if menu else args.command or "play")
    except UsageError as err:
        parser.print_usage(sys.stderr)
        say(f"gforce: error: {err}", sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
