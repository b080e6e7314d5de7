"""The planner kernel's own heap and cell table (:mod:`...compiled.kernel_store`) against
oracles: Python's :mod:`heapq` on tuples, and a dict of cells."""

from __future__ import annotations

import heapq

import numpy as np
import pytest

pytest.importorskip("numba")

from locopower.planning.backends.compiled import kernel_store as ks


def test_four_ary_heap_pops_as_python_tuples():
    """Pushes and pops interleaved at random, with many equal f and h (the tie-breaks decide):
    the rows come out in the order of heapq on ``(f, h, counter)`` tuples."""
    rng = np.random.default_rng(7)
    hp = np.empty((4096, 4))
    size, ref, counter, got, want = 0, [], 0, [], []
    for _ in range(6000):
        if size and rng.random() < 0.45:
            got.append((*hp[0, :3].tolist(), int(hp[0, 3])))
            size -= 1
            if size:
                ks.heap_pop_fix(hp, size)
            want.append(heapq.heappop(ref))
        elif size < hp.shape[0]:
            f = float(rng.integers(0, 6)) * 0.25
            h = float(rng.integers(0, 3)) * 0.5
            counter += 1
            vid = int(rng.integers(0, 1 << 40))
            ks.heap_push(hp, size, f, h, float(counter), float(vid))
            size += 1
            heapq.heappush(ref, (f, h, float(counter), vid))
    while size:
        got.append((*hp[0, :3].tolist(), int(hp[0, 3])))
        size -= 1
        if size:
            ks.heap_pop_fix(hp, size)
        want.append(heapq.heappop(ref))
    assert len(got) > 3000 and got == want


def test_cell_table_finds_every_cell_before_and_after_a_rehash():
    rng = np.random.default_rng(3)
    cells = {tuple(int(x) for x in rng.integers(-(1 << 40), 1 << 40, 3)) for _ in range(300)}
    cells |= {(i, -i, 0) for i in range(-50, 50)}  # neighbouring cells (clusters in the table)
    table = ks.new_table(1024)
    mask = table.shape[0] - 1
    ids = {}
    for v, (kx, ky, kw) in enumerate(sorted(cells)):
        r, slot = ks.find_cell(table, kx, ky, kw, mask)
        assert r == -1
        ks.put_cell(table, slot, kx, ky, kw, v)
        ids[(kx, ky, kw)] = v
    for t in (table, ks.rehash_cells(table, 4096)):
        m = t.shape[0] - 1
        for (kx, ky, kw), v in ids.items():
            assert ks.find_cell(t, kx, ky, kw, m)[0] == v
        for kx, ky, kw in [(1 << 41, 0, 0), (0, 0, 1), (-51, 51, 0)]:
            assert ks.find_cell(t, kx, ky, kw, m)[0] == -1
        assert (t[:, 3] >= 0).sum() == len(ids)


@pytest.mark.parametrize("case", ["A", "B", "C"])
def test_per_edge_filters_give_the_same_verdicts(case):
    """The edge test with each edge's own reach (the label kernel's fast path), with each
    edge's own bounding disc moved with it (the planner kernel's) and with neither: the same
    valid edges and end states, bit for bit, from random parents near the obstacles and the
    bounds of problems A, B and C."""
    from locopower.planning.backends.compiled import backend
    from locopower.planning.backends.compiled.kernel_edges import (
        edge_discs,
        edge_reaches,
        edges_free,
    )
    from locopower.planning.scenarios.reference import problem_a, problem_b, problem_c

    problem, config = {"A": lambda: problem_a(0.25), "B": problem_b, "C": problem_c}[case]()
    inputs, why = backend.fit(problem, config)
    assert inputs is not None, why
    _, mt, ot, _, wt, _ = inputs.args
    b = ot.c_edge.shape[1]
    reach = edge_reaches(mt.mode, mt.body, mt.nodes, mt.reach_m)
    assert (reach <= mt.reach_m[:, None]).all() and (reach > 0).any()
    discs = edge_discs(mt.mode, mt.body, mt.nodes, mt.reach_m)
    for sh in range(mt.body.shape[0]):  # every tested node lies in its edge's disc
        k = mt.nodes[sh]
        d = np.hypot(mt.body[sh, :, 1:k, 0] - discs[sh, :, None, 0],
                     mt.body[sh, :, 1:k, 1] - discs[sh, :, None, 1])  # fmt: skip
        assert (d <= discs[sh, :, None, 2] * (1 + 1e-12)).all()
    assert (discs[:, :, 2] < 0.6 * reach + 1e-12).any()  # (tighter than the reach: it matters)
    rng = np.random.default_rng(11)
    nc, npl = wt.circles.shape[0], wt.pbounds.shape[0]
    tested = 0
    for i in range(600):
        gap = rng.uniform(0.0, 0.8)
        if wt.use_bounds and i % 3 == 0:  # near a bound
            x0, x1, y0, y1 = wt.bounds
            side = rng.integers(0, 4)
            px, py = rng.uniform(x0, x1), rng.uniform(y0, y1)
            inset = wt.body_r + gap
            px = x0 + inset if side == 0 else (x1 - inset if side == 1 else px)
            py = y0 + inset if side == 2 else (y1 - inset if side == 3 else py)
        else:  # near an obstacle
            q = rng.integers(0, len(wt.discs))
            ang = rng.uniform(0, 2 * np.pi)
            rad = wt.discs[q, 2] + gap
            px, py = wt.discs[q, 0] + rad * np.cos(ang), wt.discs[q, 1] + rad * np.sin(ang)
        pyaw = rng.uniform(-np.pi, np.pi)
        sh = int(rng.integers(0, mt.body.shape[0]))
        out = []
        for how in ("none", "reach", "disc"):
            ok = np.zeros(b, bool)
            cs = np.zeros((b, 3))
            args = (
                mt.mode, mt.body, mt.arc_r, mt.straight, mt.shape_ok, sh, mt.nodes[sh], px, py,
                pyaw, True, mt.reach_m[sh], wt.use_bounds, wt.bounds, wt.body_r, wt.circles,
                wt.discs, wt.pverts, wt.poff, wt.pbounds, wt.clear_tol, wt.use_grid,
                wt.grid_blocked, wt.grid_origin, wt.grid_mpp, wt.idx_f, wt.idx_i,
                np.empty(nc, np.int64), np.empty(npl, np.int64), ok, cs,
            )  # fmt: skip
            if how == "reach":
                edges_free(*args, reach, np.empty(nc), np.empty(nc, np.int64))
            elif how == "disc":
                edges_free(*args, None, np.empty(nc), np.empty(nc, np.int64), discs)
            else:
                edges_free(*args)
            out.append((ok.copy(), np.where(ok[:, None], cs, 0.0)))
        for other in out[1:]:
            assert np.array_equal(out[0][0], other[0])
            assert np.array_equal(out[0][1], other[1])
        tested += int((~out[0][0] & mt.shape_ok[sh]).any())
    assert tested > 20  # parents with blocked edges were met
