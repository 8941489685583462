"""Why Table 1's E cannot go lower on our data: the Eq. 4 floor of speed degree n1 per road slope,
and one run beside its best degree-n1 polynomial, for the figure of ``maxaccel table1 --plot``.

The floor itself is :func:`dynamics.fit_eq4.speed_degree_floor`; this module only splits it by
slope and picks the example run. See docs/fitting.md, "How low can Eq. 3 go?".
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics import fit, fit_data, fit_eq4
from dynamics.errors import ConfigError


@dataclass(frozen=True)
class SlopeFloors:
    """Floor of Eq. 4 [%] at speed degree ``n1`` per road slope [deg] for one vehicle (or V3 part),
    pooled over the loads at that slope."""

    label: str
    n1: int
    slope_deg: NDArray[np.float64]
    floor_pct: NDArray[np.float64]


@dataclass(frozen=True)
class ExampleRun:
    """One fixed-(slope, load) group of samples: v [m/s], a [m/s²], gear, the group's own best
    degree-n1 polynomial (Eq. 4 optimum) and the global Eq. 3 fit, both in m/s²."""

    label: str
    slope_deg: float
    load_kg: float
    n1: int
    v_mps: NDArray[np.float64]
    a_mps2: NDArray[np.float64]
    gear: NDArray[np.float64]
    a_best_mps2: NDArray[np.float64]
    a_eq3_mps2: NDArray[np.float64]
    E_best_pct: float
    E_eq3_pct: float


def _variables(label: str) -> tuple[str, ...]:
    return ("v_mps", "slope_deg") if label.startswith("V3") else fit.KNOWN_VARIABLES


def _select(conn: sqlite3.Connection, label: str) -> fit_data.FitData:
    if label.startswith("V3-"):
        return fit_data.select(conn, "V3", load_state=label.split("-", 1)[1])
    return fit_data.select(conn, label)


def slope_floors(conn: sqlite3.Connection, label: str, n1: int = 6) -> SlopeFloors:
    """Per-slope Eq. 4 floor of ``label`` (V1, V2, V3-unloaded, V3-loaded) at speed degree ``n1``."""
    c = _select(conn, label).columns
    group_by = _variables(label)[1:]
    optima = fit_eq4.per_group_optima(c, c["a_mps2"], n1, group_by)
    slopes = np.array(sorted({o.key[0] for o in optima}))
    floors = []
    for s in slopes:
        part = [o for o in optima if o.key[0] == s]
        n = sum(o.index.size for o in part)
        floors.append(sum(o.E_pct * o.index.size for o in part) / n)
    return SlopeFloors(label, n1, slopes, np.array(floors))


def example_run(
    conn: sqlite3.Connection, label: str = "V1", slope_deg: float = 0.0, load_kg: float = 0.0, n1: int = 6
) -> ExampleRun:
    """The samples of one (slope, load) of ``label``, its own best degree-``n1`` polynomial, and
    the default Eq. 3 fit (degrees (n1, 1, 1), relative weighting) over the whole vehicle."""
    d = _select(conn, label)
    c = d.columns
    variables = _variables(label)
    counted = np.abs(c["a_mps2"]) >= fit.A_EPS_MPS2
    sel = counted & np.isclose(c["slope_deg"], slope_deg)
    if "load_kg" in variables:
        sel &= np.isclose(c["load_kg"], load_kg)
    if not sel.any():
        raise ConfigError("example", f"{label} has no samples at slope {slope_deg:g} deg, load {load_kg:g} kg")
    degrees = (n1,) + (1,) * (len(variables) - 1)
    eq3 = fit.fit_power(c, c["a_mps2"], degrees, variables, k_folds=0)
    group = {k: v[sel] for k, v in c.items()}
    (best,) = fit_eq4.per_group_optima(group, group["a_mps2"], n1, ())
    order = np.argsort(group["v_mps"])
    a_eq3 = eq3.predict(group)
    a = group["a_mps2"]
    return ExampleRun(
        label=label,
        slope_deg=float(slope_deg),
        load_kg=float(load_kg),
        n1=n1,
        v_mps=group["v_mps"][order],
        a_mps2=a[order],
        gear=np.asarray(group["gear"], dtype=np.float64)[order],
        a_best_mps2=best.a_fit_mps2[order],
        a_eq3_mps2=a_eq3[order],
        E_best_pct=best.E_pct,
        E_eq3_pct=fit.approximation_error_pct(a_eq3, a)[0],
    )


def figure_inputs(conn: sqlite3.Connection) -> dict[str, Any]:
    """Everything the bounds figure draws besides Table 1: per-slope floors at n1 = 6 for every
    vehicle present, and the V1 example runs at 0° and +6°, unloaded (when V1 is present)."""
    floors = []
    for label in ("V1", "V2", "V3-unloaded", "V3-loaded"):
        try:
            floors.append(slope_floors(conn, label))
        except ConfigError:
            continue
    examples = []
    for slope in (0.0, 6.0):
        try:
            examples.append(example_run(conn, "V1", slope))
        except ConfigError:
            continue
    return {"floors": floors, "examples": examples}
