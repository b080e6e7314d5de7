"""Roller-Walker studies 3 and 4: one-parameter sweeps of omega, d0 and theta0."""

from __future__ import annotations

import math
from typing import Any

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.plotstyle import plain_log_ticks
from locopower.report.model import ReportSettings
from locopower.report.sections._sweeps import sweep
from locopower.report.writer import SectionWriter

KEY = "skating_sweeps"
TITLE = "Roller-Walker: omega, d0 and theta0 sweeps (studies 3 and 4)"
CODE = ("locopower.sim", "locopower.studies")
RECREATES = (
    "[2] Figs. 9, 10 and 11: the omega, d0 and theta0 sweeps (simulated here at the "
    "hardware sweeps' parameters), with the best measured point drawn on the omega and theta0 "
    "sweeps"
)

_DURATION_S: dict[str, float | None] = {"fast": None, "default": None, "full": None}

#: Two-point grids of the fast (test) mode; the default mode runs the ``sweep --study`` presets
#: omega, d0 and theta0, the full mode the same presets twice as fine.
_FAST = {
    "omega": {"d0_m": [0.05], "theta0_rad": [0.15], "omega_radps": [1.0, 10.0],
              "phi_rad": [math.pi / 2]},
    "d0": {"d0_m": [0.02, 0.08], "theta0_rad": [0.15], "omega_radps": [3.14],
           "phi_rad": [math.pi / 2]},
    "theta0": {"d0_m": [0.08], "theta0_rad": [0.05, 0.4], "omega_radps": [3.14],
               "phi_rad": [math.pi / 2]},
}  # fmt: skip


def _sweeps(mode: str) -> dict[str, dict[str, Any]]:
    from locopower.studies.presets import study_preset

    if mode == "fast":
        return _FAST
    return {k: study_preset(k).axes(refine=2 if mode == "full" else 1) for k in _FAST}


def params(settings: ReportSettings) -> dict[str, Any]:
    return {
        "sweeps": {
            k: {p: [round(float(x), 6) for x in v] for p, v in ax.items()}
            for k, ax in _sweeps(settings.mode).items()
        },
        "duration_s": _DURATION_S[settings.mode] or "simulation default",
    }


_CAPTIONS = {
    "omega": "Sweep of omega at d0 = 0.05 m, theta0 = 0.15 rad ([2] Fig. 9): speed, power and "
    "specific resistances. The paper found epsilon_wh and epsilon_j unchanged by omega (R8); "
    "here epsilon_wh is, epsilon_j is not (see the text below and the scorecard).",
    "d0": "Sweep of d0 at theta0 = 0.15 rad, omega = 3.14 rad/s ([2] Fig. 10).",
    "theta0": "Sweep of theta0 at d0 = 0.08 m, omega = 3.14 rad/s ([2] Fig. 11).",
}
#: Where the best measured run (H4) is drawn: the sweeps whose axis it shares a value with.
_HARDWARE_AXIS = {"omega": "omega_radps", "theta0": "theta0_rad"}
_MARKERS = (
    " Filled markers: runs that reached steady state; open markers: runs that did not (their "
    "averages are less certain; they are never chosen as optima)."
)


def run(w: SectionWriter, settings: ReportSettings) -> None:
    for name, axes in _sweeps(settings.mode).items():
        result = sweep(w, settings, name, axes, duration_s=_DURATION_S[settings.mode])
        _sweep_figure(w, result, name)
        if name == "omega":
            df = result.to_dataframe()
            ok = df[df["status"] == "ok"]
            if len(ok) >= 2:
                spread = {
                    m: float(ok[m].max() / ok[m].min())
                    for m in ("eps_wh", "eps_j", "eps_e")
                    if ok[m].min() > 0
                }
                if "eps_j" in spread:
                    w.headline(
                        f"omega sweep: eps_wh max/min = {spread.get('eps_wh', float('nan')):.2f}, "
                        f"eps_j {spread['eps_j']:.2f} (published: unchanged by omega)"
                    )
                w.text(
                    "Across the omega sweep the max/min ratio of each specific resistance is "
                    + ", ".join(f"{m}: {r:.2f}" for m, r in spread.items())
                    + " (1.00 would be exact independence of speed). The wheels' epsilon_wh "
                    "stays nearly constant, as the paper found: Coulomb friction does not "
                    "depend on speed. The joints' epsilon_j does not: the power the joints "
                    "spend accelerating the legs back and forth grows as omega^3 while the "
                    "speed grows as omega, so epsilon_j rises with omega (scorecard row R8 "
                    "fits epsilon_j = a + b omega^2 to this sweep). Why the paper's ODE model "
                    "did not show this is not known (its leg masses were not published)."
                )


def _sweep_figure(w: SectionWriter, result: Any, name: str) -> None:
    """The sweep's speed, power and specific-resistance panels; on the omega and theta0 sweeps
    also the best measured run of [2] (H4; its other parameters differ from the sweep's)."""
    import matplotlib.pyplot as plt

    from locopower.studies.calibration import load_measurements, shipped_measurement
    from locopower.studies.plots import LINE_PANELS, plot_sweep_lines

    df = result.to_dataframe()
    x = result.varying[0]
    axes = plot_sweep_lines(df, x)
    caption = _CAPTIONS[name] + _MARKERS
    if name in _HARDWARE_AXIS:
        m = load_measurements(shipped_measurement()).iloc[0]
        net = float(m["power_total_w"] - m["power_basal_w"])
        eps = net / (float(m["mass_kg"]) * STANDARD_GRAVITY_MPS2 * float(m["speed_mps"]))
        values = {"speed": float(m["speed_mps"]), "power": net, "specific": eps}
        label = (f"hardware best run [2] (d0 {m['d0_m']:g} m, theta0 {m['theta0_rad']:g} rad, "
                 f"omega {m['omega_radps']:g} rad/s)")  # fmt: skip
        panels = [lab for lab, cols in LINE_PANELS if any(c in df and c != x for c in cols)]
        for ax, lab in zip(axes, panels, strict=True):
            key = lab.split(" ")[0]
            if key in values:
                ax.plot([float(m[x])], [values[key]], "D", color="tab:red", ms=7, ls="none",
                        label=label if key == "speed" else "_hardware")  # fmt: skip
                ax.legend(fontsize="x-small")
        caption += (
            " Red diamond: the best measured run of [2] (speed, net electrical power, net "
            "epsilon_e); it was run at other values of the parameters this sweep holds fixed, so "
            "it marks the hardware's level rather than a point of this curve."
        )
    for ax in axes:
        if ax.get_yscale() == "log":
            plain_log_ticks(ax.yaxis)
    fig = axes[0].figure
    w.figure(fig, f"{name}_lines", caption, df.sort_values(x))
    plt.close(fig)
