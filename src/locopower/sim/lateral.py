"""Lateral (axle-direction) wheel contact laws and the compiled step loop that applies them.

Why explicit laws: MuJoCo's elliptic Coulomb cone on a sphere tyre is laterally rigid until the
force reaches the cone, so the robot skated at the no-slip speed and ``epsilon_wh = mu_t``
(``notes/wheel-lateral-slip.md``). Real tyres and the original ODE simulator slide along the
axle. Under an explicit law (``slip-angle`` or ``fds``) the compiled loop applies both
tangential forces of each wheel-floor contact itself, every physics step, and MuJoCo's
constraint solver carries only the normal force: the tyre is a sphere of the wheel radius in a
frictionless (``condim 1``) ``<pair>`` with the floor, welded to its ankle (no wheel hinge: with
no friction nothing would turn it; :func:`locopower.sim.model.build_spec`). Per wheel and step:

* ``v_c``, the velocity of the tyre's floor point under the hub, ``v_hub - r omega x z``
  (``omega`` the wheel body's angular velocity, that of the ankle), split along the horizontal
  axle direction ``a_h`` (``v_axle``) and the horizontal rolling direction ``t_h = z x a_h``
  (``v_t``); ``F_z`` is the wheel load of the previous step (contact sensor);
* the **rolling resistance** of spec section 2 as a force at the floor point along ``t_h``,
  ``F_t = -mu_t F_z tanh(v_t / (0.05 rad/s r))``: what the hinge torque
  ``-tanh(omega / 0.05 rad/s) mu_t r F_z`` of a rolling wheel puts on the ground (``omega r =
  -v_t`` when it rolls without slip; the spin-up of the wheel, 0.15 kg of reflected inertia
  per wheel, is left out). Its dissipation ``-F_t v_t >= 0`` is the rolling power of ``P_wh``.
  It acts on the leg and so on the whole robot's inertia, not on the wheel's spin inertia
  (where an explicit rolling-direction force would be unstable at 1 ms);
* the **lateral force** of the law along ``a_h`` from ``v_axle``, the rolling speed
  ``v_roll = |v_t|`` and ``F_z``; its work ``-F v_axle >= 0`` is the lateral slip power of
  ``P_wh``;
* both forces at the floor point under the hub, as a Cartesian force plus its moment about the
  wheel's centre of mass (``xfrc_applied`` of the wheel body; MuJoCo maps it through the body
  Jacobian).

Laws (``F`` along ``a_h``; ``F_z <= 0`` gives 0)::

    slip-angle:  F = -clip(c_a F_z v_axle / max(|v_roll|, v_min), +-mu_n F_z)
    fds:         F = -clip(v_axle / k, +-mu_n F_z)

Under the ``rigid`` law (MuJoCo's cone on a spinning wheel) the loop applies the rolling
resistance as that hinge torque instead (zero for the crawl's locked soles, run with mu_t 0).

Native speed: the loop ``mj_step1`` / forces / ``mj_step2`` runs in numba-compiled code that calls
MuJoCo's C functions by address (the shared library the Python bindings load), so no Python runs
per physics step; it is compiled on first use (about 1.2 s) and cached on disk by numba
(:mod:`locopower.sim._step_kernel`), so later processes, every sweep worker among them, load it
instead. Nothing global is installed in MuJoCo (no ``mjcb_passive``), so any number of models
and data, threads, process pools and Dask workers are safe.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Code of each law inside the compiled loop.
LAW_CODES: dict[str, int] = {"rigid": 0, "fds": 1, "slip-angle": 2}
#: Accumulator columns of the compiled loop, per wheel (sums over the steps of a block).
ACC_COLUMNS: tuple[str, ...] = (
    "roll_power_w",
    "slip_power_w",
    "abs_slip_speed_loaded_mps",
    "at_limit_steps",
    "loaded_steps",
    "rolling_torque_nm",
)


class ContactInputs(NamedTuple):
    """The contact constants the compiled loop reads, by name (a typed tuple numba accepts).

    Attributes
    ----------
    rolling_torque_per_load_m
        ``mu_t r`` [m]: rolling-resistance torque per newton of wheel load.
    inv_omega_smooth_s
        ``1 / omega_smooth`` [s/rad] of the smoothed sign ``tanh(omega / omega_smooth)``.
    mu_n
        Coulomb friction along the axle (the lateral force's cap per unit load).
    cornering_stiffness_per_rad
        ``c_a`` of the slip-angle law [1/rad].
    fds_k_mps_per_n
        ``k`` of the FDS law [m/s/N].
    slip_v_min_mps
        Rolling-speed floor ``v_min`` of the slip-angle law [m/s].
    wheel_radius_m
        Wheel radius ``r`` [m].
    """

    rolling_torque_per_load_m: float
    inv_omega_smooth_s: float
    mu_n: float
    cornering_stiffness_per_rad: float
    fds_k_mps_per_n: float
    slip_v_min_mps: float
    wheel_radius_m: float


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


def rolling_force_n(
    v_t_mps: ArrayLike,
    load_n: ArrayLike,
    *,
    mu_t: float,
    radius_m: float = 0.0425,
    omega_smooth_radps: float = 0.05,
) -> NDArray[np.float64]:
    """Rolling-resistance force along the horizontal rolling direction at the floor point [N].

    Reference implementation (NumPy) of what the compiled loop applies under an explicit law:
    ``-mu_t F_z tanh(v_t / (omega_smooth r))``, the ground force of the hinge torque
    ``-tanh(omega / omega_smooth) mu_t r F_z`` of a wheel rolling without slip (``omega r =
    -v_t``).

    Parameters
    ----------
    v_t_mps
        Velocity of the tyre's floor point along ``t_h = z x a_h`` [m/s].
    load_n
        Vertical wheel load ``F_z`` [N]; ``<= 0`` gives no force.
    mu_t, radius_m, omega_smooth_radps
        Rolling-resistance coefficient, wheel radius [m], smoothing speed of the sign [rad/s].
    """
    v = np.asarray(v_t_mps, dtype=float)
    fz = np.maximum(np.asarray(load_n, dtype=float), 0.0)
    return -mu_t * fz * np.tanh(v / (omega_smooth_radps * radius_m))


def step_kernel():
    """The compiled loop as one call per block of steps, with MjData's controls as they are.

    ``advance(m_addr, d_addr, n_steps, law, prm, idx, sensordata, qfrc_applied, xfrc_applied,
    xipos, xmat, acc)`` runs ``n_steps`` physics steps of :func:`block_kernel` and adds the steps'
    per-wheel values to ``acc`` (shape (4, 6), columns :data:`ACC_COLUMNS`).
    """
    run_blocks = block_kernel()

    def advance(m_addr, d_addr, n_steps, law, prm, idx, sdata, qfrc, xfrc, xipos, xmat, acc):
        # one block; its control copy and root records go to scratch arrays, not MjData
        scratch = np.zeros(7)
        blk = np.zeros((1, 4, 6))
        run_blocks(
            m_addr, d_addr, n_steps, law, prm, idx, sdata, qfrc, xfrc, xipos, xmat,
            np.zeros((1, 1)), scratch[:1], scratch, scratch, np.empty((1, 7)),
            np.empty((1, 6)), np.empty((1, sdata.shape[0])), blk,
        )  # fmt: skip
        acc += blk[0]

    return advance


_BLOCK_KERNEL = None


def block_kernel():
    """The compiled run loop (loaded from numba's on-disk cache, or compiled, on first call).

    ``run_blocks(m_addr, d_addr, substeps, law, prm, idx, sensordata, qfrc_applied,
    xfrc_applied, xipos, xmat, ctrl, d_ctrl, qpos, qvel, root_q, root_v, sens, acc)`` runs
    ``ctrl.shape[0]`` blocks of ``substeps`` physics steps. For block ``i`` it copies
    ``ctrl[i]`` into ``d_ctrl`` (MjData's ``ctrl``); each step is ``mj_step1``, then the contact
    forces of the law (module docstring: under ``rigid`` the rolling-resistance torques into
    ``qfrc_applied``; otherwise the rolling-resistance and lateral forces into
    ``xfrc_applied``), then ``mj_step2``; at the block end it records the free joint's
    ``qpos[:7]`` and ``qvel[:6]`` into ``root_q[i]``, ``root_v[i]``, every sensor into
    ``sens[i]`` and the block's per-wheel sums over its steps into ``acc[i]`` (4, 6), columns
    :data:`ACC_COLUMNS` (``rolling_torque_nm`` of a welded wheel is the hinge torque of the
    same rolling resistance, ``-F_t r``). ``prm`` is a :class:`ContactInputs`; ``idx`` (9, 4)
    holds, per wheel, the sensor addresses of load z, wheel speed, hub velocity, axle, hub
    angular velocity and hub position, then the wheel's DOF, body and coxa body ids (wheel
    speed and DOF -1 for a welded wheel). Under an explicit law the component of the force's
    moment about the ankle axis (the coxa's y axis through the hub: ``xmat`` of the coxa) goes
    to the coxa, as the ankle belt carries it (:func:`locopower.sim.model.build_spec`). No
    Python runs between steps or blocks.
    """
    global _BLOCK_KERNEL
    if _BLOCK_KERNEL is not None:
        return _BLOCK_KERNEL
    from locopower.sim import _step_kernel

    lib = _libmujoco()
    step1 = ctypes.cast(lib.mj_step1, ctypes.c_void_p).value
    step2 = ctypes.cast(lib.mj_step2, ctypes.c_void_p).value
    compiled = _step_kernel.run_blocks

    def run_blocks(*args):
        compiled(step1, step2, *args)

    _BLOCK_KERNEL = run_blocks
    return run_blocks
