"""Rebuild the paper's Table 1 (E of Eq. 4 against the polynomial degrees) from our database,
next to the paper's values, and the side-by-side comparison with the beyond-the-paper model.

* V1, V2: Eq. 3 in (v, slope, load) with degrees (n1, n2, n3), n2 = n3.
* V3: the paper's "r = 1" for the heavy vehicle is read as: (v, slope) fits made *separately*
  for the unloaded and the loaded semitrailer (its Fig. 8 a/b), degrees (n1, n2). The V3 cell is
  Eq. 4 over the union of both fits' samples, N = N_unloaded + N_loaded.
"""

from __future__ import annotations

import sqlite3
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from dynamics.fit import data as fit_data
from dynamics.fit import eq3 as fit
from dynamics.fit import eq4 as fit_eq4
from dynamics.fit import gear_spline as fit_models
from dynamics.limits import FileProvenance, limits_from_dict

#: (n1, n2) -> E in % for V1, V2, V3 (paper, Tab. 1)
PAPER_E_PCT: dict[tuple[int, int], dict[str, float]] = {
    (4, 1): {"V1": 7.55, "V2": 5.23, "V3": 4.81},
    (4, 2): {"V1": 7.35, "V2": 5.10, "V3": 4.77},
    (6, 1): {"V1": 3.38, "V2": 4.46, "V3": 2.60},
    (6, 2): {"V1": 3.21, "V2": 4.38, "V3": 2.58},
    (8, 1): {"V1": 2.79, "V2": 3.88, "V3": 1.14},
    (8, 2): {"V1": 2.60, "V2": 3.71, "V3": 1.11},
}
PAPER_N = {"V1": 3238, "V2": 2948, "V3": 637}
V3_LOAD_STATES = ("unloaded", "loaded")


def _cell(
    errors: list[fit.FitErrors],
    preds: list[np.ndarray],
    trues: list[np.ndarray],
    parts: dict[str, Any] | None = None,
) -> dict[str, Any]:
    pred, true = np.concatenate(preds), np.concatenate(trues)
    e_pct, n_zero = fit.approximation_error_pct(pred, true)
    cv = [e.cv_E_pct for e in errors]
    n_e = [e.N - e.n_near_zero for e in errors]
    cv_known = [c for c in cv if c is not None]
    cv_pooled = float(np.average(cv_known, weights=n_e)) if len(cv_known) == len(cv) and int(np.sum(n_e)) > 0 else None
    out: dict[str, Any] = {
        "E_pct": e_pct,
        "N": int(true.size),
        "n_near_zero": n_zero,
        "cv_E_pct": cv_pooled,
        "rmse_mps2": float(np.sqrt(np.mean((pred - true) ** 2))),
        "max_abs_mps2": float(np.max(np.abs(pred - true))),
    }
    if parts:
        out["parts"] = parts
    return out


#: one fit of a Table-1 cell: (V3 load state or None, its samples, its variables)
Part = tuple[str | None, fit_data.FitData, tuple[str, ...]]


def fit_parts(conn: sqlite3.Connection, label: str, choice: fit_data.RunChoice | None = None) -> list[Part]:
    """The fits making up one vehicle's cell: V1, V2 one 3-D fit; V3 the unloaded and the loaded
    (v, slope) fits, from the one set of runs ``choice`` admits (:func:`dynamics.fit.data.select`).
    Raises NoRunsError if the database holds no runs for ``label``, ConfigError if it mixes sets."""
    if label == "V3":
        return [
            (state, fit_data.select(conn, label, load_state=state, choice=choice), ("v_mps", "slope_deg"))
            for state in V3_LOAD_STATES
        ]
    return [(None, fit_data.select(conn, label, choice=choice), fit.KNOWN_VARIABLES)]


