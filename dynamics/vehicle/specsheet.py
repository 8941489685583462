"""Spec-sheet YAML → full :class:`dynamics.vehicle.params.Vehicle`, filled from category defaults.

Minimal form (everything else comes from :mod:`dynamics.vehicle.defaults`)::

    name: example
    category: passenger_car
    engine: {fuel: petrol, max_power_kw: 81, max_power_rpm: 5500, max_torque_nm: 205, max_torque_rpm: 1750}
    transmission: {gear_ratios: [3.46, 1.87, 1.29, 0.95, 0.75], final_drive: 4.93, type: manual}
    wheels: {dynamic_radius_m: 0.308, driven_axle: front}
    body: {curb_mass_kg: 1175}

Optional keys: ``engine.max_torque_rpm_end`` (end of a torque plateau), ``engine.torque_curve``
(``{rpm: [...], torque_nm: [...]}``, replaces the generated curve), ``engine.idle_rpm``,
``engine.rev_limit_rpm``, ``transmission.efficiency``, ``transmission.shift_time_s``,
``body.{cd, frontal_area_m2, wheelbase_m, cog_height_m, width_m, height_m, length_m,
payload_max_kg, mass_convention}``, ``load.{from_front_axle_m, height_m}``.

The simulated mass is the curb mass plus a 75 kg driver, as catalogues measure 0-100 km/h; a spec
with ``body.mass_convention: eu`` already includes the driver and gets nothing added.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from dynamics.errors import ConfigError
from dynamics.vehicle.defaults import CATEGORY_DEFAULTS, G_MPS2, CategoryDefaults
from dynamics.vehicle.params import (
    CATEGORIES,
    DRIVEN_AXLES,
    AxleParams,
    BodyParams,
    TyreParams,
    Vehicle,
)
from dynamics.vehicle.spec_fields import SPEC_FIELDS, choice, engine_from_spec, gearbox_from_spec, number, section
from dynamics.vehicle.specsheet_truck import truck_from_spec


def tyre_from_spec(wheels: Mapping[str, Any], tyre: Mapping[str, Any], defaults: CategoryDefaults,
                   unsprung_axle_kg: float) -> TyreParams:
    """Tyre of the car (both axles use the same tyre)."""
    r = number(wheels, "dynamic_radius_m", "wheels")
    if not 0.15 <= r <= 0.7:
        raise ConfigError("wheels.dynamic_radius_m", f"{r:g} m is outside 0.15-0.7 m for a road tyre")
    model = tyre.get("model", "pacejka")
    if model not in ("pacejka", "dugoff"):
        raise ConfigError("tyre.model", f"must be pacejka or dugoff, got {model!r}")
    k_tyre = defaults.tyre_vertical_stiffness_npm
    c_tyre = 2.0 * defaults.tyre_damping_ratio * math.sqrt(k_tyre * unsprung_axle_kg / 2.0)
    inertia = number(
        wheels, "inertia_kgm2", "wheels",
        default=defaults.wheel_inertia_ref_kgm2 * (r / defaults.wheel_inertia_ref_radius_m) ** 2,
    )
    return TyreParams(
        model=str(model),
        dynamic_radius_m=r,
        vertical_stiffness_npm=k_tyre,
        vertical_damping_nspm=c_tyre,
        relaxation_length_m=number(tyre, "relaxation_length_m", "tyre", default=defaults.relaxation_length_m),
        nominal_load_n=defaults.tyre_nominal_load_n,
        peak_load_sensitivity=defaults.peak_load_sensitivity,
        rolling_resistance_coeff=number(
            tyre, "rolling_resistance_coeff", "tyre", default=defaults.rolling_resistance_coeff
        ),
        wheel_inertia_kgm2=inertia,
    )


def vehicle_from_spec(spec: Mapping[str, Any], origin: str = "spec") -> Vehicle:
    """Build a full passenger-car :class:`Vehicle` from a spec-sheet mapping (see module doc)."""
    if not isinstance(spec, Mapping):
        raise ConfigError(origin, "must be a YAML mapping")
    unknown = set(spec) - SPEC_FIELDS[""]
    if unknown:
        raise ConfigError(sorted(unknown)[0], f"unknown field; allowed: {', '.join(sorted(SPEC_FIELDS['']))}")
    category = choice(spec, "category", "", CATEGORIES)
    if category == "truck_semitrailer":
        return truck_from_spec(spec, origin)
    defaults = CATEGORY_DEFAULTS[category]
    name = str(spec.get("name") or origin)
    eng = section(spec, "engine")
    tr = section(spec, "transmission")
    wheels = section(spec, "wheels")
    body = section(spec, "body")
    load = section(spec, "load", required=False)
    tyre = section(spec, "tyre", required=False)

    curb = number(body, "curb_mass_kg", "body")
    convention = body.get("mass_convention", "din")
    if convention not in ("din", "eu"):
        raise ConfigError(
            "body.mass_convention", f"must be din (without driver) or eu (with driver), got {convention!r}"
        )
    driver = defaults.driver_mass_kg if convention == "din" else 0.0
    total = curb + driver
    wheelbase = number(body, "wheelbase_m", "body", default=defaults.wheelbase_m)
    cog_h = number(body, "cog_height_m", "body", default=defaults.cog_height_m)
    unsprung_axle = defaults.unsprung_fraction_per_axle * curb
    sprung = total - 2.0 * unsprung_axle
    driven = choice(wheels, "driven_axle", "wheels", DRIVEN_AXLES)
    cog_share = (
        defaults.cog_from_front_per_wheelbase_rwd if driven == "rear" else defaults.cog_from_front_per_wheelbase
    )
    a = cog_share * wheelbase
    # springs: same body frequency and damping ratio on both axles (category defaults)
    omega = 2.0 * math.pi * defaults.body_frequency_hz
    axle_sprung = (sprung * (wheelbase - a) / wheelbase, sprung * a / wheelbase)
    axles = []
    for idx, m_axle in enumerate(axle_sprung):
        k = m_axle * omega**2
        c = 2.0 * defaults.body_damping_ratio * math.sqrt(k * m_axle)
        is_driven = driven == "all" or (driven == "front") == (idx == 0)
        axles.append(AxleParams(wheelbase * idx, unsprung_axle, k, c, is_driven))

    payload = number(body, "payload_max_kg", "body", default=defaults.payload_max_kg)
    width = number(body, "width_m", "body", default=defaults.width_m)
    height = number(body, "height_m", "body", default=defaults.height_m)
    area = number(body, "frontal_area_m2", "body", default=defaults.frontal_area_per_width_height * width * height)
    body_params = BodyParams(
        sprung_mass_kg=sprung,
        pitch_inertia_kgm2=sprung * (defaults.pitch_gyration_per_wheelbase * wheelbase) ** 2,
        cog_from_front_axle_m=a,
        cog_height_m=cog_h,
        cd=number(body, "cd", "body", default=defaults.cd),
        frontal_area_m2=area,
        length_m=number(body, "length_m", "body", default=defaults.length_m),
        width_m=width,
        height_m=height,
        payload_max_kg=payload,
        load_from_front_axle_m=number(
            load, "from_front_axle_m", "load", default=defaults.load_from_front_per_wheelbase * wheelbase,
            allow_zero=True,
        ),
        load_height_m=number(load, "height_m", "load", default=defaults.load_height_m),
        load_pitch_radius_m=defaults.load_pitch_radius_m,
    )
    engine = engine_from_spec(eng, defaults)
    gearbox = gearbox_from_spec(tr, defaults)
    tyre_params = tyre_from_spec(wheels, tyre, defaults, unsprung_axle)
    # plausibility: the car must be able to hold itself statically (positive axle loads)
    if not 0.0 < a < wheelbase:
        raise ConfigError("body.wheelbase_m", "centre of gravity must lie between the axles")
    if total * G_MPS2 <= 0:
        raise ConfigError("body.curb_mass_kg", "must be positive")
    return Vehicle(
        name=name,
        category=category,
        engine=engine,
        gearbox=gearbox,
        tyre=tyre_params,
        body=body_params,
        axles=tuple(axles),
        driven_axle=driven,
        driver_mass_kg=driver,
        sources=dict(spec.get("sources") or {}),
    )
