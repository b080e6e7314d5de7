"""Roller-Walker calibration: the built-in simulation parameters fitted to the hardware run."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "calibration"
TITLE = "Roller-Walker: calibration to the hardware measurement"
CODE = ("locopower.sim", "locopower.studies")


def params(settings: ReportSettings) -> dict[str, Any]:
    from locopower.sim.params import SimParams, calibrated_provenance

    return {"defaults": SimParams().to_dict(), "fit": calibrated_provenance().get("fit", {})}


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
                "speed_measured_mps": float(m["speed_mps"]),
                "speed_simulated_mps": mt["speed_mps"],
                "power_net_measured_w": float(m["power_total_w"] - m["power_basal_w"]),
                "power_e_simulated_w": mt["power_e_w"],
                "eps_wh": mt["eps_wh"],
                "eps_wh_identity": mt["eps_wh_identity"],
                "speed_over_v_qs": mt["speed_over_v_qs"],
            }
        )
    runs = pd.DataFrame(rows)
    w.table(runs, "calibration_runs", "Measured versus simulated at the calibrated defaults")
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
    fig, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
    x = range(len(runs))
    ax.bar([i - 0.2 for i in x], runs["speed_simulated_mps"] / runs["speed_measured_mps"], 0.4,
           label="speed")  # fmt: skip
    ax.bar([i + 0.2 for i in x], runs["power_e_simulated_w"] / runs["power_net_measured_w"], 0.4,
           label="net electrical power")  # fmt: skip
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(list(x), [f"run {i}" for i in x])
    ax.set_ylabel("simulated / measured")
    ax.legend(fontsize=8)
    w.figure(fig, "calibration", "Simulated over measured at the calibrated defaults.", runs)
    p = SimParams()
    w.text(
        f"Defaults: lateral law {p.lateral_law}, cornering stiffness "
        f"{p.cornering_stiffness_per_rad:.3g} /rad, rotor inertia {p.rotor_inertia_kgm2:.3g} "
        f"kg m^2, gear model {p.gear_model} (eta_f {p.eta_forward:g}), step "
        f"{1000 * p.timestep_s:g} ms {p.integrator}; fitted with `locopower calibrate "
        f"--shipped` to the hardware run of the seed paper (basal power subtracted)."
    )
    for note in fit.get("notes", []):
        w.text(note)
    r0 = runs.iloc[0]
    w.headline(
        f"c_a {p.cornering_stiffness_per_rad:.3g} /rad, J_rotor {p.rotor_inertia_kgm2:.3g} "
        f"kg m^2: speed {r0['speed_simulated_mps']:.3g} vs {r0['speed_measured_mps']:.3g} m/s, "
        f"net power {r0['power_e_simulated_w']:.0f} vs {r0['power_net_measured_w']:.0f} W"
    )
