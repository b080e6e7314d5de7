"""Power levels, specific resistances and steady-state detection of a simulated run.

Three power levels (spec section 4), each time-averaged over the same whole number of gait
periods:

* ``P_wh``: mechanical power dissipated at the wheel-floor contacts, the rolling resistance
  ``sum |tau_wh omega_wh|`` plus the friction work of sliding ``-sum F_xy . v_c`` with ``F`` the
  floor's force on each tyre (contact sensor) and ``v_c`` the tyre's contact-point velocity
  (hub velocity plus the spin's ``r omega (z x a)``): the sideways slip along the axles,
  ``F_n V_n``, and any slip along the rolling direction;
* ``P_j = sum_joints max(tau_j omega_j, 0)``: joint mechanical power, negative power not
  recovered;
* ``P_e = sum_joints V_a i_a``: electrical power of the DC motor model
  (:mod:`locopower.sim.motor`), negative power counted or clipped.

The joint torque ``tau_j`` is the servo's actuator torque (sensor ``tau_<joint>``, MuJoCo's
``jointactuatorfrc``), which includes the torque that accelerates the reflected rotor inertia
(joint armature); ``omega_j`` is the joint speed.

``epsilon = P / (m g V)`` via :func:`locopower.energetics.specific_resistance`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from locopower.energetics import specific_resistance


@dataclass(frozen=True)
class SteadyWindow:
    """Averaging window of whole gait periods and the steady-state verdict.

    Attributes
    ----------
    start_s, end_s
        Window bounds [s].
    n_periods
        Whole periods in the window.
    cycle_speeds_mps
        Mean forward speed of every whole period of the run [m/s], shape (n_cycles,).
    steady
        True when the window holds at least ``min_periods`` periods and the mean speeds of its
        first and second halves differ by at most ``max(tol_rel * |v|, tol_abs)``.
    drift_mps
        Second-half minus first-half mean speed of the window [m/s].
    """

    start_s: float
    end_s: float
    n_periods: int
    cycle_speeds_mps: NDArray[np.float64]
    steady: bool
    drift_mps: float


def steady_window(
    t_s: NDArray[np.float64],
    x_m: NDArray[np.float64],
    period_s: float,
    *,
    settle_s: float = 0.0,
    min_periods: int = 4,
    tol_rel: float = 0.02,
    tol_abs: float = 0.003,
) -> SteadyWindow:
    """Choose the averaging window and decide whether the run reached a steady speed.

    The run after ``settle_s`` is cut into whole gait periods counted back from its end; the
    window is the last half of them (at least ``min(min_periods, n)``). Averaging whole periods
    removes the periodic ripple of the gait.

    Parameters
    ----------
    t_s, x_m
        Sample times [s] and forward position of the body [m], shape (n,), increasing time.
    period_s
        Gait period [s].
    settle_s
        Time excluded from the start (warm-up) [s].
    min_periods, tol_rel, tol_abs
        Steady-state rule (see :class:`SteadyWindow`).
    """
    t_end = float(t_s[-1])
    t0 = max(float(t_s[0]), settle_s)
    n_cycles = math.floor((t_end - t0) / period_s + 1e-9)
    if n_cycles < 1:
        return SteadyWindow(t0, t_end, 0, np.zeros(0), False, math.nan)
    bounds = t_end - period_s * np.arange(n_cycles, -1, -1)
    xb = np.interp(bounds, t_s, x_m)
    cycle_v = np.diff(xb) / period_s
    n_win = max(min(min_periods, n_cycles), n_cycles // 2)
    win = cycle_v[-n_win:]
    half = n_win // 2
    if half >= 1:
        drift = float(win[n_win - half :].mean() - win[:half].mean())
    else:
        drift = math.nan
    v = float(win.mean())
    steady = (
        n_win >= min_periods
        and math.isfinite(drift)
        and abs(drift) <= max(tol_rel * abs(v), tol_abs)
    )
    return SteadyWindow(
        start_s=float(bounds[-n_win - 1]),
        end_s=t_end,
        n_periods=n_win,
        cycle_speeds_mps=cycle_v,
        steady=bool(steady),
        drift_mps=drift,
    )


def positive_joint_power_w(torque_nm: NDArray, speed_radps: NDArray) -> NDArray[np.float64]:
    """``sum_joints max(tau omega, 0)`` per sample [W]; inputs shape (n, n_joints)."""
    return np.maximum(torque_nm * speed_radps, 0.0).sum(axis=-1)


def specific_resistances(
    powers_w: dict[str, float], mass_kg: float, speed_mps: float
) -> dict[str, float]:
    """``epsilon = P / (m g V)`` of each power; NaN when the robot does not move forward.

    Parameters
    ----------
    powers_w
        Mean powers [W] keyed by level (``"wh"``, ``"j"``, ``"e"``).
    mass_kg, speed_mps
        Robot mass [kg] and mean forward speed [m/s].

    Returns
    -------
    dict
        ``{"eps_<level>": value}``, dimensionless.
    """
    out: dict[str, float] = {}
    for level, p in powers_w.items():
        if speed_mps > 0 and math.isfinite(speed_mps):
            out[f"eps_{level}"] = float(specific_resistance(p, mass_kg, speed_mps))
        else:
            out[f"eps_{level}"] = math.nan
    return out
