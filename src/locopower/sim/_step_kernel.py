"""The compiled step loop of :func:`locopower.sim.lateral.block_kernel` (documented there).

Kept in its own module so that numba caches its machine code on disk (``cache=True``, beside
this file or in numba's user cache): MuJoCo's ``mj_step1`` / ``mj_step2`` are called through
addresses passed as arguments (:func:`_call`), not through ctypes objects whose addresses
numba would have to bake into the code (it does not cache such functions). Every sweep worker
then loads the loop in milliseconds instead of compiling it for about a second.
"""

from __future__ import annotations

import math

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic


@intrinsic
def _call(typingctx, fn, a, b):
    """``fn(a, b)`` for the C function ``void fn(void *, void *)`` at address ``fn`` (all three
    integers: the address of ``mj_step1`` or ``mj_step2``, of an ``mjModel`` and an ``mjData``)."""
    if not all(isinstance(x, types.Integer) for x in (fn, a, b)):
        return None
    sig = types.void(fn, a, b)

    def codegen(context, builder, signature, args):
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
        target = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(target, [builder.inttoptr(args[1], ptr), builder.inttoptr(args[2], ptr)])
        return context.get_dummy_value()

    return sig, codegen


@numba.njit(cache=True, nogil=True)
def run_blocks(
    step1, step2, m_addr, d_addr, substeps, law, prm, idx, sdata, qfrc, xfrc, xipos, xmat,
    ctrl, dctrl, qpos, qvel, root_q, root_v, sens, acc_rec,
):  # fmt: skip
    """:func:`locopower.sim.lateral.block_kernel`'s loop; ``step1``, ``step2``: the addresses
    of MuJoCo's ``mj_step1`` and ``mj_step2``."""
    roll_coef = prm.rolling_torque_per_load_m
    inv_smooth = prm.inv_omega_smooth_s
    mu_n = prm.mu_n
    c_a = prm.cornering_stiffness_per_rad
    k_fds = prm.fds_k_mps_per_n
    v_min = prm.slip_v_min_mps
    r = prm.wheel_radius_m
    mu_t = roll_coef / r
    inv_smooth_v = inv_smooth / r
    # explicit element loops: slice assignments take numba several seconds to compile
    nu = ctrl.shape[1]
    ns = sdata.shape[0]
    for i in range(ctrl.shape[0]):
        for c in range(nu):
            dctrl[c] = ctrl[i, c]
        blk = acc_rec[i]
        for w in range(4):
            for c in range(6):
                blk[w, c] = 0.0
        for _ in range(substeps):
            _call(step1, m_addr, d_addr)
            for w in range(4):
                fz = sdata[idx[0, w]]
                if fz < 0.0:
                    fz = 0.0
                b = idx[7, w]
                if law == 0:
                    # MuJoCo's cone; rolling resistance as a hinge torque
                    dof = idx[6, w]
                    if dof < 0:
                        continue  # no hinge to turn
                    om = sdata[idx[1, w]]
                    tau = -math.tanh(om * inv_smooth) * roll_coef * fz
                    qfrc[dof] = tau
                    blk[w, 0] += -tau * om
                    blk[w, 5] += tau
                    continue
                a = idx[3, w]
                ax = sdata[a]
                ay = sdata[a + 1]
                nh = math.sqrt(ax * ax + ay * ay)
                if nh < 1e-9 or fz <= 0.0:
                    for c in range(6):
                        xfrc[b, c] = 0.0
                        xfrc[idx[8, w], c] = 0.0
                    continue
                ax /= nh
                ay /= nh
                hv = idx[2, w]
                av = idx[4, w]
                # floor point under the hub, v_hub - r omega x z, along a_h and t_h = z x a_h
                wx = sdata[av]
                wy = sdata[av + 1]
                v_ax = sdata[hv] * ax + sdata[hv + 1] * ay - r * (-wx * ay + wy * ax)
                v_t = -sdata[hv] * ay + sdata[hv + 1] * ax + r * (wx * ax + wy * ay)
                f_t = -mu_t * fz * math.tanh(v_t * inv_smooth_v)
                v_roll = abs(v_t)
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
                fx = f * ax - f_t * ay
                fy = f * ay + f_t * ax
                hp = idx[5, w]
                px = sdata[hp] - xipos[b, 0]
                py = sdata[hp + 1] - xipos[b, 1]
                pz = sdata[hp + 2] - r - xipos[b, 2]
                # the belt's share: the moment about the ankle axis e (the coxa's y axis)
                # of the force at the floor point, (-r z) x f = (r fy, -r fx, 0) about the
                # hub, goes to the coxa instead of the wheel
                c = idx[8, w]
                ex = xmat[c, 1]
                ey = xmat[c, 4]
                ez = xmat[c, 7]
                m_e = r * (fy * ex - fx * ey)
                xfrc[b, 0] = fx
                xfrc[b, 1] = fy
                xfrc[b, 2] = 0.0
                xfrc[b, 3] = -pz * fy - m_e * ex
                xfrc[b, 4] = pz * fx - m_e * ey
                xfrc[b, 5] = px * fy - py * fx - m_e * ez
                xfrc[c, 3] = m_e * ex
                xfrc[c, 4] = m_e * ey
                xfrc[c, 5] = m_e * ez
                blk[w, 0] += -f_t * v_t
                blk[w, 1] += -f * v_ax
                blk[w, 2] += abs(v_ax)
                blk[w, 3] += lim
                blk[w, 4] += 1.0
                blk[w, 5] += -f_t * r
            _call(step2, m_addr, d_addr)
        for c in range(7):
            root_q[i, c] = qpos[c]
        for c in range(6):
            root_v[i, c] = qvel[c]
        for c in range(ns):
            sens[i, c] = sdata[c]
