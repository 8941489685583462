"""Fuzzing the spec sheet (issue 16, item 7): generated spec sheets, field values of every kind
(NaN, ±∞, huge, negative, text, lists, mappings) and foreign blocks either give a vehicle whose
every field lies inside the ranges *documented* in docs/parameter_sources.md, or one ConfigError:
never another exception.

The fast properties run in ``make test`` (the "fast" hypothesis profile); their ``slow`` twins run
the "full" profile in ``make test-all``; ``MAXACCEL_FUZZ_EXAMPLES`` sets how many examples that is
(tests/conftest.py)."""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics import ConfigError, simulate_speed_up
from dynamics.files import load_yaml, parse_yaml
from dynamics.vehicle import plausibility
from dynamics.vehicle.params import Vehicle
from dynamics.vehicle.specsheet import vehicle_from_spec

REPO = Path(__file__).resolve().parents[2]
BASES = [load_yaml(REPO / "configs" / "vehicles" / f"{name}.yaml", "vehicle")
         for name in ("v1_pc_si", "v2_pc_ci", "v3_tractor_semitrailer")]
BASES += [car["spec"] for car in load_yaml(REPO / "configs" / "validation" / "real_cars.yaml", "cars")["cars"][::6]]

#: every spec-sheet field (and a few that do not exist) the mutations aim at
PATHS = [
    "body.curb_mass_kg", "engine.max_power_kw", "engine.max_power_rpm", "engine.max_torque_nm",
    "engine.max_torque_rpm", "engine.max_torque_rpm_end", "engine.idle_rpm", "engine.rev_limit_rpm",
    "engine.inertia_kgm2", "engine.launch_rpm", "engine.displacement_cc", "transmission.final_drive",
    "transmission.efficiency", "transmission.shift_time_s", "wheels.dynamic_radius_m", "wheels.inertia_kgm2",
    "body.cd", "body.frontal_area_m2", "body.wheelbase_m", "body.cog_height_m", "body.width_m", "body.height_m",
    "body.length_m", "body.payload_max_kg", "load.from_front_axle_m", "load.height_m", "tyre.relaxation_length_m",
    "tyre.rolling_resistance_coeff", "trailer.empty_mass_kg", "trailer.payload_kg", "trailer.payload_max_kg",
    "transmission.gear_ratios", "engine.torque_curve", "engine.torque_curve.rpm", "engine.torque_curve.torque_nm",
    "engine.fuel", "transmission.type", "wheels.driven_axle", "wheels.tyre_size", "body.mass_convention",
    "tyre.model", "name", "category", "sources", "engine", "transmission", "wheels", "body", "load", "tyre",
    "trailer", "body.colour", "surplus", "trailer.axles",
]
scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e4, max_value=1e5),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.integers(min_value=0, max_value=20_000),
    st.text(max_size=12),
    st.booleans(),
    st.none(),
    st.sampled_from(["petrol", "diesel", "manual", "automatic", "automated_manual", "front", "rear", "all",
                     "passenger_car", "truck_semitrailer", "din", "eu", "pacejka", "dugoff", "payload"]),
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=8),
                                                                                              inner, max_size=4),
                      max_leaves=12)


@st.composite
def spec_sheets(draw: st.DrawFn) -> dict[str, Any]:
    """A base spec sheet with a few fields scaled, replaced by arbitrary values or deleted."""
    spec = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        path = draw(st.sampled_from(PATHS)).split(".")
        node: Any = spec
        for key in path[:-1]:
            if not isinstance(node, dict):
                break
            node = node.setdefault(key, {})
        if not isinstance(node, dict):
            continue
        old = node.get(path[-1])
        kind = draw(st.sampled_from(["scale", "scale", "value", "delete"]))
        if kind == "scale" and isinstance(old, float | int) and not isinstance(old, bool) and abs(old) < 1e300:
            node[path[-1]] = old * draw(st.sampled_from([0.9, 1.1, 0.5, 2.0, 0.0, 10.0, -1.0, 1e-9, 1e9]))
        elif kind == "delete":
            node.pop(path[-1], None)
        else:
            node[path[-1]] = draw(values)
    return spec


