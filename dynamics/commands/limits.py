"""``maxaccel limits``: from a spec sheet to the one coefficient file the environments load.

``maxaccel limits --vehicle my_van.yaml --out my_van_limits.json [--grid FILE] [--db FILE]
[--workers N] [--backend local|ray]`` runs, for one vehicle (a spec sheet or a preset):

1. **the sweep** of the grid's ``sweep`` section into the database ``--db``
   (:func:`dynamics.sweep.runner.run_sweep`, as ``maxaccel sweep``);
2. **the envelope runs**: one speed-up from standstill per slope × load × surface of the grid's
   ``envelope`` section (as ``maxaccel envelope``); each finished run's envelope column is stored in
   the same database (table ``envelope_columns``, keyed by the vehicle's parameter hash, the grid
   point, the speed grid and the model version);
3. **the fits** on the sweep's dry-asphalt runs of this vehicle parameter set: Eq. 3 with
   ``maxaccel fit``'s defaults (degrees 6, 1, 1 in speed, slope and load, relative weighting, 5-fold
   cross-validated E) and the gear_spline model;
4. **one file**: the envelope's coefficient file (basis ``table``, the environments' default model,
   which :func:`dynamics.limits.load_limits` reads as any envelope file), carrying the Eq. 3 and
   gear_spline coefficient files of the same category in its ``models`` section
   (:func:`dynamics.limits.load_model_limits` picks a model), and the grid, database and spec sheet it
   was built from in ``limits``.

Every step resumes: a rerun (after an interrupt, or with a larger grid) simulates only the runs the
database does not hold for this vehicle parameter set and model version. The file is written
beside ``--out``, validated in full, and only then moved onto it.

The registered command (:mod:`agents.commands.limits`) then runs the end-to-end audit of the file
against the simulator (:func:`envs.audit.audit_vehicle_file`) and prints its figures; this module is
the simulation and fitting side, which needs no environment code.

Grid file (default ``dynamics/data/limits_grid_user_vehicle.yaml``; both sections required, no other keys)::

    envelope:                         # as configs/envelope/*.yaml, without vehicle and category
      slopes_deg: {start: -6, stop: 10, step: 1}
      loads_kg: {start: 0, stop: payload, num: 3}
      surfaces: [dry_asphalt, wet_asphalt, snow, ice]
      v_max_mps: auto                 # or a speed [m/s]; auto: top speed on the steepest downgrade + 2 m/s
    sweep:                            # as configs/sweeps/*.yaml, without name, category and vehicle
      integrator: compiled
      sampling: {v_step_mps: 1.0, v_launch_mps: 3.0, shift_settle_s: 0.2}
      blocks:
        - {name: fit, surface: [dry_asphalt], slope_deg: {start: -6, stop: 10, step: 2},
           load_kg: {start: 0, stop: payload, num: 3}}
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import math
import os
import re
import sqlite3
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.parallel import record_as_completed, record_as_completed_ray

HELP = "sweep, tabulate and fit a vehicle of your own into one coefficient file the environments load"

#: the default grid of a user's vehicle
DEFAULT_GRID = Path(__file__).resolve().parents[1] / "data" / "limits_grid_user_vehicle.yaml"  # package data
#: the keys of the grid file's two sections (the envelope's all required)
ENVELOPE_KEYS = ("slopes_deg", "loads_kg", "surfaces", "v_max_mps")
SWEEP_KEYS = ("integrator", "sampling", "blocks")
#: ``v_max_mps: auto`` is the top speed on the steepest downgrade (empty or full) plus this [m/s], so
#: the table's last column lies past top speed (<= 0)
AUTO_V_MAX_MARGIN_MPS = 2.0
#: the surface the Eq. 3 and gear_spline fits use (the paper drops the surface as a variable)
FIT_SURFACE = "dry_asphalt"
#: Eq. 3's degrees in (speed, slope, load): ``maxaccel fit``'s default, the paper's Table 1 choice
EQ3_DEGREES = (6, 1, 1)
#: folds of the cross-validated E (at most the number of runs)
FOLDS = 5
#: the packaged categories a user file may not be filed under (it would read as theirs)
_PACKAGED = ("V1", "V2", "V3", "V3-unloaded", "V3-loaded")

_ENVELOPE_TABLE = """
CREATE TABLE IF NOT EXISTS envelope_columns (
    vehicle       TEXT NOT NULL,
    key           TEXT NOT NULL,
    model_version TEXT NOT NULL,
    params_json   TEXT NOT NULL,
    a_json        TEXT NOT NULL,
    end_v_mps     REAL NOT NULL,
    wall_s        REAL NOT NULL,
    created_utc   TEXT NOT NULL,
    PRIMARY KEY (vehicle, key, model_version)
)
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vehicle", required=True, help="spec sheet (YAML) or vehicle preset")
    parser.add_argument("--out", required=True, help="coefficient file to write (replaced only once it is complete)")
    parser.add_argument("--grid", default=str(DEFAULT_GRID),
                        help="limits grid file: an envelope and a sweep section (default: the packaged "
                             "dynamics/data/limits_grid_user_vehicle.yaml)")
    parser.add_argument("--db", default=None,
                        help="SQLite database of the runs, created if missing; a rerun resumes from it "
                             "(default: --out with the suffix .db)")
    parser.add_argument("--category", default=None,
                        help="category the file is filed under (letters, digits, - and _, at most 32; default: "
                             "the vehicle's name in capitals)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes, 1…4 × the cores (default: all cores)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", default=None, help="Ray address: auto, HOST:PORT, or omit to start one")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")


