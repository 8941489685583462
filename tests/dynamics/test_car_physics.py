"""Physics checks of the 7-DOF car: each test names the law it checks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dynamics import load_vehicle, simulate_speed_up, steady_top_speed_mps
from dynamics.physics.powertrain import wheel_force_per_gear
from dynamics.sim.integrate import IntegratorOptions
from dynamics.vehicle.defaults import AIR_DENSITY_KGPM3, G_MPS2
from dynamics.vehicle.surfaces import SURFACES


@pytest.fixture(scope="module")
def v1():
    return load_vehicle("v1_pc_si")


def effective_mass_kg(vehicle, gear: int, load_kg: float = 0.0) -> float:
    """Mass plus rotating inertia reflected to the wheels in ``gear`` (index from 0)."""
    ratio = vehicle.gearbox.total_ratios()[gear]
    r = vehicle.tyre.dynamic_radius_m
    j_wheels = 2 * 2 * vehicle.tyre.wheel_inertia_kgm2
    j_drive = vehicle.gearbox.efficiency * (vehicle.engine.inertia_kgm2 + vehicle.gearbox.input_inertia_kgm2) * ratio**2
    return vehicle.mass_without_load_kg + load_kg + (j_wheels + j_drive) / r**2


def quasi_static_acceleration(vehicle, gear: int, v_mps: np.ndarray, slope_deg: float) -> np.ndarray:
    """(F_n(v) − aero − rolling − grade) / m_eff, independent of the multibody model."""
    force = wheel_force_per_gear(vehicle, v_mps)[gear]
    alpha = math.radians(slope_deg)
    m = vehicle.mass_without_load_kg
    aero = 0.5 * AIR_DENSITY_KGPM3 * vehicle.body.cd * vehicle.body.frontal_area_m2 * v_mps**2
    resist = aero + vehicle.tyre.rolling_resistance_coeff * m * G_MPS2 * math.cos(alpha) + m * G_MPS2 * math.sin(alpha)
    return (force - resist) / effective_mass_kg(vehicle, gear)


def in_gear_samples(result, gear: int, settle_s: float = 1.5):
    """Samples in ``gear`` (1-based in the series), away from shifts and suspension transients."""
    s = result.series
    t, g = s["t_s"], s["gear"]
    mask = (g == gear) & ~s["shift_in_progress"] & ~s["traction_limited"]
    idx = np.flatnonzero(mask)
    t_start = t[idx[0]] if idx.size else 0.0
    return mask & (t > t_start + settle_s)


def test_rigid_road_without_slip_matches_quasi_static_traction_characteristic(v1):
    stiff = dataclasses.replace(v1, tyre=dataclasses.replace(v1.tyre, slip_stiffness_scale=50.0))
    result = simulate_speed_up(stiff, options=IntegratorOptions(dt_s=0.0005))
    s = result.series
    for gear in (2, 3, 4):
        mask = in_gear_samples(result, gear)
        assert mask.sum() > 50
        expected = quasi_static_acceleration(v1, gear - 1, s["v_mps"][mask], 0.0)
        np.testing.assert_allclose(s["a_mps2"][mask], expected, rtol=0.02, atol=0.01)


def test_speed_up_ends_within_two_percent_of_the_steady_top_speed(v1):
    result = simulate_speed_up(v1)
    v_top = steady_top_speed_mps(v1)
    assert result.summary["stop_reason"] == "top_speed"
    assert result.summary["v_max_kmh"] / 3.6 == pytest.approx(0.98 * v_top, rel=0.002)


@pytest.mark.parametrize(("preset", "slope_deg"), [("v1_pc_si", 0.0), ("v2_pc_ci", 0.0), ("v2_pc_ci", 12.0)])
def test_terminal_speed_equals_the_force_balance_top_or_crawl_speed(preset, slope_deg):
    vehicle = load_vehicle(preset)
    result = simulate_speed_up(vehicle, slope_deg=slope_deg, t_max_s=400.0, accel_stop_mps2=0.0,
                               top_speed_fraction=0.0)
    v_top = steady_top_speed_mps(vehicle, slope_deg=slope_deg)
    # The quasi-static balance has no tyre slip. With slip κ the engine turns (1 + κ) faster at the
    # same road speed, which moves the balance point by at most about κ.
    slip = max(result.series["slip_front"][-1], result.series["slip_rear"][-1])
    assert abs(result.summary["v_max_kmh"] / 3.6 / v_top - 1.0) <= slip + 0.003


def common_gear_grid(a, b, gear: int, n: int = 15) -> np.ndarray:
    """Speeds covered in ``gear`` by both runs (inside the settled in-gear samples)."""
    va = a.series["v_mps"][in_gear_samples(a, gear)]
    vb = b.series["v_mps"][in_gear_samples(b, gear)]
    lo, hi = max(va.min(), vb.min()), min(va.max(), vb.max())
    assert hi > lo + 2.0, "the two runs share too little speed range in this gear"
    return np.linspace(lo + 0.5, hi - 0.5, n)


def accel_at(result, gear: int, v_grid: np.ndarray) -> np.ndarray:
    mask = in_gear_samples(result, gear)
    return np.interp(v_grid, result.series["v_mps"][mask], result.series["a_mps2"][mask])


def test_uphill_lowers_acceleration_by_g_sin_alpha(v1):
    flat = simulate_speed_up(v1, slope_deg=0.0)
    up = simulate_speed_up(v1, slope_deg=4.0)
    gear = 3
    v_grid = common_gear_grid(flat, up, gear)
    drop = accel_at(flat, gear, v_grid) - accel_at(up, gear, v_grid)
    g_sin = G_MPS2 * math.sin(math.radians(4.0))
    # exactly: m·g·sin α over the effective mass (rotating inertia); "about g·sin α" within that share
    expected = v1.mass_without_load_kg * g_sin / effective_mass_kg(v1, gear - 1)
    np.testing.assert_allclose(drop, expected, rtol=0.03)
    assert np.all(np.abs(drop - g_sin) < 0.15 * g_sin)


def peak_mu(vehicle, surface: str, fz_axle_n: np.ndarray) -> np.ndarray:
    """μ(F_z) = D·(1 + p_Dx2·(F_z − F_z0)/F_z0) per axle (two tyres)."""
    fz0 = 2 * vehicle.tyre.nominal_load_n
    return SURFACES[surface].d * (1.0 + vehicle.tyre.peak_load_sensitivity * (fz_axle_n - fz0) / fz0)


@pytest.mark.parametrize("surface", ["dry_asphalt", "wet_asphalt", "snow", "ice"])
@pytest.mark.parametrize("slope_deg", [0.0, 6.0])
def test_acceleration_never_exceeds_the_friction_bound(v1, surface, slope_deg):
    result = simulate_speed_up(v1, slope_deg=slope_deg, surface=surface, t_max_s=25.0)
    s = result.series
    alpha = math.radians(slope_deg)
    m = v1.mass_without_load_kg
    forward = s["v_mps"] >= 0.0  # rolling backwards, resistances push forwards
    # the driven (front) axle cannot push harder than μ(F_z)·F_z; grade acts on the whole car
    bound = peak_mu(v1, surface, s["fz_front_n"]) * s["fz_front_n"] / m - G_MPS2 * math.sin(alpha)
    assert np.all(s["a_mps2"][forward] <= bound[forward] + 1e-6)
    if result.summary["stop_reason"] == "rolled_back":
        return
    # the paper's form with the largest front-axle share seen: μ·g·cos α·share − g·sin α
    share = s["fz_front_n"].max() / (m * G_MPS2 * math.cos(alpha))
    mu = peak_mu(v1, surface, s["fz_front_n"]).max()
    assert result.summary["a_peak_mps2"] <= mu * G_MPS2 * math.cos(alpha) * share - G_MPS2 * math.sin(alpha)


def test_ice_launch_is_traction_limited(v1):
    result = simulate_speed_up(v1, surface="ice", t_max_s=20.0)
    assert result.summary["traction_limited"]
    assert result.summary["a_peak_mps2"] < 0.1 * G_MPS2


def test_upgrade_steeper_than_the_friction_allows_rolls_back(v1):
    # ice: μ ≈ 0.1 < tan 8°: the car cannot hold itself, however much it spins its wheels
    result = simulate_speed_up(v1, slope_deg=8.0, surface="ice", t_max_s=20.0)
    assert result.summary["stop_reason"] == "rolled_back"


@pytest.mark.parametrize("load_kg", [200.0, 440.0])
def test_added_load_lowers_acceleration(v1, load_kg):
    empty = simulate_speed_up(v1)
    loaded = simulate_speed_up(v1, load_kg=load_kg)
    assert loaded.summary["t_0_100_s"] > empty.summary["t_0_100_s"]
    gear = 3
    v_grid = common_gear_grid(empty, loaded, gear)
    assert np.all(accel_at(loaded, gear, v_grid) < accel_at(empty, gear, v_grid))


def test_load_transfer_to_the_rear_axle_emerges_as_tyre_force_times_cg_height_over_wheelbase(v1):
    result = simulate_speed_up(v1, t_max_s=15.0)
    s = result.series
    mask = in_gear_samples(result, 2)
    fx_total = s["fx_front_n"][mask] + s["fx_rear_n"][mask]
    transfer = s["fz_front_n"][0] - s["fz_front_n"][mask]
    expected = fx_total * v1.body.cog_height_m / v1.wheelbase_m
    # Averaged over the pitch oscillation. The pitch balance adds the rolling-resistance moments and the
    # wheels' J·ω̇ reacted by the body to h·ΣF_x (docs/model.md): together 5 ± 3 % here.
    assert transfer.mean() == pytest.approx(expected.mean(), rel=0.08)
    assert transfer.mean() > expected.mean()
    total = s["fz_front_n"][mask] + s["fz_rear_n"][mask]
    np.testing.assert_allclose(total, v1.mass_without_load_kg * G_MPS2, rtol=0.01)


@pytest.mark.parametrize("slope_deg", [0.0, 6.0, -4.0])
def test_energy_bookkeeping_closes(v1, slope_deg):
    result = simulate_speed_up(v1, slope_deg=slope_deg)
    assert abs(result.summary["energy_residual_rel"]) < 1e-5


def test_same_inputs_give_the_same_trajectory(v1):
    a = simulate_speed_up(v1, slope_deg=2.0, load_kg=100.0)
    b = simulate_speed_up(v1, slope_deg=2.0, load_kg=100.0)
    for key in a.series:
        np.testing.assert_array_equal(a.series[key], b.series[key])


def test_dugoff_tyre_gives_the_same_untraction_limited_acceleration(v1):
    dugoff = dataclasses.replace(v1, tyre=dataclasses.replace(v1.tyre, model="dugoff"))
    mf = simulate_speed_up(v1)
    du = simulate_speed_up(dugoff)
    assert du.summary["t_0_100_s"] == pytest.approx(mf.summary["t_0_100_s"], rel=0.05)
    assert du.summary["v_max_kmh"] == pytest.approx(mf.summary["v_max_kmh"], rel=0.01)


def test_lsoda_with_python_rhs_agrees_with_the_compiled_path(v1):
    compiled = simulate_speed_up(v1)
    lsoda = simulate_speed_up(v1, integrator="LSODA")
    assert lsoda.summary["t_0_100_s"] == pytest.approx(compiled.summary["t_0_100_s"], rel=0.005)
    assert lsoda.summary["n_shifts"] == compiled.summary["n_shifts"]


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["rk4", "RK45", "RK23", "DOP853", "Radau", "BDF"])
def test_every_integrator_agrees_with_the_compiled_path(v1, integrator):
    compiled = simulate_speed_up(v1)
    other = simulate_speed_up(v1, integrator=integrator)
    assert other.summary["t_0_100_s"] == pytest.approx(compiled.summary["t_0_100_s"], rel=0.005)
    assert other.summary["v_max_kmh"] == pytest.approx(compiled.summary["v_max_kmh"], rel=0.005)
