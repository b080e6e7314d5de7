"""Gross and net specific resistance of a logged run, with an uncertainty estimate.

Over a steady window (automatic or given):

- mean battery power ``P`` = time average of ``voltage_v * current_a`` (trapezoidal);
- mean speed ``V`` = least-squares slope of distance against time (``"distance slope"``) or the
  time average of the speed column (``"mean velocity"``); ``speed_source="auto"`` uses distance
  when the log has it;
- ``gross = P / (m g V)`` and ``net = (P - P_basal) / (m g V)`` where ``P_basal`` is the power
  measured with the body on a stand, legs off the ground (82.0 W on the Roller-Walker hardware,
  mostly its 12 servo drivers).

Uncertainty (standard, 1 sigma) from *batch means*: the window is cut into ``n_batches``
contiguous batches, each giving its own mean power and speed; their scatter gives the standard
errors of ``P`` and ``V`` and their covariance, propagated to the ratios to first order
(``"batch-means"``, deterministic), or resampled with replacement (``"block-bootstrap"``,
seeded). Batches should be much longer than a gait cycle and the noise's correlation time. The
95 % interval uses Student's t with ``n_batches - 1`` degrees of freedom (batch means) or the
bootstrap percentiles.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from locopower.energetics import STANDARD_GRAVITY_MPS2, specific_resistance
from locopower.errors import ConfigError, DataError, check_range
from locopower.measurement.log import MeasurementLog
from locopower.measurement.steady import (
    DEFAULT_TOLERANCE,
    SteadyWindow,
    check_window,
    select_steady_window,
)
from locopower.measurement.synthetic import ROLLER_WALKER_BASAL_POWER_W

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

FloatArray = NDArray[np.float64]
SpeedSource = Literal["auto", "distance", "velocity"]
Uncertainty = Literal["batch-means", "block-bootstrap"]
MIN_SAMPLES_PER_BATCH = 3


@dataclass(frozen=True)
class MeasurementConfig:
    """How to analyse a log.

    Parameters
    ----------
    mass_kg
        Total robot mass [kg].
    basal_power_w
        Power with the body on a stand, legs off the ground [W]; default the Roller-Walker's.
    basal_power_std_w
        Standard uncertainty of ``basal_power_w`` [W], added to the net uncertainty.
    speed_source
        ``"auto"`` (distance if logged, else velocity), ``"distance"`` or ``"velocity"``.
    uncertainty
        ``"batch-means"`` or ``"block-bootstrap"``.
    n_batches
        Number of batches (blocks) the window is cut into, >= 4.
    n_bootstrap, seed
        Bootstrap resamples and random seed (block bootstrap only).
    rolling_s, tolerance
        Automatic window selection (see :func:`~locopower.measurement.steady.select_steady_window`).
    g_mps2
        Gravitational acceleration [m/s^2].
    """

    mass_kg: float
    basal_power_w: float = ROLLER_WALKER_BASAL_POWER_W
    basal_power_std_w: float = 0.0
    speed_source: SpeedSource = "auto"
    uncertainty: Uncertainty = "batch-means"
    n_batches: int = 10
    n_bootstrap: int = 2000
    seed: int = 0
    rolling_s: float | None = None
    tolerance: float = DEFAULT_TOLERANCE
    g_mps2: float = STANDARD_GRAVITY_MPS2

    def __post_init__(self) -> None:
        fix = "Pass the robot's total mass in kg (--mass-kg)."
        check_range("mass_kg", self.mass_kg, 1e-3, 1e5, unit="kg", fix=fix)
        check_range("basal_power_w", self.basal_power_w, 0.0, 1e6, unit="W")
        check_range("basal_power_std_w", self.basal_power_std_w, 0.0, 1e6, unit="W")
        check_range("n_batches", self.n_batches, 4, 1000)
        check_range("n_bootstrap", self.n_bootstrap, 100, 1e6)
        check_range("g_mps2", self.g_mps2, 0.1, 100.0, unit="m/s^2")
        if self.speed_source not in ("auto", "distance", "velocity"):
            raise ConfigError(
                f"speed_source={self.speed_source!r}; expected auto, distance or velocity."
            )
        if self.uncertainty not in ("batch-means", "block-bootstrap"):
            raise ConfigError(
                f"uncertainty={self.uncertainty!r}; expected batch-means or block-bootstrap."
            )


@dataclass(frozen=True, eq=False)
class SpecificResistanceResult:
    """Specific resistance of one logged run.

    Attributes
    ----------
    gross, net
        ``P / (m g V)`` and ``(P - P_basal) / (m g V)`` [-].
    gross_std, net_std
        Standard uncertainties [-]; ``gross_ci95``, ``net_ci95`` are 95 % intervals.
    mean_power_w, mean_power_std_w
        Window-mean battery power [W] and its standard error.
    mean_speed_mps, mean_speed_std_mps
        Window-mean speed [m/s] and its standard error.
    speed_basis
        ``"distance slope"`` or ``"mean velocity"``.
    window
        The averaging window.
    time_s, power_w, speed_mps
        The whole log, shape ``(n,)``, for :meth:`plot` (speed differentiated from distance
        and averaged over 1 s when the basis is distance).
    """

    gross: float
    gross_std: float
    gross_ci95: tuple[float, float]
    net: float
    net_std: float
    net_ci95: tuple[float, float]
    mean_power_w: float
    mean_power_std_w: float
    mean_speed_mps: float
    mean_speed_std_mps: float
    speed_basis: str
    window: SteadyWindow
    n_samples: int
    distance_m: float
    config: MeasurementConfig
    synthetic: bool
    source: str
    time_s: FloatArray
    power_w: FloatArray
    speed_mps: FloatArray
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Scalars and the window, JSON-ready (arrays left out)."""
        cfg = asdict(self.config)
        return {
            "gross_specific_resistance": self.gross,
            "gross_std": self.gross_std,
            "gross_ci95": list(self.gross_ci95),
            "net_specific_resistance": self.net,
            "net_std": self.net_std,
            "net_ci95": list(self.net_ci95),
            "mean_power_w": self.mean_power_w,
            "mean_power_std_w": self.mean_power_std_w,
            "mean_speed_mps": self.mean_speed_mps,
            "mean_speed_std_mps": self.mean_speed_std_mps,
            "speed_basis": self.speed_basis,
            "window": self.window.to_dict(),
            "n_samples": self.n_samples,
            "distance_in_window_m": self.distance_m,
            "mass_kg": self.config.mass_kg,
            "basal_power_w": self.config.basal_power_w,
            "uncertainty": {
                "method": self.config.uncertainty,
                "n_batches": self.config.n_batches,
                "seed": cfg["seed"] if self.config.uncertainty == "block-bootstrap" else None,
                "level": "1 sigma (std); ci95 = 95 % interval",
            },
            "synthetic": self.synthetic,
            "source": self.source,
            "warnings": list(self.warnings),
        }

    def to_dataframe(self) -> pd.DataFrame:
        """The log's power and speed over time with an ``in_window`` flag (the plot's data)."""
        return pd.DataFrame(
            {
                "time_s": self.time_s,
                "power_w": self.power_w,
                "speed_mps": self.speed_mps,
                "in_window": self.window.mask(self.time_s),
            }
        )

    def chart_rows(self, name: str = "measured run") -> list[dict[str, Any]]:
        """Gross and net points for :func:`locopower.literature.chart_data` (``user=``).

        Status is ``"measured"``, or ``"estimated"`` with ``[synthetic]`` in the name when the
        log is synthetic.
        """
        common = {"speed_m_s": self.mean_speed_mps, "mass_kg": self.config.mass_kg}
        if self.synthetic:
            name = f"{name} [synthetic]"
        status = "estimated" if self.synthetic else "measured"
        src = f"locopower measure {self.source}" + (" (synthetic log)" if self.synthetic else "")
        return [
            {"name": f"{name} (gross)", "specific_resistance": self.gross,
             "power_basis": "electrical total (battery)", "status": status, "source": src,
             **common},
            {"name": f"{name} (net)", "specific_resistance": self.net,
             "power_basis": f"electrical net of {self.config.basal_power_w:g} W basal power",
             "status": status, "source": src, **common},
        ]  # fmt: skip

    def plot(self, ax: Axes | None = None) -> Axes:
        """Power (left axis) and speed (right axis) over time, the window shaded."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
        w = self.window
        ax.plot(self.time_s, self.power_w, color="tab:red", lw=0.6, label="battery power")
        ax.axvspan(w.start_s, w.end_s, color="0.85", zorder=0, label=f"window ({w.method})")
        ax.hlines(self.mean_power_w, w.start_s, w.end_s, color="darkred", lw=1.5,
                  label=f"mean {self.mean_power_w:.1f} W")  # fmt: skip
        ax.axhline(self.config.basal_power_w, color="darkred", ls=":", lw=1,
                   label=f"basal {self.config.basal_power_w:g} W")  # fmt: skip
        ax.set_xlabel("time [s]")
        ax.set_ylabel("battery power [W]", color="tab:red")
        ax2 = ax.twinx()
        ax2.plot(self.time_s, self.speed_mps, color="tab:blue", lw=0.6, label="speed")
        ax2.hlines(self.mean_speed_mps, w.start_s, w.end_s, color="navy", lw=1.5,
                   label=f"mean {self.mean_speed_mps:.3f} m/s ({self.speed_basis})")  # fmt: skip
        ax2.set_ylabel("speed [m/s]", color="tab:blue")
        ax2.set_ylim(bottom=min(0.0, float(np.nanmin(self.speed_mps))))
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, loc="lower right", fontsize=7)
        tag = " (SYNTHETIC log)" if self.synthetic else ""
        ax.set_title(
            f"gross ε = {self.gross:.3f} ± {self.gross_std:.3f}, net ε = {self.net:.3f} ± "
            f"{self.net_std:.3f}{tag}",
            fontsize=9,
        )
        return ax


#: Plausible ranges for a legged or wheeled robot; outside them a unit mistake is likely.
PLAUSIBLE_GROSS = (1e-3, 100.0)  # a train ~1e-3; the least efficient walking machines ~10-30
PLAUSIBLE_SPEED_MPS = (1e-3, 30.0)
PLAUSIBLE_POWER_PER_KG_W = 500.0


def plausibility_warnings(
    gross: float, power_w: float, speed_mps: float, mass_kg: float
) -> list[str]:
    """Warnings for results that usually mean a unit mistake (the numbers are still returned).

    Parameters
    ----------
    gross
        Gross specific resistance [-].
    power_w, speed_mps, mass_kg
        Window-mean battery power [W], speed [m/s] and the robot's mass [kg].
    """
    out = []
    lo, hi = PLAUSIBLE_GROSS
    if not lo <= gross <= hi:
        out.append(
            f"gross specific resistance {gross:.4g} is outside [{lo:g}, {hi:g}], where vehicles "
            "and robots lie (a train ~0.001, the least efficient walking machines ~10-30): check "
            "the units (current in A, not mA; voltage in V; speed in m/s, not km/h) and --mass-kg."
        )
    lo, hi = PLAUSIBLE_SPEED_MPS
    if not lo <= speed_mps <= hi:
        out.append(
            f"mean speed {speed_mps:.4g} m/s is outside [{lo:g}, {hi:g}] m/s: check that the "
            "speed is in m/s (distance in m, time in s)."
        )
    if power_w / mass_kg > PLAUSIBLE_POWER_PER_KG_W:
        out.append(
            f"mean battery power {power_w:.4g} W is more than {PLAUSIBLE_POWER_PER_KG_W:g} W per "
            f"kg of the {mass_kg:g} kg robot: check the current and voltage units."
        )
    # relative to the robot: a mass in g or a power in mW passes the bounds above
    from locopower.plausibility import LITERATURE_COST_OF_TRANSPORT, relative_checks

    if power_w / mass_kg <= PLAUSIBLE_POWER_PER_KG_W:  # else said above
        out += relative_checks(
            speed_mps=[speed_mps], power_w=[power_w], mass_kg=mass_kg, refuse=False,
            kinds=("power_per_kg",),
        )  # fmt: skip
    lo, hi = LITERATURE_COST_OF_TRANSPORT
    if PLAUSIBLE_GROSS[0] <= gross <= PLAUSIBLE_GROSS[1] and not lo <= gross <= hi:
        out.append(
            f"gross specific resistance (cost of transport) {gross:.3g} is outside the "
            f"walking-robot literature's range {lo:g}-{hi:g}: check --mass-kg (kg, not g) and "
            "the units of speed (m/s) and power (W)."
        )
    return out


def measure_specific_resistance(
    log: MeasurementLog,
    config: MeasurementConfig,
    window: SteadyWindow | tuple[float, float] | None = None,
) -> SpecificResistanceResult:
    """Gross and net specific resistance of a log over its steady window.

    Parameters
    ----------
    log
        A checked log (:func:`~locopower.measurement.log.read_log`).
    config
        Mass, basal power and analysis options.
    window
        Averaging window; ``None`` selects it automatically.

    Raises
    ------
    DataError
        If the requested speed column is missing, no steady window is found, the window's mean
        speed is not positive, or the mean power does not exceed the basal power.
    """
    t, power = log.time_s, log.power_w
    basis, speed_plot = _speed_basis(log, config.speed_source)
    nb = config.n_batches
    min_samples = nb * MIN_SAMPLES_PER_BATCH
    if window is None:
        win = select_steady_window(
            t, power, speed_plot, rolling_s=config.rolling_s, tolerance=config.tolerance
        )
    else:
        win = window if isinstance(window, SteadyWindow) else SteadyWindow(*map(float, window))
    check_window(win, t, min_samples=min_samples)
    idx = np.flatnonzero(win.mask(t))
    tw, pw = t[idx], power[idx]
    motion = log.distance_m[idx] if basis == "distance slope" else log.speed_mps[idx]

    p_mean = _time_mean(tw, pw)
    v_mean = _speed(tw, motion, basis)
    if not v_mean > 0:
        raise DataError(
            f"mean speed over the window {win.start_s:g}:{win.end_s:g} s is {v_mean:g} m/s "
            f"({basis}); specific resistance needs forward motion (> 0 m/s). Check the sign of "
            "the speed/distance column or choose another window."
        )
    if not p_mean > config.basal_power_w:
        raise DataError(
            f"mean battery power {p_mean:.4g} W over the window does not exceed the basal power "
            f"{config.basal_power_w:g} W, so the net specific resistance would be <= 0. Check "
            "--basal-power-w (measured with the legs off the ground) and the current's sign."
        )
    edges = np.linspace(0, idx.size - 1, nb + 1).round().astype(int)
    pb = np.array([_time_mean(tw[a : b + 1], pw[a : b + 1]) for a, b in pairwise(edges)])
    vb = np.array([_speed(tw[a : b + 1], motion[a : b + 1], basis) for a, b in pairwise(edges)])
    mgv = config.mass_kg * config.g_mps2
    gross = float(specific_resistance(p_mean, config.mass_kg, v_mean, g_mps2=config.g_mps2))
    net = (p_mean - config.basal_power_w) / (mgv * v_mean)
    cov = np.cov(np.vstack([pb, vb]), ddof=1) / nb  # covariance of the two window means
    se_p, se_v = float(np.sqrt(cov[0, 0])), float(np.sqrt(cov[1, 1]))
    extra_net_var = (config.basal_power_std_w / (mgv * v_mean)) ** 2
    if config.uncertainty == "batch-means":
        from scipy.stats import t as student_t

        q = float(student_t.ppf(0.975, nb - 1))
        g_std = abs(gross) * np.sqrt(_rel_var(p_mean, v_mean, cov))
        n_var = net**2 * _rel_var(p_mean - config.basal_power_w, v_mean, cov) + extra_net_var
        n_std = float(np.sqrt(n_var))
        g_ci = (gross - q * g_std, gross + q * g_std)
        n_ci = (net - q * n_std, net + q * n_std)
    else:
        rng = np.random.default_rng(config.seed)
        pick = rng.integers(0, nb, size=(config.n_bootstrap, nb))
        p_star, v_star = pb[pick].mean(axis=1), vb[pick].mean(axis=1)
        g_star = p_star / (mgv * v_star)
        b_star = config.basal_power_w + rng.normal(0, 1, config.n_bootstrap) * (
            config.basal_power_std_w
        )
        n_star = (p_star - b_star) / (mgv * v_star)
        g_std, n_std = float(g_star.std(ddof=1)), float(n_star.std(ddof=1))
        g_ci = tuple(float(x) for x in np.percentile(g_star, [2.5, 97.5]))
        n_ci = tuple(float(x) for x in np.percentile(n_star, [2.5, 97.5]))
    dist = v_mean * (tw[-1] - tw[0])
    return SpecificResistanceResult(
        gross=gross,
        gross_std=float(g_std),
        gross_ci95=(float(g_ci[0]), float(g_ci[1])),
        net=float(net),
        net_std=float(n_std),
        net_ci95=(float(n_ci[0]), float(n_ci[1])),
        mean_power_w=float(p_mean),
        mean_power_std_w=se_p,
        mean_speed_mps=float(v_mean),
        mean_speed_std_mps=se_v,
        speed_basis=basis,
        window=win,
        n_samples=int(idx.size),
        distance_m=float(dist),
        config=config,
        synthetic=log.synthetic,
        source=log.source,
        time_s=t,
        power_w=power,
        speed_mps=speed_plot,
        warnings=tuple(plausibility_warnings(gross, float(p_mean), float(v_mean), config.mass_kg)),
    )


def pairwise(edges: NDArray[np.int_]) -> list[tuple[int, int]]:
    """Consecutive ``(start, end)`` index pairs of batch edges (batches share end points)."""
    return [(int(a), int(b)) for a, b in itertools.pairwise(edges)]


def _rel_var(num: float, den: float, cov: FloatArray) -> float:
    """First-order relative variance of ``num / den`` from the covariance of (num, den)."""
    return float(cov[0, 0] / num**2 + cov[1, 1] / den**2 - 2 * cov[0, 1] / (num * den))


def _time_mean(t: FloatArray, x: FloatArray) -> float:
    return float(np.trapezoid(x, t) / (t[-1] - t[0]))


def _speed(t: FloatArray, motion: FloatArray, basis: str) -> float:
    if basis == "distance slope":
        tc = t - t.mean()
        return float(np.dot(tc, motion - motion.mean()) / np.dot(tc, tc))
    return _time_mean(t, motion)


def _speed_basis(log: MeasurementLog, source: SpeedSource) -> tuple[str, FloatArray]:
    """The speed basis and a speed trace for window selection and plotting."""
    use_distance = source == "distance" or (source == "auto" and log.distance_m is not None)
    if use_distance:
        if log.distance_m is None:
            raise DataError(
                "speed_source='distance' but the log has no distance_m column; use "
                "--speed-source velocity or add the travelled distance."
            )
        v = np.gradient(log.distance_m, log.time_s)
        dt = float(np.median(np.diff(log.time_s)))
        k = max(1, round(1.0 / dt))  # 1 s moving average: differentiated distance is noisy
        ones = np.ones(k)
        v = np.convolve(v, ones, mode="same") / np.convolve(np.ones(v.size), ones, mode="same")
        return "distance slope", v
    if log.speed_mps is None:
        raise DataError(
            "speed_source='velocity' but the log has no speed_mps column; use "
            "--speed-source distance or add the measured speed."
        )
    return "mean velocity", log.speed_mps
