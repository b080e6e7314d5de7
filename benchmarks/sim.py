"""Speed of the Roller-Walker skating simulation (prints figures; not a timed test).

Reports, best of ``--repeats`` runs (the CPU may be shared: the best run is the least disturbed):
* the ``mj_step`` bound: steps/s while skating with negligible Python work (one core);
* real-time factor of a whole ``simulate_skating`` run (sim time / wall time) for several
  ``substeps`` (control and rolling-resistance update interval) and both friction cones;
* the same per CPU second of this process (robust to other processes sharing the cores);
* the projected wall time of study 2's (d0, theta0) map (6 x 15 points, default duration).

Run: ``python benchmarks/sim.py [--repeats 5] [--duration-s 20]``.
"""

from __future__ import annotations

import argparse
import math
import os
import time

from locopower.sim.api import default_duration_s
from locopower.sim.model import RollerWalkerConfig
from locopower.sim.skating import simulate_skating


def step_bound_rtf(cfg: RollerWalkerConfig, duration_s: float) -> float:
    """Real-time factor with the Python work per update made negligible (100 steps per update):
    the cost of MuJoCo's own stepping of the skating robot on one core."""
    return simulate_skating(
        0.05, 0.15, math.pi, duration_s=duration_s, substeps=100, config=cfg
    ).metrics["real_time_factor"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--duration-s", type=float, default=20.0)
    args = ap.parse_args()
    print(f"CPU cores visible: {os.cpu_count()}, load average: {os.getloadavg()[0]:.2f}")
    for cone in ("elliptic", "pyramidal"):
        cfg = RollerWalkerConfig(contact_cone=cone)
        rtf = max(step_bound_rtf(cfg, args.duration_s) for _ in range(args.repeats))
        print(f"[{cone}] mj_step bound: {rtf / cfg.timestep_s:,.0f} steps/s = {rtf:.1f}x real time")
        for k in (1, 5, 10):
            best = max(
                simulate_skating(
                    0.05, 0.15, math.pi, duration_s=args.duration_s, substeps=k, config=cfg
                ).metrics["real_time_factor"]
                for _ in range(args.repeats)
            )
            print(f"[{cone}] simulate_skating substeps={k}: {best:.1f}x real time (best)")
    rtf = max(
        simulate_skating(0.05, 0.15, math.pi, duration_s=args.duration_s).metrics[
            "real_time_factor"
        ]
        for _ in range(args.repeats)
    )
    cpu_rtf = 0.0
    for _ in range(args.repeats):
        c0 = time.process_time()
        r = simulate_skating(0.05, 0.15, math.pi, duration_s=args.duration_s)
        cpu_rtf = max(cpu_rtf, r.metrics["sim_time_s"] / (time.process_time() - c0))
    print(
        f"default run: {rtf:.1f}x real time per wall second, {cpu_rtf:.1f}x per CPU second "
        "(the per-core figure when the CPU is shared)"
    )
    per_point = default_duration_s(math.pi) / rtf
    print(
        f"study 2 map (90 points x {default_duration_s(math.pi):.0f} s simulated) at {rtf:.1f}x: "
        f"{per_point:.2f} s per point, {90 * per_point / 2 / 60:.1f} min on 2 cores"
    )


if __name__ == "__main__":
    main()
