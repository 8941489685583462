"""The two-axle commercial categories on the 7-DOF car model (light_commercial N1, rigid_truck N2/N3,
bus M3) and the traffic-mix presets.

The spec sheets below are SYNTHETIC test fixtures (round figures of the right order), not real
vehicles: no fully sourced spec sheet of a real van, rigid truck or city bus was found (docs/validation.md,
"Fleet beyond V1-V3"), so nothing here is compared with a published performance figure except the
legal road-speed limiters, which every type-approved N2/N3/M3 vehicle carries.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from dynamics import ConfigError
from dynamics.physics import layout as mc
from dynamics.sim.assemble_car import car_parameters
from dynamics.sim.manoeuvre import simulate_speed_up
from dynamics.traffic_mix import CATEGORIES, load_traffic_mix_presets, preset_shares, traffic_mix
from dynamics.vehicle.defaults_heavy import HEAVY_RIGID_DEFAULTS
from dynamics.vehicle.loader import load_vehicle
from dynamics.vehicle.specsheet import vehicle_from_spec
from dynamics.vehicle.surfaces import get_surface

VAN: dict[str, Any] = {
    "name": "synthetic_van", "category": "light_commercial",
    "engine": {"fuel": "diesel", "max_power_kw": 103, "max_power_rpm": 3500, "max_torque_nm": 340,
               "max_torque_rpm": 1600, "max_torque_rpm_end": 2250, "displacement_cc": 1968},
    "transmission": {"type": "manual", "gear_ratios": [4.5, 2.4, 1.4, 1.0, 0.8, 0.65], "final_drive": 3.9},
    "wheels": {"dynamic_radius_m": 0.34, "driven_axle": "front"},
    "body": {"curb_mass_kg": 2100},
}
TRUCK: dict[str, Any] = {
    "name": "synthetic_rigid", "category": "rigid_truck",
    "engine": {"fuel": "diesel", "max_power_kw": 184, "max_power_rpm": 2300, "max_torque_nm": 1000,
               "max_torque_rpm": 1200, "max_torque_rpm_end": 1750, "displacement_cc": 6900},
    "transmission": {"type": "automated_manual", "final_drive": 3.7,
                     "gear_ratios": [14.9, 11.7, 9.1, 7.1, 5.6, 4.4, 3.4, 2.6, 2.0, 1.6, 1.3, 1.0]},
    "wheels": {"dynamic_radius_m": 0.49, "driven_axle": "rear"},
    "body": {"curb_mass_kg": 7500},
}
BUS: dict[str, Any] = {
    "name": "synthetic_bus", "category": "bus",
    "engine": {"fuel": "diesel", "max_power_kw": 220, "max_power_rpm": 2200, "max_torque_nm": 1200,
               "max_torque_rpm": 1200, "max_torque_rpm_end": 1600, "displacement_cc": 7700},
    "transmission": {"type": "automatic", "gear_ratios": [3.43, 2.01, 1.42, 1.00, 0.83], "final_drive": 5.77},
    "wheels": {"dynamic_radius_m": 0.464, "driven_axle": "rear"},
    "body": {"curb_mass_kg": 11500},
}
SPECS = {"light_commercial": VAN, "rigid_truck": TRUCK, "bus": BUS}


@pytest.mark.parametrize("category", sorted(SPECS))
def test_category_defaults_fill_payload_tyres_and_limiter(category):
    v = vehicle_from_spec(copy.deepcopy(SPECS[category]))
    d = HEAVY_RIGID_DEFAULTS[category]
    assert v.category == category and v.trailer is None and len(v.axles) == 2
    # the default payload fills the category's largest gross mass (kerb + driver + payload)
    assert v.mass_without_load_kg + v.body.payload_max_kg == pytest.approx(d.max_gross_mass_kg)
    assert [a.tyres_per_axle for a in v.axles] == [2, d.rear_tyres_per_axle]
    assert v.road_speed_limit_kmh == d.road_speed_limit_kmh
    assert v.tyre.peak_scale == d.tyre_peak_scale


def test_heavy_categories_are_refused_beyond_their_gross_mass_with_one_line():
    spec = copy.deepcopy(BUS)
    spec["body"]["payload_max_kg"] = 9000.0  # 11 500 + 75 + 9 000 > 19 500 kg
    with pytest.raises(ConfigError, match=r"^body.payload_max_kg: .*19500 kg, the largest gross mass of a bus"):
        vehicle_from_spec(spec)
    spec = copy.deepcopy(TRUCK)
    spec["body"]["curb_mass_kg"] = 20_000.0
    with pytest.raises(ConfigError, match=r"^body.curb_mass_kg: 20000 kg is outside the plausible"):
        vehicle_from_spec(spec)


def test_twin_rear_tyres_and_truck_tyre_reach_the_kernel_and_cars_keep_their_parameters():
    dry = get_surface("dry_asphalt")
    bus = vehicle_from_spec(copy.deepcopy(BUS))
    p = car_parameters(bus, dry, 0.0, 0.0)
    assert p[mc.KT_R] == pytest.approx(2.0 * p[mc.KT_F]) and p[mc.FZ0_R] == pytest.approx(2.0 * p[mc.FZ0_F])
    assert p[mc.MF_D] == pytest.approx(dry.d * HEAVY_RIGID_DEFAULTS["bus"].tyre_peak_scale)
    car = load_vehicle("V1")
    q = car_parameters(car, dry, 0.0, 0.0)
    assert q[mc.KT_R] == q[mc.KT_F] and q[mc.FZ0_R] == q[mc.FZ0_F] and q[mc.MF_D] == dry.d


@pytest.mark.parametrize("category", ["rigid_truck", "bus"])
def test_heavy_speed_up_ends_at_the_legal_road_speed_limiter(category):
    """Council Directive 92/6/EEC as amended by 2002/85/EC: N2/N3 90 km/h, M3 100 km/h. Tolerance: the
    speed-up stops within 2 % of its steady top speed (dynamics.sim.manoeuvre, TOP_SPEED_FRACTION), and the
    limiter fades the torque over its own band, so the recorded top speed lies 0-4 % below the set speed
    (or at the gearing's rev-limited speed if that is lower)."""
    v = vehicle_from_spec(copy.deepcopy(SPECS[category]))
    run = simulate_speed_up(v, 0.0, 0.0, "dry_asphalt")
    top_kmh = run.summary["v_max_kmh"]
    gearing_kmh = v.engine.rev_limit_rpm * np.pi / 30 * v.tyre.dynamic_radius_m / min(v.gearbox.total_ratios()) * 3.6
    target = min(v.road_speed_limit_kmh, gearing_kmh)
    assert 0.96 * target <= top_kmh <= 1.005 * target
    assert run.summary["energy_residual_ok"]


def test_van_speed_up_is_sane():
    v = vehicle_from_spec(copy.deepcopy(VAN))
    run = simulate_speed_up(v, 0.0, 0.0, "dry_asphalt")
    assert run.summary["t_0_100_s"] is not None and 8.0 < run.summary["t_0_100_s"] < 25.0
    assert 120.0 < run.summary["v_max_kmh"] < 200.0


# ---- traffic-mix presets ----

def test_packaged_traffic_mix_presets_load_and_sum_to_one():
    presets = load_traffic_mix_presets()
    assert presets, "no preset"
    for name, shares in presets.items():
        assert set(shares) == set(CATEGORIES), name
        assert sum(shares.values()) == pytest.approx(1.0, abs=1e-12) and min(shares.values()) >= 0.0
    norway = traffic_mix("norway_all_roads")
    # SSB: cars 32 801.3 of 42 575.0 million vehicle-km in the mapped categories; 39 % of cars diesel
    assert norway["V1"] + norway["V2"] == pytest.approx(32801.3 / 42575.0)
    assert norway["V2"] / (norway["V1"] + norway["V2"]) == pytest.approx(0.39)
    with pytest.raises(ConfigError, match="^traffic_mix: unknown preset 'urban'"):
        traffic_mix("urban")


def test_the_presets_are_package_data_and_an_override_is_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """The presets ship in the wheel (dynamics/data/traffic_mix.yaml, matched by pyproject's package-data; the
    installed wheel itself: tests/agents/test_install_wheel.py); MAXACCEL_TRAFFIC_MIX points elsewhere."""
    import fnmatch
    import tomllib
    from importlib import resources

    from dynamics.traffic_mix import PACKAGED_PRESETS, default_presets_path

    repo = Path(__file__).resolve().parents[2]
    monkeypatch.delenv("MAXACCEL_TRAFFIC_MIX", raising=False)
    assert default_presets_path() == PACKAGED_PRESETS == repo / "dynamics" / "data" / "traffic_mix.yaml"
    assert resources.files("dynamics.data").joinpath("traffic_mix.yaml").is_file()
    globs = tomllib.loads((repo / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["dynamics"]
    assert any(fnmatch.fnmatch(PACKAGED_PRESETS.relative_to(repo / "dynamics").as_posix(), g) for g in globs)
    mine = tmp_path / "mine.yaml"
    mine.write_text(yaml.safe_dump({"presets": {"cars_only": {"quantity": "share", "shares": {"V1": _entry(1.0)}}}}))
    monkeypatch.setenv("MAXACCEL_TRAFFIC_MIX", str(mine))
    assert list(load_traffic_mix_presets()) == ["cars_only"]


def _entry(value: Any, source: Any = "a table") -> dict[str, Any]:
    return {"value": value, "source": source}


@pytest.mark.parametrize(("preset", "message"), [
    ({"quantity": "share", "shares": {"V1": _entry(0.5), "V3": _entry(0.4)}}, r"shares sum to 0.9, not 1"),
    ({"quantity": "share", "shares": {"V9": _entry(1.0)}}, r"\.V9: unknown category"),
    ({"quantity": "share", "shares": {"V1": _entry(1.0, "")}}, r"\.V1\.source: must be a non-empty text"),
    ({"quantity": "share", "shares": {"V1": _entry(-0.1), "V2": _entry(1.1)}}, r"\.V1\.value: -0.1 is outside"),
    ({"quantity": "vehicle_km", "vehicle_km": {"cars": _entry(10.0)}}, r"car_split: a 'cars' entry needs"),
    ({"quantity": "vehicle_km", "vehicle_km": {"V1": _entry(True)}}, r"\.V1\.value: must be a finite number"),
    ({"quantity": "km", "vehicle_km": {"V1": _entry(1.0)}}, r"quantity: must be 'vehicle_km' or 'share'"),
    ({"quantity": "share", "shares": {"V1": _entry(1.0)}, "extra": 1}, r"\.extra: unknown key"),
])
def test_bad_presets_are_one_line(preset, message):
    with pytest.raises(ConfigError, match=message):
        preset_shares(preset, "traffic_mix.presets.x")


def test_a_bad_presets_file_is_one_line(tmp_path: Path):
    path = tmp_path / "mix.yaml"
    path.write_text(yaml.safe_dump({"mixes": {}}))
    with pytest.raises(ConfigError, match="^traffic_mix: mix.yaml: must be a mapping with the one key 'presets'"):
        load_traffic_mix_presets(path)
    path.write_text(yaml.safe_dump({"presets": {"a": {"quantity": "share",
                                                      "shares": {"V1": _entry(0.25), "N1": _entry(0.75)}}}}))
    assert load_traffic_mix_presets(path) == {"a": {c: {"V1": 0.25, "N1": 0.75}.get(c, 0.0) for c in CATEGORIES}}
