"""Scorecard rows H1-H7: the Roller-Walker's hardware results, tested with the simulation
(sections skating_sweeps, calibration, crawl and chart)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.report.scorecard.published import ROLLER_WALKER_YEAR
from locopower.report.scorecard.rows import (
    AGREES,
    DIFFERS,
    Results,
    ScoreRow,
    fmt,
    increasing_share,
    max_over_min,
    pct,
    relative_row,
    row,
)
from locopower.report.scorecard.skating import (
    ABOUT_TOL,
    ABOUT_WHY,
    CONSTANT_SPREAD,
    CONSTANT_WHY,
    SIM_TOL,
    SIM_TOL_WHY,
)

G_MPS2 = STANDARD_GRAVITY_MPS2
#: A run propels when it reaches this share of the no-slip speed d0 omega / theta0.
PROPULSION_SHARE = 0.1
_SIM = "simulation at the hardware sweep's parameters (the claim is about the robot)"


def _trend_row(
    res: Results, sweep: str, axis: str, conditions: str
) -> tuple[pd.DataFrame, bool, float, float, str, str]:
    """Trends of a one-parameter sweep: (runs, speed and power grow, eps_e max/min, eps_e
    last/first, text, conditions)."""
    s = res.steady("skating_sweeps", sweep)
    if len(s) < 2:
        raise ValueError(f"the {sweep} sweep has fewer than two steady runs")
    v_up = increasing_share(s[axis], s["speed_mps"])
    p_up = increasing_share(s[axis], s["power_e_w"])
    s = s.sort_values(axis)
    eps_end = float(s["eps_e"].iloc[-1] / s["eps_e"].iloc[0])
    spread = max_over_min(s["eps_e"])
    grows = v_up == 1.0 and p_up == 1.0
    computed = (
        f"speed grows in {100 * v_up:.0f} %, electrical power in {100 * p_up:.0f} % of the steps; "
        f"eps_e max/min {fmt(spread)}, last/first {fmt(eps_end)}"
    )
    return s, grows, spread, eps_end, computed, conditions


def _i2r_reason(s: pd.DataFrame, axis: str, name: str) -> str:
    """Why eps_e changes along a sweep, when the data show it: the share of the electrical
    power lost as I^2 R (holding the legs, not propelling) at the two ends of the sweep."""
    if "i2r_share" not in s or s["i2r_share"].isna().any():
        return "Not explained yet."
    s = s.sort_values(axis)
    lo, hi = float(s["i2r_share"].iloc[0]), float(s["i2r_share"].iloc[-1])
    if lo <= hi:
        return "Not explained yet."
    return (
        f"The I^2 R share of the simulated electrical power falls from {100 * lo:.0f} % at the "
        f"smallest {name} to {100 * hi:.0f} % at the largest: the current that holds the legs "
        "up costs the same at any speed, so it weighs most where the robot is slowest. The "
        "paper's hardware numbers are net of the 82 W basal power only."
    )


def h1(res: Results) -> ScoreRow:
    s, grows, spread, _, computed, cond = _trend_row(
        res, "omega", "omega_radps", "skating_sweeps: omega sweep, d0 0.05 m, theta0 0.15 "
        f"rad; {_SIM}"
    )  # fmt: skip
    flat = spread <= CONSTANT_SPREAD
    return row(
        "H1",
        computed=computed,
        conditions=cond,
        deviation=f"eps_e spread {fmt(spread)} (1 = constant)",
        tolerance=f"speed and power grow at every step; eps_e max/min <= {CONSTANT_SPREAD:g}: "
        + CONSTANT_WHY,
        verdict=AGREES if grows and flat else DIFFERS,
        reason="" if flat else _i2r_reason(s, "omega_radps", "omega"),
        published_value=1.0,
        computed_value=spread,
        tolerance_value=CONSTANT_SPREAD,
    )


def h2(res: Results) -> ScoreRow:
    s, grows, _, eps_end, computed, cond = _trend_row(
        res, "d0", "d0_m", f"skating_sweeps: d0 sweep, theta0 0.15 rad, omega 3.14 rad/s; "
        f"{_SIM}"
    )  # fmt: skip
    lower = eps_end < 1.0
    slightly = eps_end >= 1.0 - ABOUT_TOL
    ok = grows and lower and slightly
    return row(
        "H2",
        computed=computed,
        conditions=cond,
        deviation=f"eps_e at the largest d0 {pct(100 * (eps_end - 1))} of the smallest",
        tolerance="speed and power grow at every step; eps_e lower at the largest d0 by less than "
        f"{100 * ABOUT_TOL:.0f} % ('slightly')",
        verdict=AGREES if ok else DIFFERS,
        reason="" if ok else _i2r_reason(s, "d0_m", "d0"),
        computed_value=eps_end,
        deviation_value=eps_end - 1.0,
        tolerance_value=ABOUT_TOL,
    )  # fmt: skip


def h3(res: Results) -> ScoreRow:
    runs = res.csv("skating_sweeps", "theta0_runs").sort_values("theta0_rad")
    ok = runs["status"] == "ok"
    share = runs.get("speed_over_v_qs", pd.Series(np.nan, index=runs.index)).astype(float)
    propels = ok & (share >= PROPULSION_SHARE)
    if not propels.any():
        raise ValueError("no run of the theta0 sweep propels")
    thetas = runs["theta0_rad"].to_numpy(float)
    step = float(np.diff(np.unique(thetas)).max()) if len(np.unique(thetas)) > 1 else np.inf
    first = float(runs.loc[propels, "theta0_rad"].min())
    steady = res.steady("skating_sweeps", "theta0")
    steady = steady[steady["theta0_rad"] >= first - 1e-9]
    best_eps = float(steady.loc[steady["eps_e"].idxmin(), "theta0_rad"])
    best_v = float(steady.loc[steady["speed_mps"].idxmax(), "theta0_rad"])
    checks = [abs(first - 0.13) <= step, abs(best_eps - 0.15) <= step, abs(best_v - 0.15) <= step]
    below = runs[runs["theta0_rad"] < first]
    why_below = ", ".join(
        f"{fmt(r['theta0_rad'])} rad: " + (
            f"{fmt(100 * r['speed_over_v_qs'])} % of the no-slip speed" if r["status"] == "ok"
            else str(r.get("error") or r["status"])[:80])
        for _, r in below.iterrows()
    )  # fmt: skip
    return row(
        "H3",
        computed=f"propels from theta0 = {fmt(first)} rad; minimum eps_e at {fmt(best_eps)} rad, "
        f"maximum speed at {fmt(best_v)} rad" + (f" (below: {why_below})" if why_below else ""),
        conditions=f"skating_sweeps: theta0 sweep, d0 0.08 m, omega 3.14 rad/s; {_SIM}; a run "
        f"propels when ok and faster than {100 * PROPULSION_SHARE:g} % of d0 omega / theta0",
        deviation=f"onset {first - 0.13:+.3g} rad, eps_e minimum {best_eps - 0.15:+.3g} rad, "
        f"speed maximum {best_v - 0.15:+.3g} rad",
        tolerance=f"one step of the sweep's theta0 grid ({fmt(step)} rad): finer is not resolved",
        verdict=AGREES if all(checks) else DIFFERS,
        reason=""
        if all(checks)
        else "In the simulation the small-theta0 limit is the wheels "
        "slipping sideways instead of the joints' current limits; the optimum sits where "
        "locopower's contact law puts it.",
        published_value=0.13,
        computed_value=first,
        deviation_value=first - 0.13,
        tolerance_value=step,
    )


def _h4_point(res: Results) -> tuple[float, float, float]:
    """(speed [m/s], net electrical power [W], eps_e) simulated at the best measured point."""
    c = res.csv("calibration", "calibration_runs").iloc[0]
    v, p = float(c["speed_simulated_mps"]), float(c["power_e_simulated_w"])
    return v, p, p / (float(c["mass_kg"]) * G_MPS2 * v)


def h4(res: Results) -> ScoreRow:
    v, p, eps = _h4_point(res)
    basal = float(res.csv("calibration", "calibration_runs").iloc[0]["power_basal_w"])
    return relative_row(
        "H4", eps, 0.44,
        computed=f"eps_e {fmt(eps)}, total power {fmt(p + basal)} W ({fmt(p)} W + {fmt(basal)} W "
        f"basal), {fmt(v)} m/s",
        conditions="calibration: simulated at d0 0.08 m, theta0 0.15 rad, omega 6.28 rad/s, phi "
        "pi/2 rad with the built-in parameters",
        tolerance_rel=0.084, tolerance_why="the paper's own simulation-vs-measurement error (R1)",
        caveat="Agreement by construction: the simulation's two free parameters were fitted to "
        "this run's speed and power.",
    )  # fmt: skip


def _crawl_eps(res: Results) -> pd.DataFrame:
    c = res.csv("crawl", "crawl")
    c = c[c["valid"].astype(bool) & (c["speed_mps"] > 0.04)]
    if c.empty:
        raise ValueError("no valid crawl run above 0.04 m/s")
    return c


def h5(res: Results) -> ScoreRow:
    c = _crawl_eps(res)
    mean = float(c["eps_e"].mean())
    spread = max_over_min(c["eps_e"])
    out = relative_row(
        "H5", mean, 3.53,
        computed=f"mean eps_e {fmt(mean)} over {len(c)} valid runs above 0.04 m/s (max/min "
        f"{fmt(spread)})",
        conditions="crawl: simulated crawl gait (duty 0.75, step 0.18 m x 0.05 m); valid runs "
        "only (no fall, stability margin within tolerance)",
        tolerance_rel=SIM_TOL, tolerance_why=SIM_TOL_WHY,
        reason_if_differs="Not explained yet: the crawl's electrical power comes mostly from "
        "holding the body up (I^2 R of the hip and knee motors, see the crawl section's "
        "per-joint table), which depends on locopower's chosen link geometry and motor data.",
    )  # fmt: skip
    return out


def h6(res: Results) -> ScoreRow:
    crawl = float(_crawl_eps(res)["eps_e"].mean())
    _, _, skate = _h4_point(res)
    ratio = crawl / skate
    return relative_row(
        "H6", ratio, 8.0,
        computed=f"x{fmt(ratio)} (crawl mean eps_e {fmt(crawl)} above 0.04 m/s over skating "
        f"{fmt(skate)} at the best measured gait)",
        conditions="crawl and calibration sections, both simulated; the paper's 8 is 3.53 / 0.44",
        tolerance_rel=ABOUT_TOL, tolerance_why=ABOUT_WHY,
        reason_if_differs="Follows from H5: the simulated crawl costs more than the measured one.",
    )  # fmt: skip


def h7(res: Results) -> ScoreRow:
    chart = res.csv("chart", "chart")
    _, _, eps = _h4_point(res)
    lit = chart[(chart["group"] == "literature") & chart["specific_resistance"].notna()]
    basis = lit["power_basis"].astype(str).str.lower()
    cmp = lit[
        ~basis.str.contains("mechanical|metabolic")
        & (lit["year"].fillna(9999) <= ROLLER_WALKER_YEAR)
    ]
    beaters = cmp[cmp["specific_resistance"] < eps]
    names = sorted(set(beaters["name"]))
    allowed = all("cornell powered" in n.lower() for n in names)
    return row(
        "H7",
        computed=f"{len(names)} of {cmp['name'].nunique()} robots on the chart (non-mechanical "
        f"basis, published by {ROLLER_WALKER_YEAR}) beat the simulated best gait's eps_e "
        f"{fmt(eps)}: {', '.join(names) or 'none'}",
        conditions="chart: the literature table shipped with locopower against the calibration "
        "section's simulated best measured gait (net of the basal power, as the paper's 0.44)",
        deviation=", ".join(n for n in names if "cornell powered" not in n.lower()) or "none",
        tolerance="a claim in words: only the paper's exceptions may beat it (PAW is not in the "
        "shipped table)",
        verdict=AGREES if allowed else DIFFERS,
        reason=""
        if allowed
        else "The shipped table has no 'rapid walker with springy legs' "
        "class, so every electrical or total row is compared; robots outside the paper's class "
        "(e.g. the Cornell Ranger, a passive-dynamics walker) count here.",
        computed_value=float(len(names)),
    )


ROWS = (h1, h2, h3, h4, h5, h6, h7)
