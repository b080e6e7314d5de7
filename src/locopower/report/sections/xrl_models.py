"""XRL hexapod: the published model's figures and models fitted from the shipped synthetic logs."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "xrl_models"
TITLE = "XRL hexapod: kinematic, torque and power models"
CODE = ("locopower.xrl",)
BESIDE = True  # no simulation, single-threaded: runs beside the simulation studies
RECREATES = (
    "[1] Secs. 2-3 and Table 1: kinematic, torque and power models of the XRL and their "
    "held-out errors; the power surface"
)

_CAPTIONS = {
    "power_surface": "Power surface P_i + P_o over speed and turn radius.",
    "power_vs_speed": "Total power P_i + P_o versus speed, one line per turn radius (the "
    "side powers are in the CSV).",
    "energy_per_metre": "Energy per metre P/v versus turn radius: straight limit vs gentlest arc.",
    "kinematics": "Kinematic model: speed v(f) and turn radius rho(t_g).",
    "fit_kinematics": "Kinematic fit: logged speed and radius with the fitted curves.",
    "fit_power_coefficients": "Stage 2 of the power fit: slopes a(rho) and intercepts b(rho).",
    "fit_power_parity": "Predicted versus logged side power, fitting and held-out trials.",
    "fit_torque_vs_radius": "Torque model per side with logged torques and its valid range.",
    "torque_vs_radius": "Torque model per side with its valid radius range.",
    "buehler_clock": "Buehler clock: leg angles of both tripods over two cycles (thick: "
    "stance, the slow sweep through the ground; thin: the fast swing back).",
}


def params(settings: ReportSettings) -> dict[str, Any]:
    return {"seed": settings.seed, "logs": "shipped synthetic raw logs, R = 0.3 ohm"}


def run(w: SectionWriter, settings: ReportSettings) -> None:
    from locopower.xrl.fitting import fit_xrl_models
    from locopower.xrl.model import XrlModel, published_model
    from locopower.xrl.plots import save_model_figures
    from locopower.xrl.power_model import straight_motion_note
    from locopower.xrl.synthetic import shipped_logs

    published = published_model()
    w.text(
        "Published XRL model ([1] Secs. 2-3 and Table 1): v = 0.16 f, "
        "rho = 13.92 exp(-5.78 t_g) + 0.764, per-side P = a(rho) v + b(rho). Valid for "
        f"f in {published.kinematics.frequency_range_hz} Hz, t_g in "
        f"{published.kinematics.turn_gain_range}, radii "
        f"{published.power.radius_range_m[0]:.3f}-{published.power.radius_range_m[1]:.2f} m, plus "
        "straight motion as the rho -> inf limit."
    )
    note = straight_motion_note(published.power)
    if note:
        w.text(note)
    for png in save_model_figures(published, w.dir / "published"):
        w.existing(png, "Published model. " + _CAPTIONS.get(png.stem, png.stem))

    logs = shipped_logs()
    report = fit_xrl_models(
        trials=logs["trials"],
        samples=logs["samples"],
        resistance_ohm=0.3,
        seed=settings.seed,
        inner_torque_min_radius_m=2.14,
        name="XRL fitted from SYNTHETIC logs",
    )
    w.text(
        "Fitted from the shipped SYNTHETIC raw logs (49 trials on the experimental design of [1]: "
        "t_g in {0, 0.04, 0.1, 0.2, 0.4, 0.5, 0.6} x f in 0.5-1.1 Hz; per-leg torque, angular "
        "velocity and current; power per side = cycle mean of |tau w| + I^2 R over whole "
        f"cycles). Trials split 80/20 with seed {settings.seed}, stratified by turn gain. "
        "The logs were generated from the published model plus noise, so the fit can be "
        "compared with a known truth. " + " ".join(report.notes)
    )
    truth = XrlModel.load(logs["truth"])
    w.table(_coefficients_table(report, truth), "fit_coefficients", "Fitted vs true coefficients")
    w.table(
        _errors_table(report.validation_error_pct),
        "validation_errors",
        "Average relative prediction error on the held-out 20 % of trials",
    )
    err = report.validation_error_pct
    total = err.get("power", {}).get("total") if isinstance(err.get("power"), dict) else None
    if total is not None:
        w.headline(f"held-out error of the fitted total power: {total:.1f} % (synthetic logs)")
    for png in report.plot_all(w.dir / "fit"):
        w.existing(png, "Fit on synthetic logs. " + _CAPTIONS.get(png.stem, png.stem))
    # for the scorecard (X1, X4): the fit against Table 1 by predictions, and the paper's split
    path = w.dir / "fit_vs_published.csv"
    _fit_vs_published(report, published).to_csv(path, index=False)
    w.register_csv(path)
    by_speed = fit_xrl_models(
        trials=logs["trials"], samples=logs["samples"], resistance_ohm=0.3, seed=settings.seed,
        inner_torque_min_radius_m=2.14, split="held-out-speeds", name="held-out speeds",
    )  # fmt: skip
    path = w.dir / "validation_errors_held_out_speeds.csv"
    _errors_table(by_speed.validation_error_pct).to_csv(path, index=False)
    w.register_csv(path)


def _fit_vs_published(report: Any, published: Any) -> pd.DataFrame:
    """Side power of the fitted and the published model at every logged gait (long format)."""
    d = report.data
    v, rho = d["speed_mps"].to_numpy(float), d["turn_radius_m"].to_numpy(float)
    fitted = report.model.power.side_powers_w(v, rho, extrapolate=True, allow_negative=True)
    table1 = published.power.side_powers_w(v, rho, extrapolate=True, allow_negative=True)
    parts = []
    for k, side in enumerate(("inner", "outer")):
        parts.append(
            pd.DataFrame(
                {
                    "side": side,
                    "speed_mps": v,
                    "turn_radius_m": rho,
                    "power_fitted_w": fitted[k],
                    "power_published_w": table1[k],
                }
            )
        )
    return pd.concat(parts, ignore_index=True)


def _coefficients_table(report: Any, truth: Any) -> pd.DataFrame:
    rows = [
        {
            "quantity": "speed per Hz k_v [m]",
            "fitted": report.model.kinematics.speed_per_hz,
            "truth": truth.kinematics.speed_per_hz,
        }
    ]
    for c in "ABC":
        rows.append(
            {
                "quantity": f"radius {c}",
                "fitted": getattr(report.model.kinematics.radius, c),
                "truth": getattr(truth.kinematics.radius, c),
            }
        )
    for side in ("inner", "outer"):
        for coef in ("a", "b"):
            fitted = getattr(getattr(report.model.power, side), coef)
            true = getattr(getattr(truth.power, side), coef)
            for c in "ABC":
                rows.append(
                    {
                        "quantity": f"power {side} {coef}(rho) {c}",
                        "fitted": getattr(fitted, c),
                        "truth": getattr(true, c),
                    }
                )
    return pd.DataFrame(rows)


def _errors_table(errors: dict[str, Any]) -> pd.DataFrame:
    rows = []
    for model, sides in errors.items():
        if isinstance(sides, dict):
            for side, value in sides.items():
                rows.append({"model": model, "quantity": side, "validation_error_pct": value})
        else:
            rows.append({"model": model, "quantity": "", "validation_error_pct": sides})
    return pd.DataFrame(rows)
