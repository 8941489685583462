"""Select the samples a fit uses from the database: one vehicle (category label or vehicle name),
one surface (default dry asphalt, as in the paper's section 4 where the surface is dropped as a
variable), one set of runs, and optionally one load state (V3: ``unloaded`` = the smallest load
in the grid, ``loaded`` = the largest).

**One set of runs.** Runs of one model version made with one vehicle parameter set (the SHA-256
of the resolved vehicle, stored with every run by the sweep) belong together. A database that
holds several such sets for the vehicle (an older model version, or a changed spec sheet under the
same name) is refused unless a :class:`RunChoice` picks one (``--model-version``,
``--vehicle-sha256``); it never silently takes the newest. :meth:`FitData.describe` says which
runs a fit used.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.sweep import database

DEFAULT_SURFACE = "dry_asphalt"
#: hex digits of a vehicle parameter hash shown in messages (and enough to choose one)
SHORT_SHA = 12


class NoRunsError(ConfigError):
    """The database holds no runs for the vehicle (a Table-1 column or comparison row is then left out)."""


@dataclass(frozen=True)
class RunChoice:
    """Which runs to use where a database holds several sets for one vehicle: the allowed model
    versions and vehicle parameter hashes (prefixes of at least 6 hex digits); empty: any."""

    model_versions: tuple[str, ...] = ()
    vehicle_sha256: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for prefix in self.vehicle_sha256:
            if len(prefix) < 6 or any(c not in "0123456789abcdef" for c in prefix.lower()):
                raise ConfigError("--vehicle-sha256", f"{prefix!r} is not a hex prefix of at least 6 digits")

    def admits(self, group: RunGroup) -> bool:
        """Whether ``group`` is allowed by this choice."""
        version_ok = not self.model_versions or group.model_version in self.model_versions
        sha_ok = not self.vehicle_sha256 or any(group.vehicle_sha256.startswith(p.lower())
                                                for p in self.vehicle_sha256)
        return version_ok and sha_ok


@dataclass(frozen=True)
class RunGroup:
    """Runs of one vehicle on one surface that belong together: one model version, one vehicle
    parameter hash ("" for runs written before the hash was recorded)."""

    model_version: str
    vehicle_sha256: str
    run_ids: tuple[int, ...]
    vehicles: tuple[str, ...]

    def describe(self) -> str:
        sha = self.vehicle_sha256[:SHORT_SHA] or "unrecorded"
        return (f"{len(self.run_ids)} runs of {', '.join(self.vehicles)}, model version {self.model_version}, "
                f"vehicle parameters {sha}")


@dataclass(frozen=True)
class FitData:
    """Samples for one fit: columns v_mps [m/s], slope_deg [deg], load_kg [kg], a_mps2 [m/s²],
    run_id; plus the vehicle name, category label, model version, the vehicle parameter hash, the
    number of runs and the source content hash."""

    columns: dict[str, NDArray[Any]]
    vehicle: str
    category: str
    model_version: str
    source_sha256: str
    vehicle_sha256: str
    n_runs: int

    @property
    def n(self) -> int:
        return int(self.columns["a_mps2"].size)

    def describe(self) -> str:
        """Which runs the fit uses, in one line."""
        sha = self.vehicle_sha256[:SHORT_SHA] or "unrecorded"
        return (f"{self.category}: {self.n_runs} runs ({self.n} samples) of {self.vehicle}, model version "
                f"{self.model_version}, vehicle parameters {sha}")


def _resolve(conn: sqlite3.Connection, vehicle: str, surface: str) -> tuple[str, str]:
    """(column, value): match ``vehicle`` as a category label or a vehicle name."""
    for col in ("category", "vehicle"):
        row = conn.execute(
            f"SELECT {col} FROM runs WHERE {col} = ? COLLATE NOCASE AND surface = ? LIMIT 1", (vehicle, surface)
        ).fetchone()
        if row is not None:
            return col, str(row[0])
    known = sorted({r[0] for r in conn.execute("SELECT category FROM runs")})
    raise NoRunsError("vehicle", f"no runs for {vehicle!r} on {surface!r}; categories in the database: {known}")


def run_groups(conn: sqlite3.Connection, vehicle: str, surface: str = DEFAULT_SURFACE) -> tuple[str, list[RunGroup]]:
    """The category or vehicle name ``vehicle`` resolves to, and its sets of runs on ``surface``."""
    col, value = _resolve(conn, vehicle, surface)
    rows = conn.execute(
        f"SELECT model_version, COALESCE(json_extract(params_json, '$.vehicle_sha256'), ''), run_id, vehicle"
        f" FROM runs WHERE {col} = ? AND surface = ? ORDER BY run_id",
        (value, surface),
    ).fetchall()
    grouped: dict[tuple[str, str], list[tuple[int, str]]] = {}
    for version, sha, run_id, name in rows:
        grouped.setdefault((str(version), str(sha)), []).append((int(run_id), str(name)))
    groups = [
        RunGroup(version, sha, tuple(i for i, _ in runs), tuple(sorted({n for _, n in runs})))
        for (version, sha), runs in sorted(grouped.items())
    ]
    return value, groups


def choose_group(conn: sqlite3.Connection, vehicle: str, surface: str = DEFAULT_SURFACE,
                 choice: RunChoice | None = None) -> RunGroup:
    """The one set of runs of ``vehicle`` on ``surface`` that ``choice`` admits; ConfigError naming
    every set if there are several, or none."""
    choice = choice or RunChoice()
    _, groups = run_groups(conn, vehicle, surface)
    admitted = [g for g in groups if choice.admits(g)]
    if not admitted:
        sets = "; ".join(g.describe() for g in groups)
        raise ConfigError("--model-version", f"no runs of {vehicle!r} on {surface!r} match the choice; "
                                             f"the database holds: {sets}")
    if len(admitted) > 1:
        sets = "; ".join(g.describe() for g in admitted)
        raise ConfigError("--model-version", f"{vehicle!r} on {surface!r} mixes {len(admitted)} sets of runs ({sets}); "
                                             "choose one with --model-version and/or --vehicle-sha256")
    return admitted[0]


def select(
    conn: sqlite3.Connection,
    vehicle: str,
    *,
    surface: str = DEFAULT_SURFACE,
    load_state: str | None = None,
    choice: RunChoice | None = None,
) -> FitData:
    """Samples of ``vehicle`` on ``surface`` from the one set of runs ``choice`` admits (see the
    module doc); ``load_state`` is None (all loads), ``unloaded``, ``loaded`` or a load in kg."""
    col, value = _resolve(conn, vehicle, surface)
    group = choose_group(conn, vehicle, surface, choice)
    cols = database.query_samples(
        conn, surface=surface, model_version=group.model_version,
        **({"category": value} if col == "category" else {"vehicle": value}),
    )
    mine = np.isin(cols["run_id"], np.asarray(group.run_ids, dtype=np.int64))
    cols = {k: v[mine] for k, v in cols.items()}
    if cols["a_mps2"].size == 0:
        raise NoRunsError("vehicle", f"no samples for {vehicle!r}, {surface!r} in {group.describe()}")
    if load_state is not None:
        cols = _at_load(cols, load_state)
    run_ids = np.unique(cols["run_id"]).tolist()
    return FitData(
        columns=cols,
        vehicle=",".join(sorted(set(cols["vehicle"].tolist()))),
        category=str(cols["category"][0]),
        model_version=group.model_version,
        source_sha256=database.content_sha256(conn, run_ids),
        vehicle_sha256=group.vehicle_sha256,
        n_runs=len(run_ids),
    )


def _at_load(cols: dict[str, NDArray[Any]], load_state: str) -> dict[str, NDArray[Any]]:
    """The samples at one load: ``unloaded`` (smallest), ``loaded`` (largest) or a load in kg."""
    loads = np.unique(cols["load_kg"])
    if load_state == "unloaded":
        target = float(loads.min())
    elif load_state == "loaded":
        target = float(loads.max())
    else:
        try:
            target = float(load_state)
        except ValueError:
            raise ConfigError("load", f"{load_state!r} is not unloaded, loaded or a number of kg") from None
    keep = np.isclose(cols["load_kg"], target)
    if not keep.any():
        raise ConfigError("load", f"no runs at {target} kg; loads present: {loads.tolist()}")
    return {k: v[keep] for k, v in cols.items()}
