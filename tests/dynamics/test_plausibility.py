"""Plausible vehicles only (issue 16, item 4): the documented ranges are the enforced ones, every
preset and real car lies inside, and each of the issue's absurd spec sheets is one ConfigError."""

from __future__ import annotations

import copy
import dataclasses
import re
from pathlib import Path

import pytest

from agents.cli import main
from dynamics import ConfigError, load_vehicle
from dynamics.files import load_yaml
from dynamics.validation import truck as truck_validation
from dynamics.vehicle import plausibility
from dynamics.vehicle.defaults_truck import TRUCK_SEMITRAILER
from dynamics.vehicle.loader import read_yaml, resolve_vehicle_path
from dynamics.vehicle.specsheet import vehicle_from_spec
from dynamics.vehicle.specsheet_truck import truck_from_spec

REPO = Path(__file__).resolve().parents[2]
CARS = load_yaml(REPO / "configs" / "validation" / "real_cars.yaml", "cars")["cars"]


def _documented() -> dict[str, tuple[str, str]]:
    """field -> (passenger car range, tractor-semitrailer range) as written in docs/parameter_sources.md."""
    text = (REPO / "docs" / "parameter_sources.md").read_text()
    table = text.split("## Plausibility ranges", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| `([a-z_.0-9]+)` \| ([^|]+) \| ([^|]+) \|", table, flags=re.M)
    return {field: (car.strip(), truck.strip()) for field, car, truck in rows}


def _fmt(r: plausibility.Range | None) -> str:
    return "—" if r is None else f"{r.lo:g} … {r.hi:g}"


def test_the_documented_table_is_the_enforced_one():
    car, truck = plausibility.PASSENGER_CAR.fields, plausibility.TRUCK_SEMITRAILER.fields
    code = {f: (_fmt(car.get(f)), _fmt(truck.get(f))) for f in {*car, *truck}}
    assert _documented() == code


def _assert_inside(vehicle) -> None:
    ranges = plausibility.RANGES[vehicle.category].fields
    for field, value in plausibility.field_values(vehicle).items():
        assert ranges[field].lo <= value <= ranges[field].hi, field


@pytest.mark.parametrize("preset", ["V1", "V2", "V3"])
def test_every_preset_loads_and_lies_inside(preset):
    _assert_inside(load_vehicle(preset))


def test_all_25_real_cars_load_and_lie_inside():
    assert len(CARS) == 25
    for car in CARS:
        _assert_inside(vehicle_from_spec(car["spec"]))


def test_the_truck_sensitivity_variants_still_load():
    spec = read_yaml(resolve_vehicle_path("v3_tractor_semitrailer"))
    for _, field, value in truck_validation.SENSITIVITY:
        _assert_inside(truck_from_spec(spec, "v3", dataclasses.replace(TRUCK_SEMITRAILER, **{field: value})))


def _spec(preset: str, path: str, value):
    spec = copy.deepcopy(read_yaml(resolve_vehicle_path(preset)))
    node = spec
    keys = path.split(".")
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value
    return spec


ISSUE_CASES = [
    ("V1", "body.curb_mass_kg", 1, "body.curb_mass_kg"),
    ("V1", "body.curb_mass_kg", 1e-6, "body.curb_mass_kg"),
    ("V1", "body.wheelbase_m", 1e-9, "body.wheelbase_m"),
    ("V1", "body.cog_height_m", 50, "body.cog_height_m"),
    ("V1", "body.cd", 1e6, "body.cd"),
    ("V1", "engine.max_torque_nm", 1e12, "engine.max_torque_nm"),
    ("V3", "engine.max_torque_nm", 1e12, "engine.max_torque_nm"),
    ("V1", "engine.launch_rpm", 7000, "engine.launch_rpm"),  # above the 5940 rpm rev limit
    ("V3", "engine.launch_rpm", 2500, "engine.launch_rpm"),
    ("V1", "sources", ["a"], "sources"),
    ("V1", "engine.torque_curve", 5, "engine.torque_curve"),
    ("V1", "trailer", {"empty_mass_kg": 7000}, "trailer"),
    ("V3", "load", {"height_m": 1.0}, "load"),
    ("V3", "wheels.inertia_kgm2", 20.0, "wheels.inertia_kgm2"),
    ("V1", "body.curb_mass_kg", 10**400, "body.curb_mass_kg"),
    ("V1", "body.payload_max_kg", 3000, "body.payload_max_kg"),  # beyond 3500 kg gross
    ("V3", "trailer.payload_max_kg", 35_000, "trailer.payload_max_kg"),  # beyond 44 t
    ("V1", "body.frontal_area_m2", 4.5, "body.frontal_area_m2"),  # more than width × height
    ("V1", "engine", {"fuel": "petrol", "max_power_kw": 1400, "max_power_rpm": 6000, "max_torque_nm": 2400,
                      "max_torque_rpm": 3000}, "power_to_mass_kw_per_kg"),
    ("V1", "tyre.relaxation_length_m", 1e-9, "tyre.relaxation_length_m"),
    ("V1", "engine.rev_limit_rpm", 1e12, "engine.rev_limit_rpm"),
    ("V1", "transmission.gear_ratios", [3.0] * 50, "transmission.gear_count"),
    ("V1", "transmission.gear_ratios", [3.0, "2"], "transmission.gear_ratios[1]"),
    ("V1", "engine.torque_curve", {"rpm": [1000, 3000], "torque_nm": [100, 1e9]}, "engine.torque_curve.torque_nm"),
    ("V1", "engine.torque_curve", {"rpm": "fast", "torque_nm": [1]}, "engine.torque_curve"),
    ("V1", "name", "../../etc/x", "name"),
    ("V1", "wheels.tyre_size", ["205"], "wheels.tyre_size"),
    ("V1", "engine.fuel", ["petrol"], "engine.fuel"),
]


@pytest.mark.parametrize(("preset", "path", "value", "field"), ISSUE_CASES)
def test_absurd_spec_sheets_are_one_config_error_naming_the_field(preset, path, value, field):
    with pytest.raises(ConfigError) as err:
        vehicle_from_spec(_spec(preset, path, value))
    assert err.value.field == field and "\n" not in str(err.value)


def test_the_cli_refuses_an_absurd_spec_sheet_with_one_line(tmp_path, capsys):
    path = tmp_path / "light.yaml"
    path.write_text((REPO / "configs" / "vehicles" / "v1_pc_si.yaml").read_text().replace(
        "curb_mass_kg: 1065", "curb_mass_kg: 1"))
    assert main(["simulate", "--vehicle", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and "body.curb_mass_kg" in captured.err


def test_duplicate_keys_in_a_spec_sheet_are_refused(tmp_path):
    path = tmp_path / "dup.yaml"
    text = (REPO / "configs" / "vehicles" / "v1_pc_si.yaml").read_text()
    path.write_text(text.replace("  curb_mass_kg: 1065", "  curb_mass_kg: 1065\n  curb_mass_kg: 1900"))
    with pytest.raises(ConfigError, match="duplicate key 'curb_mass_kg'"):
        load_vehicle(str(path))


def test_sources_as_a_mapping_are_kept_as_text():
    vehicle = vehicle_from_spec(_spec("V1", "sources", {"curb_mass_kg": "catalogue", "year": 2012}))
    assert vehicle.sources == {"curb_mass_kg": "catalogue", "year": "2012"}
