"""Spec-sheet predictions against published 0-100 km/h times and top speeds of real cars.

    python -m dynamics.validation.cars [--sensitivity]

prints the Markdown report of docs/validation.md (b): every car, every error, the medians, and with
``--sensitivity`` how the errors move when one estimated category default changes.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
from pathlib import Path
from typing import Any

import numpy as np

from dynamics.files import load_yaml
from dynamics.sim.manoeuvre import simulate_speed_up
from dynamics.vehicle import specsheet
from dynamics.vehicle.defaults import PASSENGER_CAR

CARS_FILE = Path(__file__).resolve().parents[2] / "configs" / "validation" / "real_cars.yaml"
LIMITED_KMH = 250.0


def evaluate(cars: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Simulate every car from its spec sheet; one row of predictions and errors per car."""
    rows = []
    for car in cars:
        vehicle = specsheet.vehicle_from_spec(car["spec"])
        s = simulate_speed_up(vehicle).summary
        pub = car["published"]
        rows.append(
            {
                "name": car["name"],
                "description": car.get("description", ""),
                "fuel": vehicle.engine.fuel,
                "gearbox": vehicle.gearbox.kind,
                "drive": vehicle.driven_axle,
                "t100_pub": pub["t_0_100_s"],
                "t100_sim": s["t_0_100_s"],
                "t100_err": s["t_0_100_s"] / pub["t_0_100_s"] - 1.0,
                "vmax_pub": pub["v_max_kmh"],
                "vmax_sim": s["v_max_kmh"],
                "vmax_err": None if pub["v_max_kmh"] == LIMITED_KMH else s["v_max_kmh"] / pub["v_max_kmh"] - 1.0,
            }
        )
    return rows


def medians(rows: list[dict[str, Any]]) -> tuple[float, float, float]:
    t = np.array([r["t100_err"] for r in rows])
    v = np.array([r["vmax_err"] for r in rows if r["vmax_err"] is not None])
    return float(np.median(np.abs(t))), float(np.mean(t)), float(np.median(np.abs(v)))


#: the unsourced passenger-car estimates that the public tools' defaults replaced (history in docs/validation.md)
UNSOURCED_ESTIMATES: dict[str, Any] = {
    "engine_inertia_base_kgm2": 0.15,
    "engine_inertia_per_litre_kgm2": 0.0,
    "engine_inertia_diesel_factor": 1.0,
    "shift_time_manual_s": 0.5,
    "converter_stall_torque_ratio": 2.0,
    "converter_coupling_speed_ratio": 0.85,
}

SENSITIVITY: list[tuple[str, dict[str, Any]]] = [
    ("all three unsourced estimates (inertia 0.15, shift 0.5 s, converter 2.0 / 0.85)", UNSOURCED_ESTIMATES),
    (
        "engine inertia fixed 0.15 kg·m², no displacement formula (unsourced estimate)",
        {"engine_inertia_base_kgm2": 0.15, "engine_inertia_per_litre_kgm2": 0.0, "engine_inertia_diesel_factor": 1.0},
    ),
    ("CO2MPAS inertia without the ×2 for diesel engines", {"engine_inertia_diesel_factor": 1.0}),
    (
        "engine-only inertia fit 0.046 + 0.026·V[l], no flywheel/clutch (docs/parameter_sources.md §6)",
        {
            "engine_inertia_base_kgm2": 0.046,
            "engine_inertia_per_litre_kgm2": 0.026,
            "engine_inertia_diesel_factor": 1.0,
        },
    ),
    ("manual shift 0.5 s (unsourced estimate; default 0.2 s)", {"shift_time_manual_s": 0.5}),
    ("manual shift 0.3 s", {"shift_time_manual_s": 0.3}),
    ("manual shift 0.1 s", {"shift_time_manual_s": 0.1}),
    ("clutch engagement 0.5 s (default 0.3 s)", {"clutch_engage_s": 0.5}),
    ("manual efficiency 0.95 (default 0.92)", {"efficiency_manual": 0.95}),
    (
        "efficiencies 0.975 manual / 0.965 automatic (CO2MPAS gbp01 alone)",
        {"efficiency_manual": 0.975, "efficiency_automatic": 0.965},
    ),
    ("relaxation length 0.1 m (default 0.3 m)", {"relaxation_length_m": 0.1}),
    (
        "converter 2.0 / 0.85 (unsourced estimate; default CO2MPAS 1.9 / 0.87)",
        {"converter_stall_torque_ratio": 2.0, "converter_coupling_speed_ratio": 0.85},
    ),
    ("drag coefficient 0.30 (default 0.32)", {"cd": 0.30}),
]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sensitivity", action="store_true", help="also vary each estimated default")
    args = parser.parse_args()
    cars = load_yaml(CARS_FILE, "cars")["cars"]
    rows = evaluate(cars)
    print(
        f"Date {datetime.date.today().isoformat()}; command `python -m dynamics.validation.cars"
        f"{' --sensitivity' if args.sensitivity else ''}`; {len(rows)} cars from {CARS_FILE.name}.\n"
    )
    print(
        "| car (JRC row) | description | gearbox | drive | 0-100 published [s] | simulated [s] | error | "
        "v_max published [km/h] | simulated [km/h] | error |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        verr = "limited" if r["vmax_err"] is None else f"{r['vmax_err'] * 100:+.1f} %"
        print(
            f"| {r['name']} | {r['description']} | {r['gearbox']} | {r['drive']} | {r['t100_pub']:.1f} | "
            f"{r['t100_sim']:.2f} | {r['t100_err'] * 100:+.1f} % | {r['vmax_pub']:.0f} | {r['vmax_sim']:.1f} | {verr} |"
        )
    med_t, mean_t, med_v = medians(rows)
    print(
        f"\nmedian |error| 0-100 km/h: **{med_t * 100:.1f} %** (target ≤ 6 %), "
        f"mean signed error {mean_t * 100:+.1f} %; "
        f"median |error| top speed: **{med_v * 100:.1f} %** (target ≤ 3 %, "
        f"{sum(r['vmax_err'] is not None for r in rows)} cars without a 250 km/h limiter)."
    )
    for kind in ("manual", "automatic"):
        sub = [r for r in rows if r["gearbox"] == kind]
        m_t, mean_k, m_v = medians(sub)
        print(
            f"- {kind} ({len(sub)} cars): median |error| 0-100 {m_t * 100:.1f} %, mean {mean_k * 100:+.1f} %; "
            f"top speed {m_v * 100:.1f} %"
        )
    if args.sensitivity:
        print("\n| estimated default changed | median abs. error 0-100 | mean error 0-100 | median abs. error v_max |")
        print("|---|---|---|---|")
        print(f"| none (as shipped) | {med_t * 100:.1f} % | {mean_t * 100:+.1f} % | {med_v * 100:.1f} % |")
        for label, change in SENSITIVITY:
            specsheet.CATEGORY_DEFAULTS["passenger_car"] = dataclasses.replace(PASSENGER_CAR, **change)
            try:
                m_t, mean_k, m_v = medians(evaluate(cars))
            finally:
                specsheet.CATEGORY_DEFAULTS["passenger_car"] = PASSENGER_CAR
            print(f"| {label} | {m_t * 100:.1f} % | {mean_k * 100:+.1f} % | {m_v * 100:.1f} % |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
