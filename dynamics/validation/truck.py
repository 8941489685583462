"""Validation runs of the tractor-semitrailer (V3): crawl speeds, gradeability, 0-80 km/h, a(v).

Reproduce every number and the figure of docs/validation.md, section "Tractor-semitrailer (V3)"::

    .venv/bin/python -m dynamics.validation.truck            # table to stdout
    .venv/bin/python -m dynamics.validation.truck --figure docs/figures/v3_payload_av.png
    .venv/bin/python -m dynamics.validation.truck --sensitivity   # + the defaults' sensitivity table
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.files import load_yaml
from dynamics.physics import layout as mc
from dynamics.physics.powertrain import steady_top_speed_mps, traction_characteristic
from dynamics.physics.tyre import peak_coefficient
from dynamics.sim import integrate as it
from dynamics.sim.assemble_truck import truck_setup
from dynamics.sim.manoeuvre import simulate_speed_up, time_to_speed
from dynamics.vehicle.defaults_truck import TRUCK_SEMITRAILER
from dynamics.vehicle.loader import load_vehicle, read_yaml, resolve_vehicle_path
from dynamics.vehicle.params import Vehicle
from dynamics.vehicle.specsheet_truck import truck_from_spec
from dynamics.vehicle.surfaces import get_surface

#: a crawl-speed run stops once the mean acceleration over 0.5 s (outside shifts) is below this [m/s²]
CRAWL_ACCEL_STOP_MPS2 = 0.002
#: a start on a grade counts as successful once this speed is reached [m/s]
START_SPEED_MPS = 2.0


def grade_to_deg(grade_pct: float) -> float:
    """Road slope angle [°] of a grade given in percent (rise over run)."""
    return math.degrees(math.atan(grade_pct / 100.0))


@dataclass(frozen=True)
class CrawlResult:
    """Crawl speed of one grade: simulated terminal speed and the force-balance value [km/h]."""

    grade_pct: float
    load_kg: float
    speed_up_terminal_kmh: float
    sustained_kmh: float
    force_balance_kmh: float
    t_end_s: float


def crawl_speed(vehicle: Vehicle, grade_pct: float, load_kg: float, t_max_s: float = 600.0) -> CrawlResult:
    """Terminal speed of a full-throttle speed-up from rest on a sustained upgrade.

    ``speed_up_terminal_kmh`` uses simulate_speed_up's own stop rule (mean acceleration below
    0.05 m/s²); ``sustained_kmh`` runs the same model on until the acceleration is below
    ``CRAWL_ACCEL_STOP_MPS2`` (or 98 % of the force-balance speed) — the sustained crawl speed."""
    slope = grade_to_deg(grade_pct)
    res = simulate_speed_up(vehicle, slope, load_kg)
    setup = truck_setup(vehicle, get_surface("dry_asphalt"), slope, load_kg)
    mu = peak_coefficient(setup.driven_static_load_n, setup.p[mc.FZ0_F], setup.p)
    v_fb = steady_top_speed_mps(vehicle, slope, load_kg, traction_limit_n=mu * setup.driven_static_load_n)
    stop = it.StopRule(t_max_s=t_max_s, v_stop_mps=0.0, accel_stop_mps2=CRAWL_ACCEL_STOP_MPS2)
    records, _ = it.integrate_speed_up(setup, "compiled", stop, it.IntegratorOptions())
    return CrawlResult(
        grade_pct,
        load_kg,
        res.summary["v_max_kmh"],
        float(records[:, it.O_V].max() * 3.6),
        v_fb * 3.6,
        float(records[-1, it.O_T]),
    )


def can_start(vehicle: Vehicle, grade_pct: float, load_kg: float) -> bool:
    """True if the combination starts from rest on ``grade_pct`` and reaches START_SPEED_MPS."""
    setup = truck_setup(vehicle, get_surface("dry_asphalt"), grade_to_deg(grade_pct), load_kg)
    stop = it.StopRule(t_max_s=40.0, v_stop_mps=START_SPEED_MPS, accel_stop_mps2=-1e9)
    records, _ = it.integrate_speed_up(setup, "compiled", stop, it.IntegratorOptions())
    return bool(records[-1, it.O_V] >= START_SPEED_MPS)


def startability_pct(vehicle: Vehicle, load_kg: float, lo: float = 1.0, hi: float = 40.0, tol: float = 0.25) -> float:
    """Steepest grade [%] the combination can start on (bisection on :func:`can_start`)."""
    if not can_start(vehicle, lo, load_kg):
        return 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if can_start(vehicle, mid, load_kg):
            lo = mid
        else:
            hi = mid
    return lo


def gradeability_pct(vehicle: Vehicle, load_kg: float) -> tuple[float, float]:
    """Quasi-static gradeability: the steepest grade [%] the traction envelope (capped by the driven
    axles' peak adhesion at their static load on the flat) can hold at steady speed, and that speed
    [km/h]. Grade resistance m·g·sin α and rolling resistance f·m·g·cos α are solved exactly."""
    setup = truck_setup(vehicle, get_surface("dry_asphalt"), 0.0, load_kg)
    mu = peak_coefficient(setup.driven_static_load_n, setup.p[mc.FZ0_F], setup.p)
    tc = traction_characteristic(vehicle, 0.0, load_kg, n=4000)
    force = np.minimum(np.nan_to_num(tc.envelope_n, nan=0.0), mu * setup.driven_static_load_n)
    mass = vehicle.mass_without_load_kg + load_kg
    aero = tc.resistance_n - vehicle.tyre.rolling_resistance_coeff * mass * 9.80665
    # F − aero = m·g·(sin α + f·cos α) = m·g·√(1+f²)·sin(α + atan f)
    f = vehicle.tyre.rolling_resistance_coeff
    s = np.clip((force - aero) / (mass * 9.80665 * math.sqrt(1.0 + f * f)), -1.0, 1.0)
    alpha = np.arcsin(s) - math.atan(f)
    i = int(np.argmax(alpha))
    return 100.0 * math.tan(float(alpha[i])), float(tc.v_mps[i] * 3.6)


def t_0_80_s(vehicle: Vehicle, load_kg: float, slope_deg: float = 0.0) -> float | None:
    """Time [s] from rest to 80 km/h at full throttle."""
    res = simulate_speed_up(vehicle, slope_deg, load_kg, t_max_s=240.0)
    return time_to_speed(res.series["t_s"], res.series["v_mps"], 80.0 / 3.6)


def av_curve(vehicle: Vehicle, grade_pct: float, load_kg: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Speed [m/s] and acceleration [m/s², 0.5 s moving mean] of a speed-up on ``grade_pct``."""
    res = simulate_speed_up(vehicle, grade_to_deg(grade_pct), load_kg, t_max_s=300.0)
    v, a = res.series["v_mps"], res.series["a_mps2"]
    w = 50
    a_s = np.convolve(a, np.ones(w) / w, mode="same")
    return v, a_s


def payload_figure(vehicle: Vehicle, path: Path) -> None:
    """Loaded against unloaded a(v) on 0 %, 3 % and 6 % grades (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    colours = {0.0: "tab:blue", 3.0: "tab:orange", 6.0: "tab:red"}
    for grade, colour in colours.items():
        for load, style, label in ((0.0, "--", "unloaded"), (vehicle.payload_max_kg, "-", "loaded")):
            v, a = av_curve(vehicle, grade, load)
            ax.plot(v * 3.6, a, style, color=colour, lw=1.2, label=f"{grade:g} %, {label}")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("v [km/h]")
    ax.set_ylabel("a [m/s²] (0.5 s mean)")
    mass_l = vehicle.mass_without_load_kg + vehicle.payload_max_kg
    ax.set_title(
        f"{vehicle.name}: a(v), unloaded {vehicle.mass_without_load_kg / 1000:.1f} t vs loaded {mass_l / 1000:.1f} t"
    )
    ax.legend(fontsize=8, ncol=2)
    ax.set_ylim(-0.6, 3.0)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


#: one-at-a-time variations of the estimated (and two alternative sourced) truck defaults
SENSITIVITY: tuple[tuple[str, str, float], ...] = (
    ("relaxation length 0.3 m (ESTIMATE 0.6)", "relaxation_length_m", 0.3),
    ("payload CG height 1.3 m (ESTIMATE 1.9; Kraz loaded-body value)", "payload_height_m", 1.3),
    ("clutch engagement 1.5 s (ESTIMATE 2.0)", "clutch_engage_s", 1.5),
    ("idle 700 rpm (ESTIMATE 600)", "idle_rpm_diesel", 700.0),
    ("tyre damping ratio 0.1 (ESTIMATE 0.05)", "tyre_damping_ratio", 0.1),
    ("rolling resistance 0.006 (VECTO-class tyre; default 0.008 .tir QSY1)", "rolling_resistance_coeff", 0.006),
    ("CdxA 6.0 m² (certified-class; default VECTO standard 8.8)", "cd_a_m2", 6.0),
)


def distance_between_speeds_m(vehicle: Vehicle, load_kg: float, v_from_mps: float, v_to_mps: float) -> float:
    """Distance [m] a full-throttle flat-road speed-up from rest covers between first reaching
    ``v_from_mps`` and first reaching ``v_to_mps``; NaN if ``v_to_mps`` is never reached."""
    res = simulate_speed_up(vehicle, 0.0, load_kg, t_max_s=240.0)
    v_env = np.maximum.accumulate(res.series["v_mps"])
    if v_env[-1] < v_to_mps:
        return float("nan")
    x = res.series["x_m"]
    return float(np.interp(v_to_mps, v_env, x) - np.interp(v_from_mps, v_env, x))


#: 80,000 lb, the US federal gross-weight limit the Tesla comparison quotes [kg]
US_GROSS_MASS_KG = 80_000 * 0.45359237

#: published heavy-vehicle figures (crawl speeds, acceleration distances) with their sources
PUBLISHED_FILE = Path(__file__).resolve().parents[2] / "configs" / "validation" / "heavy_vehicles.yaml"


def published_rows(vehicle: Vehicle, path: Path = PUBLISHED_FILE) -> list[str]:
    """Markdown rows: model against every published crawl speed and acceleration distance of
    ``path`` whose weight-to-power ratio is stated, V3 loaded to that ratio (sustained crawl
    speed; distance between two speeds of a flat-road speed-up)."""
    data = load_yaml(path, "published")
    rows = []
    for e in data.get("crawl_speeds") or []:
        wp = e.get("weight_to_power_kg_per_kw")
        if wp is None:
            continue
        load = float(wp) * vehicle.engine.max_power_kw - vehicle.mass_without_load_kg
        c = crawl_speed(vehicle, float(e["grade_pct"]), load)
        err = 100.0 * (c.sustained_kmh - e["crawl_speed_kmh"]) / e["crawl_speed_kmh"]
        rows.append(
            f"| crawl speed {e['grade_pct']} % | {wp} kg/kW | {e['crawl_speed_kmh']:.1f} km/h ({e['original']};"
            f" {e['reading']}) | {c.sustained_kmh:.1f} km/h | {err:+.1f} % |"
        )
    for e in data.get("acceleration") or []:
        if "distance_m" not in e:
            continue
        wp = float(e["weight_to_power_kg_per_kw"])
        load = wp * vehicle.engine.max_power_kw - vehicle.mass_without_load_kg
        d = distance_between_speeds_m(vehicle, load, e["speed_from_kmh"] / 3.6, e["speed_to_kmh"] / 3.6)
        err = 100.0 * (d - e["distance_m"]) / e["distance_m"]
        rows.append(
            f"| distance {e['speed_from_kmh']}→{e['speed_to_kmh']} km/h, flat | {wp} kg/kW |"
            f" {e['distance_m']:.0f} m ({e['reading']}) | {d:.0f} m | {err:+.1f} % |"
        )
    return rows


def sensitivity_rows(name: str = "v3_tractor_semitrailer") -> list[str]:
    """Markdown rows: loaded crawl speeds (speed-up terminal) and 0-80 km/h for each variation."""
    spec = read_yaml(resolve_vehicle_path(name))
    rows = []
    cases = (("default", None, 0.0), *SENSITIVITY)
    for label, field, value in cases:
        overrides: dict[str, Any] = {} if field is None else {field: value}
        d = dataclasses.replace(TRUCK_SEMITRAILER, **overrides)
        v = truck_from_spec(spec, name, d)
        load = v.payload_max_kg
        c3 = simulate_speed_up(v, grade_to_deg(3.0), load).summary["v_max_kmh"]
        c5 = simulate_speed_up(v, grade_to_deg(5.0), load).summary["v_max_kmh"]
        t80 = t_0_80_s(v, load)
        rows.append(f"| {label} | {c3:.1f} | {c5:.1f} | {t80:.1f} |")
    return rows


def main(argv: list[str] | None = None) -> None:
    """Print the V3 validation table; optionally write the payload a(v) figure."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--vehicle", default="v3_tractor_semitrailer")
    ap.add_argument("--figure", type=Path, default=None)
    ap.add_argument("--sensitivity", action="store_true", help="also print the sensitivity table")
    args = ap.parse_args(argv)
    v = load_vehicle(args.vehicle)
    loaded = v.payload_max_kg
    m_l = v.mass_without_load_kg + loaded
    print(
        f"{v.name}: unloaded {v.mass_without_load_kg:.0f} kg, loaded {m_l:.0f} kg, "
        f"{m_l / v.engine.max_power_kw:.1f} kg/kW loaded"
    )
    for load in (loaded, 0.0):
        for grade in (3.0, 5.0):
            c = crawl_speed(v, grade, load)
            print(
                f"crawl load={load:.0f} grade={grade:g}%: speed-up terminal {c.speed_up_terminal_kmh:.1f} km/h, "
                f"sustained {c.sustained_kmh:.1f} km/h (t={c.t_end_s:.0f} s), "
                f"force balance {c.force_balance_kmh:.1f}"
            )
        g, at = gradeability_pct(v, load)
        print(
            f"gradeability load={load:.0f}: quasi-static {g:.1f} % at {at:.1f} km/h, "
            f"startability {startability_pct(v, load):.2f} %"
        )
        print(f"0-80 km/h load={load:.0f}: {t_0_80_s(v, load)} s")
    us = dataclasses.replace(v, road_speed_limit_kmh=0.0)
    us_load = US_GROSS_MASS_KG - v.mass_without_load_kg
    res = simulate_speed_up(us, 0.0, us_load, t_max_s=240.0)
    t97 = time_to_speed(res.series["t_s"], res.series["v_mps"], 60.0 * 1.609344 / 3.6)
    print(f"0-60 mph at {US_GROSS_MASS_KG:.0f} kg (80,000 lb), road-speed limiter removed: {t97} s")
    print("| quantity | weight/power | published (HCM 7th ed., Exhibit 25-21) | model | error |\n|---|---|---|---|---|")
    print("\n".join(published_rows(v)))
    if args.sensitivity:
        print("| variation | crawl 3 % [km/h] | crawl 5 % [km/h] | 0-80 km/h [s] |\n|---|---|---|---|")
        print("\n".join(sensitivity_rows(args.vehicle)))
    if args.figure is not None:
        payload_figure(v, args.figure)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
