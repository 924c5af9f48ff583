"""Kinetic Delaunay update: a mesh carried from one time to a later one by edge flips in time order.

Works on flat index arrays (``simplices`` and ``neighbors`` as in :class:`topochannel.mesh.Mesh`, counter-clockwise,
neighbour ``i`` across the edge opposite vertex ``i``) and linear motion ``base + velocities * t``. Each edge with a
moving node gets the first time its in-circle certificate fails (:mod:`topochannel.certificates`); a heap gives the
earliest; that edge is flipped and the edges around it get new certificates, up to the target time. Lawson's flips
then settle what rounding left, and the edges the float filter cannot decide get the exact sign.

Over a window in which many certificates fall due the update goes another way to the same mesh: it keeps the
triangulation valid, not Delaunay, flipping an edge only where a triangle collapses (three nodes in line), and
Lawson's flips at the target time make it Delaunay (:func:`_collapse_flips`). Most certificate flips of a long
window are undone or redone within it; collapses are a fraction of them, each one triangle's quadratic.

Where four nodes are exactly co-circular both diagonals are Delaunay; every mesh takes the one that avoids the
highest-numbered of the four (:func:`tie_flips`), so that a triangulation depends on the node positions and their
numbering only, not on the backend that made it or the flips that carried it (:func:`settle` brings a backend's
triangulation to that form).
"""

from __future__ import annotations

import heapq
import operator
from dataclasses import dataclass

import numpy as np

from ._jit import jit, jit_inline
from .certificates import (
    _below,
    _end_reach,
    _ends_positive,
    _first_inside_of,
    _relative_poly_reach,
    _settled,
    _settles,
    workspace,
)
from .config import is_finite_number, is_whole_number
from .errors import QueryError
from .predicates import UNDECIDED, _exact_incircle, ccw_sure, incircle_exact, incircle_filter, orient_sign, scratch
from .scene import read_floats, read_ids

__all__ = ["SureEdges", "kinetic_update", "settle", "tie_flips"]

FLIP_GUARD = 1e-9  # s per s of time: a flipped edge's next certificate is sought from this long after the flip
EXACT_ROUNDS = 32  # flips decided by the exact in-circle sign, at most, per update
# Of a quad's scale (see _sure_delaunay), about 4 500 eps: a certificate below it through its window is decided at the
# end by some 100 times every rounding between the two (positions, coefficients, the float filter's bound)
SURE_MARGIN = 1e-12
# s past an update's end: how far ahead a sure edge is claimed so for the next update of the same motion
# (:meth:`topochannel.mesh.Mesh.moved` carries the claims along a chain of predicted meshes)
SURE_AHEAD = 1.0
# Certificates open after an update's first pass, per triangle, past which it keeps the triangulation valid by collapse
# flips and leaves the Delaunay flips to Lawson's pass at its end (fewer flips over a long window than one per
# certificate; see _collapse_flips)
COLLAPSE_FROM = 0.02
QUAD_BLOCK = 64  # rows whose quads the first pass reads before it computes their polynomials together
COLLAPSE_TRIES = 16  # times a collapse whose flip cannot be made yet is put back, past the collapses beside it