# ---------------------------------------------------------------------------------------------
# The grid file
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LimitsGrid:
    """A parsed limits grid for one vehicle: the envelope grid (axes expanded), the sweep grid, and
    the file's name and the SHA-256 of its bytes."""

    envelope: Any  # dynamics.commands.envelope.EnvelopeGrid
    sweep: Any  # dynamics.sweep.runner.SweepGrid
    name: str
    sha256: str


def _section(data: dict[str, Any], key: str, allowed: Sequence[str], where: str) -> dict[str, Any]:
    """The mapping ``data[key]`` with no keys outside ``allowed``."""
    section = data.get(key)
    if not isinstance(section, dict):
        raise ConfigError(f"{where}: {key}", "missing, or not a mapping")
    for k in section:
        if k not in allowed:
            hint = (" (the command sets it: --vehicle, --category)" if k in ("name", "category", "vehicle")
                    else f"; known: {', '.join(allowed)}")
            raise ConfigError(f"{where}: {key}.{str(k)[:40]}", f"unknown key{hint}")
    return section


def auto_v_max_mps(vehicle: Any, slopes_deg: Sequence[float], loads_kg: Sequence[float]) -> float:
    """The table's highest speed for ``v_max_mps: auto`` [m/s]: the top speed on the steepest
    downgrade of the grid, empty and full, plus :data:`AUTO_V_MAX_MARGIN_MPS`, rounded up to 1 m/s
    and at most the coefficient files' speed bound."""
    from dynamics.limits import VARIABLE_RULES
    from dynamics.physics.powertrain import steady_top_speed_mps

    top = max(steady_top_speed_mps(vehicle, min(slopes_deg), load) for load in (min(loads_kg), max(loads_kg)))
    return float(min(math.ceil(top + AUTO_V_MAX_MARGIN_MPS), VARIABLE_RULES["v_mps"][2]))


def read_limits_grid(path: str, vehicle: Any, category: str) -> LimitsGrid:
    """Parse and validate the limits grid file ``path`` for ``vehicle`` (its payload bounds the loads;
    ``v_max_mps: auto`` its top speed) filed under ``category``. Raises ConfigError."""
    from dynamics.commands.envelope import expand_grid
    from dynamics.files import parse_yaml, read_text
    from dynamics.fit.envelope_table import V_STEP_MPS
    from dynamics.sweep.runner import expand_grid as expand_sweep
    from dynamics.sweep.runner import grid_from_mapping

    text = read_text(path, "--grid")
    where = Path(path).name
    data = parse_yaml(text, f"--grid ({where})")
    if not isinstance(data, dict):
        raise ConfigError(f"--grid ({where})", "must be a mapping with the sections envelope and sweep")
    for key in data:
        if key not in ("envelope", "sweep"):
            raise ConfigError(f"{where}: {str(key)[:40]}", "unknown key; known: envelope, sweep")
    env = dict(_section(data, "envelope", ENVELOPE_KEYS, where))
    for key in ENVELOPE_KEYS:
        if key not in env:
            raise ConfigError(f"{where}: envelope.{key}", "missing")
    sha256 = hashlib.sha256(text.encode("utf-8")).hexdigest()
    if env["v_max_mps"] == "auto":  # the axes first (any valid speed), then the speed from them
        axes = expand_grid({**env, "v_max_mps": V_STEP_MPS, "category": category}, f"{where}: envelope", sha256,
                           vehicle)
        env["v_max_mps"] = auto_v_max_mps(vehicle, axes.slopes_deg, axes.loads_kg)
    envelope = expand_grid({**env, "category": category}, f"{where}: envelope", sha256, vehicle)
    sweep_data = {**_section(data, "sweep", SWEEP_KEYS, where), "name": Path(path).stem, "category": category,
                  "vehicle": vehicle.name}
    sweep = grid_from_mapping(sweep_data, f"{where}: sweep", Path(path).stem, str(path))
    dry = [s for s in expand_sweep(sweep, float(vehicle.payload_max_kg)) if s.surface == FIT_SURFACE]
    for axis, values in (("slopes", {s.slope_deg for s in dry}), ("loads", {s.load_kg for s in dry})):
        if len(values) < 2:
            raise ConfigError(f"{where}: sweep", f"the Eq. 3 fit needs runs at two or more {axis} on {FIT_SURFACE}, "
                                                 f"the blocks give {sorted(values)}")
    return LimitsGrid(envelope, sweep, where, sha256)


