"""Fit a line of text into a width: shrink the font down to a floor, then (where allowed) wrap
onto two lines, then elide with "…".

Pure arithmetic on glyph advances: the caller passes `advances(text, px)`, the width of each
character at a pixel size, from the same font metrics it draws with, so what is measured here
is what is drawn.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

ELLIPSIS = "…"
Advances = Callable[[str, int], np.ndarray]  # (len(text),) pixel advances at a size


@dataclass(frozen=True)
class Fitted:
    px: int  # the pixel size to draw at
    lines: tuple[str, ...]  # one or two lines, each at most the width at that size


def fit_text(text: str, width: float, px: int, floor_px: int, advances: Advances,
             max_lines: int = 1, elide: str = "end") -> Fitted:  # fmt: skip
    """The largest size from px down to floor_px at which `text` fits `width` on one line;
    at the floor, two balanced lines when max_lines is 2; whatever still does not fit is
    elided at its end (elide="end") or in its middle ("middle", which keeps the start and
    the end of a name in view)."""
    floor_px = min(floor_px, px)
    if not text or _width(text, px, advances) <= width:
        return Fitted(px, (text,))
    # Widths scale about linearly with the size: start from that guess, then step down.
    size = max(floor_px, min(px - 1, int(px * width / _width(text, px, advances))))
    while size > floor_px and _width(text, size, advances) > width:
        size -= 1
    while size + 1 < px and _width(text, size + 1, advances) <= width:
        size += 1  # hinting: a guess one too small
    adv = advances(text, size)
    if adv.sum() <= width:
        return Fitted(size, (text,))
    ell = float(advances(ELLIPSIS, size).sum())
    if max_lines < 2:
        return Fitted(size, (_elide(text, adv, width, ell, elide),))
    return Fitted(size, _two_lines(text, adv, width, ell))


def _width(text: str, px: int, advances: Advances) -> float:
    return float(advances(text, px).sum())


def _two_lines(text: str, adv: np.ndarray, width: float, ell: float) -> tuple[str, str]:
    """Break at the space that balances the lines best; if no break lets both fit, fill the
    first line (at a space, or mid-word when its first word alone is too wide) and elide the
    second."""
    cum = np.concatenate(([0.0], np.cumsum(adv)))
    spaces = np.flatnonzero(np.array(list(text)) == " ")
    first = cum[spaces]  # width of text[:i]
    second = cum[-1] - cum[spaces + 1]  # width of text[i + 1:]
    both = (first <= width) & (second <= width)
    if both.any():
        i = int(spaces[both][np.argmin(np.maximum(first, second)[both])])
        return text[:i], text[i + 1 :]
    fits = spaces[first <= width]
    if len(fits):
        i = int(fits[-1])
        line1, rest = text[:i], text[i + 1 :]
        rest_adv = adv[i + 1 :]
    else:
        i = max(1, int(np.searchsorted(cum, width, side="right")) - 1)
        line1, rest, rest_adv = text[:i], text[i:], adv[i:]
    return line1, _elide(rest, rest_adv, width, ell, "end")


def _elide(text: str, adv: np.ndarray, width: float, ell: float, where: str) -> str:
    """text cut to fit `width` with an ellipsis, at its end or in its middle."""
    if adv.sum() <= width:
        return text
    budget = width - ell
    cum = np.cumsum(adv)
    if where == "middle":
        head = int(np.searchsorted(cum, budget / 2, side="right"))
        tail_cum = np.cumsum(adv[::-1])
        tail = int(np.searchsorted(tail_cum, budget - (cum[head - 1] if head else 0.0),
                                   side="right"))  # fmt: skip
        tail = min(tail, len(text) - head)
        return text[:head].rstrip() + ELLIPSIS + (text[len(text) - tail :].lstrip() if tail else "")
    keep = int(np.searchsorted(cum, budget, side="right"))
    return text[:keep].rstrip() + ELLIPSIS
