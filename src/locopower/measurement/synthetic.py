"""Synthetic battery/velocity logs with a known specific resistance (labelled synthetic).

The robot starts from rest, its speed rising as ``V (1 - exp(-t / tau))`` and oscillating with
the gait; its battery power is ``P_basal + eps_net m g v_bar(t) (1 + ripple) + m v dv/dt`` plus
correlated (AR(1)) noise, where ``v_bar`` is the speed without the gait oscillation. Over whole
gait cycles in steady state the mean power is exactly ``P_basal + eps_net m g V`` and the mean
speed ``V``, so

    gross = (P_basal + eps_net m g V) / (m g V),   net = eps_net.

The battery is an open-circuit voltage (drooping linearly) behind an internal resistance; the
current follows from the power. Voltage, current, speed and distance carry white measurement
noise.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError, check_range

ROLLER_WALKER_MASS_KG = 37.6
ROLLER_WALKER_BASAL_POWER_W = 82.0


@dataclass(frozen=True)
class SyntheticLogConfig:
    """Parameters of a synthetic run (defaults: a Roller-Walker-like robot skating at 0.3 m/s).

    Parameters
    ----------
    mass_kg, speed_mps
        Robot mass [kg] and steady speed [m/s].
    net_specific_resistance
        True ``(P - P_basal) / (m g V)`` [-].
    basal_power_w
        Constant power with the legs off the ground [W].
    duration_s, sample_rate_hz
        Log length [s] and sampling rate [Hz].
    rise_time_s
        Time constant of the start-up from rest [s].
    gait_period_s, speed_ripple, power_ripple
        Gait cycle [s] and relative amplitudes of its speed and locomotion-power oscillation.
    power_noise_w, power_noise_corr_s
        Standard deviation [W] and correlation time [s] of the AR(1) power fluctuation.
    open_circuit_v, voltage_droop_v, internal_resistance_ohm
        Battery open-circuit voltage at t = 0 [V], its linear drop over the run [V], and its
        internal resistance [ohm].
    voltage_noise_v, current_noise_a, speed_noise_mps, distance_noise_m
        White measurement noise (standard deviations).
    columns
        Which motion columns to write: ``"both"``, ``"speed"`` or ``"distance"``.
    seed
        Random seed.
    """

    mass_kg: float = ROLLER_WALKER_MASS_KG
    speed_mps: float = 0.3
    net_specific_resistance: float = 0.5
    basal_power_w: float = ROLLER_WALKER_BASAL_POWER_W
    duration_s: float = 240.0
    sample_rate_hz: float = 10.0
    rise_time_s: float = 10.0
    gait_period_s: float = 2.0
    speed_ripple: float = 0.1
    power_ripple: float = 0.3
    power_noise_w: float = 6.0
    power_noise_corr_s: float = 1.0
    open_circuit_v: float = 25.2
    voltage_droop_v: float = 0.8
    internal_resistance_ohm: float = 0.08
    voltage_noise_v: float = 0.03
    current_noise_a: float = 0.15
    speed_noise_mps: float = 0.01
    distance_noise_m: float = 0.005
    columns: Literal["both", "speed", "distance"] = "both"
    seed: int = 0

    def __post_init__(self) -> None:
        check_range("mass_kg", self.mass_kg, 1e-3, 1e5, unit="kg")
        check_range("speed_mps", self.speed_mps, 1e-4, 100.0, unit="m/s")
        check_range("net_specific_resistance", self.net_specific_resistance, 1e-4, 1e3)
        check_range("basal_power_w", self.basal_power_w, 0.0, 1e6, unit="W")
        check_range("duration_s", self.duration_s, 10.0, 1e5, unit="s")
        check_range("sample_rate_hz", self.sample_rate_hz, 0.1, 1e4, unit="Hz")
        check_range("rise_time_s", self.rise_time_s, 0.0, self.duration_s / 3, unit="s")
        check_range("gait_period_s", self.gait_period_s, 1e-3, self.duration_s / 4, unit="s")
        check_range("speed_ripple", self.speed_ripple, 0.0, 0.9)
        check_range("power_ripple", self.power_ripple, 0.0, 0.9)
        if self.columns not in ("both", "speed", "distance"):
            raise ConfigError(f"columns={self.columns!r}; expected 'both', 'speed' or 'distance'.")
        p_max = self.mean_power_w * (1 + self.power_ripple) + 6 * self.power_noise_w
        if p_max > self.open_circuit_v**2 / (4 * self.internal_resistance_ohm) / 2:
            raise ConfigError(
                f"peak power ~{p_max:.0f} W is too high for a {self.open_circuit_v:g} V battery "
                f"with {self.internal_resistance_ohm:g} ohm; raise the voltage."
            )

    @property
    def mean_power_w(self) -> float:
        """Steady mean battery power [W]."""
        return self.basal_power_w + self.net_specific_resistance * self._mgv

    @property
    def gross_specific_resistance(self) -> float:
        """True ``P / (m g V)`` in steady state [-]."""
        return self.mean_power_w / self._mgv

    @property
    def _mgv(self) -> float:
        return self.mass_kg * STANDARD_GRAVITY_MPS2 * self.speed_mps


def synthetic_log(config: SyntheticLogConfig | None = None) -> pd.DataFrame:
    """A synthetic log as a DataFrame (columns of :mod:`locopower.measurement.log`).

    ``DataFrame.attrs`` holds ``synthetic=True``, the true specific resistances and the config.
    """
    c = config or SyntheticLogConfig()
    rng = np.random.default_rng(c.seed)
    n = round(c.duration_s * c.sample_rate_hz) + 1
    dt = 1.0 / c.sample_rate_hz
    t = np.arange(n) * dt
    phase = 2 * np.pi * t / c.gait_period_s
    rise = 1.0 - np.exp(-t / c.rise_time_s) if c.rise_time_s > 0 else np.ones(n)
    v_bar = c.speed_mps * rise
    v = v_bar * (1 + c.speed_ripple * np.sin(phase))
    a = np.gradient(v, t)
    noise = _ar1(rng, n, c.power_noise_w, c.power_noise_corr_s / dt)
    p_loco = c.net_specific_resistance * c.mass_kg * STANDARD_GRAVITY_MPS2 * v_bar
    power = (
        c.basal_power_w + p_loco * (1 + c.power_ripple * np.sin(phase + 0.7)) + c.mass_kg * v * a
    )
    power = power + noise
    u_oc = c.open_circuit_v - c.voltage_droop_v * t / c.duration_s
    r = c.internal_resistance_ohm
    current = (u_oc - np.sqrt(u_oc**2 - 4 * r * power)) / (2 * r)  # P = (U_oc - R I) I
    voltage = u_oc - r * current
    distance = np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2 * dt)])
    df = pd.DataFrame(
        {
            "time_s": t,
            "voltage_v": voltage + rng.normal(0, c.voltage_noise_v, n),
            "current_a": current + rng.normal(0, c.current_noise_a, n),
        }
    )
    if c.columns in ("both", "speed"):
        df["speed_mps"] = v + rng.normal(0, c.speed_noise_mps, n)
    if c.columns in ("both", "distance"):
        df["distance_m"] = distance + rng.normal(0, c.distance_noise_m, n)
    df.attrs.update(
        synthetic=True,
        true_gross_specific_resistance=c.gross_specific_resistance,
        true_net_specific_resistance=c.net_specific_resistance,
        true_mean_power_w=c.mean_power_w,
        config=asdict(c),
    )
    return df


def write_synthetic_log(path: str | Path, config: SyntheticLogConfig | None = None) -> Path:
    """Write :func:`synthetic_log` as CSV with ``# key: value`` header lines (labelled synthetic).

    Values are rounded to the resolution of a typical logger (1 ms, 1 mV, 1 mA, 0.1 mm/s,
    0.1 mm), which keeps the file small.
    """
    c = config or SyntheticLogConfig()
    df = synthetic_log(c)
    rounding = {"time_s": 3, "voltage_v": 3, "current_a": 3, "speed_mps": 4, "distance_m": 4}
    df = df.round({k: d for k, d in rounding.items() if k in df.columns})
    p = Path(path)
    header = [
        "# locopower synthetic measurement log -- NOT measured data",
        "# synthetic: true",
        f"# mass_kg: {c.mass_kg:g}",
        f"# basal_power_w: {c.basal_power_w:g}",
        f"# true_gross_specific_resistance: {c.gross_specific_resistance:.6g}",
        f"# true_net_specific_resistance: {c.net_specific_resistance:.6g}",
        f"# true_mean_power_w: {c.mean_power_w:.6g}",
        f"# true_speed_mps: {c.speed_mps:g}",
        f"# generator: locopower.measurement.synthetic.write_synthetic_log(seed={c.seed})",
    ]
    with p.open("w", encoding="utf-8", newline="") as fh:
        fh.write("\n".join(header) + "\n")
        df.to_csv(fh, index=False, lineterminator="\n")
    return p


def _ar1(rng: np.random.Generator, n: int, sigma: float, corr_samples: float) -> np.ndarray:
    """Stationary AR(1) noise of standard deviation ``sigma`` and correlation ``corr_samples``."""
    if sigma == 0:
        return np.zeros(n)
    phi = float(np.exp(-1.0 / max(corr_samples, 1e-9)))
    e = rng.normal(0, sigma * np.sqrt(1 - phi**2), n)
    x = np.empty(n)
    x[0] = rng.normal(0, sigma)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x
