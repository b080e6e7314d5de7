"""The planner kernel's arrays kept between searches (:mod:`...compiled.workspace`): a search
on a kept set gives, bit for bit, the search on a fresh set, whatever ran on the set before
(a larger search, whose table is emptied slot by slot, or a smaller one, emptied whole); the
kernel leaves every table slot empty; the pool keeps one set per state dimension, drops
oversize sets, and hands threads planning at once their own sets."""

from __future__ import annotations

import threading

import numpy as np
import pytest

pytest.importorskip("numba")

from locopower.planning import plan
from locopower.planning.backends.compiled import backend as compiled
from locopower.planning.backends.compiled import kernel_store, workspace
from locopower.planning.backends.compiled.kernel_parts import cell_key
from locopower.planning.backends.compiled.kernel_types import KernelOutput, Workspace
from locopower.planning.scenarios.reference import problem_a, problem_b, problem_c

_VERTEX_FIELDS = ("vs", "vg", "vtb", "vpar", "vctl", "vce", "vgoal")


def _search(build, ws):
    """The kernel's output on problem ``build()`` from workspace ``ws``, and the set after."""
    problem, config = build()
    problem.validate()
    inputs, why = compiled.fit(problem, config)
    assert inputs is not None, why
    out = KernelOutput(*inputs.search(*inputs.args, 0.0, ws))
    return out, Workspace(*out.workspace)


def _vertex_tables(out, ws):
    nv = out.nv
    tables = {f: getattr(ws, f)[:nv].copy() for f in _VERTEX_FIELDS}
    tables["goals"] = ws.goals[: out.ngl].copy()
    return (out.status, out.found, out.expansions, out.max_depth, out.end), tables


def _same(a, b):
    assert a[0] == b[0]
    for f, arr in a[1].items():
        np.testing.assert_array_equal(arr, b[1][f], err_msg=f)  # (bit for bit: same search)


@pytest.mark.parametrize("before", ["larger", "smaller", "same"])
def test_a_kept_set_searches_as_a_fresh_one(before):
    """Problem A r=0.3 (5 300 vertices: the fresh set grows) on a fresh set, then on the set
    left by a larger search (A r=0.2, 16 000 vertices: its table is emptied slot by slot), a
    smaller one (B, whose table is emptied whole) or the same search."""
    fresh = _vertex_tables(*_search(lambda: problem_a(0.3), workspace.new(3)))
    first = {"larger": lambda: problem_a(0.2), "smaller": problem_b}.get(before)
    _, ws = _search(first or (lambda: problem_a(0.3)), workspace.new(3))
    _same(_vertex_tables(*_search(lambda: problem_a(0.3), ws)), fresh)


@pytest.mark.parametrize("build", [lambda: problem_a(0.3), problem_b, problem_c])
def test_the_kernel_leaves_every_table_slot_empty(build):
    """Both ways of emptying the table: a set the search fills densely (emptied whole) and one
    four times larger than it needs (emptied slot by slot)."""
    n = build()[0].n_states
    for vertices in (workspace.FIRST_VERTICES, 1 << 16):
        out, ws = _search(build, workspace.new(n, vertices))
        assert out.nv > 100
        assert (ws.table[:, 3] == -1).all()


def test_clear_cells_empties_tables_with_colliding_probe_chains():
    """Random cells in a small table (long probe chains), emptied by either path."""
    rng = np.random.default_rng(5)
    gdims = np.array([0, 1, 2])
    inv_res = np.array([10.0, 10.0, 4.0])
    on = np.ones(3, bool)
    for size, nv in ((1024, 400), (1 << 14, 300)):  # dense: whole; sparse: slot by slot
        table = kernel_store.new_table(size)
        # One vertex per cell, as in a search: distinct cells, a random point in each.
        idx = np.unravel_index(rng.choice(60 * 60 * 24, nv, replace=False), (60, 60, 24))
        cells = np.stack(idx, axis=1) - np.array([30, 30, 12])
        vs = (cells + rng.uniform(0.05, 0.95, (nv, 3))) / inv_res
        for v in range(nv):
            k = cell_key(vs[v, 0], vs[v, 1], vs[v, 2], inv_res, on)
            assert k == tuple(cells[v])
            found, slot = kernel_store.find_cell(table, *k, size - 1)
            assert found < 0
            kernel_store.put_cell(table, slot, *k, v)
        assert (table[:, 3] >= 0).sum() == nv
        kernel_store.clear_cells(table, vs, nv, np.empty(nv, np.int64), gdims, inv_res, on)
        assert (table[:, 3] == -1).all()


