"""Trade-off and refinement timings on the built-in scenarios (a benchmark, not a test).

Usage::

    python benchmarks/tradeoff.py refine E A B C D     # lattice vs refined cost, gaps, times
    python benchmarks/tradeoff.py deadline E --max-duration-s 300 --limit-s 120
    python benchmarks/tradeoff.py pareto E --limit-s 300

``refine``: per scenario, the lattice plan (scenario cost, default backend), then
:func:`refine_outcome` with ``--budget-s`` (default 0.5 s): lattice and refined cost, the
lower bound's gap before and after, the refinement time. ``deadline`` / ``pareto``: the
unconstrained plans' times on both backends and the label search's time, labels and status
(``--limit-s``: its wall-time limit). Timings depend on the machine and its load: say which.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from locopower.planning.planner import plan
from locopower.planning.scenarios.loading import load_scenario
from locopower.planning.scenarios.running import build_problem, plan_scenario, planner_config
from locopower.planning.tradeoff.scenario import (
    pareto_front,
    plan_within_duration,
    plan_within_energy,
    refine_outcome,
)


def _unconstrained(scen) -> None:
    for backend in ("compiled", "python"):
        for cost in ("energy", "time"):
            cfg = dataclasses.replace(planner_config(scen, cost), backend=backend)
            plan(build_problem(scen, cost), cfg)  # warm (kernel load, caches)
            t = time.perf_counter()
            r = plan(build_problem(scen, cost), cfg)
            dt = time.perf_counter() - t
            print(f"{scen.name} unconstrained {cost:6s} {backend:8s} {r.status.value} "
                  f"cost {r.cost:.6g} expansions {r.expansions} time {dt:.3f} s")  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["refine", "deadline", "budget", "pareto"])
    ap.add_argument("scenarios", nargs="+")
    ap.add_argument("--budget-s", type=float, default=0.5)
    ap.add_argument("--limit-s", type=float, default=120.0)
    ap.add_argument("--max-duration-s", type=float, default=300.0)
    ap.add_argument("--max-energy-j", type=float, default=3000.0)
    a = ap.parse_args(argv)
    for name in a.scenarios:
        scen = load_scenario(name)
        if a.what == "refine":
            out = plan_scenario(scen)
            _, info = refine_outcome(scen, out, None, a.budget_s)
            print(f"{name} {info['cost']}: lattice {info['lattice_cost']:.6g} refined "
                  f"{info['refined_cost']:.6g} ({info['improvement_pct']:.2f} %), gap "
                  f"{info['lattice_gap_pct']:.2f} % -> {info['refined_gap_pct']:.2f} %, "
                  f"{info['refine_time_s']:.3f} s, {info['evaluations']} rollouts; "
                  f"{info['message']}")  # fmt: skip
            continue
        _unconstrained(scen)
        t = time.perf_counter()
        if a.what == "pareto":
            f = pareto_front(scen, max_time_s=a.limit_s)
            print(f"{name} pareto: {f.status}, {len(f.points)} points, labels expanded "
                  f"{f.search.expansions}, {time.perf_counter() - t:.2f} s")  # fmt: skip
            print(f.to_dataframe().to_string(index=False))
            continue
        if a.what == "deadline":
            r = plan_within_duration(scen, a.max_duration_s, max_time_s=a.limit_s)
        else:
            r = plan_within_energy(scen, a.max_energy_j, max_time_s=a.limit_s)
        s = r.summary()
        print(f"{name} {a.what}: {s['status']} energy {s['energy_j']} duration "
              f"{s['duration_s']} labels expanded {s['labels_expanded']} "
              f"{time.perf_counter() - t:.2f} s")  # fmt: skip


if __name__ == "__main__":
    main()