def fit_cell(
    conn: sqlite3.Connection, label: str, n1: int, n2: int, weighting: str = "relative", bounds: bool = True,
    choice: fit_data.RunChoice | None = None,
) -> dict[str, Any] | None:
    """One Table-1 cell for vehicle ``label`` (V1, V2: 3-D fit; V3: two 2-D fits), or None if the
    database holds no runs for it. ``weighting``: see :func:`dynamics.fit.eq3.fit_power`.

    With ``bounds`` the cell also holds ``E_min_pct``, the lowest E that any coefficients of these
    degrees give on these samples (the Eq. 4 optimum, :func:`dynamics.fit.eq4.solve_eq4`), and
    ``E_floor_pct``, the bound no speed degree n1 can beat whatever n2, n3
    (:func:`dynamics.fit.eq4.speed_degree_floor`)."""
    try:
        parts = fit_parts(conn, label, choice)
    except fit_data.NoRunsError:
        return None
    try:
        return cell_from_parts(parts, n1, n2, weighting, bounds)
    except ConfigError:
        return None


def cell_from_parts(
    parts: list[Part],
    n1: int,
    n2: int,
    weighting: str,
    bounds: bool,
    floor_optima: dict[tuple[str | None, int], list[fit_eq4.GroupOptimum]] | None = None,
) -> dict[str, Any]:
    """The cell of :func:`fit_cell` from already selected ``parts``; a bound that cannot be
    computed is None, the E stays. ``floor_optima`` caches the per-group optima of the floor by
    (load state, n1): they do not depend on n2, so the cells of one vehicle can share them."""
    cache: dict[tuple[str | None, int], list[fit_eq4.GroupOptimum]] = {} if floor_optima is None else floor_optima
    errs, preds, trues, mins, optima, states = [], [], [], [], [], {}
    bounds_ok = bounds
    for state, d, variables in parts:
        degrees = (n1, n2) if len(variables) == 2 else (n1, n2, n2)
        c = d.columns
        f = fit.fit_power(c, c["a_mps2"], degrees, variables, groups=c["run_id"], weighting=weighting)
        errs.append(f.errors)
        preds.append(f.predict(c))
        trues.append(c["a_mps2"])
        if state is not None:
            states[state] = {"E_pct": f.errors.E_pct, "N": f.errors.N}
        if not bounds_ok:
            continue
        try:
            best = f
            if weighting != "eq4":
                best = fit.fit_power(c, c["a_mps2"], degrees, variables, k_folds=0, weighting="eq4")
            if (state, n1) not in cache:
                cache[(state, n1)] = fit_eq4.per_group_optima(c, c["a_mps2"], n1, variables[1:])
        except ConfigError:
            bounds_ok = False
            continue
        mins.append(best.predict(c))
        optima.extend(cache[(state, n1)])
    cell = _cell(errs, preds, trues, states or None)
    if bounds:
        e_min = fit.approximation_error_pct(np.concatenate(mins), np.concatenate(trues))[0] if bounds_ok else None
        floor = fit_eq4.pooled_E_pct(optima) if bounds_ok else float("nan")
        cell["E_min_pct"] = e_min
        cell["E_floor_pct"] = floor if np.isfinite(floor) else None
    return cell


