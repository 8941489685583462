"""``maxaccel plot``: PNGs equivalent to the paper's Figs. 2-8.

* Fig. 2: traction characteristic of V1 per gear and its envelope (the maximal driving force);
* Figs. 3-5: a(v) of V1 and V2 during the full-throttle speed-up, for different road surfaces,
  slopes and additional loads: database samples with ``--db``, else simulated here;
* Figs. 6-7: the fitted a(v, α) and a(v, m_d) of V1 and V2 (packaged coefficient files);
* Fig. 8: the fitted a(v, α) of V3, unloaded and loaded semitrailer.

One PNG per figure in ``--out-dir`` (names in :data:`FILENAMES`).
"""

from __future__ import annotations

import argparse
import sqlite3
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from dynamics.limits import MODELS as limits_models

HELP = "draw the paper's Figs. 2-8 (traction, a(v) per surface/slope/load, fitted surfaces) as PNGs"

FIGURES = ("2", "3", "4", "5", "6", "7", "8")
#: figure number -> PNG name (the Eq. 3 files; ``--model gear_spline`` appends ``_gear_spline``)
FILENAMES = {
    "2": "fig2_traction_v1.png",
    "3": "fig3_av_surfaces_v1_v2.png",
    "4": "fig4_av_slopes_v1_v2.png",
    "5": "fig5_av_loads_v1_v2.png",
    "6": "fig6_fit_v_slope_v1_v2.png",
    "7": "fig7_fit_v_load_v1_v2.png",
    "8": "fig8_fit_v_slope_v3.png",
}
#: (category, preset, paper name) of the passenger cars of Figs. 3-7
CARS = (("V1", "v1_pc_si", "PC-SI"), ("V2", "v2_pc_ci", "PC-CI"))
SURFACES = ("dry_asphalt", "wet_asphalt", "snow", "ice")
#: road slopes of Fig. 4 [°], positive uphill
SLOPES_DEG = (-6.0, -3.0, 0.0, 3.0, 6.0, 10.0)
#: additional loads of Fig. 5 as fractions of the vehicle's payload (the sweep grid's 5 loads)
LOAD_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)
#: the fitted models whose surfaces Figs. 6-8 draw, with the file-name suffix of their packaged files
#: (dynamics.limits.MODELS; the envelope is a table, not a fitted surface)
MODELS = {model: limits_models[model][1] for model in ("eq3", "gear_spline")}


@dataclass(frozen=True)
class Condition:
    """One speed-up of an a(v) figure: surface, slope [°], additional load [kg] and legend label."""

    surface: str
    slope_deg: float
    load_kg: float
    label: str


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--figure", default="all", metavar="N[,N...]",
                        help="all, or comma-separated figure numbers out of 2-8 (default: all)")
    parser.add_argument("--db", type=Path, default=None, metavar="FILE",
                        help="take the a(v) curves of Figs. 3-5 (and the sample overlay of Figs. 6-8) from this "
                             "sweep database; without it Figs. 3-5 are simulated here")
    parser.add_argument("--out-dir", type=Path, default=Path("docs/figures"), help="directory for the PNGs")
    parser.add_argument("--model", default="eq3", choices=sorted(MODELS),
                        help="coefficient files of Figs. 6-8: eq3 (packaged Eq. 3 fits) or gear_spline")
    parser.add_argument("--style", default="contour", choices=("contour", "surface"),
                        help="Figs. 6-8: filled contour (default) or 3-D surface as in the paper")
    parser.add_argument("--dpi", type=int, default=110, help="PNG resolution [dots per inch] (default 110)")
    from dynamics.sim.integrate import INTEGRATORS

    parser.add_argument("--integrator", default="compiled", choices=INTEGRATORS,
                        help="integrator of the direct simulations")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar while simulating")


def parse_figures(text: str) -> list[str]:
    """``"all"`` or ``"3,5"`` -> figure numbers, in paper order; ConfigError for anything else."""
    items = [t.strip() for t in str(text).split(",") if t.strip()]
    if not items:
        raise ConfigError("--figure", "is empty; use all or numbers out of 2-8")
    if items == ["all"]:
        return list(FIGURES)
    bad = [t for t in items if t not in FIGURES]
    if bad:
        raise ConfigError("--figure", f"unknown figure {bad[0]!r}; use all or numbers out of {', '.join(FIGURES)}")
    return [f for f in FIGURES if f in items]


def conditions(figure: str, payload_kg: float) -> list[Condition]:
    """The speed-ups drawn in a(v) figure 3, 4 or 5 for a car with payload ``payload_kg`` [kg]."""
    if figure == "3":
        return [Condition(s, 0.0, 0.0, s.replace("_", " ")) for s in SURFACES]
    if figure == "4":
        return [Condition("dry_asphalt", a, 0.0, f"α = {a:+g}°") for a in SLOPES_DEG]
    if figure == "5":
        return [Condition("dry_asphalt", 0.0, f * payload_kg, f"m_d = {f * payload_kg:g} kg") for f in LOAD_FRACTIONS]
    raise ValueError(f"figure {figure} is not an a(v) figure")


