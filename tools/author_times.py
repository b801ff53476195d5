"""Write tracks/authors.json: the author time of every shipped track, keyed by content hash.

The game reads it before the user's cache, so the shipped tracks have medals on a fresh
install without driving them first. Run it after changing a shipped track or the physics:

    python tools/author_times.py          # rewrite tracks/authors.json
    python tools/author_times.py --check  # exit 1 when a shipped track has no current time
"""

from __future__ import annotations

import argparse
import json
import sys

from gforce import resources
from gforce.drive import clock
from gforce.files import write_atomic
from gforce.medals import (
    SHIPPED_FORMAT,
    VERSION,
    compute_author_time,
    read_shipped_times,
    shipped_times_path,
)
from gforce.track.trackfile import content_hash, load_track


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only check the file is current")
    args = ap.parse_args(argv)
    tracks = [(path, load_track(path)) for path in resources.shipped_tracks()]
    if args.check:
        known = read_shipped_times()
        missing = [p.name for p, t in tracks if content_hash(t) not in known]
        for name in missing:
            print(f"{name}: no author time in {shipped_times_path().name}", file=sys.stderr)
        return 1 if missing else 0
    times = {}
    for path, track in tracks:
        value = compute_author_time(track)
        if value is None:
            print(f"{path.name}: the autopilot does not finish it: no author time",
                  file=sys.stderr)  # fmt: skip
            continue
        times[content_hash(track)] = {"track": path.name, "author_time": value}
        print(f"{path.name}: {clock(value)}")
    doc = {"format": SHIPPED_FORMAT, "version": VERSION, "times": times}
    write_atomic(shipped_times_path(), json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
