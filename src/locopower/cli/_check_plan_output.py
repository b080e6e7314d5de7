"""What ``locopower check-plan`` prints and writes: the tables, the refit, the files."""

from __future__ import annotations

import click

from locopower.cli._common import echo_table


def write(check, out_dir, doc) -> list[str]:
    import matplotlib.pyplot as plt

    from locopower.jsonio import to_json
    from locopower.outdir import ensure_out_dir

    out = ensure_out_dir(out_dir, option="--out")
    files = []
    p = out / "check_edges.csv"
    check.edges.to_csv(p, index=False)
    files.append(str(p))
    p = out / "check_groups.csv"
    check.groups.to_csv(p, index=False)
    files.append(str(p))
    axes = check.plot(world_plot=_world_plot(check.schedule))
    fig = axes[0].figure
    fig.tight_layout()
    p = out / "check.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    files.append(str(p))
    rf = doc.get("refit")
    if rf is not None:
        p = out / "model_corrected.json"
        rf["_model"].save(p)
        files.append(str(p))
        p = out / "replan.csv"
        rf["_outcome"].to_dataframe().to_csv(p, index=False)
        files.append(str(p))
    p = out / "check.json"
    files.append(str(p))
    p.write_text(to_json(public(doc) | {"files": files}) + "\n")
    return files


def _world_plot(schedule):
    """The scenario's obstacles, when the scenario still loads (else no map background)."""
    try:
        from locopower.planning.scenarios.loading import load_scenario

        src = schedule.meta.get("scenario_source") or schedule.meta.get("scenario")
        return load_scenario(src).world.plot
    except Exception:
        return None


def public(doc: dict) -> dict:
    out = dict(doc)
    if "refit" in out:
        out["refit"] = {k: v for k, v in out["refit"].items() if not k.startswith("_")}
    return out


def _num(v, fmt=".4g"):
    return "-" if v is None else format(v, fmt)


def print_check(check, doc) -> None:
    s = check.summary
    label = " (SYNTHETIC run)" if s["run_synthetic"] else ""
    click.echo(f"plan {s['scenario']} vs run {s['run']}{label}")
    a = s["alignment"]
    click.echo(
        f"aligned by {a['mode']}: time offset {a['time_offset_s']:.3g} s; {s['edges_complete']} of "
        f"{s['edges']} edges complete; power from {s['power_source']}"
    )
    rows = [
        {
            "quantity": "energy_j",
            "predicted": _num(s["predicted_energy_j"]),
            "measured": _num(s["measured_energy_j"]),
            "diff_pct": _num(s["residual_energy_pct"], "+.2f"),
        },
        {
            "quantity": "duration_s",
            "predicted": _num(s["predicted_duration_s"]),
            "measured": _num(s["measured_duration_s"]),
            "diff_pct": _num(_pct(s["measured_duration_s"], s["predicted_duration_s"]), "+.2f"),
        },
        {
            "quantity": "distance_m",
            "predicted": _num(s["predicted_distance_m"]),
            "measured": _num(s["measured_distance_m"]),
            "diff_pct": _num(_pct(s["measured_distance_m"], s["predicted_distance_m"]), "+.2f"),
        },
    ]
    echo_table(rows)
    if s["cross_track_rms_m"] is not None:
        click.echo(
            f"cross-track error: rms {s['cross_track_rms_m']:.3g} m, max "
            f"{s['cross_track_max_m']:.3g} m"
        )
    click.echo(
        f"per-edge noise level (median): {_num(s['noise_pct_median'], '.2f')} %; edges off by "
        f"more than 4x their noise (and 1 %): {s['significant_edges']}"
    )
    if s["within_tolerance"] is not None:
        click.echo(
            f"verdict: measured energy {'WITHIN' if s['within_tolerance'] else 'OUTSIDE'} the "
            f"{s['tolerance_pct']:.3g} % tolerance ({s['tolerance_source']})"
        )
    if len(check.groups):
        from locopower.planning.execution.attribution import GROUP_COLUMNS

        echo_table(check.groups[list(GROUP_COLUMNS)].to_dict("records"))
    if "correction" in s:
        c = s["correction"]
        click.echo(
            f"correction fitted on the run: straight-line part x{c['s_base']:.4g}, turning part "
            f"x{c['s_turn']:.4g} (edge energies: {c['fit_error_pct']:.2f} % fit, "
            f"{c['held_out_error_pct']:.2f} % leave-one-out)"
        )
    for n in check.notes:
        click.echo(f"note: {n}")
    rf = doc.get("refit")
    if rf is not None and rf["method"] == "joint":
        j = rf["correction"]
        click.echo(
            f"model refitted on the run ({j['edges']} edges, total power) and the logs "
            f"({j['log_rows']} trial sides, weight {j['logs_weight']:g}); the run alone "
            f"determines {j['run_rank']} of the {j['coefficients_fitted']} coefficients:"
        )
        echo_table(
            [
                {
                    "coefficient": r["coefficient"],
                    "before": _num(r["before"]),
                    "after": _num(r["after"]),
                    "stderr": _num(r["stderr"], ".2g"),
                    "change_pct": _num(r["change_pct"], "+.1f"),
                }
                for r in j["coefficients"]
            ]
        )
        click.echo(
            f"run edge energies: {j['fit_error_pct']:.2f} % fit, {j['held_out_error_pct']:.2f} % "
            f"leave-one-out; logged total power: {j['logs_error_pct']:.2f} %"
        )
        if j["note"]:
            click.echo(f"note: {j['note']}")
    if rf is not None:
        new, old = rf["new"], rf["old_rest"]
        where = (
            "the plan's start (the run reached the goal)"
            if rf["from_start"]
            else ("the last logged pose ({:.3g}, {:.3g}, {:.3g})".format(*rf["start"]))
        )
        click.echo(f"re-plan with the corrected model from {where}:")
        echo_table(
            [
                {
                    "plan": "old rest",
                    "status": "-",
                    "energy_j (old model)": _num(old["energy_j"]),
                    "energy_j (corrected)": _num(old["energy_corrected_j"]),
                    "distance_m": _num(old["distance_m"]),
                    "duration_s": _num(old["duration_s"]),
                    "edges": old["edges"],
                    "turning_edges": _num(old["turning_edges"], "d"),
                },
                {
                    "plan": "re-plan",
                    "status": new["status"],
                    "energy_j (old model)": _num(new.get("energy_old_model_j")),
                    "energy_j (corrected)": _num(new["energy_j"]),
                    "distance_m": _num(new["distance_m"]),
                    "duration_s": _num(new["duration_s"]),
                    "edges": new["edges"],
                    "turning_edges": new["turning_edges"],
                },
            ]
        )
        ch = rf["energy_change_vs_old_rest_pct"]
        click.echo(
            f"re-plan vs old rest (both with the corrected model): {_num(ch, '+.2f')} % energy"
        )
    for f in doc.get("files", []):
        click.echo(f"wrote {f}")


def _pct(m, p):
    return None if m is None or not p else 100.0 * (m - p) / p