_AV_TITLES = {
    "3": ("different road surfaces", "α = 0°, m_d = 0 kg"),
    "4": ("the road slope α", "dry asphalt, m_d = 0 kg"),
    "5": ("the additional load m_d", "dry asphalt, α = 0°"),
}


def run(args: argparse.Namespace) -> int:
    from dynamics.files import check_output_path

    figures = parse_figures(args.figure)
    if args.dpi < 30 or args.dpi > 600:
        raise ConfigError("--dpi", f"must be within 30..600, got {args.dpi}")
    for fig_no in figures:  # the folder is made on writing; every file in it must be writable
        check_output_path(args.out_dir / FILENAMES[fig_no], "--out-dir")

    def draw(conn: sqlite3.Connection | None) -> list[Path]:
        return make_figures(figures, args.out_dir, conn=conn, db_name=str(args.db), model=args.model,
                            style=args.style, dpi=args.dpi, integrator=args.integrator, progress=not args.no_progress)

    if args.db is None:
        written = draw(None)
    else:
        from dynamics.sweep.database import opened

        with opened(args.db) as conn:
            written = draw(conn)
    for path in written:
        print(path)
    return 0


def make_figures(figures: Sequence[str], out_dir: Path, *, conn: sqlite3.Connection | None = None,
                 db_name: str = "", model: str = "eq3", style: str = "contour", dpi: int = 110,
                 integrator: str = "compiled", progress: bool = True) -> list[Path]:
    """Draw ``figures`` (numbers "2".."8") into ``out_dir``; returns the PNG paths in order.
    a(v) figures read ``conn`` (a sweep database) if given, else simulate (with a tqdm bar)."""
    from dynamics.plots import paper as plots
    from dynamics.vehicle.loader import load_vehicle

    suffix = MODELS[model]
    cars = {cat: load_vehicle(preset) for cat, preset, _ in CARS}
    av_figures = [f for f in figures if f in _AV_TITLES]
    curves: dict[tuple[str, str], list[plots.AccelerationCurve]] = {}
    if av_figures:
        if conn is not None:
            for fig in av_figures:
                for cat, _, _ in CARS:
                    curves[fig, cat] = [_db_curve(conn, db_name, cat, c)
                                        for c in conditions(fig, cars[cat].payload_max_kg)]
        else:
            curves = _simulated_curves(av_figures, cars, integrator, progress)
    source = f"database {Path(db_name).name}" if conn is not None else "simulated"
    written = []
    for fig_no in figures:
        out = out_dir / FILENAMES[fig_no]
        if fig_no == "2":
            figure = plots.figure_traction(
                cars["V1"], "Fig. 2 — V1 (passenger car, SI engine, PC-SI): traction characteristic, "
                "dry road, m_d = 0 kg")
        elif fig_no in _AV_TITLES:
            what, held = _AV_TITLES[fig_no]
            panels = [(f"{letter}) {cat} ({paper}), {held}", curves[fig_no, cat])
                      for letter, (cat, _, paper) in zip("ab", CARS, strict=True)]
            figure = plots.figure_acceleration_panels(
                panels, f"Fig. {fig_no} — maximal acceleration during the full-throttle speed-up vs {what} "
                f"({source})")
        else:
            figure = plots.figure_limit_surfaces(_surface_panels(fig_no, model, conn), _surface_title(fig_no, model),
                                                 style=style)
        if suffix and fig_no in ("6", "7", "8"):
            out = out.with_name(out.stem + suffix + out.suffix)
        written.append(plots.save_figure(figure, out, dpi=dpi))
    return written


def _simulated_curves(figures: Sequence[str], cars: dict[str, Any], integrator: str,
                      progress: bool) -> dict[tuple[str, str], list[Any]]:
    from tqdm import tqdm

    from dynamics.plots import paper as plots
    from dynamics.sim.manoeuvre import simulate_speed_up

    jobs = [(fig, cat, c) for fig in figures for cat, _, _ in CARS for c in conditions(fig, cars[cat].payload_max_kg)]
    out: dict[tuple[str, str], list[Any]] = {}
    done: dict[tuple[str, str, float, float], Any] = {}
    with tqdm(total=len(jobs), disable=not progress, desc="simulating", unit="run", dynamic_ncols=True,
              file=sys.stderr) as bar:
        for fig, cat, c in jobs:
            key = (cat, c.surface, c.slope_deg, c.load_kg)
            if key not in done:  # e.g. dry, 0°, 0 kg appears in all three figures
                done[key] = simulate_speed_up(cars[cat], slope_deg=c.slope_deg, load_kg=c.load_kg,
                                              surface=c.surface, integrator=integrator)
            out.setdefault((fig, cat), []).append(plots.curve_from_speed_up(done[key], c.label))
            bar.update()
    return out