def kinetic_update(simplices: np.ndarray, neighbors: np.ndarray, base: np.ndarray, velocities: np.ndarray,
                   t_from: float, t_to: float, rows: np.ndarray | None = None, max_flips: int | None = None,
                   max_due: int | None = None, delaunay_on: np.ndarray | None = None,
                   sure_margin: float = SURE_MARGIN, sure_in: SureEdges | None = None,
                   sure_out: SureEdges | None = None, collapse_from: int | None = None
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """The Delaunay triangulation at ``t_to`` from the one at ``t_from``, by flips; None where it cannot be had so.

    Parameters
    ----------
    simplices, neighbors : (T, 3) int arrays
        The triangulation of ``base + velocities * t_from``.
    base : (M, 2) array, m
        Positions at time 0.
    velocities : (M, 2) array, m/s
    t_from, t_to : float, s
    rows : (T,) bool array, optional
        Update only the edges between these triangles (a restricted update): an edge with a triangle outside on
        either side is held, and the triangles outside keep their nodes (their neighbour entries across the
        frontier follow the flips inside, so that they point at the rows that now hold those edges). Where every
        held edge keeps its diametral circle empty of nodes through the window, the update of the whole mesh never
        flips it (both opposite angles stay below 90 degrees, whatever the opposite nodes), and the rows given come
        out as they would from it the certificate way (``collapse_from=-1``), bit for bit
        (:func:`topochannel.region.region_rows` finds such a set). Default: every row.
    max_flips : int, optional
        Flips at most, in the certificate (or collapse) pass and in Lawson's (default 20 per triangle, and 100).
    max_due : int, optional
        Edges whose certificate fails in the window at most, counted in the first pass over every edge (before any
        flip): past it None at once, the pass left unfinished. The flips that follow are about 1.2-1.4 times that
        count, so a caller can tell from it, for at most the cost of that pass, where a new triangulation is the
        cheaper way (default: no bound).
    delaunay_on : (M, 2) array, m, optional
        Points on which the rows are the exactly Delaunay triangulation with co-circular ties broken by
        :func:`tie_flips`, their neighbour entries in step (every :class:`topochannel.mesh.Mesh` is so on its
        ``points``): then an edge between two triangles that no flip touches, whose four nodes are static and at
        their ``delaunay_on`` positions in ``base`` to the bit, is not tested again at ``t_to``, and the neighbour
        entries are checked where flips were only. The result is the same; with rows that are not so (not checked),
        it may not be Delaunay, nor its entries in step (default None: every edge is tested).
    sure_margin : float, dimensionless
        Of a quad's scale: after the flips, Lawson's pass goes by the edges whose certificate stayed this far below
        zero through the window, between rows no flip touched (the float filter surely finds them Delaunay; see
        :data:`SURE_MARGIN`, the default). ``np.inf`` visits every edge; the result is the same either way.
    sure_in : SureEdges, optional
        Claims on these rows, as ``sure_out`` of the update that made them gave them, under the same ``base``,
        ``velocities`` and ``sure_margin``, ending at ``t_from``: an edge claimed through ``t_to`` or later is
        passed by unread (neither due nor visited by Lawson's pass). The result is the same as without it; with
        claims not so made, it may not be Delaunay. Not read where ``t_to`` is before ``t_from`` (a claim holds
        from the start of the update that made it on).
    sure_out : SureEdges, optional
        Written where the update succeeds (:meth:`SureEdges.empty` of the triangle count): its claims on the
        result, each edge found sure through the window's end or :data:`SURE_AHEAD` past it, or carried
        from ``sure_in``; nothing where the update is restricted by ``rows``, goes back in time or returns None.
    collapse_from : int, optional
        Certificates open after the first pass (its bounds do not settle them: nearly all fail in the window) past
        which the update takes the other way there: instead of a flip per failing certificate in time order, the
        triangulation is kept valid by a flip wherever a triangle collapses (its three nodes in line: the edge
        across its middle node is flipped), and Lawson's flips at ``t_to`` make it Delaunay. Over a long window most
        certificate flips are undone or redone later in it; collapses are fewer and a collapse's certificate is one
        triangle's, not a quad's. Where a collapse cannot be followed (a node crossing the hull, several collapsing
        at once so that no flip keeps both triangles upright), a check fails or the exact rounds run out, the update
        goes the certificate way from the start. Either way gives the one Delaunay mesh; the collapse way can give
        it where the certificate way gives None (a certificate lost to rounding). -1 never takes it, 0 wherever a
        certificate is open. Default :data:`COLLAPSE_FROM` per triangle; restricted updates (``rows``) never take
        it.

    Returns
    -------
    (simplices, neighbors) at ``t_to`` (same triangle count, rows rewritten in place of copies), or None where the
    hull's nodes move, a node would leave the hull, a triangle (of ``rows``) turns over at ``t_to`` (a certificate
    lost to rounding, or a held edge crossed), more certificates fall due than ``max_due``, the flips pass their
    bound (``max_flips``), the neighbour entries come out of step (a flip where two nodes met on one spot), or the
    exact rounds (:data:`EXACT_ROUNDS`) run out. The two are (T, 3) int64 arrays, copies: the inputs are not
    written.

    Raises
    ------
    QueryError
        A ``ValueError`` too: where ``simplices`` is not a (T, 3) array of integer ids of the M nodes,
        ``neighbors`` not one of the T triangles or -1, ``base``, ``velocities`` or ``delaunay_on`` not an (M, 2)
        array of finite numbers, ``t_from`` or ``t_to`` not a finite number, ``max_flips`` or ``max_due`` not a
        whole number >= 0, ``rows`` not a (T,) mask, ``sure_in`` or ``sure_out`` not of the rows' shape or the two
        sharing memory, ``collapse_from`` not an integer from -1 up or ``sure_margin`` below :data:`SURE_MARGIN`
        (or NaN).
    """
    base = _points(base, "base")
    vel = _points(velocities, "velocities", base.shape)
    simp, nbr = _rows(simplices, neighbors, len(base))
    if delaunay_on is not None:
        delaunay_on = _points(delaunay_on, "delaunay_on", base.shape)
    if rows is not None and np.asarray(rows).dtype != np.bool_:  # 0.5 was read as True
        raise QueryError(f"rows must be a ({len(simp)},) bool mask of the triangles, got {np.asarray(rows).dtype}")
    return _update(simp, nbr, base, vel, _seconds(t_from, "t_from"), _seconds(t_to, "t_to"), rows,
                   _count(max_flips, "max_flips"), _count(max_due, "max_due"), delaunay_on, sure_margin, sure_in,
                   sure_out, collapse_from)


def _points(value, name: str, shape: tuple | None = None) -> np.ndarray:
    """``value`` as a C-contiguous (M, 2) float array of finite numbers (of ``shape``, where given); else
    :class:`QueryError` naming ``name``."""
    pts = read_floats(value, lambda what: QueryError(f"{name} {what}"))
    if (pts.ndim != 2 or pts.shape[1] != 2) if shape is None else pts.shape != shape:
        want = "an (M, 2) array" if shape is None else f"a {shape} array"
        raise QueryError(f"{name} must be {want}, got shape {pts.shape}")
    if not np.isfinite(pts).all():
        raise QueryError(f"{name} must be finite, got a NaN or infinite coordinate in row "
                         f"{int(np.argmax(~np.isfinite(pts).all(axis=1)))}")
    return pts


def _rows(simplices, neighbors, m: int) -> tuple[np.ndarray, np.ndarray]:
    """``simplices`` (T, 3) ids of the ``m`` nodes and ``neighbors`` (T, 3) ids of the T triangles or -1, as intp
    arrays; else :class:`QueryError` (the compiled flips would read past the arrays)."""
    simp = read_ids(simplices, m, QueryError, "simplices", "nodes", (None, 3))
    return simp, read_ids(neighbors, len(simp), QueryError, "neighbors", "triangles or -1", (len(simp), 3), low=-1)


def _seconds(value, name: str) -> float:
    """``value`` as a finite float (a time, s); else :class:`QueryError` naming ``name``."""
    if not is_finite_number(value):
        raise QueryError(f"{name} must be a finite number (s), got {value!r:.60}")
    return float(value)


def _count(value, name: str) -> int | None:
    """``value`` as an int >= 0, or None for None; else :class:`QueryError` naming ``name``."""
    if value is None:
        return None
    if not is_whole_number(value) or value < 0:
        raise QueryError(f"{name} must be None or a whole number >= 0, got {value!r:.60}")
    return int(value)


def _update(simplices, neighbors, base, vel, t_from, t_to, rows=None, max_flips=None, max_due=None, delaunay_on=None,
            sure_margin=SURE_MARGIN, sure_in=None, sure_out=None, collapse_from=None
            ) -> tuple[np.ndarray, np.ndarray] | None:
    """:func:`kinetic_update` on checked arrays (float64 positions and velocities, integer rows of ids in range,
    finite times): the mesh's own, which it checked when it took them."""
    base = np.ascontiguousarray(base, dtype=float)
    vel = np.ascontiguousarray(vel, dtype=float)
    simp = np.array(simplices, dtype=np.int64)
    nbr = np.array(neighbors, dtype=np.int64)
    max_flips = 20 * len(simp) + 100 if max_flips is None else int(max_flips)
    max_due = 3 * len(simp) if max_due is None else int(max_due)  # an edge is due once in the first pass at most
    if max_due < 0:
        raise QueryError(f"max_due must be >= 0, got {max_due}")
    if collapse_from is None:
        collapse_from = int(COLLAPSE_FROM * len(simp))
    elif not is_whole_number(collapse_from) or collapse_from < -1:
        raise QueryError(f"collapse_from must be an integer >= -1 (-1: never), got {collapse_from!r}")
    collapse_from = int(collapse_from)
    if rows is not None:
        collapse_from = -1
    unsure = np.zeros(simp.shape, dtype=np.bool_)
    if rows is None:
        valid = np.ones(len(simp), dtype=np.bool_)
    else:
        valid = np.asarray(rows, dtype=np.bool_)
        if valid.shape != (len(simp),):
            raise QueryError(f"rows must be a ({len(simp)},) bool mask of the triangles, got shape {valid.shape}")
    if delaunay_on is None:
        trusted = np.empty((0, 2))
    else:
        trusted = np.ascontiguousarray(delaunay_on, dtype=float)
        if trusted.shape != base.shape:
            raise QueryError(f"delaunay_on must be of base's shape {base.shape}, got {trusted.shape}")
    sure_margin = float(sure_margin)
    if not sure_margin >= SURE_MARGIN:
        raise QueryError(f"sure_margin must be >= SURE_MARGIN = {SURE_MARGIN} (rounding needs it), got {sure_margin}")
    before = np.ascontiguousarray(simplices, dtype=np.int64)  # not written: ``simp`` is a copy
    no_times, no_rows = np.empty((0, 3)), np.empty(0, dtype=np.bool_)
    t_in, r_in = (no_times, no_rows) if sure_in is None else sure_in._checked(simp.shape, "sure_in")
    t_out, r_out = (no_times, no_rows) if sure_out is None else sure_out._checked(simp.shape, "sure_out")
    if sure_in is not None and sure_out is not None and (np.may_share_memory(t_in, t_out)
                                                         or np.may_share_memory(r_in, r_out)):
        raise QueryError("sure_in and sure_out must not share memory: the update reads the one as it writes the other")
    if rows is not None or not float(t_to) >= float(t_from):
        # A restricted update, or one back in time (a claim holds from its update's start on), takes and claims
        # nothing ahead.
        if sure_out is not None:
            sure_out.clear()
        t_in, r_in, t_out, r_out = no_times, no_rows, no_times, no_rows
    guard = FLIP_GUARD * max(1.0, abs(float(t_to)))

    def run(way: int) -> tuple[tuple[np.ndarray, np.ndarray] | None, bool]:
        state = _kinetic_update(simp, nbr, base, vel, float(t_from), float(t_to), max_flips, max_due, guard, unsure,
                                valid, trusted, sure_margin, t_in, r_in, t_out, r_out, before, way)
        if state == _RETRY:
            return None, True
        collapsed = state >= _BY_COLLAPSES
        state -= _BY_COLLAPSES if collapsed else 0
        return _settled_rows(state, simp, nbr, base, vel, float(t_to), max_flips, unsure, valid, before,
                             r_out), collapsed

    result, collapsed = run(collapse_from)
    if result is None and collapsed:
        # A collapse the flips could not follow, a check failed, or more undecided edges were left to the exact
        # rounds than they take: the certificate way, from the start.
        simp[:] = before
        nbr[:] = neighbors
        unsure[:] = False
        result, _ = run(-1)
    if result is None and sure_out is not None:
        sure_out.clear()  # a pass cut short leaves claims of the rows it read, on rows no result holds
    return result


@dataclass
class SureEdges:
    """Edges of a triangulation known to stay Delaunay ahead, under one motion: what a kinetic update hands to the
    next one of the same motion (:func:`kinetic_update`'s ``sure_in`` and ``sure_out``), so that a chain of
    updates reads again only the edges that flips changed or whose claim ran out.

    Attributes
    ----------
    times : (T, 3) float array, s
        Per slot, the time through which the float filter surely finds that edge Delaunay (held at each edge's
        slot in its lower-numbered row; ``-inf`` for none).
    rows : (T,) bool array
        The rows no flip rewrote in the update that made the times: a time holds only between two such rows.
    """

    times: np.ndarray
    rows: np.ndarray

    @classmethod
    def empty(cls, n_triangles: int) -> SureEdges:
        """Room for an update's claims on ``n_triangles`` rows (nothing claimed).

        Parameters
        ----------
        n_triangles : int
            The triangle count T of the mesh the claims are to be on.

        Returns
        -------
        SureEdges
            ``times`` a (T, 3) float64 array of ``-inf``, s; ``rows`` a (T,) bool array of False.
        """
        if not is_whole_number(n_triangles) or n_triangles < 0:
            raise QueryError(f"n_triangles must be a whole number >= 0, got {n_triangles!r:.60}")
        out = cls(np.empty((n_triangles, 3)), np.empty(n_triangles, dtype=np.bool_))
        out.clear()
        return out

    def clear(self) -> None:
        """Claim nothing."""
        self.times[:] = -np.inf
        self.rows[:] = False

    def _checked(self, shape: tuple, name: str) -> tuple[np.ndarray, np.ndarray]:
        ok = (isinstance(self.times, np.ndarray) and self.times.dtype == np.float64 and self.times.shape == shape
              and self.times.flags.c_contiguous and isinstance(self.rows, np.ndarray)
              and self.rows.dtype == np.bool_ and self.rows.shape == shape[:1])
        if not ok:
            raise QueryError(f"{name} must hold a C-contiguous float64 {shape} array of times and a bool "
                             f"({shape[0]},) array of rows (SureEdges.empty({shape[0]}))")
        return self.times, self.rows


def _settled_rows(state: int, simp, nbr, base, vel, t_to: float, max_flips: int, unsure, valid, before, sure_rows):
    """The rows of a kinetic update after its kernel returned ``state``: None where it failed, else with the edges
    the float filter left undecided settled by the exact rounds (None where those run out; the rows their flips
    rewrote cleared in ``sure_rows``)."""
    if state == _FAILED:
        return None
    if state == _SETTLED:  # every edge decided by the float filter: nothing for the exact rounds
        return simp, nbr
    points = base + vel * float(t_to)
    # Signs the expansions cannot give (coordinates outside EXACT_RANGE) are computed with integers here, and the
    # rounds go on with them.
    known = np.zeros(simp.shape, dtype=np.int8)
    w = scratch()
    rounds = EXACT_ROUNDS
    while True:
        status, slot, used = _exact_rounds(simp, nbr, points, max_flips, rounds, w, unsure, known, valid)
        rounds -= used
        if used and sure_rows.shape[0] > 0:
            _rewritten(before, simp, sure_rows)
        if status != 2:
            return (simp, nbr) if status == 1 else None
        t, i = divmod(int(slot), 3)
        a, b, c, d = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], _opposite_one(simp, nbr, t, i)
        known[t, i] = _decided(_integer_sign(points[a], points[b], points[c], points[d]), a, b, c, d)


