"""The figure of a plan check (imported by :meth:`PlanCheck.plot`, so Matplotlib loads late)."""

from __future__ import annotations

import numpy as np


def plot_check(check, axes=None, world_plot=None):
    """Map (planned vs executed path), cumulative energy along the path, residual per edge.

    Parameters
    ----------
    check
        A :class:`~locopower.planning.execution.plan_check.PlanCheck`.
    axes
        Three Matplotlib axes, or ``None`` for a new 1 x 3 figure.
    world_plot
        Optional ``f(ax)`` drawing the map's obstacles.

    Returns
    -------
    ndarray of Axes, shape (3,)
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    axes = np.asarray(axes).ravel()
    ax_map, ax_e, ax_r = axes[:3]
    s = check.schedule
    if world_plot is not None:
        world_plot(ax_map)
    ax_map.plot(s.path["x_m"], s.path["y_m"], "-", color="k", lw=1.4, label="planned")
    tr = check.trace
    if np.isfinite(tr["x_m"]).any():
        ax_map.plot(tr["x_m"], tr["y_m"], "-", color="tab:orange", lw=1.0, label="executed")
    vp = s.vertex_poses()
    ax_map.plot(vp[0, 0], vp[0, 1], "o", color="tab:green")
    ax_map.plot(vp[-1, 0], vp[-1, 1], "*", color="tab:red", ms=10)
    ax_map.set_aspect("equal")
    ax_map.set_xlabel("x [m]")
    ax_map.set_ylabel("y [m]")
    ax_map.set_title(f"scenario {s.meta.get('scenario', '')}: planned and executed")
    ax_map.legend(loc="best", fontsize=8)
    e = check.edges
    ok = e["status"] == "complete"
    if s.has_energy:
        d_pred = np.concatenate([[0.0], np.cumsum(e["predicted_distance_m"])])
        ax_e.plot(
            d_pred,
            np.concatenate([[0.0], np.cumsum(e["predicted_energy_j"])]),
            "-",
            color="k",
            label="predicted",
        )
        ec = e[ok]
        d_meas = np.concatenate([[0.0], np.cumsum(ec["predicted_distance_m"])])
        ax_e.plot(
            d_meas,
            np.concatenate([[0.0], np.cumsum(ec["measured_energy_j"])]),
            "o-",
            color="tab:orange",
            ms=3,
            label="measured",
        )
        ax_e.set_ylabel("cumulative energy [J]")
    ax_e.set_xlabel("planned distance at edge end [m]")
    ax_e.set_title("energy along the path")
    ax_e.legend(loc="best", fontsize=8)
    turning = np.isfinite(e["turn_radius_m"].to_numpy(float))
    colors = np.where(turning, "tab:blue", "tab:gray")
    ax_r.bar(e["edge"][ok], e["residual_pct"][ok], color=colors[ok.to_numpy()])
    noise = 4 * e["noise_pct"][ok]
    ax_r.plot(e["edge"][ok], noise, "_", color="k", ms=8, label="4 x noise")
    ax_r.plot(e["edge"][ok], -noise, "_", color="k", ms=8)
    tol = check.summary.get("tolerance_pct")
    if tol is not None:
        ax_r.axhline(tol, color="tab:red", ls="--", lw=0.8, label=f"held-out error {tol:.3g} %")
        ax_r.axhline(-tol, color="tab:red", ls="--", lw=0.8)
    ax_r.axhline(0.0, color="k", lw=0.6)
    from matplotlib.patches import Patch

    handles, _ = ax_r.get_legend_handles_labels()
    handles += [
        Patch(color="tab:blue", label="turning edge"),
        Patch(color="tab:gray", label="straight edge"),
    ]
    ax_r.set_xlabel("edge")
    ax_r.set_ylabel("energy residual (measured - predicted) [%]")
    ax_r.set_title("residual per edge")
    ax_r.legend(handles=handles, loc="best", fontsize=8)
    return axes
