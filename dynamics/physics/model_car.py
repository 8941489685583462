"""Equations of motion of the planar 7-DOF passenger car: pure functions of the state.

Generalized coordinates (road frame: x along the road, z normal to it, pitch θ nose-up):

    q = [x, z, θ, z_f, z_r, φ_f, φ_r]

State vector ``y`` (22 entries)::

    y[0:7]   q                                  [m, m, rad, m, m, rad, rad]
    y[7:14]  q̇                                  [m/s, m/s, rad/s, m/s, m/s, rad/s, rad/s]
    y[14:16] transient longitudinal slip κ_f, κ_r  (tyre relaxation length, see docs/model.md)
    y[16:22] energy integrals [J]: drive work at the wheels, aerodynamic, rolling, tyre slip,
             damping and brake dissipation (for the energy bookkeeping check)

The mass matrix is constant for a given driveline state (derivation in docs/model.md): a 2×2
block couples x and θ (the unsprung masses hang d below the sprung centre of gravity), every
other entry is diagonal. The driveline state selects the inertia reflected onto the driven wheels.

All functions here are :func:`dynamics.physics.kernels.kernel` s: numba-compiled, and also available as
pure Python through :func:`dynamics.physics.kernels.pure_python`. Parameters are packed into a float
array ``p`` with the indices of :mod:`dynamics.physics.layout` (see :mod:`dynamics.sim.assemble_car`).
"""

from __future__ import annotations

import math

import numpy as np

from dynamics.physics.driveline import drive_torque, driven_inertia
from dynamics.physics.kernels import kernel
from dynamics.physics.layout import (
    BRAKE_SPLIT_F,
    BRAKE_TORQUE,
    C_GEAR,
    C_MODE,
    CS_F,
    CS_R,
    CT_F,
    CT_R,
    D_AX,
    D_ENGINE_RAD,
    D_FX_F,
    D_FX_R,
    D_FZ_F,
    D_FZ_R,
    D_FZ_TOTAL,
    D_HUB,
    D_T_ENGINE,
    D_T_F,
    D_T_R,
    D_TRACTION_LIMITED,
    ETA,
    FZ0_F,
    FZ0_R,
    G_COS,
    G_SIN,
    HALF_RHO_CDA,
    JW_F,
    JW_R,
    KAPPA_PEAK,
    KS_F,
    KS_R,
    KT_F,
    KT_R,
    L0_F,
    L0_R,
    LF,
    LR,
    MTT,
    MU_F,
    MU_R,
    MXT,
    MXX,
    MZ,
    OMEGA_EPS,
    R0_F,
    R0_R,
    RDYN,
    RR_COEFF,
    SIGMA,
    SPLIT_F,
    SPLIT_R,
    TCS_GAIN,
    TCS_ON,
)
from dynamics.physics.tyre import peak_coefficient, tyre_fx

N_STATE = 22
N_Q = 7
#: number of axles (slip states) of the car
N_AXLES = 2