@st.composite
def nearby_spec_sheets(draw: st.DrawFn) -> dict[str, Any]:
    """A base spec sheet with up to three given numbers scaled by 0.7…1.4: mostly accepted vehicles."""
    spec = copy.deepcopy(draw(st.sampled_from(BASES)))
    numeric = [(sec, key) for sec, block in spec.items() if isinstance(block, dict)
               for key, value in block.items() if isinstance(value, float | int) and not isinstance(value, bool)]
    for sec, key in draw(st.lists(st.sampled_from(numeric), max_size=3, unique=True)):
        spec[sec][key] = spec[sec][key] * draw(st.floats(min_value=0.7, max_value=1.4))
    return spec


def _documented() -> dict[str, dict[str, tuple[float, float]]]:
    """category -> field -> (lo, hi), read from the table in docs/parameter_sources.md."""
    text = (REPO / "docs" / "parameter_sources.md").read_text()
    table = text.split("## Plausibility ranges", 1)[1].split("\n## ", 1)[0]
    out: dict[str, dict[str, tuple[float, float]]] = {"passenger_car": {}, "truck_semitrailer": {}}
    for field, *cells in re.findall(r"^\| `([a-z_.0-9]+)` \| ([^|]+) \| ([^|]+) \|", table, flags=re.M):
        for category, cell in zip(out, cells, strict=True):
            if "…" in cell:
                lo, hi = (float(x) for x in cell.split("…"))
                out[category][field] = (lo, hi)
    return out


DOCUMENTED = _documented()


def _assert_plausible(vehicle: Vehicle) -> None:
    """Every ranged field of ``vehicle`` inside the documented range; the direct quantities too."""
    ranges = DOCUMENTED[vehicle.category]
    values = plausibility.field_values(vehicle)
    assert set(values) <= set(ranges)
    for field, value in values.items():
        lo, hi = ranges[field]
        assert math.isfinite(value) and lo <= value <= hi, (field, value)
    for ratio in vehicle.gearbox.gear_ratios:
        assert ranges["transmission.gear_ratios"][0] <= ratio <= ranges["transmission.gear_ratios"][1]
    assert all(0 <= t <= ranges["engine.torque_curve.torque_nm"][1] for t in vehicle.engine.full_load_torque_nm)
    assert vehicle.engine.idle_rpm <= vehicle.engine.launch_rpm < vehicle.engine.rev_limit_rpm
    assert vehicle.mass_without_load_kg > 0 and vehicle.wheelbase_m > 0


def _build(spec: Any) -> Vehicle | None:
    """The vehicle, or None for a ConfigError of one line; any other exception fails the test."""
    try:
        vehicle = vehicle_from_spec(spec)
    except ConfigError as err:
        assert "\n" not in str(err) and err.field
        return None
    _assert_plausible(vehicle)
    return vehicle


@given(spec_sheets())
def test_generated_spec_sheets_give_a_plausible_vehicle_or_one_config_error(spec):
    _build(spec)


@pytest.mark.slow
@settings(parent=settings.get_profile("full"))
@given(spec_sheets())
def test_generated_spec_sheets_give_a_plausible_vehicle_or_one_config_error_full(spec):
    _build(spec)


yaml_texts = st.one_of(
    st.text(max_size=200),
    st.builds(lambda base, junk: base + junk, st.sampled_from(
        [(REPO / "configs" / "vehicles" / "v1_pc_si.yaml").read_text()]), st.text(max_size=40)),
)


def _from_text(text: str) -> None:
    try:
        spec = parse_yaml(text, "vehicle")
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    _build(spec)


@given(yaml_texts)
def test_generated_yaml_text_gives_a_vehicle_or_one_config_error(text):
    _from_text(text)


@pytest.mark.slow
@settings(parent=settings.get_profile("full"))
@given(yaml_texts)
def test_generated_yaml_text_gives_a_vehicle_or_one_config_error_full(text):
    _from_text(text)


@pytest.mark.slow
@settings(parent=settings.get_profile("full"), max_examples=min(settings.get_profile("full").max_examples, 60))
@given(nearby_spec_sheets())
def test_every_accepted_vehicle_simulates_with_a_balanced_energy(spec):
    """An accepted vehicle's speed-up (20 s) ends without an exception other than one ConfigError, and
    its energy balance holds (at most 60 examples: each is a simulation)."""
    vehicle = _build(spec)
    if vehicle is None:
        return
    try:
        summary = simulate_speed_up(vehicle, t_max_s=20.0).summary
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    assert summary["energy_residual_ok"], summary["energy_residual_rel"]
    assert math.isfinite(summary["a_peak_mps2"]) and summary["a_peak_mps2"] < 30.0
