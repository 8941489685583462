"""Select the samples a fit uses from the database: one vehicle (category label or vehicle
name), one surface (default dry asphalt, as in the paper's section 4 where the surface is
dropped as a variable), the newest model version present, and optionally one load state
(V3: ``unloaded`` = the smallest load in the grid, ``loaded`` = the largest)."""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.sweep import database

DEFAULT_SURFACE = "dry_asphalt"


@dataclass(frozen=True)
class FitData:
    """Samples for one fit: columns v_mps [m/s], slope_deg [deg], load_kg [kg], a_mps2 [m/s²],
    run_id; plus the vehicle name, category label, model version and the source content hash."""

    columns: dict[str, NDArray[Any]]
    vehicle: str
    category: str
    model_version: str
    source_sha256: str

    @property
    def n(self) -> int:
        return int(self.columns["a_mps2"].size)


def _resolve(conn: sqlite3.Connection, vehicle: str, surface: str) -> tuple[str, str, str]:
    """(column, value, model_version): match ``vehicle`` as a category label or a vehicle name."""
    for col in ("category", "vehicle"):
        rows = conn.execute(
            f"SELECT model_version, MAX(created_utc) FROM runs WHERE {col} = ? COLLATE NOCASE AND surface = ?"
            " GROUP BY model_version ORDER BY MAX(created_utc) DESC",
            (vehicle, surface),
        ).fetchall()
        if rows:
            value = conn.execute(
                f"SELECT {col} FROM runs WHERE {col} = ? COLLATE NOCASE LIMIT 1", (vehicle,)
            ).fetchone()[0]
            return col, str(value), str(rows[0][0])
    known = sorted({r[0] for r in conn.execute("SELECT category FROM runs")})
    raise ConfigError(
        "vehicle", f"no runs for {vehicle!r} on {surface!r}; categories in the database: {known}"
    )


def select(
    conn: sqlite3.Connection,
    vehicle: str,
    *,
    surface: str = DEFAULT_SURFACE,
    load_state: str | None = None,
    model_version: str | None = None,
) -> FitData:
    """Samples of ``vehicle`` on ``surface``; ``load_state`` is None (all loads), ``unloaded``,
    ``loaded`` or a load in kg."""
    col, value, newest = _resolve(conn, vehicle, surface)
    mv = model_version or newest
    cols = database.query_samples(
        conn,
        surface=surface,
        model_version=mv,
        **({"category": value} if col == "category" else {"vehicle": value}),
    )
    if cols["a_mps2"].size == 0:
        raise ConfigError("vehicle", f"no samples for {vehicle!r}, {surface!r}, model version {mv!r}")
    if load_state is not None:
        loads = np.unique(cols["load_kg"])
        if load_state == "unloaded":
            target = float(loads.min())
        elif load_state == "loaded":
            target = float(loads.max())
        else:
            try:
                target = float(load_state)
            except ValueError:
                raise ConfigError(
                    "load", f"{load_state!r} is not unloaded, loaded or a number of kg"
                ) from None
        keep = np.isclose(cols["load_kg"], target)
        if not keep.any():
            raise ConfigError("load", f"no runs at {target} kg; loads present: {loads.tolist()}")
        cols = {k: v[keep] for k, v in cols.items()}
    vehicles = sorted(set(cols["vehicle"].tolist()))
    return FitData(
        columns=cols,
        vehicle=",".join(vehicles),
        category=str(cols["category"][0]),
        model_version=mv,
        source_sha256=database.content_sha256(conn, np.unique(cols["run_id"]).tolist()),
    )