@jit
def _exact_rounds(simp, nbr, p, max_flips, rounds, w, unsure, known, valid):
    """Settle the edges the float filter left undecided, by the exact in-circle sign: the first such edge (in row
    order) that is not Delaunay is flipped, then Lawson's flips run again; at most ``rounds`` times. ``unsure``
    (T, 3) marks the slots Lawson's flips found undecided (the only candidates: every edge's final state was
    evaluated there); ``known`` (T, 3) holds signs decided elsewhere (1, -1; 0 for none), cleared at each flip.
    Exact ties count as :func:`tie_flips` says.

    Returns (status, slot, rounds used): status 1 when every edge is Delaunay, 0 where the rounds run out or the
    flips fail, 2 where the sign at ``slot`` (``3 t + i``) cannot be had in floats (outside
    :data:`topochannel.predicates.EXACT_RANGE`): decide it, put it in ``known`` and call again. Only edges between
    ``valid`` (T,) rows are candidates (a restricted update).
    """
    for used in range(rounds):
        # Each edge is read from its slot in the lower-numbered triangle, as a scan in row order would.
        for t in range(simp.shape[0]):
            for i in range(3):
                n = nbr[t, i]
                if unsure[t, i] and 0 <= n < t:
                    unsure[t, i] = False
                    for k in range(3):
                        if nbr[n, k] == t:
                            unsure[n, k] = True
        flip_t = -1
        flip_i = -1
        for t in range(simp.shape[0]):
            for i in range(3):
                if not unsure[t, i] or nbr[t, i] <= t or not (valid[t] and valid[nbr[t, i]]):
                    continue
                a, b, c = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
                d = _opposite_one(simp, nbr, t, i)
                # Read from this row the filter may decide an edge Lawson's pass found undecided from the other:
                # a decided 1 is a flip like an exact one.
                verdict = incircle_filter(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1])
                if verdict == -1:
                    continue
                sign = 1 if verdict == 1 else known[t, i]
                if sign == 0:
                    sign = incircle_exact(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1],
                                          w)
                    if sign == UNDECIDED:
                        return 2, 3 * t + i, used
                    sign = _decided(sign, a, b, c, d)
                if sign > 0:
                    flip_t, flip_i = t, i
                    break
            if flip_t >= 0:
                break
        if flip_t < 0:
            return 1, -1, used
        _flip(simp, nbr, flip_t, flip_i)
        unsure[:] = False
        known[:] = 0
        if _lawson(simp, nbr, p, max_flips, unsure, valid, _every_slot(nbr, valid)) < 0:
            return 0, -1, used + 1
    return 0, -1, rounds


@jit
def _consistent(simp, nbr):
    """Whether every neighbour entry is answered by its neighbour across the same edge, reversed: a certificate
    flipped where its four nodes were not in convex position (two nodes meeting on one spot) leaves them out of
    step, which no orientation shows."""
    return _consistent_rows(simp, nbr, np.ones(simp.shape[0], dtype=np.bool_))


@jit
def _consistent_rows(simp, nbr, rows):
    """:func:`_consistent` of the entries of ``rows`` (T,) only."""
    for t in range(simp.shape[0]):
        if not rows[t]:
            continue
        for i in range(3):
            n = nbr[t, i]
            if n < 0:
                continue
            b, c = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            back = 0
            for j in range(3):
                if nbr[n, j] == t and simp[n, (j + 1) % 3] == c and simp[n, (j + 2) % 3] == b:
                    back += 1
            if back != 1:
                return False
    return True


@jit
def _mark_flip(nbr, t, n, moved):
    """Mark in ``moved`` (T,) the rows that the flip of the edge between rows ``t`` and ``n`` (just made) may have put
    out of step: the two rows and the four around them, whose entries :func:`_flip` rewrote or which point at
    them. Every other row and the rows its entries name are as they were."""
    moved[t] = moved[n] = True
    for k in range(3):
        if nbr[t, k] >= 0:
            moved[nbr[t, k]] = True
        if nbr[n, k] >= 0:
            moved[nbr[n, k]] = True


@jit
def _mark_visits(nbr, t, n, valid, visit):
    """Mark in ``visit`` (T, 3) the slots of the edges of rows ``t`` and ``n`` (just flipped), each in its
    lower-numbered row, for Lawson's visits in row order."""
    for r in (t, n):
        for k in range(3):
            m = nbr[r, k]
            if m < 0 or not valid[m]:
                continue
            if m > r:
                visit[r, k] = True
            else:
                for j in range(3):
                    if nbr[m, j] == r:
                        visit[m, j] = True


@jit
def _all_upright(simp, p, valid):
    """Whether every ``valid`` triangle is counter-clockwise at ``p``: the float filter over all rows in one loop
    first (:func:`topochannel.predicates.ccw_sure`; rows outside ``valid`` are read too, so their node ids must be
    in range, as every row of a triangulation's are), the signs row by row only where it leaves one undecided."""
    upright = 0
    for t in range(simp.shape[0]):
        a, b, c = simp[t, 0], simp[t, 1], simp[t, 2]
        upright += (not valid[t]) | ccw_sure(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1])
    if upright == simp.shape[0]:
        return True
    for t in range(simp.shape[0]):
        if not valid[t]:
            continue
        a, b, c = simp[t, 0], simp[t, 1], simp[t, 2]
        if orient_sign(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1]) != 1:
            return False
    return True


@jit
def _flip(simp, nbr, t, i):
    """Flip edge ``i`` of triangle ``t`` in place: triangles (a, b, c) and (d, c, b) become (a, b, d) and
    (a, d, c), keeping their indices."""
    n = nbr[t, i]
    a, b, c = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
    j = 0
    for k in range(3):
        if nbr[n, k] == t:
            j = k
    d = simp[n, j]
    n_ca, n_ab = nbr[t, (i + 1) % 3], nbr[t, (i + 2) % 3]
    n_bd, n_dc = nbr[n, (j + 1) % 3], nbr[n, (j + 2) % 3]
    simp[t, 0], simp[t, 1], simp[t, 2] = a, b, d
    nbr[t, 0], nbr[t, 1], nbr[t, 2] = n_bd, n, n_ab
    simp[n, 0], simp[n, 1], simp[n, 2] = a, d, c
    nbr[n, 0], nbr[n, 1], nbr[n, 2] = n_dc, n_ca, t
    if n_bd >= 0:
        for k in range(3):
            if nbr[n_bd, k] == n:
                nbr[n_bd, k] = t
    if n_ca >= 0:
        for k in range(3):
            if nbr[n_ca, k] == t:
                nbr[n_ca, k] = n


@jit
def _every_slot(nbr, valid):
    """The slots (T, 3) Lawson's flips visit in row order when nothing is known: each edge between two ``valid``
    (T,) rows, in its lower-numbered row."""
    first = np.empty(nbr.shape, dtype=np.bool_)
    for t in range(nbr.shape[0]):
        for i in range(3):
            n = nbr[t, i]
            first[t, i] = n > t and valid[t] and valid[n]
    return first


