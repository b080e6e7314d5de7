"""A SYNTHETIC execution of a command schedule by a robot that differs from the plan's model.

The robot receives the schedule's commands open loop: on each edge it drives the commanded
speed and yaw rate (plus ``heading_drift_rps``, a constant yaw-rate error that accumulates into
a pose error) and draws the plan's predicted power times ``power_factor``, times
``turn_power_factor`` on turning edges of radius <= ``tight_turn_radius_m``; white relative
noise ``power_noise_pct`` is added per sample, Gaussian noise ``pose_noise_m`` to the logged
position. Nothing here is measured data: the table is labelled SYNTHETIC and carries its truth
(the robot's parameters and the true energy of each edge).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.planning.execution.schedule import CommandSchedule
from locopower.planning.models.xrl import arc_states

#: Battery voltage [V] of the synthetic run (current = power / voltage).
SYNTHETIC_VOLTAGE_V = 24.0


@dataclass(frozen=True)
class ExecutingRobot:
    """How the synthetic robot differs from the plan's model.

    Parameters
    ----------
    power_factor
        Factor on the predicted power of every edge (1.1: a robot 10 % hungrier).
    turn_power_factor
        Extra factor on the power of turning edges with radius <= ``tight_turn_radius_m``.
    tight_turn_radius_m
        Turns at most this tight [m] get ``turn_power_factor`` (``inf``: every turn).
    heading_drift_rps
        Constant yaw-rate error [rad/s] (0.002: 0.11 deg/s).
    power_noise_pct
        Relative white noise of each power sample [%].
    pose_noise_m
        Standard deviation of the logged position noise [m].
    sample_rate_hz
        Log rate [Hz].
    seed
        Noise seed.
    """

    power_factor: float = 1.0
    turn_power_factor: float = 1.0
    tight_turn_radius_m: float = math.inf
    heading_drift_rps: float = 0.0
    power_noise_pct: float = 3.0
    pose_noise_m: float = 0.01
    sample_rate_hz: float = 10.0
    seed: int = 0

    def __post_init__(self) -> None:
        rules = (
            ("power_factor", self.power_factor, 0.1, 10.0),
            ("turn_power_factor", self.turn_power_factor, 0.1, 10.0),
            ("heading_drift_rps", self.heading_drift_rps, -0.5, 0.5),
            ("power_noise_pct", self.power_noise_pct, 0.0, 50.0),
            ("pose_noise_m", self.pose_noise_m, 0.0, 1.0),
            ("sample_rate_hz", self.sample_rate_hz, 1.0, 1000.0),
        )
        for name, v, lo, hi in rules:
            if not (isinstance(v, int | float) and math.isfinite(v) and lo <= v <= hi):
                raise ConfigError(
                    f"{name}={v!r} must be a number in [{lo:g}, {hi:g}] (CLI: "
                    f"--{name.replace('_', '-')})."
                )
        if not (self.tight_turn_radius_m > 0):
            raise ConfigError(
                f"tight_turn_radius_m={self.tight_turn_radius_m!r} must be > 0 m (inf: every "
                "turn; CLI: --tight-turn-radius-m)."
            )
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ConfigError(f"seed={self.seed!r} must be an integer >= 0.")

    def edge_factors(self, schedule: CommandSchedule) -> np.ndarray:
        """(N,) true power / predicted power of each edge."""
        rho = schedule.edges["turn_radius_m"].to_numpy(float)
        tight = np.isfinite(rho) & (rho <= self.tight_turn_radius_m)
        return self.power_factor * np.where(tight, self.turn_power_factor, 1.0)

    def label(self) -> str:
        return (
            "SYNTHETIC executed run (locopower.planning.execution.synthetic): "
            + ", ".join(f"{k}={v}" for k, v in asdict(self).items())
            + "; NOT measured data"
        )


def synthetic_execution(
    schedule: CommandSchedule,
    robot: ExecutingRobot | None = None,
    *,
    stop_after_s: float | None = None,
) -> tuple[pd.DataFrame, dict]:
    """The run table (``time_s, x_m, y_m, yaw_rad, speed_mps, power_w, voltage_v,
    current_a``) and its truth (``robot``, per-edge ``true_energy_j``).

    ``stop_after_s`` truncates the run (the robot stops logging then).
    """
    rb = robot or ExecutingRobot()
    if not schedule.has_energy:
        raise ConfigError(
            "the plan predicts no power (its robot has no power model); a synthetic execution "
            "needs one (plan an XRL scenario)."
        )
    rng = np.random.default_rng(rb.seed)
    e = schedule.edges
    T = schedule.duration_s
    if stop_after_s is not None:
        if not (isinstance(stop_after_s, int | float) and 0 < stop_after_s < math.inf):
            raise ConfigError(
                f"stop_after_s={stop_after_s!r} must be a finite time > 0 s (leave it out to "
                "log the whole plan; CLI: --stop-after-s)."
            )
        T = min(T, float(stop_after_s))
    dt = 1.0 / rb.sample_rate_hz
    t = np.arange(0.0, T + 0.5 * dt, dt)
    t = t[t <= T + 1e-9]
    starts = e["start_time_s"].to_numpy(float)
    k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(e) - 1)
    v = e["speed_mps"].to_numpy(float)
    w = e["yaw_rate_rps"].to_numpy(float) + rb.heading_drift_rps
    factors = rb.edge_factors(schedule)
    p_true = e["power_w"].to_numpy(float) * factors
    pose = np.empty((t.size, 3))
    state = schedule.vertex_poses()[0].copy()
    for j in range(len(e)):
        m = k == j
        if m.any():
            pose[m] = arc_states(state, v[j], w[j], t[m] - starts[j])
        state = arc_states(state, v[j], w[j], [e["duration_s"].iloc[j]])[0]
    power = p_true[k] * (1.0 + rng.normal(0.0, rb.power_noise_pct / 100.0, t.size))
    xy = pose[:, :2] + rng.normal(0.0, rb.pose_noise_m, (t.size, 2))
    yaw = (pose[:, 2] + math.pi) % (2 * math.pi) - math.pi
    df = pd.DataFrame(
        {
            "time_s": t,
            "x_m": xy[:, 0],
            "y_m": xy[:, 1],
            "yaw_rad": yaw,
            "speed_mps": v[k],
            "power_w": power,
            "voltage_v": SYNTHETIC_VOLTAGE_V,
            "current_a": power / SYNTHETIC_VOLTAGE_V,
        }
    )
    df.attrs = {"synthetic": "true", "label": rb.label()}
    truth = {
        "synthetic": True,
        "robot": asdict(rb),
        "edge_power_factor": factors.tolist(),
        "true_energy_j": (p_true * e["duration_s"].to_numpy(float)).tolist(),
        "stop_after_s": stop_after_s,
    }
    return df, truth


def write_run_csv(df: pd.DataFrame, path) -> str:
    """Write a run table with its ``# synthetic: true`` / ``# label: ...`` header."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(
            f"# SYNTHETIC executed run, NOT measured data\n# synthetic: true\n"
            f"# label: {df.attrs.get('label', '')}\n"
        )
        df.to_csv(fh, index=False, float_format="%.10g")
    return str(path)
