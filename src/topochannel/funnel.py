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
def _cross(ox, oy, a, b):
    """Cross product of (a - o) and (b - o), for rows ``a`` and ``b`` given as 2-arrays."""
    return (a[0] - ox) * (b[1] - oy) - (a[1] - oy) * (b[0] - ox)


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
    path's points and their count (-1 where the step bound is passed)."""
    n = lefts.shape[0]
    path = np.empty((n + 1, 2))
    path[0] = lefts[0]
    count = 1
    ax, ay = lefts[0, 0], lefts[0, 1]
    apex_i = li = ri = 0
    i = 1
    guard = 0
    while i < n:
        guard += 1
        if guard > 4 * n * n + 16 or count >= n:  # each restart moves the apex forward: never reached
            return path, -1
        pl, pr, fl, fr = lefts[i], rights[i], lefts[li], rights[ri]
        if apex_i == li:
            fl = path[count - 1]
        if apex_i == ri:
            fr = path[count - 1]
        # Right side: tighten when the new right point lies left of (or on) the apex-right ray.
        if _cross(ax, ay, fr, pr) >= 0:
            if (ax == fr[0] and ay == fr[1]) or _cross(ax, ay, fl, pr) < 0:
                ri = i
            else:
                path[count] = fl
                count += 1
                ax, ay, apex_i = fl[0], fl[1], li
                li = ri = apex_i
                i = apex_i + 1
                continue
        # Left side: tighten when the new left point lies right of (or on) the apex-left ray.
        if _cross(ax, ay, fl, pl) <= 0:
            if (ax == fl[0] and ay == fl[1]) or _cross(ax, ay, fr, pl) > 0:
                li = i
            else:
                path[count] = fr
                count += 1
                ax, ay, apex_i = fr[0], fr[1], ri
                li = ri = apex_i
                i = apex_i + 1
                continue
        i += 1
    last = lefts[n - 1]
    if not (path[count - 1, 0] == last[0] and path[count - 1, 1] == last[1]):
        path[count] = last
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
