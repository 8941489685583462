"""Tractor-semitrailer (V3) physics checks (as for the cars) and the published heavy-vehicle
comparisons of docs/validation.md. Every measured error is printed (``pytest -s``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import dynamics
from dynamics.validation.truck import (
    crawl_speed,
    distance_between_speeds_m,
    grade_to_deg,
    gradeability_pct,
    startability_pct,
    t_0_80_s,
)
from dynamics.vehicle.defaults import G_MPS2

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def v3() -> dynamics.Vehicle:
    return dynamics.load_vehicle("v3_tractor_semitrailer")


def _band_mean(res: dynamics.SpeedUpResult, v_lo: float, v_hi: float, gear: int) -> float:
    s = res.series
    sel = (s["v_mps"] >= v_lo) & (s["v_mps"] <= v_hi) & (s["gear"] == gear)
    sel &= ~s["shift_in_progress"] & ~s["traction_limited"]
    assert sel.sum() > 20
    return float(np.mean(s["a_mps2"][sel]))


def test_upgrade_lowers_acceleration_by_g_sin_alpha(v3: dynamics.Vehicle) -> None:
    """Same gear, same speed band, not traction-limited: Δa = m·g·sin α / (m + J/r²)."""
    load = v3.payload_max_kg
    flat = dynamics.simulate_speed_up(v3, 0.0, load)
    slope = grade_to_deg(1.0)
    up = dynamics.simulate_speed_up(v3, slope, load)
    gear = 9
    v_lo, v_hi = 14.0, 16.0
    da = _band_mean(flat, v_lo, v_hi, gear) - _band_mean(up, v_lo, v_hi, gear)
    m = v3.mass_without_load_kg + load
    ratio = v3.gearbox.total_ratios()[gear - 1]
    j = 8 * v3.tyre.wheel_inertia_kgm2 + 6 * v3.trailer.tyre.wheel_inertia_kgm2  # type: ignore[union-attr]
    j += v3.gearbox.efficiency * (v3.engine.inertia_kgm2 + v3.gearbox.input_inertia_kgm2) * ratio**2
    expected = m * G_MPS2 * math.sin(math.radians(slope)) / (m + j / v3.tyre.dynamic_radius_m**2)
    print(
        f"\nΔa(1 % grade, gear {gear}) = {da:.4f} m/s², expected {expected:.4f} (g·sin α = "
        f"{G_MPS2 * math.sin(math.radians(slope)):.4f})"
    )
    assert da == pytest.approx(expected, rel=0.05)


def test_payload_lowers_acceleration(v3: dynamics.Vehicle) -> None:
    empty = dynamics.simulate_speed_up(v3, 0.0, 0.0)
    half = dynamics.simulate_speed_up(v3, 0.0, 0.5 * v3.payload_max_kg)
    full = dynamics.simulate_speed_up(v3, 0.0, v3.payload_max_kg)
    times = []
    for res in (empty, half, full):
        t = dynamics.sim.manoeuvre.time_to_speed(res.series["t_s"], res.series["v_mps"], 60.0 / 3.6)
        assert t is not None
        times.append(t)
    print(f"\n0-60 km/h: empty {times[0]:.1f} s, half {times[1]:.1f} s, loaded {times[2]:.1f} s")
    assert times[0] < times[1] < times[2]
    # and a lower mean acceleration at every speed band in top gears
    for v_lo in (20.0, 24.0):
        a = [
            float(np.mean(r.series["a_mps2"][(r.series["v_mps"] > v_lo) & (r.series["v_mps"] < v_lo + 2)]))
            for r in (empty, full)
        ]
        assert a[1] < a[0]


@pytest.mark.parametrize(("grade_pct", "load_key"), [(0.0, "empty"), (0.0, "full"), (5.0, "full"), (-3.0, "empty")])
def test_energy_bookkeeping_closes(v3: dynamics.Vehicle, grade_pct: float, load_key: str) -> None:
    load = 0.0 if load_key == "empty" else v3.payload_max_kg
    res = dynamics.simulate_speed_up(v3, grade_to_deg(grade_pct), load)
    print(f"\nenergy residual grade {grade_pct:g} %, {load_key}: {res.summary['energy_residual_rel']:.2e}")
    assert abs(res.summary["energy_residual_rel"]) < 1e-5


def test_top_speed_matches_force_balance(v3: dynamics.Vehicle) -> None:
    res = dynamics.simulate_speed_up(v3, 0.0, 0.0)
    v_top = dynamics.steady_top_speed_mps(v3, 0.0, 0.0) * 3.6
    print(f"\nunloaded flat: v_max {res.summary['v_max_kmh']:.1f} km/h, force balance {v_top:.1f} km/h")
    assert res.summary["stop_reason"] == "top_speed"
    assert res.summary["v_max_kmh"] == pytest.approx(0.98 * v_top, rel=0.01)


def test_sustained_crawl_speed_matches_force_balance(v3: dynamics.Vehicle) -> None:
    c = crawl_speed(v3, 3.0, v3.payload_max_kg)
    print(
        f"\nloaded 3 %: sustained {c.sustained_kmh:.1f} km/h, force balance {c.force_balance_kmh:.1f} km/h, "
        f"speed-up terminal {c.speed_up_terminal_kmh:.1f} km/h"
    )
    assert c.sustained_kmh == pytest.approx(c.force_balance_kmh, rel=0.03)
    assert c.speed_up_terminal_kmh <= c.sustained_kmh


def _published_crawl() -> list[dict[str, object]]:
    data = yaml.safe_load((REPO / "configs" / "validation" / "heavy_vehicles.yaml").read_text())
    return list(data.get("crawl_speeds") or [])


@pytest.mark.parametrize("entry", _published_crawl(), ids=lambda e: f"{e['grade_pct']}pct_{e['crawl_speed_kmh']}")
def test_published_crawl_speed(v3: dynamics.Vehicle, entry: dict[str, object]) -> None:
    """Sustained crawl speed against every published value in configs/validation/heavy_vehicles.yaml
    (target 10 %), with V3 loaded to the comparator's weight-to-power ratio.

    A comparator whose weight-to-power ratio is not stated cannot be matched to a truck: its error
    is reported and the check is an expected failure, never tuned."""
    grade = float(entry["grade_pct"])  # type: ignore[arg-type]
    published = float(entry["crawl_speed_kmh"])  # type: ignore[arg-type]
    wp = entry.get("weight_to_power_kg_per_kw")
    mass = float(wp) * v3.engine.max_power_kw if wp is not None else 40_000.0  # type: ignore[arg-type]
    load = mass - v3.mass_without_load_kg
    assert 0.0 <= load <= v3.payload_max_kg, "comparator mass outside V3's unloaded…loaded range"
    c = crawl_speed(v3, grade, load)
    err = (c.sustained_kmh - published) / published
    print(
        f"\ncrawl {grade:g} % at {mass / v3.engine.max_power_kw:.1f} kg/kW: model sustained {c.sustained_kmh:.1f}"
        f" km/h (speed-up terminal {c.speed_up_terminal_kmh:.1f}) vs published {published:.1f} km/h → error"
        f" {100 * err:+.1f} % [{entry['source']}]"
    )
    if wp is None:
        pytest.xfail(f"comparator weight-to-power unknown; error {100 * err:+.1f} %")
    assert abs(err) <= 0.10


def _published_distance_runs() -> list[dict[str, object]]:
    data = yaml.safe_load((REPO / "configs" / "validation" / "heavy_vehicles.yaml").read_text())
    return [e for e in data.get("acceleration") or [] if "distance_m" in e]


@pytest.mark.parametrize("entry", _published_distance_runs(), ids=lambda e: f"{e['speed_to_kmh']}kmh")
def test_published_acceleration_distance(v3: dynamics.Vehicle, entry: dict[str, object]) -> None:
    """Distance to accelerate between two speeds on the flat against the HCM TT curve (no target
    set; reported). The HCM model has constant peak power and no gear shifts, so the model,
    which shifts with 1 s AMT interruptions, must not be shorter by more than 5 %, and a gap above
    30 % would mean a physics error rather than shift losses."""
    mass = float(entry["weight_to_power_kg_per_kw"]) * v3.engine.max_power_kw  # type: ignore[arg-type]
    v_from = float(entry["speed_from_kmh"]) / 3.6  # type: ignore[arg-type]
    v_to = float(entry["speed_to_kmh"]) / 3.6  # type: ignore[arg-type]
    d_model = distance_between_speeds_m(v3, mass - v3.mass_without_load_kg, v_from, v_to)
    assert np.isfinite(d_model), "the model never reaches the end speed"
    published = float(entry["distance_m"])  # type: ignore[arg-type]
    err = (d_model - published) / published
    print(
        f"\n{entry['speed_from_kmh']}→{entry['speed_to_kmh']} km/h on the flat: model {d_model:.0f} m vs HCM"
        f" {published:.0f} m → error {100 * err:+.1f} %"
    )
    assert -0.05 <= err <= 0.30


def test_gradeability_and_0_80_reported(v3: dynamics.Vehicle) -> None:
    """No published gradeability / 0-80 km/h figure for a 40 t diesel combination was found
    (configs/validation/heavy_vehicles.yaml): the model's values are reported and bounded by the
    one lower bound that was found (a diesel semi 'can take over 30 s to 60 mph'), read here as
    'over 30 s to 80 km/h' because the EU road-speed limiter (90 km/h) keeps V3 below 60 mph."""
    loaded = v3.payload_max_kg
    g, at = gradeability_pct(v3, loaded)
    start = startability_pct(v3, loaded)
    t80 = t_0_80_s(v3, loaded)
    res = dynamics.simulate_speed_up(v3, 0.0, loaded, t_max_s=240.0)
    v_top_kmh = res.summary["v_max_kmh"]
    print(
        f"\nloaded: gradeability {g:.1f} % (at {at:.0f} km/h), startability {start:.1f} %, 0-80 {t80} s, "
        f"top {v_top_kmh:.1f} km/h"
    )
    assert t80 is not None and t80 > 30.0
    assert v_top_kmh <= v3.road_speed_limit_kmh
    assert 10.0 < g < 40.0 and 10.0 < start < 40.0
