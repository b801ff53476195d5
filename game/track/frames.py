"""Frames along the centre line (docs/track-format.md: frames).

Every sample gets a base frame (right vector R_b; up U_b = R_b × T) before roll:
- where the slope is at most 45° the base frame is *level*: R_b = ±normalize(T × y). The sign
  says whether the track runs upright or upside down there;
- through a steep run (slope above 45°) the frame is carried without twist (a rotation
  minimising frame, double reflection of Wang et al. 2008) from the level frame before the run;
  at the level sample after it, the carried frame is compared with the upright and the inverted
  level frame, the nearer one is taken (a loop comes out of its climb upside down), and the small
  mismatch is spread along the run's arc length.
Roll then turns the frame about T. The frame is a function of the track alone: no state is
carried from earlier edits, so the original's "roll error" cannot exist.

The carried frame is computed without a per-sample loop: each step's twist relative to a smooth
reference field is an angle, and angles add up (a cumulative sum).
"""

from __future__ import annotations

import numpy as np

from .model import TrackError
from .vec import cross, norm

SIN45 = float(np.sqrt(0.5))


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def level_right(tangent: np.ndarray) -> np.ndarray:
    """normalize(T × y) = (-Tz, 0, Tx) / |(Tx, Tz)|, the right vector of an unrolled level frame."""
    h = np.maximum(np.hypot(tangent[:, 0], tangent[:, 2]), 1e-300)
    out = np.zeros_like(tangent)
    out[:, 0] = -tangent[:, 2] / h
    out[:, 2] = tangent[:, 0] / h
    return out


def steep_mask(tangent: np.ndarray) -> np.ndarray:
    return np.abs(tangent[:, 1]) > SIN45


def _cone_reference(tangent: np.ndarray, pole: float) -> np.ndarray:
    """A smooth unit field ⟂ T for T near pole·y: x turned by the minimal rotation y→T."""
    tx, ty, tz = tangent[:, 0], tangent[:, 1], tangent[:, 2]
    c = pole * ty
    k = 1.0 / (1.0 + c)
    ref = np.stack((1.0 - tx * tx * k, -pole * tx, -tx * tz * k), axis=1)
    return ref / norm(ref)[:, None]


def _signed_angle(a: np.ndarray, b: np.ndarray, axis: np.ndarray) -> np.ndarray:
    return np.arctan2(_dot(cross(a, b), axis), _dot(a, b))


