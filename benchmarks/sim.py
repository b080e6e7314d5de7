"""Speed of the Roller-Walker simulation against MuJoCo's own bound (prints figures; not a test).

Every figure is per core: simulated seconds per CPU second of this process
(``time.process_time``), so other processes sharing the cores inflate it less than wall time;
the load average is printed beside the figures, wall-clock factors beside the CPU ones. Best of
``--repeats`` runs, the variants alternating within each repeat so that all see the same load.

* per lateral law: one whole default ``simulate_skating`` run (d0 0.05 m, theta0 0.15 rad,
  omega pi, warm-start probes included), its real-time factor per CPU second, physics steps
  per CPU second, contacts, constraint rows and solver iterations per step (sampled over 1 s);
* ``mj_step`` bounds of the same model: MuJoCo's own stepping (``mj_step`` in C, a block of
  steps per servo-target update, no contact law) from a skating state, as it is, without
  contacts (``mjDSBL_CONTACT``: the body's weight on nothing) and without any constraint
  (``mjDSBL_CONSTRAINT``): the last is the floor of any model of this robot with these DOFs;
* ``ratio``: the run's factor over that floor (1 = the run costs what MuJoCo needs for the
  robot without constraints); the explicit laws' model has 18 DOFs (no wheel hinges, ankles
  levelled by kinematics), so their ratio to the floor of the 26-DOF model (the ``rigid``
  law's, wheel hinges and ankle joints included) is printed too;
* the same for one default crawl run (0.06 m/s, wheels welded as soles, stick friction);
* the projected time of study 2's (d0, theta0) map (6 x 15 points) on 2 cores from the mean
  simulated time per point of the default law (``--map-sim-s``, measured with
  ``locopower sweep --study map``).

Run: ``python benchmarks/sim.py [--repeats 3] [--duration-s 20] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import mujoco
import numpy as np

from locopower.sim.crawl import CrawlGait
from locopower.sim.crawl_sim import simulate_crawl
from locopower.sim.params import LATERAL_LAWS, SimParams
from locopower.sim.robot import builtin_robot
from locopower.sim.runner import Runner
from locopower.sim.skating import joint_targets, simulate_skating
from locopower.sim.trajectory import SkatingTrajectory

BOUNDS = {
    "as is": 0,
    "no contacts": int(mujoco.mjtDisableBit.mjDSBL_CONTACT),
    "no constraints": int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT),
}
CRAWL_SPEED_MPS = 0.06


def skating_runner(law: str) -> Runner:
    """A runner of the default gait under ``law``, 2 s into a skating run."""
    cfg = builtin_robot()
    traj = SkatingTrajectory(0.05, 0.15, math.pi, d_offset_m=cfg.d_offset_m)
    runner = Runner(
        lambda t: joint_targets(traj, cfg, t), traj.period_s, cfg, SimParams(lateral_law=law)
    )
    runner.run(0.7, 400)
    return runner


def crawl_runner() -> Runner:
    """A runner of the default crawl (0.06 m/s), one gait period into its run."""
    cfg = builtin_robot()
    gait = CrawlGait(CRAWL_SPEED_MPS)
    runner = Runner(
        lambda t: gait.joint_targets(t, cfg),
        gait.period_s,
        cfg,
        SimParams(),
        mu_t=0.0,
        lock_wheels=True,
    )
    h = 1e-4
    _, _, body = gait.plan(np.array([0.0, h]), cfg)
    runner.root_xy0 = body[0]
    runner.root_vxy0 = (body[1] - body[0]) / h - np.array([CRAWL_SPEED_MPS, 0.0])
    runner.run(CRAWL_SPEED_MPS, round(gait.period_s / runner.block_s))
    return runner


def step_bound_rtf(runner: Runner, disable: int, duration_s: float) -> float:
    """Real-time factor per CPU second of plain ``mj_step`` with extra disable flags, driven by
    the gait's servo-target slopes block by block (constant controls would let the posture
    drift off the gait, lift wheels and flatter the bound)."""
    m, d = runner.m, runner.d
    state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_INTEGRATION)
    flags = m.opt.disableflags
    m.opt.disableflags = flags | disable
    n = round(duration_s / runner.block_s)
    first = runner._blocks_done
    runner._extend_ctrl(first + n)
    ctrl = runner.ctrl[first : first + n]
    c0 = time.process_time()
    for k in range(n):
        d.ctrl[:] = ctrl[k]
        mujoco.mj_step(m, d, runner.substeps)
    cpu = time.process_time() - c0
    m.opt.disableflags = flags
    mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_INTEGRATION)
    return duration_s / cpu


def contact_stats(runner: Runner, n_blocks: int = 200) -> dict[str, float]:
    """Mean contacts, constraint rows and solver iterations per step over ``n_blocks``."""
    con, efc, it = [], [], []
    for _ in range(n_blocks):
        runner.resume(1)
        con.append(runner.d.ncon)
        efc.append(runner.d.nefc)
        it.append(runner.d.solver_niter[0])
    return {
        "contacts": float(np.mean(con)),
        "constraint_rows": float(np.mean(efc)),
        "solver_iterations": float(np.mean(it)),
        "nv": int(runner.m.nv),
    }


def run_rtf(case: str, duration_s: float) -> tuple[float, float, float, float]:
    """(wall, CPU) real-time factor, steps per CPU second and speed [m/s] of one default run
    (``case``: a lateral law, or ``"crawl"``)."""
    c0, w0 = time.process_time(), time.perf_counter()
    if case == "crawl":
        r = simulate_crawl(CRAWL_SPEED_MPS)
    else:
        r = simulate_skating(
            0.05, 0.15, math.pi, duration_s=duration_s, params=SimParams(lateral_law=case)
        )
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    sim = r.metrics["sim_time_s"]
    return sim / wall, sim / cpu, sim / r.metrics["timestep_s"] / cpu, r.metrics["speed_mps"]


def measure(repeats: int, duration_s: float) -> dict:
    """Every figure of the module docstring, best of ``repeats``, as a JSON-ready dict."""
    load0 = os.getloadavg()[0]
    simulate_skating(0.05, 0.15, math.pi, duration_s=3.4)  # compile the step loop once
    cases = (*LATERAL_LAWS, "crawl")
    runners = {law: skating_runner(law) for law in LATERAL_LAWS}
    runners["crawl"] = crawl_runner()
    bounds = {(c, b): 0.0 for c in cases for b in BOUNDS}
    runs = {c: (0.0, 0.0, 0.0, math.nan) for c in cases}
    for _ in range(repeats):
        for c in cases:
            for b, flag in BOUNDS.items():
                rtf = step_bound_rtf(runners[c], flag, min(duration_s, 5.0))
                bounds[c, b] = max(bounds[c, b], rtf)
            got = run_rtf(c, duration_s)
            best = tuple(max(a, b) for a, b in zip(runs[c][:3], got[:3], strict=True))
            runs[c] = (*best, got[3])
    out: dict = {
        "cpu_cores": os.cpu_count(),
        "load_average_before": load0,
        "mujoco": mujoco.__version__,
        "repeats": repeats,
        "cases": {},
    }
    floor_26 = bounds["rigid", "no constraints"]  # the 26-DOF model (hinges, ankle joints)
    for c in cases:
        wall, cpu, steps, speed = runs[c]
        floor = bounds[c, "no constraints"]
        out["cases"][c] = {
            "gait": "crawl" if c == "crawl" else "skating",
            "run_rtf_cpu": cpu,
            "run_rtf_wall": wall,
            "steps_per_cpu_s": steps,
            "speed_mps": speed,
            **contact_stats(runners[c]),
            "bound_rtf_cpu": {b: bounds[c, b] for b in BOUNDS},
            "ratio_to_no_constraint_bound": cpu / floor,
            "ratio_to_26_dof_floor": cpu / floor_26,
        }
    out["default_law"] = SimParams().lateral_law
    out["load_average_after"] = os.getloadavg()[0]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration-s", type=float, default=20.0)
    ap.add_argument(
        "--map-sim-s",
        type=float,
        default=16.5,
        help="mean simulated time per map point [s] (probes included); 16.5 s measured",
    )
    ap.add_argument("--json", action="store_true", help="print one JSON document only")
    args = ap.parse_args()
    res = measure(args.repeats, args.duration_s)
    rtf = res["cases"][res["default_law"]]["run_rtf_cpu"]
    per_point = args.map_sim_s / rtf
    res["map_projection"] = {
        "sim_s_per_point": args.map_sim_s,
        "cpu_s_per_point": per_point,
        "minutes_on_2_cores": 90 * per_point / 2 / 60,
    }
    if args.json:
        print(json.dumps(res, indent=1))
        return
    print(f"CPU cores visible: {res['cpu_cores']}, load average: {res['load_average_before']:.2f}")
    for c, r in res["cases"].items():
        print(
            f"[{c}] {r['gait']} run: {r['run_rtf_cpu']:.1f}x real time per CPU second "
            f"({r['run_rtf_wall']:.1f}x per wall second), {r['steps_per_cpu_s']:,.0f} steps per "
            f"CPU second, {r['speed_mps']:.4g} m/s; nv {r['nv']}, {r['contacts']:.1f} contacts, "
            f"{r['constraint_rows']:.1f} constraint rows, {r['solver_iterations']:.2f} solver "
            "iterations per step"
        )
        print(
            "    mj_step bound per CPU second: "
            + ", ".join(f"{b} {v:.1f}x" for b, v in r["bound_rtf_cpu"].items())
            + f"; ratio run / no-constraint bound {r['ratio_to_no_constraint_bound']:.2f}"
            + f" (of the 26-DOF model's: {r['ratio_to_26_dof_floor']:.2f})"
        )
    print(f"load average after: {res['load_average_after']:.2f} (best of {args.repeats})")
    mp = res["map_projection"]
    print(
        f"study 2 map under {res['default_law']} (90 points x {args.map_sim_s:.1f} s simulated) "
        f"at {rtf:.1f}x per core: {per_point:.2f} CPU s per point, "
        f"{mp['minutes_on_2_cores']:.2f} min on 2 cores"
    )


if __name__ == "__main__":
    main()
