"""Spec-sheet input, presets and one-line errors for bad input."""

from __future__ import annotations

import copy
import math
import subprocess
import sys

import pytest

from dynamics import ConfigError, load_vehicle, simulate_speed_up
from dynamics.vehicle.specsheet import vehicle_from_spec

SPEC_EXAMPLE = {
    "name": "example",
    "category": "passenger_car",
    "engine": {"fuel": "petrol", "max_power_kw": 81, "max_power_rpm": 5500, "max_torque_nm": 205,
               "max_torque_rpm": 1750},
    "transmission": {"gear_ratios": [3.46, 1.87, 1.29, 0.95, 0.75], "final_drive": 4.93, "type": "manual"},
    "wheels": {"dynamic_radius_m": 0.308, "driven_axle": "front"},
    "body": {"curb_mass_kg": 1175},
}


def test_minimal_spec_sheet_is_filled_from_category_defaults():
    vehicle = vehicle_from_spec(SPEC_EXAMPLE)
    # curb mass plus the 75 kg driver, as catalogues measure 0-100 km/h
    assert vehicle.mass_without_load_kg == pytest.approx(1175 + 75)
    assert vehicle.engine.max_power_kw == 81
    # the generated curve reaches, never exceeds, rated power and peak torque
    powers = [t * r * math.pi / 30 / 1000 for r, t in zip(vehicle.engine.full_load_rpm,
                                                          vehicle.engine.full_load_torque_nm, strict=True)]
    assert max(powers) == pytest.approx(81, rel=0.01)
    assert max(vehicle.engine.full_load_torque_nm) == pytest.approx(205, rel=0.001)
    result = simulate_speed_up(vehicle)
    assert 5.0 < result.summary["t_0_100_s"] < 20.0


def test_eu_mass_convention_adds_no_driver():
    spec = copy.deepcopy(SPEC_EXAMPLE)
    spec["body"]["mass_convention"] = "eu"
    assert vehicle_from_spec(spec).mass_without_load_kg == pytest.approx(1175)


@pytest.mark.parametrize("preset", ["v1_pc_si", "v2_pc_ci", "V1", "V2"])
def test_presets_load(preset):
    vehicle = load_vehicle(preset)
    assert vehicle.category == "passenger_car"
    assert vehicle.gearbox.n_gears == 5 and vehicle.gearbox.kind == "manual"


def mutate(path: str, value):
    spec = copy.deepcopy(SPEC_EXAMPLE)
    node = spec
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[key]
    if value is KeyError:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return spec


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        ("body.curb_mass_kg", KeyError, "body.curb_mass_kg"),
        ("body.curb_mass_kg", -5, "body.curb_mass_kg"),
        ("body.curb_mass_kg", float("nan"), "body.curb_mass_kg"),
        ("engine.max_power_kw", "lots", "engine.max_power_kw"),
        ("engine.fuel", "hydrogen", "engine.fuel"),
        ("transmission.type", "cvt", "transmission.type"),
        ("transmission.gear_ratios", [1.0, 2.0], "transmission.gear_ratios"),
        ("wheels.driven_axle", "middle", "wheels.driven_axle"),
        ("wheels.dynamic_radius_m", 3.0, "wheels.dynamic_radius_m"),
        ("engine.torque_curve", {"rpm": [1000, 900, 2000], "torque_nm": [100, 120, 130]}, "engine.torque_curve.rpm"),
        ("engine.max_torque_nm", 50, "engine.max_torque_nm"),
        ("body.colour", "red", "body.colour"),
    ],
)
def test_bad_spec_names_the_field(path, value, field):
    with pytest.raises(ConfigError) as err:
        vehicle_from_spec(mutate(path, value))
    assert err.value.field == field
    assert "\n" not in str(err.value)


def test_explicit_torque_table_replaces_the_generated_curve():
    spec = mutate("engine.torque_curve", {"rpm": [800, 2000, 4000, 6000], "torque_nm": [100, 180, 170, 120]})
    vehicle = vehicle_from_spec(spec)
    assert vehicle.engine.full_load_rpm == (800, 2000, 4000, 6000)
    assert vehicle.engine.rev_limit_rpm == 6000


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--vehicle", "no_such_car"], "vehicle:"),
        (["--vehicle", "v1_pc_si", "--slope-deg", "35"], "slope_deg:"),
        (["--vehicle", "v1_pc_si", "--load-kg", "-1"], "load_kg:"),
        (["--vehicle", "v1_pc_si", "--load-kg", "nan"], "load_kg:"),
        (["--vehicle", "v1_pc_si", "--surface", "lava"], "surface:"),
        (["--vehicle", "v1_pc_si", "--load-kg", "5000"], "load_kg:"),
    ],
)
def test_command_line_bad_input_is_one_line_without_traceback(args, needle):
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "simulate", *args], capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]
    assert "Traceback" not in proc.stderr


