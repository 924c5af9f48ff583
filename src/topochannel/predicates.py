"""Geometric predicates: orientation and in-circle, vectorised, with an exact fallback.

Each predicate evaluates its determinant in floating point; where the result lies within the forward error bound
of Shewchuk ("Adaptive precision floating-point arithmetic and fast robust geometric predicates", 1997) the sign
is not trusted and the determinant is evaluated again exactly in integer arithmetic (every double is an integer
times a power of two, so one common scale makes all inputs integers). The sign returned is
therefore exact for finite double inputs.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit

__all__ = ["orient2d", "orient_sign", "incircle", "incircle_of_circle", "orient2d_sign", "incircle_sign",
           "orient2d_float", "orient2d_exact"]

_EPS = np.finfo(float).eps / 2.0
_CCW_BOUND = (3.0 + 16.0 * _EPS) * _EPS
_ICC_BOUND = (10.0 + 96.0 * _EPS) * _EPS


def _broadcast(*pts):
    arrs = np.broadcast_arrays(*[np.asarray(p, dtype=float) for p in pts])
    return [a.reshape(-1, 2) for a in arrs], arrs[0].shape[:-1]


def orient2d(a, b, c) -> np.ndarray:
    """Twice the signed area of triangle (a, b, c): > 0 counter-clockwise, < 0 clockwise, 0 collinear.

    Parameters
    ----------
    a, b, c : (..., 2) array_like, m

    Returns
    -------
    (...) ndarray, m^2. Its sign is exact (see module notes); its magnitude is the floating-point value.
    """
    (a, b, c), shape = _broadcast(a, b, c)
    acx, acy = a[:, 0] - c[:, 0], a[:, 1] - c[:, 1]
    bcx, bcy = b[:, 0] - c[:, 0], b[:, 1] - c[:, 1]
    left, right = acx * bcy, acy * bcx
    det = left - right
    bound = _CCW_BOUND * (np.abs(left) + np.abs(right))
    unsure = np.flatnonzero(np.abs(det) <= bound)
    if len(unsure):
        # Where no step of the float evaluation rounded (collinear nodes on an axis-aligned line, small integers),
        # its result is exact already; only the rest go to integer arithmetic.
        signs = _orient_signs(a[unsure], b[unsure], c[unsure])
        det[unsure] = np.where(signs == UNDECIDED, det[unsure],
                               signs * np.maximum(np.abs(det[unsure]), np.finfo(float).tiny))
        unsure = unsure[signs == UNDECIDED]
    for i in unsure:
        exact = _exact_orient(a[i], b[i], c[i])
        det[i] = 0.0 if exact == 0 else (1.0 if exact > 0 else -1.0) * max(abs(det[i]), np.finfo(float).tiny)
    return det.reshape(shape)


_SPLIT = 134217729.0  # 2^27 + 1, Veltkamp's splitter for doubles
UNDECIDED = 2  # what orient_sign returns where neither the float filter nor the error-free check decides


@jit
def _sub_error(x, y, s):
    """Rounding error of ``s = x - y`` (Knuth's TwoSum, error-free)."""
    yy = -y
    bv = s - x
    return (x - (s - bv)) + (yy - bv)


@jit
def _mul_error(x, y, p):
    """Rounding error of ``p = x * y`` (Dekker's TwoProduct with Veltkamp's split; error-free away from overflow
    and underflow)."""
    cx, cy = _SPLIT * x, _SPLIT * y
    xh = cx - (cx - x)
    yh = cy - (cy - y)
    xl, yl = x - xh, y - yh
    return ((xh * yh - p) + xh * yl + xl * yh) + xl * yl


@jit
def orient_sign(ax, ay, bx, by, cx, cy):
    """Sign of :func:`orient2d` as -1, 0 or 1, decided by the float filter or, where no step of the float
    evaluation rounded, by the float result itself; 2 where neither decides (the integer path must). Compiled."""
    acx, acy = ax - cx, ay - cy
    bcx, bcy = bx - cx, by - cy
    left, right = acx * bcy, acy * bcx
    det = left - right
    bound = _CCW_BOUND * (abs(left) + abs(right))
    if det > bound:
        return 1
    if det < -bound:
        return -1
    if max(abs(ax), abs(ay), abs(bx), abs(by), abs(cx), abs(cy)) > 1e150:
        return UNDECIDED
    for v in (acx, acy, bcx, bcy):
        if v != 0 and abs(v) < 1e-145:
            return UNDECIDED  # a product of such factors can underflow, and lose its rounding error
    err = (abs(_sub_error(ax, cx, acx)) + abs(_sub_error(ay, cy, acy)) + abs(_sub_error(bx, cx, bcx))
           + abs(_sub_error(by, cy, bcy)) + abs(_mul_error(acx, bcy, left)) + abs(_mul_error(acy, bcx, right))
           + abs(_sub_error(left, right, det)))
    if err == 0:
        return 1 if det > 0 else (-1 if det < 0 else 0)
    return UNDECIDED


@jit
def _orient_signs(a, b, c):
    out = np.empty(a.shape[0], dtype=np.int64)
    for i in range(a.shape[0]):
        out[i] = orient_sign(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1])
    return out


def orient2d_float(a, b, c) -> np.ndarray:
    """:func:`orient2d` in plain floating point, without the exact fallback: for tests with a tolerance."""
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
    return (a[..., 0] - c[..., 0]) * (b[..., 1] - c[..., 1]) - (a[..., 1] - c[..., 1]) * (b[..., 0] - c[..., 0])


