"""Full-load curves, the quasi-static traction characteristic and the steady top speed.

These are the paper's Fig. 2a/2b quantities: the driving force at the wheels F_n = f(v) for each
gear, its envelope, and where the envelope meets the driving resistance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from dynamics.errors import ConfigError
from dynamics.vehicle.defaults import AIR_DENSITY_KGPM3, G_MPS2, CategoryDefaults
from dynamics.vehicle.params import Vehicle

RPM_TO_RAD = math.pi / 30.0
#: ESTIMATE (one rule for every turbocharged engine, see docs/model.md): the torque plateau ends at
#: this fraction of the speed at which the peak torque would deliver rated power.
TURBO_PLATEAU_POWER_FRACTION = 0.95
#: speed band below the rev limit over which the limiter cuts torque to zero [rpm]
LIMITER_BAND_RPM = 100.0


def generated_full_load_curve(
    fuel: str,
    max_power_kw: float,
    max_power_rpm: float,
    max_torque_nm: float,
    max_torque_rpm: float,
    max_torque_rpm_end: float | None,
    idle_rpm: float,
    rev_limit_rpm: float,
    defaults: CategoryDefaults,
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Full-load torque table [rpm], [N·m] from spec-sheet peak power and torque figures.

    Shape (one rule per fuel, see docs/model.md): torque rises from idle to its peak, stays on the
    plateau up to ``max_torque_rpm_end``, falls to P_max/ω at rated speed and to
    ``power_at_rev_limit_fraction``·P_max/ω at the rev limit; shape-preserving cubic interpolation,
    with power capped at P_max. A torque peak at or below 2500 rpm marks a turbocharged engine
    (flat low-speed torque, a plateau up to ``TURBO_PLATEAU_POWER_FRACTION`` of the speed where the
    peak torque reaches rated power, unless the spec gives the plateau end); SI and CI differ in
    idle and rev-limit defaults.
    """
    if not idle_rpm < max_torque_rpm < max_power_rpm < rev_limit_rpm:
        raise ConfigError(
            "engine",
            f"speeds must satisfy idle ({idle_rpm:g}) < max_torque_rpm ({max_torque_rpm:g}) < "
            f"max_power_rpm ({max_power_rpm:g}) < rev limit ({rev_limit_rpm:g})",
        )
    p_max_w = max_power_kw * 1000.0
    t_at_power = p_max_w / (max_power_rpm * RPM_TO_RAD)
    if t_at_power > max_torque_nm * 1.0001:
        raise ConfigError(
            "engine.max_torque_nm",
            f"{max_torque_nm:g} N·m is below the torque at rated power ({t_at_power:.0f} N·m)",
        )
    turbo = max_torque_rpm <= 2500.0
    idle_fraction = defaults.idle_torque_fraction_turbo if turbo else defaults.idle_torque_fraction_na
    rpm = [idle_rpm, max_torque_rpm]
    torque = [idle_fraction * max_torque_nm, max_torque_nm]
    if max_torque_rpm_end is None and turbo:
        # A turbocharged engine holds its peak torque until the constant-torque line nears rated
        # power: the plateau ends at TURBO_PLATEAU_POWER_FRACTION of the speed where T_max·ω = P_max.
        n_star = p_max_w / max_torque_nm / RPM_TO_RAD
        plateau_end = TURBO_PLATEAU_POWER_FRACTION * min(n_star, max_power_rpm)
        if plateau_end > max_torque_rpm:
            max_torque_rpm_end = plateau_end
    if max_torque_rpm_end is not None:
        if not max_torque_rpm <= max_torque_rpm_end < max_power_rpm:
            raise ConfigError(
                "engine.max_torque_rpm_end", "must lie between max_torque_rpm and max_power_rpm"
            )
        if max_torque_rpm_end > max_torque_rpm:
            rpm.append(max_torque_rpm_end)
            torque.append(max_torque_nm)
    rpm += [max_power_rpm, rev_limit_rpm]
    torque += [t_at_power, defaults.power_at_rev_limit_fraction * p_max_w / (rev_limit_rpm * RPM_TO_RAD)]
    grid = np.arange(idle_rpm, rev_limit_rpm + 1e-9, 50.0)
    if grid[-1] < rev_limit_rpm:
        grid = np.append(grid, rev_limit_rpm)
    table = PchipInterpolator(np.array(rpm), np.array(torque))(grid)
    table = np.minimum(table, p_max_w / (grid * RPM_TO_RAD))
    table = np.minimum(table, max_torque_nm)
    return tuple(float(r) for r in grid), tuple(float(t) for t in table)


