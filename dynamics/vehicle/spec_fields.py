"""Spec-sheet fields shared by every category: reading checked numbers, sections and choices, and the
engine and gearbox blocks, which cars and trucks describe alike. Raises :class:`ConfigError` naming the field."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from dynamics.errors import ConfigError
from dynamics.physics.powertrain import generated_full_load_curve
from dynamics.vehicle.defaults import CategoryDefaults
from dynamics.vehicle.params import FUELS, GEARBOX_TYPES, EngineParams, GearboxParams

#: allowed fields per spec-sheet section ("" is the top level); a section not listed is checked by its category
SPEC_FIELDS = {
    "": {"name", "category", "engine", "transmission", "wheels", "body", "load", "trailer", "sources", "tyre"},
    "engine": {
        "fuel", "max_power_kw", "max_power_rpm", "max_torque_nm", "max_torque_rpm", "max_torque_rpm_end",
        "torque_curve", "idle_rpm", "rev_limit_rpm", "inertia_kgm2", "launch_rpm", "displacement_cc",
    },
    "transmission": {"gear_ratios", "final_drive", "type", "efficiency", "shift_time_s"},
    "wheels": {"dynamic_radius_m", "driven_axle", "tyre_size", "inertia_kgm2"},
    "body": {
        "curb_mass_kg", "cd", "frontal_area_m2", "wheelbase_m", "cog_height_m", "width_m", "height_m",
        "length_m", "payload_max_kg", "mass_convention",
    },
    "load": {"from_front_axle_m", "height_m"},
    "tyre": {"model", "relaxation_length_m", "rolling_resistance_coeff"},
}


def number(section: Mapping[str, Any], key: str, path: str, *, positive: bool = True,
           default: float | None = None, allow_zero: bool = False) -> float:
    """Read a finite number ``section[key]``; raise ConfigError naming ``path.key`` otherwise."""
    field = f"{path}.{key}" if path else key
    if key not in section or section[key] is None:
        if default is None:
            raise ConfigError(field, "missing")
        return default
    value = section[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(field, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(field, f"must be finite, got {value!r}")
    if positive and (value < 0 or (value == 0 and not allow_zero)):
        raise ConfigError(field, f"must be {'non-negative' if allow_zero else 'positive'}, got {value:g}")
    return value


def section(spec: Mapping[str, Any], key: str, required: bool = True) -> Mapping[str, Any]:
    """The mapping ``spec[key]``, checked for unknown keys."""
    value = spec.get(key)
    if value is None:
        if required:
            raise ConfigError(key, "missing")
        return {}
    if not isinstance(value, Mapping):
        raise ConfigError(key, f"must be a mapping, got {type(value).__name__}")
    unknown = set(value) - SPEC_FIELDS.get(key, set(value))
    if unknown:
        allowed = ", ".join(sorted(SPEC_FIELDS[key]))
        raise ConfigError(f"{key}.{sorted(unknown)[0]}", f"unknown field; allowed: {allowed}")
    return value


def choice(sec: Mapping[str, Any], key: str, path: str, options: tuple[str, ...]) -> str:
    """Read ``sec[key]`` that must be one of ``options``."""
    value = sec.get(key)
    if value not in options:
        raise ConfigError(f"{path}.{key}", f"must be one of {', '.join(options)}, got {value!r}")
    return str(value)


#: plausible engine displacements [cm³]: a 50 cc moped engine … a 30 l marine-derived truck engine
DISPLACEMENT_RANGE_CC = (50.0, 30_000.0)


def default_engine_inertia_kgm2(eng: Mapping[str, Any], fuel: str, defaults: CategoryDefaults) -> float:
    """Engine rotating inertia [kg·m²] when the spec sheet gives none: the category's formula in the
    displacement ``engine.displacement_cc`` (cars: JRC CO2MPAS, trucks: VECTO; see the defaults
    modules), or the category's fixed value without a displacement."""
    if eng.get("displacement_cc") is None:
        return defaults.engine_inertia_kgm2
    cc = number(eng, "displacement_cc", "engine", positive=True)
    if not DISPLACEMENT_RANGE_CC[0] <= cc <= DISPLACEMENT_RANGE_CC[1]:
        lo, hi = DISPLACEMENT_RANGE_CC
        raise ConfigError("engine.displacement_cc", f"{cc:g} is outside {lo:g}…{hi:g} cm³ (give cm³, not litres)")
    litres = cc / 1000.0
    factor = defaults.engine_inertia_diesel_factor if fuel == "diesel" else 1.0
    return (defaults.engine_inertia_base_kgm2 + defaults.engine_inertia_per_litre_kgm2 * litres) * factor