def incircle(a, b, c, d) -> np.ndarray:
    """In-circle determinant: > 0 when d lies inside the circle through counter-clockwise a, b, c.

    For a clockwise (a, b, c) the sign is reversed; 0 means the four points are co-circular (or a, b, c collinear
    with d on their line).

    Parameters
    ----------
    a, b, c, d : (..., 2) array_like, m

    Returns
    -------
    (...) ndarray, m^4, with an exact sign.
    """
    (a, b, c, d), shape = _broadcast(a, b, c, d)
    adx, ady = a[:, 0] - d[:, 0], a[:, 1] - d[:, 1]
    bdx, bdy = b[:, 0] - d[:, 0], b[:, 1] - d[:, 1]
    cdx, cdy = c[:, 0] - d[:, 0], c[:, 1] - d[:, 1]
    alift, blift, clift = adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy
    bc = bdx * cdy - cdx * bdy
    ca = cdx * ady - adx * cdy
    ab = adx * bdy - bdx * ady
    det = alift * bc + blift * ca + clift * ab
    perm = (
        (np.abs(bdx * cdy) + np.abs(cdx * bdy)) * alift
        + (np.abs(cdx * ady) + np.abs(adx * cdy)) * blift
        + (np.abs(adx * bdy) + np.abs(bdx * ady)) * clift
    )
    unsure = np.flatnonzero(np.abs(det) <= _ICC_BOUND * perm)
    for i in unsure:
        exact = _exact_incircle(a[i], b[i], c[i], d[i])
        det[i] = 0.0 if exact == 0 else (1.0 if exact > 0 else -1.0) * max(abs(det[i]), np.finfo(float).tiny)
    return det.reshape(shape)


def incircle_of_circle(a, b, c, d: np.ndarray) -> np.ndarray:
    """:func:`incircle` of many points ``d`` (N, 2) against one circle through ``a``, ``b``, ``c`` (each (2,)), with
    exact signs; compiled, for the emptiness test of one circumcircle."""
    d = np.ascontiguousarray(d, dtype=float).reshape(-1, 2)
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
    det, unsure = _incircle_one_circle(a[0], a[1], b[0], b[1], c[0], c[1], d)
    for i in np.flatnonzero(unsure):
        exact = _exact_incircle(a, b, c, d[i])
        det[i] = 0.0 if exact == 0 else (1.0 if exact > 0 else -1.0) * max(abs(det[i]), np.finfo(float).tiny)
    return det


@jit
def _incircle_float(ax, ay, bx, by, cx, cy, dx, dy):
    """The in-circle determinant in floating point, and the permanent its error bound scales with."""
    adx, ady = ax - dx, ay - dy
    bdx, bdy = bx - dx, by - dy
    cdx, cdy = cx - dx, cy - dy
    alift, blift, clift = adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy
    det = alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) + clift * (adx * bdy - bdx * ady)
    perm = ((abs(bdx * cdy) + abs(cdx * bdy)) * alift + (abs(cdx * ady) + abs(adx * cdy)) * blift
            + (abs(adx * bdy) + abs(bdx * ady)) * clift)
    return det, perm


@jit
def _incircle_one_circle(ax, ay, bx, by, cx, cy, d):
    n = d.shape[0]
    det = np.empty(n)
    unsure = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        v, perm = _incircle_float(ax, ay, bx, by, cx, cy, d[i, 0], d[i, 1])
        det[i] = v
        unsure[i] = abs(v) <= _ICC_BOUND * perm
    return det, unsure


@jit
def incircle_filter(p, a, b, c, d):
    """Sign of :func:`incircle` of ``p[a], p[b], p[c], p[d]`` as 1 or -1 where the float filter decides it, else
    :data:`UNDECIDED`. Compiled."""
    det, perm = _incircle_float(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1])
    bound = _ICC_BOUND * perm
    return 1 if det > bound else (-1 if det < -bound else UNDECIDED)


def orient2d_sign(a, b, c) -> np.ndarray:
    """Sign (-1, 0, 1) of :func:`orient2d`."""
    return np.sign(orient2d(a, b, c)).astype(np.int8)


def incircle_sign(a, b, c, d) -> np.ndarray:
    """Sign (-1, 0, 1) of :func:`incircle`."""
    return np.sign(incircle(a, b, c, d)).astype(np.int8)


def orient2d_exact(a, b, c) -> int:
    """Exact sign (-1, 0, 1) of the orientation of three points given as pairs of floats; plain Python, for one
    triple at a time."""
    v = _exact_orient(a, b, c)
    return (v > 0) - (v < 0)


def _ints(*values: float) -> list[int]:
    """Exact integers proportional to the given doubles (one common power-of-two scale)."""
    ratios = [float(v).as_integer_ratio() for v in values]
    shift = max(d.bit_length() for _, d in ratios) - 1
    return [n << (shift - (d.bit_length() - 1)) for n, d in ratios]


def _exact_orient(a, b, c) -> int:
    ax, ay, bx, by, cx, cy = _ints(*a, *b, *c)
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def _exact_incircle(a, b, c, d) -> int:
    ax, ay, bx, by, cx, cy, dx, dy = _ints(*a, *b, *c, *d)
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    return (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
