"""A small fake of the simulator interface (``load_vehicle`` / ``simulate_speed_up``) for tests.

A point-mass car with a 5-speed gearbox, fixed-rpm upshifts with a torque interruption, a
traction limit and road loads. Not physics to rely on: it only produces time series of the
right shape (shift gaps, launch, top speed) so the sweep, sampling and fit can be tested
before, and independently of, the real simulator.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass

import numpy as np

G_MPS2 = 9.81
MU = {"dry_asphalt": 1.0, "wet_asphalt": 0.7, "snow": 0.3, "ice": 0.1}


@dataclass(frozen=True)
class FakeVehicle:
    name: str = "fake_car"
    category: str = "passenger_car"
    payload_max_kg: float = 500.0
    mass_kg: float = 1300.0
    model_version: str = "fake-1"


@dataclass(frozen=True)
class FakeResult:
    series: dict
    summary: dict


def load_vehicle(path_or_preset: str) -> FakeVehicle:
    if path_or_preset == "fake_truck":
        return FakeVehicle("fake_truck", "truck_semitrailer", 25000.0, 15000.0)
    return FakeVehicle()


def simulate_speed_up(vehicle, slope_deg=0.0, load_kg=0.0, surface="dry_asphalt", integrator="compiled"):
    if surface not in MU:
        raise ValueError(f"unknown surface {surface!r}")
    t0 = time.perf_counter()
    sleep_s = float(os.environ.get("FAKE_SIM_SLEEP_S", "0"))
    if sleep_s:
        time.sleep(sleep_s)
    m = vehicle.mass_kg + load_kg
    alpha = math.radians(slope_deg)
    ratios = [3.6, 2.1, 1.4, 1.0, 0.8]
    final, r_w, p_w = 4.0, 0.31, 90e3 * m / 1300.0 if vehicle.name == "fake_truck" else 90e3
    dt, t, v, gear, shift_left = 0.02, 0.0, 0.0, 0, 0.0
    rows = []
    for _ in range(6000):
        rpm = max(v / r_w * ratios[gear] * final * 60 / (2 * math.pi), 1000.0)
        if shift_left <= 0 and rpm > 6000 and gear < len(ratios) - 1:
            gear, shift_left = gear + 1, 0.3
        shifting = shift_left > 0
        torque = 0.0 if shifting else min(p_w / (rpm * 2 * math.pi / 60), 220.0)
        f_drive = torque * ratios[gear] * final * 0.9 / r_w
        f_grip = MU[surface] * 0.55 * m * G_MPS2 * math.cos(alpha)
        limited = f_drive > f_grip
        f = min(f_drive, f_grip) - m * G_MPS2 * (0.012 * math.cos(alpha) + math.sin(alpha)) - 0.4 * v * v
        delta = 1.04 + 0.02 * ratios[gear] ** 2
        a = f / (delta * m)
        if v <= 0 and a < 0:
            a = 0.0
        rows.append((t, v, a, gear + 1, rpm, shifting, limited))
        if t > 5 and a < 0.02 and not shifting:
            break
        shift_left -= dt
        v = max(v + a * dt, 0.0)
        t += dt
    arr = list(zip(*rows, strict=True))
    series = {
        "t_s": np.array(arr[0]),
        "x_m": np.cumsum(np.array(arr[1])) * dt,
        "v_mps": np.array(arr[1]),
        "a_mps2": np.array(arr[2]),
        "gear": np.array(arr[3]),
        "engine_rpm": np.array(arr[4]),
        "shift_in_progress": np.array(arr[5], dtype=bool),
        "traction_limited": np.array(arr[6], dtype=bool),
    }
    summary = {
        "t_0_100_s": None,
        "v_max_kmh": float(series["v_mps"].max() * 3.6),
        "a_peak_mps2": float(series["a_mps2"].max()),
        "n_shifts": int(np.count_nonzero(np.diff(series["gear"]))),
        "traction_limited": bool(series["traction_limited"].any()),
        "wall_s": time.perf_counter() - t0,
    }
    return FakeResult(series, summary)


def simulate_vehicle(vehicle, slope_deg=0.0, load_kg=0.0, surface="dry_asphalt", integrator="compiled"):
    """The fake simulator driven by a real :class:`dynamics.Vehicle`: its mass and payload, so that
    two spec sheets of one name give different runs (the sweep key test)."""
    fake = FakeVehicle(vehicle.name, vehicle.category, vehicle.payload_max_kg, vehicle.mass_without_load_kg)
    return simulate_speed_up(fake, slope_deg, load_kg, surface, integrator)


def simulate_unphysical(vehicle, slope_deg=0.0, load_kg=0.0, surface="dry_asphalt", integrator="compiled"):
    """The fake simulator whose uphill runs violate the energy balance (flagged as the real one would)."""
    result = simulate_speed_up(vehicle, slope_deg, load_kg, surface, integrator)
    residual = 0.2 if slope_deg > 0 else 1e-8
    result.summary.update(energy_residual_rel=residual, energy_residual_ok=residual <= 1e-3)
    return result
