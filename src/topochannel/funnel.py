"""Funnel: string pulling through a channel's portals (the "simple stupid funnel" form of Hershberger and
Snoeyink's algorithm), with each portal end pulled inwards by its node's radius plus the ego's radius plus padding.

The channel (the corridor) and the string pulling are separate stages, as in Recast/Detour: this module sees only
portal end points and clearances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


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
    lefts = [start] + [np.asarray(p, float) for p in left] + [goal]
    rights = [start] + [np.asarray(p, float) for p in right] + [goal]
    n = len(lefts)
    path = [start]
    apex, fl, fr = start, lefts[0], rights[0]
    apex_i = li = ri = 0
    i = 1
    guard = 0
    while i < n:
        guard += 1
        if guard > 4 * n * n + 16:  # each restart moves the apex forward, so this bound is never reached
            raise TopochannelError(f"funnel did not terminate within {4 * n * n + 16} steps")
        pl, pr = lefts[i], rights[i]
        # Right side: tighten when the new right point lies left of (or on) the apex-right ray.
        if _cross(apex, fr, pr) >= 0:
            if np.array_equal(apex, fr) or _cross(apex, fl, pr) < 0:
                fr, ri = pr, i
            else:
                path.append(fl)
                apex, apex_i = fl, li
                fl = fr = apex
                li = ri = apex_i
                i = apex_i + 1
                continue
        # Left side: tighten when the new left point lies right of (or on) the apex-left ray.
        if _cross(apex, fl, pl) <= 0:
            if np.array_equal(apex, fl) or _cross(apex, fr, pl) > 0:
                fl, li = pl, i
            else:
                path.append(fr)
                apex, apex_i = fr, ri
                fl = fr = apex
                li = ri = apex_i
                i = apex_i + 1
                continue
        i += 1
    if not np.array_equal(path[-1], goal):
        path.append(goal)
    out = np.array(path)
    keep = np.concatenate([[True], np.any(np.diff(out, axis=0) != 0, axis=1)])
    return out[keep]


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