def _latest_run(conn: sqlite3.Connection, category: str, surface: str, slope_deg: float,
                load_kg: float) -> int | None:
    row = conn.execute(
        "SELECT run_id FROM runs WHERE category=? AND surface=? AND abs(slope_deg-?)<1e-6 AND abs(load_kg-?)<1e-6"
        " ORDER BY run_id DESC LIMIT 1", (category, surface, slope_deg, load_kg)).fetchone()
    return None if row is None else int(row[0])


def _db_curve(conn: sqlite3.Connection, db_name: str, category: str, c: Condition) -> Any:
    """The samples of the newest run of ``category`` at condition ``c``; ConfigError if none."""
    from dynamics.plots import paper as plots

    run_id = _latest_run(conn, category, c.surface, c.slope_deg, c.load_kg)
    if run_id is None:
        raise ConfigError("--db", f"{db_name} has no {category} run on {c.surface} at {c.slope_deg:g}° and "
                                  f"{c.load_kg:g} kg; run `maxaccel sweep --vehicle {category.lower()} --db "
                                  f"{db_name}` or plot without --db")
    rows = conn.execute("SELECT v_mps, a_mps2, gear FROM samples WHERE run_id=? ORDER BY k", (run_id,)).fetchall()
    v, a, g = (np.asarray(col) for col in zip(*rows, strict=True)) if rows else (np.empty(0),) * 3
    return plots.curve_from_samples(v, a, g, c.label)


def _db_samples(conn: sqlite3.Connection | None, category: str, surface: str, *, slope_deg: float | None = None,
                load_kg: float | None = None, axis: str) -> tuple[Any, Any, Any] | None:
    """(v [m/s], slope [°] or load [kg], a [m/s²]) of all samples with the held variable fixed."""
    if conn is None:
        return None
    sql = ("SELECT s.v_mps, r.slope_deg, r.load_kg, s.a_mps2 FROM samples s JOIN runs r USING (run_id)"
           " WHERE r.category=? AND r.surface=?")
    params: list[Any] = [category, surface]
    if slope_deg is not None:
        sql += " AND abs(r.slope_deg-?)<1e-6"
        params.append(slope_deg)
    if load_kg is not None:
        sql += " AND abs(r.load_kg-?)<1e-6"
        params.append(load_kg)
    rows = conn.execute(sql, params).fetchall()
    if not rows:
        return None
    v, slope, load, a = (np.asarray(col, dtype=np.float64) for col in zip(*rows, strict=True))
    return v, (slope if axis == "slope_deg" else load), a


def _surface_panels(fig_no: str, model: str, conn: sqlite3.Connection | None) -> list[Any]:
    from dynamics.limits import load_limits, packaged_name
    from dynamics.plots.paper import SurfacePanel

    def limits(category: str) -> Any:
        return load_limits(packaged_name(category, model))

    if fig_no == "8":
        panels = []
        for letter, cat, state in (("a", "V3-unloaded", "unloaded"), ("b", "V3-loaded", "loaded")):
            lim = limits(cat)
            load = 0.0 if state == "unloaded" else _v3_payload_kg()
            panels.append(SurfacePanel(f"{letter}) V3 (tractor-semitrailer), {state} semitrailer", lim, "slope_deg",
                                       load_kg=load, samples=_db_samples(conn, "V3", "dry_asphalt", load_kg=load,
                                                                         axis="slope_deg")))
        return panels
    axis = "slope_deg" if fig_no == "6" else "load_kg"
    out = []
    for letter, (cat, _, paper) in zip("ab", CARS, strict=True):
        held = {"load_kg": 0.0} if axis == "slope_deg" else {"slope_deg": 0.0}
        out.append(SurfacePanel(f"{letter}) {cat} ({paper})", limits(cat), axis, **held,
                                samples=_db_samples(conn, cat, "dry_asphalt", axis=axis, **held)))
    return out


def _v3_payload_kg() -> float:
    from dynamics.vehicle.loader import load_vehicle

    return float(load_vehicle("v3_tractor_semitrailer").payload_max_kg)


def _surface_title(fig_no: str, model: str) -> str:
    what = {"6": "a(v, α) of the passenger cars", "7": "a(v, m_d) of the passenger cars",
            "8": "a(v, α) of the heavy-duty vehicle V3"}[fig_no]
    fit = "Eq. 3 fit" if model == "eq3" else "gear_spline fit"
    return f"Fig. {fig_no} — fitted maximal acceleration {what}, dry road ({fit}, packaged coefficient files)"
