"""Speed of the Roller-Walker skating simulation (prints figures; not a timed test).

Reports, best of ``--repeats`` runs (the CPU may be shared: the best run is the least disturbed;
the load average is printed beside the figures):

* the ``mj_step`` bound: MuJoCo's own stepping of the skating robot on one core (no control,
  no contact law, ``mj_step(m, d, n)`` in C), for the rigid and the explicit-law tyre models;
* real-time factor of a whole ``simulate_skating`` run (sim time / wall time, warm-start probes
  included) for each lateral contact law, per wall second and per CPU second of this process
  (the per-core figure when other processes share the cores);
* the projected wall time of study 2's (d0, theta0) map (6 x 15 points) on 2 cores.

Run: ``python benchmarks/sim.py [--repeats 3] [--duration-s 20]``.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import mujoco

from locopower.sim.api import default_duration_s
from locopower.sim.model import RollerWalkerConfig
from locopower.sim.params import LATERAL_LAWS, SimParams
from locopower.sim.runner import Runner
from locopower.sim.skating import joint_targets, simulate_skating
from locopower.sim.trajectory import SkatingTrajectory


def step_bound_rtf(law: str, duration_s: float) -> float:
    """Real-time factor of plain ``mj_step`` on the skating robot (state of a skating run)."""
    cfg = RollerWalkerConfig()
    traj = SkatingTrajectory(0.05, 0.15, math.pi, d_offset_m=cfg.d_offset_m)
    runner = Runner(
        lambda t: joint_targets(traj, cfg, t), traj.period_s, cfg, SimParams(lateral_law=law)
    )
    runner.run(0.7, 200)
    n = round(duration_s / runner.m.opt.timestep)
    t0 = time.perf_counter()
    mujoco.mj_step(runner.m, runner.d, n)
    return duration_s / (time.perf_counter() - t0)


def run_rtf(law: str, duration_s: float) -> tuple[float, float]:
    """(wall, CPU) real-time factor of one default skating run under ``law``."""
    c0, w0 = time.process_time(), time.perf_counter()
    r = simulate_skating(
        0.05, 0.15, math.pi, duration_s=duration_s, params=SimParams(lateral_law=law)
    )
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    return r.metrics["sim_time_s"] / wall, r.metrics["sim_time_s"] / cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration-s", type=float, default=20.0)
    args = ap.parse_args()
    print(f"CPU cores visible: {os.cpu_count()}, load average: {os.getloadavg()[0]:.2f}")
    simulate_skating(0.05, 0.15, math.pi, duration_s=3.4)  # compile the step loop once
    default_law = SimParams().lateral_law
    results = {}
    for law in LATERAL_LAWS:
        bound = max(step_bound_rtf(law, args.duration_s) for _ in range(args.repeats))
        runs = [run_rtf(law, args.duration_s) for _ in range(args.repeats)]
        wall, cpu = max(r[0] for r in runs), max(r[1] for r in runs)
        results[law] = wall
        print(
            f"[{law}] mj_step bound {bound:.1f}x; simulate_skating {wall:.1f}x real time per "
            f"wall second, {cpu:.1f}x per CPU second (best of {args.repeats})"
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    rtf = results[default_law]
    per_point = default_duration_s(math.pi) / rtf
    print(
        f"study 2 map under {default_law} (90 points x {default_duration_s(math.pi):.0f} s "
        f"simulated, probes on top) at {rtf:.1f}x: {per_point:.2f} s per point, "
        f"{90 * per_point / 2 / 60:.1f} min on 2 cores"
    )


if __name__ == "__main__":
    main()
