"""Roller-Walker study 1: straight, steady propulsion from rest (velocity-time trace)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "skating_trace"
TITLE = "Roller-Walker: skating from rest (study 1)"
CODE = ("locopower.sim",)
RECREATES = (
    "[2] Fig. 4: skating velocity from rest (the paper compares it with one hardware run, "
    "8.4 % apart at steady state)"
)

_DURATION_S = {"fast": 8.0, "default": 60.0, "full": 90.0}


def params(settings: ReportSettings) -> dict[str, Any]:
    from locopower.sim.api import SKATING_DEFAULTS

    return {**SKATING_DEFAULTS, "duration_s": _DURATION_S[settings.mode], "start": "rest"}


def run(w: SectionWriter, settings: ReportSettings) -> None:
    import matplotlib.pyplot as plt

    from locopower.sim.api import SKATING_DEFAULTS, run_skating_point
    from locopower.sim.skating import simulate_skating

    p = SKATING_DEFAULTS
    duration = _DURATION_S[settings.mode]
    res = simulate_skating(
        p["d0_m"], p["theta0_rad"], p["omega_radps"], p["phi_rad"],
        duration_s=duration, warm_start=False, params=settings.sim_params,
        robot=settings.robot,
    )  # fmt: skip
    fig, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
    res.plot(ax=ax)
    w.figure(
        fig,
        "velocity_from_rest",
        f"Forward body velocity from rest at d0 = {p['d0_m']} m, theta0 = {p['theta0_rad']} rad, "
        f"omega = {p['omega_radps']:.4g} rad/s, phi = {p['phi_rad']:.4g} rad ({duration:g} s).",
        res.to_dataframe(),
    )
    warm = run_skating_point(
        p, seed=settings.seed, params=settings.sim_params, robot=settings.robot
    )
    rest = res.metrics
    keys = ("speed_mps", "power_wh_w", "power_j_w", "power_e_w", "eps_wh", "eps_j", "eps_e",
            "steady_state", "quasi_static_speed_mps", "window_start_s", "duration_s",
            "sim_time_s", "wall_time_s", "real_time_factor")  # fmt: skip
    names = {"quasi_static_speed_mps": "no-slip speed d0 omega / theta0 [m/s]",
             "window_start_s": "averaging starts at [s]",
             "real_time_factor": "simulated s per wall-clock s"}  # fmt: skip
    table = pd.DataFrame(
        {
            "quantity": [names.get(k, k) for k in keys],
            f"from rest ({duration:g} s)": [rest.get(k) for k in keys],
            "warm start (used by the maps)": [warm.get(k) for k in keys],
        }
    )
    w.table(table, "steady_metrics", "Speed, powers and specific resistances")
    w.headline(
        f"steady speed {warm['speed_mps']:.3f} m/s (warm start); "
        f"{rest['speed_mps']:.3f} m/s after {duration:g} s from rest"
    )
    t95, x95 = settling(res.to_dataframe(), warm["speed_mps"], 2 * math.pi / p["omega_radps"])
    reached = (
        f"the period-averaged speed first reaches 95 % of the steady speed after {t95:.3g} s "
        f"and {x95:.3g} m of travel"
        if math.isfinite(t95)
        else f"the period-averaged speed does not reach 95 % of the steady speed in {duration:g} s"
    )
    w.text(
        f"The simulated robot accelerates from rest to a steady skating speed: {reached}. The "
        "paper reports that its hardware needed about 50 m of travel to reach steady straight "
        "propulsion from rest; that is a distance on the real floor at the gaits of its "
        "experiments, this is the simulation at the gait above, so the two are not the same "
        "measurement and are not expected to match. Either way a run must not be averaged "
        "before it settles: the parameter maps start each run near its steady state (warm "
        "start), average only after a settling time and check that steady state was reached. "
        f"Warm-started steady speed here: {warm['speed_mps']:.3f} m/s; quasi-static no-slip "
        f"estimate d0 omega / theta0 = {p['d0_m'] * p['omega_radps'] / p['theta0_rad']:.3f} m/s."
    )


def settling(trace: pd.DataFrame, steady_mps: float, period_s: float) -> tuple[float, float]:
    """Time [s] and distance [m] at which the speed averaged over one gait period first reaches
    95 % of ``steady_mps`` (NaN, NaN if it never does)."""
    t = trace["t_s"].to_numpy(float)
    dt = float(t[1] - t[0]) if len(t) > 1 else period_s
    n = max(round(period_s / dt), 1)
    mean = trace["vx_mps"].rolling(n).mean().to_numpy()
    hit = np.flatnonzero(mean >= 0.95 * steady_mps)
    if not hit.size:
        return float("nan"), float("nan")
    k = int(hit[0])
    return float(t[k]), float(trace["x_m"].iloc[k])