@jit
def _lawson(simp, nbr, p, max_flips, unsure, valid, first):
    """Flip edges of a valid triangulation (in place) until every edge is locally Delaunay by the float filter (an
    edge whose sign it cannot decide is kept, and its slot marked in ``unsure`` (T, 3)); the number of flips, or -1
    where the adjacency is inconsistent or ``max_flips`` is passed. Only edges between ``valid`` (T,) rows are
    visited (a restricted update).

    The slots marked in ``first`` (T, 3) are visited in reverse row order (:func:`_every_slot` marks every interior
    edge once, in its lower-numbered row); the four edges around each flip are visited next, the last pushed
    first: as one stack of all edges popped from the top would. A caller may leave out of ``first`` an edge the
    filter surely finds Delaunay (see :func:`_kinetic_update`): no flip and no ``unsure`` mark would come of its
    visit, so the flips are the same."""
    marked = np.empty(3 * simp.shape[0], dtype=np.int64)  # the slots of ``first``, ascending
    left = 0
    for slot in range(3 * simp.shape[0]):
        marked[left] = slot
        left += first[slot // 3, slot % 3]
    stack = np.empty(64, dtype=np.int64)
    top = 0
    flips = 0
    while True:
        if top > 0:
            top -= 1
            t, i = stack[top] // 3, stack[top] % 3
        elif left > 0:
            left -= 1
            t, i = marked[left] // 3, marked[left] % 3
        else:
            return flips
        n = nbr[t, i]
        if n < 0 or not valid[n]:
            continue
        a, b, c, d = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], _across(simp, nbr, t, i)
        if d < 0:
            return -1
        verdict = incircle_filter(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1])
        if verdict != 1:
            if verdict == UNDECIDED:
                unsure[t, i] = True
            continue
        stack, top = _flip_pushing(simp, nbr, t, i, stack, top)
        flips += 1
        if flips > max_flips:
            return -1


def tie_flips(a: int, b: int, c: int, d: int) -> bool:
    """Whether edge b-c, between triangles (a, b, c) and (d, c, b) whose four nodes are exactly co-circular, gives
    way to the diagonal a-d: where the highest node id of the four is b or c.

    Both diagonals are Delaunay there. This choice is the Delaunay triangulation of the nodes lifted onto the
    paraboloid and then each raised by an infinitesimal that grows with its id (a symbolic perturbation): one
    consistent rule, so that Lawson's flips under it reach one triangulation from any start, the highest-numbered
    node of a co-circular polygon getting no diagonal. The compiled code (the kinetic update, :func:`settle`, the
    incremental backend) calls its compiled form, ``_tie_flips``, on ids it holds.

    Parameters
    ----------
    a, b, c, d : int
        Node ids, integers >= 0 (numpy's too): triangle (a, b, c) and the node d across its edge b-c.

    Returns
    -------
    bool
        Whether ``max(b, c) > max(a, d)``.

    Raises
    ------
    QueryError
        A ``ValueError`` too: where an id is not an integer >= 0 (a bool, a fraction, a string).
    """
    ids = []
    for name, v in zip("abcd", (a, b, c, d)):
        try:
            i = -1 if isinstance(v, (bool, np.bool_)) else operator.index(v)
        except TypeError:
            i = -1
        if i < 0:
            raise QueryError(f"{name} must be a node id, an integer >= 0, got {v!r}")
        ids.append(i)
    a, b, c, d = ids
    return max(b, c) > max(a, d)  # as _tie_flips, in Python's integers


@jit
def _tie_flips(a, b, c, d):
    """:func:`tie_flips`, compiled, on ids the caller holds (not checked)."""
    return max(b, c) > max(a, d)


@jit
def _decided(sign, a, b, c, d):
    """The in-circle sign of d against triangle (a, b, c) with exact ties broken by :func:`tie_flips`: 1 (flip
    edge b-c) or -1 (keep it)."""
    if sign == 0:
        return 1 if _tie_flips(a, b, c, d) else -1
    return 1 if sign > 0 else -1


def settle(simplices: np.ndarray, neighbors: np.ndarray, points: np.ndarray, max_flips: int | None = None) -> int:
    """Bring a Delaunay triangulation, or one close to it (a rounding backend's), to the exactly Delaunay one with
    co-circular ties broken by :func:`tie_flips`, by Lawson's flips with exact signs, in place.

    Parameters
    ----------
    simplices, neighbors : (T, 3) int64 arrays
        Counter-clockwise triangles (neighbour ``i`` across the edge opposite vertex ``i``), rewritten in place; the
        flipped rows are no longer rotated to their lowest node id.
    points : (M, 2) array, m
    max_flips : int, optional
        Flips at most (default 20 per triangle, and 100).

    Returns
    -------
    int
        The number of flips, or -1 where the neighbour entries are out of step or the flips pass their bound.

    Raises
    ------
    QueryError
        A ``ValueError`` too: where ``simplices`` and ``neighbors`` are not writable C-contiguous (T, 3) int64
        arrays (the flips are written to them) of ids of the M nodes and of the T triangles or -1, ``points`` not an
        (M, 2) array of finite numbers, or ``max_flips`` not a whole number >= 0.
    """
    p = _points(points, "points")
    for name, rows in (("simplices", simplices), ("neighbors", neighbors)):
        if not (isinstance(rows, np.ndarray) and rows.dtype == np.int64 and rows.flags.c_contiguous
                and rows.flags.writeable):
            kind = type(rows).__name__
            if isinstance(rows, np.ndarray):
                kind = f"a {'' if rows.flags.writeable else 'read-only '}{rows.dtype} array"
            raise QueryError(f"{name} must be a writable C-contiguous int64 array (settle flips in place), got {kind}")
    _rows(simplices, neighbors, len(p))
    return _settled_flips(simplices, neighbors, p, _count(max_flips, "max_flips"))


def _settled_flips(simplices: np.ndarray, neighbors: np.ndarray, p: np.ndarray, max_flips: int | None) -> int:
    """:func:`settle` on checked arrays: the mesh's own."""
    max_flips = 20 * len(simplices) + 100 if max_flips is None else int(max_flips)
    flips = _settle(simplices, neighbors, p, max_flips, scratch())
    if flips == -2:  # a sign outside EXACT_RANGE: the same flips with integer signs, in Python
        flips = _settle_integers(simplices, neighbors, p, max_flips)
    return int(flips)


@jit
def _settle(simp, nbr, p, max_flips, w):
    """:func:`settle`'s flips: every interior edge is visited once, and the four around each flip after it; -2 at
    the first sign the expansions cannot give (the triangulation is then partly settled, and still valid)."""
    stack = np.empty(64, dtype=np.int64)
    top = 0
    flips = 0
    slot = -1
    last = 3 * simp.shape[0]
    while True:
        if top > 0:
            top -= 1
            t, i = stack[top] // 3, stack[top] % 3
        else:
            # The next edge in row order, read from its lower-numbered triangle (a slot flipped since is read
            # afresh: it may hold another edge now).
            slot += 1
            while slot < last and not nbr[slot // 3, slot % 3] > slot // 3:
                slot += 1
            if slot >= last:
                return flips
            t, i = slot // 3, slot % 3
        if nbr[t, i] < 0:
            continue
        a, b, c, d = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], _across(simp, nbr, t, i)
        if d < 0:
            return -1
        sign = incircle_filter(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1])
        if sign == UNDECIDED:
            sign = incircle_exact(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[d, 0], p[d, 1], w)
            if sign == UNDECIDED:
                return -2
            sign = _decided(sign, a, b, c, d)
        if sign != 1:
            continue
        stack, top = _flip_pushing(simp, nbr, t, i, stack, top)
        flips += 1
        if flips > max_flips:
            return -1


def _integer_sign(a, b, c, d) -> int:
    """The exact in-circle sign (-1, 0, 1) in integer arithmetic, for any finite coordinates."""
    v = _exact_incircle(a, b, c, d)
    return (v > 0) - (v < 0)


def _settle_integers(simp: np.ndarray, nbr: np.ndarray, p: np.ndarray, max_flips: int) -> int:
    """:func:`_settle` with every sign in integer arithmetic (coordinates outside EXACT_RANGE), in Python."""
    stack = [(t, i) for t in range(len(simp) - 1, -1, -1) for i in (2, 1, 0) if nbr[t, i] > t]
    flips = 0
    while stack:
        t, i = stack.pop()
        if nbr[t, i] < 0:
            continue
        a, b, c, d = (int(v) for v in (simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3],
                                       _across(simp, nbr, t, i)))
        if d < 0:
            return -1
        if _decided(_integer_sign(p[a], p[b], p[c], p[d]), a, b, c, d) == 1:
            n = int(nbr[t, i])
            _flip(simp, nbr, t, i)
            stack += [(t, 0), (t, 2), (n, 0), (n, 1)]  # as _flip_pushing
            flips += 1
            if flips > max_flips:
                return -1
    return flips


@jit
def _across(simp, nbr, t, i):
    """The node across edge ``i`` of triangle ``t`` (which has a neighbour there), read from the neighbour; -1 where
    the neighbour's entries do not answer with the same edge, reversed."""
    n = nbr[t, i]
    j = -1
    for k in range(3):
        if nbr[n, k] == t:
            j = k
    if j < 0 or simp[n, (j + 1) % 3] != simp[t, (i + 2) % 3] or simp[n, (j + 2) % 3] != simp[t, (i + 1) % 3]:
        return -1
    return simp[n, j]