def category_for(given: str | None, vehicle_name: str) -> str:
    """The category of the file: ``--category``, else the vehicle's name in capitals with every other
    character than letters, digits, - and _ as _ (at most 32). A packaged category is refused."""
    name = given if given is not None else re.sub(r"[^A-Za-z0-9_-]", "_", vehicle_name).upper()[:32]
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,32}", name):
        raise ConfigError("--category", f"must be 1-32 letters, digits, - and _, got {name[:40]!r}")
    if name.upper() in (p.upper() for p in _PACKAGED):
        raise ConfigError("--category", f"{name!r} is a packaged category ({', '.join(_PACKAGED)}); choose another "
                                        "name for your vehicle")
    return name


# ---------------------------------------------------------------------------------------------
# The envelope runs, resumable through the database
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class EnvelopeJob:
    """One envelope run: the vehicle (preset or file), slope [deg], load [kg], surface, and the
    speed grid's end and step [m/s]; ``key`` identifies it in the database."""

    vehicle_ref: str
    slope_deg: float
    load_kg: float
    surface: str
    v_max_mps: float
    v_step_mps: float
    key: str


def envelope_column(job: EnvelopeJob) -> tuple[str, list[float], float, float]:
    """Worker: the envelope column of one run (:func:`dynamics.fit.envelope_table.build_table` of
    a one-point grid) as (key, a [m/s²] on the speed grid, end speed [m/s], wall time [s])."""
    from dynamics.fit.envelope_table import build_table

    start = time.perf_counter()
    table = build_table(job.vehicle_ref, [job.slope_deg], [job.load_kg], [job.surface], v_max_mps=job.v_max_mps,
                        v_step_mps=job.v_step_mps)
    assert table.end_v_mps is not None
    return (job.key, table.a_mps2[:, 0, 0, 0].tolist(), float(table.end_v_mps[0, 0, 0]),
            time.perf_counter() - start)


def envelope_jobs(vehicle_ref: str, vehicle_sha256: str, grid: Any) -> list[EnvelopeJob]:
    """The runs of the envelope grid, keyed by everything that determines their column."""
    from dynamics.fit.envelope_table import SHIFT_GUARD_MPS, V_STEP_MPS
    from dynamics.sim.envelope import T_MAX_S
    from dynamics.sweep import database

    jobs = []
    for slope, load, surface in itertools.product(grid.slopes_deg, grid.loads_kg, grid.surfaces):
        params = {"slope_deg": slope, "load_kg": load, "surface": surface, "vehicle_sha256": vehicle_sha256,
                  "v_max_mps": grid.v_max_mps, "v_step_mps": V_STEP_MPS, "shift_guard_mps": SHIFT_GUARD_MPS,
                  "t_max_s": T_MAX_S}
        jobs.append(EnvelopeJob(vehicle_ref, slope, load, surface, grid.v_max_mps, V_STEP_MPS,
                                database.params_sha256(params)))
    return jobs


