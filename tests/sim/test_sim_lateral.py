"""Lateral (axle-direction) contact laws: the laws themselves, the compiled loop that applies
them, and what they do to the skating robot (slip, the energy identity, omega independence,
step convergence, wheel-load chatter)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.sim.contact import MU_T_VINYL
from locopower.sim.lateral import LAW_CODES, lateral_force_n, rolling_force_n, step_kernel
from locopower.sim.params import SimParams
from locopower.sim.robot import builtin_robot
from locopower.sim.runner import Runner
from locopower.sim.skating import joint_targets, simulate_skating
from locopower.sim.trajectory import SkatingTrajectory

PI = math.pi
MU_N = 0.417
MU_T_SPEC = 0.0264  # rolling resistance on vinyl, spec roller-walker.md section 2
LAWS = ("slip-angle", "fds")


@pytest.mark.parametrize("law", LAWS)
def test_force_opposes_slip_and_saturates_at_mu_n_fz(law):
    v = np.array([-2.0, -0.01, -1e-4, 1e-4, 0.01, 2.0])
    f, lim = lateral_force_n(law, v, 1.0, 100.0, mu_n=MU_N)
    assert np.all(f * v < 0)
    assert np.all(np.abs(f) <= MU_N * 100.0 + 1e-12)
    # the fast slips are saturated exactly at the Coulomb limit
    assert f[0] == pytest.approx(MU_N * 100.0) and f[-1] == pytest.approx(-MU_N * 100.0)
    assert lim[0] and lim[-1] and not lim[2]


@pytest.mark.parametrize("law", LAWS)
def test_no_force_without_load(law):
    f, lim = lateral_force_n(law, [0.3, -0.3], 1.0, [0.0, -5.0], mu_n=MU_N)
    assert np.all(f == 0.0) and not lim.any()


def test_fds_slip_speed_is_k_times_force_below_saturation():
    k = 0.001
    v = np.array([-0.02, 0.005, 0.03])
    f, lim = lateral_force_n("fds", v, 1.0, 100.0, mu_n=MU_N, fds_k_mps_per_n=k)
    assert not lim.any()
    np.testing.assert_allclose(-k * f, v, rtol=1e-12)


def test_slip_angle_force_depends_on_the_slip_angle_only():
    """Scaling every velocity leaves the force unchanged: the law is rate-independent."""
    v_ax = np.array([0.01, -0.05, 0.2])
    v_roll = np.array([1.0, 2.0, 3.0])
    f1, _ = lateral_force_n("slip-angle", v_ax, v_roll, 90.0, mu_n=MU_N)
    for s in (0.5, 3.0, 10.0):
        f2, _ = lateral_force_n("slip-angle", s * v_ax, s * v_roll, 90.0, mu_n=MU_N)
        np.testing.assert_allclose(f2, f1, rtol=1e-12)
    # below saturation it is c_a F_z tan(slip angle)
    f, _ = lateral_force_n(
        "slip-angle", 0.02, 2.0, 90.0, mu_n=MU_N, cornering_stiffness_per_rad=4.0
    )
    assert f == pytest.approx(-4.0 * 90.0 * 0.01)
    # a wheel rolling slower than v_min uses v_min
    f, _ = lateral_force_n("slip-angle", 0.001, 0.0, 90.0, mu_n=MU_N, slip_v_min_mps=0.1)
    assert f == pytest.approx(-5.0 * 90.0 * 0.01)


def test_params_validate_and_name_the_option():
    with pytest.raises(ConfigError, match="lateral_law"):
        SimParams(lateral_law="sticky")
    with pytest.raises(ConfigError, match="cornering_stiffness_per_rad"):
        SimParams(cornering_stiffness_per_rad=-1.0)
    with pytest.raises(ConfigError, match="timestep_s"):
        SimParams(timestep_s=0.01)
    with pytest.raises(ConfigError, match="integrator"):
        SimParams(integrator="RK4")


@pytest.mark.parametrize("law", LAWS)
def test_compiled_loop_applies_the_reference_law(law):
    """One step of the compiled loop writes the force of :func:`lateral_force_n` (evaluated on
    the same sensor values) along the horizontal axle plus the rolling resistance of
    :func:`rolling_force_n` along the rolling direction, at the floor point under each hub: its
    force part and its moment about the wheel's centre of mass."""
    cfg = builtin_robot()
    params = SimParams(lateral_law=law, cornering_stiffness_per_rad=3.0, fds_k_mps_per_n=2e-3)
    traj = SkatingTrajectory(0.08, 0.15, 2 * PI, PI / 2, d_offset_m=cfg.d_offset_m)
    runner = Runner(lambda t: joint_targets(traj, cfg, t), traj.period_s, cfg, params)
    runner.run(2.0, 300)  # moving, slipping state
    m, d, ix = runner.m, runner.d, runner.ix
    load = d.sensordata[ix.load_sensor_adr + 2].copy()  # the load the next step uses
    acc = np.zeros((4, 6))
    step_kernel()(
        m._address,
        d._address,
        1,
        LAW_CODES[law],
        runner.contact_inputs,
        runner._idx,
        d.sensordata,
        d.qfrc_applied,
        d.xfrc_applied,
        d.xipos,
        d.xmat,
        acc,
    )
    s = d.sensordata  # position/velocity sensors are those the step's forces used
    r = cfg.wheel_radius_m
    moments = []
    for w in range(4):
        a = s[ix.axle_adr[w] : ix.axle_adr[w] + 2]
        a_h = a / np.linalg.norm(a)
        hv = s[ix.hub_velocity_adr[w] : ix.hub_velocity_adr[w] + 2]
        om = s[ix.hub_angvel_adr[w] : ix.hub_angvel_adr[w] + 2]
        t_h = np.array([-a_h[1], a_h[0]])  # z x a_h
        # the tyre's floor point (welded wheel): v_hub - r omega x z
        v_fp = hv - r * np.array([om[1], -om[0]])
        v_ax, v_t = v_fp @ a_h, v_fp @ t_h
        f, _ = lateral_force_n(
            law,
            v_ax,
            abs(v_t),
            load[w],
            mu_n=runner.mu_n,
            cornering_stiffness_per_rad=3.0,
            fds_k_mps_per_n=2e-3,
        )
        f_t = rolling_force_n(v_t, load[w], mu_t=MU_T_VINYL, radius_m=r)
        assert abs(v_t) > 0.5 and f_t * v_t < 0  # rolling forward, resisted
        body = ix.wheel_body[w]
        xf = d.xfrc_applied[body]
        np.testing.assert_allclose(xf[:2], f * a_h + f_t * t_h, rtol=1e-9, atol=1e-9)
        assert xf[2] == 0.0
        # the moment part: xfrc_applied acts at the body's centre of mass, so a force at the
        # floor point p under the hub carries the moment (p - com) x f, less its component
        # about the ankle axis e (the coxa's y axis through the hub), which the belt of the
        # level ankle carries to the coxa (tests/sim/test_sim_ankle_kinematics.py)
        hub = s[ix.hub_position_adr[w] : ix.hub_position_adr[w] + 3]
        floor_point = hub - np.array([0.0, 0.0, r])
        com = d.xipos[body]
        f3 = np.array([*(f * a_h + f_t * t_h), 0.0])
        coxa = ix.coxa_body[w]
        e = d.xmat[coxa].reshape(3, 3)[:, 1]
        m_e = float(np.cross(floor_point - hub, f3) @ e) * e
        moments.append(float(np.linalg.norm(m_e)))
        np.testing.assert_allclose(
            xf[3:], np.cross(floor_point - com, f3) - m_e, rtol=1e-9, atol=1e-12
        )
        np.testing.assert_allclose(d.xfrc_applied[coxa], [0, 0, 0, *m_e], rtol=1e-9, atol=1e-12)
        # second route, MuJoCo's own: the generalised force of the wheel's and the coxa's
        # (force, moment) at their centres of mass is that of the bare force at the floor point
        # plus the belt's pure moment (-m_e on the wheel, +m_e on the coxa)
        q_applied = np.zeros(m.nv)
        q_floor = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, xf[:3].copy(), xf[3:].copy(), com.copy(), body, q_applied)
        mujoco.mj_applyFT(m, d, np.zeros(3), m_e, d.xipos[coxa].copy(), coxa, q_applied)
        mujoco.mj_applyFT(m, d, f3, np.zeros(3), floor_point.copy(), body, q_floor)
        mujoco.mj_applyFT(m, d, np.zeros(3), -m_e, com.copy(), body, q_floor)
        mujoco.mj_applyFT(m, d, np.zeros(3), m_e, com.copy(), coxa, q_floor)
        np.testing.assert_allclose(q_applied, q_floor, rtol=1e-9, atol=1e-9)
        # its work is the slip power the loop reports, never negative; likewise the rolling
        # resistance's, equal to that of the hinge torque -f_t r of a rolling wheel
        assert acc[w, 1] == pytest.approx(-float(f) * v_ax, rel=1e-9, abs=1e-12)
        assert acc[w, 1] >= 0.0
        assert acc[w, 0] == pytest.approx(-float(f_t) * v_t, rel=1e-9) and acc[w, 0] > 0.0
        assert acc[w, 5] == pytest.approx(-float(f_t) * r, rel=1e-9)
    assert max(moments) > 0.05  # [N m]: loaded, slipping wheels (a zero moment would show)
    # MuJoCo's contacts carry the normal force only (condim 1): one row per loaded wheel, and
    # nothing else (the ankles levelled by kinematics: no belt rows)
    assert m.nv == 18 and d.nefc == d.ncon == 4
    assert np.all(d.contact.dim[: d.ncon] == 1)


