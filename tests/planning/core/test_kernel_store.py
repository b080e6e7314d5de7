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