def _stored_columns(conn: sqlite3.Connection, db: str, vehicle: str, model_version: str, n_speeds: int
                    ) -> dict[str, tuple[list[float], float]]:
    """The envelope columns the database holds for ``vehicle`` and ``model_version``, each checked
    (``n_speeds`` finite accelerations, a finite end speed); a damaged row is refused, not reused."""
    conn.execute(_ENVELOPE_TABLE)
    rows = conn.execute("SELECT key, a_json, end_v_mps FROM envelope_columns WHERE vehicle = ? AND model_version = ?",
                        (vehicle, model_version))
    out = {}
    for key, a_json, end_v in rows:
        try:
            column = json.loads(a_json)
            ok = (isinstance(column, list) and len(column) == n_speeds
                  and bool(np.all(np.isfinite(np.asarray(column, float)))) and math.isfinite(float(end_v)))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ConfigError("db", f"{db!r} is a damaged maxaccel database (envelope_columns row {str(key)[:12]} is "
                                    "not a column of this grid's speeds); nothing was changed")
        out[str(key)] = (column, float(end_v))
    return out


Record = Callable[[tuple[str, list[float], float, float]], None]


def _run_local(jobs: Sequence[EnvelopeJob], workers: int, record: Record) -> None:
    record_as_completed(envelope_column, jobs, workers, record)


def _run_ray(jobs: Sequence[EnvelopeJob], address: str | None, record: Record) -> None:
    from dynamics.sweep.runner import _start_ray

    ray = _start_ray(address, {})
    try:
        remote = ray.module.remote(envelope_column)
        record_as_completed_ray(ray.module, remote.remote, jobs, record)
    finally:
        if ray.started_here:
            ray.module.shutdown()


@dataclass(frozen=True)
class EnvelopeReport:
    """The tabulated envelope, and how many of its runs were simulated now / found in the database."""

    table: Any  # dynamics.fit.envelope_table.EnvelopeTable
    n_runs: int
    n_existing: int
    wall_s: float


def build_envelope(db: str, vehicle_ref: str, vehicle: Any, grid: Any, *, workers: int, backend: str,
                   address: str | None, progress: bool) -> EnvelopeReport:
    """Simulate the envelope runs the database does not hold yet, store each as it finishes, and
    tabulate all of them (surfaces ordered by μ, as :func:`dynamics.fit.envelope_table.build_table`)."""
    from tqdm import tqdm

    import dynamics
    from dynamics.fit.envelope_table import EnvelopeTable
    from dynamics.sweep import database
    from dynamics.sweep.runner import vehicle_parameters_sha256
    from dynamics.vehicle.surfaces import get_surface

    start = time.perf_counter()
    model_version = dynamics.model_version(vehicle)
    jobs = envelope_jobs(vehicle_ref, vehicle_parameters_sha256(vehicle), grid)
    v_grid = np.arange(0.0, grid.v_max_mps + jobs[0].v_step_mps / 2, jobs[0].v_step_mps)
    with database.opened(db, create=True) as conn:
        stored = _stored_columns(conn, db, vehicle.name, model_version, v_grid.size)
        pending = [j for j in jobs if j.key not in stored]
        bar = tqdm(total=len(jobs), initial=len(jobs) - len(pending), disable=not progress, unit="run",
                   desc=f"envelope {vehicle.name}", dynamic_ncols=True)
        by_key = {j.key: j for j in jobs}

        def record(result: tuple[str, list[float], float, float]) -> None:
            key, column, end_v, wall_s = result
            job = by_key[key]
            params = {"slope_deg": job.slope_deg, "load_kg": job.load_kg, "surface": job.surface,
                      "v_max_mps": job.v_max_mps, "v_step_mps": job.v_step_mps}
            conn.execute("INSERT OR IGNORE INTO envelope_columns VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                         (vehicle.name, key, model_version, database.canonical_json(params), json.dumps(column),
                          end_v, wall_s, datetime.now(UTC).isoformat(timespec="seconds")))
            stored[key] = (column, end_v)
            bar.update(1)

        if backend == "ray":
            _run_ray(pending, address, record)
        else:
            _run_local(pending, workers, record)
        bar.close()
    mus = [float(get_surface(s).d) for s in grid.surfaces]
    order = np.argsort(mus)
    surfaces = [grid.surfaces[i] for i in order]
    cells = list(itertools.product(range(len(grid.slopes_deg)), range(len(grid.loads_kg)), range(len(surfaces))))
    a: NDArray[np.float64] = np.empty((v_grid.size, len(grid.slopes_deg), len(grid.loads_kg), len(surfaces)))
    end: NDArray[np.float64] = np.empty(a.shape[1:])
    index = {(j.slope_deg, j.load_kg, j.surface): j.key for j in jobs}
    for i, k, m in cells:
        column, end_v = stored[index[(grid.slopes_deg[i], grid.loads_kg[k], surfaces[m])]]
        a[:, i, k, m], end[i, k, m] = column, end_v
    table = EnvelopeTable(v_grid, np.asarray(grid.slopes_deg, float), np.asarray(grid.loads_kg, float),
                          np.asarray(sorted(mus), float), a, float(vehicle.mass_without_load_kg), tuple(surfaces), end)
    return EnvelopeReport(table, len(jobs), len(jobs) - len(pending), time.perf_counter() - start)


