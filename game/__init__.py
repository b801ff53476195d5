"""GForce: a racing game with a Bezier track editor."""

import os as _os

# pygame prints a banner on import; a game (and its tests) should not.
_os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
