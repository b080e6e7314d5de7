"""Physical plausibility: the envelope of numbers that can describe a robot at all.

Validity ranges (``OutOfValidityRangeError``) say where a *model* was fitted or validated;
``--extrapolate`` lifts them on purpose. Plausibility is different: a speed of 1e30 m/s or a
power of 1e30 W describes no robot, extrapolated or not, and is refused whatever the options.

Where it is checked, and why there:

- **where data enters** (``fit``'s log tables in :mod:`locopower.xrl.logs`, ``chart``'s robot
  tables in :mod:`locopower.literature.dataset`): a unit mistake or junk file is caught at its
  source, with the file, column and row named, before it becomes a model or a figure;
- **where a model is evaluated** (:meth:`locopower.xrl.power_model.PowerModel.side_powers_w`,
  used by ``power``, the planner and the report): extrapolation is the only way to leave the
  fitted ranges, so the check sits where extrapolation happens;
- **where a model is loaded** (:meth:`locopower.xrl.model.XrlModel.from_dict`, used by
  ``power --model`` and ``plan --model``): a model file edited by hand or fitted from junk is
  refused before anything plans with it.

``measure`` keeps its own, softer rules (warnings, :mod:`locopower.measurement`) because a
measured log far outside them is still a measurement the user may want to see.

The bounds are deliberately generous (orders of magnitude beyond any legged or wheeled robot)
so that they catch nonsense and unit mistakes, never a real machine.

**Relative plausibility** (:func:`relative_checks`) catches what those absolute bounds cannot: a
unit slip on a slow robot. A speed column logged in cm/s and read as m/s makes the XRL's 0.16 m/s
into 16 m/s, well under the 30 m/s bound; measured against the robot it is absurd:

- *stride per gait cycle* ``v / f`` against the leg length: a legged robot moves its body a
  fraction of a leg length to a few leg lengths per cycle (walking: the stance sweep, about
  0.8 leg lengths on the XRL; running with flight phases: a few); the cm/s slip gives ~120;
- *power per kilogram* ``P / m``: the machines and animals of the literature table draw about
  1-150 W/kg;
- *cost of transport* ``P / (m g v)`` against the walking-robot literature's range
  (:data:`LITERATURE_COST_OF_TRANSPORT`, the extremes of ``locopower/literature/data``).

Each check warns beyond its typical range and refuses (:class:`DataError`) beyond
:data:`REFUSE_FACTOR` times it, always with the numbers and the likely slip.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from locopower.errors import DataError

#: Fastest plausible robot speed [m/s] (the fastest legged robots run at ~6 m/s, cars ~30).
MAX_SPEED_MPS = 30.0
#: Largest plausible power of one robot or one side of it [W] (BigDog's engine: ~15 kW).
MAX_POWER_W = 1e5
#: Largest plausible joint/side torque [N m].
MAX_TORQUE_NM = 1e5

#: Stride per gait cycle ``v / f`` above which a warning is given [leg lengths].
STRIDE_WARN_LEG_LENGTHS = 4.0
#: Stride per gait cycle above which the data is refused [leg lengths].
STRIDE_MAX_LEG_LENGTHS = 10.0
#: Typical range of power per kilogram of robot [W/kg] (literature: Cornell Ranger ~1.2,
#: Ambler ~1.6, human walking ~2.5, BigDog ~140); warned about outside it.
POWER_PER_KG_RANGE_W = (0.1, 1000.0)
#: Range of cost of transport ``P / (m g v)`` [-] of the walking machines and animals in the
#: literature table (``locopower/literature/data``: the MIT Toddler, mechanical, 0.02; the
#: Ambler 28); ``tests/test_plausibility.py`` checks it against the table.
LITERATURE_COST_OF_TRANSPORT = (0.02, 28.0)
#: Beyond this factor outside a typical range a value is refused rather than warned about.
REFUSE_FACTOR = 10.0

__all__ = [
    "LITERATURE_COST_OF_TRANSPORT",
    "MAX_POWER_W",
    "MAX_SPEED_MPS",
    "MAX_TORQUE_NM",
    "POWER_PER_KG_RANGE_W",
    "STRIDE_MAX_LEG_LENGTHS",
    "STRIDE_WARN_LEG_LENGTHS",
    "check_plausible",
    "relative_checks",
]


def check_plausible(
    name: str, values: ArrayLike, limit: float, unit: str, *, where: str = ""
) -> None:
    """Raise :class:`DataError` if any ``|value|`` exceeds ``limit`` (NaN is left to callers).

    Parameters
    ----------
    name
        Quantity name for the message (``"speed_mps"``).
    values
        Values, any shape.
    limit
        Largest plausible magnitude, in ``unit``.
    where
        Context for the message (``"summary table row 3"``, ``"model file m.json"``).
    """
    v = np.asarray(values, dtype=float)
    bad = np.abs(v) > limit
    if np.any(bad):
        first = float(v[bad].flat[0])
        at = f" ({where})" if where else ""
        raise DataError(
            f"{name}={first:.4g} {unit}{at} is not physically plausible for a robot (more than "
            f"{limit:g} {unit} in magnitude); check the units and the data (extrapolation "
            "cannot lift this)."
        )


def _range_verdict(value: float, low: float, high: float) -> str:
    """``"refuse"``, ``"warn"`` or ``""`` for ``value`` against a typical range."""
    if not (low / REFUSE_FACTOR <= value <= high * REFUSE_FACTOR):
        return "refuse"
    if not (low <= value <= high):
        return "warn"
    return ""


def relative_checks(
    *,
    speed_mps: ArrayLike,
    f_hz: ArrayLike | None = None,
    leg_length_m: float | None = None,
    power_w: ArrayLike | None = None,
    mass_kg: float | None = None,
    gravity_mps2: float = 9.81,
    where: str = "",
    speed_column: str = "speed_mps",
    refuse: bool = True,
    kinds: tuple[str, ...] | None = None,
) -> list[str]:
    """Check data against the robot it describes; return warnings, raise for absurd values.

    Each quantity is taken at the median over the rows (one odd trial does not decide).

    Parameters
    ----------
    speed_mps
        Forward speeds [m/s], shape ``(n,)``.
    f_hz
        Gait frequencies [Hz] of the same rows (stride check; needs ``leg_length_m``).
    leg_length_m
        The robot's leg length [m] (hip to foot, or the leg radius of a rotating leg).
    power_w
        Total power [W] of the same rows (power-per-kg and cost-of-transport checks; need
        ``mass_kg``).
    mass_kg
        The robot's mass [kg].
    where
        Context for the messages (``"summary table logs.csv"``).
    speed_column
        The input column the speeds came from, named in the messages.
    refuse
        ``False`` turns refusals into warnings (``measure`` keeps a measurement the user may
        still want to see).
    kinds
        Warnings to return, of ``"stride"``, ``"power_per_kg"``, ``"cost_of_transport"``
        (default: all).

    Raises
    ------
    DataError
        For a value more than :data:`REFUSE_FACTOR` times outside its typical range.
    """
    at = f"{where}: " if where else ""
    v = float(np.median(np.asarray(speed_mps, dtype=float)))
    found: list[tuple[str, str, str]] = []
    if f_hz is not None and leg_length_m is not None:
        stride = float(np.median(np.asarray(speed_mps, float) / np.asarray(f_hz, float)))
        legs = stride / leg_length_m
        if legs > STRIDE_WARN_LEG_LENGTHS:
            verdict = "refuse" if legs > STRIDE_MAX_LEG_LENGTHS else "warn"
            found.append(
                (
                    "stride",
                    verdict,
                    f"the stride per gait cycle v/f = {stride:.3g} m (median, from column "
                    f"{speed_column!r} [m/s] and f_hz [Hz]) is {legs:.3g} leg lengths of "
                    f"{leg_length_m:.3g} m; legged robots move 0.5 to {STRIDE_WARN_LEG_LENGTHS:g} "
                    f"leg lengths per cycle. Is the speed in cm/s or mm/s (v/f would be "
                    f"{stride / 100:.3g} or {stride / 1000:.3g} m)? Convert it to m/s, or give "
                    "the robot's leg length (--leg-length-m)",
                )
            )
    if power_w is not None and mass_kg is not None:
        p = float(np.median(np.asarray(power_w, dtype=float)))
        med = "median, " if np.size(power_w) > 1 else ""
        per_kg = p / mass_kg
        lo, hi = POWER_PER_KG_RANGE_W
        if verdict := _range_verdict(per_kg, lo, hi):
            found.append(
                (
                    "power_per_kg",
                    verdict,
                    f"the power per kilogram P/m = {p:.4g} W / {mass_kg:g} kg = {per_kg:.3g} W/kg "
                    f"is outside the {lo:g}-{hi:g} W/kg robots and animals draw; check "
                    "the power units (W, not mW or kW) and the mass (kg, not g)",
                )
            )
        if v > 0:
            cot = p / (mass_kg * gravity_mps2 * v)
            lo, hi = LITERATURE_COST_OF_TRANSPORT
            if verdict := _range_verdict(cot, lo, hi):
                found.append(
                    (
                        "cost_of_transport",
                        verdict,
                        f"the cost of transport P/(m g v) = {cot:.3g} ({med}P {p:.4g} W, m "
                        f"{mass_kg:g} kg, v {v:.4g} m/s from column {speed_column!r}) is outside "
                        f"the walking-robot literature's range {lo:g}-{hi:g}; check the units "
                        "of speed (m/s), power (W) and mass (kg)",
                    )
                )
    refusals = [m for _, verdict, m in found if verdict == "refuse"]
    if refuse and refusals:
        raise DataError(at + refusals[0] + ".")
    if kinds is not None:
        found = [f for f in found if f[0] in kinds]
    return [at + m + "." for _, _, m in found]
