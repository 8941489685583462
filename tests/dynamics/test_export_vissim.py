"""Vissim export: maximum-acceleration functions in Vissim's data-point layout (x km/h; y, yMin,
yMax m/s²), gradient-compensated for Vissim's own −0.1 m/s² per % rule."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.export.sumo import slope_classes
from dynamics.export.vissim import (
    COLUMNS,
    VISSIM_GRADIENT_MPS2_PER_PCT,
    com_data_points,
    functions_csv,
    make_functions,
)
from dynamics.limits import load_limits


def test_functions_per_load_and_slope_class_follow_a_max() -> None:
    lim = load_limits("V3")
    funcs = make_functions(lim, [0.0, 24925.0], slope_classes(bins_deg=[-6, -2, 2, 6]))
    assert [f.number for f in funcs] == [1, 2, 3, 4, 5, 6]
    for f in funcs:
        x = np.array([p.x_kmh for p in f.points])
        assert x[0] == 0.0 and np.all(np.diff(x) > 0) and x[-1] == pytest.approx(lim.domain("v_mps")[1] * 3.6)
        a = lim.a_max(x / 3.6, f.slope_class.slope_deg, f.load_kg)
        grade = 100 * math.tan(math.radians(f.slope_class.slope_deg))
        y = np.array([p.y_mps2 for p in f.points])
        # after Vissim subtracts 0.1 m/s² per % on a link of the class gradient, y becomes a_max
        assert np.allclose(y - VISSIM_GRADIENT_MPS2_PER_PCT * grade, a, atol=2e-4)
    # heavier and steeper: less acceleration at 40 km/h
    at40 = {(f.load_kg, f.slope_class.index): [p.a_max_mps2 for p in f.points if p.x_kmh == 40.0][0] for f in funcs}
    assert at40[(0.0, 1)] > at40[(24925.0, 1)] > at40[(24925.0, 2)]


def test_csv_layout_and_com_list() -> None:
    funcs = make_functions(load_limits("V1"), [200.0], slope_classes(slope_deg=0.0), step_kmh=10.0)
    rows = list(csv.DictReader(io.StringIO(functions_csv(funcs))))
    assert tuple(rows[0]) == COLUMNS and len(rows) == len(funcs[0].points)
    assert all(r["y_mps2"] == r["ymin_mps2"] == r["ymax_mps2"] for r in rows)
    assert [float(r["x_kmh"]) for r in rows[:3]] == [0.0, 10.0, 20.0]
    pts = com_data_points(funcs[0])
    assert len(pts) == 4 * len(funcs[0].points) and pts[4] == 10.0


@pytest.mark.parametrize(("loads", "bins", "step"), [([500.0], None, 5.0), ([0.0], [12.0, 14.0], 5.0),
                                                      ([0.0], None, 0.0)])
def test_bad_input_is_a_config_error(loads: list[float], bins: list[float] | None, step: float) -> None:
    with pytest.raises(ConfigError):
        make_functions(load_limits("V1"), loads, slope_classes(bins_deg=bins), step_kmh=step)


def test_cli(tmp_path: Path) -> None:
    from agents.cli import main

    out = tmp_path / "v.csv"
    assert main(["export-vissim", "--category", "V2", "--load-kg", "0", "390", "--slope-bins", "-2", "2", "6",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert {r["function_no"] for r in rows} == {"1", "2", "3", "4"}