def build_table1(
    conn: sqlite3.Connection,
    labels: tuple[str, ...] = ("V1", "V2", "V3"),
    weighting: str = "relative",
    bounds: bool = True,
    choice: fit_data.RunChoice | None = None,
) -> dict[str, Any]:
    """``{"rows": [{"n1", "n2", "V1": {"E_pct", "N", ..., "paper_E_pct"}, ...}], "targets": {...},
    "weighting": ..., "runs": {"V1": "<which runs>", ...}}``; ``weighting`` of the solve, see
    :func:`dynamics.fit.eq3.fit_power`; ``bounds`` adds ``E_min_pct`` and ``E_floor_pct`` to every
    cell (see :func:`fit_cell`). Each vehicle's samples are read once, and its floors computed once
    per n1. A vehicle whose runs mix sets (model versions, vehicle parameters) that ``choice`` does
    not narrow to one is refused (ConfigError)."""
    if weighting not in fit.WEIGHTINGS:
        raise ConfigError("weighting", f"{weighting!r} is not one of {fit.WEIGHTINGS}")
    parts: dict[str, list[Part] | None] = {}
    for label in labels:
        try:
            parts[label] = fit_parts(conn, label, choice)
        except fit_data.NoRunsError:
            parts[label] = None
    caches: dict[str, dict[tuple[str | None, int], list[fit_eq4.GroupOptimum]]] = {label: {} for label in labels}
    rows = []
    for (n1, n2), paper in PAPER_E_PCT.items():
        row: dict[str, Any] = {"n1": n1, "n2": n2}
        for label in labels:
            cell = None
            label_parts = parts[label]
            if label_parts is not None:
                try:
                    cell = cell_from_parts(label_parts, n1, n2, weighting, bounds, caches[label])
                except ConfigError:
                    cell = None
            row[label] = None if cell is None else {**cell, "paper_E_pct": paper[label], "paper_N": PAPER_N[label]}
        rows.append(row)
    runs = {label: "; ".join(d.describe() for _, d, _ in p) for label, p in parts.items() if p is not None}
    return {"rows": rows, "targets": check_targets(rows, labels), "weighting": weighting, "runs": runs}


def check_targets(rows: list[dict[str, Any]], labels: tuple[str, ...]) -> dict[str, Any]:
    """The Table 1 checks of docs/fitting.md: E falls with n1; E <= 5 % at (6, 1); below the paper in every cell."""
    out: dict[str, Any] = {}
    for label in labels:
        cells = {(r["n1"], r["n2"]): r[label] for r in rows if r.get(label)}
        if not cells:
            continue
        falls = all(
            cells[(4, n2)]["E_pct"] >= cells[(6, n2)]["E_pct"] >= cells[(8, n2)]["E_pct"]
            for n2 in (1, 2)
            if all((n, n2) in cells for n in (4, 6, 8))
        )
        six = cells.get((6, 1))
        out[label] = {
            "E_falls_with_n1": falls,
            "E_le_5pct_at_6_1": bool(six and six["E_pct"] <= 5.0),
            "below_paper_cells": sum(1 for c in cells.values() if c["E_pct"] < c["paper_E_pct"]),
            "cells": len(cells),
        }
        if six and six.get("E_min_pct") is not None:
            # can *any* coefficients of degrees (6,1,1) reach 5 %? can any n2, n3 with n1 = 6?
            out[label]["E_min_at_6_1_pct"] = six["E_min_pct"]
            out[label]["E_floor_at_n1_6_pct"] = six["E_floor_pct"]
            out[label]["5pct_attainable_at_6_1"] = bool(six["E_min_pct"] <= 5.0)
    return out


def format_pct(value: float | None) -> str:
    """A percentage with two decimals, or a dash for a bound that could not be computed."""
    return "—" if value is None else f"{value:.2f}"


