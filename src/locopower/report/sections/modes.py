"""Roller-Walker: the energy model of each locomotion mode per surface (the mode table).

The section rebuilds the mode table with the simulation's current defaults (or ``--params``),
shows it and its cost-of-transport plot, and compares it with the table shipped in the package
(``locopower/data/mode_table.csv``), which the planner reads. :func:`add_mode_table` does the
showing, given any table; :func:`add_mode_plans` then shows scenario F's three mode plans
(mixed, walk-only, skate-first; :mod:`locopower.planning.scenarios.modes`) planned with the table
just built, so the planner follows the simulation's current defaults.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "modes"
TITLE = "Roller-Walker: energy of skating and walking per surface (mode table)"
CODE = ("locopower.sim", "locopower.studies", "locopower.planning")
RECREATES = (
    "no figure of the papers: this project's extension (energy of each locomotion mode per "
    "surface, and scenario F's mixed-mode plans)"
)


def _config(mode: str):
    """Fast mode: vinyl and rough, one coarse point, no refinement, one crawl speed; otherwise
    the defaults of ``locopower mode-table`` (which built the shipped table)."""
    from locopower.studies.mode_table import ModeTableConfig

    if mode == "fast":
        return ModeTableConfig(
            surfaces=("vinyl", "rough"),
            coarse_d0_m=(0.08,),
            coarse_theta0_rad=(0.15,),
            coarse_omega_radps=(2 * math.pi,),
            refine_steps={},
            max_skate_evals=1,
            walk_speeds_mps=(0.12,),
        )
    return ModeTableConfig()


def _shipped():
    """The shipped table, or ``None`` when this build has none."""
    from locopower.errors import ConfigError
    from locopower.studies.mode_table_result import shipped_mode_table

    try:
        return shipped_mode_table()
    except ConfigError:
        return None


def _shipped_sha256() -> str | None:
    import hashlib
    from importlib import resources

    f = resources.files("locopower").joinpath("data/mode_table.csv")
    return hashlib.sha256(f.read_bytes()).hexdigest() if f.is_file() else None


def params(settings: ReportSettings) -> dict[str, Any]:
    # the shipped table's hash: the comparison paragraph changes when it is regenerated
    return {"mode_table": _config(settings.mode).to_dict(), "shipped_sha256": _shipped_sha256()}


def add_mode_table(w: SectionWriter, table: Any, *, shipped: Any = None) -> None:
    """Show a mode table in a report section: the table, its plot, one paragraph per surface
    and (if given) its difference from the shipped table.

    Parameters
    ----------
    w
        The section's writer.
    table
        A :class:`locopower.studies.mode_table_result.ModeTable`.
    shipped
        The shipped table to compare with (``None``: no comparison).
    """
    import matplotlib.pyplot as plt

    df = table.to_dataframe()
    basal = table.basal_power_w
    m, g = float(table.meta["mass_kg"]), float(table.meta["g_mps2"])
    w.table(df, "mode_table_rows", f"Mode table (power_w excludes the basal {basal:g} W)")
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    table.plot(ax=ax)
    w.figure(fig, "mode_table_cot", "Cost of transport per surface and mode, with (filled) and "
             f"without (open) the basal {basal:g} W; skating at its best gait.", df)  # fmt: skip
    for surface, sub in df.groupby("surface", sort=False):
        skate = sub[sub["mode"] == "skate"].iloc[0]
        walk = sub[(sub["mode"] == "walk") & sub["feasible"]]
        if skate["feasible"]:
            e_skate = (skate["power_w"] + basal) / skate["speed_mps"]
            text = (
                f"{surface}: skates best at d0 {skate['d0_m']:.3g} m, theta0 "
                f"{skate['theta0_rad']:.3g} rad, omega {skate['omega_radps']:.3g} rad/s, phi "
                f"{skate['phi_rad']:.3g} rad: {skate['speed_mps']:.3g} m/s, "
                f"{skate['power_w']:.4g} W, {e_skate:.4g} J/m with the basal power"
            )
        else:
            text = f"{surface}: cannot skate ({skate['reason']})"
        if len(walk):
            e_walk = (walk["power_w"] + basal) / walk["speed_mps"]
            text += (
                f"; walks at {walk['speed_mps'].min():.3g}-{walk['speed_mps'].max():.3g} m/s for "
                f"{walk['power_w'].min():.4g}-{walk['power_w'].max():.4g} W, "
                f"{e_walk.min():.4g}-{e_walk.max():.4g} J/m with the basal power."
            )
        else:
            text += "; no crawl speed was feasible."
        w.text(text)
    w.text(
        f"cost_of_transport = power_w / (m g v) with m = {m:g} kg, g = {g:g} m/s^2; the planner "
        f"charges power_w + {basal:g} W (basal) per second in each mode."
    )
    if shipped is not None:
        w.text(compare_with_shipped(table, shipped))


def compare_with_shipped(table: Any, shipped: Any) -> str:
    """One paragraph: how this table differs from the shipped one (feasibility, energy)."""
    a = table.to_dataframe().set_index(["surface", "mode"])
    b = shipped.to_dataframe().set_index(["surface", "mode"])
    basal = table.basal_power_w
    parts = []
    for surface in dict.fromkeys(a.index.get_level_values(0)):
        if (surface, "skate") not in b.index:
            parts.append(f"{surface}: not in the shipped table")
            continue
        ra, rb = a.loc[(surface, "skate")], b.loc[(surface, "skate")]
        ra = ra.iloc[0] if ra.ndim > 1 else ra
        rb = rb.iloc[0] if rb.ndim > 1 else rb
        if bool(ra["feasible"]) != bool(rb["feasible"]):
            parts.append(f"{surface}: skating feasible here {ra['feasible']}, shipped "
                         f"{rb['feasible']}")  # fmt: skip
        elif ra["feasible"]:
            ea = (ra["power_w"] + basal) / ra["speed_mps"]
            eb = (rb["power_w"] + shipped.basal_power_w) / rb["speed_mps"]
            parts.append(f"{surface}: skating {ea:.4g} J/m here, {eb:.4g} J/m shipped "
                         f"({100 * (ea / eb - 1):+.1f} %)")  # fmt: skip
        else:
            parts.append(f"{surface}: cannot skate, as in the shipped table")
    return (
        "Compared with the shipped table (locopower/data/mode_table.csv, built "
        f"{shipped.meta.get('created_utc', '?')} with locopower "
        f"{shipped.meta.get('locopower_version', '?')}): " + "; ".join(parts) + "."
    )


def f_scenario_with_table(table_csv, out_dir):
    """Scenario F with its robot reading ``table_csv`` (the table this section just built), so
    the plans follow the simulation's current defaults. Writes ``out_dir/F.yaml``."""
    from importlib import resources

    import yaml

    from locopower.planning.scenarios.loading import load_scenario

    text = resources.files("locopower.planning.scenarios").joinpath("F.yaml").read_text()
    doc = yaml.safe_load(text)
    doc["robot"]["mode_table"] = str(Path(table_csv).resolve())
    path = Path(out_dir) / "F.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return load_scenario(path)


