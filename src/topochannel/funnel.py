"""Funnel: string pulling through a channel's portals (the "simple stupid funnel" form of Hershberger and
Snoeyink's algorithm), with each portal end pulled inwards by its node's radius plus the ego's radius plus padding.

The channel (the corridor) and the string pulling are separate stages, as in Recast/Detour: this module sees only
portal end points and clearances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._jit import jit
from .errors import TopochannelError

__all__ = ["FunnelResult", "shrink_portals", "string_pull", "funnel_path"]


@dataclass(frozen=True)
class FunnelResult:
    """Result of :func:`funnel_path`.

    Attributes
    ----------
    ok : bool
    path : (P, 2) ndarray or None, m
    narrow : int
        Index of the first portal too narrow for the ego, -1 when none.
    """

    ok: bool
    path: np.ndarray | None
    narrow: int = -1


@jit
def _cross(ox, oy, ax, ay, bx, by):
    """Cross product of (a - o) and (b - o)."""
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


def shrink_portals(left: np.ndarray, right: np.ndarray, clear_left: np.ndarray, clear_right: np.ndarray):
    """Pull each portal's ends towards each other by their clearances.

    Parameters
    ----------
    left, right : (P, 2) array, m
        Portal ends, left and right as seen moving through the channel.
    clear_left, clear_right : (P,) array, m

    Returns
    -------
    left, right : (P, 2) ndarray, m
    slack : (P,) ndarray, m
        Portal length minus both clearances; negative where the portal is too narrow.
    """
    left = np.asarray(left, dtype=float)
    right = np.asarray(right, dtype=float)
    d = right - left
    length = np.hypot(d[:, 0], d[:, 1])
    slack = length - clear_left - clear_right
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(length[:, None] > 0, d / length[:, None], 0.0)
    return left + u * clear_left[:, None], right - u * clear_right[:, None], slack


def string_pull(start, goal, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Shortest path from ``start`` to ``goal`` through portals ``left[i]``-``right[i]`` in order.

    Parameters
    ----------
    start, goal : (2,) array, m
    left, right : (P, 2) array, m

    Returns
    -------
    (Q, 2) ndarray, m: start, the portal ends the path bends around, goal.
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    lefts = np.vstack([start, np.asarray(left, dtype=float).reshape(-1, 2), goal])
    rights = np.vstack([start, np.asarray(right, dtype=float).reshape(-1, 2), goal])
    out, count = _pull(lefts, rights)
    if count < 0:
        n = len(lefts)
        raise TopochannelError(f"funnel did not terminate within {4 * n * n + 16} steps")
    out = out[:count]
    keep = np.concatenate([[True], np.any(np.diff(out, axis=0) != 0, axis=1)])
    return out[keep]


@jit
def _pull(lefts, rights):
    """String pulling over portal ends with the start as row 0 and the goal as the last row of both; returns the
    path's points and their count (-1 where the step bound is passed). Scalars and indices only."""
    n = lefts.shape[0]
    path = np.empty((n + 1, 2))
    path[0, 0], path[0, 1] = lefts[0, 0], lefts[0, 1]
    count = 1
    ax, ay = lefts[0, 0], lefts[0, 1]
    apex_i = li = ri = 0
    i = 1
    guard = 0
    while i < n:
        guard += 1
        if guard > 4 * n * n + 16 or count >= n:  # each restart moves the apex forward: never reached
            return path, -1
        plx, ply, prx, pry = lefts[i, 0], lefts[i, 1], rights[i, 0], rights[i, 1]
        # The funnel's sides: the apex itself until a side is tightened past it.
        flx, fly = (ax, ay) if apex_i == li else (lefts[li, 0], lefts[li, 1])
        frx, fry = (ax, ay) if apex_i == ri else (rights[ri, 0], rights[ri, 1])
        # Right side: tighten when the new right point lies left of (or on) the apex-right ray.
        if _cross(ax, ay, frx, fry, prx, pry) >= 0:
            if (ax == frx and ay == fry) or _cross(ax, ay, flx, fly, prx, pry) < 0:
                ri = i
            else:
                path[count, 0], path[count, 1] = flx, fly
                count += 1
                ax, ay, apex_i = flx, fly, li
                li = ri = apex_i
                i = apex_i + 1
                continue
        # Left side: tighten when the new left point lies right of (or on) the apex-left ray.
        if _cross(ax, ay, flx, fly, plx, ply) <= 0:
            if (ax == flx and ay == fly) or _cross(ax, ay, frx, fry, plx, ply) > 0:
                li = i
            else:
                path[count, 0], path[count, 1] = frx, fry
                count += 1
                ax, ay, apex_i = frx, fry, ri
                li = ri = apex_i
                i = apex_i + 1
                continue
        i += 1
    gx, gy = lefts[n - 1, 0], lefts[n - 1, 1]
    if not (path[count - 1, 0] == gx and path[count - 1, 1] == gy):
        path[count, 0], path[count, 1] = gx, gy
        count += 1
    return path, count


def funnel_path(start, goal, left: np.ndarray, right: np.ndarray, clear_left: np.ndarray,
                clear_right: np.ndarray) -> FunnelResult:
    """Shrink the portals by their clearances, then string-pull; fails at the first portal too narrow.

    Parameters
    ----------
    start, goal : (2,) array, m
    left, right : (P, 2) array, m
    clear_left, clear_right : (P,) array, m
        Node radius plus ego radius plus padding at each end.
    """
    left = np.asarray(left, dtype=float).reshape(-1, 2)
    right = np.asarray(right, dtype=float).reshape(-1, 2)
    sl, sr, slack = shrink_portals(left, right, np.asarray(clear_left, float), np.asarray(clear_right, float))
    bad = np.flatnonzero(slack < 0)
    if len(bad):
        return FunnelResult(False, None, int(bad[0]))
    return FunnelResult(True, string_pull(start, goal, sl, sr))