def format_table1(table: dict[str, Any], labels: tuple[str, ...] = ("V1", "V2", "V3")) -> str:
    """Markdown rendering: our E (paper E) per cell, and our N per column; with bounds, each cell
    also shows [the Eq. 4 minimum for its degrees, the floor for its n1]."""

    def n_of(label: str) -> str:
        for r in table["rows"]:
            if r.get(label):
                return str(r[label]["N"])
        return "—"

    head = (
        "| n1 | n2,n3 | "
        + " | ".join(f"{lab} ours (paper), N={n_of(lab)} (paper {PAPER_N[lab]})" for lab in labels)
        + " |"
    )
    lines = [head, "|---|---|" + "---|" * len(labels)]
    for r in table["rows"]:
        cells = []
        for lab in labels:
            c = r.get(lab)
            paper = PAPER_E_PCT[(r["n1"], r["n2"])][lab]
            if c is None:
                cells.append(f"— ({paper:.2f})")
                continue
            text = f"{c['E_pct']:.2f} ({paper:.2f})"
            if "E_min_pct" in c:
                text += f" [min {format_pct(c['E_min_pct'])}, floor {format_pct(c['E_floor_pct'])}]"
            cells.append(text)
        lines.append(f"| {r['n1']} | {r['n2']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def compare_models(
    conn: sqlite3.Connection,
    label: str,
    degrees: tuple[int, ...] = (6, 1, 1),
    load_state: str | None = None,
    v_step_mps: float = 1.0,
    weighting: str = "relative",
    choice: fit_data.RunChoice | None = None,
) -> list[dict[str, Any]]:
    """Eq. 3 at ``degrees`` against the gear_spline model on one vehicle: E, CV E, RMSE, max|err|,
    coefficient count, evaluations/s and the physical-sanity scores. Both models are evaluated
    through their coefficient files (dynamics.limits, with domain clamping), as the environments
    would use them."""
    d = fit_data.select(conn, label, load_state=load_state, choice=choice)
    cols = d.columns
    use_load = len(degrees) == 3
    variables = ("v_mps", "slope_deg", "load_kg")[: len(degrees)]
    pf = fit.fit_power(cols, cols["a_mps2"], degrees, variables, groups=cols["run_id"], weighting=weighting)
    provenance = FileProvenance(label, d.vehicle, d.model_version, d.source_sha256)
    lim = limits_from_dict(pf.to_limits_dict(provenance), check_plausible=False)  # scored by physical_sanity

    def power_predict(x: Any) -> np.ndarray:
        return lim.a_max(x["v_mps"], x.get("slope_deg", 0.0), x.get("load_kg", 0.0))

    gs = fit_models.fit_gear_spline(cols, cols["a_mps2"], use_load=use_load)
    gs_lim = limits_from_dict(gs.to_limits_dict(provenance), check_plausible=False)

    def spline_predict(x: Any) -> np.ndarray:
        return gs_lim.a_max(x["v_mps"], x.get("slope_deg", 0.0), x.get("load_kg", 0.0))

    domain = {s.name: s.domain for s in pf.scalings}
    rows = []
    for name, predict, errors, n_coef in (
        (f"Eq. 3 power {','.join(map(str, degrees))}", power_predict, pf.errors, pf.n_coefficients),
        ("gear_spline (beyond)", spline_predict, gs.errors, gs.n_coefficients),
    ):
        sanity = fit_models.physical_sanity(predict, cols, v_step_mps=v_step_mps, use_load=use_load)
        rate = fit_models.evaluation_rate(predict, domain, n=1_000_000)
        rows.append(
            {
                "vehicle": label + (f"-{load_state}" if load_state else ""),
                "N": errors.N,
                **fit_models.comparison_row(name, errors, n_coef, rate, sanity),
            }
        )
    return rows


def format_comparison(rows: list[dict[str, Any]]) -> str:
    """Markdown table of :func:`compare_models` rows."""

    def f(x: Any, spec: str) -> str:
        return "—" if x is None else format(x, spec)

    lines = [
        "| vehicle | model | N | E % | CV E % | RMSE m/s² | max|err| m/s² | coeffs | Mevals/s |"
        " beyond top | slope mono | load mono | friction |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['vehicle']} | {r['model']} | {r['N']} | {f(r['E_pct'], '.2f')} |"
            f" {f(r['cv_E_pct'], '.2f')} |"
            f" {f(r['rmse_mps2'], '.3f')} | {f(r['max_abs_mps2'], '.3f')} | {r['n_coefficients']} |"
            f" {r['evals_per_s'] / 1e6:.1f} | {f(r['sanity_beyond_top_speed'], '.1%')} |"
            f" {f(r['sanity_slope_monotone'], '.1%')} | {f(r['sanity_load_monotone'], '.1%')} |"
            f" {f(r['sanity_friction_bound'], '.1%')} |"
        )
    return "\n".join(lines)
