"""Parameter sweeps: expand a grid file (``configs/sweeps/*.yaml``) into runs, simulate them on a
local process pool or a Ray cluster, sample each speed-up and write every finished run to the
database in one transaction. Only the driver process writes the database; workers simulate and
sample. Finished runs (same vehicle, parameter hash and model version) are skipped, so an
interrupted sweep resumes where it stopped.

Grid file format::

    name: v1
    category: V1                 # label used by fit/table1
    vehicle: v1_pc_si            # preset or path passed to dynamics.load_vehicle
    integrator: compiled
    sampling: {v_step_mps: 1.0, v_launch_mps: 3.0, shift_settle_s: 0.2}
    blocks:                      # the grid is the union of the blocks' cartesian products
      - name: fit
        surface: [dry_asphalt]
        slope_deg: {start: -6, stop: 10, step: 1}
        load_kg: {start: 0, stop: payload, num: 5}   # "payload" = vehicle.payload_max_kg

An axis is a list of values or ``{start, stop, step}`` / ``{start, stop, num}`` (stop included).
"""

from __future__ import annotations

import importlib
import itertools
import os
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from dynamics.errors import ConfigError
from dynamics.sim.sampling import SampleSet, SamplingRule, sample_series
from dynamics.sweep import database

SWEEP_DIR = Path(__file__).resolve().parents[2] / "configs" / "sweeps"

Simulate = Callable[..., Any]
Loader = Callable[[str], Any]


# ---------------------------------------------------------------------------------------------
# Grid files
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GridBlock:
    """One cartesian block of a grid: surfaces × slopes [deg] × loads [kg] (raw axis specs)."""

    name: str
    surface: tuple[str, ...]
    slope_deg: Any
    load_kg: Any


@dataclass(frozen=True)
class SweepGrid:
    """A parsed grid file."""

    name: str
    category: str
    vehicle: str
    integrator: str
    sampling: SamplingRule
    blocks: tuple[GridBlock, ...]
    path: str = ""


@dataclass(frozen=True)
class RunSpec:
    """One grid point: road slope [deg] (positive uphill), additional load [kg], surface name,
    integrator and sampling rule."""

    slope_deg: float
    load_kg: float
    surface: str
    integrator: str
    sampling: SamplingRule = field(default_factory=SamplingRule)

    def params(self) -> dict[str, Any]:
        """The parameter set stored (and hashed) in the database."""
        return {
            "slope_deg": self.slope_deg,
            "load_kg": self.load_kg,
            "surface": self.surface,
            "integrator": self.integrator,
            "sampling": self.sampling.to_dict(),
        }

    @property
    def key(self) -> str:
        return database.params_sha256(self.params())


