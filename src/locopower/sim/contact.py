"""Wheel-floor contact on vinyl: rolling resistance applied each update, contact power, loads.

MuJoCo's own rolling friction (condim 6) shares one friction cone with the sliding friction and
loses most of its torque while the wheel slides sideways, which is what skating does. So the
rolling resistance of spec section 2,

    tau_wh = -sgn(omega_wh) * mu_t * F_z * r_wh,

with ``sgn`` smoothed to ``tanh(omega / 0.05 rad/s)`` (see ``notes/mujoco-passive-wheels.md``),
is applied by the compiled step loop (:mod:`locopower.sim.lateral`): under the ``rigid`` law
(condim-3 contacts, elliptic cone) as a generalised force on each wheel hinge; under the
explicit lateral laws (frictionless condim-1 contacts, no wheel hinge) as its ground force
``-mu_t F_z tanh(v_t / (0.05 r))`` at the contact. ``F_z`` comes from a ``contact`` sensor
(``reduce="netforce"``, global frame) and so lags one step.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Coulomb friction along the wheel axle, vinyl floor (spec section 2).
MU_N_VINYL = 0.417
#: Rolling-resistance coefficient of the passive wheels on vinyl (spec section 2).
MU_T_VINYL = 0.0264
#: MuJoCo soft-contact reference of every wheel-floor contact: time constant [s], damping ratio
#: (close to the original simulator's ERP 0.2 at 1 ms; ``notes/mujoco-passive-wheels.md``). The
#: time constant must stay >= 2 integration steps.
CONTACT_SOLREF: tuple[float, float] = (0.005, 1.0)
#: MuJoCo soft-contact impedance (d0, d_width, width [m]) of every wheel-floor contact.
CONTACT_SOLIMP: tuple[float, float, float] = (0.95, 0.99, 0.001)
#: Angular speed [rad/s] over which the smoothed sign tanh(omega / OMEGA_SMOOTH) goes from 0 to ~1.
OMEGA_SMOOTH_RADPS = 0.05


def rolling_resistance_torque_nm(
    omega_radps: ArrayLike,
    load_n: ArrayLike,
    *,
    mu_t: float = MU_T_VINYL,
    radius_m: float = 0.0425,
    omega_smooth_radps: float = OMEGA_SMOOTH_RADPS,
) -> NDArray[np.float64]:
    """Rolling-resistance torque on each wheel hinge [N m], ``-tanh(w/w_s) mu_t r F_z``.

    Parameters
    ----------
    omega_radps
        Wheel angular speeds about the axle [rad/s], shape (n,).
    load_n
        Vertical wheel loads ``F_z >= 0`` [N], shape (n,) (negative values count as 0).
    mu_t, radius_m, omega_smooth_radps
        Rolling-resistance coefficient, wheel radius [m], smoothing speed [rad/s].
    """
    w = np.asarray(omega_radps, dtype=float)
    fz = np.maximum(np.asarray(load_n, dtype=float), 0.0)
    return -np.tanh(w / omega_smooth_radps) * (mu_t * radius_m) * fz


def wheel_loads_n(d: mujoco.MjData, sensor_adr: NDArray[np.int_]) -> NDArray[np.float64]:
    """Vertical loads of the wheels [N] from their ``contact`` net-force sensors.

    The sensors are declared ``geom1="floor" geom2="tyre_<leg>"`` in the global frame; their
    z component is the wheel's vertical load (positive when pressed onto the floor).
    """
    return d.sensordata[sensor_adr + 2]


def contact_power_w(d: mujoco.MjData) -> tuple[float, float]:
    """Instantaneous power dissipated by all contacts [W]: ``(tangential, normal)``.

    Computed from the constraint rows of the last step (elliptic cones, condim 3: a normal row
    then two tangent rows in the contact frame) as ``-f . v``: the tangential part is the work
    of friction in sliding (sideways slip of the wheels, or a sliding block), positive when
    dissipative; the normal part is what the soft contact spring-damper absorbs (impacts and
    chatter), mean positive.
    """
    ncon = d.ncon
    if ncon == 0:
        return 0.0, 0.0
    adr = d.contact.efc_address[:ncon]
    dim = d.contact.dim[:ncon]
    keep = adr >= 0
    adr, dim = adr[keep], dim[keep]
    if adr.size == 0:
        return 0.0, 0.0
    f = d.efc_force
    v = d.efc_vel
    normal = -float(np.dot(f[adr], v[adr]))
    tangential = 0.0
    for k in range(1, int(dim.max())):
        rows = adr[dim > k] + k
        tangential -= float(np.dot(f[rows], v[rows]))
    return tangential, normal
