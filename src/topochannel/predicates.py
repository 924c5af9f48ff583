"""Geometric predicates: orientation and in-circle, vectorised, with an exact fallback.

Each predicate evaluates its determinant in floating point; where the result lies within the forward error bound
of Shewchuk ("Adaptive precision floating-point arithmetic and fast robust geometric predicates", 1997) the sign
is not trusted and is decided exactly: by an error-free check where no float step rounded (orientation), else in
Shewchuk's expansion arithmetic (compiled: :func:`orient_exact`, :func:`incircle_exact`), and for inputs outside
:data:`EXACT_RANGE`, where products could overflow or underflow, in integer arithmetic (every double is an integer
times a power of two, so one common scale makes all inputs integers). The sign returned is therefore exact for
finite double inputs.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ._jit import jit, jit_inline, jit_typed
from .errors import QueryError

__all__ = ["orient2d", "orient_sign", "orient_sign_of", "incircle", "incircle_of_circle", "orient2d_sign",
           "incircle_sign", "orient2d_float", "orient2d_exact", "orient_exact", "incircle_exact", "scratch",
           "orient_scratch", "EXACT_RANGE"]

_EPS = np.finfo(float).eps / 2.0
_CCW_BOUND = (3.0 + 16.0 * _EPS) * _EPS
_ICC_BOUND = (10.0 + 96.0 * _EPS) * _EPS
_TINY = np.finfo(float).tiny
_ETA = 2.0**-1074  # the smallest subnormal: a product that underflows is off by up to this, whatever its size,
# which the filters' relative bounds do not cover; they add it, times the factors it is carried by
_UNDERFLOW = 8.0 * _ETA / _ICC_BOUND  # what the in-circle permanent gains per unit of its lifts and cross products


def _broadcast(*pts):
    arrs = np.broadcast_arrays(*[np.asarray(p, dtype=float) for p in pts])
    return [a.reshape(-1, 2) for a in arrs], arrs[0].shape[:-1]


def orient2d(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> np.ndarray:
    """Twice the signed area of triangle (a, b, c): > 0 counter-clockwise, < 0 clockwise, 0 collinear.

    Parameters
    ----------
    a, b, c : (..., 2) array_like, m
        Broadcast together. Finite: a NaN or infinite coordinate raises :class:`~topochannel.errors.QueryError`.

    Returns
    -------
    (...) float64 ndarray, m^2
        The broadcast shape without its last axis (0-d for three points). Its sign is exact (see module notes); its
        magnitude is the floating-point value, raised to the smallest normal double (2.2e-308) where the exact path
        gives a nonzero sign to a smaller one, and that smallest double where the float evaluation overflowed.

    Raises
    ------
    QueryError
        For a NaN or infinite coordinate.
    """
    (a, b, c), shape = _broadcast(a, b, c)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow goes to the exact path
        acx, acy = a[:, 0] - c[:, 0], a[:, 1] - c[:, 1]
        bcx, bcy = b[:, 0] - c[:, 0], b[:, 1] - c[:, 1]
        left, right = acx * bcy, acy * bcx
        det = left - right
        bound = _CCW_BOUND * (np.abs(left) + np.abs(right))
        unsure = np.flatnonzero((np.abs(det) <= bound + 4.0 * _ETA) | ~np.isfinite(det))
    # The error-free check, then expansions; only inputs outside EXACT_RANGE go to integer arithmetic.
    return _with_exact_signs(det, unsure, _orient_signs, _exact_orient, (a, b, c)).reshape(shape)


def _with_exact_signs(det: np.ndarray, unsure: np.ndarray, compiled, integer, pts: tuple) -> np.ndarray:
    """``det`` with its rows ``unsure`` given their exact sign, by the compiled expansions (``compiled`` on the rows
    of ``pts``) or, outside EXACT_RANGE, by integers (``integer`` on one row); the float magnitude is kept where it
    is finite and nonzero."""
    def magnitude(v):
        return np.where(np.isfinite(v), np.maximum(np.abs(v), _TINY), _TINY)

    if len(unsure):
        signs = compiled(*(p[unsure] for p in pts))
        done = signs != UNDECIDED
        det[unsure[done]] = signs[done] * magnitude(det[unsure[done]])
        unsure = unsure[~done]
    for i in unsure:
        exact = integer(*(p[i] for p in pts))
        det[i] = 0.0 if exact == 0 else (1.0 if exact > 0 else -1.0) * magnitude(det[i])
    return det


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


@jit_inline
def ccw_sure(ax, ay, bx, by, cx, cy) -> bool:
    """Whether the float filter of :func:`orient_sign` finds a, b, c counter-clockwise (its first test, where it
    returns 1): branch-free, so that a loop of these compiles to vector instructions, and a caller asks
    :func:`orient_sign` only where this says no. Compiled, inlined.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float, m
        The coordinates of a, b and c.

    Returns
    -------
    bool
        True where the filter is sure of counter-clockwise; False for clockwise, collinear, too close to tell, or
        a NaN.
    """
    acx, acy = ax - cx, ay - cy
    bcx, bcy = bx - cx, by - cy
    left, right = acx * bcy, acy * bcx
    return left - right > _CCW_BOUND * (abs(left) + abs(right))


@jit
def orient_sign(ax, ay, bx, by, cx, cy):
    """Sign of :func:`orient2d` as -1, 0 or 1, decided by the float filter or, where no step of the float
    evaluation rounded, by the float result itself; 2 where neither decides (then :func:`orient_exact` must, and
    outside :data:`EXACT_RANGE` the integer path). Compiled.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float, m
        The coordinates of a, b and c.

    Returns
    -------
    int
        -1, 0 or 1; :data:`UNDECIDED` (2) where neither test decides: a coordinate beyond 1e150 m, a nonzero
        difference below 1e-145 m, a float step that rounded, or a NaN.
    """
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


# Exact signs in floating point: Shewchuk's expansions (a sum of non-overlapping doubles, smallest first, zeros
# dropped), held in scratch rows. Valid while no product overflows or underflows: inputs within EXACT_RANGE.
EXACT_RANGE = (1e-40, 1e40)  # m: nonzero coordinates of magnitude outside it go to integer arithmetic
_EXP_ROWS = 24  # scratch expansions of one in-circle evaluation
_EXP_LEN = 1600  # doubles per scratch expansion: the longest term, three lifted 2x2 products of 2-term differences


@jit
def _two_sum(a, b):
    x = a + b
    bv = x - a
    av = x - bv
    return x, (a - av) + (b - bv)


@jit_typed("int64(float64[:, ::1], int64, int64, float64)")
def _push(w, h, k, v):
    """Append ``v`` to row h (length k) unless it is zero; the new length."""
    if v != 0.0:
        w[h, k] = v
        return k + 1
    return k


@jit_typed("int64(float64[:, ::1], int64, int64, float64)")
def _close(w, h, k, q):
    """Append the leading term ``q`` (kept where it is the only one, zero or not); the final length."""
    if q != 0.0 or k == 0:
        w[h, k] = q
        return k + 1
    return k


@jit_typed("int64(float64[:, ::1], int64, int64, int64, int64, int64)")
def _grow_sum(w, e, ne, f, nf, h):
    """Row h = row e + row f of ``w`` (Shewchuk's fast expansion sum with zero elimination); the length of h.
    Rows are passed by index, not as views: views would cost a reference count each."""
    i = j = k = 0
    q = 0.0
    first = True
    while i < ne or j < nf:
        if j >= nf or (i < ne and abs(w[e, i]) < abs(w[f, j])):
            v = w[e, i]
            i += 1
        else:
            v = w[f, j]
            j += 1
        if first:
            q = v
            first = False
            continue
        q, hh = _two_sum(q, v)
        k = _push(w, h, k, hh)
    return _close(w, h, k, q)


@jit_typed("int64(float64[:, ::1], int64, int64, float64, int64)")
def _scale(w, e, ne, b, h):
    """Row h = row e * b (Shewchuk's scale expansion with zero elimination); the length of h."""
    q = w[e, 0] * b
    hh = _mul_error(w[e, 0], b, q)
    k = _push(w, h, 0, hh)
    for i in range(1, ne):
        p1 = w[e, i] * b
        p0 = _mul_error(w[e, i], b, p1)
        s, hh = _two_sum(q, p0)
        k = _push(w, h, k, hh)
        q, hh = _two_sum(p1, s)
        k = _push(w, h, k, hh)
    return _close(w, h, k, q)


@jit_typed("int64(float64[:, ::1], int64, int64, int64, int64, int64, int64, int64)")
def _product(w, e, ne, f, nf, h, tmp, acc):
    """Row h = row e * row f, exactly; rows ``tmp`` and ``acc`` are scratch. The length of h."""
    nh = _scale(w, e, ne, w[f, 0], h)
    for j in range(1, nf):
        nt = _scale(w, e, ne, w[f, j], tmp)
        nh = _grow_sum(w, h, nh, tmp, nt, acc)
        for k in range(nh):
            w[h, k] = w[acc, k]
    return nh


@jit_typed("void(float64[:, ::1], int64, int64)")
def _negate(w, row, n):
    for i in range(n):
        w[row, i] = -w[row, i]


@jit_typed("int64(float64, float64, float64[:, ::1], int64)")
def _diff(x, y, w, row):
    """Row ``row`` = x - y as an expansion of one or two doubles; its length."""
    s = x - y
    err = _sub_error(x, y, s)
    if err == 0.0:
        w[row, 0] = s
        return 1
    w[row, 0], w[row, 1] = err, s
    return 2


@jit
def _in_exact_range(*values):
    lo, hi = EXACT_RANGE
    for v in values:
        if v != 0.0 and not lo <= abs(v) <= hi:
            return False
    return True


@jit_typed("int64(float64[:, ::1], int64, int64)")
def _sign_of(w, row, n):
    v = w[row, n - 1]
    return 1 if v > 0 else (-1 if v < 0 else 0)


@jit
def scratch():
    """Scratch expansions for :func:`incircle_exact` and :func:`orient_exact`, reused across calls.

    Returns
    -------
    (24, 1600) float64 ndarray
        Uninitialised; its rows are overwritten by each call that is given it.
    """
    return np.empty((_EXP_ROWS, _EXP_LEN))


@jit
def orient_scratch():
    """The smaller scratch that :func:`orient_exact` alone needs (9 expansions of at most 16 doubles).

    Returns
    -------
    (9, 16) float64 ndarray
        Uninitialised; overwritten by each call that is given it.
    """
    return np.empty((9, 16))


@jit
def orient_exact(ax, ay, bx, by, cx, cy, w):
    """Exact sign (-1, 0, 1) of :func:`orient2d`, in expansions (``w`` from :func:`scratch`); 2 where an input lies
    outside :data:`EXACT_RANGE` (then the integer path must decide). Compiled.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy : float, m
        The coordinates of a, b and c.
    w : (R, C) float64 C-contiguous ndarray, R >= 9, C >= 16
        Scratch from :func:`orient_scratch` or :func:`scratch`; overwritten.

    Returns
    -------
    int
        -1, 0 or 1; :data:`UNDECIDED` (2) where a nonzero coordinate's magnitude lies outside :data:`EXACT_RANGE`
        or a coordinate is NaN.

    Raises
    ------
    ValueError
        Where ``w`` is smaller than 9 x 16.
    """
    if w.shape[0] < 9 or w.shape[1] < 16:
        raise ValueError("orient_exact needs a scratch of at least 9 x 16 (orient_scratch or scratch)")
    if not _in_exact_range(ax, ay, bx, by, cx, cy):
        return UNDECIDED
    nl = _product(w, 0, _diff(ax, cx, w, 0), 1, _diff(by, cy, w, 1), 4, 6, 7)
    nr = _product(w, 2, _diff(ay, cy, w, 2), 3, _diff(bx, cx, w, 3), 5, 6, 7)
    _negate(w, 5, nr)
    return _sign_of(w, 8, _grow_sum(w, 4, nl, 5, nr, 8))


@jit_inline
def orient_sign_of(pts, a, b, c, w):
    """Exact orientation sign (-1, 0, 1) of the points ``pts[a]``, ``pts[b]``, ``pts[c]``: the float filter, then
    the expansions (``w`` from :func:`orient_scratch` or :func:`scratch`); :data:`UNDECIDED` only outside
    :data:`EXACT_RANGE`. Compiled, and inlined into compiled callers (it is called in their inner loops).

    Parameters
    ----------
    pts : (N, 2) float64 ndarray, m
    a, b, c : int
        Row indices into ``pts`` (not checked).
    w : (R, C) float64 C-contiguous ndarray, R >= 9, C >= 16
        Scratch from :func:`orient_scratch` or :func:`scratch`; read only where the filter does not decide.

    Returns
    -------
    int
        -1, 0 or 1; :data:`UNDECIDED` (2) where the filter does not decide and a coordinate lies outside
        :data:`EXACT_RANGE` (or is NaN).

    Raises
    ------
    ValueError
        From :func:`orient_exact`, where the filter does not decide and ``w`` is smaller than 9 x 16.
    """
    s = orient_sign(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], pts[c, 0], pts[c, 1])
    if s == UNDECIDED:
        s = orient_exact(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], pts[c, 0], pts[c, 1], w)
    return s