def find_grid(name_or_path: str) -> Path:
    """Resolve a grid name (``v1`` -> configs/sweeps/v1.yaml) or a path."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.is_file():
        return path
    candidate = SWEEP_DIR / f"{name_or_path.lower()}.yaml"
    if candidate.is_file():
        return candidate
    known = sorted(p.stem for p in SWEEP_DIR.glob("*.yaml")) if SWEEP_DIR.is_dir() else []
    raise ConfigError("grid", f"no grid {name_or_path!r}; known: {known}")


def grid_for(vehicle: str) -> SweepGrid:
    """The grid named like ``vehicle`` (``V1`` -> v1.yaml), else the grid whose ``vehicle:`` is it."""
    try:
        return load_grid(vehicle)
    except ConfigError:
        for path in sorted(SWEEP_DIR.glob("*.yaml")):
            grid = load_grid(str(path))
            if grid.vehicle.lower() == vehicle.lower() or Path(vehicle).stem.lower() == grid.vehicle.lower():
                return grid
        raise


def _block_from_dict(b: Any, i: int, where: str) -> GridBlock:
    """Block ``i`` of a grid file: surfaces (default dry asphalt) and the slope and load axes."""
    if not isinstance(b, dict):
        raise ConfigError(f"{where}: blocks[{i}]", "must be a mapping")
    surfaces = b.get("surface", ["dry_asphalt"])
    surfaces = [surfaces] if isinstance(surfaces, str) else list(surfaces)
    for axis in ("slope_deg", "load_kg"):
        if axis not in b:
            raise ConfigError(f"{where}: blocks[{i}].{axis}", "missing")
    return GridBlock(str(b.get("name", f"block{i}")), tuple(str(s) for s in surfaces), b["slope_deg"], b["load_kg"])


def load_grid(name_or_path: str) -> SweepGrid:
    """Parse and validate a grid file. Raises ConfigError."""
    path = find_grid(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(str(path), f"unreadable YAML: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(str(path), "must be a mapping")
    for key in ("category", "vehicle", "blocks"):
        if key not in data:
            raise ConfigError(f"{path.name}: {key}", "missing")
    blocks = [_block_from_dict(b, i, path.name) for i, b in enumerate(data["blocks"] or [])]
    if not blocks:
        raise ConfigError(f"{path.name}: blocks", "empty")
    grid = SweepGrid(
        name=str(data.get("name", path.stem)),
        category=str(data["category"]),
        vehicle=str(data["vehicle"]),
        integrator=str(data.get("integrator", "compiled")),
        sampling=SamplingRule.from_dict(data.get("sampling")),
        blocks=tuple(blocks),
        path=str(path),
    )
    for blk in grid.blocks:  # validate axes early (payload resolved later)
        _axis_values(blk.slope_deg, f"{path.name}: {blk.name}.slope_deg", payload_kg=1.0)
        _axis_values(blk.load_kg, f"{path.name}: {blk.name}.load_kg", payload_kg=1.0)
    return grid


def _number(value: Any, where: str, payload_kg: float) -> float:
    if isinstance(value, str) and value.strip().lower() == "payload":
        return float(payload_kg)
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ConfigError(where, f"{value!r} is not a number (or 'payload')") from None
    if not np.isfinite(out):
        raise ConfigError(where, "must be finite")
    return out


def _axis_values(spec: Any, where: str, payload_kg: float) -> list[float]:
    """Expand an axis spec to its values (rounded to 1e-9 so parameter hashes are stable)."""
    if isinstance(spec, Mapping):
        start = _number(spec.get("start"), f"{where}.start", payload_kg)
        stop = _number(spec.get("stop"), f"{where}.stop", payload_kg)
        if "num" in spec:
            num = int(spec["num"])
            if num < 1:
                raise ConfigError(f"{where}.num", "must be >= 1")
            values = np.linspace(start, stop, num).tolist() if num > 1 else [start]
        elif "step" in spec:
            step = _number(spec["step"], f"{where}.step", payload_kg)
            if step <= 0 or stop < start:
                raise ConfigError(where, "needs step > 0 and stop >= start")
            count = int(np.floor((stop - start) / step + 1e-9)) + 1
            values = (start + step * np.arange(count)).tolist()
        else:
            raise ConfigError(where, "a range needs 'step' or 'num'")
    elif isinstance(spec, list | tuple):
        values = [_number(v, where, payload_kg) for v in spec]
    else:
        values = [_number(spec, where, payload_kg)]
    if not values:
        raise ConfigError(where, "no values")
    return [round(float(v), 9) + 0.0 for v in values]


def expand_grid(grid: SweepGrid, payload_max_kg: float) -> list[RunSpec]:
    """All distinct grid points of ``grid`` for a vehicle with the given payload limit [kg]."""
    seen: dict[str, RunSpec] = {}
    for blk in grid.blocks:
        slopes = _axis_values(blk.slope_deg, f"{blk.name}.slope_deg", payload_max_kg)
        loads = _axis_values(blk.load_kg, f"{blk.name}.load_kg", payload_max_kg)
        for surface, slope, load in itertools.product(blk.surface, slopes, loads):
            if load < 0 or load > payload_max_kg * (1 + 1e-9) + 1e-9:
                raise ConfigError(f"{blk.name}.load_kg", f"{load} kg outside 0…payload ({payload_max_kg} kg)")
            spec = RunSpec(slope, load, surface, grid.integrator, grid.sampling)
            seen.setdefault(spec.key, spec)
    return list(seen.values())


# ---------------------------------------------------------------------------------------------
# Running one point (in a worker)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunOutcome:
    """What a worker sends back to the driver: the samples, the simulator's summary, the
    simulation wall time [s] and the error text if the simulation failed."""

    spec: RunSpec
    samples: SampleSet | None
    summary: dict[str, Any]
    wall_s: float
    error: str | None = None


def resolve_callable(ref: str) -> Callable[..., Any]:
    """Import ``package.module:function``. Raises ConfigError."""
    module_name, _, attr = ref.partition(":")
    if not module_name or not attr:
        raise ConfigError("callable", f"{ref!r} must look like 'package.module:function'")
    try:
        return getattr(importlib.import_module(module_name), attr)  # type: ignore[no-any-return]
    except (ImportError, AttributeError) as err:
        raise ConfigError("callable", f"cannot import {ref!r}: {err}") from None


def default_simulate(*args: Any, **kwargs: Any) -> Any:
    """``dynamics.simulate_speed_up``, imported on first use (picklable by reference)."""
    import dynamics

    return dynamics.simulate_speed_up(*args, **kwargs)  # type: ignore[attr-defined]


def default_loader(preset: str) -> Any:
    """``dynamics.load_vehicle``, imported on first use."""
    import dynamics

    return dynamics.load_vehicle(preset)  # type: ignore[attr-defined]


def run_point(vehicle: Any, spec: RunSpec, simulate: Simulate | None = None) -> RunOutcome:
    """Simulate one grid point and sample it. Never raises for a simulation failure: the error
    text is returned in :attr:`RunOutcome.error`."""
    sim = simulate or default_simulate
    start = time.perf_counter()
    try:
        result = sim(
            vehicle,
            slope_deg=spec.slope_deg,
            load_kg=spec.load_kg,
            surface=spec.surface,
            integrator=spec.integrator,
        )
        samples = sample_series(result.series, spec.sampling)
        summary = dict(getattr(result, "summary", {}) or {})
    except Exception as err:  # noqa: BLE001 - reported to the driver, the sweep goes on
        tb = traceback.format_exception_only(type(err), err)[-1].strip()
        return RunOutcome(spec, None, {}, time.perf_counter() - start, tb)
    wall_s = float(summary.get("wall_s", time.perf_counter() - start))
    return RunOutcome(spec, samples, summary, wall_s)


# ---------------------------------------------------------------------------------------------
# The driver
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SweepReport:
    """Counts and wall time [s] of one sweep invocation."""

    n_total: int
    n_existing: int
    n_written: int
    n_failed: int
    n_samples_written: int
    wall_s: float
    failures: tuple[str, ...] = ()


def model_version_of(vehicle: Any) -> str:
    """The simulator's model version for this vehicle: ``vehicle.model_version`` where the vehicle
    carries one (the test doubles of a custom simulator do), else :func:`dynamics.model_version`.
    The run's own ``summary["model_version"]``, when present, is what is stored (see run_sweep)."""
    version = getattr(vehicle, "model_version", None)
    if version:
        return str(version)
    from dynamics.sim.manoeuvre import model_version

    return model_version(vehicle)