@jit_inline
def _flip_pushing(simp, nbr, t, i, stack, top):
    """Flip edge ``i`` of triangle ``t`` and push the four edges around the new diagonal (slots ``3 t + i``) on
    ``stack`` from ``top``, the last to be visited first. Returns the stack (a larger copy where it was full) and its
    new top."""
    n = nbr[t, i]
    _flip(simp, nbr, t, i)
    if top + 4 > stack.shape[0]:
        bigger = np.empty(2 * stack.shape[0] + 4, dtype=np.int64)
        bigger[:top] = stack[:top]
        stack = bigger
    stack[top], stack[top + 1], stack[top + 2], stack[top + 3] = 3 * t, 3 * t + 2, 3 * n, 3 * n + 1
    return stack, top + 4


@jit
def _opposite_one(simp, nbr, t, i):
    n = nbr[t, i]
    for k in range(3):
        if nbr[n, k] == t:
            return simp[n, k]
    return -1


@jit
def _inside_hull(simp, nbr, p, vel):
    """Whether the hull's nodes are static and every other node lies strictly inside each hull edge: the float
    filter over all nodes in one loop first (:func:`topochannel.predicates.ccw_sure`, on the coordinates as two
    columns), the signs one by one only for an edge where it leaves some node undecided."""
    xs, ys = np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1])
    for t in range(simp.shape[0]):
        for i in range(3):
            if nbr[t, i] >= 0:
                continue
            b, c = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            if vel[b, 0] != 0 or vel[b, 1] != 0 or vel[c, 0] != 0 or vel[c, 1] != 0:
                return False
            bx, by, cx, cy = p[b, 0], p[b, 1], p[c, 0], p[c, 1]
            inside = 0
            for q in range(p.shape[0]):
                inside += ccw_sure(bx, by, cx, cy, xs[q], ys[q]) | (q == b) | (q == c)
            if inside == p.shape[0]:
                continue
            for q in range(p.shape[0]):
                if q != b and q != c and orient_sign(bx, by, cx, cy, p[q, 0], p[q, 1]) != 1:
                    return False
    return True


@jit
def _still_visits(simp, nbr, valid, still, visit):
    """The first pass's visits where no node moves, from a mesh: each edge between ``valid`` rows, in its lower row,
    where a node of either row is not ``still`` (not at the mesh's point); the others keep the mesh's verdict."""
    off = np.empty(simp.shape[0], dtype=np.bool_)
    for t in range(simp.shape[0]):
        off[t] = not (still[simp[t, 0]] and still[simp[t, 1]] and still[simp[t, 2]])
    for t in range(simp.shape[0]):
        if not valid[t]:
            continue
        for i in range(3):
            n = nbr[t, i]
            if n > t and valid[n]:
                visit[t, i] = off[t] or off[n]


@jit
def _row_flags(simp, bv, still):
    """Per row of ``simp``: whether one of its nodes moves (``bv``'s flag, :func:`_node_motion`); and, where
    ``still`` (M,) is given (else (0,)), whether all three nodes are still (static, at the mesh's point). The first
    pass reads an edge's four nodes as those of its two rows."""
    mov = np.empty(simp.shape[0], dtype=np.bool_)
    stl = np.empty(simp.shape[0] if still.shape[0] > 0 else 0, dtype=np.bool_)
    for t in range(simp.shape[0]):
        mov[t] = (bv[simp[t, 0], 4] != 0) | (bv[simp[t, 1], 4] != 0) | (bv[simp[t, 2], 4] != 0)
    for t in range(stl.shape[0]):
        stl[t] = still[simp[t, 0]] & still[simp[t, 1]] & still[simp[t, 2]]
    return mov, stl


@jit_inline
def _block_slots(simp, nbr, valid, first, last, t_to, sure_in, rows_in, sure_out, mov, stl, visit, slots):
    """The first pass's reading of rows ``first`` to ``last``, without branches on the rows' contents: each edge
    between two ``valid`` rows, in its lower row, that is not claimed through ``t_to`` (``sure_in``, between rows
    marked in ``rows_in``: its claim goes on to ``sure_out``, where the pass makes claims) and has a moving node
    (``mov`` of either row, :func:`_row_flags`) goes into ``slots`` (row, slot, other row), in the rows' order; the
    rest of those edges are visited by Lawson's pass unless all four nodes are still (``stl`` of both rows, from a
    mesh). Returns the count put in ``slots``."""
    carry_in, carry_out, from_mesh = sure_in.shape[0] > 0, sure_out.shape[0] > 0, stl.shape[0] > 0
    m = 0
    for t in range(first, last):
        for i in range(3):
            n = nbr[t, i]
            up = (n > t) & valid[t]
            u = n if up else t  # a row to read in place of the other where the edge is not this row's to read
            up = up & valid[u]
            claimed = False
            if carry_in:
                claimed = (sure_in[t, i] >= t_to) & rows_in[t] & rows_in[u] & up  # neither due nor visited
            if carry_out:  # claims nothing but what the pass claims (one pass over the rows, not two)
                sure_out[t, i] = sure_in[t, i] if claimed else -np.inf
            live = up & ~claimed
            moving = mov[t] | mov[u]
            still = False
            if from_mesh:
                still = stl[t] & stl[u]
            slots[0, m], slots[1, m], slots[2, m] = t, i, u
            m += live & moving
            visit[t, i] = live & ~moving & ~still
    return m


@jit_inline
def _gather_block(simp, nbr, bv, start, slots, m, quads, visit):
    """The quads of the first ``m`` ``slots`` (:func:`_block_slots`) into the columns of ``quads``
    (:func:`_gather_quad`), each with its fourth node read from the other row; a slot whose other row does not
    name its row (entries out of step) is dropped and visited by Lawson's pass, which tells (an edge with no moving
    node is visited too, unless from a mesh, whose entries are in step). Returns the count kept, ``slots``
    compacted to them."""
    kept = 0
    for k in range(m):
        t, i, n = slots[0, k], slots[1, k], slots[2, k]
        d = -1
        for j in range(3):
            if nbr[n, j] == t:
                d = simp[n, j]
                break
        if d < 0:
            visit[t, i] = True
            continue
        slots[0, kept], slots[1, kept], slots[2, kept] = t, i, n
        _gather_quad(bv, simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], d, start, quads, kept)
        kept += 1
    return kept


@jit_inline
def _relative(bv, v, d, start):
    """Node ``v`` of the motion table ``bv`` (:func:`_node_motion`) relative to node d at ``start``: x0, x1, y0, y1
    (position, velocity), the arguments of :func:`topochannel.certificates._relative_poly_reach`."""
    return ((bv[v, 0] + bv[v, 2] * start) - (bv[d, 0] + bv[d, 2] * start), bv[v, 2] - bv[d, 2],
            (bv[v, 1] + bv[v, 3] * start) - (bv[d, 1] + bv[d, 3] * start), bv[v, 3] - bv[d, 3])


@jit_inline
def _gather_quad(bv, a, b, c, d, start, quads, k):
    """Column ``k`` of ``quads`` (12, K): nodes a, b and c relative to d at ``start`` (:func:`_relative`), as
    :func:`_open_certificate` takes them."""
    quads[0, k], quads[1, k], quads[2, k], quads[3, k] = _relative(bv, a, d, start)
    quads[4, k], quads[5, k], quads[6, k], quads[7, k] = _relative(bv, b, d, start)
    quads[8, k], quads[9, k], quads[10, k], quads[11, k] = _relative(bv, c, d, start)


@jit_inline
def _quad_polys(quads, polys, m):
    """The in-circle polynomials and reaches (:func:`topochannel.certificates._incircle_poly_reach`) of the first
    ``m`` columns of ``quads`` (:func:`_gather_quad`) into ``polys`` (7, K): one loop without branches, which
    compiles to vector instructions, and the same arithmetic, so the same bits."""
    xa0, xa1, ya0, ya1, xb0, xb1 = quads[0], quads[1], quads[2], quads[3], quads[4], quads[5]
    yb0, yb1, xc0, xc1, yc0, yc1 = quads[6], quads[7], quads[8], quads[9], quads[10], quads[11]
    p0, p1, p2, p3, p4, p5, p6 = polys[0], polys[1], polys[2], polys[3], polys[4], polys[5], polys[6]
    for k in range(m):
        p0[k], p1[k], p2[k], p3[k], p4[k], p5[k], p6[k] = _relative_poly_reach(
            xa0[k], xa1[k], ya0[k], ya1[k], xb0[k], xb1[k], yb0[k], yb1[k], xc0[k], xc1[k], yc0[k], yc1[k])


_NEVER_DUE, _SURE_AHEAD, _SURE_WINDOW = 1, 2, 4  # the verdicts of _quad_verdicts


