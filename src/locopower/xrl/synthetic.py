"""Realistic SYNTHETIC XRL logs from a known model plus noise (labelled synthetic everywhere).

Nothing produced here is measured data. The generator runs the spec's experimental design
(xrl-hexapod.md section 3: every ``f in {0.5, ..., 1.1}`` Hz with every
``t_g in {0, 0.04, 0.1, 0.2, 0.4, 0.5, 0.6}``) on a known *truth*:

- kinematics and power: the published XRL models (sections 4 and 7);
- torque: :data:`~locopower.xrl.torque.SYNTHETIC_XRL_TORQUE`, made-up coefficients (the real
  ones are unpublished) chosen so the raw signals below exist;
- motor (made up): torque constant ``K_t = 0.05`` N m/A, gear ratio 18, resistance 0.3 ohm.

Summary logs (:func:`synthetic_summary`) give per-trial measured speed and radius (truth times
``1 + N(0, pct/100)``) and side power and torque (truth at the true gait, times ``1 + noise``).

Raw logs (:func:`synthetic_raw`) give per-leg time series at ``sample_rate_hz`` over whole cycles.
Angular velocity comes from the Buehler clock of the trial's gait (turning perturbations and
tripod phase included). Each leg carries a third of its side's target torque ``T`` and power
``P``: during stance a half-sine torque bump of mean ``tau_s``, during recirculation a constant
``tau_f >= 0``; current ``I = tau / (K_t * gear)``. ``tau_s`` and ``tau_f`` solve, per leg, ::

    d tau_s + (1 - d) tau_f = T / 3
    d w_s tau_s + (1 - d) w_f tau_f + R/(K_t gear)^2 (d (pi^2/8) tau_s^2 + (1 - d) tau_f^2) = P / 3

so that the raw-log power computation of :func:`locopower.xrl.logs.summarise_raw` returns the
truth up to sampling error (below 1 % at 100 Hz). Sample noise is then added to torque, angular
velocity and current. The inner-side torque below 2.14 m gets extra scatter (the XRL's gait is
unstable there; a fit should exclude that region).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError, DataError
from locopower.outdir import ensure_out_dir
from locopower.xrl.clock import LEGS, LegClock
from locopower.xrl.logs import load_summary, summarise_raw
from locopower.xrl.skid_steer import PhysicsPowerModel
from locopower.xrl.synthetic_design import (
    MAX_REPEATS,
    TRUTHS,
    XRL_FREQUENCIES_HZ,
    XRL_TURN_GAINS,
    ExperimentDesign,
    MotorConstants,
    NoiseSpec,
    SyntheticTruth,
    design_table,
    physics_truth,
)

__all__ = [  # the design records are defined in synthetic_design and kept importable here
    "MAX_RAW_ROWS",
    "MAX_REPEATS",
    "SHIPPED",
    "TRUTHS",
    "XRL_FREQUENCIES_HZ",
    "XRL_TURN_GAINS",
    "ExperimentDesign",
    "MotorConstants",
    "NoiseSpec",
    "SyntheticTruth",
    "design_table",
    "physics_truth",
    "shipped_logs",
    "stance_share_nm",
    "synthetic_raw",
    "synthetic_summary",
    "write_shipped_logs",
    "write_synthetic_logs",
    "write_table",
]

_STANCE_MEAN_SQUARE = np.pi**2 / 8.0  # mean of ((pi/2) sin(pi s))^2 over s in [0, 1]


def _truth_targets(
    table: pd.DataFrame, truth: SyntheticTruth, noise: NoiseSpec, rng: np.random.Generator
) -> pd.DataFrame:
    """Measured speed/radius and side power/torque targets with their noise (one per trial)."""
    n = len(table)
    v, rho = table["true_speed_mps"].to_numpy(), table["true_turn_radius_m"].to_numpy()
    p_i, p_o = truth.power.side_powers_w(v, rho)
    t_i, t_o = truth.torque.side_torques_nm(rho, extrapolate=True)  # inner < 2.14 m: see below
    e = rng.standard_normal((6, n))
    unstable = np.where(rho < noise.unstable_inner_radius_m, noise.unstable_inner_factor, 1.0)
    out = table.copy()
    out["speed_mps"] = v * (1 + noise.speed_pct / 100 * e[0])
    out["turn_radius_m"] = np.where(
        np.isinf(rho), np.inf, rho * (1 + noise.radius_pct / 100 * e[1])
    )
    out["power_inner_w"] = p_i * (1 + noise.power_pct / 100 * e[2])
    out["power_outer_w"] = p_o * (1 + noise.power_pct / 100 * e[3])
    out["torque_inner_nm"] = t_i * (1 + unstable * noise.torque_pct / 100 * e[4])
    out["torque_outer_nm"] = t_o * (1 + noise.torque_pct / 100 * e[5])
    return out


def _label(kind: str, seed: int, noise: NoiseSpec, truth: SyntheticTruth | None = None) -> str:
    level = "noise-free" if noise == NoiseSpec.none() else "noisy"
    source = (
        "the skid-steer physics model with made-up parameters"
        if truth is not None and isinstance(truth.power, PhysicsPowerModel)
        else "the published XRL models and made-up torque/motor constants"
    )
    return (
        f"SYNTHETIC XRL {kind} logs from locopower.xrl.synthetic (seed={seed}, {level}); "
        f"generated from {source}, NOT measured data"
    )


def synthetic_summary(
    truth: SyntheticTruth | None = None,
    design: ExperimentDesign | None = None,
    noise: NoiseSpec | None = None,
    seed: int = 0,
) -> pd.DataFrame:
    """Synthetic per-trial summary table (the columns :func:`~locopower.xrl.logs.load_summary`
    reads, plus ``true_speed_mps`` and ``true_turn_radius_m``); ``attrs["synthetic"] = True``."""
    truth, design, noise = (
        truth or SyntheticTruth(),
        design or ExperimentDesign(),
        noise or NoiseSpec(),
    )
    rng = np.random.default_rng(seed)
    out = _truth_targets(design_table(design, truth), truth, noise, rng)
    cols = [
        "trial",
        "f_hz",
        "turn_gain",
        "turn_direction",
        "speed_mps",
        "turn_radius_m",
        "power_inner_w",
        "power_outer_w",
        "torque_inner_nm",
        "torque_outer_nm",
        "true_speed_mps",
        "true_turn_radius_m",
    ]
    out = out[cols]
    out.attrs = {"synthetic": True, "label": _label("summary", seed, noise, truth), "seed": seed}
    return out


def stance_share_nm(
    torque_nm: float, power_w: float, clock: LegClock, amps_per_nm: float, resistance_ohm: float
) -> float:
    """Stance part ``x = d tau_s`` [N m] of a leg's mean torque that yields its mean power.

    Solves the two equations of the module docstring for the largest ``x`` in
    ``[0, torque_nm]``; raises :class:`ConfigError` when no non-negative profile exists.
    """
    d, ws, wf = clock.duty_factor, clock.stance_velocity_radps, clock.recirculation_velocity_radps
    k = resistance_ohm * amps_per_nm**2
    T, P = torque_nm, power_w
    qa = k * (_STANCE_MEAN_SQUARE / d + 1.0 / (1.0 - d))
    qb = (ws - wf) - 2.0 * k * T / (1.0 - d)
    qc = wf * T + k * T**2 / (1.0 - d) - P
    if qa == 0:
        roots = [-qc / qb]
    else:
        disc = qb**2 - 4 * qa * qc
        roots = [] if disc < 0 else [(-qb + s * np.sqrt(disc)) / (2 * qa) for s in (1, -1)]
    tol = 1e-12 * max(T, 1.0)
    ok = [min(max(x, 0.0), T) for x in roots if -tol <= x <= T + tol]
    if T <= 0 or not ok:
        raise ConfigError(
            f"synthetic truth is infeasible: no leg torque profile >= 0 gives mean torque "
            f"{T:.4g} N m and mean power {P:.4g} W at f={clock.frequency_hz:g} Hz; choose torque "
            "and power models (or motor constants) that are physically consistent."
        )
    return max(ok)


#: Most sample rows :func:`synthetic_raw` builds (about 0.5 GB in memory).
MAX_RAW_ROWS = 10_000_000


def synthetic_raw(
    truth: SyntheticTruth | None = None,
    design: ExperimentDesign | None = None,
    noise: NoiseSpec | None = None,
    seed: int = 0,
    *,
    sample_rate_hz: float = 100.0,
    cycles: int = 3,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Synthetic raw logs: a trials table and a long samples table (one row per time and leg).

    Each trial lasts ``cycles`` whole gait cycles sampled at ``sample_rate_hz``. The motor
    resistance to pass to :func:`~locopower.xrl.logs.summarise_raw` is
    ``truth.motor.resistance_ohm`` (also in ``attrs["resistance_ohm"]``).
    """
    truth, design, noise = (
        truth or SyntheticTruth(),
        design or ExperimentDesign(),
        noise or NoiseSpec(),
    )
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise ConfigError(
            f"sample_rate_hz={sample_rate_hz:g} Hz must be a finite rate > 0 Hz (e.g. 100)."
        )
    if not (isinstance(cycles, int | np.integer) and cycles >= 1):
        raise ConfigError(f"cycles={cycles!r} must be a whole number of gait cycles >= 1.")
    rng = np.random.default_rng(seed)
    trials = _truth_targets(design_table(design, truth), truth, noise, rng)
    n_rows = len(LEGS) * float(np.sum(np.ceil(cycles / trials["f_hz"] * sample_rate_hz)))
    if n_rows > MAX_RAW_ROWS:
        raise ConfigError(
            f"sample_rate_hz={sample_rate_hz:g} Hz with cycles={cycles} would write {n_rows:.3g} "
            f"sample rows, more than the limit of {MAX_RAW_ROWS:.0e} rows; lower the sample "
            "rate (CLI: --sample-rate-hz), the cycles (--cycles) or the repeats (--repeats)."
        )
    motor = truth.motor
    frames = []
    for _, tr in trials.iterrows():
        gait = truth.gait(tr["f_hz"], tr["turn_gain"], tr["turn_direction"])
        n = int(np.ceil(cycles / tr["f_hz"] * sample_rate_hz - 1e-9))
        t = np.arange(n) / sample_rate_hz
        for leg in LEGS:
            clock = gait.leg_clock(leg)
            side = gait.side_of(leg)
            T, P = tr[f"torque_{side}_nm"] / 3.0, tr[f"power_{side}_w"] / 3.0
            x = stance_share_nm(T, P, clock, motor.amps_per_leg_nm, motor.resistance_ohm)
            _, s = clock.phase(t)
            d = clock.duty_factor
            stance = s < d
            bump = 0.5 * np.pi * np.sin(np.pi * np.clip(s / d, 0.0, 1.0))
            tau = np.where(stance, (x / d) * bump, (T - x) / (1.0 - d))
            w = clock.angular_velocity_radps(t)
            cur = tau * motor.amps_per_leg_nm
            e = rng.standard_normal((3, n))
            frames.append(
                pd.DataFrame(
                    {
                        "trial": int(tr["trial"]),
                        "time_s": t,
                        "leg": leg,
                        "torque_nm": tau + noise.torque_sample_nm * e[0],
                        "angular_velocity_radps": w + noise.angular_velocity_sample_radps * e[1],
                        "current_a": cur + noise.current_sample_a * e[2],
                    }
                )
            )
    samples = pd.concat(frames, ignore_index=True)
    trials_out = trials[
        ["trial", "f_hz", "turn_gain", "turn_direction", "speed_mps", "turn_radius_m"]
    ].copy()
    attrs = {
        "synthetic": True,
        "label": _label("raw", seed, noise, truth),
        "seed": seed,
        "resistance_ohm": motor.resistance_ohm,
    }
    trials_out.attrs, samples.attrs = dict(attrs), dict(attrs)
    return trials_out, samples