def test_new_sets_start_on_cache_lines_and_empty():
    ws = workspace.new(4, 100)
    for name, a in ws._asdict().items():
        assert a.ctypes.data % 64 == 0, name
        assert a.flags.c_contiguous and a.flags.writeable, name
    assert ws.vs.shape == (100, 4) and ws.heap.shape == (100, 4)
    assert ws.table.shape == (256, 4) and (ws.table[:, 3] == -1).all()
    assert workspace._nbytes(ws) == sum(a.nbytes for a in ws)  # (the cap's cheap count)
    with pytest.raises(ValueError, match="n >= 1"):
        workspace.new(0)


def test_the_pool_keeps_one_set_per_dimension_and_drops_oversize(monkeypatch):
    workspace.release()
    a, b = workspace.new(3), workspace.new(5)
    workspace.give(a)
    workspace.give(b)
    assert workspace.take(3) is a and workspace.take(5) is b
    assert workspace.take(3) is not a  # (taken: a new set)
    assert workspace.kept_bytes() == 0
    monkeypatch.setattr(workspace, "MAX_KEPT_BYTES", sum(x.nbytes for x in a) - 1)
    workspace.give(a)
    assert workspace.kept_bytes() == 0  # (too large: not kept)
    monkeypatch.undo()
    workspace.give(a)
    assert workspace.kept_bytes() == sum(x.nbytes for x in a)
    workspace.release()
    assert workspace.kept_bytes() == 0


def test_plans_reuse_the_set_and_threads_get_their_own():
    """Sequential plans hand the kept set on; plans in two threads at once give the results
    of the same plans run one after the other."""
    workspace.release()
    problem, config = problem_a(0.3)
    plan(problem, config)
    kept = workspace.take(3)  # (grown to this problem by the plan)
    workspace.give(kept)
    plan(problem, config)
    assert workspace.take(3).vs is kept.vs  # (the same arrays, not grown again)
    builds = [lambda: problem_a(0.3), problem_b, lambda: problem_a(0.25), problem_b]
    alone = [plan(*b()) for b in builds]
    results = [None] * len(builds)

    def run(i):
        for _ in range(3):
            results[i] = plan(*builds[i]())

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(builds))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r, s in zip(results, alone, strict=True):
        assert r.expansions == s.expansions and r.vertices == s.vertices
        np.testing.assert_array_equal(r.states, s.states)


def test_a_table_much_larger_than_its_search_needed_is_shrunk_when_kept():
    """The vertex arrays of a large search are kept whole; its cell table is replaced by one
    sized for the last search where it is four or more times larger (a small search probing
    a table spread over megabytes misses the caches)."""
    workspace.release()
    big = workspace.new(3, 1 << 16)
    workspace.give(big, 20_000)  # (40 000 slots needed: 65 536 -> kept)
    assert workspace.take(3).table is big.table
    workspace.give(big, 1_000)  # (the first size, 8 192 slots: 131 072 is 16 times that)
    kept = workspace.take(3)
    assert kept.vs is big.vs and kept.heap is big.heap
    assert kept.table.shape == (2 * workspace.FIRST_VERTICES, 4)
    assert (kept.table[:, 3] == -1).all() and kept.table.ctypes.data % 64 == 0
    workspace.release()


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="no fork on this platform")
def test_a_forked_process_starts_with_no_kept_sets():
    import os

    workspace.release()
    workspace.give(workspace.new(3))
    assert workspace.kept_bytes() > 0
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # (the child: report what it kept, leave at once)
        os.write(write, str(workspace.kept_bytes()).encode())
        os._exit(0)
    os.close(write)
    reported = os.read(read, 64).decode()
    os.waitpid(pid, 0)
    assert reported == "0" and workspace.kept_bytes() > 0
    workspace.release()
