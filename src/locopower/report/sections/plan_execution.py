"""Scenario E executed: did the minimum-energy plan cost what it promised? A SYNTHETIC run by a
robot 10 % hungrier in turns than the model, the comparison, and the re-plan after --refit."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "plan_execution"
TITLE = "Scenario E executed: predicted versus measured energy of a plan (SYNTHETIC run)"
CODE = ("locopower.planning", "locopower.xrl")
BESIDE = True  # no simulation, single-threaded: runs beside the simulation studies
RECREATES = (
    "no figure of the papers: the step [1] names last, the experimental validation of the "
    "energy estimates obtained with SBMPO (here on a synthetic execution of scenario E)"
)

TURN_POWER_FACTOR = 1.1


def params(settings: ReportSettings) -> dict[str, Any]:
    return {"scenario": "E", "turn_power_factor": TURN_POWER_FACTOR, "seed": settings.seed}


def run(w: SectionWriter, settings: ReportSettings) -> None:
    import matplotlib.pyplot as plt

    from locopower.planning.execution import check_plan, read_run, schedule_of
    from locopower.planning.execution.refit import fit_correction, replan_rest
    from locopower.planning.execution.synthetic import ExecutingRobot, synthetic_execution
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import plan_scenario
    from locopower.xrl.fitting import fit_xrl_models
    from locopower.xrl.synthetic import synthetic_summary

    fit = fit_xrl_models(
        synthetic_summary(seed=settings.seed),
        seed=settings.seed,
        name="XRL fitted from SYNTHETIC summary logs",
    )
    model = fit.model
    held = model.validation_error_pct["power"]["total"]
    scen = load_scenario("E").with_robot(model)
    schedule = schedule_of(plan_scenario(scen), "E")
    robot = ExecutingRobot(turn_power_factor=TURN_POWER_FACTOR, seed=settings.seed)
    run_df, truth = synthetic_execution(schedule, robot)
    check = check_plan(schedule, read_run(run_df))
    s = check.summary
    w.text(
        "The minimum-energy plan of scenario E (model fitted from SYNTHETIC summary logs, "
        f"held-out error of the total power {held:.2f} %) written as a command schedule "
        f"({schedule.n_edges} edges, `locopower plan E --model model.json --out DIR`) and "
        "executed by a SYNTHETIC robot whose power on turning edges is "
        f"{TURN_POWER_FACTOR:g} x the model's ({robot.power_noise_pct:g} % power noise, "
        f"{robot.pose_noise_m * 100:g} cm pose noise, {robot.sample_rate_hz:g} Hz): `locopower "
        "synth-logs --kind executed --plan DIR --turn-power-factor 1.1`, then `locopower "
        "check-plan DIR executed_run.csv --refit`. Nothing here is measured data."
    )
    fig, axes = plt.subplots(1, 3, figsize=(16, 5), layout="constrained")
    check.plot(axes=axes, world_plot=scen.world.plot)
    w.figure(
        fig,
        "check_plan_E",
        "Planned and executed paths; cumulative energy predicted vs measured; residual per "
        "edge (blue: turning edges) with 4 x its noise estimate and the model's held-out "
        "error.",
        check.to_dataframe(),
    )
    tot = pd.DataFrame(
        [
            {
                "quantity": "energy_j",
                "predicted": s["predicted_energy_j"],
                "measured": s["measured_energy_j"],
                "true (synthetic)": sum(truth["true_energy_j"]),
            },
            {
                "quantity": "duration_s",
                "predicted": s["predicted_duration_s"],
                "measured": s["measured_duration_s"],
                "true (synthetic)": schedule.duration_s,
            },
            {
                "quantity": "distance_m",
                "predicted": s["predicted_distance_m"],
                "measured": s["measured_distance_m"],
                "true (synthetic)": schedule.distance_m,
            },
        ]
    )
    w.table(tot, "totals", "Predicted, measured and true totals of the run")
    w.table(check.groups, "groups", "Where the difference is: residual by turn radius and speed")
    corr = fit_correction(
        model,
        check.complete["speed_mps"].to_numpy(),
        check.complete["turn_radius_m"].to_numpy(),
        check.complete["measured_duration_s"].to_numpy(),
        check.complete["measured_energy_j"].to_numpy(),
        source="synthetic run",
    )
    rp = replan_rest(schedule, corr, s["last_pose"], bool(s["reached_goal"]), schedule.n_edges)
    d = rp.to_dict()
    verdict = "within" if s["within_tolerance"] else "outside"
    w.headline(
        f"E executed by a robot 10 % hungrier in turns: {s['residual_energy_pct']:+.1f} % energy "
        f"({verdict} the {held:.2f} % held-out error); turning edges "
        f"{_group(check, 'turn')} %, straight {_group(check, 'straight')} %"
    )
    w.text(
        f"Measured energy {s['measured_energy_j']:.0f} J against {s['predicted_energy_j']:.0f} J "
        f"predicted ({s['residual_energy_pct']:+.2f} %), {verdict} the model's held-out error; "
        f"cross-track error rms {s['cross_track_rms_m']:.3f} m. The correction fitted on the "
        f"run: straight-line part x{corr.s_base:.3f}, turning part x{corr.s_turn:.3f} (edge "
        f"energies {corr.held_out_error_pct:.2f} % leave-one-out). The turning part is the power "
        "above the straight-line limit, a fraction of the total, so a 10 % factor on a turning "
        "edge's whole power is a larger factor on that part."
    )
    w.table(
        pd.DataFrame(
            [
                {
                    "plan": "old plan, old model",
                    "energy_j": d["old_rest"]["energy_j"],
                    "distance_m": d["old_rest"]["distance_m"],
                    "duration_s": d["old_rest"]["duration_s"],
                    "turning_edges": d["old_rest"]["turning_edges"],
                },
                {
                    "plan": "old plan, corrected model",
                    "energy_j": d["old_rest"]["energy_corrected_j"],
                    "distance_m": d["old_rest"]["distance_m"],
                    "duration_s": d["old_rest"]["duration_s"],
                    "turning_edges": d["old_rest"]["turning_edges"],
                },
                {
                    "plan": "re-plan, corrected model",
                    "energy_j": d["new"]["energy_j"],
                    "distance_m": d["new"]["distance_m"],
                    "duration_s": d["new"]["duration_s"],
                    "turning_edges": d["new"]["turning_edges"],
                },
            ]
        ),
        "replan",
        "Re-plan after --refit (the run reached the goal: the whole mission from the "
        "start, for the next run)",
    )
    ch = d["energy_change_vs_old_rest_pct"]
    w.text(
        f"Re-planned with the corrected model, the mission costs {d['new']['energy_j']:.0f} J "
        f"({ch:+.2f} % against the old route priced by the corrected model)."
    )


def _group(check, which: str) -> str:
    g = check.groups[check.groups["by"] == "turn radius"]
    sel = g[g["group"] == "straight"] if which == "straight" else g[g["group"] != "straight"]
    if not len(sel):
        return "n/a"
    pe, me = sel["predicted_energy_j"].sum(), sel["measured_energy_j"].sum()
    return f"{100 * (me - pe) / pe:+.1f}"
