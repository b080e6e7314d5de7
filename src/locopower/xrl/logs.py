"""Reading a robot's logs: per-trial summary tables or raw time series (CSV or Parquet).

Two inputs are accepted (column names are case-insensitive; the aliases in :data:`ALIASES` are
recognised):

1. a **summary table**, one row per trial: ``f_hz, turn_gain, speed_mps, turn_radius_m`` and,
   where available, ``power_inner_w, power_outer_w, torque_inner_nm, torque_outer_nm``; optional
   ``trial`` and ``turn_direction`` (``left``/``right``, default ``left``);
2. **raw time series**: a trials table ``trial, f_hz, turn_gain, speed_mps, turn_radius_m``
   (optional ``turn_direction``) and a samples table ``trial, time_s, leg, torque_nm,
   angular_velocity_radps, current_a`` plus the motor resistance. :func:`summarise_raw` turns them
   into a summary table (xrl-hexapod.md sections 5-6), using whole gait cycles only.

A straight trial has ``turn_radius_m`` empty, ``inf`` or ``straight``; it is stored as ``inf``.
Every problem raises :class:`~locopower.errors.DataError` naming the table, column and fix.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from locopower.errors import DataError
from locopower.xrl.clock import LEGS, inner_legs

#: canonical column -> accepted aliases (compared case-insensitively, spaces as underscores)
ALIASES: dict[str, tuple[str, ...]] = {
    "trial": ("trial", "trial_id", "run", "run_id", "experiment"),
    "f_hz": ("f_hz", "frequency_hz", "freq_hz", "gait_frequency_hz", "f", "frequency"),
    "turn_gain": ("turn_gain", "t_g", "tg", "gain"),
    "speed_mps": ("speed_mps", "v_mps", "velocity_mps", "forward_speed_mps", "speed", "v"),
    "turn_radius_m": ("turn_radius_m", "radius_m", "rho_m", "turn_radius", "radius", "rho"),
    "turn_direction": ("turn_direction", "direction", "turn_dir"),
    "power_inner_w": ("power_inner_w", "p_inner_w", "inner_power_w", "p_i_w", "p_i"),
    "power_outer_w": ("power_outer_w", "p_outer_w", "outer_power_w", "p_o_w", "p_o"),
    "torque_inner_nm": ("torque_inner_nm", "tau_inner_nm", "inner_torque_nm", "tau_i_nm", "tau_i"),
    "torque_outer_nm": ("torque_outer_nm", "tau_outer_nm", "outer_torque_nm", "tau_o_nm", "tau_o"),
    "time_s": ("time_s", "t_s", "time", "t", "timestamp_s"),
    "leg": ("leg", "leg_id", "leg_index", "motor"),
    "torque_nm": ("torque_nm", "tau_nm", "torque", "tau"),
    "angular_velocity_radps": (
        "angular_velocity_radps",
        "omega_radps",
        "w_radps",
        "angular_velocity",
        "omega",
        "w",
    ),
    "current_a": ("current_a", "i_a", "current", "motor_current_a"),
}

SUMMARY_REQUIRED = ("f_hz", "turn_gain", "speed_mps", "turn_radius_m")
SUMMARY_OPTIONAL = (
    "trial",
    "turn_direction",
    "power_inner_w",
    "power_outer_w",
    "torque_inner_nm",
    "torque_outer_nm",
)
TRIALS_REQUIRED = ("trial", "f_hz", "turn_gain", "speed_mps", "turn_radius_m")
SAMPLES_REQUIRED = ("trial", "time_s", "leg", "torque_nm", "angular_velocity_radps", "current_a")
SYNTHETIC_LABEL = "SYNTHETIC"
STRAIGHT_WORDS = ("", "inf", "+inf", "infinity", "straight", "nan", "none")


def read_table(source: str | Path | pd.DataFrame, what: str = "table") -> pd.DataFrame:
    """Read a CSV (``#`` comment lines allowed) or Parquet file, or copy a DataFrame.

    Files labelled synthetic (a ``# SYNTHETIC ...`` first line, or Parquet metadata key
    ``locopower.synthetic``) get ``df.attrs["synthetic"] = True``.
    """
    if isinstance(source, pd.DataFrame):
        df = source.copy()
        df.attrs = dict(source.attrs)
        return df
    from locopower.fileio import read_table as read

    # words such as "inf" or "straight" stay text: _radius gives them their meaning
    return read(source, f"{what} file", keep_default_na=False)


def _key(name: str) -> str:
    return str(name).strip().lower().replace(" ", "_").replace("-", "_")


def normalise_columns(
    df: pd.DataFrame, required: tuple[str, ...], optional: tuple[str, ...], what: str
) -> pd.DataFrame:
    """Rename aliased columns to their canonical names; raise naming the first missing one.

    Columns not in ``required`` or ``optional`` are dropped.
    """
    found = {_key(c): c for c in df.columns}
    rename: dict[str, str] = {}
    for canon in (*required, *optional):
        for alias in ALIASES[canon]:
            if alias in found and found[alias] not in rename:
                rename[found[alias]] = canon
                break
        else:
            if canon in required:
                raise DataError(
                    f"{what} is missing column {canon!r} (accepted names: "
                    f"{', '.join(ALIASES[canon])}); found columns: "
                    f"{', '.join(map(str, df.columns)) or 'none'}."
                )
    out = df[list(rename)].rename(columns=rename)
    # which input column became which quantity (composed over repeated normalisation)
    before = df.attrs.get("columns", {})
    out.attrs = {
        **df.attrs,
        "columns": {canon: before.get(str(col), str(col)) for col, canon in rename.items()},
    }
    return out


def _numeric(df: pd.DataFrame, col: str, what: str) -> pd.Series:
    values = pd.to_numeric(df[col], errors="coerce")
    bad = values.isna() & df[col].notna()
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise DataError(f"{what}: column {col!r} row {i} holds {df[col].iloc[i]!r}, not a number.")
    return values.astype(float)


def _radius(df: pd.DataFrame, what: str) -> pd.Series:
    raw = df["turn_radius_m"]
    text = raw.astype(str).str.strip().str.lower()
    straight = raw.isna() | text.isin(STRAIGHT_WORDS)
    values = pd.to_numeric(raw.where(~straight), errors="coerce")
    bad = values.isna() & ~straight
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise DataError(
            f"{what}: turn_radius_m row {i} holds {raw.iloc[i]!r}; expected a radius in m, or "
            "empty / 'inf' for a straight trial."
        )
    values = values.where(~straight, np.inf).astype(float)
    if (values <= 0).any():
        i = int(np.flatnonzero((values <= 0).to_numpy())[0])
        raise DataError(
            f"{what}: turn_radius_m={values.iloc[i]:g} m in row {i} must be > 0; give the turn "
            "direction in a turn_direction column (left/right) instead of a sign."
        )
    return values


def _validate_trial_columns(df: pd.DataFrame, what: str) -> pd.DataFrame:
    out = df.copy()
    for col in ("f_hz", "turn_gain", "speed_mps"):
        out[col] = _numeric(out, col, what)
    checks = (
        ("f_hz", out["f_hz"] > 0, "a gait frequency > 0 Hz"),
        ("turn_gain", out["turn_gain"] >= 0, "a turn gain >= 0 (direction in turn_direction)"),
        ("speed_mps", out["speed_mps"] > 0, "a forward speed > 0 m/s"),
    )
    for col, ok, expected in checks:
        bad = ~(ok & np.isfinite(out[col]))
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise DataError(f"{what}: {col}={out[col].iloc[i]:g} in row {i}; expected {expected}.")
    out["turn_radius_m"] = _radius(out, what)
    if "turn_direction" in out:
        d = out["turn_direction"].fillna("left").astype(str).str.strip().str.lower()
        bad = ~d.isin(("left", "right"))
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise DataError(
                f"{what}: turn_direction={out['turn_direction'].iloc[i]!r} in row {i}; expected "
                "'left' or 'right'."
            )
        out["turn_direction"] = d
    else:
        out["turn_direction"] = "left"
    if len(out) == 0:
        raise DataError(f"{what} has no rows.")
    return out


def load_summary(source: str | Path | pd.DataFrame) -> pd.DataFrame:
    """Read and validate a per-trial summary table.

    Returns
    -------
    DataFrame
        Canonical columns ``trial, f_hz, turn_gain, speed_mps, turn_radius_m (inf = straight),
        turn_direction`` and whichever of the power/torque columns are present. Power and torque
        columns come in inner/outer pairs: one without the other raises.
    """
    what = "summary table"
    df = normalise_columns(read_table(source, what), SUMMARY_REQUIRED, SUMMARY_OPTIONAL, what)
    out = _validate_trial_columns(df, what)
    for a, b in (("power_inner_w", "power_outer_w"), ("torque_inner_nm", "torque_outer_nm")):
        if (a in out) != (b in out):
            have, miss = (a, b) if a in out else (b, a)
            raise DataError(f"{what} has column {have!r} but is missing column {miss!r}.")
        for col in (a, b):
            if col in out:
                out[col] = _numeric(out, col, what)
                if not np.isfinite(out[col]).all():
                    i = int(np.flatnonzero(~np.isfinite(out[col].to_numpy()))[0])
                    raise DataError(f"{what}: {col} is missing or not finite in row {i}.")
    _check_plausible_columns(out, what)
    if "trial" not in out:
        out.insert(0, "trial", np.arange(len(out)))
    out = out.reset_index(drop=True)
    out.attrs = dict(df.attrs)
    return out


def _check_plausible_columns(out: pd.DataFrame, what: str) -> None:
    """Refuse values no robot can have (see :mod:`locopower.plausibility`: checked where the
    data enters, so a unit mistake is named with its column and row)."""
    from locopower.plausibility import MAX_POWER_W, MAX_SPEED_MPS, MAX_TORQUE_NM, check_plausible

    limits = {
        "speed_mps": (MAX_SPEED_MPS, "m/s"),
        "f_hz": (1e3, "Hz"),
        "power_inner_w": (MAX_POWER_W, "W"),
        "power_outer_w": (MAX_POWER_W, "W"),
        "torque_inner_nm": (MAX_TORQUE_NM, "N m"),
        "torque_outer_nm": (MAX_TORQUE_NM, "N m"),
    }
    for col, (limit, unit) in limits.items():
        if col in out:
            values = out[col].to_numpy(dtype=float)
            bad = np.flatnonzero(np.abs(values) > limit)
            where = f"{what} row {int(bad[0])}" if bad.size else what
            check_plausible(col, values, limit, unit, where=where)


#: Fewest samples per gait cycle :func:`summarise_raw` accepts: coarser logs alias the Buehler
#: clock's fast and slow phases (5 Hz logs of 1.1 Hz gaits bias the fitted b(rho) by orders of
#: magnitude; 10 Hz logs, about 9 per cycle, fit within noise).
MIN_SAMPLES_PER_CYCLE = 8


def _whole_cycle_mean(t: np.ndarray, y: np.ndarray, t0: float, t1: float) -> float:
    """Sample-and-hold time average of ``y`` over ``[t0, t1)`` (each sample holds to the next)."""
    keep = (t >= t0) & (t < t1)
    tk, yk = t[keep], y[keep]
    dt = np.diff(np.append(tk, t1))
    return float(np.sum(yk * dt) / (t1 - t0))


def summarise_raw(
    trials: str | Path | pd.DataFrame,
    samples: str | Path | pd.DataFrame,
    resistance_ohm: float,
) -> pd.DataFrame:
    """Per-trial side power and torque from raw time series, over whole gait cycles only.

    For each trial with cycle time ``t_c = 1 / f_hz``, the window is ``[t0, t0 + n t_c)`` with
    ``t0`` the latest first-sample time over the six legs and ``n`` the number of whole cycles
    every leg's log
    covers (a sample covers the interval to the next sample; the last one its median spacing).
    Per leg ``j`` the window average (sample-and-hold) of ``|tau_j w_j| + I_j^2 R`` and of
    ``tau_j`` is taken; sides sum their three legs (xrl-hexapod.md sections 5-6)::

        P_side = sum_j mean(|tau_j * w_j| + I_j^2 * R),   tau_side = sum_j mean(tau_j)

    Inner legs are 1-3 for a left turn (the default) and 4-6 for a right turn.

    Parameters
    ----------
    trials
        Trials table (see module docstring).
    samples
        Samples table, long format: one row per trial, time and leg (1-6).
    resistance_ohm
        Motor phase-to-phase resistance ``R`` [ohm], >= 0.

    Returns
    -------
    DataFrame
        A summary table (as :func:`load_summary` returns) with power and torque columns plus
        ``n_cycles`` and ``window_s``.
    """
    if not (np.isfinite(resistance_ohm) and resistance_ohm >= 0):
        raise DataError(f"resistance_ohm={resistance_ohm!r} must be a finite value >= 0 ohm.")
    tw, sw = "trials table", "samples table"
    tr_raw = read_table(trials, tw)
    tr = _validate_trial_columns(
        normalise_columns(tr_raw, TRIALS_REQUIRED, ("turn_direction",), tw), tw
    )
    sm_raw = read_table(samples, sw)
    sm = normalise_columns(sm_raw, SAMPLES_REQUIRED, (), sw)
    for col in ("time_s", "leg", "torque_nm", "angular_velocity_radps", "current_a"):
        sm[col] = _numeric(sm, col, sw)
        if not np.isfinite(sm[col]).all():
            i = int(np.flatnonzero(~np.isfinite(sm[col].to_numpy()))[0])
            raise DataError(f"{sw}: {col} is missing or not finite in row {i}.")
    bad_leg = ~sm["leg"].isin(LEGS)
    if bad_leg.any():
        i = int(np.flatnonzero(bad_leg.to_numpy())[0])
        raise DataError(f"{sw}: leg={sm['leg'].iloc[i]:g} in row {i}; legs are numbered 1-6.")
    if tr["trial"].duplicated().any():
        dup = tr["trial"][tr["trial"].duplicated()].iloc[0]
        raise DataError(f"{tw}: trial {str(dup)!r} appears more than once.")
    tr_ids, sm_ids = set(tr["trial"].astype(str)), set(sm["trial"].astype(str))
    if missing := sorted(tr_ids - sm_ids):
        raise DataError(f"{sw} has no samples for trial {missing[0]!r} listed in the {tw}.")
    if extra := sorted(sm_ids - tr_ids):
        raise DataError(f"{sw} has samples for trial {extra[0]!r}, which the {tw} does not list.")

    sm = sm.assign(_trial=sm["trial"].astype(str), leg=sm["leg"].astype(int))
    groups = dict(tuple(sm.groupby("_trial", sort=False)))
    rows = []
    for _, trial in tr.iterrows():
        tid = str(trial["trial"])
        g = groups[tid]
        cycle_s = 1.0 / trial["f_hz"]
        legs = dict(tuple(g.groupby("leg")))
        if missing_legs := [leg for leg in LEGS if leg not in legs]:
            raise DataError(f"{sw}: trial {tid!r} has no samples for leg {missing_legs[0]}.")
        series = {}
        ends = []
        for leg in LEGS:
            d = legs[leg].sort_values("time_s", kind="stable")
            t = d["time_s"].to_numpy()
            if t.size < 2 or np.any(np.diff(t) <= 0):
                raise DataError(
                    f"{sw}: trial {tid!r} leg {leg} needs >= 2 samples with strictly increasing "
                    "time_s (duplicate or unsorted times found)."
                )
            step = float(np.median(np.diff(t)))
            gaps = np.flatnonzero(np.diff(t) > 5.0 * step)
            if gaps.size:
                raise DataError(
                    f"{sw}: trial {tid!r} leg {leg} has a gap in time_s from {t[gaps[0]]:.4g} s "
                    f"to {t[gaps[0] + 1]:.4g} s (median spacing {step:.3g} s); split the trial "
                    "at the gap or drop it."
                )
            if step > cycle_s / MIN_SAMPLES_PER_CYCLE:
                raise DataError(
                    f"{sw}: trial {tid!r} leg {leg} is sampled every {step:.3g} s, only "
                    f"{cycle_s / step:.3g} samples per gait cycle ({cycle_s:.3g} s at "
                    f"f_hz={trial['f_hz']:g}); whole-cycle power needs >= "
                    f"{MIN_SAMPLES_PER_CYCLE} per cycle, so log at >= "
                    f"{MIN_SAMPLES_PER_CYCLE / cycle_s:.3g} Hz."
                )
            ends.append(t[-1] + step)
            series[leg] = d
        t0 = max(float(s["time_s"].iloc[0]) for s in series.values())
        n_cycles = int(np.floor((min(ends) - t0) / cycle_s + 1e-9))
        if n_cycles < 1:
            raise DataError(
                f"{sw}: trial {tid!r} covers {min(ends) - t0:.3g} s, less than one gait cycle "
                f"({cycle_s:.3g} s at f_hz={trial['f_hz']:g}); log at least one whole cycle."
            )
        t1 = t0 + n_cycles * cycle_s
        inner = set(inner_legs(trial["turn_direction"]))
        acc = {
            "power_inner_w": 0.0,
            "power_outer_w": 0.0,
            "torque_inner_nm": 0.0,
            "torque_outer_nm": 0.0,
        }
        for leg, d in series.items():
            t = d["time_s"].to_numpy()
            tau = d["torque_nm"].to_numpy()
            w = d["angular_velocity_radps"].to_numpy()
            cur = d["current_a"].to_numpy()
            side = "inner" if leg in inner else "outer"
            acc[f"power_{side}_w"] += _whole_cycle_mean(
                t, np.abs(tau * w) + cur**2 * resistance_ohm, t0, t1
            )
            acc[f"torque_{side}_nm"] += _whole_cycle_mean(t, tau, t0, t1)
        rows.append({**trial.to_dict(), **acc, "n_cycles": n_cycles, "window_s": t1 - t0})
    out = pd.DataFrame(rows)
    out.attrs = {
        "synthetic": bool(tr_raw.attrs.get("synthetic") or sm_raw.attrs.get("synthetic")),
        "source": " + ".join(
            (tr_raw.attrs.get("source", "trials"), sm_raw.attrs.get("source", "samples"))
        ),
        "label": tr_raw.attrs.get("label", ""),
        "resistance_ohm": float(resistance_ohm),
    }
    return out