@jit_inline
def _quad_verdicts(polys, m, w, ahead, big, margin, verdicts):
    """The first pass's tests on the polynomials of :func:`_quad_polys` over a window of ``w`` s, in one loop over
    the block without branches: ``verdicts[k]`` holds :data:`_NEVER_DUE` where
    :func:`topochannel.certificates._settled` settles the certificate, :data:`_SURE_AHEAD` and
    :data:`_SURE_WINDOW` where the two tests of :func:`_claim_tests` say sure (through ``ahead[0]``, through the
    window)."""
    p0, p1, p2, p3, p4, p5, p6 = polys[0], polys[1], polys[2], polys[3], polys[4], polys[5], polys[6]
    for k in range(m):
        c0, c1, c2, c3, c4 = p0[k], p1[k], p2[k], p3[k], p4[k]
        far, near = _claim_tests(c0, c1, c2, c3, c4, w, p5[k], p6[k], big, margin, ahead)
        verdicts[k] = _NEVER_DUE * _settles(c0, c1, c2, c3, c4, w) + _SURE_AHEAD * far + _SURE_WINDOW * near


@jit
def _open_certificate(bv, a, b, c, d, start, t_to):
    """The in-circle polynomial of triangle (a, b, c) and its opposite vertex d (five coefficients, ascending, in s
    after ``start``; then the two reaches of :func:`topochannel.certificates._incircle_poly_reach`), and whether it
    may turn positive before ``t_to``: False for a quad of four static nodes (it keeps its sign; all zeros) and where
    the bound settles it. ``bv`` (M, 5) holds each node's x, y at time 0, velocity and whether it moves
    (:func:`_node_motion`): one array where five would cost a reference count each per call, and none passed for
    the root finding (:func:`topochannel.certificates._first_inside_of`) that most edges are spared."""
    if bv[a, 4] == 0 and bv[b, 4] == 0 and bv[c, 4] == 0 and bv[d, 4] == 0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    xa0, xa1, ya0, ya1 = _relative(bv, a, d, start)
    xb0, xb1, yb0, yb1 = _relative(bv, b, d, start)
    xc0, xc1, yc0, yc1 = _relative(bv, c, d, start)
    c0, c1, c2, c3, c4, s0, s2 = _relative_poly_reach(xa0, xa1, ya0, ya1, xb0, xb1, yb0, yb1, xc0, xc1, yc0, yc1)
    return not _settled(c0, c1, c2, c3, c4, t_to - start), c0, c1, c2, c3, c4, s0, s2


@jit_inline
def _abs_max(a):
    """``np.abs(a).max()`` of an (M, 2) array, NaN where one is, without the array of absolute values."""
    top = 0.0
    for v in range(a.shape[0]):
        for j in range(2):
            x = abs(a[v, j])
            if x > top or x != x:
                top = x
            if top != top:
                return top
    return top


@jit
def _node_motion(base, vel):
    """Each node's x, y at time 0, velocity (m/s) and whether it moves, (M, 5): the table the kernels read (one
    array where five would cost a reference count each per call)."""
    bv = np.empty((base.shape[0], 5))
    for v in range(base.shape[0]):
        bv[v, 0], bv[v, 1], bv[v, 2], bv[v, 3] = base[v, 0], base[v, 1], vel[v, 0], vel[v, 1]
        bv[v, 4] = (vel[v, 0] != 0) | (vel[v, 1] != 0)
    return bv


@jit_inline
def _orientation_poly(bv, a, b, c, start):
    """Twice the signed area of triangle (a, b, c) of the motion table ``bv`` (:func:`_node_motion`) at ``start`` + s,
    as a quadratic in s: its coefficients o0, o1, o2."""
    ax, ay = _at(bv, a, start)
    bx, by = _at(bv, b, start)
    cx, cy = _at(bv, c, start)
    bx0, by0, cx0, cy0 = bx - ax, by - ay, cx - ax, cy - ay
    bx1, by1 = bv[b, 2] - bv[a, 2], bv[b, 3] - bv[a, 3]
    cx1, cy1 = bv[c, 2] - bv[a, 2], bv[c, 3] - bv[a, 3]
    o0 = bx0 * cy0 - by0 * cx0
    o1 = (bx0 * cy1 + bx1 * cy0) - (by0 * cx1 + by1 * cx0)
    o2 = bx1 * cy1 - by1 * cx1
    return o0, o1, o2


@jit_inline
def _stays_upright(o0, o1, o2, w):
    """Whether an orientation (:func:`_orientation_poly`) is positive at the start and its bound ``o0 + min(o1, 0) w
    + min(o2, 0) w^2`` over [0, ``w``] too: upright throughout, no root sought. Without branches."""
    return (o0 > 0) & (o0 + min(o1, 0.0) * w + min(o2, 0.0) * w * w > 0)


@jit_inline
def _collapse_time(bv, a, b, c, start, w):
    """The first s in [0, ``w``] at which triangle (a, b, c) of the motion table ``bv`` (:func:`_node_motion`), at
    ``start`` + s, is not upright (its orientation, a quadratic in s, at or below 0); inf where it stays upright, 0
    where it is not upright at ``start``. Where the bound of :func:`_stays_upright` is positive it is not solved."""
    if bv[a, 4] == 0 and bv[b, 4] == 0 and bv[c, 4] == 0:
        return np.inf
    o0, o1, o2 = _orientation_poly(bv, a, b, c, start)
    if not o0 > 0:
        return 0.0
    if _stays_upright(o0, o1, o2, w):
        return np.inf
    if o2 == 0:
        return -o0 / o1 if o1 < 0 else np.inf
    disc = o1 * o1 - 4.0 * o2 * o0
    if disc < 0:
        return np.inf
    q = -0.5 * (o1 + np.sqrt(disc)) if o1 >= 0 else -0.5 * (o1 - np.sqrt(disc))
    r1, r2 = q / o2, (o0 / q if q != 0 else np.inf)
    lo, hi = min(r1, r2), max(r1, r2)
    if lo > 0:
        return lo
    return hi if hi > 0 else np.inf


@jit
def _may_collapse(simp, bv, start, w):
    """Per row of ``simp``, whether :func:`_collapse_time` over [0, ``w``] from ``start`` may find a collapse: False
    where no node of the row moves or the bound of :func:`_stays_upright` keeps it upright (it returns inf there).
    One loop without branches over every row, so that the roots are sought for the few rows it leaves only."""
    out = np.empty(simp.shape[0], dtype=np.bool_)
    for t in range(simp.shape[0]):
        a, b, c = simp[t, 0], simp[t, 1], simp[t, 2]
        o0, o1, o2 = _orientation_poly(bv, a, b, c, start)
        moving = (bv[a, 4] != 0) | (bv[b, 4] != 0) | (bv[c, 4] != 0)
        out[t] = moving & ~_stays_upright(o0, o1, o2, w)
    return out


@jit_inline
def _at(bv, v, t):
    """Node ``v``'s position at ``t`` (s), from the motion table ``bv`` (:func:`_node_motion`)."""
    return bv[v, 0] + bv[v, 2] * t, bv[v, 1] + bv[v, 3] * t


@jit_inline
def _flip_marking(simp, nbr, t, i, stamp, moved, valid, visit):
    """:func:`_flip` edge ``i`` of row ``t``, the two rows' stamps raised and the marks of :func:`_mark_flip`
    and :func:`_mark_visits` made."""
    n = nbr[t, i]
    _flip(simp, nbr, t, i)
    stamp[t] += 1
    stamp[n] += 1
    _mark_flip(nbr, t, n, moved)
    _mark_visits(nbr, t, n, valid, visit)


@jit
def _collapse_flips(simp, nbr, bv, t_from, t_to, max_flips, guard, stamp, moved, valid, visit):
    """Carry a triangulation from ``t_from`` to ``t_to`` keeping it valid, not Delaunay: each triangle with a moving
    node gets the first time its three nodes fall in line (:func:`_collapse_time`); at the earliest, the node
    between the other two lies on the edge across from it, and flipping that edge gives two upright triangles in
    place of the flat one and its neighbour. Their new collapse times go into the heap, and so on. A flip whose two
    triangles would not be upright at that time (the neighbour collapsing too: a node reaching a row of nodes in
    line) is put back ``guard`` s later, up to :data:`COLLAPSE_TRIES` times, so that the collapses beside it go
    first. Marks ``stamp``, ``moved`` and ``visit`` as the certificate flips do. Returns the number of flips, or -1
    where a collapse cannot be followed (an edge of the hull to flip, the tries or ``max_flips`` run out)."""
    heap = [(0.0, 0, 0, 0)]
    heap.pop()
    may = _may_collapse(simp, bv, t_from, t_to - t_from)
    for t in range(simp.shape[0]):
        if not may[t]:
            continue
        s = _collapse_time(bv, simp[t, 0], simp[t, 1], simp[t, 2], t_from, t_to - t_from)
        if s <= t_to - t_from:
            heap.append((t_from + s, 0, t, 0))
    heapq.heapify(heap)
    flips = 0
    while len(heap) > 0:
        tm, tries, t, st = heapq.heappop(heap)
        if stamp[t] != st:
            continue
        i, longest = 0, -1.0
        for k in range(3):
            ux, uy = _at(bv, simp[t, (k + 1) % 3], tm)
            vx, vy = _at(bv, simp[t, (k + 2) % 3], tm)
            length = (ux - vx) * (ux - vx) + (uy - vy) * (uy - vy)
            if length > longest:
                i, longest = k, length
        n = nbr[t, i]
        if n < 0:
            return -1
        a, b, c, d = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], _opposite_one(simp, nbr, t, i)
        if d < 0:
            return -1
        ax, ay = _at(bv, a, tm)
        bx, by = _at(bv, b, tm)
        cx, cy = _at(bv, c, tm)
        dx, dy = _at(bv, d, tm)
        # (a, b, d) and (a, d, c), as _collapse_time reads them after the flip
        abd = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
        adc = (dx - ax) * (cy - ay) - (dy - ay) * (cx - ax)
        if not (abd > 0 and adc > 0):
            if tries >= COLLAPSE_TRIES or tm + guard > t_to:
                return -1
            heapq.heappush(heap, (tm + guard, tries + 1, t, st))
            continue
        _flip_marking(simp, nbr, t, i, stamp, moved, valid, visit)
        flips += 1
        if flips > max_flips:
            return -1
        for r in (t, n):
            s = _collapse_time(bv, simp[r, 0], simp[r, 1], simp[r, 2], tm, t_to - tm)
            if s <= t_to - tm:
                heapq.heappush(heap, (tm + s, 0, r, stamp[r]))
    return flips


