"""Author times and medals.

A track's author time is the autopilot's best lap on it (boosting; a circuit is driven two
laps, so a flying lap counts, as it does for the player). Gold, silver and bronze are fixed
margins over it. Every time is keyed by the track's content hash, so a renamed copy keeps its
medals and any edit of the road makes new ones.

Where a time comes from, first found first:
- the shipped tracks' times, in the package's tracks/authors.json (tools/author_times.py
  writes it), so every shipped track has medals on a fresh install;
- the user's cache, files.user_cache_dir()/authors/<hash>.json;
- otherwise `ensure_author_time(track)` computes it in a background process (the autopilot
  is pure Python: in a thread it would take the game's interpreter lock for seconds) and
  writes it to the cache; until then `author_time` is None and `computing` is True.
An autopilot that cannot finish the track gives no author time (cached as such): no medals.
"""

from __future__ import annotations

import enum
import json
import math
import threading
from collections import deque
from importlib import resources
from pathlib import Path

from gforce.files import WriteError, read_regular, user_cache_dir, write_atomic
from gforce.track.model import Track, TrackError
from gforce.track.trackfile import content_hash

FORMAT = "gforce-author-time"
SHIPPED_FORMAT = "gforce-author-times"
VERSION = 1
SHIPPED_FILE = "authors.json"  # in the gforce.tracks package
AUTHOR_LAPS = 2  # a circuit: the standing lap and a flying one
MAX_CACHE_BYTES = 64 * 1024


class Medal(enum.Enum):
    """Earned by a time within `margin` times the author time (gold is the hardest)."""

    GOLD = "gold"
    SILVER = "silver"
    BRONZE = "bronze"

    @property
    def margin(self) -> float:
        return MARGINS[self]

    @property
    def label(self) -> str:
        return self.value.upper()


MARGINS = {Medal.GOLD: 1.05, Medal.SILVER: 1.15, Medal.BRONZE: 1.30}


# --- medals from times (pure) ------------------------------------------------------------------
def medal_times_for(author: float) -> dict[Medal, float]:
    """The time each medal asks for, best medal first."""
    return {medal: author * medal.margin for medal in Medal}


def medal_for_time(author: float | None, time: float | None) -> Medal | None:
    """The best medal `time` earns against `author` (None: no author time, no time, or
    slower than bronze)."""
    if author is None or time is None or not math.isfinite(time):
        return None
    for medal, limit in medal_times_for(author).items():
        if time <= limit:
            return medal
    return None


# --- medals of a track ---------------------------------------------------------------------------
def author_time(track: Track) -> float | None:
    """The track's author time, or None while it is unknown (see `computing`) or when the
    autopilot cannot finish the track."""
    return author_time_of(content_hash(track))


def author_time_of(track_hash: str) -> float | None:
    """`author_time` for a track's content hash (cheap: for every frame)."""
    return _times.known(track_hash)


def medal_times(track: Track) -> dict[Medal, float] | None:
    author = author_time(track)
    return None if author is None else medal_times_for(author)


def medal_for(track: Track, time: float | None) -> Medal | None:
    """The medal a lap (or sprint) time earns on the track, or None."""
    return medal_for_time(author_time(track), time)


def ensure_author_time(track: Track) -> float | None:
    """The author time when known; otherwise start computing it in the background (once per
    track content) and return None. Call it when a track is saved or raced."""
    key = content_hash(track)
    if _times.has(key):
        return _times.known(key)
    _computer.submit(key, track)
    return None


def set_background(enabled: bool) -> None:
    """Whether `ensure_author_time` may start computing (the test suite turns it off, so
    every raced test track does not cost a process)."""
    _computer.enabled = enabled


def computing(track: Track) -> bool:
    """True while the track's author time is being computed (or waits its turn)."""
    return _computer.busy_with(content_hash(track))


def compute_author_time(track: Track) -> float | None:
    """The autopilot's best lap, driven here and now (seconds of CPU for a long track)."""
    from gforce.drive import default_time_limit
    from gforce.sim import DT, RaceSim
    from gforce.track.build import TrackGeometry

    try:
        geom = TrackGeometry(track)
        laps = AUTHOR_LAPS if geom.closed else 1
        sim = RaceSim(geom, laps=laps, countdown=0.0, autopilot=True, boost=True)
    except (TrackError, MemoryError):
        return None
    limit = default_time_limit(geom.length, laps)
    while not sim.finished and sim.steps * DT < limit:
        sim.step()
    if not sim.finished:
        return None
    return min(lap.time for lap in sim.race.laps)


# --- where times are kept ------------------------------------------------------------------------
def cache_path(key: str) -> Path:
    return user_cache_dir() / "authors" / f"{key}.json"


def shipped_times_path() -> Path:
    return Path(str(resources.files("gforce.tracks"))) / SHIPPED_FILE


