"""Planning at the scale of real maps: search, bound, collision checks and heuristic (issue 29).

Usage::

    python benchmarks/scale.py                       # every world up to 160 m, both backends
    python benchmarks/scale.py --max-size 40         # a quick run (worlds up to 40 m)
    python benchmarks/scale.py --kinds circles,occupancy --backends compiled
    python benchmarks/scale.py --heuristics straight,field --json rows.json
    python benchmarks/scale.py --process-max-size 40     # `plan --json` processes up to 40 m

Worlds (fixed seeds; the XRL hexapod with the scenario E settings: body radius 0.3 m, check
spacing 0.15 m, E's control samples and grid, minimum energy; start ``(1, 1)`` heading 0, goal
disc of radius 1 m around ``(S - 1, S - 1)``; bounds ``[0, S]^2``):

- ``circles``: ``S`` = 10, 20, 40, 80, 160 m with 5, 40, 160, 640, 2560 random circles
  (radius 0.3 to 1.0 m; none within 1.5 m of the start or the goal);
- ``polygons``: ``S`` = 20, 40, 80 m with 40, 160, 640 random convex polygons (3 to 6 corners,
  circumradius 0.3 to 1.2 m);
- ``occupancy``: images at 5 cm per pixel, ``S`` = 40 and 80 m (800 and 1600 px): random
  discs and wall segments rasterised;
- ``maze``: images at 5 cm per pixel, 40 and 80 m: 5 x 5 and 10 x 10 rooms joined by doors
  along a random spanning tree (dead ends everywhere: the case a straight-line heuristic
  handles worst);
- ``fixed``: circles as ``circles``, all on the same 160 m map, with 5, 40, 160, 640 and 2560
  of them (the time per expansion against the obstacle count on equal footing: the same
  length of search, where the ``circles`` series' small worlds end after a few hundred
  expansions). Not in the default kinds (``--kinds fixed``).

Per world and backend, each in its own worker process (so peak memory is that plan's): the
search time (``plan_time_s``), expansions, time per expansion, the time of the lower bound
every plan reports (:func:`locopower.planning.scenarios.bounds.lower_bound`, the path-length
bound of its method), the peak resident memory of the worker, and the cost. ``proc s`` is the
wall time of a whole ``locopower plan FILE --json`` process (for worlds up to
``--process-max-size``; ``proc MB`` its peak memory). A worker that exceeds ``--budget-s``
is stopped; the figures it had printed by then (the search comes before the bound) are kept
and the rest shown as ``>budget``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

BODY_M = 0.3
GOAL_R_M = 1.0
KEEP_CLEAR_M = 1.5


@dataclass(frozen=True)
class World:
    """One benchmark world: a kind, a size ``S`` [m] and an obstacle count (``n``)."""

    kind: str
    size_m: float
    n: int
    seed: int

    @property
    def name(self) -> str:
        if self.kind in ("occupancy", "maze"):
            px = round(self.size_m / 0.05)
            return f"{self.kind} {self.size_m:g} m ({px} px)"
        return f"{self.kind} {self.size_m:g} m, {self.n}"


WORLDS = [
    World("circles", 10, 5, 1),
    World("circles", 20, 40, 2),
    World("circles", 40, 160, 3),
    World("circles", 80, 640, 4),
    World("circles", 160, 2560, 5),
    World("polygons", 20, 40, 12),
    World("polygons", 40, 160, 13),
    World("polygons", 80, 640, 14),
    World("occupancy", 40, 160, 23),
    World("occupancy", 80, 640, 24),
    World("maze", 40, 25, 33),
    World("maze", 80, 100, 34),
    World("fixed", 160, 5, 41),
    World("fixed", 160, 40, 42),
    World("fixed", 160, 160, 43),
    World("fixed", 160, 640, 44),
    World("fixed", 160, 2560, 5),  # the circles series' 160 m world
]


def _ends(s: float):
    return np.array([1.0, 1.0]), np.array([s - 1.0, s - 1.0])


def _clear_of_ends(x: float, y: float, reach: float, s: float) -> bool:
    a, b = _ends(s)
    lim = reach + BODY_M + KEEP_CLEAR_M
    return math.hypot(x - a[0], y - a[1]) > lim and math.hypot(x - b[0], y - b[1]) > lim


def circles_of(w: World) -> list[list[float]]:
    rng = np.random.default_rng(w.seed)
    out: list[list[float]] = []
    while len(out) < w.n:
        x, y = rng.uniform(0, w.size_m, 2)
        r = rng.uniform(0.3, 1.0)
        if _clear_of_ends(x, y, r, w.size_m):
            out.append([round(float(x), 4), round(float(y), 4), round(float(r), 4)])
    return out


def polygons_of(w: World) -> list[list[list[float]]]:
    rng = np.random.default_rng(w.seed)
    out = []
    while len(out) < w.n:
        x, y = rng.uniform(0, w.size_m, 2)
        r = rng.uniform(0.3, 1.2)
        if not _clear_of_ends(x, y, r, w.size_m):
            continue
        k = int(rng.integers(3, 7))
        ang = np.sort(rng.uniform(0, 2 * math.pi, k))
        if np.max(np.diff(np.r_[ang, ang[0] + 2 * math.pi])) > 0.9 * math.pi:
            continue  # too thin
        pts = [[round(float(x + r * math.cos(a)), 4), round(float(y + r * math.sin(a)), 4)]
               for a in ang]  # fmt: skip
        out.append(pts)
    return out


def occupancy_of(w: World) -> np.ndarray:
    """``(H, W)`` booleans (row 0 at the top) at 5 cm per pixel."""
    rng = np.random.default_rng(w.seed)
    mpp = 0.05
    px = round(w.size_m / mpp)
    yy, xx = np.mgrid[0:px, 0:px]
    cx = (xx + 0.5) * mpp
    cy = (px - 1 - yy + 0.5) * mpp
    occ = np.zeros((px, px), dtype=bool)
    placed = 0
    while placed < w.n:  # discs
        x, y = rng.uniform(0, w.size_m, 2)
        r = rng.uniform(0.3, 1.0)
        if _clear_of_ends(x, y, r, w.size_m):
            occ |= (cx - x) ** 2 + (cy - y) ** 2 <= r * r
            placed += 1
    n_walls = max(1, w.n // 8)
    placed = 0
    while placed < n_walls:  # straight walls, 3 to 12 m long, 0.2 m thick
        x, y = rng.uniform(0, w.size_m, 2)
        ang = rng.uniform(0, math.pi)
        length = rng.uniform(3.0, 12.0)
        dx, dy = math.cos(ang), math.sin(ang)
        u = np.clip((cx - x) * dx + (cy - y) * dy, 0.0, length)
        d2 = (cx - x - u * dx) ** 2 + (cy - y - u * dy) ** 2
        wall = d2 <= 0.1**2
        a, b = _ends(w.size_m)
        ok = True
        for e in (a, b):
            ue = np.clip((e[0] - x) * dx + (e[1] - y) * dy, 0.0, length)
            if math.hypot(e[0] - x - ue * dx, e[1] - y - ue * dy) < BODY_M + KEEP_CLEAR_M + 0.1:
                ok = False
        if ok:
            occ |= wall
            placed += 1
    return occ


def maze_of(w: World) -> np.ndarray:
    """``(H, W)`` booleans at 5 cm per pixel: ``sqrt(n)`` x ``sqrt(n)`` rooms whose walls
    (0.2 m thick) have a 2 m door where a random spanning tree (depth-first) joins two rooms."""
    rng = np.random.default_rng(w.seed)
    mpp = 0.05
    px = round(w.size_m / mpp)
    k = max(2, round(math.sqrt(w.n)))
    room = px // k
    occ = np.zeros((px, px), dtype=bool)
    t = max(1, round(0.1 / mpp))
    door = round(1.0 / mpp)
    seen = {(0, 0)}
    stack = [(0, 0)]
    open_walls = set()
    while stack:
        i, j = stack[-1]
        nxt = [(i + a, j + b) for a, b in ((1, 0), (-1, 0), (0, 1), (0, -1))
               if 0 <= i + a < k and 0 <= j + b < k and (i + a, j + b) not in seen]  # fmt: skip
        if not nxt:
            stack.pop()
            continue
        n = nxt[int(rng.integers(len(nxt)))]
        open_walls.add(frozenset(((i, j), n)))
        seen.add(n)
        stack.append(n)
    for i in range(k):  # column i, row j (row 0 at the bottom)
        for j in range(k):
            x0, y0 = i * room, j * room
            if i + 1 < k:  # wall between (i, j) and (i + 1, j), at x = x0 + room
                xs = slice(x0 + room - t, x0 + room + t)
                occ[px - (y0 + room) : px - y0, xs] = True
                if frozenset(((i, j), (i + 1, j))) in open_walls:
                    m = y0 + room // 2
                    occ[px - (m + door) : px - (m - door), xs] = False
            if j + 1 < k:
                ys = slice(px - (y0 + room + t), px - (y0 + room - t))
                occ[ys, x0 : x0 + room] = True
                if frozenset(((i, j), (i, j + 1))) in open_walls:
                    m = x0 + room // 2
                    occ[ys, m - door : m + door] = False
    return occ


def scenario_dict(w: World, folder: Path) -> dict:
    """The scenario of world ``w`` (an occupancy image is written into ``folder``)."""
    s = float(w.size_m)
    a, b = _ends(s)
    world: dict = {"bounds": [0.0, s, 0.0, s], "body_radius_m": BODY_M}
    if w.kind in ("circles", "fixed"):
        world["circles"] = circles_of(w)
    elif w.kind == "polygons":
        world["polygons"] = polygons_of(w)
    else:
        from PIL import Image

        occ = occupancy_of(w) if w.kind == "occupancy" else maze_of(w)
        path = folder / f"{w.kind}_{int(s)}m.png"
        Image.fromarray(np.where(occ, 0, 255).astype(np.uint8)).save(path)
        world["occupancy"] = {"image": path.name, "metres_per_pixel": 0.05}
    return {
        "name": w.name.replace(" ", "_").replace(",", "").replace("(", "").replace(")", ""),
        "world": world,
        "robot": {"model": "xrl", "straight": "limit", "check_spacing_m": 0.15},
        "start": [float(a[0]), float(a[1]), 0.0],
        "goal": {"center": [float(b[0]), float(b[1])], "radius": GOAL_R_M},
        "cost": "energy",
        "samples": {
            "frequencies_hz": [0.5, 0.8, 1.1],
            "turn_gains": [0.0, 0.04, 0.2, 0.6],
            "straight": True,
            "step_length_m": 1.0,
        },
        "planner": {"resolution": [0.5, 0.5, "pi/16"], "max_expansions": 3_000_000},
    }


def write_scenario(w: World, folder: Path) -> Path:
    import yaml

    path = folder / f"{w.kind}_{int(w.size_m)}_{w.n}.yaml"
    if not path.exists():
        path.write_text(yaml.safe_dump(scenario_dict(w, folder), sort_keys=False))
    return path


def _peak_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def worker(path: str, backend: str, heuristic: str, bound: bool) -> None:
    """Plan one scenario file and print JSON lines: the plan, then the bound."""
    import dataclasses

    import scipy.sparse.csgraph  # noqa: F401  (imports are not the bound's time)

    import locopower.planning.tradeoff.visibility  # noqa: F401  (nor its modules')
    from locopower.planning import plan
    from locopower.planning.scenarios import bounds
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import build_problem, outcome_of, planner_config

    scen = load_scenario(path)
    if heuristic != "default":
        scen = dataclasses.replace(
            scen, planner=dataclasses.replace(scen.planner, heuristic=heuristic)
        )
    t = time.perf_counter()
    problem = build_problem(scen)
    build_s = time.perf_counter() - t
    cfg = dataclasses.replace(planner_config(scen), backend=backend)
    if backend == "compiled":  # the kernel's load or compile is not the search's time
        small = dataclasses.replace(cfg, max_expansions=1)
        plan(problem, small)
    t = time.perf_counter()
    res = plan(problem, cfg)
    wall = time.perf_counter() - t
    outcome = outcome_of(scen, res)
    row = {
        "backend_ran": res.backend,
        "status": res.status.value,
        "expansions": int(res.expansions),
        "plan_time_s": float(res.plan_time_s),
        "plan_wall_s": wall,
        "energy_j": outcome.energy_j,
        "peak_mb_plan": _peak_mb(),
        "problem_s": build_s,
    }
    print(json.dumps(row), flush=True)
    if bound:
        t = time.perf_counter()
        if hasattr(bounds, "bound_work"):  # the plan's own budget (in work)
            work = bounds.bound_work(outcome.result.expansions)
            doc = bounds.lower_bound(scen, "energy", outcome, work_budget=work)
        elif hasattr(bounds, "bound_budget_s"):  # (older code: a time budget)
            doc = bounds.lower_bound(scen, "energy", outcome, bounds.bound_budget_s(outcome))
        else:
            doc = bounds.lower_bound(scen, "energy", outcome)
        row = {
            "bound_s": time.perf_counter() - t,
            "bound_j": doc["bound"],
            "bound_method": doc["method"],
            "peak_mb": _peak_mb(),
        }
        print(json.dumps(row), flush=True)


def _run_worker(path: Path, backend: str, heuristic: str, budget_s: float) -> dict:
    cmd = [sys.executable, __file__, "--worker", str(path), backend, heuristic]
    out: dict = {}
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=budget_s)
        text, err = p.stdout, p.stderr
    except subprocess.TimeoutExpired as exc:
        text = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = ""
        out["timed_out"] = True
    for line in text.splitlines():
        if line.startswith("{"):
            out.update(json.loads(line))
    if not out.get("timed_out") and "bound_s" not in out:
        out["error"] = (err.strip().splitlines() or ["?"])[-1]
    return out


def _run_process(path: Path, budget_s: float) -> dict:
    """Wall time and peak memory of one ``locopower plan FILE --json`` process."""
    exe = Path(sys.executable).with_name("locopower")
    cmd = [str(exe), "plan", str(path), "--json"]
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = t + budget_s
    while True:
        pid, status, usage = os.wait4(p.pid, os.WNOHANG)
        if pid:
            p.returncode = os.waitstatus_to_exitcode(status)
            return {
                "proc_s": time.perf_counter() - t,
                "proc_mb": usage.ru_maxrss / 1024.0,
                "proc_rc": p.returncode,
            }
        if time.perf_counter() > deadline:
            p.kill()
            os.wait4(p.pid, 0)
            return {"proc_s": None, "proc_timed_out": True}
        time.sleep(0.05)


def _fmt(v, spec, none="-"):
    return none if v is None else format(v, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--max-size", type=float, default=160.0, help="largest world side [m]")
    ap.add_argument("--kinds", default="circles,polygons,occupancy,maze")
    ap.add_argument("--backends", default="compiled,python")
    ap.add_argument(
        "--heuristics", default="default", help="planner.heuristic values ('default': the file's)"
    )
    ap.add_argument("--budget-s", type=float, default=300.0, help="per worker [s]")
    ap.add_argument(
        "--process-max-size", type=float, default=40.0, help="`plan --json` up to this side [m]"
    )
    ap.add_argument("--folder", default=None, help="where the scenario files go (default: tmp)")
    ap.add_argument("--json", dest="json_out", default=None, help="write the rows to this file")
    ap.add_argument(
        "--repeat", type=int, default=1,
        help="workers per row; the row shows the one with the least search time (a loaded "
        "machine's noise is one-sided)",
    )  # fmt: skip
    ap.add_argument("--worker", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker[0], args.worker[1], args.worker[2], True)
        return 0
    kinds = args.kinds.split(",")
    worlds = [w for w in WORLDS if w.kind in kinds and w.size_m <= args.max_size]
    folder = Path(args.folder or tempfile.mkdtemp(prefix="locopower-scale-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        load = os.getloadavg()
    except OSError:
        load = (math.nan,) * 3
    print(f"# scale benchmark, load {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}, "
          f"budget {args.budget_s:g} s per worker, files in {folder}")  # fmt: skip
    head = (f"{'world':<28} {'backend':<9} {'heur':<8} {'status':<16} {'exp':>8} "
            f"{'search s':>9} {'us/exp':>7} {'bound s':>8} {'bnd/srch':>8} {'peak MB':>8} "
            f"{'energy J':>9} {'bound J':>9} {'prob s':>7} {'proc s':>7} "
            f"{'proc MB':>7}")  # fmt: skip
    print(head)
    rows = []
    for w in worlds:
        path = write_scenario(w, folder)
        proc: dict = {}
        if w.size_m <= args.process_max_size:
            proc = _run_process(path, args.budget_s)
        for backend in args.backends.split(","):
            for heur in args.heuristics.split(","):
                runs = [_run_worker(path, backend, heur, args.budget_s)
                        for _ in range(max(1, args.repeat))]  # fmt: skip
                r = min(runs, key=lambda x: x.get("plan_time_s", math.inf))
                r.update(world=w.name, backend=backend, heuristic=heur, **proc)
                rows.append(r)
                exp = r.get("expansions")
                srch = r.get("plan_time_s")
                us = None if not exp else 1e6 * srch / exp
                bnd = r.get("bound_s")
                frac = None if bnd is None or not srch else bnd / srch
                bud = ">budget" if r.get("timed_out") else "-"
                status = r.get("status", r.get("error", bud))[:16]
                print(f"{w.name:<28} {r.get('backend_ran', backend):<9} {heur:<8} "
                      f"{status:<16} {_fmt(exp, '8d', bud):>8} {_fmt(srch, '9.3f', bud):>9} "
                      f"{_fmt(us, '7.1f', bud):>7} {_fmt(bnd, '8.3f', bud):>8} "
                      f"{_fmt(frac, '8.3f', bud):>8} "
                      f"{_fmt(r.get('peak_mb', r.get('peak_mb_plan')), '8.0f', bud):>8} "
                      f"{_fmt(r.get('energy_j'), '9.1f', bud):>9} "
                      f"{_fmt(r.get('bound_j'), '9.1f', bud):>9} "
                      f"{_fmt(r.get('problem_s'), '7.2f', bud):>7} "
                      f"{_fmt(proc.get('proc_s'), '7.1f', bud if proc else '-'):>7} "
                      f"{_fmt(proc.get('proc_mb'), '7.0f', '-'):>7}", flush=True)  # fmt: skip
    if args.json_out:
        Path(args.json_out).write_text(json.dumps({"load": load, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