# ---------------------------------------------------------------------------------------------
# The fits
# ---------------------------------------------------------------------------------------------


def fit_models(db: str, vehicle: Any, category: str, created_utc: str) -> tuple[dict[str, dict[str, Any]], Any]:
    """The Eq. 3 and gear_spline coefficient files of ``vehicle``'s dry runs in ``db`` (this parameter
    set and model version only), filed under ``category``; and the fit data used."""
    import dynamics
    from dynamics.fit import data as fit_data
    from dynamics.fit.eq3 import fit_power
    from dynamics.fit.gear_spline import fit_gear_spline
    from dynamics.limits import FileProvenance
    from dynamics.sweep import database
    from dynamics.sweep.runner import vehicle_parameters_sha256

    choice = fit_data.RunChoice((dynamics.model_version(vehicle),), (vehicle_parameters_sha256(vehicle),))
    with database.opened(db) as conn:
        data = fit_data.select(conn, vehicle.name, surface=FIT_SURFACE, choice=choice)
    cols = data.columns
    for axis, unit in (("slope_deg", "slopes"), ("load_kg", "loads")):
        if np.unique(cols[axis]).size < 2:
            raise ConfigError("--grid", f"sweep: the Eq. 3 fit needs at least two {unit} on {FIT_SURFACE}, the runs "
                                        f"have {np.unique(cols[axis]).tolist()}")
    folds = FOLDS if data.n_runs >= FOLDS else 0
    provenance = FileProvenance(
        category=category, vehicle=data.vehicle, model_version=data.model_version, source_db_sha256=data.source_sha256,
        code_version=database.code_version(), created_utc=created_utc,
        extra={"fit": {"surface": FIT_SURFACE, "load": None, "db": Path(db).name, "runs": data.n_runs,
                       "vehicle_sha256": data.vehicle_sha256}},
    )
    eq3 = fit_power(cols, cols["a_mps2"], EQ3_DEGREES, ("v_mps", "slope_deg", "load_kg"), groups=cols["run_id"],
                    k_folds=folds, weighting="relative")
    spline = fit_gear_spline(cols, cols["a_mps2"], use_load=True, groups=cols["run_id"], k_folds=folds)
    return {"eq3": eq3.to_limits_dict(provenance), "gear_spline": spline.to_limits_dict(provenance)}, data


# ---------------------------------------------------------------------------------------------
# The file
# ---------------------------------------------------------------------------------------------