def test_command_line_json_and_csv(tmp_path):
    out = tmp_path / "series.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "agents.cli", "simulate", "--vehicle", "v1_pc_si", "--vehicle", "v2_pc_ci",
         "--grade-pct", "5", "--json", "--out", str(out)],
        capture_output=True, text=True, check=True,
    )
    import json

    lines = [json.loads(line) for line in proc.stdout.strip().splitlines()]
    assert [s["vehicle"] for s in lines] == ["v1_pc_si", "v2_pc_ci"]
    for s in lines:
        assert {"t_0_100_s", "v_max_kmh", "a_peak_mps2", "n_shifts", "traction_limited", "wall_s"} <= set(s)
        assert s["slope_deg"] == pytest.approx(math.degrees(math.atan(0.05)))
    header = (tmp_path / "series_v1_pc_si.csv").read_text().splitlines()[0].split(",")
    assert {"t_s", "x_m", "v_mps", "a_mps2", "gear", "engine_rpm", "slip_front", "fz_front_n",
            "traction_limited", "shift_in_progress"} <= set(header)


def test_bad_yaml_file_is_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "simulate", "--vehicle", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "invalid YAML" in proc.stderr and "Traceback" not in proc.stderr


def _engine_spec(**extra):
    eng = {"fuel": "diesel", "max_power_kw": 70.0, "max_power_rpm": 4000.0, "max_torque_nm": 200.0,
           "max_torque_rpm": 1750.0}
    eng.update(extra)
    return eng


def test_engine_inertia_follows_the_co2mpas_displacement_formula():
    from dynamics.vehicle import plausibility
    from dynamics.vehicle.defaults import PASSENGER_CAR
    from dynamics.vehicle.spec_fields import engine_from_spec

    def engine(**extra):
        return engine_from_spec(_engine_spec(**extra), PASSENGER_CAR, plausibility.PASSENGER_CAR)

    diesel = engine(displacement_cc=1500.0)
    petrol = engine(fuel="petrol", displacement_cc=1500.0)
    assert diesel.inertia_kgm2 == pytest.approx((0.05 + 0.1 * 1.5) * 2.0)
    assert petrol.inertia_kgm2 == pytest.approx(0.05 + 0.1 * 1.5)
    # no displacement: the category's fixed value; an explicit inertia always wins
    assert engine().inertia_kgm2 == PASSENGER_CAR.engine_inertia_kgm2
    assert engine(displacement_cc=None).inertia_kgm2 == PASSENGER_CAR.engine_inertia_kgm2
    assert engine(displacement_cc=1500.0, inertia_kgm2=0.42).inertia_kgm2 == 0.42


@pytest.mark.parametrize("bad", [-1200.0, 0.0, float("nan"), "1.2 l", 1.6, 45_000.0])
def test_bad_displacement_names_the_field(bad):
    from dynamics.vehicle import plausibility
    from dynamics.vehicle.defaults import PASSENGER_CAR
    from dynamics.vehicle.spec_fields import engine_from_spec

    with pytest.raises(ConfigError, match="engine.displacement_cc"):
        engine_from_spec(_engine_spec(displacement_cc=bad), PASSENGER_CAR, plausibility.PASSENGER_CAR)


def test_truck_engine_inertia_uses_vectos_formula_with_a_displacement():
    from dynamics.vehicle import plausibility
    from dynamics.vehicle.defaults_truck import TRUCK_SEMITRAILER, powertrain_view
    from dynamics.vehicle.spec_fields import engine_from_spec

    eng = _engine_spec(max_power_kw=338.0, max_power_rpm=1800.0, max_torque_nm=2300.0, max_torque_rpm=1100.0,
                       displacement_cc=12_800.0)
    inertia = engine_from_spec(eng, powertrain_view(TRUCK_SEMITRAILER), plausibility.TRUCK_SEMITRAILER).inertia_kgm2
    assert inertia == pytest.approx(1.3 + 0.41 + 0.27 * 12.8)
