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

__all__ = ["MAX_POWER_W", "MAX_SPEED_MPS", "MAX_TORQUE_NM", "check_plausible"]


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
