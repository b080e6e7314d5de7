"""Gabrielli-von Karman chart: literature, this project's simulated points, a measured run."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "chart"
TITLE = "Comparison with other walking robots (Gabrielli-von Karman chart)"
CODE = ("locopower.literature", "locopower.measurement", "locopower.studies")
DEPENDS = ("skating_map", "crawl")
RECREATES = (
    "[2] Sec. 6: the Roller-Walker on the Gabrielli-von Karman chart of walking machines, with "
    "its best measured point (H4) drawn beside this build's simulated points"
)

_BASIS = {
    "eps_e": "electrical actuators (simulated DC motor model)",
    "eps_j": "mechanical (joint power, negative not recovered)",
}


def params(settings: ReportSettings) -> dict[str, Any]:
    return {"no_speed": "edge", "measured_log": "built-in synthetic demo log"}


def own_points(root: Any) -> pd.DataFrame:
    """Rows for the chart from the skating map optima and the crawl sweep of this report."""
    rows = []
    optima = pd.read_csv(root / "skating_map" / "optima.csv")
    if "value" in optima:
        optima = optima.dropna(subset=["value"])
    else:
        optima = optima.iloc[0:0]
    for _, r in optima[optima["metric"].isin(list(_BASIS))].iterrows():
        rows.append(
            {
                "name": f"Roller-Walker skating optimum ({r['metric']})",
                "speed_m_s": r["speed_mps"],
                "specific_resistance": r["value"],
                "power_basis": _BASIS[r["metric"]],
                "status": "simulated",
                "source": "locopower simulation (this report)",
            }
        )
    crawl = pd.read_csv(root / "crawl" / "crawl.csv")
    valid = crawl[crawl["valid"].astype(bool)]
    lo, hi = (f"{valid['speed_mps'].agg(f):.2g}" for f in ("min", "max"))
    span = f"{lo} m/s" if lo == hi else f"{lo}-{hi} m/s"
    for _, r in valid.iterrows():
        rows.append(
            {
                # one name for every speed: the chart joins them by a line and labels them once
                "name": f"Roller-Walker crawl, {span} (eps_e)",
                "speed_m_s": r["speed_mps"],
                "specific_resistance": r["eps_e"],
                "power_basis": _BASIS["eps_e"],
                "status": "simulated",
                "source": "locopower simulation (this report)",
            }
        )
    return pd.DataFrame(rows)


def run(w: SectionWriter, settings: ReportSettings) -> None:
    import matplotlib.pyplot as plt

    from locopower.literature import chart_data, plot_chart
    from locopower.measurement import demo_log_path
    from locopower.measurement.log import read_log
    from locopower.measurement.specific_resistance import (
        MeasurementConfig,
        measure_specific_resistance,
    )
    from locopower.sim.robot import builtin_robot

    own = own_points(w.root)
    robot = builtin_robot()  # the demo log is the Roller-Walker's: its robot file's mass, basal
    measured = measure_specific_resistance(
        read_log(demo_log_path()),
        MeasurementConfig(mass_kg=robot.total_mass_kg, basal_power_w=robot.basal_power_w),
    )
    user = pd.concat(
        [pd.DataFrame(measured.chart_rows("Roller-Walker hardware-style run")), _hardware_point()],
        ignore_index=True,
    )
    data = chart_data(own=own, user=user)
    fig, ax = plt.subplots(figsize=(12, 8), layout="constrained")
    plot_chart(data, ax=ax)
    caption = (
        "Speed versus specific resistance, log-log, with the limiting line epsilon = 3.9e-4 s/m "
        "x V ([2] Sec. 6). Points are marked by power basis and status; the Roller-Walker's own "
        "best measured run ([2] Sec. 5.2, net of the 82 W basal power) is drawn beside this "
        "build's simulated points."
    )
    w.figure(fig, "chart", caption, data)
    lit = data[(data["group"] == "literature") & (data["placement"] == "point")]
    ours = data[(data["group"] != "literature") & (data["placement"] == "point")]
    w.text(
        f"The chart shows {lit['name'].nunique()} robots of the literature table "
        f"({len(lit)} points: some robots have several speeds or power bases), "
        f"{int((data['placement'] == 'edge').sum())} literature rows without a speed as marks "
        f"on the right spine, and leaves out {int((data['placement'] == 'omitted').sum())} rows "
        f"without a specific resistance. Beside them, {len(ours)} points of this project: the "
        "skating optima and the crawl speeds simulated in this report, the Roller-Walker's best "
        "measured run and a synthetic hardware-style log."
    )
    w.text(
        "Hardware-style measurement (study 6) on the built-in SYNTHETIC demo log: gross "
        f"epsilon = {measured.gross:.3f} +- {measured.gross_std:.3f}, net epsilon (after "
        f"82.0 W basal power) = {measured.net:.3f} +- {measured.net_std:.3f} at "
        f"{measured.mean_speed_mps:.3f} m/s."
    )
    fig, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
    measured.plot(ax=ax)
    w.figure(
        fig,
        "measured_run",
        "Synthetic hardware-style log: battery power and speed, the steady window shaded.",
        measured.to_dataframe(),
    )
    own_cols = [c for c in ("name", "speed_m_s", "specific_resistance", "power_basis", "status")
                if c in data]  # fmt: skip
    w.table(
        data.loc[data["group"] != "literature", own_cols],
        "own_points",
        "Points this project adds (speed [m/s], specific resistance [-]; all columns in "
        "the chart's CSV)",
    )
    w.headline(
        f"{lit['name'].nunique()} literature robots and {len(ours)} points of this project on "
        f"the chart; measured (synthetic) gross eps = {measured.gross:.3f} at "
        f"{measured.mean_speed_mps:.2f} m/s"
    )


def _hardware_point() -> pd.DataFrame:
    """The Roller-Walker's best measured run ([2] Sec. 5.2; the shipped hardware data), net of
    its basal power, as a chart row."""
    from locopower.studies.calibration import load_measurements, shipped_measurement

    m = load_measurements(shipped_measurement()).iloc[0]
    net = float(m["power_total_w"] - m["power_basal_w"])
    eps = net / (float(m["mass_kg"]) * STANDARD_GRAVITY_MPS2 * float(m["speed_mps"]))
    return pd.DataFrame(
        [
            {
                "group": "published ([2], hardware)",
                "name": "Roller-Walker best measured run [2] (net)",
                "mass_kg": float(m["mass_kg"]),
                "speed_m_s": float(m["speed_mps"]),
                "specific_resistance": eps,
                "power_basis": "electrical, net of the 82 W basal power",
                "status": "measured",
                "source": "Endo and Hirose [2], Sec. 5.2",
            }
        ]
    )