def write_table(df: pd.DataFrame, path: str | Path, *, float32: bool = False) -> Path:
    """Write ``df`` as CSV (label as a ``#`` first line) or Parquet (label in the metadata)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    p = Path(path)
    label = str(df.attrs.get("label", ""))
    if p.suffix.lower() == ".csv":
        with p.open("w") as fh:
            if label:
                fh.write(f"# {label}\n")
            df.to_csv(fh, index=False, float_format="%.10g")
    elif p.suffix.lower() in (".parquet", ".pq"):
        data = (
            df.astype({c: "float32" for c in df.columns if df[c].dtype == float}) if float32 else df
        )
        table = pa.Table.from_pandas(data, preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[b"locopower.synthetic"] = b"true" if df.attrs.get("synthetic") else b"false"
        meta[b"locopower.label"] = label.encode()
        pq.write_table(table.replace_schema_metadata(meta), p, compression="zstd")
    else:
        raise ConfigError(f"cannot write {str(p)!r}: use a .csv or .parquet file name.")
    return p


def write_synthetic_logs(
    out_dir: str | Path,
    kind: str = "summary",
    fmt: str = "csv",
    *,
    seed: int = 0,
    noise: NoiseSpec | None = None,
    design: ExperimentDesign | None = None,
    truth: SyntheticTruth | None = None,
    sample_rate_hz: float = 100.0,
    cycles: int = 3,
    float32: bool = False,
) -> dict[str, Any]:
    """Write synthetic logs and the truth model into ``out_dir``; returns the written paths.

    ``kind`` is ``"summary"`` (``xrl_synthetic_summary.<fmt>``) or ``"raw"``
    (``xrl_synthetic_trials.<fmt>`` and ``xrl_synthetic_samples.<fmt>``); the truth goes to
    ``xrl_synthetic_truth.json`` (an :class:`XrlModel` file with the torque model).
    """
    if kind not in ("summary", "raw"):
        raise ConfigError(f"kind={kind!r} must be 'summary' or 'raw'.")
    if fmt not in ("csv", "parquet"):
        raise ConfigError(f"fmt={fmt!r} must be 'csv' or 'parquet'.")
    truth = truth or SyntheticTruth()
    paths: dict[str, Any] = {}
    if kind == "summary":
        df = synthetic_summary(truth, design, noise, seed)
        _check_fit_accepts(lambda: load_summary(df), noise)
        out = ensure_out_dir(out_dir, option="CLI: --out")
        paths["summary"] = write_table(df, out / f"xrl_synthetic_summary.{fmt}", float32=float32)
    else:
        trials, samples = synthetic_raw(
            truth, design, noise, seed, sample_rate_hz=sample_rate_hz, cycles=cycles
        )
        resistance = truth.motor.resistance_ohm
        _check_fit_accepts(lambda: load_summary(summarise_raw(trials, samples, resistance)), noise)
        out = ensure_out_dir(out_dir, option="CLI: --out")
        paths["trials"] = write_table(trials, out / f"xrl_synthetic_trials.{fmt}", float32=float32)
        paths["samples"] = write_table(
            samples, out / f"xrl_synthetic_samples.{fmt}", float32=float32
        )
        paths["resistance_ohm"] = truth.motor.resistance_ohm
    paths["truth"] = truth.model().save(out / "xrl_synthetic_truth.json")
    return paths


def _check_fit_accepts(read: Any, noise: NoiseSpec | None) -> None:
    """Refuse, before anything is written, logs that ``locopower fit`` would refuse: the
    generated tables go through fit's own readers (negative speeds or powers from a huge
    noise scale, raw logs sampled too coarsely for whole-cycle means, ...)."""
    try:
        read()
    except DataError as exc:
        raise ConfigError(
            f"these synthetic logs would be refused by `locopower fit` ({exc}); nothing was "
            "written. Lower the noise (--noise-scale) or raise the sample rate "
            "(--sample-rate-hz)."
        ) from None


#: How the shipped files in ``locopower/data`` were generated (see :func:`write_shipped_logs`).
SHIPPED = {
    "summary": {"kind": "summary", "fmt": "csv", "seed": 0},
    "raw": {
        "kind": "raw",
        "fmt": "parquet",
        "seed": 0,
        "sample_rate_hz": 100.0,
        "cycles": 2,
        "float32": True,
    },
}


def shipped_logs() -> dict[str, Path]:
    """Paths of the SYNTHETIC logs shipped with locopower (``summary``, ``trials``,
    ``samples``, ``truth``); the raw set's motor resistance is 0.3 ohm."""
    from importlib.resources import files

    root = Path(str(files("locopower") / "data"))
    return {
        "summary": root / "xrl_synthetic_summary.csv",
        "trials": root / "xrl_synthetic_trials.parquet",
        "samples": root / "xrl_synthetic_samples.parquet",
        "truth": root / "xrl_synthetic_truth.json",
    }


def write_shipped_logs(out_dir: str | Path) -> dict[str, Any]:
    """Regenerate the shipped synthetic logs into ``out_dir`` (identical files)."""
    paths: dict[str, Any] = {}
    for spec in SHIPPED.values():
        opts = dict(spec)
        paths.update(write_synthetic_logs(out_dir, opts.pop("kind"), opts.pop("fmt"), **opts))
    return paths
