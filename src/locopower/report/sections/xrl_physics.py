"""XRL hexapod: the skid-steer physics model beside the empirical one (issue 23)."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "xrl_physics"
TITLE = "XRL hexapod: a physics-based (skid-steer) turning model beside the empirical one"
CODE = ("locopower.xrl",)
BESIDE = True  # no simulation, single-threaded: runs beside the simulation studies
RECREATES = (
    "no figure of the papers: the analytical turning model that [1] closes by asking for "
    "(torque and power versus turn radius following the trends of skid-steered wheeled vehicles)"
)

#: The extrapolation tests of the section: (label, fit keyword arguments).
TESTS: tuple[tuple[str, dict[str, float]], ...] = (
    ("held-out 20 % (stratified)", {}),
    ("extrapolation: radius < 2 m held out", {"holdout_radius_below_m": 2.0}),
    ("extrapolation: speed > 0.14 m/s held out", {"holdout_speed_above_mps": 0.14}),
)


def params(settings: ReportSettings) -> dict[str, Any]:
    return {
        "seed": settings.seed,
        "fast": settings.mode == "fast",
        "logs": "shipped synthetic summary + physics-truth summary",
    }


def run(w: SectionWriter, settings: ReportSettings) -> None:
    from locopower.xrl.fitting import fit_xrl_models
    from locopower.xrl.logs import load_summary
    from locopower.xrl.model import XrlModel
    from locopower.xrl.plots import save_model_figures
    from locopower.xrl.synthetic import physics_truth, shipped_logs, synthetic_summary

    logs = shipped_logs()
    data = {
        "shipped logs (empirical truth)": (
            load_summary(logs["summary"]),
            XrlModel.load(logs["truth"]),
        ),
        "physics-truth logs": (
            synthetic_summary(physics_truth(), seed=settings.seed),
            physics_truth().model(),
        ),
    }
    w.text(
        "The XRL paper closes by noting that the hexapod turns like a skid-steered vehicle. "
        "The physics model applies the steady-state mechanics of a skid-steered wheeled vehicle "
        "(Yu, Chuy, Collins and Hollis, IEEE T-RO 2010; and their chapter on power modelling, "
        "2011) to the feet of a tripod gait: each side's feet slide about the side's "
        "instantaneous centre of rotation, with the shear-stress law mu p (1 - exp(-j/K)) over "
        "each foot's slip during its stance; force and yaw-moment balance fix the two centres; "
        "each leg pays a stride resistance mu_r N. Per side P = |F u| + c tau^2, linear in "
        "speed as the empirical model, defined for straight motion (the resistance term only) "
        "and every radius down to a pivot turn. Mass 8 kg and leg geometry (l = 0.22 m, "
        "w = 0.20 m) are nominal XRL values, not measured ones."
    )
    rows, params_rows = [], []
    fitted = {}
    for source, (table, truth) in data.items():
        tests = TESTS[:2] if settings.mode == "fast" else TESTS  # fast: one extrapolation test
        for label, kw in tests:
            report = fit_xrl_models(
                table, seed=settings.seed, power_model="both", truth=truth, **kw
            )
            for row in report.held_out_table():
                rows.append(
                    {
                        "logs": source,
                        "test": label,
                        "n_held_out": report.split["n_test"],
                        "power_model": row["power_model"],
                        "inner_pct": row["inner"],
                        "outer_pct": row["outer"],
                        "total_pct": row["total"],
                        "vs_truth_total_mean_pct": report.truth_comparison[row["power_model"]][
                            "total_mean_pct"
                        ],
                    }
                )
            if not kw:
                fitted[source] = report
                true_params = truth.power.params.__dict__ if truth.is_physics else {}
                for name, value in report.physics.estimates.items():
                    from locopower.xrl.skid_steer import PARAMETER_INFO

                    params_rows.append(
                        {
                            "logs": source,
                            "parameter": f"{PARAMETER_INFO[name][0]} ({name})",
                            "meaning": PARAMETER_INFO[name][1],
                            "fitted": value,
                            "stderr": report.physics.stderr.get(name),
                            "truth": true_params.get(name, truth.power.lever_m
                                                     if truth.is_physics and name == "leg_radius_m"
                                                     else None),
                        }
                    )  # fmt: skip
    errors = pd.DataFrame(rows)
    w.table(
        errors,
        "model_comparison",
        "Average relative error [%] of side and total power on the held-out trials, both model "
        "families fitted on the same trials; last column: mean gap of the fit's total power "
        "from the truth's over the data's range",
    )
    w.table(pd.DataFrame(params_rows), "physics_parameters", "Physics parameters (+- 1 SE)")
    pick = errors[errors["test"].str.startswith("extrapolation: radius")]
    shipped = pick[pick["logs"].str.startswith("shipped")].set_index("power_model")["total_pct"]
    phys = pick[pick["logs"].str.startswith("physics")].set_index("power_model")["total_pct"]
    w.text(
        "Which model wins where: on the shipped logs (drawn from the empirical model) the "
        f"empirical fit predicts tight turns it never saw to {shipped['empirical']:.1f} % and "
        f"the physics model to {shipped['physics']:.1f} %: the physics of sliding feet with "
        "this geometry makes turning much cheaper than the logged (published) model says, and "
        "it cannot produce the negative power intercepts; the XRL's turning cost is then more "
        "than skid friction (the gait change with turn gain costs power too). On logs drawn "
        f"from the physics model the physics fit extrapolates to {phys['physics']:.1f} % and "
        f"the empirical one to {phys['empirical']:.1f} %. "
        + " ".join(fitted["shipped logs (empirical truth)"].physics.notes)
    )
    w.headline(
        f"tight turns held out (radius < 2 m), total power error: empirical "
        f"{shipped['empirical']:.1f} % vs physics {shipped['physics']:.1f} % (shipped logs); "
        f"{phys['empirical']:.1f} % vs {phys['physics']:.1f} % (physics-truth logs)"
    )
    model = fitted["shipped logs (empirical truth)"].physics_model
    for png in save_model_figures(model, w.dir / "physics_shipped"):
        if png.stem in ("power_surface", "power_vs_speed", "energy_per_metre"):
            w.existing(png, f"Physics model fitted from the shipped logs: {png.stem}.")