def test_no_global_callback_is_installed():
    """The laws run in the step loop, not through MuJoCo's process-global callbacks."""
    simulate_skating(0.05, 0.15, 2 * PI, PI / 2, duration_s=2.0, warm_start=True)
    assert mujoco.get_mjcb_passive() is None
    assert mujoco.get_mjcb_control() is None


def test_compiled_loop_is_loaded_from_numba_cache_by_a_new_process():
    """A second process loads the step loop from numba's on-disk cache instead of compiling it
    (what each sweep worker does): the loop's cache hits there, counted by numba itself."""
    import subprocess
    import sys

    simulate_skating(0.05, 0.15, 2 * PI, PI / 2, duration_s=2.0, warm_start=True)  # cached now
    code = (
        "import math\n"
        "from locopower.sim.skating import simulate_skating\n"
        "from locopower.sim import _step_kernel\n"
        "simulate_skating(0.05, 0.15, 2 * math.pi, duration_s=2.0, warm_start=True)\n"
        "s = _step_kernel.run_blocks.stats\n"
        "print(sum(s.cache_hits.values()), sum(s.cache_misses.values()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    hits, misses = map(int, out.stdout.split())
    assert (hits, misses) == (1, 0), out.stderr


@pytest.fixture(scope="module")
def pair():
    """Slip-angle (default) and rigid runs of the same gait (d0 0.08 m, theta0 0.15 rad, 2 pi)."""
    kw = {"duration_s": 8.0}
    slip = simulate_skating(0.08, 0.15, 2 * PI, PI / 2, **kw)
    rigid = simulate_skating(
        0.08, 0.15, 2 * PI, PI / 2, params=SimParams(lateral_law="rigid"), **kw
    )
    return slip, rigid


@pytest.fixture(scope="module")
def half_omega():
    """The slip-angle run of ``pair`` at half the frequency (pi rad/s): 12 s, its early stop
    once steady (4 periods of 2 s after 4 s of settling)."""
    return simulate_skating(0.08, 0.15, PI, PI / 2, duration_s=12.0)


def test_default_law_slips_below_the_no_slip_speed(pair):
    slip, rigid = pair
    ms, mr = slip.metrics, rigid.metrics
    assert ms["lateral_law"] == "slip-angle"
    assert 0.5 < ms["speed_over_v_qs"] < 0.95
    assert mr["speed_over_v_qs"] == pytest.approx(1.0, abs=0.02)
    assert ms["slip_speed_mean_mps"] > 5 * mr["slip_speed_mean_mps"]
    assert ms["power_slip_w"] > 0.0 and mr["power_slip_w"] >= 0.0
    # the thrust-balance estimate of the warm start is within a few % of the result
    assert ms["expected_speed_mps"] == pytest.approx(ms["speed_mps"], rel=0.05)


def _independent_identity(res, d0_m, theta0_rad, omega_radps):
    """``mu_t v_qs / v`` from the test's own values: the spec's mu_t, the no-slip speed of the
    gait parameters, and the speed as the mean of the sampled forward velocity over the
    averaging window (not the code's displacement / time); checks that speed on the way."""
    t, win = res.t_s, res.window
    sel = (t > win.start_s) & (t <= win.end_s)
    v = float(np.mean(res.series["vx_mps"][sel]))
    # whole periods of a periodic ripple: the two speed routes agree to ~1e-5 (measured 4e-6)
    assert res.metrics["speed_mps"] == pytest.approx(v, rel=2e-4)
    v_qs = d0_m * omega_radps / theta0_rad
    return MU_T_SPEC * v_qs / v


def test_energy_identity_fast(pair, half_omega):
    """epsilon_wh ~= mu_t v_qs / v (notes/wheel-lateral-slip.md section 2) on three runs: the
    slip-angle law at 2 pi and pi rad/s (0.68 v_qs) and the rigid law (v_qs). The identity's
    value comes from the gait parameters and the velocity series, not from the code's metric.
    Tolerance 5 %: the identity holds for small steering angles only (measured 1.3-2.0 %); a
    P_wh without the slip work (eps_wh ~ mu_t) or a wrong speed misses it by 30 % or more."""
    assert MU_T_VINYL == MU_T_SPEC
    runs = ((pair[0], 2 * PI), (pair[1], 2 * PI), (half_omega, PI))
    for res, omega in runs:
        ms = res.metrics
        want = _independent_identity(res, 0.08, 0.15, omega)
        assert ms["eps_wh"] == pytest.approx(want, rel=0.05)
        assert ms["eps_wh_identity"] == pytest.approx(want, rel=1e-3)  # the reported value
    # the slip-angle runs are well below v_qs, so the identity is not just eps_wh = mu_t
    assert pair[0].metrics["eps_wh"] > 1.3 * MU_T_SPEC


def test_energy_balance_with_the_explicit_law(pair):
    """The net joint power goes into rolling resistance, the law's slip work, MuJoCo's
    rolling-direction friction and the soft normal contact."""
    ms = pair[0].metrics
    dissipated = (
        ms["power_roll_w"]
        + ms["power_slip_w"]
        + ms["power_contact_friction_w"]
        + ms["power_contact_normal_w"]
    )
    assert ms["power_j_net_w"] == pytest.approx(dissipated, rel=0.03)


def test_lower_wheel_load_chatter_than_rigid(pair):
    slip, rigid = pair
    assert slip.metrics["wheel_load_std_n"] < 0.85 * rigid.metrics["wheel_load_std_n"]


def test_eps_wh_does_not_depend_on_omega(pair, half_omega):
    """The slip-angle law is rate-independent, so halving omega halves the speed and leaves
    epsilon_wh unchanged (notes/wheel-lateral-slip.md section 3: 0.0392 vs 0.0388 over 1.57-9.42
    rad/s). Measured here 0.05 % and a speed ratio of 1.994; the limits (2 %, 3 %) allow for the
    shorter 2 pi run still drifting by ~0.3 %, while a rate-dependent law (force-dependent slip
    with a constant k) changes epsilon_wh by tens of % between these two omegas."""
    a, b = half_omega.metrics, pair[0].metrics
    assert b["eps_wh"] == pytest.approx(a["eps_wh"], rel=0.02)
    assert b["speed_mps"] / a["speed_mps"] == pytest.approx(2.0, rel=0.03)


def test_step_convergence(pair):
    """Default law: 1 ms and 0.5 ms agree (speed 0.5 %, every epsilon 5 %). The 1 ms run is the
    fixture's 8 s run; the 0.5 ms one has the same 5 ms blocks (10 substeps). Measured: speed
    0.015 %, eps_wh 0.01 %, eps_j 1.8 %, eps_e 3.3 % (the same at 16 s, so 8 s is long enough;
    notes section 3: 3-6 % in epsilon_e for a 0.5 ms step). A power that depended on the
    number of steps per block would double here."""
    coarse = pair[0].metrics
    fine = simulate_skating(
        0.08, 0.15, 2 * PI, PI / 2, duration_s=8.0, params=SimParams(timestep_s=0.0005),
        substeps=10,
    ).metrics  # fmt: skip
    assert fine["speed_mps"] == pytest.approx(coarse["speed_mps"], rel=0.005)
    for key in ("eps_wh", "eps_j", "eps_e"):
        assert fine[key] == pytest.approx(coarse[key], rel=0.05), key


@pytest.mark.slow
@pytest.mark.parametrize("theta0", [0.12, 0.15, 0.2])
def test_energy_identity_slow(theta0):
    res = simulate_skating(0.08, theta0, PI, PI / 2, duration_s=24.0)
    assert res.metrics["steady_state"]
    want = _independent_identity(res, 0.08, theta0, PI)
    assert res.metrics["eps_wh"] == pytest.approx(want, rel=0.05)


@pytest.mark.slow
def test_eps_wh_rises_below_theta0_0p1_slow():
    eps = {
        th: simulate_skating(0.08, th, PI, PI / 2, duration_s=30.0).metrics["eps_wh"]
        for th in (0.06, 0.1, 0.2)
    }
    assert eps[0.06] > 1.5 * eps[0.1]
    assert eps[0.1] > eps[0.2]
