"""In-circle certificates of linearly moving points: the in-circle determinant as a polynomial in time, and the
first time it turns positive.

Four points moving linearly, ``a + va t`` and so on, have an in-circle determinant that is a polynomial of degree
at most 4 in t. It is positive while d lies inside the circle through counter-clockwise a, b, c: the moment it turns
positive, the Delaunay edge between the triangle and d must flip. Both the kinetic mesh update and the event
prediction of Algorithm 1 are built on these two kernels.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._jit import jit, jit_inline
from .errors import QueryError
from .scene import read_floats, read_pairs

__all__ = ["incircle_polynomial", "first_inside_exact"]


def incircle_polynomial(a: ArrayLike, va: ArrayLike, b: ArrayLike, vb: ArrayLike, c: ArrayLike, vc: ArrayLike,
                        d: ArrayLike, vd: ArrayLike) -> np.ndarray:
    """Coefficients (K, 5), ascending powers of t, of the in-circle determinant of linearly moving points.

    ``D(t) = incircle(a + va t, b + vb t, c + vc t, d + vd t)``, positive when d is inside the circle through
    counter-clockwise a, b, c (see :func:`topochannel.predicates.incircle`).

    Parameters
    ----------
    a, b, c, d : (K, 2) arrays, m
        Positions at t = 0. Each argument is read as rows of two and broadcast to the longest (a (2,) array is one
        row for every K).
    va, vb, vc, vd : (K, 2) arrays, m/s

    Returns
    -------
    (K, 5) float64 ndarray
        Coefficient j in m^4 / s^j, for t in s; computed in floating point from the differences to d (no exact
        fallback), so overflow gives inf or NaN.

    Raises
    ------
    QueryError
        A ``ValueError`` too: where an argument is not of numbers, not (2,) or (K, 2), or the rows do not broadcast
        to one K.
    """
    names = ("a", "va", "b", "vb", "c", "vc", "d", "vd")
    args = [read_pairs(v, lambda what, name=name: QueryError(f"{name} {what}")) for v, name in
            zip((a, va, b, vb, c, vc, d, vd), names)]
    k = max(len(v) for v in args)
    if any(len(v) not in (1, k) for v in args):
        raise QueryError(f"a, va, b, vb, c, vc, d and vd must each be one row or K rows, got "
                         f"{', '.join(str(len(v)) for v in args)}")
    return _incircle_polynomials(*args)


def _incircle_polynomials(*args: np.ndarray) -> np.ndarray:
    """:func:`incircle_polynomial` of float (K, 2) or (1, 2) arrays (the events' own), broadcast to the longest."""
    k = max(len(v) for v in args)
    return _incircle_polys(*(np.ascontiguousarray(np.broadcast_to(v, (k, 2))) for v in args))


@jit
def _incircle_poly(ax, ay, avx, avy, bx, by, bvx, bvy, cx, cy, cvx, cvy, dx, dy, dvx, dvy):
    """The five coefficients, ascending, as a tuple: scalars in and out, so a hot loop passes no arrays."""
    c0, c1, c2, c3, c4, _, _ = _incircle_poly_reach(ax, ay, avx, avy, bx, by, bvx, bvy, cx, cy, cvx, cvy,
                                                    dx, dy, dvx, dvy)
    return c0, c1, c2, c3, c4


@jit
def _incircle_poly_reach(ax, ay, avx, avy, bx, by, bvx, bvy, cx, cy, cvx, cvy, dx, dy, dvx, dvy):
    """:func:`_incircle_poly`'s five coefficients, then the largest squared distance of a, b and c from d at t = 0
    and the largest squared speed of the three relative to d (what bounds the polynomial's terms over a window)."""
    return _relative_poly_reach(ax - dx, avx - dvx, ay - dy, avy - dvy, bx - dx, bvx - dvx, by - dy, bvy - dvy,
                                cx - dx, cvx - dvx, cy - dy, cvy - dvy)


@jit_inline
def _relative_poly_reach(xa0, xa1, ya0, ya1, xb0, xb1, yb0, yb1, xc0, xc1, yc0, yc1):
    """:func:`_incircle_poly_reach` of a, b and c relative to d: each ``(x0 + x1 t, y0 + y1 t)``. Inlined, so that
    a loop over many quads (:func:`topochannel.kinetic._quad_polys`) compiles to vector instructions."""
    # Each point's squared length is s0 + s1 t + s2 t^2.
    sa0, sa1, sa2 = xa0 * xa0 + ya0 * ya0, 2 * (xa0 * xa1 + ya0 * ya1), xa1 * xa1 + ya1 * ya1
    sb0, sb1, sb2 = xb0 * xb0 + yb0 * yb0, 2 * (xb0 * xb1 + yb0 * yb1), xb1 * xb1 + yb1 * yb1
    sc0, sc1, sc2 = xc0 * xc0 + yc0 * yc0, 2 * (xc0 * xc1 + yc0 * yc1), xc1 * xc1 + yc1 * yc1
    # Cross products x_p y_q - x_q y_p as polynomials of degree 2.
    bc0, bc1, bc2 = xb0 * yc0 - xc0 * yb0, (xb0 * yc1 + xb1 * yc0) - (xc0 * yb1 + xc1 * yb0), xb1 * yc1 - xc1 * yb1
    ca0, ca1, ca2 = xc0 * ya0 - xa0 * yc0, (xc0 * ya1 + xc1 * ya0) - (xa0 * yc1 + xa1 * yc0), xc1 * ya1 - xa1 * yc1
    ab0, ab1, ab2 = xa0 * yb0 - xb0 * ya0, (xa0 * yb1 + xa1 * yb0) - (xb0 * ya1 + xb1 * ya0), xa1 * yb1 - xb1 * ya1
    return (sa0 * bc0 + sb0 * ca0 + sc0 * ab0,
            (sa0 * bc1 + sa1 * bc0) + (sb0 * ca1 + sb1 * ca0) + (sc0 * ab1 + sc1 * ab0),
            (sa0 * bc2 + sa1 * bc1 + sa2 * bc0) + (sb0 * ca2 + sb1 * ca1 + sb2 * ca0)
            + (sc0 * ab2 + sc1 * ab1 + sc2 * ab0),
            (sa1 * bc2 + sa2 * bc1) + (sb1 * ca2 + sb2 * ca1) + (sc1 * ab2 + sc2 * ab1),
            sa2 * bc2 + sb2 * ca2 + sc2 * ab2, max(sa0, sb0, sc0), max(sa2, sb2, sc2))


BERNSTEIN_MARGIN = 1e-9  # of sum |c_j| T^j: far above the rounding of the coefficients and of the root finding
SCALE_RANGE = (1e-280, 1e280)  # sum |c_j| T^j within which the Bernstein tests give a verdict


@jit_inline
def _end_reach(c0, c1, c2, c3, c4, t, t2, t3, t4):
    """``c0`` plus the positive higher terms at ``t`` (its powers ``t2``..``t4`` given): an upper bound of the
    polynomial on [0, t], the first test of :func:`_settled` and :func:`_below`. A NaN coefficient past ``c0``
    is passed by (``max``): callers that need it refuse coefficients that are not finite."""
    return c0 + max(c1, 0.0) * t + max(c2, 0.0) * t2 + max(c3, 0.0) * t3 + max(c4, 0.0) * t4


@jit
def _settled(c0, c1, c2, c3, c4, t_end):
    """Whether ``c0 + c1 t + ... + c4 t^4`` is never positive on [0, t_end] (t_end > 0), by two sufficient tests on
    scalars only, so a hot loop can ask before it passes any array; the bound of :func:`_first_inside`.

    First: ``c0`` plus the positive higher terms at ``t_end`` is negative. Then: every Bernstein coefficient of the
    polynomial on [0, t_end] is below ``-BERNSTEIN_MARGIN`` times ``sum |c_j| t_end^j`` (the polynomial lies
    below the largest of them). The margin is far above every rounding error of the root finding, which would then
    find no positive value either: a polynomial settled here gets the same answer (inf) as without the test.
    """
    return _settles(c0, c1, c2, c3, c4, t_end)


@jit_inline
def _settles(c0, c1, c2, c3, c4, t_end):
    """:func:`_settled` without branches: both tests computed, then combined, so that a loop of them over many
    polynomials compiles to vector instructions (:func:`topochannel.kinetic._quad_verdicts`)."""
    t2 = t_end * t_end
    t3 = t2 * t_end
    t4 = t3 * t_end
    first = not _end_reach(c0, c1, c2, c3, c4, t_end, t2, t3, t4) >= 0
    # Bernstein coefficients of degree 4 on [0, 1] in s = t / t_end (:func:`_bernstein_max`), with a_j = c_j t_end^j.
    # Below t4 = 2.3e-308 the powers of t_end are subnormal: too coarse for the margin.
    a1, a2, a3, a4 = c1 * t_end, c2 * t2, c3 * t3, c4 * t4
    scale = abs(c0) + abs(a1) + abs(a2) + abs(a3) + abs(a4)  # in SCALE_RANGE: no margin underflows, no term overflows
    bernstein = ((c0 < 0) & (t4 >= 2.3e-308) & (c0 + 0.25 * a1 < 0) & (SCALE_RANGE[0] < scale)
                 & (scale < SCALE_RANGE[1]) & (_bernstein_max(c0, a1, a2, a3, a4) < -BERNSTEIN_MARGIN * scale))
    return (t_end > 0) & (first | bernstein)


@jit_inline
def _bernstein_max(c0, a1, a2, a3, a4):
    """The largest Bernstein coefficient of degree 4 on [0, 1] of ``c0 + a1 s + ... + a4 s^4``: ``b_k = sum_j C(k,
    j) / C(4, j) a_j``. The polynomial lies below it there."""
    return max(c0, c0 + 0.25 * a1, c0 + 0.5 * a1 + a2 / 6.0, c0 + 0.75 * a1 + 0.5 * a2 + 0.25 * a3,
               c0 + a1 + a2 + a3 + a4)


@jit
def _ends_positive(c0, c1, c2, c3, c4, t_end):
    """Whether ``c0 + c1 t + ... + c4 t^4`` is positive at ``t_end`` (> 0) by more than ``BERNSTEIN_MARGIN``
    times ``sum |c_j| t_end^j``: then it turns positive in [0, t_end], and the root finding, whose roundings are far
    below the margin, finds where (the mirror of :func:`_settled`: a certificate sure to fail in its window, known
    without its root). Compiled, scalars only."""
    if not t_end > 0:
        return False
    a1 = c1 * t_end
    a2 = c2 * t_end * t_end
    a3 = c3 * t_end * t_end * t_end
    a4 = c4 * t_end * t_end * t_end * t_end
    scale = abs(c0) + abs(a1) + abs(a2) + abs(a3) + abs(a4)
    if not SCALE_RANGE[0] < scale < SCALE_RANGE[1]:
        return False
    return c0 + a1 + a2 + a3 + a4 > BERNSTEIN_MARGIN * scale


@jit_inline
def _below(c0, c1, c2, c3, c4, t_end, margin):
    """Whether ``c0 + c1 t + ... + c4 t^4`` stays below ``-margin`` on [0, t_end] (t_end > 0, margin >= 0), by the
    two bounds of :func:`_settled` (``c0`` plus the positive higher terms at ``t_end``; the largest Bernstein
    coefficient on [0, t_end]), each an upper bound of the polynomial there; False for a coefficient that is not
    finite (``max`` passes a NaN by). Compiled, scalars only, without branches (both bounds computed, then
    combined), so that a loop of them over many polynomials compiles to vector instructions."""
    t2 = t_end * t_end
    t3 = t2 * t_end
    t4 = t3 * t_end
    finite = abs(c0) + abs(c1) + abs(c2) + abs(c3) + abs(c4) < np.inf
    reach = _end_reach(c0, c1, c2, c3, c4, t_end, t2, t3, t4)
    top = _bernstein_max(c0, c1 * t_end, c2 * t2, c3 * t3, c4 * t4)
    return (t_end > 0) & (margin >= 0) & finite & ((reach < -margin) | (top < -margin))


@jit
def _first_inside_of(c0, c1, c2, c3, c4, t_end, coef, ws):
    """:func:`_first_inside` of the degree-4 polynomial ``c0 + c1 t + ... + c4 t^4``: the bound test on the
    scalars first, and ``coef`` (5,) filled only for the root finding that test cannot spare."""
    if _settled(c0, c1, c2, c3, c4, t_end):
        return np.inf
    coef[0], coef[1], coef[2], coef[3], coef[4] = c0, c1, c2, c3, c4
    if not t_end > 0:
        return _first_inside(coef, t_end, ws)
    return _first_positive(coef, t_end, ws)  # _settled said no already: _first_inside would only repeat it


@jit
def _incircle_polys(a, va, b, vb, c, vc, d, vd):
    out = np.empty((a.shape[0], 5))
    for i in range(a.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4] = _incircle_poly(
            a[i, 0], a[i, 1], va[i, 0], va[i, 1], b[i, 0], b[i, 1], vb[i, 0], vb[i, 1],
            c[i, 0], c[i, 1], vc[i, 0], vc[i, 1], d[i, 0], d[i, 1], vd[i, 0], vd[i, 1])
    return out


@jit
def _polyval(coef, t):
    out = 0.0
    for k in range(len(coef) - 1, -1, -1):
        out = out * t + coef[k]
    return out


def first_inside_exact(coef: np.ndarray, t_end: np.ndarray) -> np.ndarray:
    """First time in [0, t_end] from which each polynomial is positive; inf where it never turns positive there.

    The real roots of the polynomial's derivatives, from the highest down, cut the window into pieces on which the
    polynomial is monotone; the first piece on which it turns positive holds the answer, found by bisection to the
    last bit. Tangencies that do not turn positive do not count. A polynomial positive right from 0 gives 0.

    Parameters
    ----------
    coef : (K, n) array, ascending powers, n <= 5 (the in-circle polynomials are of degree 4 at most)
        Coefficient j in (unit of the polynomial) / s^j, for t in s; finite (callers refuse others).
    t_end : (K,) array, s
        Window ends, broadcast to (K,). A window end that is not > 0 (NaN included) leaves only the sign at 0.

    Returns
    -------
    (K,) float64 ndarray, s
        The first time, in [0, t_end]; 0 where the polynomial is positive at 0 (or 0 there and rising), inf where
        it never turns positive in the window (a window end not > 0: 0 where ``coef[:, 0] > 0``, else inf).

    Raises
    ------
    QueryError
        A ``ValueError`` too: where ``coef`` is not 2-D with 1 to 5 columns of numbers, or ``t_end`` not numbers,
        one or one per row.
    """
    coef = read_floats(coef, lambda what: QueryError(f"coef {what}"))
    if coef.ndim != 2 or not 1 <= coef.shape[1] <= 5:
        raise QueryError(f"coef must be (K, n) with n <= 5 coefficients (degree 4 at most), got {coef.shape}")
    ends = read_floats(t_end, lambda what: QueryError(f"t_end {what}"))
    if ends.shape not in ((), (1,), coef.shape[:1]):
        raise QueryError(f"t_end must be one time or one per row ({len(coef)},), got shape {ends.shape}")
    return _first_inside_rows(coef, ends)


def _first_inside_rows(coef: np.ndarray, t_end: np.ndarray) -> np.ndarray:
    """:func:`first_inside_exact` of a (K, n) float array and one end time or K (the events' own)."""
    t_end = np.ascontiguousarray(np.broadcast_to(np.asarray(t_end, dtype=float), coef.shape[:1]))
    return _first_inside_many(np.ascontiguousarray(coef, dtype=float), t_end)


@jit
def _first_inside_many(coef, t_end):
    out = np.full(coef.shape[0], np.inf)
    ws = workspace()
    for i in range(coef.shape[0]):
        out[i] = _first_inside(coef[i], t_end[i], ws)
    return out


@jit
def workspace():
    """Scratch space of :func:`_first_inside` (rows 0-4: derivatives, 5 and 6: breakpoints), reused across calls.

    Returns
    -------
    (7, 6) float64 ndarray
        Uninitialised; overwritten by each call that is given it.
    """
    return np.empty((7, 6))


@jit
def _first_inside(coef, t_end, ws):
    n = len(coef)
    if not t_end > 0:
        return 0.0 if _polyval(coef, 0.0) > 0 else np.inf  # a zero-length window: only the sign at 0 counts
    # On [0, T] a polynomial is at most c0 + sum of its positive higher terms at T: where that bound is negative it
    # never turns positive, and most quads are settled here without root finding. Degree 4 (every in-circle
    # certificate) goes through _settled, the one test the kinetic update asks on scalars, which adds the Bernstein
    # bound.
    if n == 5:
        if _settled(coef[0], coef[1], coef[2], coef[3], coef[4], t_end):
            return np.inf
    else:
        bound = coef[0]
        power = 1.0
        for j in range(1, n):
            power *= t_end
            bound += max(coef[j], 0.0) * power
        if not bound >= 0:
            return np.inf
    return _first_positive(coef, t_end, ws)


@jit
def _first_positive(coef, t_end, ws):
    """:func:`_first_inside` past its bound tests (``t_end`` > 0): the derivative chain and its roots."""
    n = len(coef)
    # Terms below 1e-13 of the largest over the window are dropped.
    top = 0.0
    power = 1.0
    for j in range(n):
        top = max(top, abs(coef[j]) * power)
        power *= t_end
    deg = 0
    power = 1.0
    for j in range(n):
        if abs(coef[j]) * power > 1e-13 * top:
            deg = j
        power *= t_end
    if deg == 0:
        return 0.0 if coef[0] > 0 else np.inf
    # Derivatives of every order: row r holds the r-th derivative's coefficients. Rows are read by index, not as
    # views: a view costs a reference count each.
    for j in range(deg + 1):
        ws[0, j] = coef[j]
    for j in range(deg + 1, 6):
        ws[0, j] = 0.0
    for r in range(1, deg + 1):
        for j in range(6):
            ws[r, j] = ws[r - 1, j + 1] * (j + 1) if j + 1 <= deg else 0.0
    # Breakpoints of monotone pieces, from the highest derivative down: the roots of derivative r split [0, T] into
    # pieces on which derivative r - 1 is monotone, so each holds at most one root of it. Row 5 holds the current
    # breakpoints, row 6 the next. Where the first derivative keeps its sign on the whole window, every level above
    # would leave the one piece [0, T]: the chain is skipped, with the same answer.
    ws[5, 0], ws[5, 1] = 0.0, t_end
    m = 2
    top_level = deg - 1
    if top_level >= 1 and _one_sign(ws, top_level, t_end):
        top_level = 0
    for r in range(top_level, -1, -1):
        ws[6, 0] = 0.0
        k = 1
        for p in range(m - 1):
            lo, hi = ws[5, p], ws[5, p + 1]
            flo, fhi = _polyval_row(ws, r, deg, lo), _polyval_row(ws, r, deg, hi)
            if r == 0:
                if flo > 0 or (fhi > 0 and hi > lo):
                    # The first piece on which the polynomial is positive: from lo if it is there already.
                    return lo if flo >= 0 else _root(ws, r, deg, lo, hi, flo)
                continue
            if (flo < 0 < fhi) or (fhi < 0 < flo):
                ws[6, k] = _root(ws, r, deg, lo, hi, flo)
                k += 1
        ws[6, k] = t_end
        for j in range(k + 1):
            ws[5, j] = ws[6, j]
        m = k + 1
    return np.inf


@jit
def _one_sign(ws, d, t_end):
    """Whether row 1 of ``ws`` (the derivative, degree ``d`` in 1..3) is of one strict sign on [0, ``t_end``]: all its
    Bernstein coefficients there beyond ``BERNSTEIN_MARGIN`` times ``sum |c_j| t_end^j`` on the same side of 0 (the
    polynomial lies between the least and the largest), a margin far above the rounding of any evaluation of it.
    Entries 0-3 of the row are read: those above ``d`` must be 0, as the derivative chain leaves them."""
    a0 = ws[1, 0]
    a1 = ws[1, 1] * t_end
    a2 = ws[1, 2] * t_end * t_end
    a3 = ws[1, 3] * t_end * t_end * t_end
    scale = abs(a0) + abs(a1) + abs(a2) + abs(a3)
    if not SCALE_RANGE[0] < scale < SCALE_RANGE[1]:  # where the margin would underflow or the terms overflow
        return False
    if d == 1:
        lo, hi = min(a0, a0 + a1), max(a0, a0 + a1)
    elif d == 2:
        b1, b2 = a0 + 0.5 * a1, a0 + a1 + a2
        lo, hi = min(a0, b1, b2), max(a0, b1, b2)
    else:
        b1, b2, b3 = a0 + a1 / 3.0, a0 + 2.0 * a1 / 3.0 + a2 / 3.0, a0 + a1 + a2 + a3
        lo, hi = min(a0, b1, b2, b3), max(a0, b1, b2, b3)
    margin = BERNSTEIN_MARGIN * scale
    return lo > margin or hi < -margin


@jit
def _polyval_row(ws, r, deg, t):
    """Row ``r`` of ``ws`` (coefficients up to degree ``deg``) at ``t``."""
    out = 0.0
    for k in range(deg, -1, -1):
        out = out * t + ws[r, k]
    return out


@jit
def _root(ws, r, deg, lo, hi, flo):
    """The root of row ``r`` of ``ws`` (a polynomial monotone on [lo, hi] with a sign change there, ``flo`` its value
    at ``lo``), to about the last bit: Newton steps (row ``r + 1`` is the derivative) from the bracket's midpoint,
    bisection wherever a step would leave the bracket."""
    rising = flo < 0
    x = 0.5 * (lo + hi)
    for _ in range(100):
        f = _polyval_row(ws, r, deg, x)
        if f == 0:
            return x
        if (f < 0) == rising:
            lo = x
        else:
            hi = x
        fp = _polyval_row(ws, r + 1, deg, x)
        nx = x - f / fp if fp != 0 else lo
        if not (lo < nx < hi):
            nx = 0.5 * (lo + hi)
            if nx <= lo or nx >= hi:
                return nx
        if abs(nx - x) <= 4e-16 * abs(x):
            return nx
        x = nx
    return x

