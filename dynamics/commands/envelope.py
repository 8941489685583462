"""``maxaccel envelope``: simulate an envelope grid and write the tabulated envelope coefficient file.

Envelope grid file format (``configs/envelope/*.yaml``; every key required, no others)::

    vehicle: v1_pc_si                           # preset or path passed to dynamics.load_vehicle
    category: V1                                # category written to the coefficient file
    slopes_deg: {start: -6, stop: 10, step: 0.5}   # or a list [deg], positive uphill
    loads_kg: {start: 0, stop: payload, num: 5}    # or a list [kg]; "payload" = vehicle.payload_max_kg
    surfaces: [dry_asphalt, wet_asphalt, snow, ice] # presets of dynamics.vehicle.surfaces
    v_max_mps: 58                               # highest speed of the table [m/s]

An axis is written as in the sweep grids (:mod:`dynamics.sweep.runner`: a list, or a range
``{start, stop, step}`` / ``{start, stop, num}`` with stop included); its values must increase
strictly. One speed-up per (slope, load, surface) is simulated from standstill and tabulated by
:func:`dynamics.fit.envelope_table.build_table`.

The file's provenance: ``source_db_sha256`` is the SHA-256 of the grid file's bytes (no database
is involved: the grid, the vehicle and the model version determine the table), and
``envelope.vehicle_sha256`` the hash of the fully resolved vehicle parameters. The file is
written compactly to a temporary file beside ``--out``, loaded back with
:func:`dynamics.limits.load_limits`, and only then moved onto ``--out`` (``os.replace``), so an
interrupted or failed build leaves an existing file as it was.
"""

from __future__ import annotations

import argparse
import difflib
import hashlib
import json
import os
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from dynamics.errors import ConfigError

HELP = "simulate a slope × load × surface grid from standstill and write the tabulated envelope limits file"