def add_mode_plans(w: SectionWriter, comparison: Any) -> None:
    """Show scenario F's three mode plans: a summary table, the maps coloured by mode (with
    every plan's edges as data) and one paragraph on what the mixed plan saves."""
    import matplotlib.pyplot as plt

    summary = comparison.summary_dataframe()
    scen = comparison.scenario
    w.table(summary, "mode_plans", f"Scenario {scen.name}: three plans (energy includes the "
            "basal power and the mode switches)")  # fmt: skip
    fig, axes = plt.subplots(1, len(comparison.plans), figsize=(13, 4.2), layout="constrained")
    comparison.plot(ax=axes)
    w.figure(fig, "mode_plans_map", f"Scenario {scen.name}: each plan on the floor map, "
             "stretches coloured by mode (walk orange, skate blue), switches as dots.",
             comparison.to_dataframe())  # fmt: skip
    saving = comparison.mixed_saving_pct
    parts = [f"{name}: {pct:.1f} %" for name, pct in saving.items() if pct is not None]
    text = (
        "The minimum-energy mixed-mode plan needs less energy than "
        + ("; ".join(parts) if parts else "(no other plan reached the goal)")
        + " (saving relative to each plan)."
    )
    for p in comparison.plans:
        b = p.battery
        if b is not None and b.feasible is not None:
            text += f" {p.name}: battery {'suffices' if b.feasible else 'does NOT suffice'}."
    w.text(text)
    for note in comparison.notes:
        w.text(f"Note: {note}.")


def run(w: SectionWriter, settings: ReportSettings) -> None:
    from locopower.studies.mode_table import build_mode_table

    table = build_mode_table(
        _config(settings.mode),
        params=settings.sim_params,
        robot=settings.robot,
        workers=settings.workers,
        progress=settings.progress,
    )
    for p in table.write(w.dir):  # mode_table.csv + .json: the same files as `mode-table`
        w.register_csv(p)
    runs = w.dir / "mode_table_runs.csv"
    table.history_dataframe().to_csv(runs, index=False)
    w.register_csv(runs)
    add_mode_table(w, table, shipped=_shipped())
    if settings.mode == "fast":
        w.text(
            "Fast mode: scenario F's mode plans are skipped (the fast table lacks low_carpet, "
            "and the three plans take about two CPU minutes); run without --fast for them."
        )
        plans_line = ""
    else:
        from locopower.planning.scenarios.modes import compare_modes
        from locopower.studies.executors import open_executor

        # the three searches are independent and single-threaded: one per worker process
        with open_executor(workers=settings.workers) as ex:
            comparison = compare_modes(
                f_scenario_with_table(w.dir / "mode_table.csv", w.dir),
                progress=settings.progress,
                executor=ex,
            )
        add_mode_plans(w, comparison)
        mixed = comparison.plan("mixed")
        plans_line = (
            f"; F mixed plan {mixed.energy_j / 1e3:.3g} kJ, {mixed.switches} switches"
            if mixed.result.found
            else "; F mixed plan: no path"
        )
    feas = [r["surface"] for r in table.rows if r["mode"] == "skate" and r["feasible"]]
    w.headline(
        f"skating feasible on {', '.join(feas) or 'no surface'} of "
        f"{len(table.meta['surfaces'])} surfaces{plans_line}"
    )