@kernel
def car_rhs(
    t: float,
    y: np.ndarray,
    p: np.ndarray,
    rpm_tab: np.ndarray,
    tq_tab: np.ndarray,
    ratios: np.ndarray,
    ctrl: np.ndarray,
    dy: np.ndarray,
    diag: np.ndarray,
) -> None:
    """Right-hand side dy/dt of the car for driveline state ``ctrl``; writes ``dy`` and ``diag``."""
    mode = int(ctrl[C_MODE])
    ratio = ratios[int(ctrl[C_GEAR])]
    z, th, zf, zr = y[1], y[2], y[3], y[4]
    vx, vz, thd, zfd, zrd, wf, wr = y[7], y[8], y[9], y[10], y[11], y[12], y[13]
    kf, kr = y[14], y[15]
    rdyn = p[RDYN]

    # tyre radial force, no tension (lift-off)
    pen_f = p[R0_F] - zf
    pen_r = p[R0_R] - zr
    fz_f = 0.0
    fz_r = 0.0
    if pen_f > 0.0:
        fz_f = max(0.0, p[KT_F] * pen_f - p[CT_F] * zfd)
    if pen_r > 0.0:
        fz_r = max(0.0, p[KT_R] * pen_r - p[CT_R] * zrd)
    fx_f = tyre_fx(kf, fz_f, p[FZ0_F], p)
    fx_r = tyre_fx(kr, fz_r, p[FZ0_R], p)

    # suspension springs and dampers between body attachment points and unsprung masses
    dl_f = z + p[LF] * th - zf
    dl_r = z + p[LR] * th - zr
    ddl_f = vz + p[LF] * thd - zfd
    ddl_r = vz + p[LR] * thd - zrd
    fs_f = p[KS_F] * (p[L0_F] - dl_f) - p[CS_F] * ddl_f
    fs_r = p[KS_R] * (p[L0_R] - dl_r) - p[CS_R] * ddl_r

    f_aero = p[HALF_RHO_CDA] * vx * abs(vx)
    m_rr_f = p[RR_COEFF] * fz_f * rdyn * math.tanh(wf / p[OMEGA_EPS])
    m_rr_r = p[RR_COEFF] * fz_r * rdyn * math.tanh(wr / p[OMEGA_EPS])

    # driveline
    omega_e = ratio * (p[SPLIT_F] * wf + p[SPLIT_R] * wr)
    t_engine = drive_torque(t, mode, omega_e, vx, p, rpm_tab, tq_tab, ctrl)
    t_wheels = p[ETA] * ratio * t_engine
    t_f = p[SPLIT_F] * t_wheels
    t_r = p[SPLIT_R] * t_wheels
    j_f = driven_inertia(p[SPLIT_F], p[JW_F], mode, ratio, p)
    j_r = driven_inertia(p[SPLIT_R], p[JW_R], mode, ratio, p)

    # wheel-spin limit: cap drive torque so that slip stays at or below the peak-force slip
    limited = 0.0
    if p[TCS_ON] > 0.0:
        ax_est = (fx_f + fx_r - f_aero - p[MXX] * p[G_SIN]) / p[MXX]
        if t_f > 0.0:
            fpk = peak_coefficient(fz_f, p[FZ0_F], p) * fz_f
            cap = fpk * rdyn + m_rr_f + j_f * ax_est / rdyn + p[TCS_GAIN] * (p[KAPPA_PEAK] - kf) * fpk * rdyn
            if t_f > cap:
                t_f = max(cap, 0.0)
                limited = 1.0
        if t_r > 0.0:
            fpk = peak_coefficient(fz_r, p[FZ0_R], p) * fz_r
            cap = fpk * rdyn + m_rr_r + j_r * ax_est / rdyn + p[TCS_GAIN] * (p[KAPPA_PEAK] - kr) * fpk * rdyn
            if t_r > cap:
                t_r = max(cap, 0.0)
                limited = 1.0

    tb_f = 0.0
    tb_r = 0.0
    if p[BRAKE_TORQUE] != 0.0:
        tb_f = p[BRAKE_TORQUE] * p[BRAKE_SPLIT_F] * math.tanh(wf / p[OMEGA_EPS])
        tb_r = p[BRAKE_TORQUE] * (1.0 - p[BRAKE_SPLIT_F]) * math.tanh(wr / p[OMEGA_EPS])

    # generalized forces (virtual work, docs/model.md)
    mu_sum = p[MU_F] + p[MU_R]
    q_x = fx_f + fx_r - f_aero - p[MXX] * p[G_SIN]
    q_th = (
        p[LF] * fs_f + p[LR] * fs_r + p[D_HUB] * (fx_f + fx_r) - mu_sum * p[D_HUB] * p[G_SIN] + t_f + t_r - tb_f - tb_r
    )
    q_z = fs_f + fs_r - p[MZ] * p[G_COS]
    q_zf = fz_f - fs_f - p[MU_F] * p[G_COS]
    q_zr = fz_r - fs_r - p[MU_R] * p[G_COS]
    q_wf = t_f - tb_f - fx_f * rdyn - m_rr_f
    q_wr = t_r - tb_r - fx_r * rdyn - m_rr_r

    det = p[MXX] * p[MTT] - p[MXT] * p[MXT]
    for i in range(N_Q):
        dy[i] = y[N_Q + i]
    dy[7] = (p[MTT] * q_x - p[MXT] * q_th) / det
    dy[8] = q_z / p[MZ]
    dy[9] = (p[MXX] * q_th - p[MXT] * q_x) / det
    dy[10] = q_zf / p[MU_F]
    dy[11] = q_zr / p[MU_R]
    dy[12] = q_wf / j_f
    dy[13] = q_wr / j_r

    # transient slip with relaxation length σ: σ·dκ/dt + |v|·κ = r·ω − v
    v_hub = vx + p[D_HUB] * thd
    dy[14] = (rdyn * wf - v_hub - abs(v_hub) * kf) / p[SIGMA]
    dy[15] = (rdyn * wr - v_hub - abs(v_hub) * kr) / p[SIGMA]

    # energy integrals
    dy[16] = t_f * (wf + thd) + t_r * (wr + thd)
    dy[17] = f_aero * vx
    dy[18] = m_rr_f * wf + m_rr_r * wr
    dy[19] = fx_f * (rdyn * wf - v_hub) + fx_r * (rdyn * wr - v_hub)
    damp = p[CS_F] * ddl_f * ddl_f + p[CS_R] * ddl_r * ddl_r
    damp -= (fz_f - p[KT_F] * max(pen_f, 0.0)) * zfd
    damp -= (fz_r - p[KT_R] * max(pen_r, 0.0)) * zrd
    dy[20] = damp
    dy[21] = tb_f * (wf + thd) + tb_r * (wr + thd)

    diag[D_FZ_F] = fz_f
    diag[D_FZ_R] = fz_r
    diag[D_FX_F] = fx_f
    diag[D_FX_R] = fx_r
    diag[D_T_F] = t_f
    diag[D_T_R] = t_r
    diag[D_ENGINE_RAD] = omega_e
    diag[D_TRACTION_LIMITED] = limited
    diag[D_T_ENGINE] = t_engine
    diag[D_AX] = dy[7]
    diag[D_FZ_TOTAL] = fz_f + fz_r