def write_limits_file(doc: dict[str, Any], out: Path) -> int:
    """Write ``doc`` compactly to a temporary file beside ``out``; every model it carries must load
    (:func:`dynamics.limits.load_model_limits`) before it replaces ``out``. Returns its size [bytes]."""
    from dynamics.files import replace_atomically
    from dynamics.limits import MODELS, load_model_limits

    def write(tmp: Path) -> None:
        with tmp.open("w", encoding="utf-8") as fh:
            fh.write(json.dumps(doc, separators=(",", ":")) + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def check(tmp: Path) -> None:
        try:
            for model in MODELS:
                load_model_limits(tmp, model)
        except ConfigError as err:
            raise ConfigError("--out", f"the built file does not load, {str(out)!r} left as it was: "
                                       f"{' '.join(str(err).split())}") from None

    return replace_atomically(out, write, check)


@dataclass(frozen=True)
class Built:
    """What :func:`build` made: the file's document and path, the vehicle (its reference and its
    parameters), the category, and one summary line per step."""

    doc: dict[str, Any]
    out: Path
    vehicle_ref: str
    vehicle: Any
    category: str
    lines: tuple[str, ...]


def default_db(out: str) -> str:
    """The database beside ``out``: the same name with the suffix ``.db``."""
    return str(Path(out).with_suffix(".db"))


def build(args: argparse.Namespace) -> Built:
    """Steps 1-4 of the module doc for the parsed command line ``args``."""
    import dynamics
    from dynamics.files import check_output_path
    from dynamics.sweep import database
    from dynamics.sweep.runner import MAX_WORKERS, check_knobs, run_sweep, vehicle_parameters_sha256
    from dynamics.vehicle.loader import resolve_vehicle_path

    check_knobs(args.workers, None)
    if args.address is not None and args.backend != "ray":
        raise ConfigError("--address", "applies to --backend ray only")
    out = check_output_path(args.out, "--out")
    db = args.db or default_db(args.out)
    if Path(db).resolve() == out.resolve():
        raise ConfigError("--db", "must not be the --out file")
    check_output_path(db, "--db")
    vehicle_ref = str(resolve_vehicle_path(args.vehicle))
    vehicle = dynamics.load_vehicle(vehicle_ref)
    category = category_for(args.category, vehicle.name)
    grid = read_limits_grid(args.grid, vehicle, category)
    workers = min(args.workers or os.cpu_count() or 1, MAX_WORKERS)
    progress = not args.no_progress
    sweep = run_sweep(grid.sweep, db, vehicle_ref=vehicle_ref, workers=workers, backend=args.backend,
                      address=args.address, progress=progress)
    if sweep.n_failed:
        raise ConfigError("sweep", f"{sweep.n_failed} of {sweep.n_total} runs failed, the first: {sweep.failures[0]}")
    env = build_envelope(db, vehicle_ref, vehicle, grid.envelope, workers=workers, backend=args.backend,
                         address=args.address, progress=progress)
    created = datetime.now(UTC).isoformat(timespec="seconds")
    models, fit_data = fit_models(db, vehicle, category, created)
    doc = _document(env, models, grid, vehicle, vehicle_ref, category, db, created, database.code_version(),
                    vehicle_parameters_sha256(vehicle))
    size = write_limits_file(doc, out)
    e3, gs = models["eq3"]["errors"], models["gear_spline"]["errors"]
    shape = "×".join(str(n) for n in env.table.a_mps2.shape)
    lines = (
        f"{category}: sweep {sweep.n_total} runs ({sweep.n_existing} already in {db}), "
        f"{sweep.n_samples_written} samples written, {sweep.wall_s:.1f} s",
        f"{category}: envelope {env.n_runs} runs ({env.n_existing} already in {db}), table v × slope × load × μ = "
        f"{shape}, {env.wall_s:.1f} s",
        f"{category}: eq3 degrees {list(EQ3_DEGREES)} E={e3['E_pct']:.2f} % (N={e3['N']}), gear_spline "
        f"E={gs['E_pct']:.2f} %, on {fit_data.n_runs} dry runs",
        f"{category}: envelope + eq3 + gear_spline, {size / 1e6:.2f} MB -> {out}",
    )
    return Built(doc, out, vehicle_ref, vehicle, category, lines)


def _document(env: EnvelopeReport, models: dict[str, dict[str, Any]], grid: LimitsGrid, vehicle: Any,
              vehicle_ref: str, category: str, db: str, created: str, code_version: str,
              vehicle_sha256: str) -> dict[str, Any]:
    """The envelope's coefficient file, with the other models and the build's provenance."""
    import dynamics
    from dynamics.limits import MODELS_SECTION, FileProvenance
    from dynamics.sim.envelope import T_MAX_S

    table = env.table
    return table.to_limits_dict(FileProvenance(
        category=category, vehicle=vehicle.name, model_version=dynamics.model_version(vehicle),
        source_db_sha256=grid.sha256, code_version=code_version, created_utc=created,
        extra={
            "envelope": {"grid": grid.name, "runs": env.n_runs, "vehicle_sha256": vehicle_sha256,
                         "v_step_mps": float(table.v_mps[1] - table.v_mps[0]), "t_max_s": T_MAX_S},
            "limits": {"grid": grid.name, "grid_sha256": grid.sha256, "db": Path(db).name,
                       "spec_sheet": Path(vehicle_ref).name, "vehicle_sha256": vehicle_sha256},
            MODELS_SECTION: models,
        },
    ))


def run(args: argparse.Namespace) -> int:
    """The simulation and fitting side alone (the registered command adds the audit)."""
    built = build(args)
    for line in built.lines:
        print(line)
    return 0