def engine_from_spec(eng: Mapping[str, Any], defaults: CategoryDefaults) -> EngineParams:
    """Engine parameters; the full-load curve is given or generated from the peak figures."""
    fuel = choice(eng, "fuel", "engine", FUELS)
    p_kw = number(eng, "max_power_kw", "engine")
    p_rpm = number(eng, "max_power_rpm", "engine")
    t_nm = number(eng, "max_torque_nm", "engine")
    t_rpm = number(eng, "max_torque_rpm", "engine")
    idle_default = defaults.idle_rpm_petrol if fuel == "petrol" else defaults.idle_rpm_diesel
    idle = number(eng, "idle_rpm", "engine", default=idle_default)
    limit_factor = (
        defaults.rev_limit_per_power_rpm_petrol if fuel == "petrol" else defaults.rev_limit_per_power_rpm_diesel
    )
    limit = number(eng, "rev_limit_rpm", "engine", default=limit_factor * p_rpm)
    t_end = eng.get("max_torque_rpm_end")
    t_end_value = None if t_end is None else number(eng, "max_torque_rpm_end", "engine")
    if "torque_curve" in eng:
        curve = eng["torque_curve"]
        if not isinstance(curve, Mapping) or "rpm" not in curve or "torque_nm" not in curve:
            raise ConfigError("engine.torque_curve", "must be a mapping with lists 'rpm' and 'torque_nm'")
        rpm = [float(x) for x in curve["rpm"]]
        torque = [float(x) for x in curve["torque_nm"]]
        if len(rpm) != len(torque) or len(rpm) < 2:
            raise ConfigError("engine.torque_curve", "'rpm' and 'torque_nm' need the same length, at least 2")
        if any(not math.isfinite(x) for x in rpm + torque):
            raise ConfigError("engine.torque_curve", "contains NaN or infinity")
        if any(b <= a for a, b in zip(rpm, rpm[1:], strict=False)):
            raise ConfigError("engine.torque_curve.rpm", "must strictly increase")
        if any(t < 0 for t in torque):
            raise ConfigError("engine.torque_curve.torque_nm", "must be non-negative")
        rpm_t, torque_t = tuple(rpm), tuple(torque)
        limit = number(eng, "rev_limit_rpm", "engine", default=rpm[-1])
    else:
        rpm_t, torque_t = generated_full_load_curve(fuel, p_kw, p_rpm, t_nm, t_rpm, t_end_value, idle, limit, defaults)
    peak_rpm = t_rpm if t_end_value is None else 0.5 * (t_rpm + t_end_value)
    launch_default = min(max(peak_rpm, 1.5 * idle), 0.9 * p_rpm)
    launch = number(eng, "launch_rpm", "engine", default=launch_default)
    inertia = number(eng, "inertia_kgm2", "engine", default=default_engine_inertia_kgm2(eng, fuel, defaults))
    return EngineParams(fuel, rpm_t, torque_t, idle, limit, launch, inertia, p_kw, p_rpm, t_nm)


def gearbox_from_spec(tr: Mapping[str, Any], defaults: CategoryDefaults) -> GearboxParams:
    """Gearbox and final drive, with the category's efficiency and shift-time defaults per type."""
    kind = choice(tr, "type", "transmission", GEARBOX_TYPES)
    ratios = tr.get("gear_ratios")
    if not isinstance(ratios, list) or not ratios:
        raise ConfigError("transmission.gear_ratios", "must be a non-empty list of numbers")
    values = []
    for i, _ in enumerate(ratios):
        values.append(number({"r": ratios[i]}, "r", f"transmission.gear_ratios[{i}]"))
    if any(b >= a for a, b in zip(values, values[1:], strict=False)):
        raise ConfigError("transmission.gear_ratios", "must strictly decrease from first to top gear")
    final = number(tr, "final_drive", "transmission")
    eff_default = {
        "manual": defaults.efficiency_manual,
        "automatic": defaults.efficiency_automatic,
        "automated_manual": defaults.efficiency_automated_manual,
    }[kind]
    shift_default = {
        "manual": defaults.shift_time_manual_s,
        "automatic": defaults.shift_time_automatic_s,
        "automated_manual": defaults.shift_time_automated_manual_s,
    }[kind]
    eff = number(tr, "efficiency", "transmission", default=eff_default)
    if eff > 1.0:
        raise ConfigError("transmission.efficiency", f"must be at most 1, got {eff:g}")
    shift = number(tr, "shift_time_s", "transmission", default=shift_default, allow_zero=True)
    return GearboxParams(
        kind=kind,
        gear_ratios=tuple(values),
        final_drive=final,
        efficiency=eff,
        shift_time_s=shift,
        shift_torque_fraction=1.0 if kind == "automatic" else 0.0,
        input_inertia_kgm2=defaults.gearbox_input_inertia_kgm2,
        clutch_engage_s=defaults.clutch_engage_s,
        allow_skip_shift=defaults.allow_skip_shift,
        min_time_in_gear_s=defaults.min_time_in_gear_s,
        reversal_delay_s=defaults.reversal_delay_s,
        converter_stall_torque_ratio=defaults.converter_stall_torque_ratio if kind == "automatic" else 1.0,
        converter_coupling_speed_ratio=defaults.converter_coupling_speed_ratio if kind == "automatic" else 1.0,
    )