@kernel
def mechanical_energy(y: np.ndarray, p: np.ndarray, ratios: np.ndarray, ctrl: np.ndarray) -> float:
    """Kinetic + gravitational + elastic energy [J] of the car in driveline state ``ctrl``."""
    mode = int(ctrl[C_MODE])
    ratio = ratios[int(ctrl[C_GEAR])]
    vx, vz, thd, zfd, zrd, wf, wr = y[7], y[8], y[9], y[10], y[11], y[12], y[13]
    j_f = driven_inertia(p[SPLIT_F], p[JW_F], mode, ratio, p)
    j_r = driven_inertia(p[SPLIT_R], p[JW_R], mode, ratio, p)
    kin = 0.5 * (p[MXX] * vx * vx + 2.0 * p[MXT] * vx * thd + p[MTT] * thd * thd)
    kin += 0.5 * (p[MZ] * vz * vz + p[MU_F] * zfd * zfd + p[MU_R] * zrd * zrd)
    kin += 0.5 * (j_f * wf * wf + j_r * wr * wr)
    x, z, th, zf, zr = y[0], y[1], y[2], y[3], y[4]
    mu_sum = p[MU_F] + p[MU_R]
    grav = p[MXX] * p[G_SIN] * x + mu_sum * p[D_HUB] * p[G_SIN] * th
    grav += p[G_COS] * (p[MZ] * z + p[MU_F] * zf + p[MU_R] * zr)
    dl_f = z + p[LF] * th - zf
    dl_r = z + p[LR] * th - zr
    elastic = 0.5 * p[KS_F] * (p[L0_F] - dl_f) ** 2 + 0.5 * p[KS_R] * (p[L0_R] - dl_r) ** 2
    pen_f = max(p[R0_F] - zf, 0.0)
    pen_r = max(p[R0_R] - zr, 0.0)
    elastic += 0.5 * p[KT_F] * pen_f * pen_f + 0.5 * p[KT_R] * pen_r * pen_r
    return kin + grav + elastic


