"""Calibration of the bound's work model (issue 29): measured cost of each step against the work
it is charged, in fresh worker processes after a compiled plan (as ``locopower plan`` runs
them).

Usage::

    python benchmarks/bound_work.py                     # the circle, polygon and fixed worlds
    python benchmarks/bound_work.py --kinds circles --max-size 80

Per world of ``benchmarks/scale.py`` (the same files), one worker plans it on the compiled
backend, then runs the visibility bound with an unlimited work budget (every round, so every
step size the world has, on the budgeted code path) with its steps timed: the relaxed
obstacles (``setup``), each blocking test of a path (``check``: cheap; ``polygons``: the
exact tests, with the unit builds), each graph round (``round``, over ``k`` discs). For
each step the worker prints the measured time [us], the work the model of
:mod:`locopower.planning.tradeoff.visibility` charges it, and their ratio in us per
expansion-equivalent, next to the search's own us per expansion. The model is honest where
every step's ratio is below the search's us per expansion (then a bound given 10 % of the
search's expansions takes at most 10 % of its time); ``worst`` is the largest ratio per step
kind.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scale  # (the worlds and their files)


def worker(path: str) -> None:
    import dataclasses

    import numpy as np
    import scipy.sparse.csgraph  # noqa: F401  (imports are not the bound's time)

    import locopower.planning.tradeoff.visibility as vis
    from locopower.planning import plan
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import build_problem, planner_config

    scen = load_scenario(path)
    problem = build_problem(scen)
    cfg = dataclasses.replace(planner_config(scen), backend="compiled")
    plan(problem, dataclasses.replace(cfg, max_expansions=1))
    res = plan(problem, cfg)
    steps: list[dict] = []
    graph0, hit0, relaxed0 = vis.graph_shortest_path, vis.units_hit, vis.relaxed_obstacles

    def graph(discs, blockers, concave, *a, **k):
        t = time.perf_counter()
        out = graph0(discs, blockers, concave, *a, **k)
        us = 1e6 * (time.perf_counter() - t)
        steps.append({"step": "round", "size": int(discs.shape[0]) + 2, "us": us,
                      "work": vis.round_work(discs.shape[0] + 2)})  # fmt: skip
        return out

    def hit(pts, arcs, obs, skip, *a, exact_polygons=True, **k):
        t = time.perf_counter()
        out = hit0(pts, arcs, obs, skip, *a, exact_polygons=exact_polygons, **k)
        us = 1e6 * (time.perf_counter() - t)
        if exact_polygons:  # the exact tests of the polygons not skipped (unit builds too)
            n = int((~skip).sum())
            steps.append({"step": "polygons", "size": n, "us": us, "work": vis.POLYGON_WORK * n})
        else:
            samples, cand = len(pts) - 1 + len(arcs), int((~skip).sum())
            steps.append({"step": "check", "size": samples * cand, "us": us,
                          "work": vis.check_work(samples, cand)})  # fmt: skip
        return out

    def relaxed(world, *a, **k):
        t = time.perf_counter()
        out = relaxed0(world, *a, **k)
        us = 1e6 * (time.perf_counter() - t)
        nc, npoly = len(world.circles), len(world.polygons)
        steps.append({"step": "setup", "size": nc + npoly, "us": us,
                      "work": vis.setup_work(nc, npoly)})  # fmt: skip
        return out

    vis.graph_shortest_path, vis.units_hit, vis.relaxed_obstacles = graph, hit, relaxed
    start = tuple(float(v) for v in np.asarray(scen.start, float)[:2])
    goal = tuple(float(v) for v in scen.goal.center[:2])
    t = time.perf_counter()
    b = vis.shortest_path_bound(
        scen.world,
        start,
        goal,
        float(scen.goal.radius),
        float(scen.model.node_spacing_m),
        work_budget=1e18,
    )  # fmt: skip  (every round, as budgeted)
    total_us = 1e6 * (time.perf_counter() - t)
    print(json.dumps({"expansions": int(res.expansions),
                      "us_per_exp": 1e6 * res.plan_time_s / max(res.expansions, 1),
                      "total_us": total_us, "work": b.work, "rounds": b.rounds,
                      "steps": steps}))  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kinds", default="circles,polygons,fixed")
    ap.add_argument("--max-size", type=float, default=160.0, help="largest world side [m]")
    ap.add_argument("--json", dest="json_out", default=None, help="write the rows to this file")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker)
        return 0
    kinds = args.kinds.split(",")
    worlds = [w for w in scale.WORLDS if w.kind in kinds and w.size_m <= args.max_size]
    folder = Path(tempfile.mkdtemp(prefix="locopower-bound-work-"))
    import os

    print(f"# bound work calibration, load {os.getloadavg()[0]:.1f}; us per expansion-"
          "equivalent charged (measured us / work)")  # fmt: skip
    print(f"{'world':<28} {'us/exp':>7} {'total us':>9} {'work':>8} {'us/work':>8}   "
          "worst us/work per step (setup, check, polygons, round)")  # fmt: skip
    rows = []
    for w in worlds:
        path = scale.write_scenario(w, folder)
        p = subprocess.run([sys.executable, __file__, "--worker", str(path)],
                           capture_output=True, text=True)  # fmt: skip
        line = next((x for x in p.stdout.splitlines() if x.startswith("{")), None)
        if line is None:
            print(f"{w.name:<28} error: {(p.stderr.strip().splitlines() or ['?'])[-1]}")
            continue
        r = json.loads(line)
        r["world"] = w.name
        rows.append(r)
        worst = {}
        for s in r["steps"]:
            worst[s["step"]] = max(worst.get(s["step"], 0.0), s["us"] / max(s["work"], 1e-9))
        per = "  ".join(f"{k} {worst[k]:.2f}" if k in worst else f"{k} -"
                        for k in ("setup", "check", "polygons", "round"))  # fmt: skip
        print(f"{w.name:<28} {r['us_per_exp']:7.2f} {r['total_us']:9.0f} {r['work']:8.0f} "
              f"{r['total_us'] / max(r['work'], 1e-9):8.2f}   {per}", flush=True)  # fmt: skip
    if args.json_out:
        Path(args.json_out).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