#: the keys of an envelope grid file, all required
GRID_KEYS = ("vehicle", "category", "slopes_deg", "loads_kg", "surfaces", "v_max_mps")
#: category labels the loader also takes as vehicle names (dynamics.vehicle.loader.resolve_vehicle_path)
_CATEGORY_LABEL = re.compile(r"[Vv][0-9]+")
#: a category name a coefficient file accepts (dynamics.limits: letters, digits, - and _, <= 32)
_CATEGORY_NAME = re.compile(r"[A-Za-z0-9_-]{1,32}")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vehicle", required=True,
                        help="the grid's category (V1, V2, V3) or vehicle preset, or another vehicle preset or file")
    parser.add_argument("--grid", required=True, help="envelope grid file (configs/envelope/v1.yaml, ...)")
    parser.add_argument("--out", required=True, help="coefficient file to write (replaced only once it is complete)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes, 1…4 × the cores (default: all cores)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


@dataclass(frozen=True)
class EnvelopeGrid:
    """A parsed envelope grid file, its axes expanded for one vehicle: slopes [deg], loads [kg]
    (increasing), surface preset names, the table's highest speed [m/s], and the file's name and
    SHA-256."""

    category: str
    slopes_deg: tuple[float, ...]
    loads_kg: tuple[float, ...]
    surfaces: tuple[str, ...]
    v_max_mps: float
    name: str
    sha256: str

    @property
    def n_runs(self) -> int:
        """Speed-up runs of the grid: one per (slope, load, surface)."""
        return len(self.slopes_deg) * len(self.loads_kg) * len(self.surfaces)


def _suggest(word: str, known: tuple[str, ...] | list[str]) -> str:
    """``"did you mean 'x'? "`` for the closest of ``known``, or nothing."""
    close = difflib.get_close_matches(word, known, n=1)
    return f"did you mean {close[0]!r}? " if close else ""


def _short_text(data: Mapping[str, Any], key: str, where: str) -> str:
    value = data[key]
    if not isinstance(value, str) or not 0 < len(value) <= 200:
        raise ConfigError(f"{where}: {key}", f"must be a short text, got {str(value)[:40]!r}")
    return value


def _axis(spec: Any, where: str, payload_kg: float | None, unit: str) -> tuple[float, ...]:
    """A strictly increasing axis of at least two values (the table's domain spans its ends);
    ``payload_kg`` [kg] is what ``payload`` stands for, None on an axis that is not a load."""
    from dynamics.sweep.runner import _axis_values

    if not isinstance(spec, list | Mapping):
        raise ConfigError(where, f"must be a list or a range {{start, stop, step|num}}, got {str(spec)[:40]!r}")
    entries = spec.values() if isinstance(spec, Mapping) else spec
    if payload_kg is None and any(isinstance(x, str) and x.strip().lower() == "payload" for x in entries):
        raise ConfigError(where, "'payload' stands for a load, not a slope")
    values = _axis_values(spec, where, 0.0 if payload_kg is None else payload_kg)
    if len(values) < 2 or any(b <= a for a, b in zip(values[:-1], values[1:], strict=True)):
        raise ConfigError(where, f"needs at least two strictly increasing values [{unit}], got {values[:6]}")
    return tuple(values)


def _surfaces(spec: Any, where: str) -> tuple[str, ...]:
    from dynamics.vehicle.surfaces import SURFACES

    if not isinstance(spec, list) or not spec or not all(isinstance(s, str) for s in spec):
        raise ConfigError(where, "must be a non-empty list of surface names")
    for i, name in enumerate(spec):
        if name not in SURFACES:
            raise ConfigError(f"{where}[{i}]", f"unknown surface {name!r}; {_suggest(name, list(SURFACES))}"
                                               f"one of {', '.join(SURFACES)}")
    if len(set(spec)) != len(spec):
        raise ConfigError(where, f"names a surface twice: {spec}")
    return tuple(spec)


def _v_max(value: Any, where: str) -> float:
    """The table's highest speed: at least one speed step, at most the coefficient files' speed bound."""
    from dynamics.fit.envelope_table import V_STEP_MPS
    from dynamics.limits import VARIABLE_RULES

    hi = VARIABLE_RULES["v_mps"][2]
    if isinstance(value, bool) or not isinstance(value, int | float) or not V_STEP_MPS <= value <= hi:
        raise ConfigError(where, f"must be a speed {V_STEP_MPS}…{hi:g} m/s, got {str(value)[:40]!r}")
    return float(value)


def read_grid(path: str) -> tuple[dict[str, Any], str]:
    """The raw mapping of an envelope grid file with its keys checked, and the SHA-256 of its bytes."""
    from dynamics.files import parse_yaml, read_text

    text = read_text(path, "--grid")
    where = Path(path).name
    data = parse_yaml(text, f"--grid ({where})")
    if not isinstance(data, dict):
        raise ConfigError(f"--grid ({where})", f"must be a mapping of {', '.join(GRID_KEYS)}")
    for key in data:
        if key not in GRID_KEYS:
            raise ConfigError(f"{where}: {str(key)[:40]}",
                              f"unknown key; {_suggest(str(key), GRID_KEYS)}known: {', '.join(GRID_KEYS)}")
    for key in GRID_KEYS:
        if key not in data:
            raise ConfigError(f"{where}: {key}", "missing")
    for key in ("vehicle", "category"):
        _short_text(data, key, where)
    if not _CATEGORY_NAME.fullmatch(data["category"]):
        raise ConfigError(f"{where}: category", f"must be letters, digits, - and _ (at most 32), got "
                                                f"{data['category'][:40]!r}")
    return data, hashlib.sha256(text.encode("utf-8")).hexdigest()


def expand_grid(data: Mapping[str, Any], where: str, sha256: str, vehicle: Any) -> EnvelopeGrid:
    """The grid of ``data`` (from :func:`read_grid`) for ``vehicle`` (its payload bounds the loads)."""
    from dynamics.sweep.runner import MAX_GRID_POINTS, MAX_GRID_SLOPE_DEG

    payload_kg = float(vehicle.payload_max_kg)
    slopes = _axis(data["slopes_deg"], f"{where}: slopes_deg", None, "deg")
    if max(abs(s) for s in slopes) > MAX_GRID_SLOPE_DEG:
        raise ConfigError(f"{where}: slopes_deg", f"must lie within ±{MAX_GRID_SLOPE_DEG:g}°, got {slopes[0]:g}…"
                                                  f"{slopes[-1]:g}°")
    loads = _axis(data["loads_kg"], f"{where}: loads_kg", payload_kg, "kg")
    if loads[0] < 0 or loads[-1] > payload_kg * (1 + 1e-9):
        raise ConfigError(f"{where}: loads_kg", f"must lie within 0…payload ({payload_kg:g} kg of {vehicle.name}), "
                                                f"got {loads[0]:g}…{loads[-1]:g} kg")
    grid = EnvelopeGrid(str(data["category"]), slopes, loads, _surfaces(data["surfaces"],
                        f"{where}: surfaces"), _v_max(data["v_max_mps"], f"{where}: v_max_mps"), where, sha256)
    if grid.n_runs > MAX_GRID_POINTS:
        raise ConfigError(where, f"the grid has {grid.n_runs} runs, more than {MAX_GRID_POINTS}")
    return grid


def vehicle_ref_for(arg: str, data: Mapping[str, Any], where: str) -> str:
    """The vehicle to simulate: the grid's for its category or its vehicle name, else ``arg`` (a
    preset or file); another category label is refused (it would pair one category's grid with
    another's vehicle)."""
    if arg.lower() in (str(data["category"]).lower(), str(data["vehicle"]).lower()):
        return str(data["vehicle"])
    if _CATEGORY_LABEL.fullmatch(arg):
        raise ConfigError("--vehicle", f"{arg!r} is not the category of {where} ({data['category']}); "
                                       f"give the grid of {arg.upper()}")
    return arg


def _check_top_speed(grid: EnvelopeGrid, vehicle: Any) -> None:
    """A note if the table ends below the top speed on the grid's steepest downgrade (empty and
    full): above ``v_max_mps`` queries are clamped to the last column, which is then still positive."""
    from dynamics.physics.powertrain import steady_top_speed_mps

    top = max(steady_top_speed_mps(vehicle, grid.slopes_deg[0], load) for load in (grid.loads_kg[0],
                                                                                   grid.loads_kg[-1]))
    if grid.v_max_mps < top:
        print(f"note: {grid.name}: v_max_mps {grid.v_max_mps:g} m/s is below the top speed {top:.1f} m/s on "
              f"{grid.slopes_deg[0]:g}°; faster queries get the last (positive) column")


def write_atomically(doc: dict[str, Any], out: Path) -> int:
    """Write ``doc`` as compact JSON to ``out`` via a temporary file in the same folder that must
    load with :func:`dynamics.limits.load_limits` first; returns the file's size [bytes]. On any
    failure the temporary file is removed and ``out`` is untouched."""
    from dynamics.files import replace_atomically
    from dynamics.limits import load_limits

    def write(tmp: Path) -> None:
        with tmp.open("w", encoding="utf-8") as fh:
            fh.write(json.dumps(doc, separators=(",", ":")) + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def check(tmp: Path) -> None:  # the complete file must load, validated in full, before it replaces anything
        try:
            load_limits(tmp)
        except ConfigError as err:
            raise ConfigError("--out", f"the built table does not load, {str(out)!r} left as it was: "
                                       f"{err.problem}") from None

    return replace_atomically(out, write, check)


def run(args: argparse.Namespace) -> int:
    import dynamics
    from dynamics.files import check_output_path
    from dynamics.fit import envelope_table
    from dynamics.limits import FileProvenance
    from dynamics.sim.envelope import T_MAX_S
    from dynamics.sweep import database
    from dynamics.sweep.runner import check_knobs, vehicle_parameters_sha256

    check_knobs(args.workers, None)
    data, sha256 = read_grid(args.grid)
    where = Path(args.grid).name
    vehicle_ref = vehicle_ref_for(args.vehicle, data, where)
    vehicle = dynamics.load_vehicle(vehicle_ref)
    grid = expand_grid(data, where, sha256, vehicle)
    out = check_output_path(args.out, "--out")
    _check_top_speed(grid, vehicle)
    start = time.perf_counter()
    table = envelope_table.build_table(vehicle_ref, grid.slopes_deg, grid.loads_kg, grid.surfaces,
                                       v_max_mps=grid.v_max_mps, workers=args.workers or os.cpu_count() or 1,
                                       progress=not args.no_progress)
    wall_s = time.perf_counter() - start
    doc = table.to_limits_dict(FileProvenance(
        category=grid.category,
        vehicle=vehicle.name,
        model_version=dynamics.model_version(vehicle),
        source_db_sha256=grid.sha256,
        code_version=database.code_version(),
        created_utc=datetime.now(UTC).isoformat(timespec="seconds"),
        extra={"envelope": {"grid": grid.name, "runs": grid.n_runs,
                            "vehicle_sha256": vehicle_parameters_sha256(vehicle),
                            "v_step_mps": float(table.v_mps[1] - table.v_mps[0]), "t_max_s": T_MAX_S}},
    ))
    size = write_atomically(doc, out)
    shape = "×".join(str(n) for n in table.a_mps2.shape)
    print(f"{grid.category} envelope: {grid.n_runs} runs ({len(grid.slopes_deg)} slopes × {len(grid.loads_kg)} loads"
          f" × {len(grid.surfaces)} surfaces) in {wall_s:.1f} s, table v × slope × load × μ = {shape}, "
          f"{size / 1e6:.2f} MB -> {out}")
    return 0
