"""Why Table 1's E cannot go lower on our data: the Eq. 4 floor of speed degree n1 per road slope,
and one run beside its best degree-n1 polynomial, for the figure of ``maxaccel table1 --plot``.

The floor itself is :func:`dynamics.fit.eq4.speed_degree_floor`; this module only splits it by
slope and picks the example run. See docs/fitting.md, "How low can Eq. 3 go?".
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.fit import data as fit_data
from dynamics.fit import eq3 as fit
from dynamics.fit import eq4 as fit_eq4
from dynamics.fit import table1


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


def slope_floors(conn: sqlite3.Connection, label: str, n1: int = 6,
                 choice: fit_data.RunChoice | None = None) -> list[SlopeFloors]:
    """Per-slope Eq. 4 floor at speed degree ``n1`` of each fit of ``label`` (V1, V2: one; V3: the
    unloaded and the loaded fit, labelled V3-unloaded and V3-loaded)."""
    out = []
    for state, d, variables in table1.fit_parts(conn, label, choice):
        c = d.columns
        optima = fit_eq4.per_group_optima(c, c["a_mps2"], n1, variables[1:])
        slopes = sorted({o.key[0] for o in optima})
        floors = [fit_eq4.pooled_E_pct([o for o in optima if o.key[0] == s]) for s in slopes]
        name = label if state is None else f"{label}-{state}"
        out.append(SlopeFloors(name, n1, np.array(slopes), np.array(floors)))
    return out


def example_run(
    conn: sqlite3.Connection, label: str = "V1", slope_deg: float = 0.0, load_kg: float = 0.0, n1: int = 6,
    choice: fit_data.RunChoice | None = None,
) -> ExampleRun:
    """The samples of one (slope, load) of ``label`` (V3: of its unloaded fit), its own best
    degree-``n1`` polynomial, and the default Eq. 3 fit (degrees (n1, 1[, 1]), relative weighting)
    over the whole fit."""
    _, d, variables = table1.fit_parts(conn, label, choice)[0]
    c = d.columns
    sel = fit_eq4.counted(c["a_mps2"]) & np.isclose(c["slope_deg"], slope_deg)
    if "load_kg" in variables:
        sel &= np.isclose(c["load_kg"], load_kg)
    if not sel.any():
        raise fit_data.NoRunsError("example", f"{label} has no samples at slope {slope_deg:g} deg, load {load_kg:g} kg")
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


def figure_inputs(conn: sqlite3.Connection, choice: fit_data.RunChoice | None = None) -> dict[str, Any]:
    """Everything the bounds figure draws besides Table 1: per-slope floors at n1 = 6 for every
    vehicle present, and the V1 example runs at 0° and +6°, unloaded (when V1 is present)."""
    floors = []
    for label in ("V1", "V2", "V3"):
        try:
            floors.extend(slope_floors(conn, label, choice=choice))
        except fit_data.NoRunsError:
            continue
    examples = []
    for slope in (0.0, 6.0):
        try:
            examples.append(example_run(conn, "V1", slope, choice=choice))
        except fit_data.NoRunsError:
            continue
    return {"floors": floors, "examples": examples}