@jit
def incircle_exact(ax, ay, bx, by, cx, cy, dx, dy, w):
    """Exact sign (-1, 0, 1) of :func:`incircle`, in expansions (``w`` from :func:`scratch`); 2 where an input lies
    outside :data:`EXACT_RANGE` (then the integer path must decide). Compiled.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy, dx, dy : float, m
        The coordinates of a, b, c and d.
    w : (R, C) float64 C-contiguous ndarray, R >= 24, C >= 1600
        Scratch from :func:`scratch`; overwritten.

    Returns
    -------
    int
        -1, 0 or 1; :data:`UNDECIDED` (2) where a nonzero coordinate's magnitude lies outside :data:`EXACT_RANGE`
        or a coordinate is NaN.

    Raises
    ------
    ValueError
        Where ``w`` is smaller than the scratch of :func:`scratch` (24 x 1600), checked before anything else.
    """
    if w.shape[0] < _EXP_ROWS or w.shape[1] < _EXP_LEN:
        raise ValueError("incircle_exact needs the scratch of scratch()")
    if not _in_exact_range(ax, ay, bx, by, cx, cy, dx, dy):
        return UNDECIDED
    # Rows 0-5: the differences adx, ady, bdx, bdy, cdx, cdy, of lengths n0-n5.
    lens = (_diff(ax, dx, w, 0), _diff(ay, dy, w, 1), _diff(bx, dx, w, 2), _diff(by, dy, w, 3),
            _diff(cx, dx, w, 4), _diff(cy, dy, w, 5))
    total = 1
    w[23, 0] = 0.0
    for k in range(3):
        # Term k: lift(p) * cross(q, r) for (p, q, r) = (a, b, c), (b, c, a), (c, a, b).
        p, q, r = 2 * k, 2 * ((k + 1) % 3), 2 * ((k + 2) % 3)
        n1 = _product(w, q, lens[q], r + 1, lens[r + 1], 7, 9, 10)  # qx * ry
        n2 = _product(w, r, lens[r], q + 1, lens[q + 1], 8, 9, 10)  # rx * qy
        _negate(w, 8, n2)
        nc = _grow_sum(w, 7, n1, 8, n2, 6)
        nx = _product(w, p, lens[p], p, lens[p], 11, 13, 14)
        ny = _product(w, p + 1, lens[p + 1], p + 1, lens[p + 1], 12, 13, 14)
        nl = _grow_sum(w, 11, nx, 12, ny, 15)  # the lift, in row 15
        nt = _product(w, 15, nl, 6, nc, 16, 13, 14)
        total = _grow_sum(w, 23, total, 16, nt, 22)
        for j in range(total):
            w[23, j] = w[22, j]
    return _sign_of(w, 23, total)