def wheel_force_per_gear(vehicle: Vehicle, v_mps: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quasi-static full-load driving force at the wheels [N], shape (n_gears, len(v)).

    F_n(v) = η·i·T(i·v/r)/r, with the rev limiter's cut over the last ``LIMITER_BAND_RPM``; NaN where
    the engine would run below idle (except first gear, which can slip the clutch) or above the limit.
    """
    eng, gb = vehicle.engine, vehicle.gearbox
    r = vehicle.tyre.dynamic_radius_m
    out = np.full((gb.n_gears, v_mps.size), np.nan)
    for g, ratio in enumerate(gb.total_ratios()):
        rpm = ratio * v_mps / r / RPM_TO_RAD
        torque = np.interp(np.maximum(rpm, eng.idle_rpm), eng.full_load_rpm, eng.full_load_torque_nm)
        torque = torque * np.clip((eng.rev_limit_rpm - rpm) / LIMITER_BAND_RPM, 0.0, 1.0)
        force = gb.efficiency * ratio * torque / r
        ok = rpm <= eng.rev_limit_rpm
        if g > 0:
            ok &= rpm >= eng.idle_rpm
        out[g, ok] = force[ok]
    return out


@dataclass(frozen=True)
class TractionCharacteristic:
    """Traction characteristic on a grid of speeds (paper Fig. 2)."""

    v_mps: NDArray[np.float64]
    force_per_gear_n: NDArray[np.float64]
    envelope_n: NDArray[np.float64]
    resistance_n: NDArray[np.float64]


def driving_resistance_n(
    vehicle: Vehicle, v_mps: NDArray[np.float64], slope_deg: float, load_kg: float
) -> NDArray[np.float64]:
    """Road load [N]: aerodynamic drag, rolling resistance and grade, at steady speed ``v_mps``."""
    mass = vehicle.mass_without_load_kg + load_kg
    alpha = math.radians(slope_deg)
    body = vehicle.body
    cd_a = body.cd * body.frontal_area_m2
    if vehicle.trailer is not None:
        cd_a = (body.cd + vehicle.trailer.cd_increment) * body.frontal_area_m2
    aero = 0.5 * AIR_DENSITY_KGPM3 * cd_a * v_mps**2
    rolling = vehicle.tyre.rolling_resistance_coeff * mass * G_MPS2 * math.cos(alpha)
    return aero + rolling + mass * G_MPS2 * math.sin(alpha)


def traction_characteristic(
    vehicle: Vehicle, slope_deg: float = 0.0, load_kg: float = 0.0, v_max_mps: float | None = None, n: int = 400
) -> TractionCharacteristic:
    """Driving force per gear, envelope and resistance on ``n`` speeds from 0 to ``v_max_mps``."""
    if v_max_mps is None:
        r = vehicle.tyre.dynamic_radius_m
        v_max_mps = vehicle.engine.rev_limit_rpm * RPM_TO_RAD * r / min(vehicle.gearbox.total_ratios())
    v = np.linspace(0.0, v_max_mps, n)
    per_gear = wheel_force_per_gear(vehicle, v)
    envelope = np.nanmax(np.where(np.isnan(per_gear), -np.inf, per_gear), axis=0)
    envelope[~np.isfinite(envelope)] = np.nan
    return TractionCharacteristic(v, per_gear, envelope, driving_resistance_n(vehicle, v, slope_deg, load_kg))


def steady_top_speed_mps(
    vehicle: Vehicle, slope_deg: float = 0.0, load_kg: float = 0.0, traction_limit_n: float = math.inf
) -> float:
    """Highest speed [m/s] at which the force envelope (capped by ``traction_limit_n``) still meets the
    driving resistance: the top speed on the flat, the crawl speed on an upgrade (at most the set speed
    of a road-speed limiter). 0 if it never does."""
    v_limit = vehicle.road_speed_limit_kmh / 3.6 if vehicle.road_speed_limit_kmh > 0 else math.inf
    tc = traction_characteristic(vehicle, slope_deg, load_kg, n=4000)
    surplus = np.minimum(np.nan_to_num(tc.envelope_n, nan=-np.inf), traction_limit_n) - tc.resistance_n
    ok = np.flatnonzero(surplus >= 0.0)
    if ok.size == 0:
        return 0.0
    i = int(ok[-1])
    if i + 1 >= tc.v_mps.size or not np.isfinite(surplus[i + 1]):
        return min(float(tc.v_mps[i]), v_limit)
    # linear interpolation of the zero crossing
    s0, s1 = surplus[i], surplus[i + 1]
    return min(float(tc.v_mps[i] + (tc.v_mps[i + 1] - tc.v_mps[i]) * s0 / (s0 - s1)), v_limit)