@jit_inline
def _sure_delaunay(c0, c1, c2, c3, c4, w, s0, s2, big, margin):
    """Whether the float filter surely finds an edge Delaunay at the end of its window (it returns -1 there, on the
    points ``base + vel * t_to``), from the quad's in-circle polynomial (``c0``..``c4`` over ``w`` s) and the reaches
    ``s0``, ``s2`` of :func:`_open_certificate`: where the polynomial stays below ``-margin * (12 L4 + 24 C
    max(L2, L4))`` through the window. L2 = 2 (s0 + s2 w^2) bounds the square of every coordinate of a, b, c
    relative to d over it, L4 = L2^2, and C (``big``) every node's coordinate. 12 L4 bounds the polynomial's terms
    and the filter's permanent, whose roundings come to some 30 eps of it; a position is rounded by up to 2 eps C
    (in the certificate's start and in the filter's end), which moves the determinant by up to some 600 eps C L^3.
    So :data:`SURE_MARGIN` is 100 times what rounding can take between the certificate and the filter's verdict."""
    bound = _sure_bound(w, s0, s2, big, margin)
    return (bound >= 0) & _below(c0, c1, c2, c3, c4, w, bound)


@jit_inline
def _sure_bound(w, s0, s2, big, margin):
    """The bound of :func:`_sure_delaunay` (``margin * (12 L4 + 24 C max(L2, L4))``), -1 where it makes no claim
    (no window; terms that would underflow, or a bound that would overflow)."""
    l2 = 2.0 * (s0 + s2 * w * w)
    l4 = l2 * l2
    bound = margin * (12.0 * l4 + 24.0 * big * max(l2, l4))
    return bound if (w > 0) & (1e-60 < l2) & (l2 < 1e60) & (big < 1e60) else -1.0


@jit_inline
def _claim_tests(c0, c1, c2, c3, c4, w, s0, s2, big, margin, ahead):
    """Whether the polynomial (``c0``..``c4`` over the window of ``w`` s) is sure (:func:`_sure_delaunay`) through a
    longer window from the same start, and through its own (with the coordinate bound ``big`` of its window), without
    branches. The first is asked of the cheap bound only, the first of
    :func:`topochannel.certificates._below`'s two (``c0`` plus the positive higher terms at the end: most sure
    edges pass it). ``ahead`` holds the longer window's end time, its length and that length's powers 2 to 4, and
    its coordinate bound: the same for every edge of a pass. The bound holds at every time of a window, so a claim
    through it does too."""
    bound = _sure_bound(ahead[1], s0, s2, ahead[5], margin)
    finite = abs(c0) + abs(c1) + abs(c2) + abs(c3) + abs(c4) < np.inf
    far = (bound >= 0) & finite & (_end_reach(c0, c1, c2, c3, c4, ahead[1], ahead[2], ahead[3], ahead[4]) < -bound)
    return far, _sure_delaunay(c0, c1, c2, c3, c4, w, s0, s2, big, margin)


@jit_inline
def _claim_time(far, near, t_to, ahead):
    """The time (s) through which an edge is claimed sure, from the two tests of :func:`_claim_tests`: the longer
    window's end ``ahead[0]``, else the window's end ``t_to``, else ``-inf``."""
    return ahead[0] if far else (t_to if near else -np.inf)


@jit
def _rewritten(before, simp, rows_ok):
    """Clear in ``rows_ok`` (T,) each row that reads otherwise than in ``before`` (T, 3), the rows an update
    started from: a row a flip rewrote gets other nodes or another order, and one that reads as before holds the
    same triangle."""
    for t in range(simp.shape[0]):
        if not (simp[t, 0] == before[t, 0] and simp[t, 1] == before[t, 1] and simp[t, 2] == before[t, 2]):
            rows_ok[t] = False


# What _kinetic_update returns; _SETTLED and _UNSURE plus _BY_COLLAPSES where the update went the collapse way
_FAILED, _SETTLED, _UNSURE, _RETRY, _BY_COLLAPSES = 0, 1, 2, 3, 4


