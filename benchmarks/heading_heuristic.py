"""Would a heading-aware heuristic pay on the occupancy maps? (issue 29's 5x target; a study, not
integrated: docs/planning-scale.md has the finding.)

Usage::

    python benchmarks/heading_heuristic.py               # the 80 m occupancy map
    python benchmarks/heading_heuristic.py --size 40 --samples 10

Three steps, on the worlds of ``benchmarks/scale.py`` (XRL, scenario E's controls and grid):

1. **The free-space cost-to-go of the planner's own controls** by the heading's angle ``alpha``
   to the goal bearing: the compiled planner in an empty world from ``(0, 0, alpha)`` to a goal
   disc (radius 1 m) at ``(D, 0)``, ``D`` = 20 and 40 m, ``alpha`` in 17 steps over
   ``[0, pi]``; ``Delta(alpha)`` = its cost less today's heuristic (``e_min`` x the gap), the
   smaller over ``D`` (translation and rotation invariant: a look-up table of the lattice
   planners' kind, here over the one variable the straight line ignores).
2. **Expansions**: the Python backend on the map with ``h = e_min x gap + Delta`` (``Delta``
   of the lower end of each ``alpha`` bracket and 0 within 20 m of the goal, where it was not
   measured: ``heading``; or interpolated between the table's points and ramped in linearly
   over the last 20 m: ``smooth``) against the same search with ``h = e_min x gap``;
   expansions and cost.
3. **Tightness**: at generated states of that search sampled with a fixed seed (gap at least
   20 m), the true cost-to-go (the compiled planner from the state) against both heuristics.

``Delta`` comes from searches that merge states on a grid, so it is an estimate, not a proof
(step 3 counts the states where it overestimates).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scale  # (the worlds and their files)


def _plan(path: Path, backend: str = "compiled", objective=None):
    from locopower.planning import plan
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import build_problem, planner_config

    scen = load_scenario(path)
    prob = build_problem(scen)
    if objective is not None:
        prob = dataclasses.replace(prob, objective=objective(prob.objective))
    return prob, plan(prob, dataclasses.replace(planner_config(scen), backend=backend))


def _with_start(doc: dict, start, folder: Path, name: str, world=None, goal=None) -> Path:
    import yaml

    d = dict(doc, start=[float(v) for v in start])
    if world is not None:
        d["world"] = world
    if goal is not None:
        d["goal"] = goal
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def free_space_delta(doc: dict, folder: Path, distances=(20.0, 40.0), steps: int = 16):
    """``(alphas (steps + 1,), delta (steps + 1,) [J], rows)``: step 1 of the docstring."""
    alphas = np.pi * np.arange(steps + 1) / steps
    rows = []
    for dist in distances:
        world = {"bounds": [-40.0, dist + 40.0, -60.0, 60.0], "body_radius_m": 0.3}
        goal = {"center": [dist, 0.0], "radius": 1.0}
        for a in alphas:
            path = _with_start(doc, [0.0, 0.0, a], folder, "free", world, goal)
            prob, res = _plan(path)
            h = float(prob.objective.heuristics(np.array([[0.0, 0.0, a]]), prob.goal)[0])
            rows.append({"D": dist, "alpha": float(a), "cost": float(res.cost), "h": h,
                         "expansions": int(res.expansions)})  # fmt: skip
    delta = np.array([min(r["cost"] - r["h"] for r in rows if r["alpha"] == a) for a in alphas])
    return alphas, np.maximum(delta, 0.0), rows


def heading_objective(delta: np.ndarray, min_gap_m: float, use: bool, record: list,
                      smooth: bool = False):  # fmt: skip
    """A factory for :func:`_plan`: the XRL energy objective with ``e_min x gap + Delta``
    (``use``; else the plain heuristic through the same code), recording every 50th batch of
    generated states with both heuristics in ``record``. ``Delta``: the lower end of each
    ``alpha`` bracket from a gap of ``min_gap_m`` on, or (``smooth``) interpolated linearly
    between the table's points and ramped in linearly from 0 at the goal to ``min_gap_m``."""
    from locopower.planning.energy.objectives import XrlEnergyObjective

    steps = delta.size - 1
    lower = np.minimum(delta[:-1], delta[1:])  # per alpha bracket: the smaller end
    grid = np.pi * np.arange(steps + 1) / steps
    calls = [0]

    class Heading(XrlEnergyObjective):
        scalar_heuristic_fn = None  # (the Python backend's scalar hooks bypass heuristics)

        def goal_distance_scale(self, goal, position_dims):
            return None

        def heuristics(self, states, goal):
            s = np.atleast_2d(np.asarray(states, float))
            h = XrlEnergyObjective.heuristics(self, s, goal)
            bearing = np.arctan2(goal.center[1] - s[:, 1], goal.center[0] - s[:, 0])
            a = np.abs((s[:, 2] - bearing + np.pi) % (2 * np.pi) - np.pi)
            k = np.minimum((a / (np.pi / steps)).astype(int), steps - 1)
            gap = h / self._rate()
            if smooth:  # (and ramped in over the first min_gap_m: no step at that ring)
                hh = h + np.interp(a, grid, delta) * np.clip(gap / min_gap_m, 0.0, 1.0)
            else:
                hh = h + np.where(gap >= min_gap_m, lower[k], 0.0)
            calls[0] += 1
            if calls[0] % 50 == 0:
                record.extend(np.column_stack([s, h, hh, h / self._rate()]).tolist())
            return hh if use else h

    def make(base):
        import copy

        obj = copy.copy(base)
        obj.__class__ = Heading
        return obj

    return make


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=float, default=80.0, help="occupancy map side: 40 or 80 m")
    ap.add_argument("--samples", type=int, default=20, help="states for the tightness step")
    ap.add_argument("--json", dest="json_out", default=None, help="write the figures here")
    args = ap.parse_args(argv)
    import yaml

    world = next((w for w in scale.WORLDS if w.kind == "occupancy" and w.size_m == args.size),
                 None)  # fmt: skip
    if world is None:
        ap.error(f"--size {args.size:g}: no occupancy world of that side (40 or 80 m)")
    folder = Path(tempfile.mkdtemp(prefix="locopower-heading-"))
    path = scale.write_scenario(world, folder)
    doc = yaml.safe_load(path.read_text())
    alphas, delta, _ = free_space_delta(doc, folder)
    print("alpha [deg]  " + " ".join(f"{math.degrees(a):6.1f}" for a in alphas))
    print("Delta [J]    " + " ".join(f"{d:6.1f}" for d in delta), flush=True)
    out: dict = {"world": world.name, "alpha": alphas.tolist(), "delta_j": delta.tolist()}
    record: list = []
    for key, use, smooth in (("straight", False, False), ("heading", True, False),
                             ("smooth", True, True)):  # fmt: skip
        rec = record if key == "heading" else []
        _, res = _plan(path, "python", heading_objective(delta, 20.0, use, rec, smooth))
        out[key] = {"expansions": int(res.expansions), "cost_j": float(res.cost)}
        print(f"{key:<9} expansions {res.expansions:8d}  cost {res.cost:9.1f} J", flush=True)
    states = np.array(record)
    states = states[states[:, 5] >= 20.0]
    rng = np.random.default_rng(7)
    pick = states[rng.choice(len(states), size=min(args.samples, len(states)), replace=False)]
    ratios = []
    for q, s in enumerate(pick):
        _, res = _plan(_with_start(doc, s[:3], folder, f"state{q}"))
        if res.status.value == "found":
            ratios.append((s[3] / res.cost, s[4] / res.cost))
    r = np.array(ratios)
    out["tightness"] = {"n": len(r), "straight_over_true": r[:, 0].tolist(),
                        "heading_over_true": r[:, 1].tolist()}  # fmt: skip
    for name, col in (("straight", 0), ("heading", 1)):
        print(f"h/true ({name}): median {np.median(r[:, col]):.3f}, range "
              f"{r[:, col].min():.3f}-{r[:, col].max():.3f} over {len(r)} states"
              f"{'' if col == 0 else f', above 1 at {int((r[:, 1] > 1).sum())}'}")  # fmt: skip
    if args.json_out:
        Path(args.json_out).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