def _progress(total: int, initial: int, enabled: bool, desc: str) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, disable=not enabled, desc=desc, unit="run", dynamic_ncols=True)


def run_sweep(
    grid: SweepGrid,
    db_path: str | Path,
    *,
    vehicle_ref: str | None = None,
    workers: int | None = None,
    backend: str = "local",
    address: str | None = None,
    simulate: Simulate | None = None,
    loader: Loader | None = None,
    progress: bool = True,
    ray_init_kwargs: Mapping[str, Any] | None = None,
    limit: int | None = None,
) -> SweepReport:
    """Run every missing point of ``grid`` and write it to the database at ``db_path``.

    ``simulate`` (default ``dynamics.simulate_speed_up``) and ``loader`` (default
    ``dynamics.load_vehicle``) are injectable. ``backend`` is ``"local"`` (process pool with
    ``workers`` processes, default all cores; ``workers=1`` runs in-process) or ``"ray"``
    (``ray.init(address=address)``). ``limit`` caps the number of new runs (for smoke tests).
    """
    start = time.perf_counter()
    vehicle = (loader or default_loader)(vehicle_ref or grid.vehicle)
    name = str(getattr(vehicle, "name", vehicle_ref or grid.vehicle))
    payload = float(getattr(vehicle, "payload_max_kg", 0.0))
    specs = expand_grid(grid, payload)
    model_version = model_version_of(vehicle)
    code_version = database.code_version()
    conn = database.connect(db_path)
    try:
        done = database.finished_keys(conn, name, model_version)
        pending = [s for s in specs if s.key not in done]
        if limit is not None:
            pending = pending[: max(limit, 0)]
        n_existing = len(specs) - len([s for s in specs if s.key not in done])
        bar = _progress(len(specs), n_existing, progress, f"{grid.category} {name}")
        written = failed = n_samples = 0
        failures: list[str] = []
        mismatched: set[str] = set()

        def record(outcome: RunOutcome) -> None:
            nonlocal written, failed, n_samples
            if outcome.error is not None or outcome.samples is None:
                failed += 1
                failures.append(
                    f"slope {outcome.spec.slope_deg} deg, load {outcome.spec.load_kg} kg, "
                    f"{outcome.spec.surface}: {outcome.error}"
                )
            else:
                reported = str(outcome.summary.get("model_version") or model_version)
                if reported != model_version:
                    mismatched.add(reported)
                rec = database.RunRecord(
                    vehicle=name,
                    category=grid.category,
                    params=outcome.spec.params(),
                    integrator=outcome.spec.integrator,
                    model_version=reported,
                    code_version=code_version,
                    wall_s=outcome.wall_s,
                    summary=outcome.summary,
                )
                if database.write_run(conn, rec, outcome.samples) is not None:
                    written += 1
                    n_samples += len(outcome.samples)
            bar.update(1)

        if backend == "local":
            _run_local(vehicle, pending, simulate, workers, record)
        elif backend == "ray":
            _run_ray(vehicle, pending, simulate, address, dict(ray_init_kwargs or {}), record)
        else:
            raise ConfigError("backend", f"{backend!r} is not one of local, ray")
        bar.close()
        if mismatched:
            failures.append(
                f"warning: runs report model version(s) {sorted(mismatched)}, expected {model_version!r}: "
                "stored as reported, but resumption looks for the expected one"
            )
    finally:
        conn.close()
    return SweepReport(
        len(specs), n_existing, written, failed, n_samples, time.perf_counter() - start, tuple(failures)
    )


