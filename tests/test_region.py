"""Regions whose frontier edges stay Gabriel, and kinetic updates restricted to them: their rows come out as the
update of the whole mesh gives them, bit for bit."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel.errors import QueryError
from topochannel.kinetic import kinetic_update
from topochannel.mesh import Mesh, _canonical
from topochannel.region import GABRIEL_MARGIN, RegionStatus, region_rows, stays_gabriel

CORNERS = [[-30.0, -30.0], [60.0, -30.0], [60.0, 60.0], [-30.0, 60.0]]


def test_a_node_crossing_the_diametral_circle_is_seen_when_the_window_reaches_it():
    # b, c 2 m apart on the x axis: the diametral circle has radius 1 about the origin. Node 2 starts at (0, 3) and
    # falls at 1 m/s: it is at distance 1 (on the circle) at t = 2 s.
    p = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 3.0]])
    v = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, -1.0]])
    assert stays_gabriel(p, v, 0, 1, 1.9)
    assert not stays_gabriel(p, v, 0, 1, 2.1)
    # (p - b).(p - c) = y^2 - 1 at y = 3 - t: the margin 1e-6 |b - c|^2 = 4e-6 is lost just before the circle.
    s = 2.0 - 2.5e-6 / 2
    assert not stays_gabriel(p, v, 0, 1, s)
    assert stays_gabriel(p, v, 0, 1, 2.0 - 1e-3)
    # Moving away, or a node that passes the circle between the window's ends (the quadratic's minimum inside).
    assert stays_gabriel(p, -v, 0, 1, 100.0)
    q = np.array([[-1.0, 0.0], [1.0, 0.0], [-5.0, 0.5]])
    w = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    assert not stays_gabriel(q, w, 0, 1, 10.0)  # inside from t = 4.13 to 5.87 s
    assert stays_gabriel(q, w, 0, 1, 4.0)
    assert GABRIEL_MARGIN == pytest.approx(1e-6)


def _moving_mesh(seed: int, n: int):
    rng = np.random.default_rng(seed)
    pts = np.vstack([rng.uniform(0.0, 30.0, (n, 2)), CORNERS])
    vel = np.vstack([np.where(rng.random((n, 1)) < 0.5, rng.normal(0.0, 0.3, (n, 2)), 0.0), np.zeros((4, 2))])
    return pts, vel, Mesh(pts, np.zeros(len(pts)))


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(20, 200), st.sampled_from([0.05, 0.3, 1.0, 3.0]),
       st.floats(2.0, 12.0))
def test_a_restricted_update_gives_the_rows_of_the_whole_update(seed, n, t, radius):
    pts, vel, mesh = _moving_mesh(seed, n)
    centre = pts[:n][seed % n]
    middle = pts[mesh.simplices].mean(axis=1)
    start = np.hypot(*(middle - centre).T) < radius
    rows, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, t, start)
    assert rows[start].all()
    if status is not RegionStatus.OK:  # reached far enough to cost as much as the whole (see the next test)
        assert status is RegionStatus.TOO_LARGE
        return
    whole = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, t, collapse_from=-1)
    part = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, t, rows=rows)
    if whole is None:  # the whole update gave up (a node left the hull): nothing to compare
        return
    assert part is not None
    ws, wn = _canonical(*whole)
    ps, pn = _canonical(*part)
    assert np.array_equal(ps[rows], ws[rows])
    inner = rows[:, None] & (wn >= 0) & rows[np.maximum(wn, 0)]
    assert np.array_equal(pn[inner], wn[inner])
    # Outside the region nothing moved: the rows are the mesh's as given.
    outside = ~rows
    assert np.array_equal(ps[outside], _canonical(mesh.simplices, mesh.neighbors)[0][outside])


def test_the_property_above_is_not_vacuous():
    # Over a few seeds the regions grow past their start, the whole update flips inside them, and the restricted
    # one flips the same: the comparison has something to compare.
    grew = flipped = 0
    for seed in range(12):
        pts, vel, mesh = _moving_mesh(seed, 150)
        middle = pts[mesh.simplices].mean(axis=1)
        start = np.hypot(*(middle - pts[0]).T) < 6.0
        rows, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, start)
        assert status is RegionStatus.OK
        grew += rows.sum() > start.sum()
        whole = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, collapse_from=-1)
        ws = _canonical(*whole)[0]
        flipped += (ws[rows] != mesh.simplices[rows]).any(axis=1).sum() > 0
    assert grew >= 10 and flipped >= 10


def test_without_growth_the_restricted_update_differs():
    # Held edges that do not stay Gabriel: the restricted update is then not the whole one (the test above needs
    # the growth). The start region alone, ungrown, has such edges in most of these meshes.
    differ = 0
    for seed in range(12):
        pts, vel, mesh = _moving_mesh(seed, 150)
        middle = pts[mesh.simplices].mean(axis=1)
        start = np.hypot(*(middle - pts[0]).T) < 6.0
        whole = _canonical(*kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, collapse_from=-1))[0]
        part = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, rows=start)
        if part is None:
            differ += 1
            continue
        differ += not np.array_equal(_canonical(*part)[0][start], whole[start])
    assert differ >= 6


def test_growth_stops_at_rows_it_may_not_take_and_at_its_size_bound():
    pts, vel, mesh = _moving_mesh(3, 150)
    middle = pts[mesh.simplices].mean(axis=1)
    start = np.hypot(*(middle - pts[0]).T) < 6.0
    rows, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, start)
    assert status is RegionStatus.OK and rows.sum() > start.sum()
    _, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, start,
                            known=np.where(start, 0.0, -20.0))
    assert status is RegionStatus.BLOCKED
    _, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, start,
                            max_rows=int(start.sum()))
    assert status is RegionStatus.TOO_LARGE
    # A window of no length: every edge of a Delaunay mesh in general position is Gabriel or not, as at t_from.
    rows0, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 0.0, start)
    assert status is RegionStatus.OK and rows0.sum() <= rows.sum()


def test_bad_region_inputs_are_refused():
    pts, vel, mesh = _moving_mesh(0, 30)
    with pytest.raises(QueryError, match=r"seed must be a \(\d+,\) bool mask of the rows"):
        region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, np.ones(3, dtype=bool))
    every = np.ones(len(mesh.simplices), bool)
    for t0, t1 in ((1.0, 0.0), (0.0, np.inf), (np.nan, 1.0)):
        with pytest.raises(QueryError, match="t_from and t_to must be finite numbers .s., t_to not before t_from"):
            region_rows(mesh.simplices, mesh.neighbors, pts, vel, t0, t1, every)
    bad = vel.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="finite .M, 2. arrays"):
        region_rows(mesh.simplices, mesh.neighbors, pts, bad, 0.0, 1.0, every)
    with pytest.raises(ValueError, match="no later than t_from"):
        region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, every, known=np.full(len(every), 0.5))
    with pytest.raises(ValueError, match="seed rows must be known at t_from"):
        region_rows(mesh.simplices, mesh.neighbors, pts, vel, 1.0, 2.0, every, known=np.full(len(every), 0.5))
    with pytest.raises(ValueError, match="bool mask of the triangles"):
        kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, rows=np.ones(3, dtype=bool))


def test_a_restricted_update_of_every_row_is_the_whole_update():
    pts, vel, mesh = _moving_mesh(5, 120)
    whole = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 2.0, collapse_from=-1)
    every = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 2.0,
                           rows=np.ones(len(mesh.simplices), dtype=bool))
    assert all(np.array_equal(a, b) for a, b in zip(whole, every))


def test_a_chain_of_restricted_updates_gives_the_rows_of_the_chain_of_whole_updates():
    # Each update starts from the last restricted mesh, whose rows outside its region are stale; rows known only at
    # an earlier time join the next region only where none of their edges can have flipped since. Where the chain
    # goes on, its region rows are those of the chain of whole updates, bit for bit.
    compared = adopted = 0
    for seed in range(10):
        pts, vel, mesh = _moving_mesh(seed, 150)
        vel[pts[:, 0] > 12.0] = 0.0  # the right part static: its stale rows stay the whole mesh's
        middle = pts[mesh.simplices].mean(axis=1)
        simp, nbr = mesh.simplices, mesh.neighbors
        whole = (simp, nbr)
        known = np.zeros(len(simp))
        times = [0.0, 0.4, 0.9, 1.3]
        for k, (t0, t1) in enumerate(zip(times, times[1:])):
            start = np.hypot(*(middle - [8.0, 15.0]).T) < 5.0 + 3.0 * k  # a seed that grows each time
            start &= known >= t0
            rows, status = region_rows(simp, nbr, pts, vel, t0, t1, start, known=known)
            whole = _canonical(*kinetic_update(*whole, pts, vel, t0, t1, collapse_from=-1))
            if status is not RegionStatus.OK:
                break
            adopted += int((rows & (known < t0)).sum())
            part = kinetic_update(simp, nbr, pts, vel, t0, t1, rows=rows)
            assert part is not None
            simp, nbr = _canonical(*part)
            known = np.where(rows, t1, known)
            assert np.array_equal(simp[rows], whole[0][rows])
            inner = rows[:, None] & (whole[1] >= 0) & rows[np.maximum(whole[1], 0)]
            assert np.array_equal(nbr[inner], whole[1][inner])
            compared += 1
    assert compared >= 15 and adopted > 0


def test_stale_rows_that_may_have_changed_stop_the_growth():
    # Everything moves: a region updated from 0 to 0.5 s leaves rows outside it stale, many of them flipped in the
    # whole update. Grown again from its own rows for 0.5 to 1 s, it must stop (blocked) rather than take such a row;
    # where it does go on, its rows are still the whole chain's. (Taking stale rows unchecked fails the count.)
    blocked = ok = 0
    for seed in range(16):
        pts, vel, mesh = _moving_mesh(seed, 150)
        vel[:-4] = np.random.default_rng(seed).normal(0.0, 0.3, (len(pts) - 4, 2))
        middle = pts[mesh.simplices].mean(axis=1)
        start = np.hypot(*(middle - pts[0]).T) < 6.0
        rows, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 0.5, start)
        if status is not RegionStatus.OK:
            continue
        simp, nbr = _canonical(*kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 0.5, rows=rows))
        whole = _canonical(*kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 0.5, collapse_from=-1))
        whole = _canonical(*kinetic_update(*whole, pts, vel, 0.5, 1.0, collapse_from=-1))
        known = np.where(rows, 0.5, 0.0)
        again, status = region_rows(simp, nbr, pts, vel, 0.5, 1.0, rows, known=known)
        if status is RegionStatus.BLOCKED:
            blocked += 1
            continue
        if status is RegionStatus.TOO_LARGE:
            continue
        part = _canonical(*kinetic_update(simp, nbr, pts, vel, 0.5, 1.0, rows=again))
        assert np.array_equal(part[0][again], whole[0][again])
        ok += 1
    assert blocked >= 4 and ok >= 2


def test_the_grid_finds_every_node_that_can_reach_the_circle():
    # Nodes aimed at the edge's diametral circle so as to reach it (grown by the ends flying apart, or carried off
    # with a moving midpoint) just before the window ends, from just inside the grid's reach: the grid's answer must
    # be the answer over every node. A reach without the motion terms misses most of them.
    from topochannel.region import _edge_stays, _grid, _stays

    rng = np.random.default_rng(1)
    refused = 0
    for it in range(1500):
        n = 200
        pos = rng.uniform(0.0, 100.0, (n, 2))
        vel = np.zeros((n, 2))
        speed, span, length = 10 ** rng.uniform(-2, 2), 10 ** rng.uniform(-3, 2), 10 ** rng.uniform(-3, 1)
        mid = rng.uniform(20.0, 80.0, 2)
        ang = rng.uniform(0.0, 2 * np.pi)
        d = np.array([np.cos(ang), np.sin(ang)]) * length / 2
        pos[0], pos[1] = mid - d, mid + d
        u = rng.normal(size=2)
        u /= np.linalg.norm(u)
        if it % 3 == 0:
            vel[0], vel[1] = -d / np.linalg.norm(d) * speed, d / np.linalg.norm(d) * speed
        elif it % 3 == 1:
            vel[0] = vel[1] = -u * speed
        radius_end = np.linalg.norm(pos[1] + vel[1] * span - pos[0] - vel[0] * span) / 2
        mid_end = (pos[0] + pos[1]) / 2 + (vel[0] + vel[1]) / 2 * span
        pos[2] = mid_end + u * (radius_end * 0.999 + speed * span * rng.uniform(0.99, 1.0))
        vel[2] = -u * speed
        lox, loy, size, side, start, order, vmax = _grid(pos, vel, 2.0)
        near = np.empty(n, dtype=np.int64)
        got, _ = _edge_stays(pos, vel, 0, 1, span, vmax, lox, loy, size, side, start, order, near, GABRIEL_MARGIN)
        want = _stays(pos, vel, 0, 1, span, np.arange(n, dtype=np.int64), GABRIEL_MARGIN)
        assert got == want, it
        refused += not want
    assert refused > 1000


def test_windows_too_long_for_the_grid_do_not_pass_as_gabriel():
    # A window so long that the reach in cell units overflows an integer: the query covers the whole grid (the
    # region grows until its bound) instead of no cell at all (which passed every edge).
    pts, vel, mesh = _moving_mesh(0, 100)
    start = np.zeros(len(mesh.simplices), dtype=bool)
    start[0] = True
    for t in (1e3, 1e20, 1e30):
        rows, status = region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, t, start)
        assert status is RegionStatus.TOO_LARGE and rows.sum() > 1
    far = np.array([[-1e308, -1e308], [1e308, -1e308], [0.0, 1e308], [0.0, 0.0]])
    simp = np.array([[0, 1, 3], [1, 2, 3], [2, 0, 3]])
    nbr = np.array([[1, 2, -1], [2, 0, -1], [0, 1, -1]])
    with pytest.raises(ValueError, match="span more than a double"):
        region_rows(simp, nbr, far, np.zeros((4, 2)), 0.0, 1.0, np.ones(3, dtype=bool))


def test_chains_of_restricted_updates_from_random_regions_and_windows():
    # Random centres, radii and windows, most nodes moving: every chain step that goes on gives the whole chain's
    # rows, and rows known only earlier are taken along the way. Taking them without the check (or checking the
    # wrong span back) gives other rows here.
    rng = np.random.default_rng(5)
    compared = adopted = 0
    for _ in range(60):
        n = 150
        pts = np.vstack([rng.uniform(0.0, 30.0, (n, 2)), CORNERS])
        vel = np.vstack([rng.normal(0.0, 0.5, (n, 2)) * (rng.random((n, 1)) < 0.7), np.zeros((4, 2))])
        mesh = Mesh(pts, np.zeros(len(pts)))
        simp, nbr = mesh.simplices, mesh.neighbors
        whole = (simp, nbr)
        known = np.zeros(len(simp))
        times = np.cumsum([0.0, *rng.uniform(0.1, 0.6, 5)])
        centre = rng.uniform(5.0, 25.0, 2)
        for t0, t1 in zip(times, times[1:]):
            middle = (pts + vel * t0)[simp].mean(axis=1)
            start = (np.hypot(*(middle - centre).T) < rng.uniform(3.0, 8.0)) & (known >= t0)
            if not start.any():
                break
            rows, status = region_rows(simp, nbr, pts, vel, t0, t1, start, known=known)
            step = kinetic_update(*whole, pts, vel, t0, t1, collapse_from=-1)
            if step is None or status is not RegionStatus.OK:
                break
            whole = _canonical(*step)
            taken = np.flatnonzero(rows & (known < t0))
            adopted += len(taken)
            for m in taken:  # each edge of a row taken stayed Gabriel back to when it was known, over every node
                for j in range(3):
                    b, c = simp[m, (j + 1) % 3], simp[m, (j + 2) % 3]
                    assert stays_gabriel(pts + vel * t0, -vel, b, c, t0 - known[m])
            part = kinetic_update(simp, nbr, pts, vel, t0, t1, rows=rows)
            assert part is not None
            simp, nbr = _canonical(*part)
            known = np.where(rows, t1, known)
            inner = rows[:, None] & (whole[1] >= 0) & rows[np.maximum(whole[1], 0)]
            assert np.array_equal(simp[rows], whole[0][rows]) and np.array_equal(nbr[inner], whole[1][inner])
            compared += 1
    assert compared >= 100 and adopted >= 10


def test_stays_gabriel_refuses_nodes_past_the_points():
    # Was: True for node 99 of 5, its position read past the points' end.
    p = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 1.0]])
    v = np.zeros_like(p)
    assert not stays_gabriel(p, v, 0, 1, 1.0)  # node 4 lies inside the diametral circle of 0-1
    for bad in (99, -1, 1.5, "1", None):
        with pytest.raises(QueryError, match=r"c must be an integer node id in \[0, 5\), got"):
            stays_gabriel(p, v, 0, bad, 1.0)
    with pytest.raises(QueryError, match="b and c must be two nodes"):
        stays_gabriel(p, v, 2, 2, 1.0)
    with pytest.raises(QueryError, match=r"p and velocities must be \(M, 2\) arrays of one shape"):
        stays_gabriel(p, v[:2], 0, 1, 1.0)  # was: read past the velocities
    for span in (-1.0, np.nan, np.inf, "1"):
        with pytest.raises(QueryError, match="span must be a finite number >= 0 s"):
            stays_gabriel(p, v, 0, 1, span)


def test_region_rows_refuses_ids_past_the_arrays():
    pts, vel, mesh = _moving_mesh(0, 30)
    every = np.ones(len(mesh.simplices), bool)
    far = mesh.simplices.copy()
    far[0, 0] = len(pts) + 5
    # Was: the compiled growth read past the positions and the rows.
    with pytest.raises(QueryError, match=rf"simplices must be ids of the {len(pts)} nodes, in \[0, {len(pts)}\)"):
        region_rows(far, mesh.neighbors, pts, vel, 0.0, 1.0, every)
    lost = mesh.neighbors.copy()
    lost[0, 0] = -7
    t = len(every)
    with pytest.raises(QueryError, match=rf"neighbors must be ids of the {t} triangles or -1, in \[-1, {t}\), got -7"):
        region_rows(mesh.simplices, lost, pts, vel, 0.0, 1.0, every)
    # Was: cast to whole numbers, text read as numbers, a float mask taken as bools.
    with pytest.raises(QueryError, match="simplices must be integer ids"):
        region_rows(mesh.simplices + 0.5, mesh.neighbors, pts, vel, 0.0, 1.0, every)
    with pytest.raises(QueryError, match="base must be numbers, got text"):
        region_rows(mesh.simplices, mesh.neighbors, pts.astype(str), vel, 0.0, 1.0, every)
    with pytest.raises(QueryError, match="bool mask of the rows"):
        region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, every * 0.5)
    with pytest.raises(QueryError, match="max_rows must be None or a whole number >= 0"):
        region_rows(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, every, max_rows="9")
