"""Lateral (axle-direction) wheel contact laws and the compiled step loop that applies them.

Why explicit laws: MuJoCo's elliptic Coulomb cone on a sphere tyre is laterally rigid until the
force reaches the cone, so the robot skated at the no-slip speed and ``epsilon_wh = mu_t``
(``notes/wheel-lateral-slip.md``). Real tyres and the original ODE simulator slide along the
axle. With an explicit law (``slip-angle`` or ``fds``) the tyre is a capsule of the wheel radius
lying along the axle, in a ``<pair>`` with the floor whose friction is ``mu_n`` in the rolling
direction and ~0 along the axle (plane-capsule contacts put their first tangent along the capsule
axis), and the lateral force of the law is applied each physics step:

* at the floor point under the hub, along the horizontal axle direction ``a_h``, as a Cartesian
  force plus its moment about the wheel's centre of mass (``xfrc_applied`` of the wheel body;
  MuJoCo maps it through the body Jacobian);
* from the velocity of the wheel's material point at that floor point along ``a_h``,
  ``v_axle = v_hub . a_h - r omega . (z x a_h)`` (the spin about the axle adds nothing along it),
  the rolling speed ``|omega_wheel| r`` and the wheel load ``F_z`` of the previous step
  (contact sensor);
* its work ``-F v_axle >= 0`` is the lateral slip power of the law (part of ``P_wh``).

Laws (``F`` along ``a_h``; ``F_z <= 0`` gives 0)::

    slip-angle:  F = -clip(c_a F_z v_axle / max(|v_roll|, v_min), +-mu_n F_z)
    fds:         F = -clip(v_axle / k, +-mu_n F_z)

Native speed: the loop ``mj_step1`` / forces / ``mj_step2`` runs in numba-compiled code that calls
MuJoCo's C functions through ctypes (the same shared library the Python bindings load), so no
Python runs per physics step; it is compiled once per process (about 1-2 s) on first use. Nothing
global is installed in MuJoCo (no ``mjcb_passive``), so any number of models and data, threads,
process pools and Dask workers are safe. The rolling-resistance torque of spec section 2 is
applied in the same loop, every step.
"""

from __future__ import annotations

import ctypes
import math
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Code of each law inside the compiled loop.
LAW_CODES: dict[str, int] = {"rigid": 0, "fds": 1, "slip-angle": 2}
#: Axle-direction friction coefficient of the capsule pair under an explicit law: ~0, the law
#: supplies the lateral force. 1e-3 (0.24 % of mu_n; a Coulomb residue of at most 1e-3 F_z,
#: ~0.09 N, beside law forces of several N) rather than 1e-5: the flatter cone made MuJoCo's
#: Newton solver take 4x the iterations and 20x the line-search steps, for a 0.05 % change in
#: speed. Its work is in ``power_contact_friction_w`` (MuJoCo's friction rows), not in P_wh.
PAIR_AXLE_FRICTION = 1e-3
#: Half-length of the capsule tyre of the explicit laws [m].
CAPSULE_HALF_LENGTH_M = 0.001
#: Accumulator columns of the compiled loop, per wheel (sums over the steps of a block).
ACC_COLUMNS: tuple[str, ...] = (
    "roll_power_w",
    "slip_power_w",
    "abs_slip_speed_loaded_mps",
    "at_limit_steps",
    "loaded_steps",
    "rolling_torque_nm",
)