def _run_local(
    vehicle: Any,
    pending: Sequence[RunSpec],
    simulate: Simulate | None,
    workers: int | None,
    record: Callable[[RunOutcome], None],
) -> None:
    n_workers = max(1, int(workers or os.cpu_count() or 1))
    if n_workers == 1 or len(pending) <= 1:
        for spec in pending:
            record(run_point(vehicle, spec, simulate))
        return
    todo: Iterator[RunSpec] = iter(pending)
    in_flight: set[Future[RunOutcome]] = set()
    with ProcessPoolExecutor(max_workers=n_workers) as pool:
        for spec in itertools.islice(todo, 2 * n_workers):
            in_flight.add(pool.submit(run_point, vehicle, spec, simulate))
        while in_flight:
            finished, in_flight = wait(in_flight, return_when=FIRST_COMPLETED)
            for fut in finished:
                record(fut.result())
                nxt = next(todo, None)
                if nxt is not None:
                    in_flight.add(pool.submit(run_point, vehicle, nxt, simulate))


def _run_ray(
    vehicle: Any,
    pending: Sequence[RunSpec],
    simulate: Simulate | None,
    address: str | None,
    init_kwargs: dict[str, Any],
    record: Callable[[RunOutcome], None],
) -> None:
    try:
        import ray
    except ImportError:
        raise ConfigError("backend", "ray is not installed (pip install 'maxaccel[ray]')") from None
    started_here = False
    if not ray.is_initialized():
        kwargs = {"include_dashboard": False, "log_to_driver": False, **init_kwargs}
        if address not in (None, "", "local"):
            kwargs["address"] = address
        try:
            ray.init(**kwargs)
        except (ConnectionError, RuntimeError, ValueError) as err:
            raise ConfigError("address", f"cannot reach a Ray cluster at {address!r}: {err}") from None
        started_here = True
    try:
        remote_point = ray.remote(run_point)
        vehicle_ref = ray.put(vehicle)
        n_cpu = max(1, int(ray.cluster_resources().get("CPU", 1)))
        todo = iter(pending)
        in_flight = [remote_point.remote(vehicle_ref, s, simulate) for s in itertools.islice(todo, 2 * n_cpu)]
        while in_flight:
            finished, in_flight = ray.wait(in_flight, num_returns=1)
            for ref in finished:
                record(ray.get(ref))
                nxt = next(todo, None)
                if nxt is not None:
                    in_flight.append(remote_point.remote(vehicle_ref, nxt, simulate))
    finally:
        if started_here:
            ray.shutdown()
