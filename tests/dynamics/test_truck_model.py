"""Tractor-semitrailer (V3) model: fifth-wheel constraints, static equilibrium, spec sheet, hooks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

import dynamics
from dynamics.errors import ConfigError
from dynamics.physics import layout as mc
from dynamics.physics import model_truck as mt
from dynamics.physics.models import ModelSetup, advance_driveline, model_rhs
from dynamics.sim import integrate as it
from dynamics.sim.assemble_truck import truck_setup
from dynamics.vehicle.defaults import G_MPS2
from dynamics.vehicle.specsheet import vehicle_from_spec
from dynamics.vehicle.surfaces import get_surface

V3_SPEC = {
    "category": "truck_semitrailer",
    "engine": {"fuel": "diesel", "max_power_kw": 338, "max_power_rpm": 1800, "max_torque_nm": 2300,
               "max_torque_rpm": 1100},
    "transmission": {"gear_ratios": [14.9, 11.7, 9.1, 7.1, 5.6, 4.4, 3.4, 2.6, 2.0, 1.6, 1.3, 1.0],
                     "final_drive": 2.85, "type": "automated_manual"},
    "wheels": {"dynamic_radius_m": 0.49, "driven_axle": "rear"},
    "body": {"curb_mass_kg": 7500},
    "trailer": {"empty_mass_kg": 7000, "payload_kg": 20000},
}


@pytest.fixture(scope="module")
def v3() -> dynamics.Vehicle:
    return dynamics.load_vehicle("v3_tractor_semitrailer")


@njit(cache=True)
def _drift_run(model: int, y: np.ndarray, p: np.ndarray, rpm_tab: np.ndarray, tq_tab: np.ndarray,
               ratios: np.ndarray, ctrl: np.ndarray, dt: float, t_end: float) -> float:
    """RK4 exactly as dynamics.sim.integrate.rk4_run, returning the largest fifth-wheel gap [m] seen."""
    n = y.shape[0]
    k1, k2, k3, k4, tmp = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    diag = np.zeros(mc.N_DIAG)
    scratch = np.zeros(mc.N_DIAG)
    t = 0.0
    step = 0
    worst = 0.0
    model_rhs(model, t, y, p, rpm_tab, tq_tab, ratios, ctrl, k1, diag)
    while t < t_end - 0.5 * dt:
        if advance_driveline(model, t, y, p, rpm_tab, tq_tab, ratios, ctrl, diag):
            model_rhs(model, t, y, p, rpm_tab, tq_tab, ratios, ctrl, k1, diag)
        for i in range(n):
            tmp[i] = y[i] + 0.5 * dt * k1[i]
        model_rhs(model, t + 0.5 * dt, tmp, p, rpm_tab, tq_tab, ratios, ctrl, k2, scratch)
        for i in range(n):
            tmp[i] = y[i] + 0.5 * dt * k2[i]
        model_rhs(model, t + 0.5 * dt, tmp, p, rpm_tab, tq_tab, ratios, ctrl, k3, scratch)
        for i in range(n):
            tmp[i] = y[i] + dt * k3[i]
        model_rhs(model, t + dt, tmp, p, rpm_tab, tq_tab, ratios, ctrl, k4, scratch)
        for i in range(n):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        step += 1
        t = step * dt
        model_rhs(model, t, y, p, rpm_tab, tq_tab, ratios, ctrl, k1, diag)
        worst = max(worst, abs(diag[mc.D_GAP_X]), abs(diag[mc.D_GAP_Z]))
    return worst


def _run_drift(setup: ModelSetup, t_end: float, y0: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    y = (setup.y0 if y0 is None else y0).copy()
    ctrl = setup.ctrl0.copy()
    worst = _drift_run(setup.model, y, setup.p, setup.rpm_tab, setup.torque_tab, setup.ratios, ctrl, 0.005, t_end)
    return float(worst), y


def _diag(setup: ModelSetup, y: np.ndarray, ctrl: np.ndarray | None = None) -> np.ndarray:
    dy = np.zeros(mt.N_STATE)
    diag = np.zeros(mc.N_DIAG)
    mt.truck_rhs(0.0, y, setup.p, setup.rpm_tab, setup.torque_tab, setup.ratios,
                 setup.ctrl0 if ctrl is None else ctrl, dy, diag)
    return diag


def test_static_state_is_equilibrium(v3: dynamics.Vehicle) -> None:
    for slope, load in ((0.0, 0.0), (0.0, v3.payload_max_kg), (math.degrees(math.atan(0.05)), v3.payload_max_kg)):
        s = truck_setup(v3, get_surface("dry_asphalt"), slope, load)
        dy = np.zeros(mt.N_STATE)
        diag = np.zeros(mc.N_DIAG)
        mt.truck_rhs(0.0, s.y0, s.p, s.rpm_tab, s.torque_tab, s.ratios, s.ctrl0, dy, diag)
        assert np.max(np.abs(dy[mt.N_Q:2 * mt.N_Q])) < 1e-8
        assert abs(diag[mc.D_GAP_X]) < 1e-9 and abs(diag[mc.D_GAP_Z]) < 1e-9
        # all tyres together carry the whole combination
        total = v3.mass_without_load_kg + load
        assert diag[mc.D_FZ_TOTAL] == pytest.approx(total * G_MPS2 * math.cos(math.radians(slope)), rel=1e-9)


def test_fifth_wheel_reaction_matches_static_share(v3: dynamics.Vehicle) -> None:
    """Steady state after a disturbance (the trailer dropped 1 cm, violating the vertical constraint,
    with Baumgarte pulling it back) equals the static equilibrium, and that kingpin load is the
    semitrailer weight share of a beam pinned at the kingpin and resting on its tridem centre."""
    load = v3.payload_max_kg
    s = truck_setup(v3, get_surface("dry_asphalt"), 0.0, load, throttle=0.0)
    r_static = _diag(s, s.y0)[mc.D_FIFTH_Z]
    y0 = s.y0.copy()
    y0[mt.Z2] -= 0.01
    _, y = _run_drift(s, 30.0, y0)
    d = _diag(s, y)
    assert abs(d[mc.D_GAP_Z]) < 1e-6
    assert d[mc.D_FIFTH_Z] == pytest.approx(r_static, rel=1e-4)
    # statics of the sprung semitrailer: the kingpin load and the three suspension forces carry its
    # weight, and their moments about the kingpin balance it (the trailer's share, exactly)
    tr = v3.trailer
    assert tr is not None
    m2, c2 = s.p[mt.TK_M2], s.p[mt.TK_LK]
    fs = np.array([
        s.p[mt.AX_FS0 + k] - s.p[mt.AX_KS + k] * (y[mt.Z2] + s.p[mt.AX_L + k] * y[mt.TH2] - y[mt.ZU0 + k])
        for k in range(3, 6)
    ])
    x_from_kingpin = c2 - s.p[mt.AX_L + 3:mt.AX_L + 6]
    x_res = float(np.sum(fs * x_from_kingpin) / np.sum(fs))
    assert d[mc.D_FIFTH_Z] == pytest.approx(m2 * G_MPS2 * (x_res - c2) / x_res, rel=1e-6)
    assert d[mc.D_FIFTH_Z] + fs.sum() == pytest.approx(m2 * G_MPS2, rel=1e-6)
    # ... and it is close to the share of a beam resting on the tridem centre (pitch shifts the
    # tridem's resultant rearward by a few centimetres)
    x_tridem = float(np.mean([a.x_from_front_axle_m for a in tr.axles]))
    assert d[mc.D_FIFTH_Z] == pytest.approx(m2 * G_MPS2 * (x_tridem - c2) / x_tridem, rel=0.06)


def test_constraint_drift_below_1mm_over_300s(v3: dynamics.Vehicle) -> None:
    s = truck_setup(v3, get_surface("dry_asphalt"), math.degrees(math.atan(0.03)), v3.payload_max_kg)
    worst, y = _run_drift(s, 300.0)
    assert worst < 1e-3
    assert y[mt.N_Q] > 15.0  # it really drove up the grade for 300 s


def test_drift_without_baumgarte_also_small(v3: dynamics.Vehicle) -> None:
    """RK4 keeps the linear constraints exactly; Baumgarte only guards against round-off."""
    s = truck_setup(v3, get_surface("dry_asphalt"), 0.0, v3.payload_max_kg, baumgarte_omega_radps=0.0)
    worst, _ = _run_drift(s, 60.0)
    assert worst < 1e-6


def test_v3_spec_form_and_payload_override() -> None:
    v = vehicle_from_spec(V3_SPEC, "v3_spec")
    assert v.category == "truck_semitrailer" and v.trailer is not None
    assert v.trailer.payload_kg == 20000
    assert v.mass_without_load_kg == pytest.approx(7500 + 75 + 7000)
    assert v.gearbox.allow_skip_shift and v.gearbox.shift_time_s == 1.0
    r = dynamics.simulate_speed_up(v, 0.0, 10000.0, t_max_s=20.0)
    assert r.summary["model_version"].startswith("truck")
    assert r.summary["load_kg"] == 10000.0
    with pytest.raises(ConfigError):
        dynamics.simulate_speed_up(v, 0.0, v.payload_max_kg + 1.0)


def test_spec_errors() -> None:
    bad = dict(V3_SPEC, trailer={"empty_mass_kg": 7000, "payload": 1})
    with pytest.raises(ConfigError, match="trailer.payload"):
        vehicle_from_spec(bad)
    with pytest.raises(ConfigError, match="trailer"):
        vehicle_from_spec({k: v for k, v in V3_SPEC.items() if k != "trailer"})
    with pytest.raises(ConfigError, match="driven_axle"):
        vehicle_from_spec(dict(V3_SPEC, wheels={"dynamic_radius_m": 0.49, "driven_axle": "front"}))


def test_v3_config_is_40t_loaded(v3: dynamics.Vehicle) -> None:
    assert v3.mass_without_load_kg + v3.payload_max_kg == pytest.approx(40_000.0)
    assert v3.gearbox.n_gears == 12 and v3.gearbox.kind == "automated_manual"
    assert v3.gearbox.allow_skip_shift


def test_tandem_axles_share_torque(v3: dynamics.Vehicle) -> None:
    s = truck_setup(v3, get_surface("dry_asphalt"), 0.0, v3.payload_max_kg)
    assert s.p[mt.AX_SPLIT + 1] == s.p[mt.AX_SPLIT + 2] == 0.5
    assert s.p[mt.AX_SPLIT + 0] == s.p[mt.AX_SPLIT + 3] == 0.0


def test_retarder_and_engine_brake_hooks(v3: dynamics.Vehicle) -> None:
    """The hooks are off in the speed-up; switched on they slow the combination."""
    base = truck_setup(v3, get_surface("dry_asphalt"), 0.0, 0.0)
    stop = it.StopRule(t_max_s=30.0, v_stop_mps=0.0, accel_stop_mps2=-1e9)
    v_base = it.run_compiled(base, stop, it.IntegratorOptions())[0][-1, it.O_V]
    veh = dynamics.Vehicle(**{**v3.__dict__, "retarder_max_torque_nm": 1500.0, "engine_brake_torque_nm": 300.0})
    braked = truck_setup(veh, get_surface("dry_asphalt"), 0.0, 0.0, retarder_on=True, engine_brake_on=True)
    rec = it.run_compiled(braked, stop, it.IntegratorOptions())[0]
    assert rec[-1, it.O_V] < v_base
    assert abs(rec[-1, it.O_EDRIVE] - (rec[-1, it.O_EMECH] - rec[0, it.O_EMECH] + rec[-1, it.O_ELOSS]
                                       + rec[-1, it.O_ECOUP])) < 1e-4 * rec[-1, it.O_EDRIVE]
