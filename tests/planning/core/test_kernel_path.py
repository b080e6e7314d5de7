"""The planner kernel's goal choice and path trace-back (:func:`...compiled.kernel.best_goal`,
:func:`...compiled.kernel.chain`) against the rules both backends share
(:func:`~locopower.planning.core.search_rules.best_goal_vertex`, :func:`vertex_chain`)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from locopower.planning.backends.compiled import backend as compiled
from locopower.planning.backends.compiled import kernel, workspace
from locopower.planning.core.search_rules import best_goal_vertex, vertex_chain
from locopower.planning.scenarios.reference import problem_a, problem_b, problem_c, problem_d


def test_goal_choice_equals_the_shared_rule_with_ties():
    """Random goal lists (repeats included) over costs and tie-break costs drawn from a few
    values, so that every level of the ordering (tie-break cost, cost, id) decides some
    cases; the tolerance admits costs slightly above the found one."""
    rng = np.random.default_rng(3)
    decided = set()
    for _ in range(3000):
        nv = int(rng.integers(1, 40))
        vg = rng.integers(0, 4, nv) * 0.5 + rng.choice([0.0, 1e-12, 1e-3], nv)
        vtb = rng.integers(0, 3, nv) * 0.25
        vgoal = rng.random(nv) < 0.6
        gl = rng.integers(0, nv, int(rng.integers(1, 2 * nv + 1)))
        cands = [int(w) for w in gl if vgoal[w]]
        if not cands:
            continue
        found = int(rng.choice(cands))
        rtol = float(rng.choice([0.0, 1e-9, 1e-2]))
        want = best_goal_vertex(gl.tolist(), vgoal, vg, vtb, found, rtol)
        got = kernel.best_goal(gl, gl.size, vgoal, vg, vtb, found, rtol)
        assert got == want
        near = [w for w in set(cands) if vg[w] <= vg[found] + rtol * max(vg[found], 1.0)]
        tbs = sorted(vtb[w] for w in near)
        if len(near) > 1:  # which level of the ordering chose the winner
            decided.add("tie-break" if tbs[0] != tbs[1] else "cost-or-id")
    assert decided == {"tie-break", "cost-or-id"}


def test_chain_equals_the_shared_trace_back():
    """Random parent trees (each vertex's parent an earlier one, the root's -1)."""
    rng = np.random.default_rng(5)
    for _ in range(500):
        nv = int(rng.integers(1, 200))
        vpar = np.array([-1] + [int(rng.integers(0, i)) for i in range(1, nv)], np.int64)
        end = int(rng.integers(0, nv))
        assert kernel.chain(end, vpar).tolist() == vertex_chain(end, vpar)
    assert kernel.chain(-1, np.array([-1], np.int64)).size == 0


@pytest.mark.parametrize("build", [lambda: problem_a(0.3), problem_b, problem_c, problem_d])
def test_kernel_path_of_the_reference_problems(build):
    """The kernel's end vertex and path are the shared rules applied to its own vertex table
    (the ahead-of-time or JIT kernel, whichever plans)."""
    problem, config = build()
    problem.validate()
    inputs, why = compiled.fit(problem, config)
    assert inputs is not None, why
    kt = compiled._kernel_types()
    out = kt.KernelOutput(*inputs.search(*inputs.args, 0.0, workspace.new(problem.n_states)))
    ws, nv = kt.Workspace(*out.workspace), out.nv  # (the vertices: its first nv rows)
    assert out.found >= 0
    end = best_goal_vertex(
        ws.goals[: out.ngl].tolist(),
        ws.vgoal[:nv],
        ws.vg[:nv],
        ws.vtb[:nv],
        int(out.found),
        config.cost_rel_tolerance,
    )
    assert out.end == end
    assert out.path.tolist() == vertex_chain(end, ws.vpar[:nv])
    assert out.path[0] == 0  # (the start)