@jit
def _orient_signs(a, b, c):
    out = np.empty(a.shape[0], dtype=np.int64)
    w = orient_scratch()
    for i in range(a.shape[0]):
        out[i] = orient_sign(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1])
        if out[i] == UNDECIDED:
            out[i] = orient_exact(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1], w)
    return out


def orient2d_float(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> np.ndarray:
    """:func:`orient2d` in plain floating point, without the exact fallback: for tests with a tolerance.

    Parameters
    ----------
    a, b, c : (..., 2) array_like, m
        Broadcast together.

    Returns
    -------
    (...) float64 ndarray, m^2
        The rounded determinant, its sign not guaranteed; NaN or inf where the inputs give them.
    """
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
    return (a[..., 0] - c[..., 0]) * (b[..., 1] - c[..., 1]) - (a[..., 1] - c[..., 1]) * (b[..., 0] - c[..., 0])


def incircle(a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> np.ndarray:
    """In-circle determinant: > 0 when d lies inside the circle through counter-clockwise a, b, c.

    For a clockwise (a, b, c) the sign is reversed; 0 means the four points are co-circular (or a, b, c collinear
    with d on their line).

    Parameters
    ----------
    a, b, c, d : (..., 2) array_like, m
        Broadcast together. Finite: a NaN or infinite coordinate raises :class:`~topochannel.errors.QueryError`.

    Returns
    -------
    (...) float64 ndarray, m^4
        The broadcast shape without its last axis, with an exact sign; the magnitude is the floating-point value,
        raised to the smallest normal double (2.2e-308) where the exact path gives a nonzero sign to a smaller one,
        and that smallest double where the float evaluation overflowed.

    Raises
    ------
    QueryError
        For a NaN or infinite coordinate.
    """
    (a, b, c, d), shape = _broadcast(a, b, c, d)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow goes to the exact path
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
        perm = perm + _UNDERFLOW * (1.0 + alift + blift + clift + np.abs(bc) + np.abs(ca) + np.abs(ab))  # as below
        unsure = np.flatnonzero((np.abs(det) <= _ICC_BOUND * perm) | ~np.isfinite(det) | ~np.isfinite(perm))
    return _with_exact_signs(det, unsure, _incircle_signs, _exact_incircle, (a, b, c, d)).reshape(shape)


def incircle_of_circle(a: ArrayLike, b: ArrayLike, c: ArrayLike, d: np.ndarray) -> np.ndarray:
    """:func:`incircle` of many points ``d`` (N, 2) against one circle through ``a``, ``b``, ``c`` (each (2,)), with
    exact signs; compiled, for the emptiness test of one circumcircle.

    Parameters
    ----------
    a, b, c : (2,) array_like, m
        The circle's points; finite (as for :func:`incircle`).
    d : (N, 2) array_like, m
        The points tested; finite (as for :func:`incircle`).

    Returns
    -------
    (N,) float64 ndarray, m^4
        As :func:`incircle` of each row of ``d``: exact signs, floating-point magnitudes.
    """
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
    bc, ca, ab = bdx * cdy - cdx * bdy, cdx * ady - adx * cdy, adx * bdy - bdx * ady
    det = alift * bc + blift * ca + clift * ab
    perm = ((abs(bdx * cdy) + abs(cdx * bdy)) * alift + (abs(cdx * ady) + abs(adx * cdy)) * blift
            + (abs(adx * bdy) + abs(bdx * ady)) * clift)
    # So that the bound covers products that underflowed too: each is off by up to _ETA, carried by a lift or a
    # cross product into the determinant (negligible unless coordinate differences are below about 1e-70 m).
    perm += _UNDERFLOW * (1.0 + alift + blift + clift + abs(bc) + abs(ca) + abs(ab))
    if not (abs(det) < np.inf and perm < np.inf):
        return 0.0, np.inf  # overflow (or NaN): no sign from the filter, the exact path decides
    return det, perm


@jit
def _incircle_one_circle(ax, ay, bx, by, cx, cy, d):
    """Determinants with exact signs (magnitude kept), and where the sign needs integer arithmetic."""
    n = d.shape[0]
    det = np.empty(n)
    unsure = np.zeros(n, dtype=np.bool_)
    w = np.empty((0, 0))
    for i in range(n):
        v, perm = _incircle_float(ax, ay, bx, by, cx, cy, d[i, 0], d[i, 1])
        det[i] = v
        if abs(v) <= _ICC_BOUND * perm:
            if w.shape[0] == 0:
                w = scratch()
            sign = incircle_exact(ax, ay, bx, by, cx, cy, d[i, 0], d[i, 1], w)
            if sign == UNDECIDED:
                unsure[i] = True
            else:
                det[i] = sign * max(abs(v), _TINY)
    return det, unsure


@jit
def _incircle_signs(a, b, c, d):
    out = np.empty(a.shape[0], dtype=np.int64)
    w = scratch()
    for i in range(a.shape[0]):
        out[i] = incircle_exact(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1], d[i, 0], d[i, 1], w)
    return out


@jit
def incircle_filter(ax, ay, bx, by, cx, cy, dx, dy):
    """Sign of :func:`incircle` of points a, b, c, d (given by their coordinates) as 1 or -1 where the float filter
    decides it, else :data:`UNDECIDED`. Compiled; scalars only, so a loop over edges passes no array per call.

    Parameters
    ----------
    ax, ay, bx, by, cx, cy, dx, dy : float, m
        The coordinates of a, b, c and d.

    Returns
    -------
    int
        1 or -1; :data:`UNDECIDED` (2) where the determinant lies within the filter's error bound (an exact 0
        included: this never returns 0) or the float evaluation overflows or meets a NaN.
    """
    det, perm = _incircle_float(ax, ay, bx, by, cx, cy, dx, dy)
    bound = _ICC_BOUND * perm
    return 1 if det > bound else (-1 if det < -bound else UNDECIDED)


def orient2d_sign(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> np.ndarray:
    """Sign (-1, 0, 1) of :func:`orient2d`.

    Parameters
    ----------
    a, b, c : (..., 2) array_like, m
        Broadcast together; finite (as for :func:`orient2d`).

    Returns
    -------
    (...) int8 ndarray
        The exact sign, dimensionless.
    """
    return np.sign(orient2d(a, b, c)).astype(np.int8)


def incircle_sign(a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> np.ndarray:
    """Sign (-1, 0, 1) of :func:`incircle`.

    Parameters
    ----------
    a, b, c, d : (..., 2) array_like, m
        Broadcast together; finite (as for :func:`incircle`).

    Returns
    -------
    (...) int8 ndarray
        The exact sign, dimensionless.
    """
    return np.sign(incircle(a, b, c, d)).astype(np.int8)


def orient2d_exact(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> int:
    """Exact sign (-1, 0, 1) of the orientation of three points given as pairs of floats; plain Python, for one
    triple at a time.

    Parameters
    ----------
    a, b, c : (2,) sequence of float, m
        Finite: a NaN or infinite coordinate raises :class:`~topochannel.errors.QueryError`.

    Returns
    -------
    int
        -1, 0 or 1, in integer arithmetic whatever the coordinates' size.

    Raises
    ------
    QueryError
        For a NaN or infinite coordinate.
    """
    v = _exact_orient(a, b, c)
    return (v > 0) - (v < 0)


def _ints(*values: float) -> list[int]:
    """Exact integers proportional to the given doubles (one common power-of-two scale); a :class:`QueryError` for
    a NaN or an infinity, which has no sign to give (only the exact path meets them: the filters send them here)."""
    values = [float(v) for v in values]
    for v in values:
        if not math.isfinite(v):
            raise QueryError(f"the predicates take finite coordinates, got {v}")
    ratios = [v.as_integer_ratio() for v in values]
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
