"""Suite-wide settings."""

from gforce import medals

# Racing a track asks for its author time, which the game computes in a background process.
# The suite races many small tracks: only the tests of medals (which turn it back on) need it.
medals.set_background(False)

import os  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402

# Compile every module once for the whole run: with PYTHONDONTWRITEBYTECODE set, each xdist
# worker would rewrite every test module's asserts again, and each game the tests launch in
# a subprocess would compile the whole package again (seconds of CPU each time).
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

# The game's files (tracks, best times, autosaves, settings, caches) go to a folder of this
# run, never the user's, unless a test sets its own; each xdist worker makes its own.
os.environ.setdefault("GFORCE_DATA_DIR", tempfile.mkdtemp(prefix="gforce-test-data-"))
# Caches (textures, thumbnails, author times) are shared by the worker's tests, even those
# with a data folder of their own: each game a test launches would otherwise make the road
# textures again (a second of numpy). A test of a cache sets its own GFORCE_CACHE_DIR.
os.environ.setdefault("GFORCE_CACHE_DIR", tempfile.mkdtemp(prefix="gforce-test-cache-"))