@jit
def _kinetic_update(simp, nbr, base, vel, t_from, t_to, max_flips, max_due, guard, unsure, valid, trusted,
                    sure_margin, sure_in, rows_in, sure_out, rows_out, before, collapse_from):
    """Kinetic Delaunay update in place: every edge's certificate failure time in (t_from, t_to] goes into a
    heap; the earliest edge is flipped and the four edges around it get new certificates (the new diagonal's from
    ``guard`` s after the flip, past the root it was made at). Then Lawson's flips settle what rounding left, marking
    in ``unsure`` the edges the float filter cannot decide (for :func:`_exact_rounds`). Returns :data:`_SETTLED`,
    or :data:`_UNSURE` where some edge is so marked; :data:`_FAILED` where the result is not a valid triangulation
    at ``t_to``, and as soon as more than ``max_due`` edges fall due in the first pass (then the caller
    triangulates anew). Only edges between ``valid`` (T,) rows get certificates and flips (a restricted update).

    With ``trusted`` (M, 2) points (the rows are exactly Delaunay on them, ties by the rule, and their neighbour
    entries in step, as in every Mesh; (0, 2) for none), an edge between two triangles that no flip touched, of
    static nodes at their ``trusted`` positions to the bit, keeps its verdict: Lawson's flips do not visit it in row
    order; and the neighbour entries are checked in the rows the flips changed and those around them only. Nor do
    they visit an edge between two rows no flip touched whose certificate stayed below zero by a wide margin through
    the window (:func:`_sure_delaunay`): the filter would find it Delaunay at ``t_to``.

    With ``sure_in`` (T, 3) and ``rows_in`` (T,) (a :class:`SureEdges`; (0, 3) and (0,) for none), an edge whose
    slot holds a time at or past ``t_to``, between two rows marked in ``rows_in``, is taken as sure without its quad
    being read. ``sure_out`` and ``rows_out`` ((0, 3) and (0,) for none) get, at the slot that reads each edge in
    the first pass, the time through which it is so known (:func:`_claim_time`; ``-inf`` where not), and the rows
    that no flip rewrote (``before`` (T, 3): the rows it started from, for Lawson's flips).

    Where more than ``collapse_from`` (>= 0) certificates fall due in the first pass (their roots then left
    unsought), the flips are :func:`_collapse_flips` instead, and Lawson's pass visits the due edges too; then
    :data:`_SETTLED` or :data:`_UNSURE` plus :data:`_BY_COLLAPSES`. Where those cannot follow a collapse, or their
    result fails a check, returns :data:`_RETRY` (the rows partly rewritten: start again from the first rows with
    ``collapse_from`` -1)."""
    p_to = base + vel * t_to
    if not _inside_hull(simp, nbr, p_to, vel):
        return _FAILED
    bv = _node_motion(base, vel)
    upright = not bv[:, 4].any()  # no node moves, no certificate flips: the triangles are checked before the pass
    if upright and not _all_upright(simp, p_to, valid):
        return _FAILED
    big_base, big_vel = _abs_max(base), _abs_max(vel)
    big = big_base + big_vel * max(abs(t_from), abs(t_to))  # of every coordinate in the window
    carry_out = sure_out.shape[0] > 0
    w = t_to - t_from + SURE_AHEAD  # the claims' window: its end, powers and coordinate bound, for every edge
    ahead = (t_from + w, w, w * w, w * w * w, w * w * w * w, big_base + big_vel * max(abs(t_from), abs(t_from + w)))
    stamp = np.zeros(simp.shape[0], dtype=np.int64)
    # Lawson's visits in row order: every edge of the first pass but those known to be Delaunay at t_to (a sure
    # certificate; on a mesh's points, four static nodes there to the bit), and every edge of a row as each flip
    # leaves it. An edge between unflipped rows at the end is the one the first pass saw: a flip points the entries
    # of the rows around it at the flipped rows.
    visit = np.zeros(simp.shape, dtype=np.bool_)
    from_mesh = trusted.shape[0] > 0
    still = np.empty(base.shape[0] if from_mesh else 0, dtype=np.bool_)
    for v in range(still.shape[0]):
        still[v] = bv[v, 4] == 0 and base[v, 0] == trusted[v, 0] and base[v, 1] == trusted[v, 1]
    moved = np.zeros(simp.shape[0], dtype=np.bool_)  # rows whose entries, or whose neighbours' rows, flips changed
    coef = np.empty(5)
    ws = workspace()
    heap = [(0.0, 0, 0, 0, 0, 0)]
    heap.pop()
    defer = collapse_from >= 0  # the roots wait until the count says which way
    pending = [(0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0)]  # the certificate, its edge, whether sure to fail in the window
    pending.pop()
    roots = [0.0]  # of pending's first entries, once sought (NaN for one sure to fail, its root not sought)
    roots.pop()
    due_in = 0  # of those roots, the ones in the window
    # The pass reads the rows a block at a time: which of their edges have a moving node (from flags per row, without
    # branches), those quads' coordinates, then the polynomials and the tests of the whole block in loops without
    # branches (vector instructions), then each edge's verdict in the rows' order.
    quads = np.empty((12, 3 * QUAD_BLOCK))
    polys = np.empty((7, 3 * QUAD_BLOCK))
    slots = np.empty((3, 3 * QUAD_BLOCK), dtype=np.int64)
    verdicts = np.empty(3 * QUAD_BLOCK, dtype=np.int64)
    # With no node moving, every quad keeps its sign: from a mesh, an edge is visited where one of its four nodes
    # is not at the mesh's point (the nodes of its two rows), and the rows' quads are not read.
    still_pass = upright and from_mesh and sure_in.shape[0] == 0
    if still_pass:
        _still_visits(simp, nbr, valid, still, visit)
        if carry_out:
            sure_out[:] = -np.inf
    mov, stl = _row_flags(simp, bv, still) if not still_pass else (np.empty(0, np.bool_), np.empty(0, np.bool_))
    for first in range(0, 0 if still_pass else simp.shape[0], QUAD_BLOCK):
        m = _block_slots(simp, nbr, valid, first, min(first + QUAD_BLOCK, simp.shape[0]), t_to, sure_in, rows_in,
                         sure_out, mov, stl, visit, slots)
        m = _gather_block(simp, nbr, bv, t_from, slots, m, quads, visit)
        _quad_polys(quads, polys, m)
        _quad_verdicts(polys, m, t_to - t_from, ahead, big, sure_margin, verdicts)
        for k in range(m):
            t, i, n = slots[0, k], slots[1, k], slots[2, k]
            c0, c1, c2, c3, c4 = polys[0, k], polys[1, k], polys[2, k], polys[3, k], polys[4, k]
            verdict = verdicts[k]
            if not verdict & _NEVER_DUE:  # may fail in the window
                if defer:
                    sure = int(_ends_positive(c0, c1, c2, c3, c4, t_to - t_from))
                    pending.append((c0, c1, c2, c3, c4, t, i, n, sure))
                    if len(pending) > max_due:  # as many as the bound may fall due: count those that do
                        due_in += _roots_of(pending, roots, t_from, t_to, coef, ws, True)
                        if due_in > max_due:
                            return _FAILED
                else:
                    tm = t_from + _first_inside_of(c0, c1, c2, c3, c4, t_to - t_from, coef, ws)
                    if tm <= t_to:
                        heap.append((tm, t, i, n, 0, 0))
                        if len(heap) > max_due:  # the caller triangulates anew: the rest of the pass would not count
                            return _FAILED
                visit[t, i] = True
            elif carry_out:
                until = _claim_time(verdict & _SURE_AHEAD, verdict & _SURE_WINDOW, t_to, ahead)
                sure_out[t, i] = until
                visit[t, i] = not until >= t_to
            else:
                visit[t, i] = not verdict & _SURE_WINDOW
    collapse = defer and len(pending) > collapse_from
    if collapse:
        flips = _collapse_flips(simp, nbr, bv, t_from, t_to, max_flips, guard, stamp, moved, valid, visit)
        if flips < 0:
            return _RETRY
    else:
        _roots_of(pending, roots, t_from, t_to, coef, ws, False)
        for k in range(len(pending)):  # in the order of the pass, as the roots would have gone in
            if np.isnan(roots[k]):
                roots[k] = _root(pending[k], t_from, t_to, coef, ws)
            if roots[k] <= t_to:
                heap.append((roots[k], pending[k][5], pending[k][6], pending[k][7], 0, 0))
        flips = _certificate_flips(simp, nbr, bv, heap, t_to, max_flips, guard, stamp, moved, valid, visit, coef, ws)
        if flips < 0:
            return _FAILED
    failed = _RETRY if collapse else _FAILED
    # A certificate missed by rounding shows as a triangle turned over, or as an edge Lawson's flips still fix.
    # Entries out of step can only be where flips were, in rows that were in step (``trusted``).
    if flips > 0 and not (_consistent_rows(simp, nbr, moved) if from_mesh else _consistent(simp, nbr)):
        return failed
    if not upright and not _all_upright(simp, p_to, valid):
        return failed
    # A slot marked at a flip may since hold an edge read from its other row: as every edge, from its lower one.
    for t in range(simp.shape[0]):
        for i in range(3):
            visit[t, i] = visit[t, i] and nbr[t, i] > t
    settled = _lawson(simp, nbr, p_to, max_flips, unsure, valid, visit)
    if settled < 0:
        return failed
    if carry_out:
        for t in range(simp.shape[0]):
            rows_out[t] = stamp[t] == 0
        if settled > 0:
            _rewritten(before, simp, rows_out)
    return (_UNSURE if unsure.any() else _SETTLED) + (_BY_COLLAPSES if collapse else 0)


@jit
def _roots_of(pending, roots, t_from, t_to, coef, ws, spare_sure):
    """Append to ``roots`` the failure time (s) of each certificate of ``pending`` past those it holds (inf where
    none fails by ``t_to``; with ``spare_sure``, NaN for one marked sure to fail in the window, its root left
    unsought); the number of them that fail in the window."""
    due = 0
    for k in range(len(roots), len(pending)):
        if spare_sure and pending[k][8]:
            roots.append(np.nan)
            due += 1
            continue
        tm = _root(pending[k], t_from, t_to, coef, ws)
        roots.append(tm)
        due += tm <= t_to
    return due


@jit
def _root(entry, t_from, t_to, coef, ws):
    """The failure time (s) of a certificate of :func:`_kinetic_update`'s ``pending`` (inf where none by ``t_to``)."""
    c0, c1, c2, c3, c4 = entry[0], entry[1], entry[2], entry[3], entry[4]
    return t_from + _first_inside_of(c0, c1, c2, c3, c4, t_to - t_from, coef, ws)


@jit
def _certificate_flips(simp, nbr, bv, heap, t_to, max_flips, guard, stamp, moved, valid, visit, coef, ws):
    """The flips of :func:`_kinetic_update` from its first pass's ``heap`` of failing certificates: the earliest
    edge is flipped, the four edges around it get new certificates (the new diagonal's from ``guard`` s after the
    flip), up to ``t_to``. Returns the number of flips, or -1 past ``max_flips``."""
    heapq.heapify(heap)
    flips = 0
    while len(heap) > 0:
        tm, t, i, n, st, sn = heapq.heappop(heap)
        if nbr[t, i] != n or stamp[t] != st or stamp[n] != sn:
            continue
        _flip_marking(simp, nbr, t, i, stamp, moved, valid, visit)
        flips += 1
        if flips > max_flips:
            return -1
        # After the flip t = (a, b, d) and n = (a, d, c); edge 1 of t is the new diagonal.
        for k in range(5):
            tt, ii = ((t, 0), (t, 2), (n, 0), (n, 1), (t, 1))[k]
            m = nbr[tt, ii]
            if m < 0 or not valid[m]:
                continue
            start = tm + guard if k == 4 else tm
            if start >= t_to:
                continue
            due, c0, c1, c2, c3, c4, _, _ = _open_certificate(bv, simp[tt, ii], simp[tt, (ii + 1) % 3],
                                                        simp[tt, (ii + 2) % 3], _opposite_one(simp, nbr, tt, ii),
                                                        start, t_to)
            if due:
                tm2 = start + _first_inside_of(c0, c1, c2, c3, c4, t_to - start, coef, ws)
                if tm2 <= t_to:
                    heapq.heappush(heap, (tm2, tt, ii, m, stamp[tt], stamp[m]))
    return flips