def lateral_force_n(
    law: str,
    v_axle_mps: ArrayLike,
    v_roll_mps: ArrayLike,
    load_n: ArrayLike,
    *,
    mu_n: float,
    cornering_stiffness_per_rad: float = 5.0,
    fds_k_mps_per_n: float = 0.001,
    slip_v_min_mps: float = 0.1,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Lateral force of a law [N] along the axle and whether it is at the friction limit.

    Reference implementation (NumPy) of what the compiled loop applies; broadcasts its inputs.

    Parameters
    ----------
    law
        ``"slip-angle"`` or ``"fds"`` (``"rigid"`` has no explicit force: zeros).
    v_axle_mps
        Slip velocity of the tyre's floor point along the axle [m/s].
    v_roll_mps
        Rolling speed ``|omega_wheel| r`` [m/s] (sign ignored).
    load_n
        Vertical wheel load ``F_z`` [N]; ``<= 0`` (off the floor) gives no force.
    mu_n, cornering_stiffness_per_rad, fds_k_mps_per_n, slip_v_min_mps
        Friction coefficient, ``c_a`` [1/rad], ``k`` [m/s/N], ``v_min`` [m/s].

    Returns
    -------
    force_n, at_limit
        Force along the axle [N] (opposes ``v_axle``) and the saturation flag, broadcast shape.
    """
    v = np.asarray(v_axle_mps, dtype=float)
    vr = np.abs(np.asarray(v_roll_mps, dtype=float))
    fz = np.maximum(np.asarray(load_n, dtype=float), 0.0)
    v, vr, fz = np.broadcast_arrays(v, vr, fz)
    if law == "slip-angle":
        raw = cornering_stiffness_per_rad * fz * v / np.maximum(vr, slip_v_min_mps)
    elif law == "fds":
        raw = v / fds_k_mps_per_n
        raw = np.where(fz > 0, raw, 0.0)
    elif law == "rigid":
        return np.zeros(v.shape), np.zeros(v.shape, dtype=bool)
    else:
        raise ValueError(f"unknown lateral law {law!r}")
    cap = mu_n * fz
    at_limit = (np.abs(raw) >= cap) & (fz > 0)
    return -np.clip(raw, -cap, cap), at_limit


def _libmujoco() -> ctypes.CDLL:
    """The MuJoCo shared library that the ``mujoco`` Python bindings load (same file)."""
    import mujoco

    here = Path(mujoco.__file__).resolve().parent
    candidates = sorted(here.glob("libmujoco.so*")) + sorted(here.glob("libmujoco*.dylib"))
    candidates += sorted(here.glob("mujoco*.dll"))
    if not candidates:
        raise RuntimeError(f"cannot find MuJoCo's shared library beside {mujoco.__file__}")
    return ctypes.CDLL(str(candidates[0]))


_KERNEL = None


def step_kernel():
    """The compiled block stepper (compiled on first call, once per process).

    ``advance(m_addr, d_addr, n_steps, law, prm, idx, sensordata, qfrc_applied, xfrc_applied,
    xipos, acc)`` runs ``n_steps`` physics steps, each ``mj_step1``, then the rolling-resistance
    torques (into ``qfrc_applied``) and the lateral forces of the law (into ``xfrc_applied``),
    then ``mj_step2``; it adds each step's per-wheel values to ``acc`` (shape (4, 6), columns
    :data:`ACC_COLUMNS`). ``prm = [mu_t r, 1/omega_smooth, mu_n, c_a, k, v_min, r]``; ``idx``
    (8, 4) holds, per wheel, the sensor addresses of load z, wheel speed, hub velocity, axle,
    hub angular velocity and hub position, then the wheel's DOF and body ids.
    """
    global _KERNEL
    if _KERNEL is not None:
        return _KERNEL
    import numba

    lib = _libmujoco()
    # pointers passed as size_t (same ABI on every supported platform) so that numba can pass
    # the integer addresses of MjModel / MjData
    step1 = lib.mj_step1
    step1.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
    step1.restype = None
    step2 = lib.mj_step2
    step2.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
    step2.restype = None

    @numba.njit(cache=False, nogil=True)
    def advance(m_addr, d_addr, n_steps, law, prm, idx, sdata, qfrc, xfrc, xipos, acc):
        roll_coef, inv_smooth, mu_n, c_a, k_fds, v_min, r = (
            prm[0],
            prm[1],
            prm[2],
            prm[3],
            prm[4],
            prm[5],
            prm[6],
        )
        for _ in range(n_steps):
            step1(m_addr, d_addr)
            for w in range(4):
                fz = sdata[idx[0, w]]
                if fz < 0.0:
                    fz = 0.0
                om = sdata[idx[1, w]]
                tau = -math.tanh(om * inv_smooth) * roll_coef * fz
                qfrc[idx[6, w]] = tau
                acc[w, 0] += -tau * om
                acc[w, 5] += tau
                b = idx[7, w]
                if law == 0:
                    continue
                a = idx[3, w]
                ax = sdata[a]
                ay = sdata[a + 1]
                nh = math.sqrt(ax * ax + ay * ay)
                if nh < 1e-9 or fz <= 0.0:
                    for c in range(6):
                        xfrc[b, c] = 0.0
                    continue
                ax /= nh
                ay /= nh
                hv = idx[2, w]
                av = idx[4, w]
                # material point at the floor under the hub: v_hub - r * omega x z, along a_h
                v_ax = (
                    sdata[hv] * ax + sdata[hv + 1] * ay - r * (-sdata[av] * ay + sdata[av + 1] * ax)
                )
                v_roll = abs(om) * r
                if law == 2:
                    den = v_roll if v_roll > v_min else v_min
                    raw = c_a * fz * v_ax / den
                else:
                    raw = v_ax / k_fds
                cap = mu_n * fz
                lim = 0.0
                if raw > cap:
                    raw = cap
                    lim = 1.0
                elif raw < -cap:
                    raw = -cap
                    lim = 1.0
                f = -raw
                fx = f * ax
                fy = f * ay
                hp = idx[5, w]
                px = sdata[hp] - xipos[b, 0]
                py = sdata[hp + 1] - xipos[b, 1]
                pz = sdata[hp + 2] - r - xipos[b, 2]
                xfrc[b, 0] = fx
                xfrc[b, 1] = fy
                xfrc[b, 2] = 0.0
                xfrc[b, 3] = -pz * fy
                xfrc[b, 4] = pz * fx
                xfrc[b, 5] = px * fy - py * fx
                acc[w, 1] += -f * v_ax
                acc[w, 2] += abs(v_ax)
                acc[w, 3] += lim
                acc[w, 4] += 1.0
            step2(m_addr, d_addr)

    _KERNEL = advance
    return advance
