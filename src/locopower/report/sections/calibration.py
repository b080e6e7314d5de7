"""Roller-Walker calibration: the built-in simulation parameters fitted to the hardware run."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "calibration"
TITLE = "Roller-Walker: calibration to the hardware measurement"
CODE = ("locopower.sim", "locopower.studies")


RECREATES = (
    "[2] Sec. 5.2: the best measured run (d0 0.08 m, theta0 0.15 rad, omega 6.28 rad/s: 2.27 "
    "m/s, 452 W), to which the simulation's uncertain parameters are fitted"
)


def params(settings: ReportSettings) -> dict[str, Any]:
    import hashlib
    import json

    from locopower.sim.params import SimParams, calibrated_provenance

    fit = calibrated_provenance().get("fit", {})
    full = json.dumps({"defaults": SimParams().to_dict(), "fit": fit}, sort_keys=True, default=str)
    return {
        "fitted parameters": {k: float(f"{v:.4g}") for k, v in fit.get("fitted", {}).items()},
        "built-in parameters and fit record (sha256)": hashlib.sha256(full.encode()).hexdigest()[
            :12
        ],
    }


def run(w: SectionWriter, settings: ReportSettings) -> None:
    import matplotlib.pyplot as plt

    from locopower.sim.api import run_skating_point
    from locopower.sim.params import SimParams, calibrated_provenance
    from locopower.studies.calibration import (
        SKATING_COLUMNS,
        load_measurements,
        shipped_measurement,
    )

    prov = calibrated_provenance()
    fit = prov.get("fit", {})
    meas = load_measurements(shipped_measurement())
    rows = []
    for _, m in meas.iterrows():
        point = {k: float(m[k]) for k in SKATING_COLUMNS}
        # always the built-in defaults: this section shows what they were fitted to
        mt = run_skating_point(point, duration_s=prov.get("provenance", {}).get("duration_s"))
        rows.append(
            {
                **point,
                "mass_kg": float(m["mass_kg"]),
                "power_basal_w": float(m["power_basal_w"]),
                "speed_measured_mps": float(m["speed_mps"]),
                "speed_simulated_mps": mt["speed_mps"],
                "power_net_measured_w": float(m["power_total_w"] - m["power_basal_w"]),
                "power_e_simulated_w": mt["power_e_w"],
                "eps_wh": mt["eps_wh"],
                "eps_wh_rolling_only": mt["eps_wh_identity"],
                "speed_over_no_slip_speed": mt["speed_over_v_qs"],
            }
        )
    runs = pd.DataFrame(rows)
    w.table(
        runs,
        "calibration_runs",
        "Measured versus simulated at the calibrated defaults (eps_wh_rolling_only: mu_t x "
        "no-slip speed / speed, what eps_wh would be if the wheels only rolled, without "
        "sideways slip; speed_over_no_slip_speed: speed over d0 omega / theta0, 1 without "
        "slip)",
    )
    fitted = pd.DataFrame(
        [
            {
                "parameter": n,
                "value": v,
                "relative_std": fit.get("rel_std", {}).get(n),
                "identifiable": fit.get("identifiable", {}).get(n),
            }
            for n, v in fit.get("fitted", {}).items()
        ]
    )
    w.table(fitted, "calibration_fit", "Fitted parameters (relative standard deviation)")
    sig = prov.get("provenance", {})
    sv, sp = float(sig.get("speed_sigma_rel", 0.02)), float(sig.get("power_sigma_rel", 0.05))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    r0 = runs.iloc[0]
    labels = ["speed [m/s]", "net electrical power [100 W]"]
    meas = [r0["speed_measured_mps"], r0["power_net_measured_w"] / 100]
    sim = [r0["speed_simulated_mps"], r0["power_e_simulated_w"] / 100]
    err = [sv * meas[0], sp * meas[1]]
    ax.errorbar(
        [0, 1],
        meas,
        yerr=err,
        fmt="o",
        color="k",
        capsize=5,
        label=f"measured (assumed 1 sd: speed {100 * sv:g} %, power {100 * sp:g} %)",
    )
    ax.plot([0.15, 1.15], sim, "s", color="tab:blue", label="simulated (calibrated defaults)")
    ax.set_xticks([0, 1], labels)
    ax.set_xlim(-0.5, 1.6)
    ax.set_ylim(0, max(meas + sim) * 1.35)
    ax.set_title("Best measured run: measured vs simulated")
    ax.legend(fontsize=8, loc="upper left")
    start = prov.get("provenance", {}).get("start", {})
    names = list(fit.get("fitted", {}))
    vals = [fit["fitted"][n] for n in names]
    rel = [fit.get("rel_std", {}).get(n, float("nan")) for n in names]
    y = list(range(len(names)))
    st = [start.get(n) for n in names]
    scale = [s0 if isinstance(s0, int | float) and s0 else v
             for s0, v in zip(st, vals, strict=True)]  # fmt: skip
    ratio = [v / s0 for v, s0 in zip(vals, scale, strict=True)]
    bx.errorbar(ratio, y, xerr=[q * r for q, r in zip(ratio, rel, strict=True)], fmt="o",
                color="tab:blue", capsize=5, label="fitted +- 1 sd")  # fmt: skip
    for q, yy, v, r in zip(ratio, y, vals, rel, strict=True):
        bx.annotate(f"{v:.4g} +- {100 * r:.2g} %", (q, yy), xytext=(0, 8),
                    textcoords="offset points", ha="center", fontsize=8)  # fmt: skip
    bx.axvline(1.0, color="0.5", lw=0.8, ls=":", label="start value")
    bx.set_yticks(y, [n.replace("_", " ") for n in names])
    bx.set_ylim(-0.7, len(names) - 0.3)
    bx.set_xlabel("fitted value / start value")
    bx.set_title("Fitted parameters")
    bx.legend(fontsize=8, loc="lower right")
    fit_df = pd.DataFrame(
        {"parameter": names, "value": vals, "relative_std": rel, "start_value": st}
    )
    w.figure(fig, "calibration", "Left: the hardware run's speed and net electrical power, "
             "measured (with the assumed measurement uncertainty) and simulated at the "
             "calibrated defaults. Right: the fitted parameters with one standard deviation "
             "relative to their start values. Two measured numbers fix two parameters, so "
             "the agreement on the left holds by construction.",
             {"runs": runs, "parameters": fit_df})  # fmt: skip
    from locopower.sim.robot import builtin_robot

    p = SimParams().for_robot(builtin_robot())
    w.text(
        f"Defaults: lateral law {p.lateral_law}, cornering stiffness "
        f"{p.cornering_stiffness_per_rad:.3g} /rad, rotor inertia {p.rotor_inertia_kgm2:.3g} "
        f"kg m^2, gear model {p.gear_model} (eta_f {p.eta_forward:g}), step "
        f"{1000 * p.timestep_s:g} ms {p.integrator}; fitted with `locopower calibrate "
        f"--shipped` to the hardware run of [2] (basal power subtracted)."
    )
    for note in fit.get("notes", []):
        w.text(note)
    r0 = runs.iloc[0]
    w.headline(
        f"c_a {p.cornering_stiffness_per_rad:.3g} /rad, J_rotor {p.rotor_inertia_kgm2:.3g} "
        f"kg m^2: speed {r0['speed_simulated_mps']:.3g} vs {r0['speed_measured_mps']:.3g} m/s, "
        f"net power {r0['power_e_simulated_w']:.0f} vs {r0['power_net_measured_w']:.0f} W"
    )