def _rotate(ref: np.ndarray, theta: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Turn ref (⟂ axis) about axis by theta."""
    return ref * np.cos(theta)[:, None] + cross(axis, ref) * np.sin(theta)[:, None]


def _twist_steps(tangent: np.ndarray, pos: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Twist of the double-reflection frame relative to ref, per step (len-1,)."""
    t0, t1 = tangent[:-1], tangent[1:]
    r0, r1 = ref[:-1], ref[1:]
    v1 = pos[1:] - pos[:-1]
    c1 = _dot(v1, v1)
    c1 = np.where(c1 > 1e-24, c1, np.inf)  # coincident samples: no first reflection
    r_l = r0 - (2.0 / c1 * _dot(v1, r0))[:, None] * v1
    t_l = t0 - (2.0 / c1 * _dot(v1, t0))[:, None] * v1
    v2 = t1 - t_l
    c2 = _dot(v2, v2)
    c2 = np.where(c2 > 1e-24, c2, np.inf)
    q = r_l - (2.0 / c2 * _dot(v2, r_l))[:, None] * v2
    return _signed_angle(r1, q, t1)


def _carry(tangent, pos, lo, hi, anchor_index, anchor_right):
    """Carried right vectors over samples lo..hi (inclusive) through anchor_right at anchor."""
    seg_t = tangent[lo : hi + 1]
    pole = 1.0 if tangent[(lo + hi) // 2, 1] > 0 else -1.0
    ref = _cone_reference(seg_t, pole)
    steps = _twist_steps(seg_t, pos[lo : hi + 1], ref)
    theta = np.concatenate(([0.0], np.cumsum(steps)))
    a = anchor_index - lo
    if anchor_right is None:  # no level frame anywhere: the reference itself starts the run
        return ref, theta
    theta += _signed_angle(ref[a : a + 1], anchor_right[None], seg_t[a : a + 1])[0] - theta[a]
    return ref, theta


def base_frames(
    tangent: np.ndarray, pos: np.ndarray, start_sign: int = 1
) -> tuple[np.ndarray, np.ndarray, int]:
    """Base right vectors for an open run of samples.

    Returns (right, sign, end_sign): sign[i] is +1/-1 on level samples (upright/inverted),
    0 on steep ones; end_sign is the sign of the last level region.
    """
    n = len(tangent)
    steep = steep_mask(tangent)
    lvl = level_right(tangent)
    right = np.empty_like(tangent)
    signs = np.zeros(n, dtype=np.int8)
    change = np.flatnonzero(np.diff(steep.view(np.int8))) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [n]))
    sign = start_sign
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        if not steep[a]:
            right[a:b] = sign * lvl[a:b]
            signs[a:b] = sign
            continue
        has_entry, has_exit = a > 0, b < n
        lo = a - 1 if has_entry else a
        hi = b if has_exit else b - 1
        if has_entry:
            ref, theta = _carry(tangent, pos, lo, hi, lo, right[lo])
            if has_exit:
                carried = _rotate(ref[-1:], theta[-1:], tangent[hi : hi + 1])
                delta = _signed_angle(carried, lvl[hi : hi + 1], tangent[hi : hi + 1])[0]
                sign = 1
                if abs(delta) > np.pi / 2:  # nearer to the inverted level frame
                    sign = -1
                    delta -= np.copysign(np.pi, delta)
                d = np.concatenate(
                    ([0.0], np.cumsum(np.linalg.norm(np.diff(pos[lo : hi + 1], axis=0), axis=1)))
                )
                theta = theta + delta * d / d[-1]
        elif has_exit:  # a track that starts steep: carry back from the first level sample
            ref, theta = _carry(tangent, pos, lo, hi, hi, sign * lvl[hi])
        else:  # steep all along: start from the level frame of the first sample if it has one
            first = lvl[0] if np.hypot(tangent[0, 0], tangent[0, 2]) > 1e-9 else None
            ref, theta = _carry(tangent, pos, lo, hi, lo, first)
        k0 = a - lo
        right[a:b] = _rotate(ref[k0 : k0 + b - a], theta[k0 : k0 + b - a], tangent[a:b])
    return right, signs, sign


def base_frames_cyclic(tangent: np.ndarray, pos: np.ndarray):
    """Base frames of a closed circuit: upright at the first level sample, seamless at the seam."""
    steep = steep_mask(tangent)
    level_idx = np.flatnonzero(~steep)
    if len(level_idx) == 0:
        raise TrackError("track: a closed circuit must have a part with a slope under 45°")
    f = int(level_idx[0])
    order = np.concatenate((np.arange(f, len(tangent)), np.arange(0, f + 1)))
    right, signs, end_sign = base_frames(tangent[order], pos[order], 1)
    if end_sign != 1:
        raise TrackError(
            "track: the circuit comes back upside down (an odd number of inversions), "
            "so it cannot close; add or remove a half loop"
        )
    out_r = np.empty_like(tangent)
    out_s = np.empty(len(tangent), dtype=np.int8)
    out_r[order[:-1]] = right[:-1]
    out_s[order[:-1]] = signs[:-1]
    return out_r, out_s


def apply_roll(tangent: np.ndarray, base_right: np.ndarray, roll: np.ndarray):
    """Final (right, up): roll turns the frame about T (U' = U cos r + R sin r)."""
    base_up = cross(base_right, tangent)
    c, s = np.cos(roll)[:, None], np.sin(roll)[:, None]
    up = base_up * c + base_right * s
    right = base_right * c - base_up * s
    return right, up