class _Times:
    """Known author times by content hash: the shipped file, then the cache, then computed.
    A value of None is known too: the autopilot could not finish."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._known: dict[str, float | None] = {}
        self._shipped: dict[str, float] | None = None
        self._looked: set[str] = set()  # cache files read (or found missing) this session

    def reset(self) -> None:
        """Forget everything (tests change the cache folder)."""
        with self._lock:
            self._known.clear()
            self._shipped = None
            self._looked.clear()

    def has(self, key: str) -> bool:
        self._look(key)
        return key in self._known

    def known(self, key: str) -> float | None:
        self._look(key)
        return self._known.get(key)

    def remember(self, key: str, value: float | None) -> str | None:
        """Keep a computed time and write it to the cache; the one-line failure, or None."""
        with self._lock:
            self._known[key] = value
        doc = {"format": FORMAT, "version": VERSION, "track_hash": key, "author_time": value}
        try:
            write_atomic(cache_path(key), json.dumps(doc) + "\n")
        except WriteError as err:
            return f"author time not cached: {err.reason}"
        return None

    def forget_for_now(self, key: str) -> None:
        """No time this session (the computation failed), and nothing written."""
        with self._lock:
            self._known[key] = None

    def _look(self, key: str) -> None:
        if key in self._known or key in self._looked:
            return
        with self._lock:
            if self._shipped is None:
                self._shipped = read_shipped_times()
            if key in self._shipped:
                self._known[key] = self._shipped[key]
            else:
                found = _read_cache(key)
                if found is not None:
                    self._known[key] = found[0]
            self._looked.add(key)


def read_shipped_times(path: Path | None = None) -> dict[str, float]:
    """{content hash: author time} of the shipped tracks; empty when the file is missing or
    damaged (their times are then computed like any other track's)."""
    try:
        doc = json.loads(read_regular(path or shipped_times_path(), 1024 * 1024))
        if doc.get("format") != SHIPPED_FORMAT or doc.get("version") != VERSION:
            return {}
        return {str(key): _time(entry["author_time"]) for key, entry in doc["times"].items()}
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return {}


def _read_cache(key: str) -> tuple[float | None] | None:
    """(time or None,) from the cache file, or None when there is no usable one."""
    try:
        doc = json.loads(read_regular(cache_path(key), MAX_CACHE_BYTES))
        if doc.get("format") != FORMAT or doc.get("version") != VERSION:
            return None
        if doc.get("track_hash") != key:
            return None
        value = doc["author_time"]
        return (None if value is None else _time(value),)
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None


def _time(value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError("not a time")
    t = float(value)
    if not math.isfinite(t) or t <= 0.0:
        raise ValueError("not a time")
    return t


# --- computing in the background ---------------------------------------------------------------
def _compute_in_process(track: Track) -> float | None:
    """compute_author_time in a child process (spawned: no copy of the game's window, GL
    context or threads), waited for by the calling thread."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(track, send), daemon=True,
                        name="gforce-author-time")  # fmt: skip
    child.start()
    send.close()
    try:
        value = receive.recv()
    except EOFError:  # the child died (killed, out of memory): nothing to cache
        raise RuntimeError("the author time's process ended without an answer") from None
    finally:
        receive.close()
        child.join()
    return value if isinstance(value, float) else None


def _child(track: Track, send) -> None:
    try:
        send.send(compute_author_time(track))
    finally:
        send.close()


class _Computer:
    """One background thread computing queued author times one after another (the game keeps
    the other core). `run` computes one track's time (a child process by default)."""

    def __init__(self, times: _Times) -> None:
        self.times = times
        self.run = _compute_in_process
        self.enabled = True
        self.problem: str | None = None  # the last cache write that failed, one line
        self._lock = threading.Lock()
        self._queue: deque[tuple[str, Track]] = deque()
        self._pending: set[str] = set()
        self._thread: threading.Thread | None = None

    def submit(self, key: str, track: Track) -> None:
        with self._lock:
            if key in self._pending or not self.enabled:
                return
            self._pending.add(key)
            self._queue.append((key, track.copy()))  # the editor may change the original
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._work, daemon=True,
                                                name="gforce-author-times")  # fmt: skip
                self._thread.start()

    def busy_with(self, key: str) -> bool:
        with self._lock:
            return key in self._pending

    def wait(self, timeout: float | None = None) -> bool:
        """Until the queue is done (tools and tests); False on timeout."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
            return not thread.is_alive()
        return True

    def _work(self) -> None:
        while True:
            with self._lock:
                if not self._queue:
                    self._thread = None
                    return
                key, track = self._queue.popleft()
            try:
                problem = self.times.remember(key, self.run(track))
            except Exception:  # noqa: BLE001 - a failed computation: no medals, never a crash
                problem = None
                self.times.forget_for_now(key)
            with self._lock:
                self._pending.discard(key)
                if problem:
                    self.problem = problem


_times = _Times()
_computer = _Computer(_times)
