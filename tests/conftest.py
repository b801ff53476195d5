"""Suite-wide settings."""

from gforce import medals

# Racing a track asks for its author time, which the game computes in a background process.
# The suite races many small tracks: only the tests of medals (which turn it back on) need it.
medals.set_background(False)
