"""Spec-sheet predictions against published 0-100 km/h times and top speeds of real cars
(configs/validation/real_cars.yaml; the report with every error is docs/validation.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from dynamics import simulate_speed_up
from dynamics.vehicle.specsheet import vehicle_from_spec

CARS = yaml.safe_load((Path(__file__).parents[2] / "configs" / "validation" / "real_cars.yaml").read_text())["cars"]
#: published top speeds of exactly 250 km/h are electronic limiters, not physics
LIMITED_KMH = 250.0


@pytest.fixture(scope="module")
def errors():
    t100, vmax = [], []
    for car in CARS:
        summary = simulate_speed_up(vehicle_from_spec(car["spec"])).summary
        published = car["published"]
        t100.append(summary["t_0_100_s"] / published["t_0_100_s"] - 1.0)
        if published["v_max_kmh"] != LIMITED_KMH:
            vmax.append(summary["v_max_kmh"] / published["v_max_kmh"] - 1.0)
    return np.array(t100), np.array(vmax)


def test_validation_set_covers_petrol_diesel_manual_and_automatic():
    kinds = {(c["spec"]["engine"]["fuel"], c["spec"]["transmission"]["type"]) for c in CARS}
    assert kinds == {("petrol", "manual"), ("petrol", "automatic"), ("diesel", "manual"), ("diesel", "automatic")}
    assert len(CARS) >= 8


def test_top_speed_median_error_meets_the_three_percent_target(errors):
    assert np.median(np.abs(errors[1])) <= 0.03


def test_zero_to_hundred_median_error_meets_the_six_percent_target(errors):
    # Measured value and its command: docs/validation.md.
    assert np.median(np.abs(errors[0])) <= 0.06


def test_zero_to_hundred_has_no_large_bias(errors):
    """A median within target could hide two opposite biases; the mean signed error must stay small."""
    assert abs(np.mean(errors[0])) <= 0.04
