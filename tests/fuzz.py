"""How many examples a property test runs: a few in the suite (it must stay fast on two busy
cores), many more on demand with GFORCE_FUZZ=N (N times the long run's count)."""

from __future__ import annotations

import os

FUZZ = int(os.environ.get("GFORCE_FUZZ", "0") or 0)


def examples(in_suite: int, long_run: int) -> int:
    return long_run * FUZZ if FUZZ else in_suite
